#include "render/registration.h"

#include <cmath>
#include <limits>

#include "common/error.h"
#include "render/depth_sensor.h"

namespace crowdbench::render {
namespace {

// Where a point at planar depth z seen through IR pixel (u, v) lands in the colour image.
struct ColorPixel {
  int u, v;
};
inline bool Land(const Intrinsics& ir, const Intrinsics& color, double offset_x_m, int u, int v,
                 double z, ColorPixel* out) {
  const double x = (u - ir.cx) / ir.fx * z - offset_x_m, y = (v - ir.cy) / ir.fy * z;
  const long uc = std::lround(color.fx * x / z + color.cx), vc = std::lround(color.fy * y / z + color.cy);
  if (uc < 0 || vc < 0 || uc >= color.width || vc >= color.height) return false;
  *out = {static_cast<int>(uc), static_cast<int>(vc)};
  return true;
}

}  // namespace

void RegisterDepth(const cv::Mat& depth_m, const cv::Mat& reason, const cv::Mat& ideal_m,
                   const Intrinsics& ir, const Intrinsics& color, double offset_x_m,
                   cv::Mat* registered_m, cv::Mat* registered_reason) {
  CB_CHECK(depth_m.type() == CV_32F && reason.type() == CV_8U && ideal_m.type() == CV_32F &&
               depth_m.size() == reason.size() && depth_m.size() == ideal_m.size() &&
               depth_m.cols == ir.width && depth_m.rows == ir.height,
           "RegisterDepth: depth, reason and ideal depth must be of the IR camera's size");
  const float kFar = std::numeric_limits<float>::infinity();
  cv::Mat valid_z(color.height, color.width, CV_32F, cv::Scalar(kFar));
  cv::Mat invalid_z(color.height, color.width, CV_32F, cv::Scalar(kFar));
  cv::Mat invalid_why(color.height, color.width, CV_8U,
                      cv::Scalar(static_cast<uint8_t>(InvalidReason::kRegistration)));
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* z = depth_m.ptr<float>(v);
    const float* z0 = ideal_m.ptr<float>(v);
    const uint8_t* why = reason.ptr<uint8_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      ColorPixel p;
      if (z[u] > 0) {
        if (!Land(ir, color, offset_x_m, u, v, z[u], &p)) continue;
        float& best = valid_z.at<float>(p.v, p.u);
        if (z[u] < best) best = z[u];
      } else if (z0[u] > 0 && Land(ir, color, offset_x_m, u, v, z0[u], &p)) {
        float& best = invalid_z.at<float>(p.v, p.u);
        if (z0[u] < best) best = z0[u], invalid_why.at<uint8_t>(p.v, p.u) = why[u];
      } else if (!(z0[u] > 0)) {
        // Nothing there: it reads as out of range wherever it lands; take it at the IR pixel's
        // own direction far away (the offset does not move it).
        const long uc = std::lround((u - ir.cx) / ir.fx * color.fx + color.cx);
        const long vc = std::lround((v - ir.cy) / ir.fy * color.fy + color.cy);
        if (uc < 0 || vc < 0 || uc >= color.width || vc >= color.height) continue;
        if (invalid_why.at<uint8_t>(vc, uc) == static_cast<uint8_t>(InvalidReason::kRegistration))
          invalid_why.at<uint8_t>(vc, uc) = why[u];
      }
    }
  }
  registered_m->create(color.height, color.width, CV_32F);
  registered_reason->create(color.height, color.width, CV_8U);
  for (int v = 0; v < color.height; ++v)
    for (int u = 0; u < color.width; ++u) {
      const float z = valid_z.at<float>(v, u), zi = invalid_z.at<float>(v, u);
      // A valid sample wins unless an invalid one lies clearly in front of it (it hides it).
      const bool valid = z < kFar && !(zi < 0.98f * z);
      registered_m->at<float>(v, u) = valid ? z : 0.0f;
      registered_reason->at<uint8_t>(v, u) = valid ? 0 : invalid_why.at<uint8_t>(v, u);
    }
}

}  // namespace crowdbench::render
