// Body plans of every agent kind: the model loads, the shape fits the kind's footprint and
// stature, the joints follow gait and distance, and each kind renders.
#include "crowds/body.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "common/rng.h"
#include "crowds/kinds.h"
#include "crowds/spawner.h"
#include "render/depth_sensor.h"
#include "render/egl_context.h"
#include "render/renderer.h"
#include "scoring/score.h"
#include "sim/world.h"

namespace crowdbench::crowds {
namespace {

// Geom centres may leave the footprint discs by this much (the discs leave the corners of a
// rectangular chair or frame out; a limb's centre lies inside its body's outline)…
constexpr double kFootprintTolerance_m = 0.05;
// …and arms held out to handles bridge the gap between a walker's disc and its aid's.
constexpr double kReachingArmTolerance_m = 0.15;

std::vector<AgentKind> AllKinds() {
  std::vector<AgentKind> k;
  for (int i = 0; i < kAgentKindCount; ++i) k.push_back(static_cast<AgentKind>(i));
  return k;
}

std::string Name(AgentKind kind) { return std::string(KindName(kind)); }

// One agent of `kind` at (x, 0) heading along `heading_rad`, walking at `speed` (0: still).
sim::WorldConfig OneAgent(AgentKind kind, double height_m, double speed, double x = 5.0,
                          double heading_rad = 0.0) {
  sim::WorldConfig c;
  c.hall.min_m = {-2, -10};
  c.hall.max_m = {20, 10};
  c.camera.height_m = 1.2;
  c.camera.pitch_deg = -6;
  AgentSpec a;
  a.id = 1;
  a.kind = kind;
  a.height_m = height_m;
  a.second_height_m = height_m - 0.05;
  a.speed_mps = speed;
  const Eigen::Vector2d p(x, 0.0), dir(std::cos(heading_rad), std::sin(heading_rad));
  a.path_m = {p, p + 8.0 * dir};
  c.agents = {a};
  return c;
}

double Stature(AgentKind kind, bool tallest) {
  const KindProfile& p = Profile(kind);
  return tallest ? p.height_max_m : p.height_min_m;
}

// Half-extent along world z of a geom (sphere, ellipsoid, box, cylinder) at its pose.
double HalfHeightZ(const mjModel* m, const mjData* d, int g) {
  const double* size = m->geom_size + 3 * g;
  const double* R = d->geom_xmat + 9 * g;  // row-major: R[2*3 + i] = world z of local axis i
  const double* r = R + 6;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE:
      return size[0];
    case mjGEOM_ELLIPSOID:
      return std::sqrt(std::pow(r[0] * size[0], 2) + std::pow(r[1] * size[1], 2) +
                       std::pow(r[2] * size[2], 2));
    case mjGEOM_BOX:
      return std::abs(r[0]) * size[0] + std::abs(r[1]) * size[1] + std::abs(r[2]) * size[2];
    case mjGEOM_CYLINDER:
      return std::abs(r[2]) * size[1] + size[0] * std::sqrt(std::max(0.0, 1.0 - r[2] * r[2]));
    default:
      ADD_FAILURE() << "unexpected geom type " << m->geom_type[g];
      return size[0];
  }
}

std::vector<int> AgentGeoms(const sim::World& w) {
  std::vector<int> out;
  for (int g = 0; g < w.model()->ngeom; ++g)
    if (w.AgentOfGeom(g) == 0) out.push_back(g);
  return out;
}

std::string GeomName(const mjModel* m, int g) {
  const char* n = mj_id2name(m, mjOBJ_GEOM, g);
  return n ? n : "";
}

// qpos of the agent's joints, in order.
std::vector<double> AgentAngles(sim::World& w) {
  std::vector<double> q;
  const mjModel* m = w.model();
  const int root = mj_name2id(m, mjOBJ_BODY, "agent1");
  for (int j = 0; j < m->njnt; ++j)
    if (m->body_rootid[m->jnt_bodyid[j]] == root) q.push_back(w.data()->qpos[m->jnt_qposadr[j]]);
  return q;
}

double JointAngle(sim::World& w, const char* name) {
  const int j = mj_name2id(w.model(), mjOBJ_JOINT, name);
  EXPECT_GE(j, 0) << name;
  return j >= 0 ? w.data()->qpos[w.model()->jnt_qposadr[j]] : NAN;
}

TEST(BodyTest, EveryKindLoadsWithItsJointsAndVisualOnlyGeoms) {
  for (AgentKind kind : AllKinds()) {
    SCOPED_TRACE(Name(kind));
    sim::World w(OneAgent(kind, 1.7, 0.0));  // CHECKs the joint count against JointCount
    EXPECT_EQ(static_cast<int>(AgentAngles(w).size()), JointCount(w.agent_specs()[0]));
    const std::vector<int> geoms = AgentGeoms(w);
    EXPECT_GE(geoms.size(), 7u);
    for (int g : geoms) {
      EXPECT_EQ(GeomName(w.model(), g).rfind("agent1_", 0), 0u) << GeomName(w.model(), g);
      EXPECT_EQ(w.model()->geom_contype[g], 0);
      EXPECT_EQ(w.model()->geom_conaffinity[g], 0);
      EXPECT_NE(w.model()->geom_type[g], mjGEOM_CAPSULE);
    }
    EXPECT_GE(mj_name2id(w.model(), mjOBJ_GEOM, "agent1_hair"), 0);
  }
}

// Near-IR reflectance: dark hair and black cloth keep at least the floor derived from a real
// Kinect v1 frame (five_people: every head's top valid, dark hair included, out to 3.1 m, and
// black trousers measured whole at 2-3 m: reflectance / z² ≥ 3 × min_return at 3.1 m, where the
// speckle law loses under 0.6 %), while light hair and clothes keep their own luminance.
TEST(BodyTest, DarkHairReflectsEnoughNearInfraredToSurviveAtThreeMetres) {
  auto reflectances = [](const Eigen::Vector3f& hair, const Eigen::Vector3f& shirt) {
    sim::WorldConfig c = OneAgent(AgentKind::kPerson, 1.75, 0.0);
    c.agents[0].appearance.hair_rgb = hair;
    c.agents[0].appearance.shirt_rgb = shirt;
    const sim::World w(c);
    return std::make_pair(w.GeomIrReflectance(mj_name2id(w.model(), mjOBJ_GEOM, "agent1_hair")),
                          w.GeomIrReflectance(mj_name2id(w.model(), mjOBJ_GEOM, "agent1_torso")));
  };
  const double min_return = render::KinectV1Config().dark_material.min_return;
  const auto [black_hair, black_shirt] = reflectances({0.03f, 0.03f, 0.03f}, {0.02f, 0.02f, 0.025f});
  EXPECT_GE(black_hair / (3.1 * 3.1), 3.0 * min_return * 0.99);
  EXPECT_GE(black_shirt / (3.1 * 3.1), 3.0 * min_return * 0.99);
  const auto [blond, shirt] = reflectances({0.8f, 0.7f, 0.4f}, {0.5f, 0.5f, 0.5f});
  EXPECT_GT(blond, 0.3);  // its own luminance, well above the floor
  EXPECT_NEAR(shirt, std::pow(0.5, 2.2), 1e-3);
}

// Every geom costs ≈ 25 µs per render pass on llvmpipe: the counts are a budget (docs/kinds.md).
TEST(BodyTest, GeomCountsPerKind) {
  const int expected[kAgentKindCount] = {7, 7, 7, 30, 39, 11, 19};
  for (AgentKind kind : AllKinds()) {
    sim::World w(OneAgent(kind, 1.7, 0.0));
    EXPECT_EQ(static_cast<int>(AgentGeoms(w).size()), expected[static_cast<int>(kind)])
        << Name(kind);
  }
}

TEST(BodyTest, AtRestTheBodyStaysInsideItsFootprint) {
  for (AgentKind kind : AllKinds()) {
    for (bool tallest : {false, true}) {
      const double height = Stature(kind, tallest);
      SCOPED_TRACE(Name(kind) + " " + std::to_string(height));
      sim::World w(OneAgent(kind, height, 0.0));
      const std::vector<FootprintDisc> discs = Footprint(kind, height);
      for (int g : AgentGeoms(w)) {
        const std::string name = GeomName(w.model(), g);
        const double* p = w.data()->geom_xpos + 3 * g;
        const Eigen::Vector2d q(p[0] - 5.0, p[1]);  // body frame: the agent heads along +x
        double outside = 1e9;
        for (const FootprintDisc& d : discs)
          outside = std::min(outside, (q - Eigen::Vector2d(d.forward_m, 0)).norm() - d.radius_m);
        const bool reaching = name.find("arm") != std::string::npos &&
                              (kind == AgentKind::kPushWheelchair ||
                               kind == AgentKind::kWalkingFrame);
        EXPECT_LE(outside, reaching ? kReachingArmTolerance_m : kFootprintTolerance_m)
            << name << " at " << q.transpose();
      }
    }
  }
}

TEST(BodyTest, TopOfTheBodyMatchesTopHeightAndHeadsMatchHeadHeight) {
  for (AgentKind kind : AllKinds()) {
    for (bool tallest : {false, true}) {
      AgentSpec spec;
      spec.kind = kind;
      spec.height_m = Stature(kind, tallest);
      spec.second_height_m = spec.height_m - 0.05;
      SCOPED_TRACE(Name(kind) + " " + std::to_string(spec.height_m));
      sim::World w(OneAgent(kind, spec.height_m, 0.0));
      double top = 0, head = 0;
      for (int g : AgentGeoms(w)) {
        const double z = w.data()->geom_xpos[3 * g + 2];
        top = std::max(top, z + HalfHeightZ(w.model(), w.data(), g));
        if (GeomName(w.model(), g).find("head") != std::string::npos) head = std::max(head, z);
      }
      EXPECT_GE(top, 0.9 * TopHeight(spec));
      EXPECT_LE(top, 1.1 * TopHeight(spec));
      EXPECT_NEAR(top, TopHeight(spec), 0.02);  // what it achieves
      EXPECT_NEAR(head, HeadHeight(spec), 0.005);
      EXPECT_NEAR(CentroidHeight(spec), 0.5 * TopHeight(spec), 1e-9);
    }
  }
  AgentSpec adult;
  adult.height_m = 1.75;
  EXPECT_NEAR(TopHeight(adult), 1.75, 1e-9);
}

TEST(BodyTest, ChildHasALargerHeadAndShorterLegsForItsStature) {
  AgentSpec child, adult;
  child.kind = AgentKind::kChild;
  child.height_m = 1.2;
  adult.height_m = 1.75;
  sim::World wc(OneAgent(AgentKind::kChild, 1.2, 0.0)), wa(OneAgent(AgentKind::kPerson, 1.75, 0.0));
  auto ratio = [](sim::World& w, const char* geom, int axis, double height) {
    const int g = mj_name2id(w.model(), mjOBJ_GEOM, geom);
    return w.model()->geom_size[3 * g + axis] / height;
  };
  // Head radius / stature: 1/5.5–1/6.8 of stature for the head's height against 1/7.5.
  EXPECT_GT(ratio(wc, "agent1_head", 0, 1.2), 1.2 * ratio(wa, "agent1_head", 0, 1.75));
  // Leg length / stature (the leg ellipsoid's half-length is its local y).
  EXPECT_LT(ratio(wc, "agent1_leg_l", 1, 1.2), 0.97 * ratio(wa, "agent1_leg_l", 1, 1.75));
}

TEST(BodyTest, WheelsTurnWithDistanceForwards) {
  for (AgentKind kind : {AgentKind::kWheelchair, AgentKind::kPushWheelchair}) {
    SCOPED_TRACE(Name(kind));
    sim::World w(OneAgent(kind, 1.75, 1.0));
    EXPECT_DOUBLE_EQ(JointAngle(w, "agent1_wheel_l"), 0.0);
    w.Advance(0.15);  // 0.15 m: half a radian
    ASSERT_NEAR(w.agent_states()[0].odometer_m, 0.15, 1e-9);
    EXPECT_NEAR(JointAngle(w, "agent1_wheel_l"), 0.15 / RearWheelRadius(), 1e-9);
    EXPECT_NEAR(JointAngle(w, "agent1_wheel_r"), 0.15 / RearWheelRadius(), 1e-9);
    // Rolling forwards (+x) carries the top of the wheel forwards: the vertical spoke bar leans
    // its upper end to +x by sin(0.5).
    const int bar = mj_name2id(w.model(), mjOBJ_GEOM, "agent1_spokes_l2");
    ASSERT_GE(bar, 0);
    EXPECT_NEAR(w.data()->geom_xmat[9 * bar + 2], std::sin(0.5), 1e-6);
    w.Advance(1.55);  // 1.7 m in all
    EXPECT_NEAR(JointAngle(w, "agent1_wheel_r"), 1.7 / RearWheelRadius(), 1e-9);
    EXPECT_NEAR(RearWheelRadius(), 0.30, 1e-9);  // 24-inch wheels (0.60 m)
  }
}

TEST(BodyTest, GaitJointsMoveWhenWalkingAndStayStillAtRest) {
  for (AgentKind kind : AllKinds()) {
    SCOPED_TRACE(Name(kind));
    const bool walks = Profile(kind).walks;
    sim::World moving(OneAgent(kind, 1.7, walks ? Profile(kind).speed_mean_mps : 1.0));
    AgentSpec spec = moving.agent_specs()[0];
    const double cycle_s = GaitCycleLength(spec) / spec.speed_mps;
    moving.Advance(0.25 * cycle_s);
    const std::vector<double> q1 = AgentAngles(moving);
    moving.Advance(0.5 * cycle_s);
    const std::vector<double> q2 = AgentAngles(moving);
    // All joints, and the gait joints alone (hips, shoulders, crutches; not the wheels). The
    // world holds this one agent, so its joints are the model's, in order.
    double largest_change = 0, gait_change = 0;
    const mjModel* m = moving.model();
    ASSERT_EQ(m->njnt, static_cast<int>(q1.size()));
    for (int j = 0; j < m->njnt; ++j) {
      const double change = std::abs(q2[j] - q1[j]);
      largest_change = std::max(largest_change, change);
      if (std::string(mj_id2name(m, mjOBJ_JOINT, j)).find("wheel") == std::string::npos)
        gait_change = std::max(gait_change, change);
    }
    if (walks)
      EXPECT_GT(gait_change, 0.2) << "a quarter and three quarters into the cycle";
    else
      EXPECT_EQ(largest_change, 0.0) << "the standing kind turns but never steps";

    sim::World still(OneAgent(kind, 1.7, 0.0));
    const std::vector<double> r1 = AgentAngles(still);
    still.Advance(0.4);
    const std::vector<double> r2 = AgentAngles(still);
    EXPECT_EQ(r1, r2);
    for (double a : r1) EXPECT_EQ(a, 0.0);
  }
}

TEST(BodyTest, CrutchesSwingTogetherAgainstTheLegs) {
  sim::World w(OneAgent(AgentKind::kCrutches, 1.75, 0.8));
  w.Advance(0.25 * GaitCycleLength(w.agent_specs()[0]) / 0.8);  // phase π/2
  const double cl = JointAngle(w, "agent1_crutch_l"), cr = JointAngle(w, "agent1_crutch_r");
  const double hl = JointAngle(w, "agent1_hip_l"), hr = JointAngle(w, "agent1_hip_r");
  EXPECT_DOUBLE_EQ(cl, cr);
  EXPECT_DOUBLE_EQ(hl, hr);
  EXPECT_LT(cl, -0.1);  // crutches forwards
  EXPECT_GT(hl, 0.1);   // legs back
}

// ---- Poses (docs/poses.md) ----------------------------------------------------------------
// A 1.75 m adult: hips 0.90 m, head centre 1.635 m, shoulders 1.42 m, arm 0.64 m (AdultPlan).
constexpr double kHip_m = 0.90, kHead_m = 1.635, kShoulder_m = 1.42, kArm_m = 0.64, kLegR_m = 0.075;

// One adult at (5, 0) in `pose`, facing +x; stays-put poses stand on one point.
sim::WorldConfig Posed(Pose pose, double speed_mps = 0.0) {
  sim::WorldConfig c = OneAgent(AgentKind::kPerson, 1.75, speed_mps);
  AgentSpec& a = c.agents[0];
  a.pose = pose;
  if (PoseStaysPut(pose) || speed_mps == 0.0) a.path_m = {{5.0, 0.0}};
  return c;
}

Eigen::Vector3d GeomPos(sim::World& w, const char* name) {
  const int g = mj_name2id(w.model(), mjOBJ_GEOM, name);
  EXPECT_GE(g, 0) << name;
  const double* x = w.data()->geom_xpos + 3 * std::max(g, 0);
  return {x[0], x[1], x[2]};
}

// Lowest and highest point of the agent's geoms.
std::pair<double, double> ZRange(sim::World& w) {
  double lo = 1e9, hi = -1e9;
  for (int g : AgentGeoms(w)) {
    const double z = w.data()->geom_xpos[3 * g + 2], h = HalfHeightZ(w.model(), w.data(), g);
    lo = std::min(lo, z - h), hi = std::max(hi, z + h);
  }
  return {lo, hi};
}

TEST(PoseTest, EveryPoseLoadsWithTheArticulatedBodyAndStandsOnTheFloor) {
  for (const auto& [name, pose] : kPoseNames) {
    SCOPED_TRACE(std::string(name));
    sim::World w(Posed(pose));
    EXPECT_EQ(static_cast<int>(AgentAngles(w).size()), JointCount(w.agent_specs()[0]));
    w.Advance(0.1);
    const auto [lo, hi] = ZRange(w);
    // Feet reach the floor but not through it (a sitting person's feet hang at most 4 cm
    // above it on a 0.45 m seat); the body stays under 1.75 m + raised arms.
    EXPECT_GT(lo, -0.03);
    EXPECT_LT(lo, 0.05);
    EXPECT_LT(hi, kShoulder_m + kArm_m + 0.1);
  }
}

TEST(PoseTest, HeadsAreWhereThePoseBringsThem) {
  auto head = [](Pose pose) {
    sim::World w(Posed(pose));
    return GeomPos(w, "agent1_head");
  };
  const Eigen::Vector3d upright = head(Pose::kUpright);
  EXPECT_NEAR(upright.z(), kHead_m, 0.005);
  // Sitting on a 0.45 m seat: the hips drop to the seat + the thigh's radius (0.525 m), the
  // trunk leans back 0.05 rad; the hips are kSeatBehind_m behind the footprint centre.
  const Eigen::Vector3d sit = head(Pose::kSitting);
  EXPECT_NEAR(sit.z(), 0.45 + kLegR_m + (kHead_m - kHip_m) * std::cos(0.05), 0.01);
  EXPECT_NEAR(sit.x(), 5.0 - kSeatBehind_m - (kHead_m - kHip_m) * std::sin(0.05), 0.01);
  // Bending ≈ 70° forward at the hips: the head comes level with the hips' height or below
  // 1.3 m, and ahead of the feet by more than half the trunk.
  const Eigen::Vector3d bend = head(Pose::kBending);
  EXPECT_LT(bend.z(), 1.3);
  EXPECT_GT(bend.x() - 5.0, 0.5 * (kHead_m - kHip_m));
  // A full squat brings the head below 1.2 m (hips ≈ 0.3 m above the floor).
  EXPECT_LT(head(Pose::kCrouching).z(), 1.2);
  EXPECT_GT(head(Pose::kCrouching).z(), 0.7);
  // Leaning back 0.2 rad about the feet: the head moves back by 1.635 sin 0.2 = 0.325 m.
  const Eigen::Vector3d lean = head(Pose::kLeaning);
  EXPECT_NEAR(lean.x(), 5.0 - kHead_m * std::sin(0.2), 0.01);
  EXPECT_NEAR(lean.z(), kHead_m * std::cos(0.2), 0.01);
  // Poses of the arms leave the head where it is.
  for (Pose p : {Pose::kHandsUp, Pose::kWaving, Pose::kCarryingBox, Pose::kTalking})
    EXPECT_NEAR((head(p) - upright).norm(), 0.0, 1e-6) << PoseName(p);
}

TEST(PoseTest, HandsUpRaisesBothArmsAboveTheHeadAndWavingMovesOne) {
  sim::World up(Posed(Pose::kHandsUp));
  for (const char* arm : {"agent1_arm_l", "agent1_arm_r"})
    EXPECT_GT(GeomPos(up, arm).z(), kShoulder_m + 0.25) << arm;  // mid-arm above the shoulder
  sim::World wave(Posed(Pose::kWaving));
  // One 0.5 s cycle of the ±0.35 rad wave sampled 20 times: the peak-to-peak is at least
  // 0.70 cos(π/20) = 0.69 rad.
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 20; ++k) {
    wave.Advance(0.025);
    lo = std::min(lo, JointAngle(wave, "agent1_abduct_r")), hi = std::max(hi, JointAngle(wave, "agent1_abduct_r"));
  }
  EXPECT_GT(hi - lo, 0.69);
  EXPECT_LT(hi - lo, 0.70 + 1e-9);
  EXPECT_GT(GeomPos(wave, "agent1_arm_r").z(), kShoulder_m);
  EXPECT_LT(GeomPos(wave, "agent1_arm_l").z(), kShoulder_m);  // the other hangs
}

