#include "render/depth_sensor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/parallel.h"
#include "common/rng.h"

namespace crowdbench::render {
namespace {

constexpr float kHalfPi = 1.57079632679f;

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

// Standard normal quantiles at (i + 0.5) / 256: coarse draws for the integer pixel offsets of
// the lateral noise and for 8-bit colour noise (1 KiB, stays in L1).
const float* CoarseNormalTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(256);
    for (int i = 0; i < 256; ++i) t[i] = static_cast<float>(NormalQuantile((i + 0.5) / 256.0));
    return t;
  }();
  return table.data();
}

// acos with |error| < 7e-5 rad (Abramowitz & Stegun 4.4.45), x in [0, 1].
inline float FastAcos(float x) {
  return std::sqrt(1.0f - x) * (1.5707288f + x * (-0.2121144f + x * (0.0742610f - 0.0187293f * x)));
}

// Random bits handed out 8 or 16 at a time.
class BitSource {
 public:
  explicit BitSource(uint64_t seed) : rng_(seed) {}
  uint32_t Take16() { return Take(16); }
  uint32_t Take8() { return Take(8); }

 private:
  uint32_t Take(int n) {
    if (left_ < n) bits_ = rng_.Next(), left_ = 64;
    const uint32_t v = static_cast<uint32_t>(bits_ & ((1ull << n) - 1));
    bits_ >>= n, left_ -= n;
    return v;
  }
  Rng rng_;
  uint64_t bits_ = 0;
  int left_ = 0;
};

uint64_t RowSeed(uint64_t frame_seed, int row, uint64_t concern) {
  return frame_seed ^ Mix64(static_cast<uint64_t>(row) * 0x9E3779B97F4A7C15ull + concern);
}

// Local minimum and maximum of the ideal depth over a (2r+1)² window: the depth-edge test.
void LocalMinMax(const cv::Mat& z, int radius, cv::Mat* zmin, cv::Mat* zmax) {
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {2 * radius + 1, 2 * radius + 1});
  cv::erode(z, *zmin, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
  cv::dilate(z, *zmax, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
}

// Incidence angle geometry of a depth map: cos θ between the surface normal and the viewing ray
// at pixel (c, r), the depth gradient taken one-sided towards the smoother neighbour.
struct NormalGeometry {
  float fx, fy, cx, cy;
  float CosIncidence(const cv::Mat& z, int r, int c) const {
    const float z0 = z.ptr<float>(r)[c];
    auto grad = [z0](float a, float b) {  // a: previous neighbour, b: next
      const float da = a > 0 ? z0 - a : 1e9f, db = b > 0 ? b - z0 : 1e9f;
      const float g = std::abs(da) < std::abs(db) ? da : db;
      return g > 1e8f ? 0.0f : g;
    };
    const float* row = z.ptr<float>(r);
    const float gx = grad(c > 0 ? row[c - 1] : 0.0f, c + 1 < z.cols ? row[c + 1] : 0.0f);
    const float gy = grad(r > 0 ? z.ptr<float>(r - 1)[c] : 0.0f,
                          r + 1 < z.rows ? z.ptr<float>(r + 1)[c] : 0.0f);
    // P(u, v) = z (x̂, ŷ, 1) with x̂ = (u − cx)/fx, ŷ = (v − cy)/fy; n = ∂P/∂u × ∂P/∂v.
    const float xh = (c - cx) / fx, yh = (r - cy) / fy;
    const float ux = z0 / fx + xh * gx, uy = yh * gx, uz = gx;
    const float vx = xh * gy, vy = z0 / fy + yh * gy, vz = gy;
    const float nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const float dot = nx * xh + ny * yh + nz;
    const float n2 = nx * nx + ny * ny + nz * nz, r2 = xh * xh + yh * yh + 1.0f;
    return n2 > 0 ? std::min(1.0f, std::abs(dot) / std::sqrt(n2 * r2)) : 1.0f;
  }
};

// Whether a pixel showing reflectance `refl` at depth z returns too little IR: ramp from
// always (return ≤ m) to never (return ≥ 2m).
inline bool DarkDrop(float refl, float z, float min_return, BitSource& bits) {
  const float ret = refl / (z * z);
  if (ret >= 2.0f * min_return) return false;
  if (ret <= min_return) return true;
  const float p = (2.0f * min_return - ret) / min_return;
  return (bits.Take16() + 0.5f) * (1.0f / 65536.0f) < p;
}

inline bool Dropout(const DropoutConfig& d, BitSource& bits) {
  return d.enabled && (bits.Take16() + 0.5f) * (1.0f / 65536.0f) < d.probability;
}

void CheckRange(const RangeLimits& r, const char* model) {
  CB_CHECK(r.min_m >= 0 && r.max_m > r.min_m,
           "sensor." << model << ".range: must satisfy 0 <= min_m < max_m");
}

void CheckEdge(const EdgeConfig& e, const char* model) {
  CB_CHECK(e.radius_px >= 1 && e.radius_px <= 5 && e.jump_ratio > 0,
           "sensor." << model << ".edge: radius_px in [1, 5] and jump_ratio > 0 required");
}

}  // namespace

