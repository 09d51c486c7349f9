#include "render/depth_sensor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/parallel.h"
#include "common/rng.h"
#include "sim/world.h"

namespace crowdbench::render {
namespace {

constexpr float kHalfPi = 1.57079632679f;
constexpr float kPi = 3.14159265359f;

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

// Standard normal quantiles at (i + 0.5) / N, for table-driven Gaussian draws: N = 256 for the
// integer pixel offsets of the lateral noise and 8-bit colour noise (1 KiB), 4096 for the v1
// axial draws (16 KiB; tails to ±3.5σ), both staying in L1; 65536 for v2.
template <int N>
const float* QuantileTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(N);
    for (int i = 0; i < N; ++i) t[i] = static_cast<float>(NormalQuantile((i + 0.5) / N));
    return t;
  }();
  return table.data();
}
const float* CoarseNormalTable() { return QuantileTable<256>(); }
const float* NormalTable12() { return QuantileTable<4096>(); }

uint64_t RowSeed(uint64_t frame_seed, int row, uint64_t concern) {
  return frame_seed ^ Mix64(static_cast<uint64_t>(row) * 0x9E3779B97F4A7C15ull + concern);
}

// Round to nearest for x ≥ 0 without libm (std::lrint / nearbyint are calls without SSE4.1).
inline int RoundToInt(float x) { return static_cast<int>(x + 0.5f); }
// Round a small offset (|x| < 64) to nearest without a branch: random signs would mispredict.
inline int RoundOffset(float x) { return static_cast<int>(x + 64.5f) - 64; }

inline float Unit16(uint64_t bits) { return ((bits & 0xFFFF) + 0.5f) * (1.0f / 65536.0f); }

// Local minimum and maximum of the ideal depth over a (2r+1)² window, borders replicated: the
// depth-edge test.
void LocalMinMax(const cv::Mat& z, int radius, cv::Mat* zmin, cv::Mat* zmax) {
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {2 * radius + 1, 2 * radius + 1});
  cv::erode(z, *zmin, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
  cv::dilate(z, *zmax, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
}

// The incidence angle θ between surface normal and viewing ray, from the depth map. With
// P(u, v) = z (x̂, ŷ, 1), x̂ = (u − cx)/fx, ŷ = (v − cy)/fy and the depth gradient (gx, gy) per
// pixel, ∂P/∂u × ∂P/∂v ∝ n = (−fx gx, −fy gy, z + x̂ fx gx + ŷ fy gy) and n · (x̂, ŷ, 1) = z, so
// cos²θ = z² / (|n|² (1 + x̂² + ŷ²)): one division, no root. The gradient is taken one-sided
// towards the smoother neighbour, so a pixel beside a silhouette sees its own surface.
}  // namespace

struct Incidence {
  static constexpr int kTable = 4096;
  std::vector<float> x_hat;         // per column
  std::vector<float> theta;         // θ at cos²θ = (i + ½) / kTable
  std::vector<float> lateral_px;    // Nguyen's σ_L(θ) = 0.8 + 0.035 θ / (π/2 − θ), same index
  float fx = 0, fy = 0, cy = 0;

  explicit Incidence(const Intrinsics& k)
      : fx(static_cast<float>(k.fx)), fy(static_cast<float>(k.fy)), cy(static_cast<float>(k.cy)) {
    for (int c = 0; c < k.width; ++c) x_hat.push_back(static_cast<float>((c - k.cx) / k.fx));
    for (int i = 0; i < kTable; ++i) {
      theta.push_back(std::min(static_cast<float>(std::acos(std::sqrt((i + 0.5) / kTable))),
                               kHalfPi - 1e-3f));
      lateral_px.push_back(0.8f + 0.035f * theta.back() / (kHalfPi - theta.back()));
    }
  }
  static int Index(float cos2) { return std::min(kTable - 1, static_cast<int>(cos2 * kTable)); }
  float Theta(float cos2) const { return theta[Index(cos2)]; }
  /// cos²θ for a whole row into out[0, w). `up` and `down` are the rows above and below (a row
  /// of zeros at the image border: "nothing there"). Branch-free, so that the loop vectorises.
  void Cos2Row(const float* __restrict up, const float* __restrict row,
               const float* __restrict down, int w, float yh, float* __restrict out) const {
    const float* __restrict xh = x_hat.data();
    const float ry = 1.0f + yh * yh, fxl = fx, fyl = fy;
    auto one = [&](int c, float l, float rt) {
      const float z0 = row[c], u = up[c], d = down[c];
      const float dl = l > 0 ? z0 - l : 1e9f, dr = rt > 0 ? rt - z0 : 1e9f;
      const float du = u > 0 ? z0 - u : 1e9f, dd = d > 0 ? d - z0 : 1e9f;
      float gx = std::abs(dl) < std::abs(dr) ? dl : dr;
      float gy = std::abs(du) < std::abs(dd) ? du : dd;
      gx = gx > 1e8f ? 0.0f : gx;
      gy = gy > 1e8f ? 0.0f : gy;
      const float a = fxl * gx, b = fyl * gy, t = z0 + xh[c] * a + yh * b;
      const float den = (a * a + b * b + t * t) * (ry + xh[c] * xh[c]);
      return std::min(1.0f, z0 * z0 / std::max(den, 1e-30f));  // z0 = 0: invalid anyway
    };
    out[0] = one(0, 0.0f, w > 1 ? row[1] : 0.0f);
    for (int c = 1; c + 1 < w; ++c) out[c] = one(c, row[c - 1], row[c + 1]);
    if (w > 1) out[w - 1] = one(w - 1, row[w - 2], 0.0f);
  }
};