TEST(PoseTest, APosedWalkerStillWalksItsLegs) {
  for (Pose pose : {Pose::kRunning, Pose::kCarryingBox, Pose::kHandsUp}) {
    SCOPED_TRACE(std::string(PoseName(pose)));
    sim::World w(Posed(pose, pose == Pose::kRunning ? 3.0 : 1.2));
    const double cycle_s = GaitCycleLength(w.agent_specs()[0]) / w.agent_specs()[0].speed_mps;
    w.Advance(0.25 * cycle_s);
    const double h1 = JointAngle(w, "agent1_hip_l");
    w.Advance(0.5 * cycle_s);
    EXPECT_GT(std::abs(JointAngle(w, "agent1_hip_l") - h1), 0.5);
  }
  // Running strides are longer than walking ones.
  AgentSpec walk, run;
  run.pose = Pose::kRunning;
  EXPECT_GT(GaitCycleLength(run), 1.4 * GaitCycleLength(walk));
}

TEST(PoseTest, GroundTruthLabelsEachPersonsPose) {
  sim::WorldConfig c = Posed(Pose::kCrouching);
  AgentSpec walker = OneAgent(AgentKind::kPerson, 1.7, 1.2, 2.0).agents[0];
  walker.id = 2;
  AgentSpec still = OneAgent(AgentKind::kStanding, 1.7, 0.0, 8.0).agents[0];
  still.id = 3;
  still.path_m = {{8.0, 3.0}};
  AgentSpec pushed = OneAgent(AgentKind::kPushWheelchair, 1.7, 1.0, 2.0).agents[0];
  pushed.id = 4;
  pushed.path_m = {{2.0, -4.0}, {9.0, -4.0}};
  c.agents.insert(c.agents.end(), {walker, still, pushed});
  sim::World w(c);
  for (int k = 0; k < 12; ++k) w.Advance(0.1);  // past the moving flag's first second
  const sim::TruthFrame t = w.Truth(0);
  ASSERT_EQ(t.agents.size(), 4u);
  EXPECT_EQ(t.agents[0].people[0].pose, "crouching");
  EXPECT_EQ(t.agents[1].people[0].pose, "walking");
  EXPECT_EQ(t.agents[2].people[0].pose, "standing");
  ASSERT_EQ(t.agents[3].people.size(), 2u);
  EXPECT_EQ(t.agents[3].people[0].pose, "walking");
  EXPECT_EQ(t.agents[3].people[1].pose, "seated_wheelchair");
}

