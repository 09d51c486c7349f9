#include "render/registration.h"

#include <cmath>
#include <limits>

#include "common/error.h"
#include "render/depth_sensor.h"

namespace crowdbench::render {
namespace {

// The colour pixels an IR pixel covers: its footprint [u − ½, u + ½) × [v − ½, v + ½) at planar
// depth z, projected into the colour camera, holds the centres of columns u0 … u1 − 1 and rows
// v0 … v1 − 1 (none, one or several: the colour camera may see finer or coarser than the IR one).
// Footprints overlap their neighbours by this much (IR px): each moves by its own parallax
// f_c · offset / z, and neighbours a disparity step apart differ there by ≈ 0.04 px at any depth
// (the v1 lattice, 1/8 px in disparity, times offset / baseline and f_c / f_ir), which would
// otherwise open one-pixel gaps on smooth surfaces where a colour pixel's centre falls between.
constexpr double kFootprintMargin_px = 0.1;

struct Footprint {
  int u0, u1, v0, v1;
};
inline Footprint Cover(const Intrinsics& ir, const Intrinsics& color, double offset_x_m, int u, int v,
                       double z) {
  auto col = [&](double uu) { return color.fx * ((uu - ir.cx) / ir.fx - offset_x_m / z) + color.cx; };
  auto row = [&](double vv) { return color.fy * (vv - ir.cy) / ir.fy + color.cy; };
  const double h = 0.5 + kFootprintMargin_px;
  Footprint f{static_cast<int>(std::ceil(col(u - h))), static_cast<int>(std::ceil(col(u + h))),
              static_cast<int>(std::ceil(row(v - h))), static_cast<int>(std::ceil(row(v + h)))};
  f.u0 = std::max(f.u0, 0), f.v0 = std::max(f.v0, 0);
  f.u1 = std::min(f.u1, color.width), f.v1 = std::min(f.v1, color.height);
  return f;
}

template <typename Visit>
inline void ForEachCovered(const Footprint& f, Visit visit) {
  for (int vc = f.v0; vc < f.v1; ++vc)
    for (int uc = f.u0; uc < f.u1; ++uc) visit(uc, vc);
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
  const uint8_t kUnseen = static_cast<uint8_t>(InvalidReason::kRegistration);
  cv::Mat valid_z(color.height, color.width, CV_32F, cv::Scalar(kFar));
  cv::Mat invalid_z(color.height, color.width, CV_32F, cv::Scalar(kFar));
  cv::Mat invalid_why(color.height, color.width, CV_8U, cv::Scalar(kUnseen));
  constexpr double kFarAway_m = 1e6;  // where nothing is hit: the offset does not move it
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* z = depth_m.ptr<float>(v);
    const float* z0 = ideal_m.ptr<float>(v);
    const uint8_t* why = reason.ptr<uint8_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      if (z[u] > 0) {
        ForEachCovered(Cover(ir, color, offset_x_m, u, v, z[u]), [&](int uc, int vc) {
          float& best = valid_z.at<float>(vc, uc);
          best = std::min(best, z[u]);
        });
      } else if (z0[u] > 0) {
        ForEachCovered(Cover(ir, color, offset_x_m, u, v, z0[u]), [&](int uc, int vc) {
          float& best = invalid_z.at<float>(vc, uc);
          if (z0[u] < best) best = z0[u], invalid_why.at<uint8_t>(vc, uc) = why[u];
        });
      } else {
        // Nothing there reads as out of range wherever it lands, unless something nearer does.
        ForEachCovered(Cover(ir, color, offset_x_m, u, v, kFarAway_m), [&](int uc, int vc) {
          if (invalid_why.at<uint8_t>(vc, uc) == kUnseen) invalid_why.at<uint8_t>(vc, uc) = why[u];
        });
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
