#include "perception/crowd_flow/occlusion_polygon.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/rng.h"
#include "perception/crowd_flow/costmap.h"

namespace crowdbench::perception::crowd_flow {
namespace {

// An L-shaped group seen by a sensor at the origin looking along +x (seed 000, Fig. 1a): a front
// row 0.2 m deep across y ∈ [−1, 1] at x ∈ [3.0, 3.2], and a leg going back along the left side,
// x ∈ [3.2, 3.8] at y ∈ [0.8, 1.0]. Points on a 0.1 m lattice (Delaunay triangles far below the
// 0.3 m alpha, so the concave hull is the L's outline).
std::vector<Eigen::Vector2d> LShape() {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= 2; ++i)
    for (int j = -10; j <= 10; ++j) pts.emplace_back(3.0 + 0.1 * i, 0.1 * j);
  for (int i = 3; i <= 8; ++i)
    for (int j = 8; j <= 10; ++j) pts.emplace_back(3.0 + 0.1 * i, 0.1 * j);
  return pts;
}

bool Covers(const Polygon2& poly, const Eigen::Vector2d& p) { return PolygonCovers(poly, p, 1e-9); }

TEST(OcclusionPolygonTest, LShapedGroupHandComputed) {
  const auto pts = LShape();
  const OcclusionPolygonConfig config;  // alpha 0.3, Ext 0.9 m
  const auto poly = BuildOcclusionPolygon(pts, Eigen::Vector2d::Zero(), 0.0, config);
  ASSERT_TRUE(poly.has_value());
  EXPECT_EQ(poly->hull, HullKind::kConcave);
  // Extremes by x/z: left = largest y/x = (3.0, 1.0) (the leg's far end (3.8, 1.0) has a smaller
  // ratio), right = (3.0, −1.0).
  EXPECT_NEAR((poly->ep1_left_m - Eigen::Vector2d(3.0, 1.0)).norm(), 0, 1e-12);
  EXPECT_NEAR((poly->ep1_right_m - Eigen::Vector2d(3.0, -1.0)).norm(), 0, 1e-12);
  // The front boundary is the row's face x = 3.0, from left to right.
  for (const auto& p : poly->front_m) EXPECT_NEAR(p.x(), 3.0, 1e-12);
  EXPECT_GE(poly->front_m.size(), 2u);
  // EP2 = EP1 + 0.9 · EP1/|EP1|, |EP1| = √10.
  const double gt_s = 0.9 / std::sqrt(10.0);
  const Eigen::Vector2d gt_ep2_left(3.0 + 3 * gt_s, 1.0 + gt_s), gt_ep2_right(3.0 + 3 * gt_s,
                                                                             -1.0 - gt_s);
  EXPECT_NEAR((poly->ep2_left_m - gt_ep2_left).norm(), 0, 1e-12);
  EXPECT_NEAR((poly->ep2_right_m - gt_ep2_right).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(poly->extension_m, 0.9);
  // A trapezoid: parallel sides 2 and 2 + 2·gt_s·2 (x = 3 and x = 3 + 3 gt_s), height 3 gt_s.
  const double gt_area = 3 * gt_s * (2.0 + (2.0 + 2 * gt_s)) / 2;  // 1.9506 m²
  EXPECT_NEAR(SignedArea(poly->polygon_m), gt_area, 1e-9);
  EXPECT_TRUE(IsSimplePolygon(poly->polygon_m));

  // Every group point is covered: strictly inside once nudged 1 mm along the optical axis (the
  // front-face points lie on the boundary), and lethal in the rasterised costmap.
  Costmap map = Costmap::Covering({2, -2}, {5, 2}, 0.05);
  map.FillPolygon(poly->polygon_m, Costmap::kLethal);
  for (const auto& p : pts) {
    EXPECT_TRUE(PointInPolygon(poly->polygon_m, p + Eigen::Vector2d(1e-3, 0))) << p.transpose();
    EXPECT_EQ(map.CostAt(p), Costmap::kLethal) << p.transpose();
  }
  // Just behind the front row, in the shadow: the occluded corner of Fig. 1b behind the right
  // half of the row, and the middle.
  EXPECT_TRUE(PointInPolygon(poly->polygon_m, {3.5, -0.8}));
  EXPECT_TRUE(PointInPolygon(poly->polygon_m, {3.3, 0.0}));
  EXPECT_EQ(map.CostAt({3.5, -0.8}), Costmap::kLethal);
  // Not in front of the group, not past the back edge, not outside the shadow's rays.
  EXPECT_FALSE(PointInPolygon(poly->polygon_m, {2.9, 0.0}));
  EXPECT_FALSE(PointInPolygon(poly->polygon_m, {2.5, 0.5}));
  EXPECT_FALSE(PointInPolygon(poly->polygon_m, {4.0, 0.0}));
  EXPECT_FALSE(PointInPolygon(poly->polygon_m, {3.5, 1.3}));
  EXPECT_EQ(map.CostAt({2.5, 0.0}), Costmap::kFree);
  // Rasterised area: the polygon's, plus at most the raytraced boundary cells.
  const double cells_area = map.CountAtLeast(Costmap::kLethal) * 0.05 * 0.05;
  EXPECT_GT(cells_area, gt_area - 0.05);
  EXPECT_LT(cells_area, gt_area + 7.2 * 0.05);  // perimeter ≈ 7.1 m, one cell wide at most
}

TEST(OcclusionPolygonTest, SensorPoseAndFrameInvariance) {
  // The same scene rotated by 40° and shifted: the same polygon, moved.
  const double yaw = 40 * M_PI / 180;
  const Eigen::Rotation2Dd R(yaw);
  const Eigen::Vector2d shift(1.5, -2.0);
  std::vector<Eigen::Vector2d> moved;
  for (const auto& p : LShape()) moved.push_back(R * p + shift);
  const auto a = BuildOcclusionPolygon(LShape(), {0, 0}, 0.0, {});
  const auto b = BuildOcclusionPolygon(moved, shift, yaw, {});
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(SignedArea(a->polygon_m), SignedArea(b->polygon_m), 1e-9);
  EXPECT_NEAR((R * a->ep2_left_m + shift - b->ep2_left_m).norm(), 0, 1e-9);
  EXPECT_NEAR((R * a->ep2_right_m + shift - b->ep2_right_m).norm(), 0, 1e-9);
}

TEST(OcclusionPolygonTest, SmallClustersAndFallbacks) {
  // Three points (n < 4): all points form the hull; the polygon is the triangle's front edge
  // pushed back.
  const std::vector<Eigen::Vector2d> three = {{2.0, 0.5}, {2.2, 0.0}, {2.0, -0.5}};
  const auto p3 = BuildOcclusionPolygon(three, {0, 0}, 0.0, {});
  ASSERT_TRUE(p3);
  EXPECT_EQ(p3->hull, HullKind::kAllPoints);
  EXPECT_TRUE(IsSimplePolygon(p3->polygon_m));
  EXPECT_GT(SignedArea(p3->polygon_m), 0);
  for (const auto& p : three) EXPECT_TRUE(PointInPolygon(p3->polygon_m, p + Eigen::Vector2d(1e-3, 0)));

  // Four collinear points: qhull has no 2D hull, the convex hull (a segment) stands in.
  const std::vector<Eigen::Vector2d> line = {{2, -0.3}, {2, -0.1}, {2, 0.1}, {2, 0.3}};
  const auto pl = BuildOcclusionPolygon(line, {0, 0}, 0.0, {});
  ASSERT_TRUE(pl);
  EXPECT_EQ(pl->hull, HullKind::kConvex);
  EXPECT_TRUE(IsSimplePolygon(pl->polygon_m));
  EXPECT_TRUE(PointInPolygon(pl->polygon_m, {2.3, 0.0}));

  // Sparse points (spacing ≫ alpha): every Delaunay triangle is dropped, convex fallback.
  const std::vector<Eigen::Vector2d> sparse = {{3, -1.5}, {3.2, 0}, {3, 1.5}, {4.5, 0.2}};
  const auto ps = BuildOcclusionPolygon(sparse, {0, 0}, 0.0, {});
  ASSERT_TRUE(ps);
  EXPECT_EQ(ps->hull, HullKind::kConvex);
  EXPECT_TRUE(IsSimplePolygon(ps->polygon_m));

  // One point: a segment along its ray, which the costmap still marks.
  const auto p1 = BuildOcclusionPolygon({{2.02, 0.03}}, {0, 0}, 0.0, {});
  ASSERT_TRUE(p1);
  EXPECT_EQ(p1->polygon_m.size(), 2u);
  Costmap map(0.1, {0, -1}, 40, 20);
  map.FillPolygon(p1->polygon_m, Costmap::kLethal);
  EXPECT_EQ(map.CostAt({2.05, 0.03}), Costmap::kLethal);
  EXPECT_EQ(map.CostAt({2.85, 0.04}), Costmap::kLethal);
  EXPECT_EQ(map.CountAtLeast(Costmap::kLethal), 10);  // x from 2.02 to 2.92 m, one row

  EXPECT_FALSE(BuildOcclusionPolygon({}, {0, 0}, 0.0, {}));
}

TEST(OcclusionPolygonTest, DeepFrontBoundaryStaysSimple) {
  // A U open towards the sensor, deeper than Ext. Its concave ring is kept in order, so the
  // front boundary runs into the U; the paper's back edge would cut it, so Ext grows until the
  // back edge clears it.
  // Bands two lattice points (0.1 m) thick: bottom x ∈ [4.5, 4.6], arms y ∈ ±[0.9, 1.0].
  std::vector<Eigen::Vector2d> u;
  for (int i = 0; i <= 16; ++i)
    for (int j = -10; j <= 10; ++j)
      if (i >= 15 || std::abs(j) >= 9) u.emplace_back(3.0 + 0.1 * i, 0.1 * j);
  const auto poly = BuildOcclusionPolygon(u, {0, 0}, 0.0, {});
  ASSERT_TRUE(poly);
  EXPECT_EQ(poly->hull, HullKind::kConcave);
  EXPECT_GT(poly->extension_m, 0.9);
  EXPECT_TRUE(IsSimplePolygon(poly->polygon_m));
  for (const auto& p : u) EXPECT_TRUE(Covers(poly->polygon_m, p)) << p.transpose();
  // The notch in front of the U's bottom faces the sensor and stays free.
  EXPECT_FALSE(PointInPolygon(poly->polygon_m, {3.8, 0.0}));
  // Without cover_cluster, Ext still grows past the front boundary (x = 4.5 at the notch's end),
  // so the polygon stays simple.
  OcclusionPolygonConfig literal;
  literal.cover_cluster = false;
  const auto lit = BuildOcclusionPolygon(u, {0, 0}, 0.0, literal);
  ASSERT_TRUE(lit);
  EXPECT_GT(lit->extension_m, 0.9);
  EXPECT_LE(lit->extension_m, poly->extension_m);
  EXPECT_TRUE(IsSimplePolygon(lit->polygon_m));
}

TEST(OcclusionPolygonTest, RandomClustersGiveSimplePolygons) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Eigen::Vector2d> pts;
    const Eigen::Vector2d c(rng.Uniform(2, 6), rng.Uniform(-2, 2));
    const int n = 1 + static_cast<int>(rng.Uniform() * 60);
    for (int k = 0; k < n; ++k) pts.emplace_back(c.x() + rng.Normal(0, 0.4), c.y() + rng.Normal(0, 0.4));
    OcclusionPolygonConfig config;
    config.cover_cluster = trial % 2 == 0;
    const auto poly = BuildOcclusionPolygon(pts, {0, 0}, 0.0, config);
    ASSERT_TRUE(poly);
    if (n >= 3) {
      EXPECT_TRUE(IsSimplePolygon(poly->polygon_m)) << "trial " << trial;

      EXPECT_GT(SignedArea(poly->polygon_m), 0) << "trial " << trial;
    }
    if (config.cover_cluster && n >= 3) {
      for (const auto& p : pts) EXPECT_TRUE(Covers(poly->polygon_m, p)) << "trial " << trial;
    }
  }
}