namespace {

// The share of pixels lost when the return averages `grains` exponential speckle grains and
// x = N · min_return / return (DarkMaterialConfig): P(N, x), the regularised lower incomplete
// gamma function, for whole N the Poisson tail 1 − e^(−x) Σ_{k<N} x^k / k!.
double SpeckleLoss(int grains, double x) {
  if (!(x < 700.0)) return 1.0;  // nothing comes back (a zero reflectance included)
  double term = 1.0, sum = 1.0;
  for (int k = 1; k < grains; ++k) term *= x / k, sum += term;
  return std::clamp(1.0 - std::exp(-x) * sum, 0.0, 1.0);
}

// The return (in units of min_return) above which the loss is below a 16-bit draw's resolution.
double NegligibleDarkLossReturn(int grains) {
  double lo = 1e-6, hi = 1.0;  // x where the loss falls below 2^-17, by bisection on log x
  for (int i = 0; i < 60; ++i) {
    const double mid = std::sqrt(lo * hi);
    (SpeckleLoss(grains, mid) < 0x1.0p-17 ? lo : hi) = mid;
  }
  return grains / lo;
}

// Whether a pixel whose return is `ret` (reflectance × illumination / z²) is lost as too dark;
// `negligible_ret` from NegligibleDarkLossReturn × min_return. `draw` gives a uniform in (0, 1),
// called only where the loss is neither negligible nor certain.
template <typename Draw>
inline bool DarkDrop(float ret, float min_return, float negligible_ret, int grains, Draw draw) {
  if (ret >= negligible_ret) return false;
  const float loss = static_cast<float>(SpeckleLoss(grains, grains * min_return / std::max(ret, 1e-30f)));
  return loss >= 1.0f || draw() < loss;
}

// Independent losses of small per-pixel probabilities p_i along a row at one draw per loss: each
// pixel uses up −ln(1 − p_i) of an exponential budget, and the one that exhausts it is lost and a
// fresh budget drawn. The exponential is memoryless, so P(lost) = 1 − e^(ln(1 − p_i)) = p_i
// exactly, independently of the other pixels.
class HoleCountdown {
 public:
  explicit HoleCountdown(uint64_t seed) : rng_(seed) { Refill(); }
  bool Lose(float hazard) {
    left_ -= hazard;
    if (left_ > 0.0f) return false;
    Refill();
    return true;
  }
  /// −ln(1 − p), the hazard of a loss of probability p.
  static float Hazard(double p) { return p >= 1.0 ? 1e30f : static_cast<float>(-std::log1p(-p)); }

 private:
  void Refill() { left_ = static_cast<float>(-std::log(1.0 - rng_.Uniform())); }
  Rng rng_;
  float left_ = 0.0f;
};

// The hazard of a hole in hair at 1/z = inv_z: hair_probability × (1 m / z)², at most 1
// (DropoutConfig).
inline float HairHazard(float hair_probability, float inv_z) {
  const float p = hair_probability * inv_z * inv_z;
  return p >= 1.0f ? 1e30f : -std::log1p(-p);
}

// The per-pixel thresholds both Kinect models share, as the loops use them.
struct EffectLimits {
  float zmin, zmax;    ///< 0 and "infinite" when the range is off
  float jump_ratio;    ///< depth edge
  float sin2_grazing;  ///< cos²θ below this is within the grazing limit of edge-on
  float min_return;    ///< dark material
  float negligible_return;  ///< above it no dark loss
};
EffectLimits Limits(const RangeLimits& r, const EdgeConfig& e, const GrazingConfig& g,
                    const DarkMaterialConfig& d) {
  const double s = std::sin(g.limit_deg * M_PI / 180.0);
  return {r.enabled ? static_cast<float>(r.min_m) : 0.0f,
          r.enabled ? static_cast<float>(r.max_m) : 1e30f, static_cast<float>(e.jump_ratio),
          static_cast<float>(s * s), static_cast<float>(d.min_return),
          static_cast<float>(d.min_return * NegligibleDarkLossReturn(d.speckle_grains))};
}

}  // namespace

