#pragma once
// Agents of the crowd: what the scenario asks for (AgentSpec) and where each one is at a time
// (AgentState). Frame: world W, z up, positions on the floor plane in metres.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/config.h"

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

/// The kinds by their names in a scenario, in AgentKind order.
inline constexpr std::array<std::pair<std::string_view, AgentKind>, kAgentKindCount> kKindNames{{
    {"person", AgentKind::kPerson},
    {"child", AgentKind::kChild},
    {"standing", AgentKind::kStanding},
    {"wheelchair", AgentKind::kWheelchair},
    {"push_wheelchair", AgentKind::kPushWheelchair},
    {"crutches", AgentKind::kCrutches},
    {"walking_frame", AgentKind::kWalkingFrame},
}};
std::string_view KindName(AgentKind kind);

/// Share of each kind, indexed by AgentKind, as a map `kind: weight` (absent kinds weigh 0).
/// `allow_standing`: whether the standing kind may be given (flows release walkers only).
void VisitKindWeights(config::Archive& a, const config::Key& k,
                      std::array<double, kAgentKindCount>* weights, bool allow_standing);

/// What an agent does when it reaches the end of its path (kLeave: it leaves the scene there;
/// social-force agents only).
enum class PathEnd { kStop, kLoop, kBounce, kLeave };
std::string_view PathEndName(PathEnd end);
inline constexpr std::array<std::pair<std::string_view, PathEnd>, 4> kPathEndNames{{
    {"stop", PathEnd::kStop}, {"loop", PathEnd::kLoop}, {"bounce", PathEnd::kBounce},
    {"leave", PathEnd::kLeave}}};

/// Clothing and skin colours, linear RGB in [0, 1]. `pattern` 0 = plain; 1 = checks;
/// 2 = speckle (textured clothing gives optical flow something to hold on to).
struct Appearance {
  Eigen::Vector3f shirt_rgb{0.2f, 0.3f, 0.7f};
  Eigen::Vector3f trousers_rgb{0.15f, 0.15f, 0.2f};
  Eigen::Vector3f skin_rgb{0.85f, 0.67f, 0.55f};
  Eigen::Vector3f hair_rgb{0.12f, 0.08f, 0.05f};
  int pattern = 0;
};
/// Clothing patterns by their names in a scenario (Appearance::pattern).
inline constexpr std::array<std::pair<std::string_view, int>, 3> kPatternNames{{
    {"plain", 0}, {"checks", 1}, {"speckle", 2}}};

/// Colours a scenario fixes for one agent; the rest are drawn from the seed.
struct AppearanceOverride {
  std::optional<Eigen::Vector3f> shirt_rgb, trousers_rgb, skin_rgb, hair_rgb;
  std::optional<int> pattern;
  void ApplyTo(Appearance* look) const;
  void Serialize(config::Archive& a);
};

/// Who moves the agent: its exact polyline (scripted), the social force model walking its
/// path as a route of waypoints, or a flow (a pooled body, inactive until a flow fills it).
enum class Motion { kScripted, kSocialForce, kPool };
std::string_view MotionName(Motion motion);
/// The motions a scenario may ask for (pooled bodies come from flows, never from the file).
inline constexpr std::array<std::pair<std::string_view, Motion>, 2> kMotionNames{{
    {"scripted", Motion::kScripted}, {"social_force", Motion::kSocialForce}}};

/// What a person does with their body (docs/poses.md). kUpright is the gait of the kind: standing
/// still or walking. The others apply to the person, child and standing kinds; bending, leaning,
/// sitting and crouching to someone who stays put (a one-point path).
enum class Pose {
  kUpright,      ///< Standing or walking, as the motion gives.
  kRunning,      ///< Running gait: longer strides, forward lean, bent-arm swing.
  kBending,      ///< Bent forward at the hips to pick something up.
  kLeaning,      ///< Leaning back against a wall or a pillar behind.
  kSitting,      ///< Seated on a bench or chair (an obstacle of seat height under it).
  kCrouching,    ///< Squatting, heels under the hips.
  kHandsUp,      ///< Both arms raised above the head.
  kWaving,       ///< The right arm raised sideways, waving.
  kCarryingBox,  ///< A box held in front with both arms.
  kCarryingBag,  ///< A bag in the right hand.
  kTalking,      ///< Standing and gesturing (a group facing each other: facing_deg).
  kTouching,     ///< The right hand on the shoulder of whoever stands beside.
};
inline constexpr int kPoseCount = 12;
inline constexpr std::array<std::pair<std::string_view, Pose>, kPoseCount> kPoseNames{{
    {"upright", Pose::kUpright},         {"running", Pose::kRunning},
    {"bending", Pose::kBending},         {"leaning", Pose::kLeaning},
    {"sitting", Pose::kSitting},         {"crouching", Pose::kCrouching},
    {"hands_up", Pose::kHandsUp},        {"waving", Pose::kWaving},
    {"carrying_box", Pose::kCarryingBox}, {"carrying_bag", Pose::kCarryingBag},
    {"talking", Pose::kTalking},         {"touching", Pose::kTouching},
}};
std::string_view PoseName(Pose pose);
/// Whether the pose keeps its person in place (a one-point path).
bool PoseStaysPut(Pose pose);
/// Seat heights a sitting person accepts (m): chair and bench seats (BS EN 1729 sizes 4–7,
/// 0.35–0.51 m; bar-stool height excluded).
inline constexpr double kMinSeatHeight_m = 0.30, kMaxSeatHeight_m = 0.60;

/// Agent ids (and spawner.first_id) lie in [0, kMaxAgentId].
inline constexpr int kMaxAgentId = 1000000000;
/// Consecutive path points closer than this (m) repeat each other.
inline constexpr double kSamePoint_m = 1e-6;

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
  /// What the scenario fixed of `appearance`; the rest is drawn from the seed.
  AppearanceOverride appearance_given;
  Pose pose = Pose::kUpright;
  /// One-point path: the direction it faces (deg from +x towards +y); a walker faces its way.
  double facing_deg = 0.0;
  /// Sitting: top of the seat (m). The scenario sets it from the obstacle under the seat.
  double seat_height_m = 0.45;

  /// The keys of one entry of a scenario's `agents` (its id defaults to the list position + 1,
  /// set by the caller; its height to the kind's mean stature).
  void Serialize(config::Archive& a);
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
