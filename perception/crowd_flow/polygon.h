#pragma once
// Plane polygons for the crowd stages: hulls, coverage with a tolerance, simplicity.
// Point-in-polygon and the signed area are common/geometry.h's (PointInPolygon, SignedArea).
//
// A polygon is its vertices in order (2D, metres, in the caller's frame), the closing edge
// implied; nothing here assumes a frame beyond "x, y in one plane".

#include <Eigen/Core>
#include <vector>

#include "common/geometry.h"

namespace crowdbench::perception::crowd_flow {

/// Convex hull, counter-clockwise, no collinear vertices (Andrew's monotone chain). Fewer than 3
/// distinct points, or all collinear: the extreme points (1 or 2 vertices).
Polygon2 ConvexHull(std::vector<Eigen::Vector2d> points);

/// Concave hull (alpha shape) through PCL's ConcaveHull (qhull Delaunay; triangles whose
/// circumradius exceeds alpha_m are dropped) — the paper's "concaveHull(Cluster) with appropriate
/// alpha" (seed 000, Alg. 2). One ring per connected piece of the alpha shape, each in PCL's
/// boundary order, its vertices snapped back to the input points they came from (PCL computes in
/// float). Empty when there is no hull: fewer than 4 points, all collinear (checked first, qhull
/// would only complain), or every triangle too large.
std::vector<Polygon2> ConcaveHullRings(const std::vector<Eigen::Vector2d>& points, double alpha_m);

/// Inside, or within tol_m of the boundary (where the even–odd rule may go either way).
bool PolygonCovers(const Polygon2& polygon, const Eigen::Vector2d& p, double tol_m = 1e-9);

/// True when no two non-adjacent edges touch and no adjacent edges overlap (O(n²); for checks).
bool IsSimplePolygon(const Polygon2& polygon);

/// z of (b − a) × (c − a): > 0 when a → b → c turns left.
inline double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

}  // namespace crowdbench::perception::crowd_flow