ImageFormat DepthImageFormat(DepthModel model) {
  if (model == DepthModel::kKinectV2) {
    constexpr double kFocal_px = 365.5;
    return {512, 424, 2.0 * std::atan(212.0 / kFocal_px) * 180.0 / M_PI};
  }
  const sim::CameraMount kinect_v1;  // the mount's defaults are the Kinect v1's image
  return {kinect_v1.width_px, kinect_v1.height_px, kinect_v1.fovy_deg};
}

ImageFormat CameraImageFormat(const DepthSensorConfig& config) {
  if (!config.Registration()) return DepthImageFormat(config.model);
  auto format = [](int w, int h, double f_px) {
    return ImageFormat{w, h, 2.0 * std::atan(0.5 * h / f_px) * 180.0 / M_PI};
  };
  return config.model == DepthModel::kKinectV2 ? format(960, 540, 540.7) : format(640, 480, 525.0);
}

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
    case InvalidReason::kRegistration: return "registration";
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
    case InvalidReason::kRegistration: return {140, 60, 120};  // purple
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
  c.kinect_v1.shadow_matched_min = c.kinect_v1.shadow_matched_max = 0.0;  // geometric when on
  c.kinect_v2.axial_noise = c.kinect_v2.flying_pixels = false;
  c.kinect_v2.output_step_m = 0.0;
  c.kinect_v1.correlated_share = c.kinect_v2.correlated_share = 0.0;  // white when turned on
  c.kinect_v2.systematic_error_m = 0.0;
  c.kinect_v2.illumination_exponent = 0.0;
  c.color.enabled = c.color.motion_blur = false;
  return c;
}

const float* NormalQuantileTable() { return QuantileTable<65536>(); }

DepthSensor::~DepthSensor() = default;

DepthSensor::DepthSensor(const DepthSensorConfig& config, const Intrinsics& intrinsics)
    : config_(config), intrinsics_(intrinsics), incidence_(std::make_unique<Incidence>(intrinsics)) {
  config::ValidateOrThrow(config_);
  const KinectV1Config& k1 = config_.kinect_v1;
  if (config_.model == DepthModel::kKinectV1) {
    // Tables for the per-pixel loop, indexed by disparity in whole steps n (d = n · step): the
    // axial σ in disparity below 60° (reduced by the lattice's variance when so configured) and
    // the depth b f / (n · step).
    const double bf = k1.baseline_m * intrinsics_.fx, step = k1.disparity_step_px;
    const bool reduce = k1.quantisation && k1.noise_includes_quantisation;
    for (int n = 0; n < 8192; ++n) {
      const double d = n * step, z = n > 0 ? bf / d : 1e9;
      const double sz = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4), sd = sz * d * d / bf;
      sigma_d_by_step_.push_back(static_cast<float>(
          reduce ? std::sqrt(std::max(0.0, sd * sd - step * step / 12)) : sd));
      depth_of_steps_.push_back(n > 0 ? static_cast<float>(bf / d) : std::numeric_limits<float>::infinity());
    }
  }
  // The smooth part of the axial noise (fresh each frame) and v2's fixed systematic error
  // (drawn once from the sensor's seed: the same device gives the same error in every frame).
  const KinectV2Config& k2 = config_.kinect_v2;
  const bool v1 = config_.model == DepthModel::kKinectV1, v2 = config_.model == DepthModel::kKinectV2;
  const double share = v1 ? k1.correlated_share : v2 ? k2.correlated_share : 0.0;
  if (share > 0.0 && (v1 ? k1.axial_noise : k2.axial_noise))
    frame_noise_ = std::make_unique<SmoothNoise>(intrinsics_.width, intrinsics_.height,
                                                 v1 ? k1.correlation_cell_px : k2.correlation_cell_px);
  if (v2 && k2.systematic_error_m > 0.0) {
    SmoothNoise(intrinsics_.width, intrinsics_.height, k2.systematic_cell_px)
        .Draw(Mix64(config_.seed ^ 0x5E5Eull), &device_error_m_);
    device_error_m_ *= k2.systematic_error_m;
  }
  if (v2 && k2.illumination_exponent > 0.0) {
    // cos α = 1 / √(1 + x̂² + ŷ²) for the ray through pixel (u, v).
    illumination_.create(intrinsics_.height, intrinsics_.width, CV_32F);
    for (int r = 0; r < intrinsics_.height; ++r)
      for (int c = 0; c < intrinsics_.width; ++c) {
        const double x = (c - intrinsics_.cx) / intrinsics_.fx, y = (r - intrinsics_.cy) / intrinsics_.fy;
        illumination_.at<float>(r, c) =
            static_cast<float>(std::pow(1.0 + x * x + y * y, -0.5 * k2.illumination_exponent));
      }
  }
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
  if (in.ir_hair)
    CB_CHECK(in.ir_hair->type() == CV_8U && in.ir_hair->size() == ideal.size(),
             "DepthSensor::Apply: ir_hair must be CV_8U of the depth's size");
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

