#pragma once
// Body plans: the articulated shape of each agent kind, as MJCF, and its gait.
//
// A person is one mocap root body on the floor (position + yaw written each frame) with a torso,
// a head, and hinged legs and arms whose angles follow the gait phase. Dimensions are for a
// 1.75 m adult and scale with stature (anthropometry after NASA-STD-3000 / Tilley, "The Measure
// of Man and Woman": hip height ≈ 0.52 H, shoulder height ≈ 0.82 H, shoulder breadth ≈ 0.26 H).
// All geoms are visual only (contype = conaffinity = 0): motion is kinematic.

#include <Eigen/Core>
#include <string>

#include "crowds/agent.h"

namespace crowdbench::crowds {

/// Hinge joints per person, in qpos order: hip_l, hip_r, shoulder_l, shoulder_r.
inline constexpr int kPersonJoints = 4;

/// MJCF <body> of the agent, a child of <worldbody>, named "agent<id>".
std::string AgentBodyMjcf(const AgentSpec& spec);

/// Joint angles (rad) of the gait at `state`, in the order of kPersonJoints.
/// Legs swing ±0.45 rad at 1.3 m/s (sagittal hip range in normal gait, Winter 1991), arms
/// counter-swing at half that; amplitudes scale with speed, zero when standing.
void GaitJointAngles(const AgentState& state, double height_m, double* angles_out);

/// Stride length (m) of one full gait cycle: 2 steps of 0.415 H (Dean 1965 / Hoff 1976).
double StrideLength(double height_m);

/// Head centre height above the floor (m).
double HeadHeight(double height_m);
/// Height of the body centroid used for ground truth depth (m): half the stature.
double CentroidHeight(double height_m);
/// Radius of the body's footprint (m): half the shoulder breadth.
double FootprintRadius(double height_m);

}  // namespace crowdbench::crowds
