// The robot's drive model, safety stop and odometry against expectations derived here from
// their definitions (docs/robot.md), not from the code's output.

#include "robot/robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace crowdbench::robot {
namespace {

constexpr double kFrame_s = 1.0 / 15.0;

RobotConfig Straight(double length_m) {
  RobotConfig c;
  c.motion = Motion::kRoute;
  c.route_m = {{length_m, 0.0}};
  c.speed_mps = 0.6;
  c.accel_mps2 = 0.5;
  return c;
}

/// Frames until the robot stands on its last route point (or `max_frames`).
int FramesToArrive(Robot* robot, const Eigen::Vector2d& goal, int max_frames = 10000) {
  for (int k = 0; k < max_frames; ++k) {
    if ((robot->pose().p_m - goal).norm() < 1e-9 && robot->speed_mps() < 1e-9) return k;
    robot->Step(kFrame_s, {}, std::nullopt);
  }
  return max_frames;
}

// A 4 m straight route at 0.6 m/s with 0.5 m/s² acceleration: speeding up and braking each take
// v / a = 1.2 s over v² / 2a = 0.36 m, so the trip takes 1.2 + (4 − 0.72) / 0.6 + 1.2 = 7.87 s.
// One frame of slack either way for the discrete steps and the braking curve's last frame.
TEST(RobotTest, StraightRouteTakesItsKinematicTime) {
  Robot robot(Straight(4.0));
  const double t_s = FramesToArrive(&robot, {4.0, 0.0}) * kFrame_s;
  EXPECT_NEAR(t_s, 7.87, 0.25);
  EXPECT_NEAR(robot.odometer_m(), 4.0, 1e-9);
  EXPECT_NEAR(robot.pose().theta_rad, 0.0, 1e-12);
}

// A goal straight behind: it turns on the spot at the turn rate (90 °/s) before it drives.
TEST(RobotTest, TurnsOnTheSpotAtItsTurnRate) {
  RobotConfig c = Straight(0.0);
  c.route_m = {{-3.0, 0.0}};
  c.turn_rate_dps = 90.0;
  Robot robot(c);
  for (int k = 0; k < 15; ++k) robot.Step(kFrame_s, {}, std::nullopt);  // 1 s
  EXPECT_NEAR(std::abs(robot.pose().theta_rad), M_PI / 2, 1e-9);
  EXPECT_NEAR(robot.pose().p_m.norm(), 0.0, 1e-12) << "drove while the goal was 90° off";
  EXPECT_LT(FramesToArrive(&robot, {-3.0, 0.0}) * kFrame_s, 10.0);
}

TEST(RobotTest, LoopAndBounceComeBackToTheStart) {
  for (RouteEnd end : {RouteEnd::kLoop, RouteEnd::kBounce}) {
    RobotConfig c = Straight(2.0);
    c.route_m = {{2.0, 0.0}, {2.0, 1.0}};
    c.at_end = end;
    Robot robot(c);
    double nearest_start = 1e9;
    for (int k = 0; k < 15 * 30; ++k) {
      robot.Step(kFrame_s, {}, std::nullopt);
      if (robot.odometer_m() > 3.5) nearest_start = std::min(nearest_start, robot.pose().p_m.norm());
    }
    EXPECT_LT(nearest_start, 1e-9) << "at_end " << static_cast<int>(end);
  }
}

// The safety stop: a person (disc of 0.23 m) 1.5 m ahead in the lane. The robot must stand
// still with its footprint at least stop_distance_m (0.3) from theirs, and not far short of it
// (it may brake a frame early: 0.6 m/s × 1/15 s = 4 cm).
TEST(RobotTest, StopsShortOfAPersonInItsLaneOnly) {
  const Disc person{{1.5, 0.1}, 0.23};
  Robot robot(Straight(4.0));
  for (int k = 0; k < 15 * 10; ++k) robot.Step(kFrame_s, {person}, std::nullopt);
  const double gap = (person.center_m - robot.pose().p_m).norm() - 0.25 - 0.23;
  EXPECT_GE(gap, 0.3 - 1e-9);
  EXPECT_LT(gap, 0.3 + 0.05);
  EXPECT_EQ(robot.speed_mps(), 0.0);
  EXPECT_TRUE(robot.blocked());
  // Beside its way (0.05 m farther off the axis than 0.25 + 0.3 + 0.23): it drives past.
  Robot past(Straight(4.0));
  const Disc beside{{1.5, 0.83}, 0.23};
  int frames = 0;
  while (frames < 15 * 20 && (past.pose().p_m - Eigen::Vector2d(4.0, 0.0)).norm() > 1e-9) {
    past.Step(kFrame_s, {beside}, std::nullopt);
    ++frames;
  }
  EXPECT_LT(frames * kFrame_s, 8.2);
}

// Follow: the person walks away along +x at 1 m/s; the robot (top speed 1.2 m/s) settles at
// the gap it is told to hold; the proportional controller lags by v / gain = 1 m/s ÷ 1 /s.
TEST(RobotTest, FollowHoldsTheGapBehindAWalkingPerson) {
  RobotConfig c;
  c.motion = Motion::kFollow;
  c.agent = 1;
  c.distance_m = 1.5;
  c.speed_mps = 1.2;
  c.accel_mps2 = 1.0;
  Robot robot(c);
  Eigen::Vector2d person(3.0, 0.0);
  for (int k = 0; k < 15 * 20; ++k) {
    person.x() += 1.0 * kFrame_s;
    robot.Step(kFrame_s, {}, person);
  }
  EXPECT_NEAR((person - robot.pose().p_m).norm(), 1.5 + 1.0, 0.1);
}

// Guide: the robot drives its route only while the person is within distance_m.
TEST(RobotTest, GuideWaitsForThePersonWhoLagsBehind) {
  RobotConfig c = Straight(6.0);
  c.motion = Motion::kGuide;
  c.agent = 1;
  c.distance_m = 2.0;
  Robot robot(c);
  for (int k = 0; k < 15 * 5; ++k) robot.Step(kFrame_s, {}, Eigen::Vector2d(-3.0, 0.0));
  EXPECT_EQ(robot.odometer_m(), 0.0) << "left a person 3 m behind";
  for (int k = 0; k < 15 * 5; ++k) robot.Step(kFrame_s, {}, robot.pose().p_m - Eigen::Vector2d(1.0, 0));
  EXPECT_GT(robot.odometer_m(), 1.5);
}

// A box footprint is covered by its discs: every point of the box lies in one of them.
TEST(RobotTest, BoxDiscsCoverTheBox) {
  Footprint f;
  f.shape = Shape::kBox;
  f.length_m = 0.9;
  f.width_m = 0.5;
  const std::vector<Disc> discs = f.DiscsInBase();
  for (double x = -0.45; x <= 0.45 + 1e-9; x += 0.01) {
    for (double y = -0.25; y <= 0.25 + 1e-9; y += 0.01) {
      bool covered = false;
      for (const Disc& d : discs) covered = covered || (Eigen::Vector2d(x, y) - d.center_m).norm() <= d.radius_m + 1e-9;
      ASSERT_TRUE(covered) << x << ", " << y;
    }
  }
  for (const Disc& d : discs) EXPECT_LE(std::abs(d.center_m.y()) + d.radius_m, 1.12 * 0.25);
}

// Odometry noise is a random walk in distance: after D = 4 m straight the across-track error's
// sd is translation_sd_m · √D = 0.02 · 2 = 0.04 m whatever the frame rate. 600 runs give the sd
// to ±1/√(2·600) ≈ 3 % (one standard error), so 10 % is over three standard errors.
TEST(OdometryTest, DriftIsARandomWalkIndependentOfTheFrameRate) {
  OdometryNoise noise;
  noise.translation_sd_m = 0.02;
  for (double rate_hz : {15.0, 60.0}) {
    double sum2 = 0;
    const int runs = 600;
    const int steps = static_cast<int>(std::round(4.0 / 0.6 * rate_hz));
    for (int run = 0; run < runs; ++run) {
      Odometry odometry({}, noise, 1000 + run);
      Pose2 at;
      for (int k = 0; k < steps; ++k) {
        Pose2 next = at;
        next.p_m.x() += 4.0 / steps;
        odometry.Integrate(at, next);
        at = next;
      }
      sum2 += std::pow(odometry.pose().p_m.y() - at.p_m.y(), 2);
    }
    EXPECT_NEAR(std::sqrt(sum2 / runs), 0.04, 0.004) << rate_hz << " Hz";
  }
}

// Heading noise per metre: after 4 m the heading's sd is 0.01 rad/√m · 2 = 0.02 rad; per radian
// of turning: a quarter turn on the spot (π/2 rad) gives 0.02 · √(π/2) rad.
TEST(OdometryTest, HeadingDriftGrowsWithDistanceAndTurn) {
  OdometryNoise noise;
  noise.heading_sd_rad_per_m = 0.01;
  noise.heading_sd_rad_per_rad = 0.02;
  double straight2 = 0, turn2 = 0;
  const int runs = 600;
  for (int run = 0; run < runs; ++run) {
    Odometry straight({}, noise, 5000 + run), turn({}, noise, 9000 + run);
    Pose2 at, spin;
    for (int k = 0; k < 100; ++k) {
      Pose2 next = at, next_spin = spin;
      next.p_m.x() += 0.04;
      next_spin.theta_rad += M_PI / 2 / 100;
      straight.Integrate(at, next);
      turn.Integrate(spin, next_spin);
      at = next, spin = next_spin;
    }
    straight2 += std::pow(straight.pose().theta_rad, 2);
    turn2 += std::pow(WrapAngle_rad(turn.pose().theta_rad - M_PI / 2), 2);
  }
  EXPECT_NEAR(std::sqrt(straight2 / runs), 0.02, 0.002);
  EXPECT_NEAR(std::sqrt(turn2 / runs), 0.02 * std::sqrt(M_PI / 2), 0.0025);
}

TEST(OdometryTest, ScaleErrorStretchesTheDistanceAndNoNoiseIsExact) {
  OdometryNoise noise;
  noise.scale_error = 0.01;
  Odometry scaled({}, noise, 1), exact({}, OdometryNoise{}, 1);
  Pose2 at;
  for (int k = 0; k < 50; ++k) {
    Pose2 next = at;
    next.p_m += Eigen::Vector2d(0.08, 0.0);
    next.theta_rad += 0.01;
    scaled.Integrate(at, next);
    exact.Integrate(at, next);
    at = next;
  }
  EXPECT_NEAR(exact.pose().p_m.x(), at.p_m.x(), 1e-12);
  EXPECT_NEAR(exact.pose().theta_rad, at.theta_rad, 1e-12);
  // Every increment stretched by 1 %: the whole arc too, from the start.
  EXPECT_NEAR(scaled.pose().p_m.norm(), 1.01 * at.p_m.norm(), 1e-9);
}

TEST(RouteProblemTest, NamesTheLegThatHitsAPillarAndThePointOutsideTheHall) {
  RobotConfig c = Straight(8.0);
  c.route_m = {{4.0, 3.0}, {8.0, 3.0}};
  const Obstructions pillars{{{{6.0, 3.2}, 0.3}}, {}, {}};
  const auto hit = RouteProblem(c, {-2, -8}, {18, 8}, pillars);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->first, 1);  // the leg that ends on route_m[1]
  c.route_m = {{4.0, 7.9}};
  const auto out = RouteProblem(c, {-2, -8}, {18, 8}, {});
  ASSERT_TRUE(out);
  EXPECT_EQ(out->first, 0);
  c.route_m = {{4.0, 3.0}, {8.0, 3.5}};
  EXPECT_FALSE(RouteProblem(c, {-2, -8}, {18, 8}, Obstructions{{{{6.0, 2.5}, 0.2}}, {}, {}}));
}