TEST(PoseTest, AFacingTurnsAPersonWhoStaysPut) {
  sim::WorldConfig c = Posed(Pose::kBending);
  c.agents[0].facing_deg = 90;
  sim::World w(c);
  const Eigen::Vector3d h = GeomPos(w, "agent1_head");
  EXPECT_NEAR(h.x(), 5.0, 0.01);
  EXPECT_GT(h.y(), 0.5 * (kHead_m - kHip_m));  // bent towards +y
  EXPECT_NEAR(w.agent_states()[0].heading_rad, M_PI / 2, 1e-9);
}

TEST(BodyTest, RandomAppearanceDrawsPatternsAndHair) {
  Rng rng(7);
  int counts[3] = {0, 0, 0};
  double darkest_hair = 1.0;
  constexpr int kDraws = 4000;
  for (int i = 0; i < kDraws; ++i) {
    const Appearance a = RandomAppearance(rng);
    ASSERT_GE(a.pattern, 0);
    ASSERT_LE(a.pattern, 2);
    ++counts[a.pattern];
    darkest_hair = std::min(darkest_hair, static_cast<double>(a.hair_rgb.maxCoeff()));
  }
  EXPECT_NEAR(counts[0] / double(kDraws), 0.50, 0.03);
  EXPECT_NEAR(counts[1] / double(kDraws), 0.25, 0.03);
  EXPECT_NEAR(counts[2] / double(kDraws), 0.25, 0.03);
  EXPECT_LT(darkest_hair, 0.05);
  Rng a(11), b(11);
  EXPECT_EQ(RandomAppearance(a).hair_rgb, RandomAppearance(b).hair_rgb);  // deterministic
}

class BodyRenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { egl_ = std::make_unique<render::EglContext>(); }
  static void TearDownTestSuite() { egl_.reset(); }
  static std::unique_ptr<render::EglContext> egl_;
};
std::unique_ptr<render::EglContext> BodyRenderTest::egl_;

// Each kind alone 3 m ahead, three-quarter view: its pixels in the segmentation.
TEST_F(BodyRenderTest, EveryKindShowsInTheSegmentation) {
  for (AgentKind kind : AllKinds()) {
    SCOPED_TRACE(Name(kind));
    const double height = kind == AgentKind::kChild ? 1.25 : 1.75;
    sim::World w(OneAgent(kind, height, 0.0, 3.0, M_PI - 0.84));
    render::Renderer r(w);
    r.UpdateScene(w);
    cv::Mat index;
    r.RenderSegmentation(w, &index);
    const int px = cv::countNonZero(index == 0);
    // A 1.75 m adult at 3 m covers ≈ 320 × 50 px; a 1.25 m child about half of that.
    EXPECT_GT(px, kind == AgentKind::kChild ? 5000 : 9000) << px;
    EXPECT_LT(px, 100000) << px;
  }
}

// Texture energy (mean |Laplacian| of grey) over an agent's shirt and trousers in colour.
double TextureEnergy(int pattern) {
  sim::WorldConfig c = OneAgent(AgentKind::kStanding, 1.75, 0.0, 2.5, M_PI);
  c.agents[0].appearance.shirt_rgb = {0.8f, 0.6f, 0.2f};
  c.agents[0].appearance.pattern = pattern;
  sim::World w(c);
  render::Renderer r(w);
  r.UpdateScene(w);
  cv::Mat bgr, depth, index, grey, lap;
  r.RenderColorDepth(&bgr, &depth);
  r.RenderSegmentation(w, &index);
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Laplacian(grey, lap, CV_32F);
  cv::Mat inner;
  cv::erode(index == 0, inner, cv::Mat(), {-1, -1}, 3);  // leave the outline out
  EXPECT_GT(cv::countNonZero(inner), 5000);
  return cv::mean(cv::abs(lap), inner)[0];
}