namespace {

// What the Kinect v1 model reads besides the pixel's own row, for one frame.
struct KinectV1Frame {
  const KinectV1Config& k;
  const Incidence& geo;
  const cv::Mat& ideal;      // planar depth (m)
  const cv::Mat& disparity;  // b f / z (px), 0 where nothing was hit
  const cv::Mat* projector;  // depth seen from the IR projector (null: no shadow)
  const cv::Mat* reflectance;  // IR reflectance (null: no dark material)
  const cv::Mat* hair;         // nonzero on hair (null: none)
  const cv::Mat* local_min;  // ideal depth's minimum and maximum around each pixel (null: no edges)
  const cv::Mat* local_max;
  cv::Mat* depth_m;
  cv::Mat* reason;
  int w, h;
  float zmin, zmax, jump, sin2_limit, min_return, negligible_return;
  float bf, inv_bf, step, inv_step;
  bool reduce;      // the Gaussian is reduced by the lattice's variance
  bool need_angle;  // the incidence angle is used
  const float* sigma_d;  // axial σ in disparity below 60° by disparity step (px)
  int sigma_d_size;
  const float* depth_of_steps;  // b f / (n · step) (m)
  int depth_of_steps_size;
  const float* q12;  // 4096 normal quantiles (axial draws)
  const float* q8;   // 256 normal quantiles (lateral offsets)
  const cv::Mat* field;  // this frame's smooth noise (null: white axial noise only)
  float white, smooth;   // weights of the white draw and of the field: √(1 − share), √share
  int grains;            // speckle grains of the dark-material law
  float hole_hazard;       // isolated holes (0: none)
  float hair_probability;  // hair's at 1 m (falls as 1/z²)
};

// One image row of the Kinect v1 model: its inputs and outputs.
struct KinectV1Row {
  const float *z_in, *d_in, *proj, *refl, *lo, *hi, *cos2;
  const uint8_t* hair;
  float* z_out;
  uint8_t* why;
  float matched;  // this row's share of a shadow band, from its lit side, that measures valid
};

// d = b f / z for the whole image (0 where nothing was hit). The structured-light sensor
// measures disparity: noise and the lattice live there, and a loop that vectorises converts the
// image once, so no pixel divides.
void DisparityImage(const cv::Mat& ideal, float bf, cv::Mat* disparity) {
  const int w = ideal.cols;
  disparity->create(ideal.size(), CV_32F);
  ParallelRows(ideal.rows, [&](int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      const float* z = ideal.ptr<float>(r);
      float* d = disparity->ptr<float>(r);
      for (int c = 0; c < w; ++c) d[c] = z[c] > 0.0f ? bf / z[c] : 0.0f;
    }
  });
}

// Why pixel c of a row is invalid before any noise — the first reason that applies, in the order
// of InvalidReason — or kValid. `chance` gives the draws taken only where a probability is in
// play (clean side, shadow, dark material); `holes` the isolated holes.
// An edge pixel on the side of a silhouette away from the projector shadow (the nearer surface to
// its left, or the farther one to its right, and neither the other way round) is kept with
// probability 1 − clean_side_edge_share: the correlation window still matches there.
inline bool KeptOnTheCleanSide(const KinectV1Frame& f, const KinectV1Row& row, int c, float z0,
                               Rng& chance) {
  const float share = static_cast<float>(f.k.clean_side_edge_share);
  if (share >= 1.0f) return false;
  const float zl = c > 0 ? row.z_in[c - 1] : 0.0f, zr = c + 1 < f.w ? row.z_in[c + 1] : 0.0f;
  auto nearer = [&](float z) { return z > 0.0f && z0 - z > f.jump * z0; };
  auto farther = [&](float z) { return !(z > 0.0f) || z - z0 > f.jump * z0; };
  const bool clean = nearer(zl) || farther(zr), shadow_side = nearer(zr) || farther(zl);
  return clean && !shadow_side && Unit16(chance.Next()) >= share;
}

