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

/// Kinds of agent. The five person classes of the mobility-aids paper (seed 001) will map onto
/// these one-to-one; this version builds walking pedestrians.
enum class AgentKind { kPerson };

std::string_view KindName(AgentKind kind);
/// @return the kind called `name`, or nullopt.
std::optional<AgentKind> KindFromName(std::string_view name);
/// All kind names, for error messages ("allowed: person").
std::string AllKindNames();

/// What an agent does when it reaches the end of its path.
enum class PathEnd { kStop, kLoop, kBounce };
std::string_view PathEndName(PathEnd end);
std::optional<PathEnd> PathEndFromName(std::string_view name);

/// Clothing and skin colours, linear RGB in [0, 1].
struct Appearance {
  Eigen::Vector3f shirt_rgb{0.2f, 0.3f, 0.7f};
  Eigen::Vector3f trousers_rgb{0.15f, 0.15f, 0.2f};
  Eigen::Vector3f skin_rgb{0.85f, 0.67f, 0.55f};
};

struct AgentSpec {
  int id = 0;  ///< Unique, ≥ 0; the id in the ground truth.
  AgentKind kind = AgentKind::kPerson;
  std::vector<Eigen::Vector2d> path_m;  ///< Polyline on the floor, ≥ 1 point (1 = standing).
  double speed_mps = 1.34;              ///< Walking speed (Weidmann 1993: 1.34 ± 0.26 m/s).
  double start_time_s = 0.0;            ///< Waits at path_m[0] until then.
  PathEnd end = PathEnd::kStop;
  double height_m = 1.75;  ///< Stature; the body plan scales with it.
  Appearance appearance;
};

/// An agent at one instant, from the motion model (exact: never differentiated from noisy data).
struct AgentState {
  int id = 0;
  AgentKind kind = AgentKind::kPerson;
  Eigen::Vector2d p_W{0.0, 0.0};  ///< Footprint centre (m).
  Eigen::Vector2d v_W{0.0, 0.0};  ///< Velocity (m/s).
  double heading_rad = 0.0;       ///< Facing direction, from +x towards +y.
  double gait_phase_rad = 0.0;    ///< Walking cycle phase; advances with distance travelled.
  double speed_mps = 0.0;         ///< |v_W|.
};

}  // namespace crowdbench::crowds