const char* InvalidReasonName(InvalidReason reason) {
  switch (reason) {
    case InvalidReason::kValid: return "valid";
    case InvalidReason::kTooNear: return "too_near";
    case InvalidReason::kTooFar: return "too_far";
    case InvalidReason::kShadow: return "shadow";
    case InvalidReason::kEdge: return "edge";
    case InvalidReason::kGrazing: return "grazing";
    case InvalidReason::kDarkMaterial: return "dark_material";
    case InvalidReason::kDropout: return "dropout";
  }
  return "unknown";
}

cv::Vec3b InvalidReasonColor(InvalidReason reason) {
  switch (reason) {  // BGR
    case InvalidReason::kValid: return {0, 0, 0};
    case InvalidReason::kTooNear: return {255, 0, 255};     // magenta
    case InvalidReason::kTooFar: return {90, 90, 90};       // grey
    case InvalidReason::kShadow: return {255, 128, 0};      // blue
    case InvalidReason::kEdge: return {0, 215, 255};        // yellow
    case InvalidReason::kGrazing: return {0, 128, 255};     // orange
    case InvalidReason::kDarkMaterial: return {60, 20, 220};  // red
    case InvalidReason::kDropout: return {255, 255, 255};   // white
  }
  return {0, 0, 0};
}

const char* DepthModelName(DepthModel model) {
  switch (model) {
    case DepthModel::kIdeal: return "ideal";
    case DepthModel::kKinectV1: return "kinect_v1";
    case DepthModel::kKinectV2: return "kinect_v2";
  }
  return "unknown";
}

cv::Mat ReasonImage(const cv::Mat& reason) {
  CB_CHECK(reason.type() == CV_8U, "ReasonImage: reason must be CV_8U");
  cv::Mat out(reason.size(), CV_8UC3);
  cv::Vec3b lut[256];
  for (int i = 0; i < 256; ++i)
    lut[i] = i < kInvalidReasonCount ? InvalidReasonColor(static_cast<InvalidReason>(i))
                                     : cv::Vec3b(255, 255, 255);
  for (int r = 0; r < reason.rows; ++r) {
    const uint8_t* in = reason.ptr<uint8_t>(r);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < reason.cols; ++c) o[c] = lut[in[c]];
  }
  return out;
}