TEST_F(BodyRenderTest, ClothingPatternsShowOnTheBody) {
  const double plain = TextureEnergy(0), checks = TextureEnergy(1), speckle = TextureEnergy(2);
  EXPECT_GT(checks, 1.5 * plain) << plain << " " << checks;
  EXPECT_GT(speckle, 1.5 * plain) << plain << " " << speckle;
}

}  // namespace
}  // namespace crowdbench::crowds

namespace crowdbench::crowds {
namespace {

// Ground truth on the body (docs/ground_truth.md): over 100 poses per kind (a scripted walk
// through random points in front of a camera looking down on the agent from 2.4 m), the ray
// through each person's projected head centre must hit that person's head: the agent's pixel,
// at a range between the head sphere's front (|c| − r) and the hair cap's reach (|c| − 1.25 r).
// A head point off the head (the footprint axis of a walking-frame user, 0.22 m ahead of them)
// sends the ray past the head to the floor or the aid, beyond |c| + r. A head hidden by the
// other person of a pushed wheelchair hits nearer: allowed in at most 30 % of poses.
TEST_F(BodyRenderTest, EachPersonsHeadCentreProjectsOntoTheirHead) {
  for (AgentKind kind : AllKinds()) {
    sim::WorldConfig c;
    c.hall.min_m = {-2, -10};
    c.hall.max_m = {20, 10};
    c.camera.height_m = 2.4;
    c.camera.pitch_deg = -25;
    c.camera.width_px = 320;
    c.camera.height_px = 240;
    AgentSpec a;
    a.id = 1;
    a.kind = kind;
    a.height_m = Profile(kind).height_max_m;
    a.speed_mps = 1.3;
    a.motion = Motion::kScripted;
    Rng rng(77 + static_cast<int>(kind));
    a.path_m = {{3.5, 0.0}};
    while (a.path_m.size() < 60) {
      const Eigen::Vector2d p(rng.Uniform(2.6, 4.2), rng.Uniform(-0.9, 0.9));
      if ((p - a.path_m.back()).norm() > 0.6) a.path_m.push_back(p);
    }
    c.agents = {a};
    sim::World w(c);
    render::Renderer r(w);
    const render::Intrinsics k = r.intrinsics();
    int on_head = 0, hidden = 0, heads = 0;
    for (int pose = 0; pose < 100; ++pose) {
      w.Advance(0.55);
      r.UpdateScene(w);
      cv::Mat bgr, depth, index;
      r.RenderColorDepth(&bgr, &depth);
      r.RenderSegmentation(w, &index);
      const sim::TruthFrame t = w.Truth(pose);
      const Eigen::Isometry3d X_CW = w.X_WC().inverse();
      ASSERT_EQ(static_cast<int>(t.agents[0].people.size()), Profile(kind).persons);
      for (size_t person = 0; person < t.agents[0].people.size(); ++person) {
        const Eigen::Vector3d c_C = X_CW * t.agents[0].people[person].head_W;
        const Eigen::Vector2d uv = k.Project(c_C);
        const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
        ASSERT_TRUE(u >= 0 && v >= 0 && u < 320 && v < 240)
            << Name(kind) << " pose " << pose << " at " << uv.transpose() << " head " << t.agents[0].people[person].head_W.transpose();
        const double r_m = 0.11 * a.height_m / 1.75 + 0.02;  // head radius bound (crowds/body.cc)
        const double range_m = depth.at<float>(v, u) * c_C.norm() / c_C.z();
        ++heads;
        EXPECT_LT(range_m, c_C.norm() + r_m) << Name(kind) << " person " << person << " pose " << pose
                                             << ": the ray passes the head";
        if (index.at<int32_t>(v, u) == 0 && range_m >= c_C.norm() - 1.25 * r_m) ++on_head;
        else ++hidden;
      }
    }
    EXPECT_GE(on_head, heads * 7 / 10) << Name(kind) << ": " << hidden << " of " << heads << " hidden";
    if (Profile(kind).persons == 1) {
      EXPECT_EQ(hidden, 0) << Name(kind);
    }
  }
}

}  // namespace
}  // namespace crowdbench::crowds

