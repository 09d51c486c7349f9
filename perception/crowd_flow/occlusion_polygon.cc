#include "perception/crowd_flow/occlusion_polygon.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace crowdbench::perception::crowd_flow {

double SensorBearingRad(const Eigen::Vector2d& p_m, const Eigen::Vector2d& sensor_m,
                        double sensor_yaw_rad) {
  const Eigen::Vector2d d = p_m - sensor_m;
  const Eigen::Vector2d forward(std::cos(sensor_yaw_rad), std::sin(sensor_yaw_rad));
  const Eigen::Vector2d right(forward.y(), -forward.x());  // camera x: right of the optical axis
  return std::atan2(d.dot(right), d.dot(forward));
}

namespace {

// Steps 3–5 of Alg. 2 for one hull (rings: the concave hull's own rings, empty otherwise).
OcclusionPolygon FromHull(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& sensor_m,
                          const Eigen::Vector2d& ep1_left, const Eigen::Vector2d& ep1_right,
                          const std::vector<Polygon2>& rings, std::vector<Eigen::Vector2d> hull,
                          HullKind kind, const OcclusionPolygonConfig& config) {
  OcclusionPolygon out;
  out.hull = kind;
  out.ep1_left_m = ep1_left;
  out.ep1_right_m = ep1_right;
  // 3. The hull as one counter-clockwise ring through both extremes, and LeadPts = its arc from
  //    EP1_left to EP1_right. Alg. 2 sorts the hull around the centroid "if not sorted": a single
  //    concave ring that holds both extremes is sorted already, and keeping its own order keeps
  //    the concavities that face the sensor (sorting by angle would cut across them). Otherwise
  //    (several rings, an extreme missing, convex hull, n < 4): the extremes are added and the
  //    points sorted by angle around the centroid.
  auto contains = [](const Polygon2& r, const Eigen::Vector2d& p) {
    return std::find(r.begin(), r.end(), p) != r.end();
  };
  Polygon2 ring;
  if (rings.size() == 1 && contains(rings[0], ep1_left) && contains(rings[0], ep1_right)) {
    ring = rings[0];
    if (SignedArea(ring) < 0) std::reverse(ring.begin(), ring.end());
  } else {
    for (const Eigen::Vector2d& e : {ep1_left, ep1_right})
      if (!contains(hull, e)) hull.push_back(e);
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& p : pts) centroid += p;
    centroid /= static_cast<double>(pts.size());
    std::vector<std::pair<std::pair<double, double>, Eigen::Vector2d>> sorted;
    for (const auto& h : hull) {
      const Eigen::Vector2d d = h - centroid;
      sorted.push_back({{std::atan2(d.y(), d.x()), d.squaredNorm()}, h});
    }
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
      return a.first < b.first ||
             (a.first == b.first && std::tie(a.second.x(), a.second.y()) <
                                        std::tie(b.second.x(), b.second.y()));
    });
    for (const auto& [key, p] : sorted)
      if (!contains(ring, p)) ring.push_back(p);
  }
  const size_t h = ring.size();
  size_t start = 0;
  while (ring[start] != ep1_left) ++start;
  for (size_t k = 0; k < h; ++k) {
    const Eigen::Vector2d& p = ring[(start + k) % h];
    out.front_m.push_back(p);
    if (p == ep1_right) break;
  }

  // 4. Side edges along the sensor rays through the extremes, length Ext.
  auto ray = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    const Eigen::Vector2d d = p - sensor_m;
    const double norm = d.norm();
    CB_CHECK(norm > 1e-9, "occlusion_polygon: a cluster point coincides with the sensor");
    return d / norm;
  };
  const Eigen::Vector2d u_left = ray(ep1_left), u_right = ray(ep1_right);
  // Points that must lie strictly on the sensor's side of the back edge EP2_right → EP2_left
  // (the polygon is counter-clockwise: inside is to the left of that edge).
  std::vector<Eigen::Vector2d> must_clear;
  for (const auto& p : config.cover_cluster ? pts : out.front_m)
    if (p != ep1_left && p != ep1_right) must_clear.push_back(p);
  double ext = config.extension_m;
  for (int iter = 0;; ++iter) {
    out.ep2_left_m = ep1_left + ext * u_left;
    out.ep2_right_m = ep1_right + ext * u_right;
    const bool clear = std::all_of(must_clear.begin(), must_clear.end(), [&](const auto& p) {
      return Cross(out.ep2_right_m, out.ep2_left_m, p) > 0;
    });
    if (clear || iter == 40) break;
    ext *= 1.5;
  }
  out.extension_m = ext;

  // 5. Front, right side, back, left side (closing edge implied).
  out.polygon_m = out.front_m;
  out.polygon_m.push_back(out.ep2_right_m);
  if (out.ep2_left_m != out.ep2_right_m) out.polygon_m.push_back(out.ep2_left_m);
  return out;
}

}  // namespace

