#pragma once
// Depth sensor models applied to the ideal planar depth of the renderer.
//
// Input: ideal depth (CV_32F, metres, 0 where nothing was hit) and the frame index. Output: measured depth (CV_32F,
// metres, 0 = invalid) and a per-pixel reason code (CV_8U, InvalidReason).
//
// Kinect v1 (structured light), in this order per pixel:
//  1. range limits: outside [min_range_m, max_range_m] the pixel is invalid (render_kinect's
//     0.5–6 m by default);
//  2. axial noise, Nguyen, Izadi & Lovell (3DIMPVT 2012), Eq. for σ_z at θ < 60°:
//     σ_z(z) = 0.0012 + 0.0019 (z − 0.4)² m (the angle term arrives with the full model);
//  3. disparity quantisation: d = b f / z is rounded to 1/8 px (b = 7.5 cm), z = b f / d
//     (Khoshelham & Elberink 2012; step ≈ 2.85e-3 z² m at f = 571 px).
// Noise is drawn from a per-frame stream derived from the sensor seed and the frame index, so
// frames are reproducible one by one.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "render/intrinsics.h"

namespace crowdbench::render {

enum class InvalidReason : uint8_t { kValid = 0, kTooNear = 1, kTooFar = 2 };
inline constexpr int kInvalidReasonCount = 3;
const char* InvalidReasonName(InvalidReason reason);

enum class DepthModel { kIdeal, kKinectV1 };

struct KinectV1Config {
  double min_range_m = 0.5;
  double max_range_m = 6.0;
  double baseline_m = 0.075;
  double disparity_step_px = 0.125;  ///< 1/8 px sub-pixel disparity.
  bool axial_noise = true;
  bool quantisation = true;
};

struct DepthSensorConfig {
  DepthModel model = DepthModel::kKinectV1;
  KinectV1Config kinect_v1;
  uint64_t seed = 1;  ///< The "sensor" stream seed.
};

class DepthSensor {
 public:
  DepthSensor(const DepthSensorConfig& config, const Intrinsics& intrinsics);
  /// @pre ideal_depth_m is CV_32F of the intrinsics' size.
  void Apply(const cv::Mat& ideal_depth_m, int frame_index, cv::Mat* depth_m,
             cv::Mat* reason) const;
  /// Axial standard deviation (m) at planar depth z (m) for the configured model (0 if ideal).
  double AxialSigma(double z_m) const;
  /// Depth quantisation step (m) at z for the configured model (0 if off).
  double QuantisationStep(double z_m) const;
  const DepthSensorConfig& config() const { return config_; }

 private:
  DepthSensorConfig config_;
  Intrinsics intrinsics_;
};

/// Standard normal quantiles at (i + 0.5) / 65536, for fast table-driven Gaussian draws.
const float* NormalQuantileTable();

}  // namespace crowdbench::render
