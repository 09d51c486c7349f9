#include "crowds/body.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/format.h"

namespace crowdbench::crowds {
namespace {

constexpr double kReferenceHeight_m = 1.75;
// Kinematic bodies: no contacts (MuJoCo would otherwise collide overlapping people at load).
constexpr const char* kVisualOnly = "contype=\"0\" conaffinity=\"0\"";

std::string Rgba(const Eigen::Vector3f& c) {
  return Format("%.3f %.3f %.3f 1", c.x(), c.y(), c.z());
}

// A walking person: torso, head, hinged legs and arms (4 joints: hip_l, hip_r, shoulder_l,
// shoulder_r).
std::string PersonMjcf(const std::string& n, double height_m, const Appearance& look) {
  const double s = height_m / kReferenceHeight_m;
  const std::string shirt = Rgba(look.shirt_rgb);
  const std::string trousers = Rgba(look.trousers_rgb);
  const std::string skin = Rgba(look.skin_rgb);
  // Limbs are ellipsoids, not capsules: MuJoCo draws a capsule as three display lists (tube and
  // two caps) and an ellipsoid as one, and on a CPU rasteriser the cost is per draw.
  auto limb = [&](const char* part, const char* joint, double y, double z, double length,
                  double radius, const std::string& rgba) {
    return Format(
        "  <body name=\"%s_%s\" pos=\"0 %.4f %.4f\"><joint name=\"%s_%s\" type=\"hinge\" "
        "axis=\"0 1 0\"/>\n"
        "    <geom name=\"%s_%s\" type=\"ellipsoid\" pos=\"0 0 %.4f\" size=\"%.4f %.4f %.4f\" "
        "rgba=\"%s\" %s/></body>\n",
        n.c_str(), part, y, z, n.c_str(), joint, n.c_str(), part, -0.5 * length, radius, radius,
        0.5 * length, rgba.c_str(), kVisualOnly);
  };
  std::string x;
  // Torso from the hips (0.88 m) to the base of the neck (1.52 m), 0.38 m wide, 0.24 m deep;
  // its narrowing top stands for the neck.
  x += Format("  <geom name=\"%s_torso\" type=\"ellipsoid\" pos=\"0 0 %.4f\" "
              "size=\"%.4f %.4f %.4f\" rgba=\"%s\" %s/>\n",
              n.c_str(), 1.20 * s, 0.12 * s, 0.19 * s, 0.32 * s, shirt.c_str(), kVisualOnly);
  x += Format("  <geom name=\"%s_head\" type=\"sphere\" pos=\"0 0 %.4f\" size=\"%.4f\" "
              "rgba=\"%s\" %s/>\n",
              n.c_str(), 1.635 * s, 0.11 * s, skin.c_str(), kVisualOnly);
  // Legs hinge at the hips, 0.09 m off the mid-plane at 0.90 m, and reach the floor.
  x += limb("leg_l", "hip_l", 0.09 * s, 0.90 * s, 0.91 * s, 0.075 * s, trousers);
  x += limb("leg_r", "hip_r", -0.09 * s, 0.90 * s, 0.91 * s, 0.075 * s, trousers);
  // Arms hinge at the shoulders, 0.225 m out at 1.42 m.
  x += limb("arm_l", "shoulder_l", 0.225 * s, 1.42 * s, 0.64 * s, 0.05 * s, shirt);
  x += limb("arm_r", "shoulder_r", -0.225 * s, 1.42 * s, 0.64 * s, 0.05 * s, shirt);
  return x;
}

// Legs swing ±0.45 rad at 1.3 m/s (sagittal hip range in normal gait, Winter 1991), arms
// counter-swing at half that; amplitudes scale with speed, zero when standing.
void WalkingAngles(double speed_mps, double phase_rad, double* angles_out) {
  const double amplitude = std::clamp(speed_mps / 1.3, 0.0, 1.3);
  const double leg = 0.45 * amplitude * std::sin(phase_rad);
  const double arm = 0.22 * amplitude * std::sin(phase_rad);
  angles_out[0] = leg;   // hip_l
  angles_out[1] = -leg;  // hip_r
  angles_out[2] = -arm;  // shoulder_l swings against the left leg
  angles_out[3] = arm;   // shoulder_r
}

}  // namespace

std::string BodyAssetsMjcf() { return ""; }

std::string AgentBodyMjcf(const AgentSpec& spec) {
  const std::string n = "agent" + std::to_string(spec.id);
  std::string x = Format("<body name=\"%s\" mocap=\"true\">\n", n.c_str());
  x += PersonMjcf(n, spec.height_m, spec.appearance);
  x += "</body>\n";
  return x;
}

int JointCount(AgentKind kind) {
  (void)kind;
  return 4;
}

void PoseJoints(const AgentSpec& spec, const AgentState& state, double* angles_out) {
  (void)spec;
  WalkingAngles(state.speed_mps, state.gait_phase_rad, angles_out);
}

double GaitCycleLength(const AgentSpec& spec) { return 2.0 * 0.415 * spec.height_m; }

double HeadHeight(const AgentSpec& spec) { return 1.635 / kReferenceHeight_m * spec.height_m; }
double CentroidHeight(const AgentSpec& spec) { return 0.5 * spec.height_m; }
double TopHeight(const AgentSpec& spec) { return spec.height_m; }

}  // namespace crowdbench::crowds
