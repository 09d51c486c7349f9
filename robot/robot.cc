#include "robot/robot.h"

#include <algorithm>
#include <cmath>

#include "common/geometry.h"

namespace crowdbench::robot {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
/// Heading error (rad) beyond which the robot turns on the spot before it drives on.
constexpr double kTurnInPlace_rad = 45.0 * kDegToRad;
/// Time constant of the follow controller: it closes a gap of 1 m at 1 m/s (capped).
constexpr double kFollowGain_per_s = 1.0;

Eigen::Vector2d Rotate(const Eigen::Vector2d& v, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace

double WrapAngle_rad(double a) { return std::remainder(a, 2.0 * M_PI); }

Eigen::Isometry3d Pose2::X_WB() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(theta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(p_m.x(), p_m.y(), 0.0);
  return X;
}

// ---------------------------------------------------------------------------------------------
// Footprint

std::vector<Disc> Footprint::DiscsInBase() const {
  if (shape == Shape::kDisc) return {{{0.0, 0.0}, radius_m}};
  // Discs of radius r at most s = w/2 apart along x, the end ones s/2 in from the ends, cover
  // the box when r² ≥ (w/2)² + (s/2)²: r = 0.56 w, 12 % beyond the half width.
  const double half_w = 0.5 * width_m, spacing = half_w;
  const double r = std::hypot(half_w, 0.5 * spacing);
  if (length_m <= spacing) return {{{0.0, 0.0}, std::hypot(half_w, 0.5 * length_m)}};
  const int n = static_cast<int>(std::ceil((length_m - spacing) / spacing - 1e-9)) + 1;
  std::vector<Disc> discs;
  for (int k = 0; k < n; ++k) {
    discs.push_back({{-0.5 * (length_m - spacing) + (length_m - spacing) * k / (n - 1), 0.0}, r});
  }
  return discs;
}

double Footprint::BoundRadius_m() const {
  return shape == Shape::kDisc ? radius_m : std::hypot(0.5 * length_m, 0.5 * width_m);
}

bool Footprint::Contains(const Eigen::Vector2d& q) const {
  if (shape == Shape::kDisc) return q.norm() <= radius_m;
  return std::abs(q.x()) <= 0.5 * length_m && std::abs(q.y()) <= 0.5 * width_m;
}

double Footprint::Distance_m(const Eigen::Vector2d& q) const {
  if (shape == Shape::kDisc) return q.norm() - radius_m;
  const Eigen::Vector2d half(0.5 * length_m, 0.5 * width_m);
  return (q.cwiseAbs() - half).cwiseMax(0.0).norm();
}

void Footprint::Serialize(config::Archive& a) {
  config::VisitEnum<Shape>(a, {"shape", "disc or box"}, &shape, kShapeNames);
  a.Visit({"radius_m", "disc: its radius"}, &radius_m, config::Closed(0.05, 2));
  a.Visit({"length_m", "box: along the robot's heading"}, &length_m, config::Closed(0.1, 4));
  a.Visit({"width_m", "box: across its heading"}, &width_m, config::Closed(0.1, 4));
  a.Visit({"height_m", "height of the base (a mast carries the sensor above it)"}, &height_m,
          config::Closed(0.05, 2));
  if (!a.Reading()) return;
  a.Check(shape == Shape::kBox || !(a.Given("length_m") || a.Given("width_m")),
          a.Given("length_m") ? "length_m" : "width_m", "belongs to shape: box");
  a.Check(shape == Shape::kDisc || !a.Given("radius_m"), "radius_m", "belongs to shape: disc");
}

// ---------------------------------------------------------------------------------------------
// Config

void OdometryNoise::Serialize(config::Archive& a) {
  a.Visit({"translation_sd_m", "sd of the along- and across-track error after 1 m (grows as √distance)"},
          &translation_sd_m, config::Closed(0, 1));
  a.Visit({"heading_sd_rad_per_m", "sd of the heading error after 1 m of travel (grows as √distance)"},
          &heading_sd_rad_per_m, config::Closed(0, 1));
  a.Visit({"heading_sd_rad_per_rad", "sd of the heading error after 1 rad of turning (grows as √angle)"},
          &heading_sd_rad_per_rad, config::Closed(0, 1));
  a.Visit({"scale_error", "systematic: odometry distance = true × (1 + scale_error)"}, &scale_error,
          config::Closed(-0.5, 0.5));
  config::VisitOptional(a, {"seed", "the noise's own seed", "the scenario's"}, &seed);
}

Pose2 RobotConfig::Start() const { return {position_m, heading_deg * kDegToRad}; }

void RobotConfig::Serialize(config::Archive& a) {
  a.Visit({"position_m", "start: the footprint's centre on the floor"}, &position_m);
  a.Visit({"heading_deg", "start: facing, from +x towards +y"}, &heading_deg, config::Closed(-360, 360));
  config::VisitStruct(a, {"footprint", "the base people walk around"}, &footprint);
  config::VisitEnum<Motion>(a, {"motion", "static, route, guide (drives the route, waits for agent) or follow (agent)"},
                            &motion, kMotionNames);
  a.VisitPoints({"route_m", "route, guide: the points driven to after the start"}, &route_m,
                config::kCoordinate);
  config::VisitEnum<RouteEnd>(a, {"at_end", "route end: stop, loop (back to the start) or bounce"},
                              &at_end, kRouteEndNames);
  a.Visit({"speed_mps", "top speed"}, &speed_mps, config::Closed(0, 3));
  a.Visit({"turn_rate_dps", "top turn rate"}, &turn_rate_dps, config::OpenClosed(0, 720));
  a.Visit({"accel_mps2", "top acceleration (it brakes at once for the safety stop)"}, &accel_mps2,
          config::OpenClosed(0, 10));
  a.Visit({"stop_distance_m", "waits while a person is closer than this ahead, in its lane"},
          &stop_distance_m, config::Closed(0, 5));
  config::VisitOptional(a, {"agent", "guide, follow: the person's agent id"}, &agent,
                        config::IntRange{0, 1000000000});
  a.Visit({"distance_m", "guide: the most the person may lag; follow: the gap held"}, &distance_m,
          config::Closed(0.3, 20));
  config::VisitStruct(a, {"odometry", "the pose estimate's errors (methods get this pose)"}, &odometry);
  if (!a.Checking()) return;
  const bool routed = motion == Motion::kRoute || motion == Motion::kGuide;
  if (routed) a.Check(!route_m.empty(), "route_m", "motion route and guide need a route_m");
  if (!routed) a.Check(route_m.empty(), "route_m", "belongs to motion route or guide");
  const bool with_agent = motion == Motion::kGuide || motion == Motion::kFollow;
  if (with_agent) a.Check(agent.has_value(), "agent", "motion guide and follow need the agent's id");
  if (!with_agent) a.Check(!agent.has_value(), "agent", "belongs to motion guide or follow");
}

std::optional<std::pair<int, std::string>> RouteProblem(const RobotConfig& c,
                                                        const Eigen::Vector2d& lo,
                                                        const Eigen::Vector2d& hi,
                                                        const Obstructions& obstructions) {
  const double r = c.footprint.BoundRadius_m();
  std::vector<Eigen::Vector2d> points{c.position_m};
  points.insert(points.end(), c.route_m.begin(), c.route_m.end());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d& p = points[i];
    if ((p.array() - r < lo.array()).any() || (p.array() + r > hi.array()).any()) {
      return std::pair<int, std::string>(
          static_cast<int>(i) - 1, config::Xy(p) + ": the footprint (radius " + config::Num(r) +
                                       " m) leaves the hall " + config::Xy(lo) + " to " + config::Xy(hi));
    }
    // (The start inside one puts the sensor there too, which the mount's check names.)
    for (const std::vector<Eigen::Vector2d>& solid : obstructions.solids)
      if (i > 0 && PointInPolygon(solid, p))
        return std::pair<int, std::string>(
            static_cast<int>(i) - 1, config::Xy(p) + " lies inside the obstacle at " + config::Xy(solid.front()));
  }
  std::vector<std::pair<size_t, size_t>> legs;
  for (size_t i = 0; i + 1 < points.size(); ++i) legs.emplace_back(i, i + 1);
  if (c.at_end == RouteEnd::kLoop && points.size() > 2) legs.emplace_back(points.size() - 1, 0);
  for (const auto& [i, j] : legs)
    if (auto problem = LegProblem(obstructions, points[i], points[j], r))
      return std::pair<int, std::string>(static_cast<int>(j) - 1,
                                         *problem + ": the footprint (radius " + config::Num(r) +
                                             " m) would hit it");
  return std::nullopt;
}

std::optional<std::string> LegProblem(const Obstructions& obstructions, const Eigen::Vector2d& from,
                                      const Eigen::Vector2d& to, double radius_m) {
  const std::string leg = "the leg " + config::Xy(from) + " to " + config::Xy(to) + " passes ";
  for (const Disc& pillar : obstructions.pillars) {
    const double d = SegmentPointDistance(from, to, pillar.center_m);
    if (d < pillar.radius_m + radius_m)
      return leg + config::Num(std::round(d * 1000.0) / 1000.0) + " m from the pillar at " +
             config::Xy(pillar.center_m) + " (radius " + config::Num(pillar.radius_m) + " m)";
  }
  for (const WallSegment& w : obstructions.walls) {
    const Eigen::Vector2d along = (w.b_m - w.a_m).normalized() * w.half_thickness_m;
    const double d = SegmentSegmentDistance(from, to, w.a_m - along, w.b_m + along);
    if (d < w.half_thickness_m + radius_m)
      return leg +
             (d < w.half_thickness_m
                  ? std::string("through")
                  : config::Num(std::round((d - w.half_thickness_m) * 1000.0) / 1000.0) + " m from") +
             (w.obstacle_side ? " the obstacle's side from " : " the wall from ") + config::Xy(w.a_m) +
             " to " + config::Xy(w.b_m);
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Robot

Robot::Robot(const RobotConfig& config) : config_(config), pose_(config.Start()) {
  config::ValidateOrThrow(config_);
  route_.push_back(config_.position_m);
  route_.insert(route_.end(), config_.route_m.begin(), config_.route_m.end());
}

std::vector<Disc> Robot::Discs() const {
  std::vector<Disc> discs = config_.footprint.DiscsInBase();
  for (Disc& d : discs) d.center_m = pose_.p_m + Rotate(d.center_m, pose_.theta_rad);
  return discs;
}

std::pair<std::optional<Eigen::Vector2d>, double> Robot::Target(
    const std::optional<Eigen::Vector2d>& agent_p_W) {
  switch (config_.motion) {
    case Motion::kStatic:
      return {std::nullopt, 0.0};
    case Motion::kFollow: {
      if (!agent_p_W) return {std::nullopt, 0.0};
      const double gap = (*agent_p_W - pose_.p_m).norm() - config_.distance_m;
      return {*agent_p_W, std::clamp(kFollowGain_per_s * gap, 0.0, config_.speed_mps)};
    }
    case Motion::kRoute:
    case Motion::kGuide:
      break;
  }
  if (done_) return {std::nullopt, 0.0};
  double speed = config_.speed_mps;
  if (config_.motion == Motion::kGuide &&
      (!agent_p_W || (*agent_p_W - pose_.p_m).norm() > config_.distance_m)) {
    speed = 0.0;  // waits for the person it guides
  }
  const Eigen::Vector2d goal = route_[next_];
  const bool last = config_.at_end == RouteEnd::kStop && next_ + 1 == route_.size();
  // Stops on the last point: no faster than it can brake from at its acceleration.
  if (last) speed = std::min(speed, std::sqrt(2.0 * config_.accel_mps2 * (goal - pose_.p_m).norm()));
  return {goal, speed};
}

void Robot::AdvanceWaypoint() {
  if (config_.at_end == RouteEnd::kBounce && route_.size() > 1) {
    const int after = static_cast<int>(next_) + direction_;
    if (after < 0 || after >= static_cast<int>(route_.size())) direction_ = -direction_;
    next_ = static_cast<size_t>(static_cast<int>(next_) + direction_);
  } else if (next_ + 1 < route_.size()) {
    ++next_;
  } else if (config_.at_end == RouteEnd::kLoop) {
    next_ = 0;
  } else {
    done_ = true;
  }
}

double Robot::FreeAhead_m(const std::vector<Disc>& people) const {
  // The footprint grown by stop_distance_m: how far it may drive before that touches anyone.
  const Footprint& f = config_.footprint;
  const double margin = config_.stop_distance_m;
  const bool disc = f.shape == Shape::kDisc;
  const double half_w = (disc ? f.radius_m : 0.5 * f.width_m) + margin;
  const double front = disc ? 0.0 : 0.5 * f.length_m;
  double free = 1e9;
  for (const Disc& person : people) {
    const Eigen::Vector2d q = Rotate(person.center_m - pose_.p_m, -pose_.theta_rad);
    const double side = std::abs(q.y());
    if (q.x() <= -front || side >= half_w + person.radius_m) continue;  // behind or beside
    double shift;
    if (disc) {
      const double reach = half_w + person.radius_m;
      shift = q.x() - std::sqrt(std::max(0.0, reach * reach - side * side));
    } else {
      // The grown box: its front face margin ahead, its front corners rounded by the margin.
      const double over = std::max(0.0, side - 0.5 * f.width_m);
      const double reach = margin + person.radius_m;
      shift = q.x() - front - std::sqrt(std::max(0.0, reach * reach - over * over));
    }
    free = std::min(free, std::max(0.0, shift));
  }
  return free;
}

void Robot::Step(double dt_s, const std::vector<Disc>& people,
                 const std::optional<Eigen::Vector2d>& agent_p_W) {
  auto [goal, speed] = Target(agent_p_W);
  if (goal) {
    const Eigen::Vector2d to = *goal - pose_.p_m;
    if (to.norm() > 1e-6) {
      const double error = WrapAngle_rad(std::atan2(to.y(), to.x()) - pose_.theta_rad);
      const double max_turn = config_.turn_rate_dps * kDegToRad * dt_s;
      pose_.theta_rad = WrapAngle_rad(pose_.theta_rad + std::clamp(error, -max_turn, max_turn));
      const double left = WrapAngle_rad(std::atan2(to.y(), to.x()) - pose_.theta_rad);
      speed = std::abs(left) > kTurnInPlace_rad ? 0.0 : speed * std::cos(left);
    }
  }
  // The safety stop: it never drives within stop_distance_m of anyone in its way (it brakes at
  // once when it must).
  const double free = FreeAhead_m(people);
  blocked_ = free <= 1e-9 && speed > 0.0;
  const double safe = free <= 1e-9 ? 0.0 : free / dt_s;
  speed_ = std::min({speed, speed_ + config_.accel_mps2 * dt_s, safe});
  if (speed_ < 1e-9) speed_ = 0.0;
  double step = speed_ * dt_s;
  const bool routed = config_.motion == Motion::kRoute || config_.motion == Motion::kGuide;
  if (routed && goal && step >= (*goal - pose_.p_m).norm()) {
    step = (*goal - pose_.p_m).norm();
    pose_.p_m = *goal;
    AdvanceWaypoint();
  } else {
    pose_.p_m += step * Eigen::Vector2d(std::cos(pose_.theta_rad), std::sin(pose_.theta_rad));
  }
  odometer_m_ += step;
}

// ---------------------------------------------------------------------------------------------
// Odometry

Odometry::Odometry(const Pose2& start, const OdometryNoise& noise, uint64_t seed)
    : noise_(noise), rng_(seed), pose_(start) {}

void Odometry::Integrate(const Pose2& before, const Pose2& after) {
  // The true increment in the frame of `before`, then its errors (docs/robot.md).
  const Eigen::Vector2d d = Rotate(after.p_m - before.p_m, -before.theta_rad);
  const double turn = WrapAngle_rad(after.theta_rad - before.theta_rad);
  const double length = d.norm();
  // Three draws every frame, whatever the increment, so that the stream stays aligned.
  const double n_along = rng_.Normal(), n_across = rng_.Normal(), n_turn = rng_.Normal();
  const double sd_t = noise_.translation_sd_m * std::sqrt(length);
  const double sd_h = std::sqrt(std::pow(noise_.heading_sd_rad_per_m, 2) * length +
                                std::pow(noise_.heading_sd_rad_per_rad, 2) * std::abs(turn));
  const Eigen::Vector2d noisy = d * (1.0 + noise_.scale_error) + Eigen::Vector2d(n_along, n_across) * sd_t;
  pose_.p_m += Rotate(noisy, pose_.theta_rad);
  pose_.theta_rad = WrapAngle_rad(pose_.theta_rad + turn + n_turn * sd_h);
}

}  // namespace crowdbench::robot
