#pragma once
// What the sensor delivers for one frame — the only input a perception method gets.
// Frames: C = optical frame of the depth camera (x right, y down, z forward); W = world (z up).
// The sensor's pose X_WC is what the robot believes: its odometry pose times the extrinsic
// calibration X_BC, as on a real platform (the true pose stays in the ground truth).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "render/intrinsics.h"

namespace crowdbench::render {

struct SensorFrame {
  int index = 0;
  double t_s = 0.0;
  cv::Mat bgr;      ///< CV_8UC3, registered to depth (same camera).
  cv::Mat depth_m;  ///< CV_32F planar depth (m), 0 = invalid.
  cv::Mat invalid;  ///< CV_8U InvalidReason per pixel, 0 = valid.
  Intrinsics intrinsics;
  /// The sensor in the world as the robot's odometry places it (odometry pose · X_BC).
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  /// The extrinsic calibration: the sensor in the robot's base frame B.
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  /// Organised (width × height) XYZRGB cloud in C; NaN where depth is invalid.
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud;
};

/// Ground-truth images of the same frame (for scoring and export; never given to perception).
struct TruthImages {
  /// CV_32S, index into TruthFrame::agents; -2 = a static geom that can hide people (a pillar;
  /// the walls while someone is outside the hall); -1 = nothing, the floor, the other walls.
  cv::Mat agent_index;
  cv::Mat ideal_depth_m;  ///< CV_32F noise-free planar depth (m).
  /// What the sensor model reads, in the IR camera's view: with the depth registered into the
  /// colour camera (RegistrationConfig) that is not the view of the fields above.
  cv::Mat ir_ideal_depth_m;   ///< CV_32F noise-free depth in the IR camera, registered only (else empty).
  cv::Mat projector_depth_m;  ///< CV_32F depth seen from the IR projector (v1 shadow), or empty.
  cv::Mat ir_reflectance;     ///< CV_32F IR reflectance per pixel (dark material), or empty.
  cv::Mat ir_hair;            ///< CV_8U, 1 where the pixel shows hair (the sensor's holes), or empty.
};

/// Builds the organised cloud from depth and colour.
void BuildCloud(const cv::Mat& depth_m, const cv::Mat& bgr, const Intrinsics& k,
                pcl::PointCloud<pcl::PointXYZRGB>* cloud);

}  // namespace crowdbench::render