DepthSensorConfig DepthSensorConfig::AllOff(DepthModel model) {
  DepthSensorConfig c;
  c.model = model;
  for (RangeLimits* r : {&c.kinect_v1.range, &c.kinect_v2.range}) r->enabled = false;
  for (EdgeConfig* e : {&c.kinect_v1.edge, &c.kinect_v2.edge}) e->enabled = false;
  for (GrazingConfig* g : {&c.kinect_v1.grazing, &c.kinect_v2.grazing}) g->enabled = false;
  for (DarkMaterialConfig* d : {&c.kinect_v1.dark_material, &c.kinect_v2.dark_material})
    d->enabled = false;
  for (DropoutConfig* d : {&c.kinect_v1.dropout, &c.kinect_v2.dropout}) d->enabled = false;
  c.kinect_v1.axial_noise = c.kinect_v1.lateral_noise = c.kinect_v1.quantisation = false;
  c.kinect_v1.projector_shadow = false;
  c.kinect_v2.axial_noise = c.kinect_v2.flying_pixels = false;
  c.kinect_v2.output_step_m = 0.0;
  c.color.enabled = c.color.motion_blur = false;
  return c;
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
  const KinectV1Config& k1 = config_.kinect_v1;
  const KinectV2Config& k2 = config_.kinect_v2;
  CheckRange(k1.range, "kinect_v1");
  CheckRange(k2.range, "kinect_v2");
  CheckEdge(k1.edge, "kinect_v1");
  CheckEdge(k2.edge, "kinect_v2");
  CB_CHECK(k1.baseline_m > 0 && k1.disparity_step_px > 0,
           "sensor.kinect_v1: baseline_m and disparity_step_px must be > 0");
  CB_CHECK(k2.filtered_share >= 0 && k2.filtered_share <= 1 && k2.output_step_m >= 0,
           "sensor.kinect_v2: filtered_share in [0, 1] and output_step_m >= 0 required");
  for (const GrazingConfig* g : {&k1.grazing, &k2.grazing})
    CB_CHECK(g->limit_deg > 0 && g->limit_deg < 90, "sensor: grazing.limit_deg must lie in (0, 90)");
  for (const DropoutConfig* d : {&k1.dropout, &k2.dropout})
    CB_CHECK(d->probability >= 0 && d->probability <= 1,
             "sensor: dropout.probability must lie in [0, 1]");
  CB_CHECK(config_.color.exposure_s >= 0 && config_.color.blur_taps >= 2,
           "sensor.color: exposure_s >= 0 and blur_taps >= 2 required");
  if (config_.color.enabled) {
    // ICL-NUIM (Handa et al. 2014): I' = I + √I σ_s N + σ_c N; the two Gaussians add to one of
    // variance I σ_s² + σ_c², drawn from 256 quantiles and rounded to the 8-bit output.
    const float* q = CoarseNormalTable();
    color_table_.resize(3 * 256 * 256);
    for (int ch = 0; ch < 3; ++ch)
      for (int i = 0; i < 256; ++i) {
        const double sigma = ColorSigma(ch, i / 255.0);
        for (int k = 0; k < 256; ++k) {
          const double v = std::nearbyint(i + 255.0 * sigma * q[k]);
          color_table_[(ch * 256 + i) * 256 + k] = static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
        }
      }
  }
}

double DepthSensor::ColorSigma(int ch, double intensity) const {
  const ColorNoiseConfig& c = config_.color;
  if (!c.enabled) return 0.0;
  return std::sqrt(intensity * c.shot_rgb[ch] * c.shot_rgb[ch] + c.read_rgb[ch] * c.read_rgb[ch]);
}

RangeLimits DepthSensor::Range() const {
  const RangeLimits off{false, 0.0, std::numeric_limits<double>::infinity()};
  switch (config_.model) {
    case DepthModel::kKinectV1: return config_.kinect_v1.range.enabled ? config_.kinect_v1.range : off;
    case DepthModel::kKinectV2: return config_.kinect_v2.range.enabled ? config_.kinect_v2.range : off;
    case DepthModel::kIdeal: break;
  }
  return off;
}

double DepthSensor::AxialSigma(double z, double theta) const {
  const double t = std::min(theta, 0.5 * M_PI - 1e-3);
  if (config_.model == DepthModel::kKinectV1 && config_.kinect_v1.axial_noise) {
    // Nguyen et al. 2012, Eq. 7 (θ in the 10°–60° band) with the θ > 60° term.
    double s = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    if (t > M_PI / 3) s += 0.0001 / std::sqrt(z) * t * t / ((0.5 * M_PI - t) * (0.5 * M_PI - t));
    return s;
  }
  if (config_.model == DepthModel::kKinectV2 && config_.kinect_v2.axial_noise) {
    // Fankhauser et al. 2015, axial noise fit (mm, z in m).
    const double mm = 1.5 - 0.5 * z + 0.3 * z * z +
                      0.1 * std::pow(z, 1.5) * t * t / ((0.5 * M_PI - t) * (0.5 * M_PI - t));
    return 1e-3 * mm;
  }
  return 0.0;
}

double DepthSensor::LateralSigmaPx(double theta) const {
  if (config_.model != DepthModel::kKinectV1 || !config_.kinect_v1.lateral_noise) return 0.0;
  const double t = std::min(theta, 0.5 * M_PI - 1e-3);
  return 0.8 + 0.035 * t / (0.5 * M_PI - t);  // Nguyen et al. 2012, Eq. 6
}