TEST(CostmapTest, GeometryAndRaytrace) {
  Costmap map(0.1, {-1, -1}, 20, 10);
  int cx, cy;
  EXPECT_TRUE(map.WorldToCell({-0.95, -0.95}, &cx, &cy));
  EXPECT_EQ(cx, 0);
  EXPECT_EQ(cy, 0);
  EXPECT_FALSE(map.WorldToCell({1.0, 0.0}, &cx, &cy));  // x = 1.0 is past the last column
  EXPECT_NEAR((map.CellCenter(3, 4) - Eigen::Vector2d(-0.65, -0.55)).norm(), 0, 1e-12);
  // A line from far outside to far outside is clipped and marks one row of 20 cells.
  map.RaytraceLine({-100, -0.45}, {100, -0.45}, 100);
  EXPECT_EQ(map.CountAtLeast(100), 20);
  EXPECT_EQ(map.CostAt({0.5, -0.45}), 100);
  // Max-combining.
  map.RaytraceLine({-100, -0.45}, {100, -0.45}, 50);
  EXPECT_EQ(map.CostAt({0.5, -0.45}), 100);
  EXPECT_EQ(map.CostAt({5, 5}), Costmap::kNoInformation);
  // A 1 m × 0.4 m rectangle at resolution 0.1: 10 × 4 centres inside, plus its boundary cells.
  Costmap r(0.1, {0, 0}, 30, 30);
  r.FillPolygon({{1.0, 1.0}, {2.0, 1.0}, {2.0, 1.4}, {1.0, 1.4}}, Costmap::kLethal);
  EXPECT_EQ(r.CostAt({1.55, 1.25}), Costmap::kLethal);
  EXPECT_EQ(r.CostAt({0.95, 1.25}), Costmap::kFree);
  EXPECT_GE(r.CountAtLeast(Costmap::kLethal), 40);
  EXPECT_LE(r.CountAtLeast(Costmap::kLethal), 11 * 5);
  EXPECT_THROW(Costmap(0.0, {0, 0}, 10, 10), Error);
}

}  // namespace
}  // namespace crowdbench::perception::crowd_flow
