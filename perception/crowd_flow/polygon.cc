#include "perception/crowd_flow/polygon.h"

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/concave_hull.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace crowdbench::perception::crowd_flow {

Polygon2 ConvexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  Polygon2 hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {  // lower chain
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

std::vector<Polygon2> ConcaveHullRings(const std::vector<Eigen::Vector2d>& points,
                                       double alpha_m) {
  if (points.size() < 4) return {};
  // A hull thinner than a square millimetre: qhull would only print a precision warning.
  const Polygon2 convex = ConvexHull(points);
  if (convex.size() < 3 || std::abs(SignedArea(convex)) < 1e-6) return {};
  // A failed hull is a result here (Alg. 2 falls back to the convex hull): keep PCL quiet.
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const auto& p : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f));
  pcl::ConcaveHull<pcl::PointXYZ> hull;
  hull.setInputCloud(cloud);
  hull.setDimension(2);
  hull.setAlpha(alpha_m);
  pcl::PointCloud<pcl::PointXYZ> out;
  std::vector<pcl::Vertices> rings;
  hull.reconstruct(out, rings);
  // Each hull vertex back to the nearest input point (PCL's copy is rounded to float).
  auto snap = [&](const pcl::PointXYZ& h) {
    const Eigen::Vector2d q(h.x, h.y);
    size_t best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < points.size(); ++i) {
      const double d2 = (points[i] - q).squaredNorm();
      if (d2 < best_d2) best_d2 = d2, best = i;
    }
    return points[best];
  };
  std::vector<Polygon2> result;
  for (const pcl::Vertices& ring : rings) {
    Polygon2 r;
    for (uint32_t v : ring.vertices) {
      if (v >= out.size() || !std::isfinite(out[v].x) || !std::isfinite(out[v].y)) continue;
      const Eigen::Vector2d p = snap(out[v]);
      if (r.empty() || (p != r.back() && p != r.front())) r.push_back(p);
    }
    if (r.size() >= 3) result.push_back(std::move(r));
  }
  return result;
}

bool PolygonCovers(const Polygon2& poly, const Eigen::Vector2d& p, double tol_m) {
  if (poly.empty()) return false;
  if (PointInPolygon(poly, p)) return true;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d ab = poly[i] - poly[j];
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - poly[j]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    if ((poly[j] + t * ab - p).norm() <= tol_m) return true;
  }
  return false;
}

namespace {

bool OnSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

bool SegmentsTouch(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  const double d1 = Cross(c, d, a), d2 = Cross(c, d, b), d3 = Cross(a, b, c), d4 = Cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  return (d1 == 0 && OnSegment(c, d, a)) || (d2 == 0 && OnSegment(c, d, b)) ||
         (d3 == 0 && OnSegment(a, b, c)) || (d4 == 0 && OnSegment(a, b, d));
}

}  // namespace

bool IsSimplePolygon(const Polygon2& poly) {
  const size_t n = poly.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d &a = poly[i], &b = poly[(i + 1) % n];
    if (a == b) return false;
    for (size_t j = i + 1; j < n; ++j) {
      const Eigen::Vector2d &c = poly[j], &d = poly[(j + 1) % n];
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) {
        // Adjacent edges share one vertex; they must not fold back onto each other.
        const Eigen::Vector2d& shared = j == i + 1 ? b : a;
        const Eigen::Vector2d& p = j == i + 1 ? a : b;  // far end of edge i
        const Eigen::Vector2d& q = j == i + 1 ? d : c;  // far end of edge j
        if (Cross(shared, p, q) == 0 && (p - shared).dot(q - shared) > 0) return false;
        continue;
      }
      if (SegmentsTouch(a, b, c, d)) return false;
    }
  }
  return true;
}

}  // namespace crowdbench::perception::crowd_flow
