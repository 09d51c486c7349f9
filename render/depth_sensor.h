#pragma once
// RGB-D sensor models applied to the ideal renders: Kinect v1 (structured light) and Kinect v2
// (time of flight). Definitions, sources and figures: docs/sensor.md.
//
// Inputs per frame (SensorInputs): the ideal planar depth (CV_32F, metres, 0 = nothing hit); for
// the v1 projector shadow, the planar depth seen from the IR projector (+baseline along the
// camera's x axis, same orientation and intrinsics); the IR reflectance of what each pixel
// shows (CV_32F in [0, 1]); the colour image and, for motion blur, each pixel's image motion
// during the exposure. Outputs: measured depth (CV_32F, metres, 0 = invalid), the reason for
// each invalid pixel (CV_8U, InvalidReason) and the noisy colour image.
//
// Per pixel, the first reason that applies wins, in the order of InvalidReason. A valid pixel
// then gets, for v1: lateral noise (its depth read at a Gaussian pixel offset), axial noise after
// Nguyen, Izadi & Lovell 2012 with the angle term, and disparity quantisation at 1/8 px; for v2:
// axial noise after Fankhauser et al. 2015, flying pixels at depth edges and 1 mm output steps.
//
// Noise comes from streams derived from the sensor seed, the frame index, the image row and the
// concern (depth, colour): the output is the same bit for bit whatever the thread count.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/config.h"
#include "render/intrinsics.h"
#include "render/noise_field.h"

namespace crowdbench::render {

enum class InvalidReason : uint8_t {
  kValid = 0,
  kTooNear = 1,       ///< Nearer than the minimum range.
  kTooFar = 2,        ///< Beyond the maximum range, or nothing there.
  kShadow = 3,        ///< The IR projector cannot light the point (v1).
  kEdge = 4,          ///< At a depth discontinuity (v1: the correlation window straddles it;
                      ///< v2: removed by the driver's flying-pixel filter).
  kGrazing = 5,       ///< Surface seen within the grazing limit of edge-on.
  kDarkMaterial = 6,  ///< Too little IR comes back (hair, black cloth, with distance).
  kDropout = 7,       ///< An isolated hole (speckle dropout).
  kRegistration = 8,  ///< Registered into the colour camera: no depth pixel maps here (outside
                      ///< the IR camera's view, or hidden from it).
};
inline constexpr int kInvalidReasonCount = 9;
const char* InvalidReasonName(InvalidReason reason);
/// BGR colour of each reason in the exported reason images (valid: black).
cv::Vec3b InvalidReasonColor(InvalidReason reason);

enum class DepthModel { kIdeal, kKinectV1, kKinectV2 };
const char* DepthModelName(DepthModel model);
/// The models by their names in a scenario.
inline constexpr std::array<std::pair<std::string_view, DepthModel>, 3> kDepthModelNames{{
    {"kinect_v1", DepthModel::kKinectV1},
    {"kinect_v2", DepthModel::kKinectV2},
    {"ideal", DepthModel::kIdeal},
}};

/// The image a model's depth camera delivers: the Kinect v1 (and ideal) 640 × 480 at
/// fy ≈ 571 px; the Kinect v2's time-of-flight camera 512 × 424 at fx = fy ≈ 365.5 px
/// (≈ 70.6° × 60°).
struct ImageFormat {
  int width_px;
  int height_px;
  double fovy_deg;
};
ImageFormat DepthImageFormat(DepthModel model);
/// The image the scenario's camera gives by default: the depth camera's, or with registration
/// the colour camera's (Kinect v1 640 × 480 at f = 525 px; Kinect v2 960 × 540 at f = 540.7 px).
struct DepthSensorConfig;
ImageFormat CameraImageFormat(const DepthSensorConfig& config);

struct RangeLimits {
  bool enabled = true;
  double min_m = 0.5;
  double max_m = 6.0;

  void Serialize(config::Archive& a) {
    a.Visit({"enabled", "invalid outside the range"}, &enabled);
    a.Visit({"min_m", "nearest measurable depth"}, &min_m, config::Closed(0, 10));
    a.Visit({"max_m", "farthest measurable depth"}, &max_m, config::OpenClosed(0, 20));
    a.CheckLess("min_m", min_m, "max_m", max_m);
  }
};

/// Depth discontinuities: a pixel whose neighbours within radius_px differ from its own ideal
/// depth by more than jump_ratio × its depth (or show nothing) is an edge pixel.
struct EdgeConfig {
  bool enabled = true;
  int radius_px = 1;
  double jump_ratio = 0.05;

