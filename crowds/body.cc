#include "crowds/body.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace crowdbench::crowds {
namespace {

constexpr double kReferenceHeight_m = 1.75;

std::string Rgba(const Eigen::Vector3f& c) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f %.3f %.3f 1", c.x(), c.y(), c.z());
  return buf;
}

}  // namespace

double StrideLength(double height_m) { return 2.0 * 0.415 * height_m; }
double HeadHeight(double height_m) { return 1.63 / kReferenceHeight_m * height_m; }
double CentroidHeight(double height_m) { return 0.5 * height_m; }
double FootprintRadius(double height_m) { return 0.23 / kReferenceHeight_m * height_m; }

std::string AgentBodyMjcf(const AgentSpec& spec) {
  const double s = spec.height_m / kReferenceHeight_m;
  const std::string shirt = Rgba(spec.appearance.shirt_rgb);
  const std::string trousers = Rgba(spec.appearance.trousers_rgb);
  const std::string skin = Rgba(spec.appearance.skin_rgb);
  const std::string n = "agent" + std::to_string(spec.id);
  char buf[4096];
  std::snprintf(
      buf, sizeof buf,
      "<body name=\"%s\" mocap=\"true\">\n"
      "  <geom name=\"%s_torso\" type=\"ellipsoid\" pos=\"0 0 %.4f\" size=\"%.4f %.4f %.4f\" "
      "rgba=\"%s\"/>\n"
      "  <geom name=\"%s_head\" type=\"sphere\" pos=\"0 0 %.4f\" size=\"%.4f\" rgba=\"%s\"/>\n"
      "  <body name=\"%s_leg_l\" pos=\"0 %.4f %.4f\"><joint name=\"%s_hip_l\" type=\"hinge\" "
      "axis=\"0 1 0\"/>\n"
      "    <geom name=\"%s_leg_l\" type=\"capsule\" fromto=\"0 0 0 0 0 %.4f\" size=\"%.4f\" "
      "rgba=\"%s\"/></body>\n"
      "  <body name=\"%s_leg_r\" pos=\"0 %.4f %.4f\"><joint name=\"%s_hip_r\" type=\"hinge\" "
      "axis=\"0 1 0\"/>\n"
      "    <geom name=\"%s_leg_r\" type=\"capsule\" fromto=\"0 0 0 0 0 %.4f\" size=\"%.4f\" "
      "rgba=\"%s\"/></body>\n"
      "  <body name=\"%s_arm_l\" pos=\"0 %.4f %.4f\"><joint name=\"%s_shoulder_l\" type=\"hinge\" "
      "axis=\"0 1 0\"/>\n"
      "    <geom name=\"%s_arm_l\" type=\"capsule\" fromto=\"0 0 0 0 0 %.4f\" size=\"%.4f\" "
      "rgba=\"%s\"/></body>\n"
      "  <body name=\"%s_arm_r\" pos=\"0 %.4f %.4f\"><joint name=\"%s_shoulder_r\" type=\"hinge\" "
      "axis=\"0 1 0\"/>\n"
      "    <geom name=\"%s_arm_r\" type=\"capsule\" fromto=\"0 0 0 0 0 %.4f\" size=\"%.4f\" "
      "rgba=\"%s\"/></body>\n"
      "</body>\n",
      n.c_str(),
      // torso: from the hips (0.88) to the shoulders (1.46), 0.38 wide, 0.24 deep
      n.c_str(), 1.17 * s, 0.12 * s, 0.19 * s, 0.30 * s, shirt.c_str(),
      // head
      n.c_str(), HeadHeight(spec.height_m), 0.105 * s, skin.c_str(),
      // legs: hip joints 0.09 m off the mid-plane at 0.90 m; capsule reaches the floor
      n.c_str(), 0.09 * s, 0.90 * s, n.c_str(), n.c_str(), -0.82 * s, 0.07 * s, trousers.c_str(),
      n.c_str(), -0.09 * s, 0.90 * s, n.c_str(), n.c_str(), -0.82 * s, 0.07 * s, trousers.c_str(),
      // arms: shoulder joints at 1.42 m, 0.225 m out
      n.c_str(), 0.225 * s, 1.42 * s, n.c_str(), n.c_str(), -0.58 * s, 0.045 * s, shirt.c_str(),
      n.c_str(), -0.225 * s, 1.42 * s, n.c_str(), n.c_str(), -0.58 * s, 0.045 * s, shirt.c_str());
  return buf;
}

void GaitJointAngles(const AgentState& state, double height_m, double* angles_out) {
  (void)height_m;
  const double amplitude = std::clamp(state.speed_mps / 1.3, 0.0, 1.3);
  const double leg = 0.45 * amplitude * std::sin(state.gait_phase_rad);
  const double arm = 0.22 * amplitude * std::sin(state.gait_phase_rad);
  angles_out[0] = leg;    // hip_l
  angles_out[1] = -leg;   // hip_r
  angles_out[2] = -arm;   // shoulder_l swings against the left leg
  angles_out[3] = arm;    // shoulder_r
}

}  // namespace crowdbench::crowds
