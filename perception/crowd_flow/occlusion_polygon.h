#pragma once
// Occlusion polygon of one group: its front boundary extended into the sensor's shadow
// (seed 000, Ch. 4, Alg. 2 "Cluster extension for occlusion compensation").
//
// Input:  the group's points on the ground plane (2D, metres, frame G: Alg. 2 works on the grid
//         of the ground plane, reached through W_T_S), the sensor's position in G and the heading
//         of its optical axis in G (yaw, rad, counter-clockwise from +x).
// Output: a simple counter-clockwise polygon in G: the front boundary from the left extreme
//         EP1_left to the right extreme EP1_right, then EP2_right and EP2_left, the extremes pushed
//         along their sensor rays by the length of two average people; rasterised lethal with
//         Costmap::FillPolygon.
//
// Steps (Alg. 2):
//   1. EP1_left / EP1_right: the points of smallest / largest x/z in the sensor frame (x right,
//      z forward), i.e. the extreme bearings. Ties (points on one ray) go to the nearest point,
//      the one the sensor actually sees.
//   2. hull: n ≥ 4: concave hull, alpha 0.3 ("an alpha value of 0.3 worked in our case for all
//      cluster sizes"); convex hull when the concave hull fails; n < 4: all points.
//      (Also the convex hull when the concave one gives no simple polygon, and, with
//      cover_cluster, when it would leave points in front of the front boundary: points the
//      alpha shape drops, or other rings of it.)
//   3. EP1_left and EP1_right joined to the hull if missing; hull sorted counter-clockwise around
//      the cluster centroid; LeadPts = the sorted hull from EP1_left to EP1_right (seen from the
//      sensor, that arc is the side facing it).
//   4. EP2 = EP1 + Ext · (EP1 − sensor)/|EP1 − sensor|, Ext = "total width of two average-sized
//      people walking" one after another.
//   5. Poly_final = Bound_front ∪ Edge_right ∪ Bound_back ∪ Edge_left.
// Bench additions where the paper is silent:
//   - the back edge must lie beyond every point of the front boundary, else the polygon would
//     cross itself (a front boundary deeper than Ext); Ext then grows (×1.5 per step) until it
//     does. With cover_cluster (default), the same holds for every cluster point: taken
//     literally, EP2 = EP1 + Ext leaves the observed points of a group deeper than Ext outside the
//     polygon, against the chapter's aim of marking the space behind the leading edge occupied.
//     For groups of one or two rows (the paper's case) Ext is unchanged.
//   - a single concave ring through both extremes keeps its own vertex order (step 3); when
//     that polygon is not simple, the paper's angular sort is used, then the convex hull.
// @pre every point lies in front of the sensor (z > 0), as with the paper's acute field of view.

#include <optional>
#include <vector>

#include "common/config.h"
#include "perception/crowd_flow/polygon.h"

namespace crowdbench::perception::crowd_flow {

struct OcclusionPolygonConfig {
  double alpha_m = 0.3;  ///< Concave hull alpha (Ch. 4).
  /// Ext: two average people one after another (Alg. 2). The paper gives no number: 2 × 0.45 m, a
  /// shoulder breadth (anthropometric tables, seed 002).
  double extension_m = 0.9;
  bool cover_cluster = true;  ///< Grow Ext until every cluster point is inside (see above).

  /// The keys alpha_m, extension_m and cover_cluster (of crowd_flow's section).
  void Serialize(config::Archive& a) {
    a.Visit({"alpha_m", "concave hull alpha of the occlusion polygon (Ch. 4)"}, &alpha_m,
            config::OpenClosed(0, 5));
    a.Visit({"extension_m", "the polygon's reach along the sensor's rays (Ext, Alg. 2)"},
            &extension_m, config::OpenClosed(0, 10));
    a.Visit({"cover_cluster", "grow the reach until every cluster point is inside"},
            &cover_cluster);
  }
  /// @throws crowdbench::ConfigError naming the key when a value is out of range.
  void Validate() const { config::ValidateOrThrow(*this); }
};

enum class HullKind { kConcave, kConvex, kAllPoints };

struct OcclusionPolygon {
  Polygon2 polygon_m;  ///< Counter-clockwise, in G. Two vertices for a one-point cluster.
  Polygon2 front_m;    ///< LeadPts: EP1_left … EP1_right.
  Eigen::Vector2d ep1_left_m{0, 0}, ep1_right_m{0, 0};
  Eigen::Vector2d ep2_left_m{0, 0}, ep2_right_m{0, 0};
  double extension_m = 0;  ///< Ext used (≥ config.extension_m).
  HullKind hull = HullKind::kAllPoints;
};

/// @return nullopt for an empty cluster. @throws crowdbench::Error on bad config or input.
std::optional<OcclusionPolygon> BuildOcclusionPolygon(const std::vector<Eigen::Vector2d>& points_m,
                                                      const Eigen::Vector2d& sensor_m,
                                                      double sensor_yaw_rad,
                                                      const OcclusionPolygonConfig& config);

/// The paper's x/z ratio of a point as an angle: atan2(x, z) in the sensor frame (x right,
/// z along the optical axis), the same order as x/z for z > 0.
double SensorBearingRad(const Eigen::Vector2d& p_m, const Eigen::Vector2d& sensor_m,
                        double sensor_yaw_rad);

}  // namespace crowdbench::perception::crowd_flow