namespace crowdbench::crowds {
namespace {

// The class rule for a push_wheelchair (docs/ground_truth.md): seed 001 labels the whole
// person-with-aid, so a detection matches the agent within match_radius_m of the whole body's
// centroid on the floor. Which single-person detections match follows from the geometry read
// off the posed body, derived here: the pusher's and the seated person's torsos lie on either
// side of the centroid, each within 0.5 m of it, so a detection on either alone matches; both
// at once give one match and one false positive (one agent, one label).
TEST(GroundTruthTest, PushWheelchairIsMatchedAtItsWholeBodyCentroid) {
  for (double heading : {0.0, 1.0, 2.5, -2.0}) {
    sim::World w(OneAgent(AgentKind::kPushWheelchair, 1.75, 0.0, 5.0, heading));
    sim::TruthFrame t = w.Truth(0);
    sim::AgentTruth& a = t.agents[0];
    a.visible_px = a.valid_depth_px = 5000;
    a.visibility = 1.0;
    ASSERT_EQ(a.people.size(), 2u);
    const Eigen::Vector2d pusher = a.people[0].feet_W, seated = a.people[1].feet_W;
    const Eigen::Vector2d forward(std::cos(heading), std::sin(heading));
    // The chair is ahead of the pusher, and the centroid lies between them.
    EXPECT_GT((seated - pusher).dot(forward), 0.4);
    const double s = (a.match_W - pusher).dot(seated - pusher) / (seated - pusher).squaredNorm();
    EXPECT_GT(s, 0.2);
    EXPECT_LT(s, 0.8);
    // The old definition (the footprint centre) is not what a detection is matched to.
    auto score = [&](std::vector<Eigen::Vector2d> at) {
      perception::PerceptionOutput out;
      for (const auto& p : at) {
        perception::Detection d;
        d.p_W = p;
        out.detections.push_back(d);
      }
      return scoring::ScoreFrame(t, out, scoring::ScoringConfig{});
    };
    const scoring::FrameScore centre = score({a.match_W});
    EXPECT_EQ(centre.tp, 1);
    const double pusher_off = (pusher - a.match_W).norm(), seated_off = (seated - a.match_W).norm();
    ASSERT_LT(pusher_off, 0.5);
    ASSERT_LT(seated_off, 0.5);
    EXPECT_EQ(score({pusher}).tp, 1) << "the pusher alone, " << pusher_off << " m from the centroid";
    EXPECT_EQ(score({seated}).tp, 1) << "the chair alone, " << seated_off << " m from the centroid";
    const scoring::FrameScore both = score({pusher, seated});
    EXPECT_EQ(both.tp, 1);
    EXPECT_EQ(both.fp, 1);
  }
}

}  // namespace
}  // namespace crowdbench::crowds
