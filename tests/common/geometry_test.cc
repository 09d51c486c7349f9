#include "common/geometry.h"

#include <gtest/gtest.h>

namespace crowdbench {
namespace {

// An L: the unit square [0, 2] × [0, 2] without its top-right quarter, counter-clockwise.
const Polygon2 kL{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};

TEST(GeometryTest, PointInPolygonByTheEvenOddRule) {
  EXPECT_TRUE(PointInPolygon(kL, {0.5, 0.5}));
  EXPECT_TRUE(PointInPolygon(kL, {1.5, 0.5}));
  EXPECT_TRUE(PointInPolygon(kL, {0.5, 1.5}));
  EXPECT_FALSE(PointInPolygon(kL, {1.5, 1.5}));  // the missing quarter
  EXPECT_FALSE(PointInPolygon(kL, {-0.1, 0.5}));
  EXPECT_FALSE(PointInPolygon(kL, {2.5, 0.5}));
  // The vertex order does not matter.
  const Polygon2 clockwise(kL.rbegin(), kL.rend());
  EXPECT_TRUE(PointInPolygon(clockwise, {0.5, 1.5}));
  EXPECT_FALSE(PointInPolygon(clockwise, {1.5, 1.5}));
  EXPECT_FALSE(PointInPolygon({}, {0, 0}));
}

TEST(GeometryTest, SignedAreaFollowsTheOrientation) {
  EXPECT_DOUBLE_EQ(SignedArea(kL), 3.0);
  EXPECT_DOUBLE_EQ(SignedArea(Polygon2(kL.rbegin(), kL.rend())), -3.0);
  EXPECT_DOUBLE_EQ(SignedArea({{0, 0}, {1, 1}}), 0.0);
}

TEST(GeometryTest, InsideBoxOpenOrClosed) {
  const Eigen::Vector2d lo(-2, -8), hi(18, 8);
  EXPECT_TRUE(InsideBoxOpen({0, 0}, lo, hi));
  EXPECT_TRUE(InsideBoxClosed({0, 0}, lo, hi));
  // On an edge or a corner: only the closed box holds the point.
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(-2, 0), Eigen::Vector2d(0, 8),
                                   Eigen::Vector2d(18, -8)}) {
    EXPECT_FALSE(InsideBoxOpen(p, lo, hi)) << p.transpose();
    EXPECT_TRUE(InsideBoxClosed(p, lo, hi)) << p.transpose();
  }
  EXPECT_FALSE(InsideBoxOpen({19, 0}, lo, hi));
  EXPECT_FALSE(InsideBoxClosed({0, -8.01}, lo, hi));
}

}  // namespace
}  // namespace crowdbench