  void Serialize(config::Archive& a) {
    a.Visit({"enabled", "invalid at depth discontinuities"}, &enabled);
    a.Visit({"radius_px", "neighbourhood radius"}, &radius_px, config::IntRange{1, 5});
    a.Visit({"jump_ratio", "a neighbour differing by more than this share of the depth"},
            &jump_ratio, config::OpenClosed(0, 1));
  }
};

/// Surfaces seen within limit_deg of edge-on (ICL-NUIM drops within 8° of grazing).
struct GrazingConfig {
  bool enabled = true;
  double limit_deg = 8.0;

  void Serialize(config::Archive& a) {
    a.Visit({"enabled", "invalid on surfaces seen nearly edge-on"}, &enabled);
    a.Visit({"limit_deg", "within this angle of edge-on"}, &limit_deg, config::Open(0, 90));
  }
};

/// Too little IR comes back. The return is reflectance × illumination × (1 m / z)² (z in m;
/// illumination 1 on the optical axis, KinectV2Config::illumination_exponent off it). Laser
/// speckle makes the return a pixel's matching window sees random: the mean of `speckle_grains`
/// independent grains, each exponentially distributed (fully developed speckle; Goodman,
/// "Speckle Phenomena in Optics", 2007, ch. 3), a Gamma(N, return / N) variable. The pixel is
/// lost when that falls below min_return: with probability P(N, N · min_return / return), the
/// regularised lower incomplete gamma function — about half at min_return, 5 % at twice it, 0.6 %
/// at three times, rising smoothly as the return nears the threshold (docs/sensor.md).
struct DarkMaterialConfig {
  bool enabled = true;
  double min_return = 0.001;
  int speckle_grains = 8;

  void Serialize(config::Archive& a) {
    a.Visit({"enabled", "invalid where too little IR comes back"}, &enabled);
    a.Visit({"min_return", "reflectance / z^2 at which about half the pixels are lost"},
            &min_return, config::Closed(0, 1));
    a.Visit({"speckle_grains", "speckle grains a pixel's return averages (more: a sharper threshold)"},
            &speckle_grains, config::IntRange{1, 64});
  }
};

/// Isolated holes where the sensor fails to measure a pixel that returns enough light: each
/// otherwise valid pixel is lost with `probability`, a pixel showing hair at depth z with
/// hair_probability × (1 m / z)² (at most 1). Hair scatters the light inside it and blurs the
/// projected pattern by a few millimetres, which covers (1 m / z)² as many pixels at z as at 1 m:
/// real v1 frames lose 2.6 % of a head at close range against 0.6 % of the whole person, and
/// keep heads seen from behind whole at 2–3 m (docs/sensor.md). Independent per pixel.
struct DropoutConfig {
  bool enabled = false;
  double probability = 0.002;
  double hair_probability = 0.0;

  void Serialize(config::Archive& a) {
    a.Visit({"enabled", "isolated holes (speckle dropouts)"}, &enabled);
    a.Visit({"probability", "share of valid pixels lost"}, &probability, config::Closed(0, 1));
    a.Visit({"hair_probability", "share of valid hair pixels lost at 1 m (falls as 1/z^2)"},
            &hair_probability, config::Closed(0, 1));
  }
};

/// Depth registered into the colour camera, as a driver's registration mode gives it (the
/// Kinect v1's OpenNI `depth_registration`; the Kinect v2's libfreenect2 registration, as
/// iai_kinect2 publishes it at 960 × 540): the IR camera's depth mapped into the colour camera
/// (render/registration.h). The scenario's camera is then the colour camera (sensor.fovy_deg or
/// f_px, width_px, height_px; their defaults become the colour camera's: v1 640 × 480 at
/// f = 525 px, v2 960 × 540 at f = 540.7 px). The IR camera sits color_offset_m along −x from it
/// with its own image; a v1's projector sits baseline_m beyond the IR camera.
struct RegistrationConfig {
  bool enabled = false;
  double color_offset_m = 0.025;  ///< v1: the colour camera between the IR camera and projector
  double ir_fovy_deg = 45.6;      ///< v1: f ≈ 571 px at 480 rows
  int ir_width_px = 640, ir_height_px = 480;