// A row's share of a shadow band that measures valid (shadow_matched_share's range).
float MatchedShare(const KinectV1Config& k, uint64_t frame_seed, int r) {
  const double lo = k.shadow_matched_min, hi = k.shadow_matched_max;
  if (hi <= 0.0) return 0.0f;
  Rng rng(RowSeed(frame_seed, r, 0xD4));
  return static_cast<float>(lo + (hi - lo) * rng.Uniform());
}

// Whether shadowed pixel c (its projector column c0) lies in the matched part of its band: its
// distance to the band's lit side (occluded projector columns from c0 leftwards) within `matched`
// of the band's width (that plus the background pixels from c to the occluder on the right).
inline bool InMatchedPart(const KinectV1Frame& f, const KinectV1Row& row, int c, int c0, float limit) {
  if (row.matched <= 0.0f) return false;
  int to_lit = 0;
  while (c0 - to_lit >= 0 && row.proj[c0 - to_lit] > 0 && row.proj[c0 - to_lit] < limit) ++to_lit;
  int to_occluder = 1;
  while (c + to_occluder < f.w && row.z_in[c + to_occluder] >= limit) ++to_occluder;
  return to_lit <= row.matched * (to_lit + to_occluder);
}

inline InvalidReason KinectV1Invalid(const KinectV1Frame& f, const KinectV1Row& row, int c,
                                     Rng& chance, HoleCountdown& holes) {
  // The projector shadow: a point at depth z seen in column u is lit through projector column
  // u' = u − b f / z of the same row (pure x offset, same intrinsics), at the same planar depth.
  // Something nearer there by more than this share of z hides it from the projector.
  constexpr float kShadowTolerance = 0.02f;
  const float z0 = row.z_in[c], d0 = row.d_in[c];
  InvalidReason bad = InvalidReason::kValid;
  if (!(z0 > 0.0f) || z0 > f.zmax) {
    bad = InvalidReason::kTooFar;  // nothing hit reads as out of range
  } else if (z0 < f.zmin) {
    bad = InvalidReason::kTooNear;
  } else if (row.proj) {
    const float u = c - d0;
    const int c0 = static_cast<int>(u);
    if (u >= 0 && c0 + 1 < f.w) {
      const float limit = z0 * (1.0f - kShadowTolerance);
      const float p0 = row.proj[c0], p1 = row.proj[c0 + 1];
      if (p0 > 0 && p1 > 0 && p0 < limit && p1 < limit && !InMatchedPart(f, row, c, c0, limit))
        bad = InvalidReason::kShadow;
    }
  }
  if (bad == InvalidReason::kValid && row.lo &&
      (row.lo[c] <= 0.0f || z0 - row.lo[c] > f.jump * z0 || row.hi[c] - z0 > f.jump * z0) &&
      !KeptOnTheCleanSide(f, row, c, z0, chance))
    bad = InvalidReason::kEdge;
  if (bad == InvalidReason::kValid && f.k.grazing.enabled && row.cos2[c] < f.sin2_limit)
    bad = InvalidReason::kGrazing;
  if (bad == InvalidReason::kValid && row.refl) {
    const float inv_z = d0 * f.inv_bf;
    if (DarkDrop(row.refl[c] * inv_z * inv_z, f.min_return, f.negligible_return, f.grains,
                 [&] { return Unit16(chance.Next()); }))
      bad = InvalidReason::kDarkMaterial;
  }
  if (bad == InvalidReason::kValid &&
      holes.Lose(row.hair && row.hair[c] ? HairHazard(f.hair_probability, d0 * f.inv_bf) : f.hole_hazard))
    bad = InvalidReason::kDropout;
  return bad;
}

// Nguyen 2012, Eq. 7 (and its θ > 60° term), carried to disparity to first order:
// σ_d = σ_z d² / (b f). Below 60° from a table by disparity step. With the lattice, the Gaussian
// is reduced by its variance step²/12 so that the output spreads by σ_z.
inline float KinectV1DisparitySigma_px(const KinectV1Frame& f, float z, float d, float cos2,
                                       int angle) {
  const int i = RoundToInt(d * f.inv_step);
  if (cos2 >= 0.25f && i < f.sigma_d_size) return f.sigma_d[i];
  const float dz = z - 0.4f, theta = f.geo.theta[angle], g = kHalfPi - theta;
  float sz = 0.0012f + 0.0019f * dz * dz;
  if (cos2 < 0.25f) sz += 0.0001f * theta * theta / (std::sqrt(z) * g * g);
  float s = sz * d * d * f.inv_bf;
  if (f.reduce) s = std::sqrt(std::max(0.0f, s * s - f.step * f.step * (1.0f / 12.0f)));
  return s;
}

