#pragma once
// Agents of the crowd: what the scenario asks for (AgentSpec) and where each one is at a time
// (AgentState). Frame: world W, z up, positions on the floor plane in metres.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace crowdbench::crowds {

/// Kinds of agent. Each maps onto one class of the mobility-aids paper (seed 001): person
/// (adult, child, standing), wheelchair, push_wheelchair, crutches, walking_frame. Sizes,
/// speeds and footprints per kind: crowds/kinds.h.
enum class AgentKind {
  kPerson,         ///< Adult pedestrian.
  kChild,          ///< Child pedestrian.
  kStanding,       ///< Adult standing or waiting (turns, does not walk).
  kWheelchair,     ///< Person in a self-propelled manual wheelchair.
  kPushWheelchair, ///< Pedestrian pushing a person in a wheelchair: one agent, two people.
  kCrutches,       ///< Person on two forearm crutches.
  kWalkingFrame,   ///< Person with a wheeled walking frame (rollator).
};
inline constexpr int kAgentKindCount = 7;

std::string_view KindName(AgentKind kind);
/// @return the kind called `name`, or nullopt.
std::optional<AgentKind> KindFromName(std::string_view name);
/// All kind names, for error messages ("person, child, …").
std::string AllKindNames();

/// What an agent does when it reaches the end of its path (kLeave: it leaves the scene there;
/// social-force agents only).
enum class PathEnd { kStop, kLoop, kBounce, kLeave };
std::string_view PathEndName(PathEnd end);
std::optional<PathEnd> PathEndFromName(std::string_view name);

/// Clothing and skin colours, linear RGB in [0, 1]. `pattern` 0 = plain; 1 = checks;
/// 2 = speckle (textured clothing gives optical flow something to hold on to).
struct Appearance {
  Eigen::Vector3f shirt_rgb{0.2f, 0.3f, 0.7f};
  Eigen::Vector3f trousers_rgb{0.15f, 0.15f, 0.2f};
  Eigen::Vector3f skin_rgb{0.85f, 0.67f, 0.55f};
  Eigen::Vector3f hair_rgb{0.12f, 0.08f, 0.05f};
  int pattern = 0;
};

/// Who moves the agent: its exact polyline (scripted), the social force model walking its
/// path as a route of waypoints, or a flow (a pooled body, inactive until a flow fills it).
enum class Motion { kScripted, kSocialForce, kPool };
std::string_view MotionName(Motion motion);
std::optional<Motion> MotionFromName(std::string_view name);

struct AgentSpec {
  int id = 0;  ///< Unique, ≥ 0; the id in the ground truth (pooled bodies: of the body only).
  AgentKind kind = AgentKind::kPerson;
  Motion motion = Motion::kScripted;
  int pool_flow = -1;  ///< kPool: index of the flow the body serves.
  std::vector<Eigen::Vector2d> path_m;  ///< Polyline on the floor, ≥ 1 point (1 = standing).
  double speed_mps = 1.34;              ///< Walking speed (Weidmann 1993: 1.34 ± 0.26 m/s).
  double start_time_s = 0.0;            ///< Waits at path_m[0] until then.
  PathEnd end = PathEnd::kStop;
  /// Stature of the person (m); the body plan scales with it. For push_wheelchair: the pusher;
  /// the seated person's stature is `second_height_m`.
  double height_m = 1.75;
  double second_height_m = 1.70;
  Appearance appearance;
  Appearance second_appearance;  ///< push_wheelchair: the seated person.
};

/// An agent at one instant, from the motion model (exact: never differentiated from noisy data).
struct AgentState {
  int id = 0;
  AgentKind kind = AgentKind::kPerson;
  bool active = true;             ///< False while a pooled body waits for its next arrival.
  Eigen::Vector2d p_W{0.0, 0.0};  ///< Footprint centre (m).
  Eigen::Vector2d v_W{0.0, 0.0};  ///< Velocity (m/s).
  double heading_rad = 0.0;       ///< Facing direction, from +x towards +y.
  double gait_phase_rad = 0.0;    ///< Walking cycle phase; advances with distance travelled.
  double speed_mps = 0.0;         ///< |v_W|.
  double odometer_m = 0.0;        ///< Distance travelled since the arrival (wheels turn with it).
  int group_id = -1;              ///< Group the agent walks with; -1 = alone.
};

}  // namespace crowdbench::crowds
