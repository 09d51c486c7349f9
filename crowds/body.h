#pragma once
// Body plans: the articulated shape of each agent kind, as MJCF, and its animation.
//
// Every agent is one mocap root body whose origin is the footprint centre on the floor, x
// forward, y left, z up (position + yaw written each frame), with hinged parts whose angles
// follow the gait or the distance travelled. A person's dimensions are for a 1.75 m adult and
// scale with stature (anthropometry after Tilley, "The Measure of Man and Woman": hip height
// ≈ 0.52 H, shoulder height ≈ 0.82 H, shoulder breadth ≈ 0.26 H); aids keep their size
// (crowds/kinds.h). The body stays inside the kind's footprint discs in plan, arms and legs in
// mid-swing excepted. All geoms are visual only (contype = conaffinity = 0): motion is
// kinematic.

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "crowds/agent.h"

namespace crowdbench::crowds {

/// MJCF <body> of the agent, a child of <worldbody>, named "agent<id>"; its geoms are named
/// "agent<id>_<part>". Uses the assets of BodyAssetsMjcf().
std::string AgentBodyMjcf(const AgentSpec& spec);

/// MJCF children of <asset> shared by all bodies (clothing pattern textures and materials).
std::string BodyAssetsMjcf();

/// Joints of the agent's body, in qpos order (MJCF order).
int JointCount(const AgentSpec& spec);

/// Joint values (rad; m for slides) of the agent at `state` and time `time_s`, JointCount(spec)
/// values in qpos order. A posed person (pose other than upright): tilt, shift, drop (slides),
/// hip_l, knee_l, hip_r, knee_r, waist, shoulder_l, abduct_l, shoulder_r, abduct_r. Upright:
/// person, child, standing: hip_l, hip_r, shoulder_l, shoulder_r (gait; standing: all 0);
/// wheelchair: wheel_l, wheel_r (odometer / radius), shoulder_l, shoulder_r (push cycle);
/// push_wheelchair: wheel_l, wheel_r, the pusher's hip_l, hip_r; crutches: hip_l, hip_r,
/// crutch_l, crutch_r (swing-through gait); walking_frame: hip_l, hip_r.
void PoseJoints(const AgentSpec& spec, const AgentState& state, double time_s, double* angles_out);

/// The pose label of the ground truth (docs/poses.md): the pose's name; an upright person
/// "walking" when `moving` (the ground truth's flag, docs/ground_truth.md), else "standing"; aid
/// users "seated_wheelchair", "crutches", "walking_frame". `seated_person`: the second person
/// of a push_wheelchair.
std::string_view PoseLabel(const AgentSpec& spec, bool moving, bool seated_person);

/// A sitting person's hips are this far behind the footprint centre, over the seat (m).
inline constexpr double kSeatBehind_m = 0.15;
/// Where a sitting person's seat must be: under the hips.
Eigen::Vector2d SeatPoint_W(const AgentSpec& spec);

/// Distance travelled (m) per full cycle of the kind's gait (walkers: 2 steps of 0.415 H,
/// Dean 1965 / Hoff 1976; wheelchairs: one push).
double GaitCycleLength(const AgentSpec& spec);

/// Radius of a wheelchair's rear wheels (m); their hinge angle is odometer_m / radius.
double RearWheelRadius();

/// Height above the floor (m) of the highest head's centre.
double HeadHeight(const AgentSpec& spec);
/// Height of the body centroid used for ground-truth depth (m).
double CentroidHeight(const AgentSpec& spec);
/// Height of the top of the agent (m).
double TopHeight(const AgentSpec& spec);

}  // namespace crowdbench::crowds