// The depth a valid pixel (r, c) measures, into *z_m: its depth read at a Gaussian pixel offset
// (lateral noise), axial noise in disparity, disparity on the lattice. `bits`: the pixel's 32
// noise bits. kValid, or the reason the noise makes it invalid.
inline InvalidReason KinectV1Measure(const KinectV1Frame& f, int r, int c, float z0, float d0,
                                     float cos2, uint32_t bits, float* z_m) {
  const KinectV1Config& k = f.k;
  const int angle = Incidence::Index(cos2);
  float z = z0, d = d0;
  if (k.lateral_noise) {
    // Nguyen 2012, Eq. 6: the depth comes from a pixel displaced by N(0, σ_L) in u and v.
    const float sl = f.geo.lateral_px[angle];
    const int du = RoundOffset(sl * f.q8[(bits >> 12) & 0xFF]);
    const int dv = RoundOffset(sl * f.q8[(bits >> 20) & 0xFF]);
    const int cc = std::clamp(c + du, 0, f.w - 1), rr = std::clamp(r + dv, 0, f.h - 1);
    z = f.ideal.ptr<float>(rr)[cc];
    d = f.disparity.ptr<float>(rr)[cc];
    // Read across the silhouette's edge.
    if (!(z > 0.0f) || z > f.zmax || z < f.zmin) return InvalidReason::kEdge;
  }
  if (k.axial_noise) {
    float draw = f.q12[bits & 0xFFF];
    if (f.field) draw = f.white * draw + f.smooth * f.field->ptr<float>(r)[c];
    d += KinectV1DisparitySigma_px(f, z, d, cos2, angle) * draw;
  }
  if (k.quantisation) {
    // Disparity in whole steps: z = b f / (n · step).
    const int n = RoundToInt(std::max(d, 0.0f) * f.inv_step);
    z = n < f.depth_of_steps_size ? f.depth_of_steps[n] : f.bf / (static_cast<float>(n) * f.step);
  } else if (k.axial_noise) {
    z = f.bf / d;
  }
  // Noise pushed the disparity through zero.
  if (!(z > 0.0f) || z > 1e6f) return InvalidReason::kTooFar;
  *z_m = z;
  return InvalidReason::kValid;
}

// Row r of the Kinect v1 model. Two streams: one word per two pixels for the noise (12 bits
// axial, 2 × 8 bits lateral each), and draws taken only where a probability is in play.
// `cos2_row` is scratch, `zeros` a row of zeros ("nothing there" beyond the image border).
void KinectV1ApplyRow(const KinectV1Frame& f, uint64_t frame_seed, int r, float* cos2_row,
                      const float* zeros) {
  Rng rng(RowSeed(frame_seed, r, 0xD1));
  Rng chance(RowSeed(frame_seed, r, 0xD3));
  HoleCountdown holes(RowSeed(frame_seed, r, 0xD5));
  const KinectV1Row row{f.ideal.ptr<float>(r),
                        f.disparity.ptr<float>(r),
                        f.projector ? f.projector->ptr<float>(r) : nullptr,
                        f.reflectance ? f.reflectance->ptr<float>(r) : nullptr,
                        f.local_min ? f.local_min->ptr<float>(r) : nullptr,
                        f.local_max ? f.local_max->ptr<float>(r) : nullptr,
                        cos2_row,
                        f.hair ? f.hair->ptr<uint8_t>(r) : nullptr,
                        f.depth_m->ptr<float>(r),
                        f.reason->ptr<uint8_t>(r),
                        MatchedShare(f.k, frame_seed, r)};
  const float* up = r > 0 ? f.ideal.ptr<float>(r - 1) : zeros;
  const float* down = r + 1 < f.h ? f.ideal.ptr<float>(r + 1) : zeros;
  if (f.need_angle) f.geo.Cos2Row(up, row.z_in, down, f.w, (r - f.geo.cy) / f.geo.fy, cos2_row);
  uint64_t word = 0;
  for (int c = 0; c < f.w; ++c) {
    if ((c & 1) == 0) word = rng.Next();
    const uint32_t bits = static_cast<uint32_t>(c & 1 ? word >> 32 : word);
    InvalidReason bad = KinectV1Invalid(f, row, c, chance, holes);
    float z = 0.0f;
    if (bad == InvalidReason::kValid)
      bad = KinectV1Measure(f, r, c, row.z_in[c], row.d_in[c], row.cos2[c], bits, &z);
    row.z_out[c] = bad == InvalidReason::kValid ? z : 0.0f;
    row.why[c] = static_cast<uint8_t>(bad);
  }
}

}  // namespace