  void Serialize(config::Archive& a) {
    a.Visit({"enabled", "depth mapped into the colour camera (the scenario's camera)"}, &enabled);
    a.Visit({"color_offset_m", "the colour camera's offset from the IR camera along x"},
            &color_offset_m, config::Closed(-0.5, 0.5));
    a.Visit({"ir_fovy_deg", "the IR camera's vertical field of view"}, &ir_fovy_deg,
            config::Open(1, 170));
    a.Visit({"ir_width_px", "the IR camera's image width"}, &ir_width_px, config::IntRange{16, 4096});
    a.Visit({"ir_height_px", "the IR camera's image height"}, &ir_height_px, config::IntRange{16, 4096});
  }
};

struct KinectV1Config {
  /// 0.5 m (render_kinect's near limit) to 10 m: a real v1 reports depth far beyond the 4–6 m
  /// usually quoted, noisier with distance (PCL's five_people: 10 % of the valid pixels beyond
  /// 6 m, the farthest at 9.8 m). max_m is the driver's clipping, for the user to set.
  RangeLimits range{true, 0.5, 10.0};
  double baseline_m = 0.075;          ///< Projector at +baseline along the camera's x axis.
  double disparity_step_px = 0.125;   ///< 1/8 px sub-pixel disparity.
  /// Nguyen 2012: σ_z = 0.0012 + 0.0019 (z − 0.4)² m, + 0.0001 θ² / (√z (π/2 − θ)²) for θ > 60°.
  bool axial_noise = true;
  /// Nguyen's σ_z was measured on quantised output: the Gaussian term is reduced by the
  /// quantisation's variance Δ²/12 so that the output's spread is σ_z (off: σ_z is added whole).
  bool noise_includes_quantisation = true;
  /// Nguyen 2012: σ_L = 0.8 + 0.035 θ / (π/2 − θ) px.
  bool lateral_noise = true;
  /// Spatially correlated axial noise: this share of the Gaussian term's variance is a smooth
  /// field (render/noise_field.h, cells of correlation_cell_px), fresh every frame, the rest white;
  /// every pixel's spread over time stays σ_z. 0.8 gives a real v1 frame's figures at 1 m (lag-1
  /// correlation 0.54 of the depth error, 1.22 mm left on a 15 × 15 px patch after a plane fit:
  /// docs/sensor.md); 0 is white noise.
  double correlated_share = 0.8;
  int correlation_cell_px = 32;
  bool quantisation = true;
  bool projector_shadow = true;
  /// The correlation window still finds the pattern in the outer part of a shadow band, next to
  /// its lit side: this share of the band's width, drawn per row and frame uniformly between the
  /// two, measures valid. 0.24–0.40 leaves bands of 0.60–0.76 of the geometry, ragged along the
  /// edge, as a real v1's raw frames show (docs/sensor.md); 0, 0: the geometric band.
  double shadow_matched_min = 0.24;
  double shadow_matched_max = 0.40;
  EdgeConfig edge{true, 1, 0.05};
  /// Of the edge pixels on the side of a silhouette away from the projector shadow (the right
  /// side: the projector sits at +x), the share lost; the shadow side loses all of them. 0.15:
  /// a row's two pixels there (one on each surface) both survive in (1 − 0.15)² = 72 % of rows
  /// (a little less with lateral noise), as a real v1 frame's edges do in 68–73 %
  /// (docs/sensor.md); 1: every edge pixel, both sides.
  double clean_side_edge_share = 0.15;
  RegistrationConfig registration;
  GrazingConfig grazing;
  DarkMaterialConfig dark_material;
  /// Isolated holes: 0.2 % of the pixels, 20 % of hair at 1 m, give a real v1 frame's holes
  /// inside a person and its head at close range (docs/sensor.md).
  DropoutConfig dropout{true, 0.002, 0.20};