double DepthSensor::QuantisationStep(double z) const {
  if (config_.model == DepthModel::kKinectV1 && config_.kinect_v1.quantisation) {
    const double bf = config_.kinect_v1.baseline_m * intrinsics_.fx;
    return config_.kinect_v1.disparity_step_px * z * z / bf;
  }
  if (config_.model == DepthModel::kKinectV2) return config_.kinect_v2.output_step_m;
  return 0.0;
}

double DepthSensor::ShadowWidthPx(double z_fg, double z_bg) const {
  if (!config_.NeedsProjectorDepth()) return 0.0;
  return config_.kinect_v1.baseline_m * intrinsics_.fx * (1.0 / z_fg - 1.0 / z_bg);
}

void DepthSensor::Apply(const cv::Mat& ideal, int frame_index, cv::Mat* depth_m,
                        cv::Mat* reason) const {
  SensorInputs in;
  in.ideal_depth_m = &ideal;
  Apply(in, frame_index, depth_m, reason);
}

void DepthSensor::Apply(const SensorInputs& in, int frame_index, cv::Mat* depth_m,
                        cv::Mat* reason) const {
  CB_CHECK(in.ideal_depth_m != nullptr, "DepthSensor::Apply: no ideal depth");
  const cv::Mat& ideal = *in.ideal_depth_m;
  CB_CHECK(ideal.type() == CV_32F && ideal.cols == intrinsics_.width &&
               ideal.rows == intrinsics_.height,
           "DepthSensor::Apply: depth must be CV_32F of the intrinsics' size");
  if (config_.NeedsProjectorDepth())
    CB_CHECK(in.projector_depth_m && in.projector_depth_m->size() == ideal.size(),
             "DepthSensor::Apply: the projector shadow needs the projector's depth render");
  if (in.ir_reflectance)
    CB_CHECK(in.ir_reflectance->type() == CV_32F && in.ir_reflectance->size() == ideal.size(),
             "DepthSensor::Apply: ir_reflectance must be CV_32F of the depth's size");
  depth_m->create(ideal.size(), CV_32F);
  reason->create(ideal.size(), CV_8U);
  const uint64_t frame_seed = Mix64(config_.seed ^ Mix64(static_cast<uint64_t>(frame_index) + 1));
  switch (config_.model) {
    case DepthModel::kKinectV1: ApplyKinectV1(in, frame_seed, depth_m, reason); return;
    case DepthModel::kKinectV2: ApplyKinectV2(in, frame_seed, depth_m, reason); return;
    case DepthModel::kIdeal: break;
  }
  ideal.copyTo(*depth_m);
  // Only "nothing there" (0) is invalid.
  cv::compare(ideal, 0.0f, *reason, cv::CMP_LE);
  reason->setTo(static_cast<uint8_t>(InvalidReason::kTooFar), *reason);
}

