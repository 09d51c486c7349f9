#pragma once
// Baseline people detector: one detection per person-sized Euclidean cluster above the floor.
//
// Stages (seed 002, Sec. III-A–C, with its parameters as defaults):
//   1. valid points of the organised cloud, cropped to max_range_m;
//   2. voxel grid, 0.03 m leaf (Sec. III-A);
//   3. RANSAC ground plane, normal within max_tilt_deg of vertical, 0.1 m band (Sec. III-B);
//   4. points between min_point_height_m and max_point_height_m above that plane;
//   5. Euclidean clustering, 0.06 m tolerance = twice the voxel (Sec. III-C): two points share a
//      cluster when a chain of points each within the tolerance of the next joins them. Two
//      searches give the same clusters: the paper's search tree (PCL's KD-tree extraction) and a
//      uniform grid of tolerance-sized cells (default: several times faster, see bench/);
//   6. clusters whose floor centroids lie within merge_distance_m are merged: one body cut in
//      two by an occluder or by depth quantisation (Munaro & Menegatti's merge, seed 002 ref. [8]);
//   7. a cluster is a person when its top lies in [min_height_m, max_height_m] above the floor,
//      its footprint is at most max_footprint_m across and it has ≥ min_points points.
//      (Size alone cannot tell a pillar cut by the top of the image from a person: the paper's
//      VFH + SVM head classifier does that; this baseline reports such pillars.)
// Output: detections at the cluster's floor centroid (world frame), no velocity.
// The plane of the last frame is kept when RANSAC fails on the current one.

#include <optional>

#include "perception/ground_plane/ground_plane.h"
#include "common/config.h"
#include "perception/method.h"
#include "perception/registry.h"

namespace crowdbench::perception::euclidean_clusters {

enum class ClusterSearch { kGrid, kKdTree };

/// Euclidean clusters of `cloud` with a uniform-grid neighbour search: the same partition as
/// PCL's EuclideanClusterExtraction. Clusters are ordered by their smallest point index.
std::vector<std::vector<int>> GridEuclideanClusters(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                                    double tolerance_m);
/// The same through PCL's KD-tree extraction (the paper's formulation).
std::vector<std::vector<int>> KdTreeEuclideanClusters(
    const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, double tolerance_m);

struct EuclideanClustersConfig {
  ClusterSearch search = ClusterSearch::kGrid;
  double max_range_m = 8.0;
  double voxel_m = 0.03;
  ground_plane::GroundPlaneConfig ground;
  double min_point_height_m = 0.1;  ///< Equal to the ground band: the floor and shoes go.
  double max_point_height_m = 2.5;
  double cluster_tolerance_m = 0.06;
  int min_points = 30;
  double merge_distance_m = 0.3;
  double min_height_m = 1.0;
  double max_height_m = 2.3;
  double max_footprint_m = 1.2;
  void Serialize(config::Archive& a);
};

/// The method's entry in the registry: "euclidean_clusters".
MethodInfo Info();

class EuclideanClusters final : public Method {
 public:
  explicit EuclideanClusters(const EuclideanClustersConfig& config = {});
  std::string name() const override;
  PerceptionOutput Process(const render::SensorFrame& current,
                           const render::SensorFrame* previous) override;

 private:
  EuclideanClustersConfig config_;
  std::optional<Eigen::Vector4d> last_plane_C_;
};

}  // namespace crowdbench::perception::euclidean_clusters
