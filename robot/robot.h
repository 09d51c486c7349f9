#pragma once
// The robot that carries the sensor: a body on the floor that people walk around, driven
// statically, along a scripted route, or by a person it guides or follows; and its wheel
// odometry, the pose estimate a real robot would hand to its perception.
//
// Frames: W world (z up); B the robot's base, on the floor under its footprint centre, x
// forward, y left. Inputs per step: dt, the people's footprint discs (safety stop) and, for
// guide / follow, the named person's position. Outputs: the true pose (ground truth), the
// odometry pose (what perception gets) and the footprint discs the crowd keeps off.
// docs/robot.md describes the motion, the safety stop and the odometry model.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/config.h"
#include "common/rng.h"

namespace crowdbench::robot {

/// A pose on the floor: position (m) and heading (rad, from +x towards +y).
struct Pose2 {
  Eigen::Vector2d p_m{0.0, 0.0};
  double theta_rad = 0.0;
  /// The base frame B in the world (z = 0).
  Eigen::Isometry3d X_WB() const;
};

/// A disc on the floor (the crowd's obstacle shape).
struct Disc {
  Eigen::Vector2d center_m;
  double radius_m;
};

/// A straight piece of wall as built: the segment a–b thickened to half_thickness_m on each
/// side, reaching that far past a and b.
struct WallSegment {
  Eigen::Vector2d a_m, b_m;
  double half_thickness_m;
  bool obstacle_side = false;  ///< a side of an obstacle, not an inner wall (for messages)
};

/// What a route must keep clear of besides the hall's own walls.
struct Obstructions {
  std::vector<Disc> pillars;
  std::vector<WallSegment> walls;                    ///< inner walls and obstacles' edges
  std::vector<std::vector<Eigen::Vector2d>> solids;  ///< obstacles' outlines (no point inside)
};

enum class Shape { kDisc, kBox };
inline constexpr std::array<std::pair<std::string_view, Shape>, 2> kShapeNames{{
    {"disc", Shape::kDisc}, {"box", Shape::kBox}}};

struct Footprint {
  Shape shape = Shape::kDisc;
  double radius_m = 0.25;  ///< disc
  double length_m = 0.6;   ///< box, along x (forward)
  double width_m = 0.45;   ///< box, along y
  double height_m = 0.35;  ///< height of the base (the mast rises from it to the sensor)

  /// Discs in B that cover the footprint (a box: a row of discs along its length whose union
  /// holds the box, reaching at most 12 % beyond its half width).
  std::vector<Disc> DiscsInBase() const;
  /// The largest distance of the footprint's edge from its centre (m).
  double BoundRadius_m() const;
  /// Whether a point of B lies on the footprint.
  bool Contains(const Eigen::Vector2d& p_B) const;
  /// Distance of a point of B from the footprint's edge (m; negative inside a disc, 0 inside a box).
  double Distance_m(const Eigen::Vector2d& p_B) const;

  void Serialize(config::Archive& a);
};

/// static: stands at its pose. route: drives route_m (from its start). guide: drives the route
/// but waits while `agent` is more than distance_m behind. follow: drives towards `agent` and
/// holds distance_m from it.
enum class Motion { kStatic, kRoute, kGuide, kFollow };
inline constexpr std::array<std::pair<std::string_view, Motion>, 4> kMotionNames{{
    {"static", Motion::kStatic}, {"route", Motion::kRoute}, {"guide", Motion::kGuide},
    {"follow", Motion::kFollow}}};

/// At the end of the route: stop there, start again from the first point (loop: back to the
/// start pose first), or drive it back (bounce).
enum class RouteEnd { kStop, kLoop, kBounce };
inline constexpr std::array<std::pair<std::string_view, RouteEnd>, 3> kRouteEndNames{{
    {"stop", RouteEnd::kStop}, {"loop", RouteEnd::kLoop}, {"bounce", RouteEnd::kBounce}}};

/// Wheel odometry's errors (docs/robot.md). Each frame's increment gets independent Gaussian
/// errors whose variance grows linearly with its length and turn, so the drift is a random walk
/// that does not depend on the frame rate: after D metres the position's sd from this term is
/// translation_sd_m · √(D / 1 m). scale_error is systematic (a wheel radius off by that share).
struct OdometryNoise {
  double translation_sd_m = 0.0;        ///< along and across track, after 1 m of travel
  double heading_sd_rad_per_m = 0.0;    ///< heading error after 1 m of travel
  double heading_sd_rad_per_rad = 0.0;  ///< heading error after 1 rad of turning
  double scale_error = 0.0;             ///< odometry distance = true distance × (1 + this)
  std::optional<uint64_t> seed;         ///< the noise's own seed; else the scenario's