std::optional<OcclusionPolygon> BuildOcclusionPolygon(const std::vector<Eigen::Vector2d>& pts,
                                                      const Eigen::Vector2d& sensor_m,
                                                      double sensor_yaw_rad,
                                                      const OcclusionPolygonConfig& config) {
  config.Validate();
  if (pts.empty()) return std::nullopt;
  CB_CHECK(sensor_m.allFinite() && std::isfinite(sensor_yaw_rad),
           "occlusion_polygon: the sensor pose must be finite");
  for (size_t i = 0; i < pts.size(); ++i)
    CB_CHECK(pts[i].allFinite(), "occlusion_polygon: points[" << i << "] is not finite");

  // 1. Extremes by x/z (Alg. 2, EP1_left / EP1_right); on a tie the nearer point.
  size_t left = 0, right = 0;
  double b_left = SensorBearingRad(pts[0], sensor_m, sensor_yaw_rad), b_right = b_left;
  for (size_t i = 1; i < pts.size(); ++i) {
    const double b = SensorBearingRad(pts[i], sensor_m, sensor_yaw_rad);
    const double r = (pts[i] - sensor_m).squaredNorm();
    if (b < b_left || (b == b_left && r < (pts[left] - sensor_m).squaredNorm())) b_left = b, left = i;
    if (b > b_right || (b == b_right && r < (pts[right] - sensor_m).squaredNorm()))
      b_right = b, right = i;
  }
  const Eigen::Vector2d ep1_left = pts[left], ep1_right = pts[right];

  // 2. Hull (Alg. 2): n < 4: all points; else the concave hull, the convex one when it fails —
  //    or, with cover_cluster, when points the alpha shape left out (isolated points, other
  //    rings) would end up in front of the front boundary: the convex hull's near side lies in
  //    front of every point.
  if (pts.size() < 4)
    return FromHull(pts, sensor_m, ep1_left, ep1_right, {}, pts, HullKind::kAllPoints, config);
  const std::vector<Polygon2> rings = ConcaveHullRings(pts, config.alpha_m);
  std::vector<Eigen::Vector2d> hull;
  for (const Polygon2& r : rings) hull.insert(hull.end(), r.begin(), r.end());
  if (hull.size() >= 3) {
    const double tol_m = 1e-9 * (1 + (pts[0] - sensor_m).norm());
    // The ring's own order first, then the paper's sort by angle; each must give a simple
    // polygon (an alpha shape may pinch at a vertex, and its ring then touches itself).
    for (bool keep_ring : {true, false}) {
      if (keep_ring && rings.size() != 1) continue;
      OcclusionPolygon concave =
          FromHull(pts, sensor_m, ep1_left, ep1_right, keep_ring ? rings : std::vector<Polygon2>{},
                   hull, HullKind::kConcave, config);
      if (!IsSimplePolygon(concave.polygon_m)) continue;
      if (!config.cover_cluster ||
          std::all_of(pts.begin(), pts.end(),
                      [&](const auto& p) { return PolygonCovers(concave.polygon_m, p, tol_m); }))
        return concave;
    }
  }
  return FromHull(pts, sensor_m, ep1_left, ep1_right, {}, ConvexHull(pts), HullKind::kConvex,
                  config);
}

}  // namespace crowdbench::perception::crowd_flow
