#include "crowds/body.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "common/format.h"

namespace crowdbench::crowds {
namespace {

using Eigen::Vector3d;

constexpr double kReferenceHeight_m = 1.75;
// Kinematic bodies: no contacts (MuJoCo would otherwise collide overlapping people at load).
constexpr const char* kVisualOnly = "contype=\"0\" conaffinity=\"0\"";

// ---- Aids: real sizes, not scaled with the person ----------------------------------------
// Manual wheelchair (ISO 7193; kinds.cc [ISO]): 0.65 m wide, 1.05 m long, seat 0.50 m high,
// 24" rear wheels (0.60 m) at the back, 6" front casters.
constexpr double kRearWheelRadius_m = 0.30;
constexpr double kRearAxleX_m = -0.20;  // from the chair's mid-point
constexpr double kRearWheelY_m = 0.29;  // wheel mid-plane off the chair's axis
constexpr double kCasterRadius_m = 0.075;
constexpr double kSeatTop_m = 0.50;
constexpr double kHandleHeight_m = 0.93;  // push handles
constexpr double kHandleBackX_m = -0.40;  // their rear ends, from the chair's mid-point
// push_wheelchair: the chair's mid-point ahead of the footprint centre (discs at +0.495 and
// +0.105, kinds.cc) and the pusher behind it (disc at −0.58).
constexpr double kPushChairX_m = 0.30;
constexpr double kPusherX_m = -0.58;
// walking_frame: the walker 0.22 m behind the footprint centre, the rollator (0.60 wide ×
// 0.50 deep × 0.85 m high, kinds.cc [R]) spanning x 0.01 … 0.51 (disc at +0.26).
constexpr double kFrameWalkerX_m = -0.22;
constexpr double kFrameLean_rad = 0.20;  // walkers lean on the frame
constexpr double kPusherLean_rad = 0.12;

std::string Rgba(const Eigen::Vector3f& c) {
  return Format("%.3f %.3f %.3f 1", c.x(), c.y(), c.z());
}

// Clothing: a shared grey-scale pattern material, tinted by the geom's own rgba.
std::string Cloth(const Eigen::Vector3f& c, int pattern) {
  std::string a = "rgba=\"" + Rgba(c) + "\"";
  if (pattern == 1) a += " material=\"cloth_checks\"";
  if (pattern == 2) a += " material=\"cloth_speckle\"";
  return a;
}

constexpr const char* kMetal = "material=\"aid_metal\"";
constexpr const char* kBlack = "material=\"aid_black\"";
constexpr const char* kFabric = "material=\"aid_fabric\"";

std::string V(const Vector3d& v) { return Format("%.4f %.4f %.4f", v.x(), v.y(), v.z()); }

// A geom: `shape` is everything between the name and the colour (type, pos, size, …).
std::string Geom(const std::string& n, const std::string& part, const std::string& shape,
                 const std::string& look) {
  return Format("  <geom name=\"%s_%s\" %s %s %s/>\n", n.c_str(), part.c_str(), shape.c_str(),
                look.c_str(), kVisualOnly);
}

std::string Ellipsoid(const Vector3d& pos, const Vector3d& size) {
  return "type=\"ellipsoid\" pos=\"" + V(pos) + "\" size=\"" + V(size) + "\"";
}
// Clothing ellipsoid along a → b with half-width r_lat sideways and r across: its local frame has
// x sideways (world y made orthogonal to the axis) and y along the axis, so that the 2D pattern
// textures (MuJoCo projects them on the local x-y plane) show as checks from the front and back.
std::string Cloth(const Vector3d& a, const Vector3d& b, double r_lat, double r) {
  const Vector3d d = (b - a).normalized();
  Vector3d lat = Vector3d::UnitY() - Vector3d::UnitY().dot(d) * d;
  if (lat.norm() < 1e-6) lat = Vector3d::UnitX();
  lat.normalize();
  return "type=\"ellipsoid\" pos=\"" + V(0.5 * (a + b)) + "\" xyaxes=\"" + V(lat) + " " + V(d) +
         "\" size=\"" + Format("%.4f %.4f %.4f", r_lat, 0.5 * (b - a).norm(), r) + "\"";
}
std::string Tube(const Vector3d& a, const Vector3d& b, double r) {
  return Format("type=\"cylinder\" fromto=\"%s %s\" size=\"%.4f\"", V(a).c_str(), V(b).c_str(),
                r);
}
std::string Box(const Vector3d& pos, const Vector3d& size, double pitch_rad = 0.0) {
  return "type=\"box\" pos=\"" + V(pos) + "\" size=\"" + V(size) + "\"" +
         (pitch_rad != 0.0 ? Format(" euler=\"0 %.4f 0\"", pitch_rad) : std::string());
}
// A wheel's disc: a cylinder whose axis is y.
std::string Disc(const Vector3d& pos, double r, double half_width) {
  return "type=\"cylinder\" pos=\"" + V(pos) + "\" zaxis=\"0 1 0\" size=\"" +
         Format("%.4f %.4f", r, half_width) + "\"";
}

// ---- Person proportions -------------------------------------------------------------------
// Heights above the floor of a standing person (m), all ∝ stature for adults.
struct Plan {
  double height;
  double hip_z, leg_dy, leg_r;                   // hip joints, leg radius
  double torso_z, torso_hx, torso_hy, torso_hz;  // torso centre and half-sizes
  double head_z, head_r;
  double shoulder_y, shoulder_z, arm_len, arm_r;
};

// Adult: Tilley (see body.h) for a 1.75 m person, scaled with stature. The head (0.22 m +
// hair) is ≈ 1/7.5 of stature, the artists' adult canon.
Plan AdultPlan(double height_m) {
  const double s = height_m / kReferenceHeight_m;
  return {height_m,   0.90 * s,  0.09 * s,  0.075 * s, 1.20 * s,  0.12 * s, 0.19 * s,
          0.32 * s,   1.635 * s, 0.11 * s,  0.225 * s, 1.42 * s,  0.64 * s, 0.05 * s};
}

// Child (stature 1.0–1.55 m): a larger head and shorter legs for the stature. Head height
// (chin to crown) ≈ 1/5.5 of stature at 1.0 m (age ≈ 4) falling to ≈ 1/6.8 at 1.55 m (age
// ≈ 12), against ≈ 1/7.5 for adults; hip (trochanter) height ≈ 0.47 H at 1.0 m rising to
// ≈ 0.505 H at 1.55 m, against 0.514 H for adults (Snyder et al. 1977, "Anthropometry of
// infants, children and youths to age 18", UM-HSRI; the head ratios are the classic
// proportion canons, e.g. Bogin 1999 "Patterns of Human Growth" fig. 3.1).
Plan ChildPlan(double height_m) {
  const double H = height_m;
  const double t = std::clamp((H - 1.0) / 0.55, 0.0, 1.0);
  const double head_height = H / (5.5 + 1.3 * t);
  Plan p;
  p.height = H;
  p.head_r = 0.47 * head_height;  // the adult ratio: r 0.11 m for a 0.233 m head
  p.head_z = H - 1.045 * p.head_r;
  p.hip_z = (0.47 + 0.035 * t) * H;
  p.leg_dy = 0.05 * H;
  p.leg_r = 0.045 * H;
  const double torso_bottom = p.hip_z - 0.012 * H;
  const double torso_top = p.head_z - 0.95 * p.head_r;
  p.torso_z = 0.5 * (torso_bottom + torso_top);
  p.torso_hz = 0.5 * (torso_top - torso_bottom);
  p.torso_hx = 0.07 * H;
  p.torso_hy = 0.105 * H;
  p.shoulder_y = 0.122 * H;
  p.shoulder_z = torso_top - 0.05 * H;
  p.arm_len = 0.35 * H;
  p.arm_r = 0.03 * H;
  return p;
}

// Rotation by `lean` (forward, about y) of the point `h` above the hip, seen from the hip.
Vector3d Lean(double x0, double hip_z, double y, double h, double lean) {
  return {x0 + h * std::sin(lean), y, hip_z + h * std::cos(lean)};
}

// Head and hair of a person whose head centre is `c`: hair is a flattened cap slightly larger
// than the head, set back and up so that the face stays bare.
std::string HeadMjcf(const std::string& n, const std::string& who, const Vector3d& c, double r,
                     const Appearance& look) {
  std::string x = Geom(n, who + "head", Format("type=\"sphere\" pos=\"%s\" size=\"%.4f\"",
                                              V(c).c_str(), r),
                       "rgba=\"" + Rgba(look.skin_rgb) + "\"");
  x += Geom(n, who + "hair",
            Ellipsoid(c + Vector3d(-0.136 * r, 0, 0.18 * r), {1.07 * r, 1.04 * r, 0.86 * r}),
            "rgba=\"" + Rgba(look.hair_rgb) + "\"");
  return x;
}

// A hinged limb hanging from `pivot` (its body is rotated so that local −z points along
// `down`), length `len`; positive angles swing it backwards.
std::string HingedLimb(const std::string& n, const std::string& part, const std::string& joint,
                       const Vector3d& pivot, const Vector3d& down, double len, double r,
                       const std::string& look, const std::string& extra = "") {
  std::string orient;
  if ((down - Vector3d(0, 0, -1)).norm() > 1e-9) orient = " zaxis=\"" + V(-down.normalized()) + "\"";
  return Format(
      "  <body name=\"%s_%s\" pos=\"%s\"%s><joint name=\"%s_%s\" type=\"hinge\" "
      "axis=\"0 1 0\"/>\n  %s%s  </body>\n",
      n.c_str(), part.c_str(), V(pivot).c_str(), orient.c_str(), n.c_str(), joint.c_str(),
      Geom(n, part, Cloth(Vector3d::Zero(), {0, 0, -len}, r, r), look).c_str(),
      extra.c_str());
}

enum class Arms { kSwing, kToHands, kCrutches };

// A standing or walking person at x0 with 2 hip joints (legs), then, with Arms::kSwing, 2
// shoulder joints; Arms::kToHands: arms held still reaching `hand_l`/`hand_r` (mirrored in y);
// Arms::kCrutches: 2 shoulder joints carrying forearm crutches.
std::string WalkerMjcf(const std::string& n, const std::string& who, const Plan& p,
                       const Appearance& look, double x0, double lean, Arms arms,
                       const Vector3d& hand_l = Vector3d::Zero()) {
  const std::string shirt = Cloth(look.shirt_rgb, look.pattern);
  const std::string trousers = Cloth(look.trousers_rgb, look.pattern);
  std::string x;
  // Torso and head lean forward about the hips; the legs hang from the hips.
  const Vector3d torso = Lean(x0, p.hip_z, 0, p.torso_z - p.hip_z, lean);
  const Vector3d up(std::sin(lean), 0, std::cos(lean));
  x += Geom(n, who + "torso",
            Cloth(torso - p.torso_hz * up, torso + p.torso_hz * up, p.torso_hy, p.torso_hx),
            shirt);
  x += HeadMjcf(n, who, Lean(x0, p.hip_z, 0, p.head_z - p.hip_z, 0.6 * lean), p.head_r, look);
  const double leg_len = p.hip_z + 0.01 * p.height;
  for (int side : {1, -1}) {
    const char* lr = side > 0 ? "l" : "r";
    x += HingedLimb(n, who + "leg_" + lr, who + "hip_" + lr, {x0, side * p.leg_dy, p.hip_z},
                    {0, 0, -1}, leg_len, p.leg_r, trousers);
  }
  for (int side : {1, -1}) {
    const char* lr = side > 0 ? "l" : "r";
    const Vector3d shoulder = Lean(x0, p.hip_z, side * p.shoulder_y, p.shoulder_z - p.hip_z, lean);
    if (arms == Arms::kSwing) {
      x += HingedLimb(n, who + "arm_" + lr, who + "shoulder_" + lr, shoulder, {0, 0, -1},
                      p.arm_len, p.arm_r, shirt);
    } else if (arms == Arms::kToHands) {
      const Vector3d hand(hand_l.x(), side * hand_l.y(), hand_l.z());
      x += Geom(n, who + "arm_" + lr, Cloth(shoulder, hand, p.arm_r, p.arm_r), shirt);
    } else {
      // Forearm crutch: the arm hangs straight to the grip at wrist height, the crutch's tube
      // runs from the forearm cuff (below the elbow) to a tip on the floor 0.15 m ahead and
      // 0.03 m outside the shoulder.
      const Vector3d tip(x0 + 0.15, side * (p.shoulder_y + 0.03), 0.0);
      const Vector3d down = tip - shoulder;
      const double chain = down.norm();
      std::string crutch =
          Geom(n, who + "crutch_" + lr,
               Tube({0, 0, -0.55 * p.arm_len}, {0, 0, -chain}, 0.011), kMetal);
      crutch += Geom(n, who + "grip_" + lr,
                     Box({0.045, 0, -p.arm_len}, {0.05, 0.013, 0.013}), kBlack);
      x += HingedLimb(n, who + "arm_" + lr, who + "crutch_" + lr, shoulder, down, p.arm_len,
                      p.arm_r, shirt, crutch);
    }
  }
  return x;
}

// ---- Posed people (AgentSpec::pose; docs/poses.md) -----------------------------------------
// A person in a pose other than upright gets an articulated body: the whole body tilts about the
// feet (leaning), the pelvis slides forward/back and down (sitting, crouching), each leg bends at
// hip and knee, the torso (with head and arms) bends at the hips, each arm swings and lifts
// sideways. Joints in qpos order:
enum PosedJoint {
  kTilt, kShiftX, kDrop, kHipL, kKneeL, kHipR, kKneeR, kWaist, kShoulderL, kAbductL, kShoulderR,
  kAbductR, kPosedJointCount
};
constexpr const char* kPosedJointNames[kPosedJointCount] = {
    "tilt", "shift", "drop", "hip_l", "knee_l", "hip_r", "knee_r", "waist", "shoulder_l",
    "abduct_l", "shoulder_r", "abduct_r"};

// MuJoCo wants mass on a body with joints; the tilt and pelvis bodies carry no geom of their
// own (kinematic: the mass plays no part).
constexpr const char* kJointOnly = "<inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"0.01 0.01 0.01\"/>";

// Knee height ≈ 0.285 H (Tilley): the thigh runs from the hip to it, the shin on to the floor.
double ThighLength(const Plan& p) { return p.hip_z - 0.285 * p.height; }
double ShinLength(const Plan& p) { return 0.285 * p.height + 0.01 * p.height; }

std::string JointXml(const std::string& n, PosedJoint j, const char* type, const char* axis) {
  return Format("<joint name=\"%s_%s\" type=\"%s\" axis=\"%s\"/>", n.c_str(), kPosedJointNames[j],
                type, axis);
}

// The carried things, in the torso's frame (origin at the hips).
std::string CarriedMjcf(const std::string& n, const Plan& p, Pose pose) {
  if (pose != Pose::kCarryingBox) return "";
  // A 0.40 × 0.40 × 0.30 m carton held against the belly between the hands.
  const double shoulder = p.shoulder_z - p.hip_z;
  return Geom(n, "box", Box({0.30 * p.height / kReferenceHeight_m, 0, shoulder - 0.40 * p.height / kReferenceHeight_m},
                            {0.15, 0.20, 0.15}),
              "rgba=\"0.62 0.47 0.30 1\"");
}

std::string PosedArmMjcf(const std::string& n, const Plan& p, int side, Pose pose,
                         const std::string& shirt) {
  const char* lr = side > 0 ? "l" : "r";
  const Vector3d shoulder(0, side * p.shoulder_y, p.shoulder_z - p.hip_z);
  std::string extra;
  if (pose == Pose::kCarryingBag && side < 0)  // a shopping bag hanging from the right hand
    extra = Geom(n, "bag", Box({0, -0.01, -p.arm_len - 0.13}, {0.16, 0.05, 0.15}),
                 "rgba=\"0.70 0.12 0.10 1\"");
  return Format("  <body name=\"%s_arm_%s\" pos=\"%s\">%s%s\n  %s%s  </body>\n", n.c_str(), lr,
                V(shoulder).c_str(),
                JointXml(n, side > 0 ? kShoulderL : kShoulderR, "hinge", "0 1 0").c_str(),
                JointXml(n, side > 0 ? kAbductL : kAbductR, "hinge", "1 0 0").c_str(),
                Geom(n, std::string("arm_") + lr,
                     Cloth(Vector3d::Zero(), {0, 0, -p.arm_len}, p.arm_r, p.arm_r), shirt)
                    .c_str(),
                extra.c_str());
}

std::string PosedMjcf(const std::string& n, const Plan& p, const Appearance& look, Pose pose) {
  const std::string shirt = Cloth(look.shirt_rgb, look.pattern);
  const std::string trousers = Cloth(look.trousers_rgb, look.pattern);
  const double thigh = ThighLength(p), shin = ShinLength(p);
  std::string legs;
  for (int side : {1, -1}) {
    const char* lr = side > 0 ? "l" : "r";
    legs += Format(
        "  <body name=\"%s_leg_%s\" pos=\"0 %.4f 0\">%s\n  %s"
        "  <body name=\"%s_shin_%s\" pos=\"0 0 %.4f\">%s\n  %s  </body>\n  </body>\n",
        n.c_str(), lr, side * p.leg_dy, JointXml(n, side > 0 ? kHipL : kHipR, "hinge", "0 1 0").c_str(),
        Geom(n, std::string("thigh_") + lr, Cloth({0, 0, 0.02}, {0, 0, -thigh - 0.03}, p.leg_r, p.leg_r),
             trousers)
            .c_str(),
        n.c_str(), lr, -thigh, JointXml(n, side > 0 ? kKneeL : kKneeR, "hinge", "0 1 0").c_str(),
        Geom(n, std::string("shin_") + lr, Cloth({0, 0, 0.03}, {0, 0, -shin}, 0.9 * p.leg_r, 0.9 * p.leg_r),
             trousers)
            .c_str());
  }
  std::string torso = Geom(n, "torso",
                           Cloth({0, 0, p.torso_z - p.torso_hz - p.hip_z},
                                 {0, 0, p.torso_z + p.torso_hz - p.hip_z}, p.torso_hy, p.torso_hx),
                           shirt);
  torso += HeadMjcf(n, "", {0, 0, p.head_z - p.hip_z}, p.head_r, look);
  for (int side : {1, -1}) torso += PosedArmMjcf(n, p, side, pose, shirt);
  torso += CarriedMjcf(n, p, pose);
  return Format(
      "  <body name=\"%s_tilt\">%s%s\n  <body name=\"%s_pelvis\" pos=\"0 0 %.4f\">%s%s%s\n%s"
      "  <body name=\"%s_torso\">%s\n%s  </body>\n  </body>\n  </body>\n",
      n.c_str(), kJointOnly, JointXml(n, kTilt, "hinge", "0 1 0").c_str(), n.c_str(), p.hip_z, kJointOnly,
      JointXml(n, kShiftX, "slide", "1 0 0").c_str(), JointXml(n, kDrop, "slide", "0 0 1").c_str(),
      legs.c_str(), n.c_str(), JointXml(n, kWaist, "hinge", "0 1 0").c_str(), torso.c_str());
}

bool HasPosedBody(const AgentSpec& spec) { return spec.pose != Pose::kUpright; }


// Popliteal height (floor to the underside of the knee, seated) ≈ 0.25 H (Tilley); the
// wheelchair's footrest is set to it, as it is for a real user.
double FootrestZ(double height_m) { return std::clamp(kSeatTop_m - 0.245 * height_m + 0.03, 0.05, 0.20); }

// Seated person in a wheelchair whose mid-point is at cx (stature height_m). Arms::kSwing:
// shoulder hinges (2 joints) with the hands on the push rims; otherwise arms rest on the thighs.
std::string SeatedMjcf(const std::string& n, const std::string& who, double height_m,
                       const Appearance& look, double cx, bool pushes) {
  const double s = height_m / kReferenceHeight_m;
  const std::string shirt = Cloth(look.shirt_rgb, look.pattern);
  const std::string trousers = Cloth(look.trousers_rgb, look.pattern);
  const double base = kSeatTop_m + 0.02;  // torso bottom
  const double back = cx - 0.25;          // backrest
  const double tx = back + 0.125 * s;
  std::string x;
  const Vector3d up(-std::sin(0.06), 0, std::cos(0.06));  // reclined on the backrest
  const Vector3d torso(tx, 0, base + 0.32 * s);
  x += Geom(n, who + "torso", Cloth(torso - 0.32 * s * up, torso + 0.32 * s * up, 0.19 * s, 0.12 * s),
            shirt);
  x += HeadMjcf(n, who, {tx - 0.01, 0, base + 0.755 * s}, 0.11 * s, look);
  // Thighs horizontal (buttock–knee 0.343 H, Tilley), shins down to the footrest.
  const double knee_x = std::min(back + 0.03 + 0.343 * height_m, cx + 0.42);
  const double thigh_r = 0.075 * s;
  const double thigh_z = kSeatTop_m + thigh_r;
  const double foot_z = FootrestZ(height_m) + 0.01;
  for (int side : {1, -1}) {
    const char* lr = side > 0 ? "l" : "r";
    const double y = side * 0.095 * s;
    x += Geom(n, who + "thigh_" + lr,
              Cloth({back + 0.03, y, thigh_z}, {knee_x, y, thigh_z}, 0.08 * s, thigh_r), trousers);
    x += Geom(n, who + "shin_" + lr,
              Cloth({knee_x - 0.04 * s, y, thigh_z}, {knee_x, y, foot_z}, 0.06 * s, 0.06 * s),
              trousers);
  }
  const double shoulder_z = base + 0.54 * s;
  for (int side : {1, -1}) {
    const char* lr = side > 0 ? "l" : "r";
    const Vector3d shoulder(tx - 0.02 * s, side * 0.225 * s, shoulder_z);
    if (pushes) {
      // The straight arm reaches the push rim (radius 0.27 m) ≈ 60° ahead of its top.
      const Vector3d axle(cx + kRearAxleX_m, side * (kRearWheelY_m + 0.02), kRearWheelRadius_m);
      const double len = 0.64 * s;
      // Angle on the rim where the arm of length `len` meets it (scan: cheap and robust).
      Vector3d hand = axle + Vector3d(0, 0, 0.27);
      for (double a = 0.0; a < 1.6; a += 0.01) {
        hand = axle + 0.27 * Vector3d(std::sin(a), 0, std::cos(a));
        if ((hand - shoulder).norm() >= len) break;
      }
      x += HingedLimb(n, who + "arm_" + lr, who + "shoulder_" + lr, shoulder, hand - shoulder,
                      len, 0.05 * s, shirt);
    } else {
      // Upper arm down beside the torso, forearm forward along the thigh.
      const Vector3d elbow(shoulder.x() + 0.03 * s, side * 0.21 * s, shoulder_z - 0.30 * s);
      const Vector3d hand(elbow.x() + 0.27 * s, side * 0.16 * s, thigh_z + 0.09 * s);
      x += Geom(n, who + "arm_" + lr, Cloth(shoulder, elbow, 0.05 * s, 0.05 * s), shirt);
      x += Geom(n, who + "forearm_" + lr, Cloth(elbow, hand, 0.045 * s, 0.045 * s), shirt);
    }
  }
  return x;
}

// Manual wheelchair with its mid-point at cx: rear wheels hinged on their axles (2 joints,
// wheel_l then wheel_r); each wheel shows two crossed spoke bars so that its turning is seen.
std::string WheelchairMjcf(const std::string& n, double cx, double height_m) {
  std::string x;
  for (int side : {1, -1}) {
    const char* lr = side > 0 ? "l" : "r";
    const Vector3d axle(cx + kRearAxleX_m, side * kRearWheelY_m, kRearWheelRadius_m);
    const double out = side * 0.019;  // outer face of the tyre, where rim and spokes show
    std::string parts;
    parts += Geom(n, std::string("tyre_") + lr, Disc({0, 0, 0}, kRearWheelRadius_m, 0.016),
                  kBlack);
    parts += Geom(n, std::string("rim_") + lr, Disc({0, out, 0}, 0.265, 0.004), kMetal);
    parts += Geom(n, std::string("spokes_") + lr + "1",
                  Box({0, 1.2 * out, 0}, {0.25, 0.004, 0.016}), kBlack);
    parts += Geom(n, std::string("spokes_") + lr + "2",
                  Box({0, 1.2 * out, 0}, {0.016, 0.004, 0.25}), kBlack);
    x += Format(
        "  <body name=\"%s_wheel_%s\" pos=\"%s\"><joint name=\"%s_wheel_%s\" type=\"hinge\" "
        "axis=\"0 1 0\"/>\n%s  </body>\n",
        n.c_str(), lr, V(axle).c_str(), n.c_str(), lr, parts.c_str());
  }
  const double rail_y = 0.245;
  const double front = cx + 0.42;  // casters
  for (int side : {1, -1}) {
    const char* lr = side > 0 ? "l" : "r";
    const double y = side * rail_y;
    x += Geom(n, std::string("caster_") + lr,
              Disc({front, side * 0.24, kCasterRadius_m}, kCasterRadius_m, 0.015), kBlack);
    // Front post from the caster fork to the seat, side rail under the armrest, rear post
    // (backrest cane) rising to the push handle.
    x += Geom(n, std::string("fork_") + lr,
              Tube({front, y, kCasterRadius_m}, {front - 0.04, y, 0.47}, 0.012), kMetal);
    x += Geom(n, std::string("rail_") + lr,
              Tube({cx - 0.27, y, 0.47}, {front - 0.04, y, 0.47}, 0.012), kMetal);
    x += Geom(n, std::string("cane_") + lr,
              Tube({cx - 0.26, y, 0.30}, {cx - 0.30, y, kHandleHeight_m}, 0.012), kMetal);
    x += Geom(n, std::string("handle_") + lr,
              Tube({cx - 0.30, y, kHandleHeight_m}, {cx + kHandleBackX_m, y, kHandleHeight_m},
                   0.016),
              kBlack);
  }
  x += Geom(n, "seat", Box({cx - 0.02, 0, kSeatTop_m - 0.025}, {0.24, 0.23, 0.025}), kFabric);
  x += Geom(n, "backrest", Box({cx - 0.28, 0, 0.73}, {0.015, 0.235, 0.19}, -0.08), kFabric);
  x += Geom(n, "footrest",
            Box({cx + 0.38, 0, FootrestZ(height_m) - 0.01}, {0.07, 0.17, 0.01}), kBlack);
  return x;
}

// Rollator ahead of its walker: side frames (front leg, rear post), handles, a cross bar and
// four small wheels; handles at the walker's wrist height (≈ 0.485 H), adjustable 0.75–0.95 m.
double FrameHandleZ(double height_m) { return std::clamp(0.485 * height_m, 0.75, 0.95); }
constexpr double kFrameGripX_m = 0.05;
constexpr double kFrameGripY_m = 0.25;

std::string WalkingFrameMjcf(const std::string& n, double height_m) {
  const double h = FrameHandleZ(height_m);
  const double r = 0.065;  // wheel radius
  const double rear = 0.07, front = 0.45, y = 0.27;
  std::string x;
  for (int side : {1, -1}) {
    const char* lr = side > 0 ? "l" : "r";
    x += Geom(n, std::string("frame_post_") + lr,
              Tube({rear, side * y, r}, {rear + 0.04, side * y, h}, 0.013), kMetal);
    x += Geom(n, std::string("frame_leg_") + lr,
              Tube({front, side * y, r}, {rear + 0.07, side * y, h - 0.06}, 0.013), kMetal);
    x += Geom(n, std::string("frame_grip_") + lr,
              Tube({rear + 0.06, side * y, h}, {kFrameGripX_m - 0.05, side * kFrameGripY_m, h},
                   0.018),
              kBlack);
    x += Geom(n, std::string("frame_wheel_front_") + lr, Disc({front, side * y, r}, r, 0.014),
              kBlack);
    x += Geom(n, std::string("frame_wheel_rear_") + lr, Disc({rear, side * y, r}, r, 0.014),
              kBlack);
  }
  x += Geom(n, "frame_bar", Tube({0.22, y, 0.52}, {0.22, -y, 0.52}, 0.013), kMetal);
  x += Geom(n, "frame_seat", Box({0.24, 0, 0.55}, {0.12, 0.24, 0.012}), kFabric);
  return x;
}

// Legs swing ±0.45 rad at 1.3 m/s (sagittal hip range in normal gait, Winter 1991), arms
// counter-swing at half that; amplitudes scale with speed, zero when standing.
double Amplitude(double speed_mps, double reference_mps) {
  return std::clamp(speed_mps / reference_mps, 0.0, 1.3);
}

void WalkingLegs(double speed_mps, double phase_rad, double* angles_out) {
  const double leg = 0.45 * Amplitude(speed_mps, 1.3) * std::sin(phase_rad);
  angles_out[0] = leg;   // hip_l
  angles_out[1] = -leg;  // hip_r
}

void WalkingAngles(double speed_mps, double phase_rad, double* angles_out) {
  WalkingLegs(speed_mps, phase_rad, angles_out);
  const double arm = 0.22 * Amplitude(speed_mps, 1.3) * std::sin(phase_rad);
  angles_out[2] = -arm;  // shoulder_l swings against the left leg
  angles_out[3] = arm;   // shoulder_r
}

Plan PlanOf(const AgentSpec& spec);

// Feet on the floor: the pelvis's slide down (≤ 0) and back (x) that put the lower foot of legs
// bent at (hip, knee) where the straight legs put it, under the hips. Leg vectors: a hinge angle
// θ about y turns the hanging direction (0, 0, −1) into (−sin θ, 0, −cos θ).
struct FeetOffset {
  double drop_m = 0, shift_m = 0;
};
FeetOffset FeetOnTheFloor(const Plan& p, double hip_rad, double knee_rad) {
  const double thigh = ThighLength(p), shin = ShinLength(p);
  const double foot_x = -thigh * std::sin(hip_rad) - shin * std::sin(hip_rad + knee_rad);
  const double foot_z = -thigh * std::cos(hip_rad) - shin * std::cos(hip_rad + knee_rad);
  return {-(thigh + shin) - foot_z, -foot_x};
}

// The pose's joint angles (PosedJoint order). Static poses hold still; waving and talking move
// the arm with time; the others walk their legs when the person moves.
void PosedAngles(const AgentSpec& spec, const AgentState& state, double time_s, double* q) {
  const Plan p = PlanOf(spec);
  std::fill(q, q + kPosedJointCount, 0.0);
  const double v = state.speed_mps, phase = state.gait_phase_rad;
  const double legs = 0.45 * Amplitude(v, 1.3) * std::sin(phase);
  q[kHipL] = legs, q[kHipR] = -legs;
  const double arms = 0.22 * Amplitude(v, 1.3) * std::sin(phase);
  q[kShoulderL] = -arms, q[kShoulderR] = arms;
  // A per-person phase, so that a group does not gesture in step.
  const double own = 0.7 * (spec.id % 9);
  auto bend_legs = [&](double hip, double knee) {
    q[kHipL] = q[kHipR] = hip;
    q[kKneeL] = q[kKneeR] = knee;
    const FeetOffset f = FeetOnTheFloor(p, hip, knee);
    q[kDrop] = f.drop_m, q[kShiftX] = f.shift_m;
  };
  switch (spec.pose) {
    case Pose::kUpright:
      return;
    case Pose::kRunning: {
      // Running: hip range ≈ ±0.7 rad, the swinging knee flexed up to ≈ 1.6 rad, trunk
      // forward ≈ 0.15 rad, arms bent and swinging ±0.5 rad (Novacheck 1998, Gait & Posture 7).
      const double a = std::min(1.0, v / 3.0);
      q[kHipL] = 0.7 * a * std::sin(phase), q[kHipR] = -q[kHipL];
      q[kKneeL] = 1.6 * a * std::max(0.0, std::sin(phase + 0.5 * M_PI));
      q[kKneeR] = 1.6 * a * std::max(0.0, -std::sin(phase + 0.5 * M_PI));
      q[kWaist] = 0.15 * a;
      q[kShoulderL] = -0.5 * a * std::sin(phase) - 0.3 * a, q[kShoulderR] = 0.5 * a * std::sin(phase) - 0.3 * a;
      return;
    }
    case Pose::kBending:
      // Picking something up from the floor: trunk ≈ 70° forward, knees a little bent, the hips
      // back over the heels, arms hanging towards the floor.
      bend_legs(-0.15, 0.35);
      q[kWaist] = 1.2;
      q[kShoulderL] = q[kShoulderR] = -1.2 - 0.25;
      return;
    case Pose::kLeaning:
      // The whole body ≈ 11° back against a wall behind, one foot crossed forward.
      q[kTilt] = -0.20;
      q[kHipL] = -0.15, q[kKneeL] = 0.15;
      q[kShoulderL] = q[kShoulderR] = 0.20;
      return;
    case Pose::kSitting: {
      // Thighs level on the seat, shins down to the floor (forward where the seat is low), the
      // pelvis over the seat, 0.15 m behind the footprint centre; hands on the thighs.
      const double knee_z = spec.seat_height_m + p.leg_r;
      const double shin = ShinLength(p);
      const double shin_rad = -std::acos(std::clamp((knee_z - 0.01) / shin, 0.0, 1.0));
      q[kHipL] = q[kHipR] = -0.5 * M_PI;
      q[kKneeL] = q[kKneeR] = shin_rad + 0.5 * M_PI;
      q[kDrop] = knee_z - p.hip_z;
      q[kShiftX] = -kSeatBehind_m;
      q[kWaist] = -0.05;
      q[kShoulderL] = q[kShoulderR] = -0.55;
      return;
    }
    case Pose::kCrouching:
      // A full squat: thighs up past level, shins forward, trunk forward, forearms on the knees.
      bend_legs(-1.9, 2.3);
      q[kWaist] = 0.5;
      q[kShoulderL] = q[kShoulderR] = -1.4;
      return;
    case Pose::kHandsUp:
      q[kAbductL] = 2.8, q[kAbductR] = -2.8;
      q[kShoulderL] = q[kShoulderR] = -0.2;
      return;
    case Pose::kWaving:
      // The right arm up and out, waving ±0.35 rad at 2 Hz.
      q[kAbductR] = -2.4 - 0.35 * std::sin(2.0 * M_PI * 2.0 * time_s + own);
      q[kShoulderR] = -0.2;
      return;
    case Pose::kCarryingBox:
      q[kShoulderL] = q[kShoulderR] = -0.7;
      q[kAbductL] = -0.05, q[kAbductR] = 0.05;
      return;
    case Pose::kCarryingBag:
      q[kShoulderR] = 0.0;
      q[kAbductR] = -0.12;  // the bag held clear of the leg
      return;
    case Pose::kTalking:
      // Gesturing with the right hand, ≈ 0.7 Hz.
      q[kShoulderR] = -0.55 - 0.25 * std::sin(2.0 * M_PI * 0.7 * time_s + own);
      q[kAbductR] = -0.15;
      return;
    case Pose::kTouching:
      // The right arm round the shoulder of a person 0.5–0.6 m to the right.
      q[kAbductR] = -1.3;
      q[kShoulderR] = 0.25;
      return;
  }
}

Plan PlanOf(const AgentSpec& spec) {
  return spec.kind == AgentKind::kChild ? ChildPlan(spec.height_m) : AdultPlan(spec.height_m);
}

double LeanedHeight(const Plan& p, double z, double lean) {
  return p.hip_z + (z - p.hip_z) * std::cos(lean);
}

}  // namespace

double RearWheelRadius() { return kRearWheelRadius_m; }

std::string BodyAssetsMjcf() {
  // Grey-scale patterns; each clothing geom's rgba tints them (MuJoCo modulates the texture by
  // the geom colour). Two materials shared by all agents.
  return "<texture name=\"cloth_checks_tex\" type=\"2d\" builtin=\"checker\" width=\"32\" "
         "height=\"32\" rgb1=\"1 1 1\" rgb2=\"0.45 0.45 0.45\"/>\n"
         "<texture name=\"cloth_speckle_tex\" type=\"cube\" builtin=\"flat\" mark=\"random\" "
         "random=\"0.3\" width=\"64\" height=\"64\" rgb1=\"1 1 1\" markrgb=\"0.3 0.3 0.3\"/>\n"
         "<material name=\"cloth_checks\" texture=\"cloth_checks_tex\" texrepeat=\"14 14\" "
         "texuniform=\"true\"/>\n"
         "<material name=\"cloth_speckle\" texture=\"cloth_speckle_tex\" texrepeat=\"3 3\" "
         "texuniform=\"true\"/>\n"
         "<material name=\"aid_metal\" rgba=\"0.62 0.63 0.66 1\" specular=\"0.6\" "
         "shininess=\"0.6\"/>\n"
         "<material name=\"aid_black\" rgba=\"0.05 0.05 0.06 1\"/>\n"
         "<material name=\"aid_fabric\" rgba=\"0.13 0.14 0.18 1\"/>\n";
}

std::string AgentBodyMjcf(const AgentSpec& spec) {
  const std::string n = "agent" + std::to_string(spec.id);
  std::string x = Format("<body name=\"%s\" mocap=\"true\">\n", n.c_str());
  switch (spec.kind) {
    case AgentKind::kPerson:
    case AgentKind::kChild:
    case AgentKind::kStanding:
      x += HasPosedBody(spec) ? PosedMjcf(n, PlanOf(spec), spec.appearance, spec.pose)
                              : WalkerMjcf(n, "", PlanOf(spec), spec.appearance, 0.0, 0.0, Arms::kSwing);
      break;
    case AgentKind::kWheelchair:
      x += WheelchairMjcf(n, 0.0, spec.height_m);
      x += SeatedMjcf(n, "", spec.height_m, spec.appearance, 0.0, true);
      break;
    case AgentKind::kPushWheelchair:
      x += WheelchairMjcf(n, kPushChairX_m, spec.second_height_m);
      x += WalkerMjcf(n, "", AdultPlan(spec.height_m), spec.appearance, kPusherX_m,
                      kPusherLean_rad, Arms::kToHands,
                      {kPushChairX_m + kHandleBackX_m + 0.03, 0.245, kHandleHeight_m});
      x += SeatedMjcf(n, "seated_", spec.second_height_m, spec.second_appearance, kPushChairX_m,
                      false);
      break;
    case AgentKind::kCrutches:
      x += WalkerMjcf(n, "", AdultPlan(spec.height_m), spec.appearance, 0.0, 0.05,
                      Arms::kCrutches);
      break;
    case AgentKind::kWalkingFrame:
      x += WalkingFrameMjcf(n, spec.height_m);
      x += WalkerMjcf(n, "", AdultPlan(spec.height_m), spec.appearance, kFrameWalkerX_m,
                      kFrameLean_rad, Arms::kToHands,
                      {kFrameGripX_m, kFrameGripY_m, FrameHandleZ(spec.height_m) + 0.02});
      break;
  }
  x += "</body>\n";
  return x;
}

int JointCount(const AgentSpec& spec) {
  if (HasPosedBody(spec)) return kPosedJointCount;
  switch (spec.kind) {
    case AgentKind::kPerson:
    case AgentKind::kChild:
    case AgentKind::kStanding:
      return 4;  // hip_l, hip_r, shoulder_l, shoulder_r
    case AgentKind::kWheelchair:
      return 4;  // wheel_l, wheel_r, shoulder_l, shoulder_r
    case AgentKind::kPushWheelchair:
      return 4;  // wheel_l, wheel_r, hip_l, hip_r (the pusher)
    case AgentKind::kCrutches:
      return 4;  // hip_l, hip_r, crutch_l, crutch_r
    case AgentKind::kWalkingFrame:
      return 2;  // hip_l, hip_r
  }
  return 4;
}

void PoseJoints(const AgentSpec& spec, const AgentState& state, double time_s, double* angles_out) {
  if (HasPosedBody(spec)) return PosedAngles(spec, state, time_s, angles_out);
  const double v = state.speed_mps, phase = state.gait_phase_rad;
  switch (spec.kind) {
    case AgentKind::kPerson:
    case AgentKind::kChild:
      WalkingAngles(v, phase, angles_out);
      return;
    case AgentKind::kStanding:
      WalkingAngles(0.0, phase, angles_out);  // turns on the spot, never steps
      return;
    case AgentKind::kWheelchair: {
      // Rolling forward along +x turns the wheels about +y: angle = distance / radius.
      angles_out[0] = angles_out[1] = state.odometer_m / kRearWheelRadius_m;
      // Both arms push together, ±0.35 rad about the hand-on-rim pose, once per cycle
      // (hands forward = negative angle).
      const double push = -0.35 * Amplitude(v, 1.0) * std::sin(phase);
      angles_out[2] = angles_out[3] = push;
      return;
    }
    case AgentKind::kPushWheelchair:
      angles_out[0] = angles_out[1] = state.odometer_m / kRearWheelRadius_m;
      WalkingLegs(v, phase, angles_out + 2);
      return;
    case AgentKind::kCrutches: {
      // Swing-through crutch gait: both crutches advance together while the legs bear the
      // weight, then both legs swing through past the planted crutches (Physiopedia, "Crutch
      // gait patterns"; O'Sullivan & Schmitz, Physical Rehabilitation, ch. 11). Legs together,
      // in antiphase with the crutches; amplitudes for 0.8 m/s.
      const double a = Amplitude(v, 0.8);
      const double legs = 0.35 * a * std::sin(phase);
      const double crutches = -0.28 * a * std::sin(phase);
      angles_out[0] = angles_out[1] = legs;
      angles_out[2] = angles_out[3] = crutches;
      return;
    }
    case AgentKind::kWalkingFrame:
      // Short steps behind the frame: the normal gait's legs at a third less amplitude.
      WalkingLegs(0.67 * v, phase, angles_out);
      return;
  }
}

double GaitCycleLength(const AgentSpec& spec) {
  switch (spec.kind) {
    case AgentKind::kWheelchair:
      // One push per ≈ 1 m: push frequency ≈ 1 Hz at ≈ 1 m/s (van der Woude et al. 2001,
      // "Biomechanics and physiology in active manual wheelchair propulsion").
      return 1.0;
    case AgentKind::kCrutches:
      return 0.6 * spec.height_m;  // one swing-through stride ≈ 1.05 m at 1.75 m
    case AgentKind::kWalkingFrame:
      return 2.0 * 0.30 * spec.height_m;  // short steps behind the frame
    default:
      // Running strides ≈ 1.6 × the walking ones (Novacheck 1998).
      return (spec.pose == Pose::kRunning ? 1.6 : 1.0) * 2.0 * 0.415 * spec.height_m;  // the pusher, too
  }
}

std::string_view PoseLabel(const AgentSpec& spec, bool moving, bool seated_person) {
  if (seated_person) return "seated_wheelchair";
  switch (spec.kind) {
    case AgentKind::kWheelchair:
      return "seated_wheelchair";
    case AgentKind::kCrutches:
      return "crutches";
    case AgentKind::kWalkingFrame:
      return "walking_frame";
    default:
      break;
  }
  if (spec.pose != Pose::kUpright) return PoseName(spec.pose);
  return moving ? "walking" : "standing";
}

Eigen::Vector2d SeatPoint_W(const AgentSpec& spec) {
  const double f = spec.facing_deg * M_PI / 180.0;
  return spec.path_m.front() - kSeatBehind_m * Eigen::Vector2d(std::cos(f), std::sin(f));
}

double HeadHeight(const AgentSpec& spec) {
  switch (spec.kind) {
    case AgentKind::kWheelchair:
      return kSeatTop_m + 0.02 + 0.755 * spec.height_m / kReferenceHeight_m;
    case AgentKind::kPushWheelchair: {
      const Plan p = AdultPlan(spec.height_m);
      return LeanedHeight(p, p.head_z, 0.6 * kPusherLean_rad);
    }
    case AgentKind::kWalkingFrame: {
      const Plan p = AdultPlan(spec.height_m);
      return LeanedHeight(p, p.head_z, 0.6 * kFrameLean_rad);
    }
    default:
      return PlanOf(spec).head_z;
  }
}

double TopHeight(const AgentSpec& spec) {
  const double s = spec.height_m / kReferenceHeight_m;
  switch (spec.kind) {
    case AgentKind::kWheelchair:
      return std::max(HeadHeight(spec) + 0.115 * s, kHandleHeight_m + 0.016);
    case AgentKind::kPushWheelchair:
    case AgentKind::kWalkingFrame: {
      const Plan p = AdultPlan(spec.height_m);
      return HeadHeight(spec) + 1.045 * p.head_r;
    }
    default:
      return spec.height_m;
  }
}

double CentroidHeight(const AgentSpec& spec) { return 0.5 * TopHeight(spec); }

}  // namespace crowdbench::crowds
