#pragma once
// DBSCAN over ground-plane flow vectors: the groups of coherent motion of seed 000
// (Sec. 3.3; Alg. 1, "Cluster formation").
//
// Input:  flow vectors on the ground plane, 2D (x, y) in metres in one ground-plane frame G:
//         start point p_m (time t − dt) and end point q_m (time t); dt_s > 0 between the frames.
//         velocity = (q − p) / dt.
// Output: one label per vector (cluster index ≥ 0, kNoise or kStatic) and per cluster its
//         members, its centroid (of the end points: where the group is at t, in G) and its mean
//         velocity ("the overall velocity of the group is the mean of all vectors", Sec. 3.3).
//
// Neighbours (Sec. 3.3, "three equally weighted features"): vectors i and j are neighbours when
//   |p_i − p_j| ≤ eps_distance_m        (distance between the originating points; the robot width:
//                                         a gap narrower than the robot is no gap),
//   |heading_i − heading_j| ≤ eps_heading_rad   (absolute angle difference, wrapped to [0, π];
//                                                 tested as cos Δθ ≥ cos eps on unit vectors),
//   |speed_i − speed_j| ≤ eps_speed_mps.
// A vector is core when it has ≥ min_points neighbours, itself included (Ester et al. 1996, the
// paper's ref. [15]). Clusters are the classic DBSCAN ones: core vectors chained by the relation,
// plus the border vectors next to them.
//
// Static vectors: the paper clusters "all moving objects" and tells static from moving only by
// keeping the sensor still (Sec. 6.3, 7.2); it gives no speed threshold. A vector slower than
// min_speed_mps has no usable heading, and a floor or a wall would otherwise become one big
// "group" of speed ≈ 0, so such vectors are labelled kStatic and take no part in the clustering
// (neither as core nor as border). The threshold is the bench's choice.
//
// Labels are exactly those of the textbook sequential algorithm run over the vectors in index
// order: clusters are numbered by their smallest core index, and a border vector next to cores of
// several clusters belongs to the one with the smallest number (the first to be expanded).
// Dbscan() gets them without the sequential expansion: a uniform grid of eps_distance_m cells
// gives every neighbouring pair once (a cell with itself and 4 of its 8 neighbours; the paper's
// O(N²) similarity step, Sec. 3.3, "parallelized using CPU threads", on `threads` threads), then
// core flags from the counts, clusters as union–find components of core–core pairs numbered by
// smallest core index, and each border vector to the smallest cluster number among its core
// neighbours — the same labels, independent of the thread count. Memory: 8 bytes per
// neighbouring pair. DbscanBruteForce() is the O(n²) textbook algorithm, the test reference.

#include <Eigen/Core>
#include <vector>

#include "common/config.h"

namespace crowdbench::perception::crowd_flow {

/// One flow vector projected on the ground plane (Alg. 1, pc_proj_start / pc_proj_end).
struct FlowVector {
  Eigen::Vector2d p_m{0, 0};  ///< Start point at t − dt, in G.
  Eigen::Vector2d q_m{0, 0};  ///< End point at t, in G.
};

struct DbscanConfig {
  /// D_euclidean: the robot width (Sec. 3.3). The paper gives no number; 0.5 m is a CoBot-sized
  /// base ("similar in size to an older child", Sec. 1.2).
  double eps_distance_m = 0.5;
  /// Diff_heading and Diff_speed: "decided experimentally" (Sec. 3.3), no values published.
  double eps_heading_rad = 30.0 * 3.14159265358979323846 / 180.0;
  double eps_speed_mps = 0.4;
  int min_points = 5;            ///< Neighbours (self included) that make a vector core.
  double min_speed_mps = 0.2;    ///< Slower: kStatic (bench's choice, see above).
  /// Alg. 1 builds the feature from the end point (Fv = [p_end; velocity]) while Sec. 3.3 speaks of
  /// the originating points; the text is followed unless this is set.
  bool distance_on_end_points = false;
  int threads = 2;               ///< Region-query threads (results do not depend on it).

  /// The keys eps_distance_m, eps_heading_deg, eps_speed_mps, min_points, min_speed_mps,
  /// distance_on_end_points and threads (of crowd_flow's section).
  void Serialize(config::Archive& a);
  /// @throws crowdbench::ConfigError naming the key when a value is out of range.
  void Validate() const;
};

inline constexpr int kNoise = -1;   ///< Moving, but neither core nor next to a core.
inline constexpr int kStatic = -2;  ///< Slower than min_speed_mps: not clustered.

struct FlowCluster {
  std::vector<int> members;           ///< Indices into the input, ascending.
  int core_count = 0;                 ///< Members that are core vectors.
  Eigen::Vector2d centroid_m{0, 0};   ///< Mean end point q, in G.
  Eigen::Vector2d velocity_mps{0, 0}; ///< Mean of the members' velocities, in G.
};

struct DbscanResult {
  std::vector<int> labels;            ///< Per input vector: cluster index, kNoise or kStatic.
  std::vector<FlowCluster> clusters;  ///< Ordered by their smallest core index.
  int static_count = 0;
  int noise_count = 0;
};

/// Grid-indexed, multi-threaded DBSCAN. @pre dt_s > 0. @throws crowdbench::Error on bad config.
DbscanResult Dbscan(const std::vector<FlowVector>& flow, double dt_s, const DbscanConfig& config);

/// The textbook O(n²) algorithm (Ester et al. 1996), single-threaded: the test reference.
DbscanResult DbscanBruteForce(const std::vector<FlowVector>& flow, double dt_s,
                              const DbscanConfig& config);

/// Absolute difference of two headings, wrapped to [0, π] (symmetric in its arguments).
double HeadingDifferenceRad(double a_rad, double b_rad);

}  // namespace crowdbench::perception::crowd_flow