  bool Enabled() const {
    return translation_sd_m > 0 || heading_sd_rad_per_m > 0 || heading_sd_rad_per_rad > 0 ||
           scale_error != 0;
  }
  void Serialize(config::Archive& a);
};

struct RobotConfig {
  Eigen::Vector2d position_m{0.0, 0.0};  ///< start pose
  double heading_deg = 0.0;
  Footprint footprint;
  Motion motion = Motion::kStatic;
  std::vector<Eigen::Vector2d> route_m;  ///< route / guide: the points after the start
  RouteEnd at_end = RouteEnd::kStop;
  double speed_mps = 0.6;
  double turn_rate_dps = 90.0;
  double accel_mps2 = 0.5;
  /// Stops while a person's footprint lies within this distance ahead of its own (in its lane).
  double stop_distance_m = 0.3;
  std::optional<int> agent;  ///< guide / follow: the person's agent id
  double distance_m = 1.5;   ///< guide: the most the person may lag; follow: the gap held
  OdometryNoise odometry;

  Pose2 Start() const;
  void Serialize(config::Archive& a);
};

/// The robot's motion. Deterministic: no randomness (the odometry's noise is separate).
class Robot {
 public:
  explicit Robot(const RobotConfig& config);
  const RobotConfig& config() const { return config_; }
  const Pose2& pose() const { return pose_; }
  double speed_mps() const { return speed_; }
  /// Metres driven so far.
  double odometer_m() const { return odometer_m_; }
  /// The footprint's discs in W now.
  std::vector<Disc> Discs() const;
  /// Whether the robot waited for someone in its way during the last step.
  bool blocked() const { return blocked_; }

  /// Drives for dt_s. `people`: every person's footprint discs in W; `agent_p_W`: where the
  /// guided or followed person is (nullopt: not in the scene, the robot waits).
  void Step(double dt_s, const std::vector<Disc>& people,
            const std::optional<Eigen::Vector2d>& agent_p_W);

 private:
  /// Where to head and how fast, before the speed, acceleration and safety limits.
  std::pair<std::optional<Eigen::Vector2d>, double> Target(
      const std::optional<Eigen::Vector2d>& agent_p_W);
  void AdvanceWaypoint();
  /// How far (m) it may drive ahead before its footprint comes within stop_distance_m of anyone.
  double FreeAhead_m(const std::vector<Disc>& people) const;

  RobotConfig config_;
  std::vector<Eigen::Vector2d> route_;  // start + route_m
  size_t next_ = 1;                      // index into route_ of the point driven to
  int direction_ = 1;                    // bounce: +1 forward, −1 back
  bool done_ = false;
  Pose2 pose_;
  double speed_ = 0.0;
  double odometer_m_ = 0.0;
  bool blocked_ = false;
};

/// Dead reckoning from the true motion's increments with OdometryNoise.
class Odometry {
 public:
  Odometry(const Pose2& start, const OdometryNoise& noise, uint64_t seed);
  /// Adds the increment from `before` to `after` (true poses of consecutive frames).
  void Integrate(const Pose2& before, const Pose2& after);
  const Pose2& pose() const { return pose_; }

 private:
  OdometryNoise noise_;
  Rng rng_;
  Pose2 pose_;
};

/// The route's first problem, as (index of route_m or -1 for the start, message): a point
/// outside `inside_min_m`..`inside_max_m` shrunk by the footprint, a route point inside a solid, or a leg
/// that passes within the footprint's radius of a pillar disc or a wall piece (the piece's box,
/// taken as the capsule round its segment lengthened by its half thickness at each end, which
/// holds the box).
std::optional<std::pair<int, std::string>> RouteProblem(const RobotConfig& config,
                                                        const Eigen::Vector2d& inside_min_m,
                                                        const Eigen::Vector2d& inside_max_m,
                                                        const Obstructions& obstructions);

/// Whether a disc of radius_m moving from `from` to `to` comes nearer a pillar or wall piece than
/// its radius (the pieces as in RouteProblem): "the leg … passes … the pillar / wall …", or none.
std::optional<std::string> LegProblem(const Obstructions& obstructions, const Eigen::Vector2d& from,
                                      const Eigen::Vector2d& to, double radius_m);

double WrapAngle_rad(double a);

}  // namespace crowdbench::robot