void DepthSensor::ApplyKinectV1(const SensorInputs& in, uint64_t frame_seed, cv::Mat* depth_m,
                                cv::Mat* reason) const {
  const cv::Mat& ideal = *in.ideal_depth_m;
  const KinectV1Config& k = config_.kinect_v1;
  const int w = ideal.cols, h = ideal.rows;
  const float zmin = k.range.enabled ? static_cast<float>(k.range.min_m) : 0.0f;
  const float zmax = k.range.enabled ? static_cast<float>(k.range.max_m) : 1e30f;
  const float bf = static_cast<float>(k.baseline_m * intrinsics_.fx);
  const float step = static_cast<float>(k.disparity_step_px);
  const float jump = static_cast<float>(k.edge.jump_ratio);
  const float cos_grazing = static_cast<float>(std::sin(k.grazing.limit_deg * M_PI / 180.0));
  const float min_return = static_cast<float>(k.dark_material.min_return);
  const bool need_angle = k.grazing.enabled || k.axial_noise || k.lateral_noise;
  const NormalGeometry geo{static_cast<float>(intrinsics_.fx), static_cast<float>(intrinsics_.fy),
                           static_cast<float>(intrinsics_.cx), static_cast<float>(intrinsics_.cy)};
  cv::Mat local_min, local_max;
  if (k.edge.enabled) LocalMinMax(ideal, k.edge.radius_px, &local_min, &local_max);
  const float* q16 = NormalQuantileTable();
  const float* q8 = CoarseNormalTable();
  // The projector shadow: a point at depth z seen in column u is lit through projector column
  // u' = u − b f / z of the same row (pure x offset, same intrinsics), at the same planar depth.
  // Something nearer there by more than this share of z hides it from the projector.
  constexpr float kShadowTolerance = 0.02f;

  ParallelRows(h, [&](int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      BitSource bits(RowSeed(frame_seed, r, 0xD1));
      const float* z_in = ideal.ptr<float>(r);
      const float* proj = in.projector_depth_m ? in.projector_depth_m->ptr<float>(r) : nullptr;
      const float* refl = in.ir_reflectance ? in.ir_reflectance->ptr<float>(r) : nullptr;
      const float* lo = k.edge.enabled ? local_min.ptr<float>(r) : nullptr;
      const float* hi = k.edge.enabled ? local_max.ptr<float>(r) : nullptr;
      float* z_out = depth_m->ptr<float>(r);
      uint8_t* why = reason->ptr<uint8_t>(r);
      for (int c = 0; c < w; ++c) {
        const float z0 = z_in[c];
        InvalidReason bad = InvalidReason::kValid;
        if (z0 <= 0.0f || z0 > zmax) {
          bad = InvalidReason::kTooFar;  // nothing hit reads as out of range
        } else if (z0 < zmin) {
          bad = InvalidReason::kTooNear;
        } else if (k.projector_shadow) {
          const float u = c - bf / z0;
          const int c0 = static_cast<int>(std::floor(u));
          if (c0 >= 0 && c0 + 1 < w) {
            const float limit = z0 * (1.0f - kShadowTolerance);
            const float p0 = proj[c0], p1 = proj[c0 + 1];
            if (p0 > 0 && p1 > 0 && p0 < limit && p1 < limit) bad = InvalidReason::kShadow;
          }
        }
        if (bad == InvalidReason::kValid && k.edge.enabled &&
            (lo[c] <= 0.0f || z0 - lo[c] > jump * z0 || hi[c] - z0 > jump * z0))
          bad = InvalidReason::kEdge;
        float cos_t = 1.0f;
        if (bad == InvalidReason::kValid && need_angle) {
          cos_t = geo.CosIncidence(ideal, r, c);
          if (k.grazing.enabled && cos_t < cos_grazing) bad = InvalidReason::kGrazing;
        }
        if (bad == InvalidReason::kValid && k.dark_material.enabled && refl &&
            DarkDrop(refl[c], z0, min_return, bits))
          bad = InvalidReason::kDarkMaterial;
        if (bad == InvalidReason::kValid && Dropout(k.dropout, bits)) bad = InvalidReason::kDropout;
        if (bad != InvalidReason::kValid) {
          z_out[c] = 0.0f;
          why[c] = static_cast<uint8_t>(bad);
          continue;
        }
        const float theta = (k.axial_noise || k.lateral_noise) ? FastAcos(cos_t) : 0.0f;
        float z = z0;
        if (k.lateral_noise) {
          // Nguyen 2012, Eq. 6: the depth comes from a pixel displaced by N(0, σ_L) in u and v.
          const float sl = 0.8f + 0.035f * theta / (kHalfPi - theta);
          const int du = static_cast<int>(std::lrint(sl * q8[bits.Take8()]));
          const int dv = static_cast<int>(std::lrint(sl * q8[bits.Take8()]));
          if (du != 0 || dv != 0) {
            const int cc = std::clamp(c + du, 0, w - 1), rr = std::clamp(r + dv, 0, h - 1);
            z = ideal.ptr<float>(rr)[cc];
            if (z <= 0.0f || z > zmax || z < zmin) {  // read across the silhouette's edge
              z_out[c] = 0.0f;
              why[c] = static_cast<uint8_t>(InvalidReason::kEdge);
              continue;
            }
          }
        }
        if (k.axial_noise) {
          const float dz = z - 0.4f;
          float s = 0.0012f + 0.0019f * dz * dz;
          if (theta > kHalfPi / 1.5f) {  // θ > 60°
            const float g = kHalfPi - std::min(theta, kHalfPi - 1e-3f);
            s += 0.0001f / std::sqrt(z) * theta * theta / (g * g);
          }
          if (k.quantisation && k.noise_includes_quantisation) {
            const float q = step * z * z / bf;
            s = std::sqrt(std::max(0.0f, s * s - q * q * (1.0f / 12.0f)));
          }
          z += s * q16[bits.Take16()];
        }
        if (k.quantisation) z = bf / (std::nearbyint(bf / z / step) * step);
        z_out[c] = z;
        why[c] = 0;
      }
    }
  });
}

