#pragma once
// Ground plane averaged over valid RANSAC estimates (seed 000, Sec. 3.1; Alg. 1 l. 1–3).
//
// Input:  per frame, the point cloud in the camera frame C (metres; NaN points allowed) and the
//         vertical (world +z) in C, from the sensor's pose as an IMU or TF gives it.
// Output: the plane n·p + d = 0 in C (|n| = 1, n pointing up), the average of the valid
//         per-frame estimates.
//
// Per frame (Sec. 3.1): voxel-grid down-sampling (pcl::VoxelGrid; the paper's leaf size is cut
// off in Alg. 1, so seed 002's 0.03 m), optionally the pass-through "filtered by a height that is
// a little less than the height of the physical ground plane" (kept: points less than
// floor_band_m above the expected floor, when sensor_height_m is known), then
// ground_plane::FitGroundPlane (RANSAC, normal within max_tilt_deg of the vertical: "the maximum
// possible angle of incline of ramps").
// Averaging (Sec. 3.1): "the unit normal and the distance of the plane from the origin are
// assigned the average of the first 10 valid unit normals and distances … This could be repeated
// for every few frames to keep updating the ground plane." Here:
//   - collecting: every frame is fitted; each valid fit is kept. Until `samples` fits are in, the
//     plane reported is the mean of those so far (a plane from the first valid frame on; the
//     paper does not say what it uses meanwhile), flagged not settled.
//   - settled: after `samples` fits the mean is fixed and no more fits are run (the saving the
//     paper's averaging buys). With refresh_every_frames > 0, that many frames later a new round
//     of `samples` fits starts; the old plane stays in use until the new round completes.
// The mean normal is renormalised; d is the plain mean. The plane is kept in C: with the sensor
// rigid on a robot on a flat floor it is constant in C, which is what makes averaging valid.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "perception/ground_plane/ground_plane.h"

namespace crowdbench::perception::crowd_flow {

struct GroundPlaneAverageConfig {
  double voxel_m = 0.03;
  ground_plane::GroundPlaneConfig fit;
  int samples = 10;               ///< "the first 10 valid" estimates (Sec. 3.1).
  int refresh_every_frames = 0;   ///< 0: never refit once settled.
  double sensor_height_m = 0;     ///< > 0 enables the pass-through below.
  double floor_band_m = 0.3;      ///< Kept: points below expected floor + floor_band_m.
  double max_range_m = 8.0;       ///< Cropped first: keeps VoxelGrid's voxel count in int32.

  /// @throws crowdbench::Error naming the field when a value is out of range.
  void Validate() const;
};

/// Mean of planes (n, d) with |n| = 1: mean normal renormalised, mean d.
/// @pre planes non-empty, normals on one side (FitGroundPlane orients them up).
Eigen::Vector4d AveragePlanes(const std::vector<Eigen::Vector4d>& planes);

/// Voxel-grid down-sampling of the finite points within max_range_m of the origin.
pcl::PointCloud<pcl::PointXYZ> DownsampleForGround(const pcl::PointCloud<pcl::PointXYZ>& cloud_C,
                                                   double voxel_m, double max_range_m);

class GroundPlaneAverager {
 public:
  explicit GroundPlaneAverager(const GroundPlaneAverageConfig& config = {});

  /// Processes one frame. @return the current plane in C, nullopt until a first valid fit.
  std::optional<Eigen::Vector4d> Update(const pcl::PointCloud<pcl::PointXYZ>& cloud_C,
                                        const Eigen::Vector3d& up_C);

  std::optional<Eigen::Vector4d> plane_C() const { return plane_C_; }
  bool settled() const { return settled_; }
  /// Valid fits in the round being collected (0 when none is).
  int round_samples() const { return static_cast<int>(round_.size()); }
  int fits_run() const { return fits_run_; }  ///< RANSAC runs so far.

 private:
  GroundPlaneAverageConfig config_;
  std::optional<Eigen::Vector4d> plane_C_;
  std::vector<Eigen::Vector4d> round_;
  bool settled_ = false;
  bool collecting_ = true;
  int frames_since_settled_ = 0;
  int fits_run_ = 0;
};

}  // namespace crowdbench::perception::crowd_flow
