#include "perception/crowd_flow/ground_plane_average.h"

#include <pcl/filters/voxel_grid.h>

#include <cmath>

#include "common/error.h"

namespace crowdbench::perception::crowd_flow {

void GroundPlaneAverageConfig::Validate() const {
  CB_CHECK(voxel_m > 0, "ground_plane_average.voxel_m must be > 0, got " << voxel_m);
  CB_CHECK(samples >= 1, "ground_plane_average.samples must be ≥ 1, got " << samples);
  CB_CHECK(refresh_every_frames >= 0, "ground_plane_average.refresh_every_frames must be ≥ 0, got "
                                          << refresh_every_frames);
  CB_CHECK(sensor_height_m >= 0, "ground_plane_average.sensor_height_m must be ≥ 0, got "
                                     << sensor_height_m);
  CB_CHECK(floor_band_m > 0, "ground_plane_average.floor_band_m must be > 0, got " << floor_band_m);
  CB_CHECK(max_range_m > 0, "ground_plane_average.max_range_m must be > 0, got " << max_range_m);
  // VoxelGrid returns its input unfiltered when the voxel count overflows int32 (facts.md).
  CB_CHECK(std::pow(2 * max_range_m / voxel_m, 3) < 2.0e9,
           "ground_plane_average: max_range_m " << max_range_m << " too large for voxel_m "
                                                << voxel_m);
}

Eigen::Vector4d AveragePlanes(const std::vector<Eigen::Vector4d>& planes) {
  CB_CHECK(!planes.empty(), "ground_plane_average: no planes to average");
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (const auto& p : planes) sum += p;
  Eigen::Vector4d mean = sum / static_cast<double>(planes.size());
  mean.head<3>().normalize();
  return mean;
}

pcl::PointCloud<pcl::PointXYZ> DownsampleForGround(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                                   double voxel_m, double max_range_m) {
  auto valid = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  valid->reserve(cloud.size());
  const float r2 = static_cast<float>(max_range_m * max_range_m);
  for (const auto& p : cloud.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
        p.x * p.x + p.y * p.y + p.z * p.z <= r2)
      valid->push_back(p);
  pcl::PointCloud<pcl::PointXYZ> down;
  if (valid->empty()) return down;
  pcl::VoxelGrid<pcl::PointXYZ> voxel;
  const float leaf = static_cast<float>(voxel_m);
  voxel.setLeafSize(leaf, leaf, leaf);
  voxel.setInputCloud(valid);
  voxel.filter(down);
  return down;
}

GroundPlaneAverager::GroundPlaneAverager(const GroundPlaneAverageConfig& config) : config_(config) {
  config_.Validate();
}

std::optional<Eigen::Vector4d> GroundPlaneAverager::Update(
    const pcl::PointCloud<pcl::PointXYZ>& cloud_C, const Eigen::Vector3d& up_C) {
  CB_CHECK(up_C.allFinite() && up_C.norm() > 0.5,
           "ground_plane_average: up_C must be a unit vector");
  if (settled_ && !collecting_) {
    ++frames_since_settled_;
    if (config_.refresh_every_frames > 0 &&
        frames_since_settled_ >= config_.refresh_every_frames) {
      collecting_ = true;
      round_.clear();
    }
  }
  if (!collecting_) return plane_C_;

  pcl::PointCloud<pcl::PointXYZ> down =
      DownsampleForGround(cloud_C, config_.voxel_m, config_.max_range_m);
  if (config_.sensor_height_m > 0) {
    // Height above the expected floor: up·p + sensor_height (the sensor sits at the origin of C).
    const Eigen::Vector3f up = up_C.normalized().cast<float>();
    const float h0 = static_cast<float>(config_.sensor_height_m);
    const float band = static_cast<float>(config_.floor_band_m);
    pcl::PointCloud<pcl::PointXYZ> low;
    for (const auto& p : down.points)
      if (up.dot(p.getVector3fMap()) + h0 < band) low.push_back(p);
    down.swap(low);
  }
  ++fits_run_;
  const auto fit = ground_plane::FitGroundPlane(down, up_C.normalized(), config_.fit);
  if (!fit) return plane_C_;
  round_.push_back(fit->coefficients_C);
  const Eigen::Vector4d mean = AveragePlanes(round_);
  if (!settled_) plane_C_ = mean;  // first round: the mean so far
  if (static_cast<int>(round_.size()) >= config_.samples) {
    plane_C_ = mean;
    settled_ = true;
    collecting_ = false;
    frames_since_settled_ = 0;
    round_.clear();
  }
  return plane_C_;
}

}  // namespace crowdbench::perception::crowd_flow