void DepthSensor::ApplyKinectV2(const SensorInputs& in, uint64_t frame_seed, cv::Mat* depth_m,
                                cv::Mat* reason) const {
  const cv::Mat& ideal = *in.ideal_depth_m;
  const KinectV2Config& k = config_.kinect_v2;
  const int w = ideal.cols, h = ideal.rows;
  const float zmin = k.range.enabled ? static_cast<float>(k.range.min_m) : 0.0f;
  const float zmax = k.range.enabled ? static_cast<float>(k.range.max_m) : 1e30f;
  const float jump = static_cast<float>(k.edge.jump_ratio);
  const float cos_grazing = static_cast<float>(std::sin(k.grazing.limit_deg * M_PI / 180.0));
  const float min_return = static_cast<float>(k.dark_material.min_return);
  const float out_step = static_cast<float>(k.output_step_m);
  const float filtered = static_cast<float>(k.filtered_share);
  const NormalGeometry geo{static_cast<float>(intrinsics_.fx), static_cast<float>(intrinsics_.fy),
                           static_cast<float>(intrinsics_.cx), static_cast<float>(intrinsics_.cy)};
  cv::Mat local_min, local_max;
  if (k.edge.enabled) LocalMinMax(ideal, k.edge.radius_px, &local_min, &local_max);
  const float* q16 = NormalQuantileTable();

  ParallelRows(h, [&](int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      BitSource bits(RowSeed(frame_seed, r, 0xD2));
      const float* z_in = ideal.ptr<float>(r);
      const float* refl = in.ir_reflectance ? in.ir_reflectance->ptr<float>(r) : nullptr;
      const float* lo = k.edge.enabled ? local_min.ptr<float>(r) : nullptr;
      const float* hi = k.edge.enabled ? local_max.ptr<float>(r) : nullptr;
      float* z_out = depth_m->ptr<float>(r);
      uint8_t* why = reason->ptr<uint8_t>(r);
      for (int c = 0; c < w; ++c) {
        float z = z_in[c];
        InvalidReason bad = InvalidReason::kValid;
        if (z <= 0.0f || z > zmax) bad = InvalidReason::kTooFar;
        else if (z < zmin) bad = InvalidReason::kTooNear;
        bool at_edge = false;
        float other = 0.0f;  // the surface across the edge
        if (bad == InvalidReason::kValid && k.edge.enabled) {
          const bool near_edge = lo[c] <= 0.0f || z - lo[c] > jump * z;
          const bool far_edge = hi[c] - z > jump * z;
          at_edge = near_edge || far_edge;
          other = far_edge ? hi[c] : lo[c];
        }
        if (at_edge) {
          // A flying pixel, unless the driver's filter removed it or nothing lies across the edge.
          if (!k.flying_pixels || other <= 0.0f ||
              (bits.Take16() + 0.5f) * (1.0f / 65536.0f) < filtered) {
            bad = InvalidReason::kEdge;
          } else {
            const float a = (bits.Take16() + 0.5f) * (1.0f / 65536.0f);
            z += a * (other - z);
          }
        }
        float cos_t = 1.0f;
        if (bad == InvalidReason::kValid && !at_edge && (k.grazing.enabled || k.axial_noise)) {
          cos_t = geo.CosIncidence(ideal, r, c);
          if (k.grazing.enabled && cos_t < cos_grazing) bad = InvalidReason::kGrazing;
        }
        if (bad == InvalidReason::kValid && k.dark_material.enabled && refl &&
            DarkDrop(refl[c], z, min_return, bits))
          bad = InvalidReason::kDarkMaterial;
        if (bad == InvalidReason::kValid && Dropout(k.dropout, bits)) bad = InvalidReason::kDropout;
        if (bad != InvalidReason::kValid) {
          z_out[c] = 0.0f;
          why[c] = static_cast<uint8_t>(bad);
          continue;
        }
        if (k.axial_noise) {
          const float t = std::min(FastAcos(cos_t), kHalfPi - 1e-3f);
          const float g = kHalfPi - t;
          const float mm = 1.5f - 0.5f * z + 0.3f * z * z + 0.1f * z * std::sqrt(z) * t * t / (g * g);
          z += 1e-3f * mm * q16[bits.Take16()];
        }
        if (out_step > 0) z = out_step * std::nearbyint(z / out_step);
        z_out[c] = z;
        why[c] = 0;
      }
    }
  });
}

