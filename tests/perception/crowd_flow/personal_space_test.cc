#include "perception/crowd_flow/personal_space.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "common/rng.h"

namespace crowdbench::perception::crowd_flow {
namespace {

constexpr double kTol = 1e-12;

Eigen::Vector2d Dir(double rad) { return {std::cos(rad), std::sin(rad)}; }

TEST(KirbyTest, SigmasFromSpeed) {
  // σ_h = max(0.5, 2v), σ_s = 0.67 σ_h, σ_r = 0.5 σ_h (seed 000, Ch. 5).
  const KirbySigmas slow = KirbySigmasForSpeed(0.1);
  EXPECT_DOUBLE_EQ(slow.head_m, 0.5);
  EXPECT_DOUBLE_EQ(slow.side_m, 0.335);
  EXPECT_DOUBLE_EQ(slow.rear_m, 0.25);
  const KirbySigmas fast = KirbySigmasForSpeed(1.0);
  EXPECT_DOUBLE_EQ(fast.head_m, 2.0);
  EXPECT_DOUBLE_EQ(fast.side_m, 1.34);
  EXPECT_DOUBLE_EQ(fast.rear_m, 1.0);
}

TEST(KirbyTest, ValuesAtKnownOffsets) {
  const double gt_one_sigma = std::exp(-0.5);
  for (double v : {0.1, 1.0}) {
    const KirbySigmas s = KirbySigmasForSpeed(v);
    for (double heading : {0.0, 30 * M_PI / 180, -2.0}) {
      const Eigen::Vector2d ahead = Dir(heading), left = Dir(heading + M_PI / 2);
      EXPECT_NEAR(KirbyValue(Eigen::Vector2d::Zero(), heading, v), 1.0, kTol);
      EXPECT_NEAR(KirbyValue(s.head_m * ahead, heading, v), gt_one_sigma, kTol) << v;
      EXPECT_NEAR(KirbyValue(s.side_m * left, heading, v), gt_one_sigma, kTol) << v;
      EXPECT_NEAR(KirbyValue(-s.side_m * left, heading, v), gt_one_sigma, kTol) << v;
      EXPECT_NEAR(KirbyValue(-s.rear_m * ahead, heading, v), gt_one_sigma, kTol) << v;
      // Two sigmas: exp(−2); one sigma along and one across: exp(−1).
      EXPECT_NEAR(KirbyValue(2 * s.head_m * ahead, heading, v), std::exp(-2.0), kTol);
      EXPECT_NEAR(KirbyValue(s.head_m * ahead + s.side_m * left, heading, v), std::exp(-1.0), kTol);
      EXPECT_NEAR(KirbyValue(-s.rear_m * ahead - s.side_m * left, heading, v), std::exp(-1.0), kTol);
    }
  }
  // The same distance is worth more ahead than behind (asymmetry): v = 1, 1 m.
  EXPECT_NEAR(KirbyValue({1, 0}, 0, 1.0), std::exp(-1.0 / 8), kTol);   // σ_h = 2
  EXPECT_NEAR(KirbyValue({-1, 0}, 0, 1.0), std::exp(-0.5), kTol);      // σ_r = 1
}

TEST(KirbyTest, IsoContourLiesOnItsLevel) {
  for (double level : {0.1, 0.5, 0.9}) {
    const Eigen::Vector2d person(2.0, -1.0);
    const double heading = 0.7, v = 1.3;
    const Polygon2 c = KirbyIsoContour(person, heading, v, level);
    ASSERT_EQ(c.size(), 36u);
    for (const auto& p : c) EXPECT_NEAR(KirbyValue(p - person, heading, v), level, 1e-9);
    EXPECT_GT(SignedArea(c), 0);  // counter-clockwise
    EXPECT_TRUE(PointInPolygon(c, person));
  }
}

TEST(PersonalSpaceTest, FindIndividualsSeparatesTouchingPeople) {
  // Three people 0.6 m apart centre to centre (shoulder to shoulder), 40 points each.
  Rng rng(11);
  const std::vector<Eigen::Vector2d> gt = {{0, 0}, {0.6, 0}, {0, 0.6}};
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 40; ++k)
    for (const auto& c : gt) pts.push_back(c + Eigen::Vector2d(rng.Normal(0, 0.08), rng.Normal(0, 0.08)));
  const auto people = FindIndividuals(pts, 0.3);
  ASSERT_EQ(people.size(), 3u);
  for (const auto& c : gt) {
    double best = 1e9;
    for (const auto& p : people) best = std::min(best, (p.centroid_m - c).norm());
    EXPECT_LT(best, 0.05);
  }
  size_t members = 0;
  for (const auto& p : people) members += p.members.size();
  EXPECT_EQ(members, pts.size());
}

TEST(PersonalSpaceTest, GroupHullsAndRaster) {
  // Two people side by side 1 m apart, walking +x at 1 m/s (σ_h = 2, σ_s = 1.34, σ_r = 1).
  const std::vector<Eigen::Vector2d> people = {{0, 0}, {0, 1}};
  const Eigen::Vector2d v(1.0, 0.0);
  const PersonalSpaceConfig config;
  const GroupPersonalSpace space = BuildGroupPersonalSpace(people, v, config);
  ASSERT_EQ(space.levels.size(), 9u);
  EXPECT_NEAR(space.levels.front(), 0.1, kTol);
  EXPECT_NEAR(space.levels.back(), 0.9, kTol);
  for (size_t k = 0; k < space.levels.size(); ++k) {
    const Polygon2& hull = space.hulls_m[k];
    EXPECT_GT(SignedArea(hull), 0);
    // The hull holds both individual contours and, being convex, the space between them.
    for (const auto& p : people)
      for (const auto& q : KirbyIsoContour(p, 0.0, 1.0, space.levels[k], config))
        EXPECT_TRUE(PolygonCovers(hull, q, 1e-9));
    EXPECT_TRUE(PointInPolygon(hull, {0.0, 0.5}));
    if (k > 0) {
      EXPECT_LT(SignedArea(hull), SignedArea(space.hulls_m[k - 1]));
    }
  }
  // Level-0.1 hull: its front tip is σ_h·√(2 ln 10) = 4.292 m ahead, its rear σ_r·√(2 ln 10).
  const double gt_reach = std::sqrt(2 * std::log(10.0));
  double xmax = -1e9, xmin = 1e9;
  for (const auto& p : space.hulls_m[0]) xmax = std::max(xmax, p.x()), xmin = std::min(xmin, p.x());
  EXPECT_NEAR(xmax, 2.0 * gt_reach, 1e-9);
  EXPECT_NEAR(xmin, -1.0 * gt_reach, 1e-9);

  Costmap layer = Costmap::Covering({-4, -4}, {6, 5}, 0.05);
  RasterizePersonalSpace(space, config, &layer);
  EXPECT_EQ(LevelCost(0.9, config), 227);  // round(0.9 · 252)
  EXPECT_EQ(LevelCost(0.1, config), 25);
  EXPECT_EQ(layer.CostAt({0.01, 0.5}), 227);  // between the two: the top level, not a gap
  EXPECT_EQ(layer.CostAt({5.5, 0.5}), Costmap::kFree);
  EXPECT_EQ(layer.CostAt({-3.9, 0.5}), Costmap::kFree);
  EXPECT_LT(layer.CountAtLeast(Costmap::kInscribed), 1);  // never inscribed or lethal
  // Each cell carries the cost of the highest level whose hull holds its centre (or whose
  // boundary passes through it).
  int checked = 0;
  for (int cy = 0; cy < layer.height(); cy += 7)
    for (int cx = 0; cx < layer.width(); cx += 7) {
      const Eigen::Vector2d c = layer.CellCenter(cx, cy);
      uint8_t inside = 0;
      for (size_t k = 0; k < space.levels.size(); ++k)
        if (PointInPolygon(space.hulls_m[k], c)) inside = LevelCost(space.levels[k], config);
      EXPECT_GE(layer.at(cx, cy), inside);
      if (layer.at(cx, cy) != inside) {
        // Only a boundary cell may be higher: the next level's hull passes through it.
        EXPECT_LE(layer.at(cx, cy), std::max<int>(inside, 1) + 29) << c.transpose();
      }
      ++checked;
    }
  EXPECT_GT(checked, 200);
  // Moving along the heading from the group, the cost falls level by level.
  uint8_t last = 255;
  for (double x = 0.0; x < 5.0; x += 0.25) {
    const uint8_t c = layer.CostAt({x, 0.5});
    EXPECT_LE(c, last);
    last = c;
  }
}

TEST(PersonalSpaceTest, FromPoints) {
  Rng rng(5);
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 30; ++k) {
    pts.emplace_back(rng.Normal(0, 0.07), rng.Normal(0, 0.07));
    pts.emplace_back(rng.Normal(0, 0.07), 0.8 + rng.Normal(0, 0.07));
  }
  const GroupPersonalSpace s = BuildGroupPersonalSpaceFromPoints(pts, {0.5, 0.5});
  EXPECT_EQ(s.individuals_m.size(), 2u);
  EXPECT_EQ(s.hulls_m.size(), 9u);
  EXPECT_THROW(KirbyIsoContour({0, 0}, 0, 1, 1.0), Error);
}

}  // namespace
}  // namespace crowdbench::perception::crowd_flow
