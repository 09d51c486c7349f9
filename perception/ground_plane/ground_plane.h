#pragma once
// Ground plane by RANSAC: the plane whose normal lies within max_tilt_deg of the vertical, fitted
// to a (down-sampled) cloud in the camera frame. Vertical comes from the sensor's pose, as a
// robot's IMU or TF would give it (seed 000, Alg. 1 l. 1–3; seed 002, Sec. III-B).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "common/config.h"

namespace crowdbench::perception::ground_plane {

struct GroundPlaneConfig {
  double distance_threshold_m = 0.1;  ///< Inlier band (seed 002, Sec. III-B: 0.1 m).
  double max_tilt_deg = 10.0;         ///< Largest angle between the normal and vertical.
  int max_iterations = 200;
  double min_inlier_fraction = 0.05;  ///< Fewer inliers than this: no plane.
  void Serialize(config::Archive& a) {
    a.Visit({"distance_threshold_m", "inlier band of the RANSAC plane"}, &distance_threshold_m,
            config::OpenClosed(0, 1));
    a.Visit({"max_tilt_deg", "largest angle between its normal and vertical"}, &max_tilt_deg,
            config::Closed(0, 90));
    a.Visit({"max_iterations", "RANSAC iterations"}, &max_iterations, config::IntRange{1, 100000});
    a.Visit({"min_inlier_fraction", "fewer inliers than this share: no plane"},
            &min_inlier_fraction, config::Closed(0, 1));
  }
};

struct GroundPlane {
  Eigen::Vector4d coefficients_C{0, 0, 0, 0};  ///< n·p + d = 0, |n| = 1, n pointing up.
  std::vector<int> inliers;
};

/// The vertical (world +z) in the camera frame C, from the sensor's pose X_WC.
inline Eigen::Vector3d UpInCamera(const Eigen::Isometry3d& X_WC) {
  return X_WC.linear().transpose() * Eigen::Vector3d::UnitZ();
}

/// @param up_C the vertical (world +z) expressed in the camera frame (UpInCamera).
/// @return nullopt when no plane satisfies the bounds.
std::optional<GroundPlane> FitGroundPlane(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                          const Eigen::Vector3d& up_C,
                                          const GroundPlaneConfig& config);

/// A method's floor over frames: FitGroundPlane on `cloud`; a plane found replaces `*last_C`,
/// and when this cloud gives none the earlier frame's stays. @return whether this cloud gave one
/// (Health::ground_plane).
bool FitOrKeepGroundPlane(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3d& up_C,
                          const GroundPlaneConfig& config, std::optional<Eigen::Vector4d>* last_C);

}  // namespace crowdbench::perception::ground_plane