  void Serialize(config::Archive& a) {
    config::VisitStruct(a, {"range", "range limits (0.5-10 m; max_m: the driver's clipping)"}, &range);
    a.Visit({"baseline_m", "projector offset along the camera's x axis"}, &baseline_m,
            config::OpenClosed(0, 1));
    a.Visit({"disparity_step_px", "sub-pixel disparity step"}, &disparity_step_px,
            config::OpenClosed(0, 4));
    a.Visit({"axial_noise", "Nguyen 2012 axial noise with its angle term"}, &axial_noise);
    a.Visit({"noise_includes_quantisation", "the Gaussian term less the lattice's variance"},
            &noise_includes_quantisation);
    a.Visit({"lateral_noise", "Nguyen 2012 lateral noise"}, &lateral_noise);
    a.Visit({"correlated_share", "share of the axial noise's variance that is spatially smooth"},
            &correlated_share, config::Closed(0, 1));
    a.Visit({"correlation_cell_px", "size of the smooth noise's cells"}, &correlation_cell_px,
            config::IntRange{2, 512});
    a.Visit({"quantisation", "disparity lattice"}, &quantisation);
    a.Visit({"projector_shadow", "invalid where the IR projector cannot light the point"},
            &projector_shadow);
    a.Visit({"shadow_matched_min", "least share of a shadow band, from its lit side, measured valid"},
            &shadow_matched_min, config::Closed(0, 1));
    a.Visit({"shadow_matched_max", "largest such share (drawn per row between the two)"},
            &shadow_matched_max, config::Closed(0, 1));
    a.Check(shadow_matched_min <= shadow_matched_max, "shadow_matched_max",
            "must not be below shadow_matched_min");
    config::VisitStruct(a, {"edge", "depth discontinuities"}, &edge);
    a.Visit({"clean_side_edge_share", "share of edge pixels lost on the side away from the shadow"},
            &clean_side_edge_share, config::Closed(0, 1));
    config::VisitStruct(a, {"registration", "depth registered into the colour camera"}, &registration);
    config::VisitStruct(a, {"grazing", "grazing angles"}, &grazing);
    config::VisitStruct(a, {"dark_material", "IR-dark materials"}, &dark_material);
    config::VisitStruct(a, {"dropout", "speckle dropouts"}, &dropout);
  }
};

struct KinectV2Config {
  RangeLimits range{true, 0.5, 4.5};
  /// Fankhauser et al. 2015: σ_z = 1.5 − 0.5 z + 0.3 z² + 0.1 z^1.5 θ² / (π/2 − θ)² mm.
  bool axial_noise = true;
  /// At a depth edge (EdgeConfig) a ToF pixel integrates both surfaces: its depth lies between
  /// them, at a share of the way drawn from the arcsine distribution (a pixel is more often
  /// mostly on one surface: 1.8 × as many in either outer third as in the middle one; real v2
  /// frames 1.6–1.9 ×). The driver's filter removes filtered_share of them (reason edge); the
  /// rest stay.
  bool flying_pixels = true;
  double filtered_share = 0.5;
  EdgeConfig edge{true, 1, 0.05};
  double output_step_m = 0.001;  ///< Depth in whole millimetres (0: off).
  /// Spatially correlated axial noise, as KinectV1Config::correlated_share (0: white).
  double correlated_share = 0.0;
  int correlation_cell_px = 32;
  /// The device's systematic error: a smooth field of this RMS (cells of systematic_cell_px)
  /// drawn once from the sensor's seed and the same in every frame, so it leaves the temporal
  /// spread alone. 2.2 mm in cells of 16 px gives a real v2 frame's lag-1 correlation of 0.63 on
  /// a wall at 1.4 m (docs/sensor.md; large-area wall errors of real v2s: 1.6–3.0 mm).
  double systematic_error_m = 0.0022;
  int systematic_cell_px = 16;
  /// The illuminator's light (and the lens's vignetting) falls off away from the optical axis:
  /// the return is multiplied by cos^n of a pixel's angle off the axis (n = this; 0: flat). 20
  /// leaves the image's middle untouched (0.6 at 15°) and loses the corners (42° off the axis,
  /// 0.003) where a real v2 does: on a wall at 1.4 m, 15–33 % of the corner pixels
  /// (docs/sensor.md). A calibration, not a published illumination profile.
  double illumination_exponent = 23.0;
  /// libfreenect2's registration: the colour camera 5.2 cm along +x of the IR camera
  /// (512 × 424 px at f = 365.5 px, 60.2° vertically).
  RegistrationConfig registration{false, 0.052, 60.22, 512, 424};
  GrazingConfig grazing;
  DarkMaterialConfig dark_material{true, 0.0005, 8};
  DropoutConfig dropout;