void DepthSensor::ApplyKinectV1(const SensorInputs& in, uint64_t frame_seed, cv::Mat* depth_m,
                                cv::Mat* reason) const {
  const cv::Mat& ideal = *in.ideal_depth_m;
  const KinectV1Config& k = config_.kinect_v1;
  const int w = ideal.cols, h = ideal.rows;
  const EffectLimits lim = Limits(k.range, k.edge, k.grazing, k.dark_material);
  const float bf = static_cast<float>(k.baseline_m * intrinsics_.fx);
  const float step = static_cast<float>(k.disparity_step_px);
  if (k.edge.enabled) LocalMinMax(ideal, k.edge.radius_px, &local_min_, &local_max_);
  // disparity_ is kept between frames: fresh pages cost more than the loop.
  DisparityImage(ideal, bf, &disparity_);
  if (frame_noise_) frame_noise_->Draw(Mix64(frame_seed ^ 0xF1E1Dull), &frame_field_);
  const float share = static_cast<float>(k.correlated_share);
  const KinectV1Frame f{k, *incidence_, ideal, disparity_, in.projector_depth_m,
                        k.dark_material.enabled ? in.ir_reflectance : nullptr,
                        k.dropout.enabled ? in.ir_hair : nullptr,
                        k.edge.enabled ? &local_min_ : nullptr,
                        k.edge.enabled ? &local_max_ : nullptr,
                        depth_m, reason, w, h,
                        lim.zmin, lim.zmax, lim.jump_ratio, lim.sin2_grazing, lim.min_return,
                        lim.negligible_return,
                        bf, 1.0f / bf, step, 1.0f / step,
                        k.quantisation && k.noise_includes_quantisation,
                        k.grazing.enabled || k.axial_noise || k.lateral_noise,
                        sigma_d_by_step_.data(), static_cast<int>(sigma_d_by_step_.size()),
                        depth_of_steps_.data(), static_cast<int>(depth_of_steps_.size()),
                        NormalTable12(), CoarseNormalTable(),
                        frame_noise_ ? &frame_field_ : nullptr,
                        std::sqrt(1.0f - share), std::sqrt(share),
                        k.dark_material.speckle_grains,
                        k.dropout.enabled ? HoleCountdown::Hazard(k.dropout.probability) : 0.0f,
                        static_cast<float>(k.dropout.hair_probability)};
  ParallelRows(h, [&](int row_begin, int row_end) {
    std::vector<float> cos2_row(w, 1.0f), zeros(w, 0.0f);
    for (int v = row_begin; v < row_end; ++v)  // the lower rows hold most of the valid pixels
      KinectV1ApplyRow(f, frame_seed, InterleavedRow(v, h), cos2_row.data(), zeros.data());
  });
}

