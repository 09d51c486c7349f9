#pragma once
// Pinhole intrinsics in OpenCV's convention: pixel (u, v) = (fx X/Z + cx, fy Y/Z + cy) in the
// optical frame C (x right, y down, z forward), u, v indices of pixel centres (0 = first pixel).

#include <Eigen/Core>
#include <cmath>

namespace crowdbench::render {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  ///< (px)
  int width = 0, height = 0;              ///< (px)

  /// MuJoCo's camera: vertical field of view, square pixels, principal point at the centre.
  static Intrinsics FromFovy(double fovy_deg, int width_px, int height_px) {
    Intrinsics k;
    k.width = width_px;
    k.height = height_px;
    k.fy = 0.5 * height_px / std::tan(0.5 * fovy_deg * M_PI / 180.0);
    k.fx = k.fy;
    k.cx = 0.5 * width_px - 0.5;
    k.cy = 0.5 * height_px - 0.5;
    return k;
  }
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const {
    return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy};
  }
  /// The point at planar depth z_m seen through pixel (u, v).
  Eigen::Vector3d Unproject(double u, double v, double z_m) const {
    return {(u - cx) / fx * z_m, (v - cy) / fy * z_m, z_m};
  }
};

}  // namespace crowdbench::render