void DepthSensor::ApplyColor(cv::Mat* bgr, int frame_index, const cv::Mat* motion_px) const {
  const ColorNoiseConfig& cfg = config_.color;
  if (!cfg.enabled && !(cfg.motion_blur && motion_px)) return;
  CB_CHECK(bgr->type() == CV_8UC3, "DepthSensor::ApplyColor: colour must be CV_8UC3");
  const int w = bgr->cols, h = bgr->rows;
  if (cfg.motion_blur && motion_px) {
    CB_CHECK(motion_px->type() == CV_32FC2 && motion_px->size() == bgr->size(),
             "DepthSensor::ApplyColor: motion must be CV_32FC2 of the image's size");
    // A box filter along each pixel's image motion during the exposure: the pixel integrates
    // what passed over it. Taps spread evenly over [−½, ½] of the motion.
    const cv::Mat src = bgr->clone();
    const int taps = cfg.blur_taps;
    ParallelRows(h, [&](int row_begin, int row_end) {
      for (int r = row_begin; r < row_end; ++r) {
        const cv::Vec2f* m = motion_px->ptr<cv::Vec2f>(r);
        cv::Vec3b* out = bgr->ptr<cv::Vec3b>(r);
        for (int c = 0; c < w; ++c) {
          if (m[c][0] == 0.0f && m[c][1] == 0.0f) continue;
          int sum[3] = {0, 0, 0};
          for (int t = 0; t < taps; ++t) {
            const float f = static_cast<float>(t) / (taps - 1) - 0.5f;
            const int cc = std::clamp(static_cast<int>(std::lrint(c + f * m[c][0])), 0, w - 1);
            const int rr = std::clamp(static_cast<int>(std::lrint(r + f * m[c][1])), 0, h - 1);
            const cv::Vec3b& p = src.ptr<cv::Vec3b>(rr)[cc];
            sum[0] += p[0], sum[1] += p[1], sum[2] += p[2];
          }
          for (int ch = 0; ch < 3; ++ch) out[c][ch] = static_cast<uint8_t>((sum[ch] + taps / 2) / taps);
        }
      }
    });
  }
  if (!cfg.enabled) return;
  const uint64_t frame_seed = Mix64(config_.seed ^ Mix64(static_cast<uint64_t>(frame_index) + 1));
  const uint8_t* table = color_table_.data();
  ParallelRows(h, [&](int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      Rng rng(RowSeed(frame_seed, r, 0xC0));
      uint8_t* p = bgr->ptr<uint8_t>(r);
      // BGR in memory: channel 0 is blue (RGB index 2).
      const uint8_t* t_b = table + 2 * 65536;
      const uint8_t* t_g = table + 1 * 65536;
      const uint8_t* t_r = table;
      int c = 0;
      for (; c + 1 < w; c += 2) {  // 6 values per 64 random bits
        uint64_t b = rng.Next();
        uint8_t* q = p + 3 * c;
        q[0] = t_b[q[0] * 256 + (b & 0xFF)], b >>= 8;
        q[1] = t_g[q[1] * 256 + (b & 0xFF)], b >>= 8;
        q[2] = t_r[q[2] * 256 + (b & 0xFF)], b >>= 8;
        q[3] = t_b[q[3] * 256 + (b & 0xFF)], b >>= 8;
        q[4] = t_g[q[4] * 256 + (b & 0xFF)], b >>= 8;
        q[5] = t_r[q[5] * 256 + (b & 0xFF)];
      }
      if (c < w) {
        uint64_t b = rng.Next();
        uint8_t* q = p + 3 * c;
        q[0] = t_b[q[0] * 256 + (b & 0xFF)], b >>= 8;
        q[1] = t_g[q[1] * 256 + (b & 0xFF)], b >>= 8;
        q[2] = t_r[q[2] * 256 + (b & 0xFF)];
      }
    }
  });
}

}  // namespace crowdbench::render