void DepthSensor::ApplyKinectV2(const SensorInputs& in, uint64_t frame_seed, cv::Mat* depth_m,
                                cv::Mat* reason) const {
  const cv::Mat& ideal = *in.ideal_depth_m;
  const KinectV2Config& k = config_.kinect_v2;
  const int w = ideal.cols, h = ideal.rows;
  const EffectLimits lim = Limits(k.range, k.edge, k.grazing, k.dark_material);
  const float zmin = lim.zmin, zmax = lim.zmax, jump = lim.jump_ratio;
  const float sin2_limit = lim.sin2_grazing, min_return = lim.min_return;
  const float negligible_return = lim.negligible_return;
  const float hole_hazard = k.dropout.enabled ? HoleCountdown::Hazard(k.dropout.probability) : 0.0f;
  const float hair_probability = static_cast<float>(k.dropout.hair_probability);
  const int grains = k.dark_material.speckle_grains;
  const cv::Mat* hair_image = k.dropout.enabled ? in.ir_hair : nullptr;
  const cv::Mat* illumination = illumination_.empty() ? nullptr : &illumination_;
  const float out_step = static_cast<float>(k.output_step_m);
  const float inv_out_step = out_step > 0 ? 1.0f / out_step : 0.0f;
  const float filtered = static_cast<float>(k.filtered_share);
  const Incidence& geo = *incidence_;
  cv::Mat& local_min = local_min_;
  cv::Mat& local_max = local_max_;
  if (k.edge.enabled) LocalMinMax(ideal, k.edge.radius_px, &local_min, &local_max);
  const float* q16 = NormalQuantileTable();
  if (frame_noise_) frame_noise_->Draw(Mix64(frame_seed ^ 0xF1E1Dull), &frame_field_);
  const float share = static_cast<float>(k.correlated_share);
  const float white = std::sqrt(1.0f - share), smooth = std::sqrt(share);
  const cv::Mat* field = frame_noise_ ? &frame_field_ : nullptr;
  const cv::Mat* device = device_error_m_.empty() ? nullptr : &device_error_m_;

  const bool need_angle = k.grazing.enabled || k.axial_noise;
  ParallelRows(h, [&](int row_begin, int row_end) {
    std::vector<float> cos2_row(w, 1.0f), zeros(w, 0.0f);
    for (int v = row_begin; v < row_end; ++v) {
      const int r = InterleavedRow(v, h);  // the lower rows hold most of the valid pixels
      Rng rng(RowSeed(frame_seed, r, 0xD2));
      HoleCountdown holes(RowSeed(frame_seed, r, 0xD5));
      const float* z_in = ideal.ptr<float>(r);
      const float* up = r > 0 ? ideal.ptr<float>(r - 1) : zeros.data();
      const float* down = r + 1 < h ? ideal.ptr<float>(r + 1) : zeros.data();
      if (need_angle) geo.Cos2Row(up, z_in, down, w, (r - geo.cy) / geo.fy, cos2_row.data());
      const float* refl = in.ir_reflectance ? in.ir_reflectance->ptr<float>(r) : nullptr;
      const uint8_t* hair = hair_image ? hair_image->ptr<uint8_t>(r) : nullptr;
      const float* light = illumination ? illumination->ptr<float>(r) : nullptr;
      const float* lo = k.edge.enabled ? local_min.ptr<float>(r) : nullptr;
      const float* hi = k.edge.enabled ? local_max.ptr<float>(r) : nullptr;
      float* z_out = depth_m->ptr<float>(r);
      uint8_t* why = reason->ptr<uint8_t>(r);
      const float* smooth_row = field ? field->ptr<float>(r) : nullptr;
      const float* device_row = device ? device->ptr<float>(r) : nullptr;
      for (int c = 0; c < w; ++c) {
        float z = z_in[c];
        // Bits 0–15 axial, 16–31 the driver's filter, 32–47 the flying pixel's mix, 48–63 dark
        // material.
        const uint64_t bits = rng.Next();
        InvalidReason bad = InvalidReason::kValid;
        if (!(z > 0.0f) || z > zmax) bad = InvalidReason::kTooFar;
        else if (z < zmin) bad = InvalidReason::kTooNear;
        bool at_edge = false;
        if (bad == InvalidReason::kValid && lo) {
          const bool near_edge = lo[c] <= 0.0f || z - lo[c] > jump * z;
          const bool far_edge = hi[c] - z > jump * z;
          at_edge = near_edge || far_edge;
          const float other = far_edge ? hi[c] : lo[c];  // the surface across the edge
          // A ToF pixel on an edge integrates both surfaces: a flying pixel between them, unless
          // the driver's filter removed it or nothing lies across the edge.
          if (at_edge) {
            if (!k.flying_pixels || other <= 0.0f || Unit16(bits >> 16) < filtered)
              bad = InvalidReason::kEdge;
            else  // arcsine-distributed share: more pixels near either surface than between
              z += (0.5f - 0.5f * std::cos(kPi * Unit16(bits >> 32))) * (other - z);
          }
        }
        float cos2 = 1.0f;
        if (bad == InvalidReason::kValid && !at_edge && need_angle) {
          cos2 = cos2_row[c];
          if (k.grazing.enabled && cos2 < sin2_limit) bad = InvalidReason::kGrazing;
        }
        if (bad == InvalidReason::kValid && refl && k.dark_material.enabled &&
            DarkDrop(refl[c] * (light ? light[c] : 1.0f) / (z * z), min_return, negligible_return, grains,
                     [&] { return Unit16(bits >> 48); }))
          bad = InvalidReason::kDarkMaterial;
        if (bad == InvalidReason::kValid &&
            holes.Lose(hair && hair[c] ? HairHazard(hair_probability, 1.0f / z) : hole_hazard))
          bad = InvalidReason::kDropout;
        if (bad != InvalidReason::kValid) {
          z_out[c] = 0.0f;
          why[c] = static_cast<uint8_t>(bad);
          continue;
        }
        if (k.axial_noise) {
          // Fankhauser et al. 2015: σ_z = 1.5 − 0.5 z + 0.3 z² + 0.1 z^1.5 θ² / (π/2 − θ)² mm.
          const float t = geo.Theta(cos2), g = kHalfPi - t;
          const float mm = 1.5f - 0.5f * z + 0.3f * z * z + 0.1f * z * std::sqrt(z) * t * t / (g * g);
          float draw = q16[bits & 0xFFFF];
          if (smooth_row) draw = white * draw + smooth * smooth_row[c];
          z += 1e-3f * mm * draw;
        }
        if (device_row) z += device_row[c];
        if (out_step > 0) z = out_step * static_cast<float>(RoundToInt(z * inv_out_step));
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
