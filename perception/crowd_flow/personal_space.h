#pragma once
// Dynamic group personal space (seed 000, Ch. 5): Kirby's asymmetric Gaussian around each member
// of a group, the members' iso-contours joined per cost level by their convex hull.
//
// Input:  a group's points on the ground plane (2D, metres, frame G) and its mean velocity (m/s,
//         G), as DBSCAN gives them (Sec. 3.3).
// Output: per cost level a convex polygon in G (the group iso-contour of Fig. 4d), and those
//         levels rasterised into a costmap layer (higher level, higher cost; never lethal).
//
// Model (Ch. 5, after Kirby 2010, the paper's ref. [17]): with v the speed,
//   σ_h = max(0.5, 2v)   ahead (along the velocity),
//   σ_s = 0.67 σ_h       to the sides,
//   σ_r = 0.5 σ_h        behind,
//   f(u, w) = exp(−(u² / (2σ²) + w² / (2σ_s²))),  σ = σ_h for u > 0 else σ_r,
// u, w the offset along and across the heading. (Kirby's thesis writes σ_s = 2/3 σ_h; the paper's
// 0.67 is the default.) The individuals are sub-clusters of the group, each given the group's
// mean velocity (Ch. 5, Fig. 4b). How the paper finds them is not said: here flat-kernel mean
// shift with a person-sized bandwidth, which separates people who touch (single linkage does not).
// Cost levels run from `negligible_value` ("till the cost becomes negligible") up in equal steps.

#include <cstdint>
#include <vector>

#include "perception/crowd_flow/costmap.h"
#include "perception/crowd_flow/polygon.h"

namespace crowdbench::perception::crowd_flow {

struct PersonalSpaceConfig {
  double min_sigma_head_m = 0.5;     ///< σ_h = max(0.5, 2v) (Ch. 5).
  double sigma_head_per_speed_s = 2.0;
  double side_ratio = 0.67;          ///< σ_s / σ_h (Ch. 5).
  double rear_ratio = 0.5;           ///< σ_r / σ_h (Ch. 5).
  double negligible_value = 0.1;     ///< Lowest level: the edge of the personal space.
  int levels = 9;                    ///< Levels negligible_value + k·(1 − negligible_value)/levels.
  int contour_samples = 36;          ///< Vertices of each individual iso-contour.
  uint8_t max_cost = 252;            ///< Cost of value 1 (below costmap_2d's inscribed 253).
  double individual_bandwidth_m = 0.3;  ///< Mean-shift radius ≈ a person's footprint radius.

  /// @throws crowdbench::Error naming the field when a value is out of range.
  void Validate() const;
};

struct KirbySigmas {
  double head_m, side_m, rear_m;
};

KirbySigmas KirbySigmasForSpeed(double speed_mps, const PersonalSpaceConfig& config = {});

/// Personal-space value at offset_m = (query point − person), for a person walking along
/// heading_rad (G) at speed_mps. 1 at the person, exp(−½) at σ_h ahead, σ_s aside, σ_r behind.
double KirbyValue(const Eigen::Vector2d& offset_m, double heading_rad, double speed_mps,
                  const PersonalSpaceConfig& config = {});

/// The iso-contour KirbyValue = level (0 < level < 1) around a person, as a polygon of
/// config.contour_samples vertices, counter-clockwise, in G.
Polygon2 KirbyIsoContour(const Eigen::Vector2d& person_m, double heading_rad, double speed_mps,
                         double level, const PersonalSpaceConfig& config = {});

struct Individual {
  Eigen::Vector2d centroid_m{0, 0};  ///< Mean of the member points (Ch. 5: "their centroids").
  std::vector<int> members;          ///< Indices into the group's points, ascending.
};

/// Sub-clusters of a group (mean shift, flat kernel of radius bandwidth_m; seeds taken in index
/// order among points not yet within a bandwidth of a found mode; modes closer than half a
/// bandwidth merged; each point to its nearest mode). Deterministic.
std::vector<Individual> FindIndividuals(const std::vector<Eigen::Vector2d>& points_m,
                                        double bandwidth_m);

struct GroupPersonalSpace {
  std::vector<double> levels;         ///< Ascending: levels[0] = negligible_value.
  std::vector<Polygon2> hulls_m;      ///< Per level, convex, counter-clockwise, in G.
  std::vector<Eigen::Vector2d> individuals_m;
  Eigen::Vector2d velocity_mps{0, 0};
};

/// The group iso-contours around the given individuals, each walking with the group velocity.
GroupPersonalSpace BuildGroupPersonalSpace(const std::vector<Eigen::Vector2d>& individuals_m,
                                           const Eigen::Vector2d& group_velocity_mps,
                                           const PersonalSpaceConfig& config = {});

/// FindIndividuals on the group's points, then BuildGroupPersonalSpace.
GroupPersonalSpace BuildGroupPersonalSpaceFromPoints(const std::vector<Eigen::Vector2d>& points_m,
                                                     const Eigen::Vector2d& group_velocity_mps,
                                                     const PersonalSpaceConfig& config = {});

/// Cost of a level: round(level · max_cost), at least 1.
uint8_t LevelCost(double level, const PersonalSpaceConfig& config = {});

/// Raises the cells inside each level's hull (and on its raytraced boundary, Ch. 5: "all grid
/// points on the line joining the convex hull points are assigned the cost of the level") to that
/// level's cost.
void RasterizePersonalSpace(const GroupPersonalSpace& space, const PersonalSpaceConfig& config,
                            Costmap* layer);

}  // namespace crowdbench::perception::crowd_flow