  void Serialize(config::Archive& a) {
    config::VisitStruct(a, {"range", "range limits"}, &range);
    a.Visit({"axial_noise", "Fankhauser 2015 axial noise with its angle term"}, &axial_noise);
    a.Visit({"correlated_share", "share of the axial noise's variance that is spatially smooth"},
            &correlated_share, config::Closed(0, 1));
    a.Visit({"correlation_cell_px", "size of the smooth noise's cells"}, &correlation_cell_px,
            config::IntRange{2, 512});
    a.Visit({"systematic_error_m", "RMS of the device's fixed, smooth depth error"},
            &systematic_error_m, config::Closed(0, 0.05));
    a.Visit({"systematic_cell_px", "size of that error's cells"}, &systematic_cell_px,
            config::IntRange{2, 1024});
    a.Visit({"flying_pixels", "edge pixels between the two surfaces"}, &flying_pixels);
    a.Visit({"filtered_share", "share of flying pixels the driver removes"}, &filtered_share,
            config::Closed(0, 1));
    config::VisitStruct(a, {"edge", "depth discontinuities"}, &edge);
    a.Visit({"output_step_m", "output depth step (0: off)"}, &output_step_m,
            config::Closed(0, 0.1));
    config::VisitStruct(a, {"registration", "depth registered into the colour camera"}, &registration);
    a.Visit({"illumination_exponent", "return falls as cos^n of the angle off the optical axis"},
            &illumination_exponent, config::Closed(0, 100));
    config::VisitStruct(a, {"grazing", "grazing angles"}, &grazing);
    config::VisitStruct(a, {"dark_material", "IR-dark materials"}, &dark_material);
    config::VisitStruct(a, {"dropout", "speckle dropouts"}, &dropout);
  }
};

/// Colour noise after ICL-NUIM: I' = I + √I σ_s N + σ_c N per channel on [0, 1]; and motion blur
/// along each pixel's image motion during the exposure.
struct ColorNoiseConfig {
  bool enabled = true;
  std::array<double, 3> shot_rgb{0.0104, 0.0066, 0.0106};  ///< σ_s for R, G, B.
  std::array<double, 3> read_rgb{0.0045, 0.0038, 0.0050};  ///< σ_c for R, G, B.
  bool motion_blur = false;
  double exposure_s = 0.03;
  int blur_taps = 7;

  void Serialize(config::Archive& a) {
    a.Visit({"noise", "ICL-NUIM shot and read noise"}, &enabled);
    a.Visit({"shot_rgb", "shot noise sigma per channel"}, &shot_rgb, config::Closed(0, 0.5),
            "[r, g, b]");
    a.Visit({"read_rgb", "read noise sigma per channel"}, &read_rgb, config::Closed(0, 0.5),
            "[r, g, b]");
    a.Visit({"motion_blur", "blur along each pixel's image motion"}, &motion_blur);
    a.Visit({"exposure_s", "exposure time of the blur"}, &exposure_s, config::Closed(0, 0.2));
    a.Visit({"blur_taps", "samples along the motion"}, &blur_taps, config::IntRange{2, 32});
  }
};

struct DepthSensorConfig {
  DepthModel model = DepthModel::kKinectV1;
  KinectV1Config kinect_v1;
  KinectV2Config kinect_v2;
  ColorNoiseConfig color;
  uint64_t seed = 1;  ///< The "sensor" stream seed (derived, not a key: see the scenario).

  /// The keys model, kinect_v1, kinect_v2 and color.
  void Serialize(config::Archive& a) {
    config::VisitEnum<DepthModel>(a, {"model", "depth model (ideal: every effect off)"}, &model,
                                  kDepthModelNames);
    config::VisitStruct(a, {"kinect_v1", "structured-light model"}, &kinect_v1);
    config::VisitStruct(a, {"kinect_v2", "time-of-flight model"}, &kinect_v2);
    config::VisitStruct(a, {"color", "colour noise and motion blur"}, &color);
  }