// A wall across x = 6 with a 1 m door between y = 1 and 2 (pieces 0.2 m thick, their boxes
// reaching 0.1 m past each end: 0.8 m clear): a leg through the door's middle keeps 0.4 m from
// either piece's box, more than the footprint's 0.25 m; a leg at y = 3 goes through the wall; a
// leg at y = 1.3 passes 0.1 m from the lower piece's box, less than the footprint; a point inside
// an obstacle is named.
TEST(RouteProblemTest, NamesTheLegThatHitsAWallAndLetsOneThroughADoor) {
  RobotConfig c = Straight(8.0);
  ASSERT_NEAR(c.footprint.BoundRadius_m(), 0.25, 1e-12);
  const Obstructions wall{{}, {{{6.0, -2.0}, {6.0, 1.0}, 0.1}, {{6.0, 2.0}, {6.0, 5.0}, 0.1}}, {}};
  c.position_m = {4.0, 1.5};
  c.route_m = {{8.0, 1.5}};
  EXPECT_FALSE(RouteProblem(c, {-2, -8}, {18, 8}, wall));
  c.route_m = {{8.0, 3.0}};
  const auto through = RouteProblem(c, {-2, -8}, {18, 8}, wall);
  ASSERT_TRUE(through);
  EXPECT_EQ(through->first, 0);
  EXPECT_NE(through->second.find("passes through the wall from [6, 2] to [6, 5]"), std::string::npos)
      << through->second;
  c.position_m = {4.0, 1.3};
  c.route_m = {{8.0, 1.3}};
  const auto close = RouteProblem(c, {-2, -8}, {18, 8}, wall);
  ASSERT_TRUE(close);
  EXPECT_NE(close->second.find("passes 0.1 m from the wall from [6, -2] to [6, 1]"), std::string::npos)
      << close->second;
  const Obstructions box{{}, {}, {{{10.0, -1.0}, {12.0, -1.0}, {12.0, 1.0}, {10.0, 1.0}}}};
  c.position_m = {0.0, 0.0};
  c.route_m = {{4.0, 0.0}, {11.0, 0.0}};
  const auto inside = RouteProblem(c, {-2, -8}, {18, 8}, box);
  ASSERT_TRUE(inside);
  EXPECT_EQ(inside->first, 1);
  EXPECT_NE(inside->second.find("[11, 0] lies inside the obstacle at [10, -1]"), std::string::npos)
      << inside->second;
}

}  // namespace
}  // namespace crowdbench::robot
