#include "perception/ground_plane/ground_plane.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/console/print.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cmath>

namespace crowdbench::perception::ground_plane {

std::optional<GroundPlane> FitGroundPlane(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                          const Eigen::Vector3d& up_C,
                                          const GroundPlaneConfig& config) {
  if (cloud.size() < 3) return std::nullopt;
  // A view with no floor in it (a crowd right in front of the sensor) is a result here, not an
  // error: PCL would print one for every such frame.
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(config.distance_threshold_m);
  seg.setMaxIterations(config.max_iterations);
  seg.setAxis(up_C.cast<float>());
  seg.setEpsAngle(config.max_tilt_deg * M_PI / 180.0);
  // PCL seeds its RANSAC sampler with a constant unless asked for randomness: deterministic.
  auto input = cloud.makeShared();
  seg.setInputCloud(input);
  pcl::ModelCoefficients coeffs;
  pcl::PointIndices inliers;
  seg.segment(inliers, coeffs);
  if (coeffs.values.size() != 4 ||
      inliers.indices.size() < config.min_inlier_fraction * cloud.size())
    return std::nullopt;
  Eigen::Vector4d plane(coeffs.values[0], coeffs.values[1], coeffs.values[2], coeffs.values[3]);
  plane /= plane.head<3>().norm();
  if (plane.head<3>().dot(up_C) < 0) plane = -plane;
  const double tilt = std::acos(std::clamp(plane.head<3>().dot(up_C), -1.0, 1.0));
  if (tilt > config.max_tilt_deg * M_PI / 180.0 + 1e-6) return std::nullopt;
  GroundPlane g;
  g.coefficients_C = plane;
  g.inliers = std::move(inliers.indices);
  return g;
}

bool FitOrKeepGroundPlane(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3d& up_C,
                          const GroundPlaneConfig& config, std::optional<Eigen::Vector4d>* last_C) {
  const auto fitted = FitGroundPlane(cloud, up_C, config);
  if (fitted) *last_C = fitted->coefficients_C;
  return fitted.has_value();
}

}  // namespace crowdbench::perception::ground_plane