  /// Whether Apply needs the projector's depth render.
  bool NeedsProjectorDepth() const {
    return model == DepthModel::kKinectV1 && kinect_v1.projector_shadow;
  }
  /// The registration in force (RegistrationConfig), or null.
  const RegistrationConfig* Registration() const {
    const RegistrationConfig* r = model == DepthModel::kKinectV1   ? &kinect_v1.registration
                                  : model == DepthModel::kKinectV2 ? &kinect_v2.registration
                                                                   : nullptr;
    return r && r->enabled ? r : nullptr;
  }
  /// Every effect off: depth and colour pass through unchanged.
  static DepthSensorConfig AllOff(DepthModel model);
};

struct SensorInputs {
  const cv::Mat* ideal_depth_m = nullptr;      ///< Required.
  const cv::Mat* projector_depth_m = nullptr;  ///< Needed when NeedsProjectorDepth().
  const cv::Mat* ir_reflectance = nullptr;     ///< Null: every surface reflects well.
  const cv::Mat* ir_hair = nullptr;  ///< CV_8U, nonzero where the pixel shows hair; null: none.
};

struct Incidence;  // per-column ray directions and angle tables (depth_sensor.cc)

class DepthSensor {
 public:
  DepthSensor(const DepthSensorConfig& config, const Intrinsics& intrinsics);
  ~DepthSensor();

  /// @pre the inputs are of the intrinsics' size.
  void Apply(const SensorInputs& in, int frame_index, cv::Mat* depth_m, cv::Mat* reason) const;
  /// Shorthand with only the ideal depth.
  void Apply(const cv::Mat& ideal_depth_m, int frame_index, cv::Mat* depth_m,
             cv::Mat* reason) const;
  /// Noise (and blur, with `motion_px`: CV_32FC2 image motion during the exposure, px) on the
  /// colour image, in place.
  void ApplyColor(cv::Mat* bgr, int frame_index, const cv::Mat* motion_px = nullptr) const;

  /// Axial standard deviation (m) of the output at planar depth z and incidence angle θ (rad)
  /// for the configured model (0 if ideal or off).
  double AxialSigma(double z_m, double incidence_rad = 0.0) const;
  /// Lateral standard deviation (px) at incidence θ (0 if off or v2).
  double LateralSigmaPx(double incidence_rad) const;
  /// Output depth step (m) at z (0 if off): v1 the disparity lattice, v2 the millimetre.
  double QuantisationStep(double z_m) const;
  /// Width (px) of the projector shadow a foreground edge at z_fg casts on a surface at z_bg.
  double ShadowWidthPx(double z_fg_m, double z_bg_m) const;
  /// The range limits in force (min 0 and max ∞ when off or ideal).
  RangeLimits Range() const;
  /// Standard deviation (on [0, 1]) of the colour noise at intensity i for channel c (0 = R).
  double ColorSigma(int channel_rgb, double intensity) const;
  const DepthSensorConfig& config() const { return config_; }

 private:
  void ApplyKinectV1(const SensorInputs& in, uint64_t frame_seed, cv::Mat* depth_m,
                     cv::Mat* reason) const;
  void ApplyKinectV2(const SensorInputs& in, uint64_t frame_seed, cv::Mat* depth_m,
                     cv::Mat* reason) const;
  DepthSensorConfig config_;
  Intrinsics intrinsics_;
  std::unique_ptr<Incidence> incidence_;
  // Colour noise as a table: out = table[(channel · 256 + in) · 256 + u8 draw].
  std::vector<uint8_t> color_table_;
  // Scratch images, kept so that each frame does not fault in fresh pages. (Apply is const for
  // its callers but not safe to call from two threads at once.)
  mutable cv::Mat disparity_, local_min_, local_max_;
  std::unique_ptr<SmoothNoise> frame_noise_;  // the correlated part of the axial noise
  mutable cv::Mat frame_field_;               // this frame's draw of it
  cv::Mat device_error_m_;                    // v2: the device's systematic error (m)
  cv::Mat illumination_;                      // v2: cos^n of each pixel's angle off the axis
  std::vector<float> sigma_d_by_step_;  // v1: axial σ in disparity (px) below 60°, at d = i · step
  std::vector<float> depth_of_steps_;   // v1: b f / (i · step) (m)
};

/// Standard normal quantiles at (i + 0.5) / 65536, for fast table-driven Gaussian draws.
const float* NormalQuantileTable();

/// The reason image as colours (InvalidReasonColor), for people to look at.
cv::Mat ReasonImage(const cv::Mat& reason);

}  // namespace crowdbench::render
