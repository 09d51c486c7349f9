#include "render/depth_sensor.h"

#include <cmath>
#include <vector>

#include "common/error.h"
#include "common/parallel.h"
#include "common/rng.h"

namespace crowdbench::render {
namespace {

// Inverse of the standard normal CDF (P. J. Acklam's rational approximation, |rel. err| < 1.2e-9).
double NormalQuantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - lo) return -NormalQuantile(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

}  // namespace

const char* InvalidReasonName(InvalidReason reason) {
  switch (reason) {
    case InvalidReason::kValid:
      return "valid";
    case InvalidReason::kTooNear:
      return "too_near";
    case InvalidReason::kTooFar:
      return "too_far";
  }
  return "unknown";
}

const float* NormalQuantileTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (int i = 0; i < 65536; ++i) t[i] = static_cast<float>(NormalQuantile((i + 0.5) / 65536.0));
    return t;
  }();
  return table.data();
}

DepthSensor::DepthSensor(const DepthSensorConfig& config, const Intrinsics& intrinsics)
    : config_(config), intrinsics_(intrinsics) {
  const KinectV1Config& k = config_.kinect_v1;
  CB_CHECK(k.min_range_m >= 0 && k.max_range_m > k.min_range_m,
           "sensor range must satisfy 0 <= min_range_m < max_range_m");
  CB_CHECK(k.baseline_m > 0 && k.disparity_step_px > 0,
           "sensor baseline_m and disparity_step_px must be > 0");
}

double DepthSensor::AxialSigma(double z) const {
  if (config_.model != DepthModel::kKinectV1 || !config_.kinect_v1.axial_noise) return 0.0;
  return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
}

double DepthSensor::QuantisationStep(double z) const {
  if (config_.model != DepthModel::kKinectV1 || !config_.kinect_v1.quantisation) return 0.0;
  const double bf = config_.kinect_v1.baseline_m * intrinsics_.fx;
  return config_.kinect_v1.disparity_step_px * z * z / bf;
}

void DepthSensor::Apply(const cv::Mat& ideal, int frame_index, cv::Mat* depth_m,
                        cv::Mat* reason) const {
  CB_CHECK(ideal.type() == CV_32F, "DepthSensor::Apply: depth must be CV_32F");
  depth_m->create(ideal.size(), CV_32F);
  reason->create(ideal.size(), CV_8U);
  if (config_.model == DepthModel::kIdeal) {
    ideal.copyTo(*depth_m);
    // Only "nothing there" (0) is invalid.
    cv::compare(ideal, 0.0f, *reason, cv::CMP_LE);
    reason->setTo(static_cast<uint8_t>(InvalidReason::kTooFar), *reason);
    return;
  }
  const KinectV1Config& k = config_.kinect_v1;
  const float zmin = static_cast<float>(k.min_range_m), zmax = static_cast<float>(k.max_range_m);
  const float bf = static_cast<float>(k.baseline_m * intrinsics_.fx);
  const float step = static_cast<float>(k.disparity_step_px);
  const float* table = NormalQuantileTable();
  const uint64_t frame_seed = Mix64(config_.seed ^ Mix64(static_cast<uint64_t>(frame_index) + 1));
  // One stream per row: rows run in parallel and the noise stays the same bit for bit.
  ParallelRows(ideal.rows, [&](int row_begin, int row_end) {
  for (int r = row_begin; r < row_end; ++r) {
    Rng rng(frame_seed ^ Mix64(static_cast<uint64_t>(r) + 0x5851F42D4C957F2Dull));
    uint64_t bits = 0;
    int bits_left = 0;
    const float* z_in = ideal.ptr<float>(r);
    float* z_out = depth_m->ptr<float>(r);
    uint8_t* why = reason->ptr<uint8_t>(r);
    for (int c = 0; c < ideal.cols; ++c) {
      float z = z_in[c];
      if (z < zmin || z > zmax) {
        // z = 0: nothing was hit, which the sensor sees as out of range far.
        z_out[c] = 0.0f;
        why[c] = static_cast<uint8_t>(z > 0.0f && z < zmin ? InvalidReason::kTooNear
                                                            : InvalidReason::kTooFar);
        continue;
      }
      if (k.axial_noise) {
        if (bits_left == 0) bits = rng.Next(), bits_left = 4;
        const float n = table[bits & 0xFFFF];
        bits >>= 16, --bits_left;
        const float dz = z - 0.4f;
        z += (0.0012f + 0.0019f * dz * dz) * n;
      }
      if (k.quantisation) {
        const float disparity = bf / z;
        z = bf / (std::nearbyint(disparity / step) * step);
      }
      z_out[c] = z;
      why[c] = 0;
    }
  }
  });
}

}  // namespace crowdbench::render
