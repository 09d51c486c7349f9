// The Kinect v1 and v2 models on synthetic inputs with known answers: every effect alone, the
// published noise curves, the lattice, determinism; the projector shadow's side and width on a
// real render against the scene's geometry. (More checks on real renders:
// tests/apps/sensor_check_test.cc.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "render/depth_sensor.h"
#include "render/frame_source.h"

namespace crowdbench::render {
namespace {

const Intrinsics kK = Intrinsics::FromFovy(45.6, 640, 480);

cv::Mat Flat(double z) { return cv::Mat(480, 640, CV_32F, cv::Scalar(z)); }

// Only the named effects of a model on.
DepthSensorConfig Only(DepthModel model) { return DepthSensorConfig::AllOff(model); }

// Standard deviation of (measured − ideal) over valid pixels.
double ResidualSd(const cv::Mat& measured, const cv::Mat& ideal, double* valid_share = nullptr) {
  double s = 0, s2 = 0;
  int n = 0;
  for (int r = 0; r < measured.rows; ++r)
    for (int c = 0; c < measured.cols; ++c) {
      const float z = measured.at<float>(r, c);
      if (z <= 0) continue;
      const double d = z - ideal.at<float>(r, c);
      s += d, s2 += d * d, ++n;
    }
  if (valid_share) *valid_share = static_cast<double>(n) / measured.total();
  return n > 1 ? std::sqrt((s2 - s * s / n) / (n - 1)) : 0.0;
}

double Share(const cv::Mat& reason, InvalidReason r) {
  return static_cast<double>(cv::countNonZero(reason == static_cast<uint8_t>(r))) / reason.total();
}

// A plane turned by `angle` about the camera's y axis through (0, 0, z0): the ideal depth.
cv::Mat TiltedPlane(double z0, double angle_rad) {
  cv::Mat z(480, 640, CV_32F);
  const Eigen::Vector3d n(std::sin(angle_rad), 0, -std::cos(angle_rad));  // faces the camera
  for (int r = 0; r < 480; ++r)
    for (int c = 0; c < 640; ++c) {
      const Eigen::Vector3d ray((c - kK.cx) / kK.fx, (r - kK.cy) / kK.fy, 1.0);
      z.at<float>(r, c) = static_cast<float>(n.dot(Eigen::Vector3d(0, 0, z0)) / n.dot(ray));
    }
  return z;
}

// A scene with everything in it: wall, a box, nothing, too near, too far.
cv::Mat Busy() {
  cv::Mat z = Flat(3.0);
  z(cv::Rect(200, 100, 120, 200)).setTo(1.2);
  z(cv::Rect(0, 0, 40, 40)).setTo(0.0);
  z(cv::Rect(600, 0, 40, 40)).setTo(0.3);
  z(cv::Rect(600, 440, 40, 40)).setTo(9.0);
  return z;
}

TEST(DepthSensorTest, IdealModelCopiesDepthExactly) {
  DepthSensorConfig c;
  c.model = DepthModel::kIdeal;
  DepthSensor s(c, kK);
  cv::Mat ideal = Flat(2.345), depth, why;
  ideal.at<float>(10, 10) = 9.0f;
  s.Apply(ideal, 0, &depth, &why);
  EXPECT_EQ(cv::norm(ideal, depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(why), 0);
}

TEST(DepthSensorTest, EveryEffectOffEqualsTheIdealRenderExactly) {
  const cv::Mat ideal = Busy();
  cv::Mat refl(ideal.size(), CV_32F, cv::Scalar(0.001f));  // would be dark everywhere
  for (DepthModel model : {DepthModel::kKinectV1, DepthModel::kKinectV2}) {
    DepthSensor s(DepthSensorConfig::AllOff(model), kK);
    SensorInputs in;
    in.ideal_depth_m = &ideal;
    in.ir_reflectance = &refl;
    cv::Mat depth, why;
    s.Apply(in, 5, &depth, &why);
    EXPECT_EQ(cv::norm(ideal, depth, cv::NORM_INF), 0.0) << DepthModelName(model);
    // Only "nothing there" is invalid.
    EXPECT_EQ(cv::countNonZero(why), 40 * 40) << DepthModelName(model);
    cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(10, 128, 250)), before = bgr.clone();
    s.ApplyColor(&bgr, 5);
    EXPECT_EQ(cv::norm(bgr, before, cv::NORM_INF), 0.0);
  }
}

TEST(DepthSensorTest, RangeLimitsMarkReasons) {
  DepthSensorConfig c = Only(DepthModel::kKinectV1);
  c.kinect_v1.range.enabled = true;
  DepthSensor s(c, kK);
  cv::Mat ideal = Flat(2.0), depth, why;
  ideal.row(0).setTo(0.3);
  ideal.row(1).setTo(11.0);  // beyond the default 10 m
  ideal.row(2).setTo(0.0);
  ideal.row(4).setTo(9.5);   // a real v1 still measures here (five_people: to 9.8 m)
  s.Apply(ideal, 0, &depth, &why);
  EXPECT_EQ(why.at<uint8_t>(4, 5), 0);
  // The user's clipping, as a driver's.
  c.kinect_v1.range.max_m = 9.0;
  cv::Mat clipped_depth, clipped_why;
  DepthSensor(c, kK).Apply(ideal, 0, &clipped_depth, &clipped_why);
  EXPECT_EQ(clipped_why.at<uint8_t>(4, 5), static_cast<uint8_t>(InvalidReason::kTooFar));
  EXPECT_EQ(why.at<uint8_t>(0, 5), static_cast<uint8_t>(InvalidReason::kTooNear));
  EXPECT_EQ(why.at<uint8_t>(1, 5), static_cast<uint8_t>(InvalidReason::kTooFar));
  EXPECT_EQ(why.at<uint8_t>(2, 5), static_cast<uint8_t>(InvalidReason::kTooFar));
  EXPECT_EQ(depth.at<float>(0, 5), 0.0f);
  EXPECT_EQ(depth.at<float>(1, 5), 0.0f);
  EXPECT_EQ(why.at<uint8_t>(3, 5), 0);
  EXPECT_EQ(depth.at<float>(3, 5), 2.0f);
}

TEST(DepthSensorTest, DepthFallsOnDisparityLatticeWithEveryEffectOn) {
  DepthSensorConfig c;  // defaults: everything on
  DepthSensor s(c, kK);
  const cv::Mat ideal = Busy(), projector = Busy();
  SensorInputs in;
  in.ideal_depth_m = &ideal;
  in.projector_depth_m = &projector;
  cv::Mat depth, why;
  s.Apply(in, 4, &depth, &why);
  const double bf = c.kinect_v1.baseline_m * kK.fx;
  int checked = 0;
  for (int i = 0; i < depth.rows * depth.cols; i += 7) {
    const float z = depth.at<float>(i / 640, i % 640);
    if (z <= 0) continue;
    const double steps = bf / z / c.kinect_v1.disparity_step_px;
    EXPECT_NEAR(steps, std::round(steps), 1e-3) << z;
    ++checked;
  }
  EXPECT_GT(checked, 30000);
  // Step at 3 m: 1/8 px × z² / (b f) ≈ 2.63 cm at f = 571 px, b = 7.5 cm.
  EXPECT_NEAR(s.QuantisationStep(3.0), 0.125 * 9.0 / bf, 1e-12);
  EXPECT_NEAR(s.QuantisationStep(3.0), 0.0263, 0.0005);
}

// Kinect v1 depth noise with the disparity lattice, on a plane whose disparity sweeps the lattice.
//
// Expectation, from the published model (docs/sensor.md, Kinect v1 items 8–9; facts.md):
//  - the sensor measures disparity d = b f / z on a lattice of s = 1/8 px (Khoshelham & Elberink
//    2012), and an error σ_d in disparity is an error σ_z = z² σ_d / (b f) in depth (their error
//    propagation: σ_z ∝ z²; at 4 m σ_d / d = 0.6 %, so first order is exact to < 0.1 %);
//  - Nguyen et al. 2012 fitted σ_z(z) = 0.0012 + 0.0019 (z − 0.4)² m to the sensor's quantised
//    output, so with the lattice on (noise_includes_quantisation, the default) the output must
//    spread by σ_z itself: the Gaussian is drawn with σ_d² − s²/12 and the rounding adds s²/12;
//  - with noise_includes_quantisation off the full σ_d is drawn and the output spreads by
//    √(σ_z² + q²/12), q = s z² / (b f) the depth step.
// The rounding error adds exactly s²/12 (Sheppard's correction) only when the disparity's phase on
// the lattice is uniform. A wall straight on has one disparity, so one phase; here the plane is
// turned 30° about the camera's y axis: 1/z, hence d, is affine in the column, and the pixels
// within ±5 % of z0 span Δd ≈ 0.1 b f / z0 px = 34 lattice steps at 1 m, 8.6 at 4 m.
// Each residual is divided by the expected σ at its pixel's own depth; the RMS of the ratios is 1.
// Without Sheppard's correction the output would spread by √(σ_z² + q²/12) instead: +9.5 % at
// 1 m, +14 % at 2 m, +13 % at 4 m (measured so: +9.4, +14.3, +13.8, +12.5 % at 1–4 m), so 5 %
// separates the two. Sampling error: 95 040 residuals per depth (2 frames × 99 columns × 480 rows,
// independent draws); the standard error of the RMS ratio ≈ 1/√(2N) ≈ 0.23 % (computed below from
// the residuals' fourth moment and required < 0.5 %, so 5 % is ≥ 10 standard errors); seeds 1–10
// gave ratios from 0.995 to 1.005 in both tests.
struct SweptSpread {
  double ratio = 0;     ///< RMS of residual / expected σ
  double se = 0;        ///< its standard error
  int n = 0;
  double steps = 0;     ///< lattice steps swept by the measured pixels
};

SweptSpread SpreadOnSweptLattice(const DepthSensorConfig& c, double z0,
                                 double (*expected_sigma)(const DepthSensorConfig&, double)) {
  DepthSensor s(c, kK);
  const cv::Mat ideal = TiltedPlane(z0, 30.0 * M_PI / 180.0);
  const double bf = c.kinect_v1.baseline_m * kK.fx, step = c.kinect_v1.disparity_step_px;
  double s2 = 0, s4 = 0, d_lo = 1e9, d_hi = 0;
  int n = 0;
  for (int frame = 0; frame < 2; ++frame) {
    cv::Mat depth, why;
    s.Apply(ideal, frame, &depth, &why);
    for (int r = 0; r < ideal.rows; ++r)
      for (int cc = 0; cc < ideal.cols; ++cc) {
        const double z = ideal.at<float>(r, cc), m = depth.at<float>(r, cc);
        if (std::abs(z / z0 - 1.0) > 0.05) continue;
        EXPECT_GT(m, 0.0) << "z0=" << z0 << " r=" << r << " c=" << cc;  // nothing may drop out
        if (m <= 0) continue;
        const double e = (m - z) / expected_sigma(c, z);
        s2 += e * e, s4 += e * e * e * e, ++n;
        d_lo = std::min(d_lo, bf / z), d_hi = std::max(d_hi, bf / z);
      }
  }
  SweptSpread out;
  out.n = n;
  const double ms = s2 / n, var_ms = (s4 / n - ms * ms) / n;
  out.ratio = std::sqrt(ms);
  out.se = 0.5 * std::sqrt(var_ms) / ms * out.ratio;  // δ√x / √x = ½ δx / x
  out.steps = (d_hi - d_lo) / step;
  return out;
}

// Nguyen's σ_z, written out here from the paper (not taken from the code under test).
double NguyenSigma(double z) { return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4); }
double NguyenOutput(const DepthSensorConfig&, double z) { return NguyenSigma(z); }
double NguyenPlusLattice(const DepthSensorConfig& c, double z) {
  const double q = c.kinect_v1.disparity_step_px * z * z / (c.kinect_v1.baseline_m * kK.fx);
  return std::sqrt(NguyenSigma(z) * NguyenSigma(z) + q * q / 12.0);
}

// Axial noise and lattice as configured by default; lateral noise off (on a slope it reads a
// neighbour's depth, a spread no published formula gives: sensor-check's turned walls), no
// projector image.
DepthSensorConfig AxialAndLattice() {
  DepthSensorConfig c;
  c.kinect_v1.lateral_noise = false;
  c.kinect_v1.projector_shadow = false;
  c.kinect_v1.dropout.enabled = false;  // no holes: every pixel in the band is measured
  return c;
}

TEST(DepthSensorTest, AxialSpreadWithTheLatticeIsNguyensSigmaWithin5Percent) {
  const DepthSensorConfig c = AxialAndLattice();
  ASSERT_TRUE(c.kinect_v1.quantisation && c.kinect_v1.noise_includes_quantisation);
  ASSERT_EQ(c.kinect_v1.disparity_step_px, 0.125);
  for (double z0 : {1.0, 2.0, 3.0, 4.0}) {
    const SweptSpread m = SpreadOnSweptLattice(c, z0, NguyenOutput);
    EXPECT_NEAR(m.ratio, 1.0, 0.05) << "z0=" << z0 << " m";
    EXPECT_LT(m.se, 0.005) << "z0=" << z0;
    EXPECT_GT(m.steps, 8.0) << "z0=" << z0;  // every phase of the lattice sampled
    EXPECT_GT(m.n, 80000) << "z0=" << z0;
  }
}

TEST(DepthSensorTest, AxialSpreadWithoutTheCorrectionAddsTheLatticeVariance) {
  DepthSensorConfig c = AxialAndLattice();
  c.kinect_v1.noise_includes_quantisation = false;
  for (double z0 : {1.0, 2.0, 3.0, 4.0}) {
    const SweptSpread m = SpreadOnSweptLattice(c, z0, NguyenPlusLattice);
    EXPECT_NEAR(m.ratio, 1.0, 0.05) << "z0=" << z0 << " m";
    EXPECT_LT(m.se, 0.005) << "z0=" << z0;
  }
}

TEST(DepthSensorTest, AxialNoiseAloneIsNguyensGaussian) {
  DepthSensorConfig c = Only(DepthModel::kKinectV1);
  c.kinect_v1.axial_noise = true;
  DepthSensor s(c, kK);
  for (double z : {1.0, 2.0, 3.0, 4.0}) {
    cv::Mat depth, why;
    const cv::Mat ideal = Flat(z);
    s.Apply(ideal, 1, &depth, &why);
    const double expected = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    EXPECT_NEAR(ResidualSd(depth, ideal), expected, 0.03 * expected) << "z=" << z;
    EXPECT_NEAR(cv::mean(depth)[0], z, 0.01 * expected) << "z=" << z;
  }
}

// Beyond 60° Nguyen's angle term: residuals divided by σ_z(z, θ) have unit spread.
TEST(DepthSensorTest, AngleTermFollowsIncidence) {
  DepthSensorConfig c = Only(DepthModel::kKinectV1);
  c.kinect_v1.axial_noise = true;
  DepthSensor s(c, kK);
  const cv::Mat ideal = TiltedPlane(2.0, 72.0 * M_PI / 180.0);
  cv::Mat depth, why;
  s.Apply(ideal, 3, &depth, &why);
  double s2 = 0;
  int n = 0;
  for (int r = 100; r < 380; r += 2)
    for (int c = 250; c < 390; c += 2) {
      const double z = ideal.at<float>(r, c);
      const Eigen::Vector3d ray((c - kK.cx) / kK.fx, (r - kK.cy) / kK.fy, 1.0);
      const Eigen::Vector3d nrm(std::sin(72.0 * M_PI / 180), 0, -std::cos(72.0 * M_PI / 180));
      const double theta = std::acos(std::abs(nrm.dot(ray.normalized())));
      const double d = (depth.at<float>(r, c) - z) / s.AxialSigma(z, theta);
      s2 += d * d, ++n;
    }
  EXPECT_NEAR(std::sqrt(s2 / n), 1.0, 0.05);
  // The term itself: 0.0001 θ² / (√z (π/2 − θ)²) = 0.0001 · 16 / √2 at 72° (θ = 2/5 π).
  EXPECT_NEAR(s.AxialSigma(2.0, 0.4 * M_PI) - s.AxialSigma(2.0, 0.0), 0.0016 / std::sqrt(2.0), 1e-9);
  EXPECT_EQ(s.AxialSigma(2.0, M_PI / 4), s.AxialSigma(2.0, 0.0));  // none below 60°
}

// The projector shadow on a real render (MuJoCo through EGL, the camera and the projector pass of
// render::FrameSource, every Kinect v1 effect on): a 0.4 × 0.6 m panel whose front face is at
// z_near straight ahead of the camera, a wall at z_far behind it. The expected band comes from the
// scene's geometry alone, by similar triangles, in the camera frame (x right = world −y):
//  - the panel's image-left edge is at x = −w (w its half width); the camera's ray past it meets
//    the wall at x = −w z_far / z_near, image column u_edge = cx − f w / z_near;
//  - the projector sits at x = +b (b = kinect_v1.baseline_m, facts.md); its ray past the same
//    edge meets the wall at x_lit = b + (−w − b) z_far / z_near, column u_lit = cx + f x_lit / z_far;
//  - wall points between the two rays are seen but not lit: the band covers the columns in
//    (u_lit, u_edge), f b (1/z_near − 1/z_far) px wide, left of the panel (away from the
//    projector); right of the panel the camera's ray is the one blocked first: no shadow.
// f = (H/2) / tan(fovy/2) from the camera's configured field of view, cx = W/2 − 1/2 (facts.md).
// Bounds, on every row of the panel's middle half: a pixel shows the wall when its centre lies
// left of u_edge, so the band's last column is in [u_edge − 1, u_edge]; a wall pixel is shadowed
// when both projector pixels around its projector column are blocked (docs/sensor.md) and a
// projector pixel is blocked when its centre is on the panel, which moves the lit end inwards by
// up to one more pixel: the first column is in [u_lit, u_lit + 2]. A baseline 10 % off moves the
// 1 m / 3 m band's lit end by 2.9 px.
TEST(DepthSensorTest, ProjectorShadowOnARenderMatchesSimilarTriangles) {
  constexpr double kHalfWidth_m = 0.2, kHalfHeight_m = 0.3, kEye_m = 1.5;
  for (const auto& [z_near, z_far] : {std::pair{1.0, 3.0}, {1.5, 4.0}, {2.0, 2.5}}) {
    FrameSourceConfig fc;
    fc.world.hall.min_m = {-2, -12};
    fc.world.hall.max_m = {12, 12};
    fc.world.hall.shadows = false;
    fc.world.camera.height_m = kEye_m;
    fc.world.camera.yaw_deg = 0;
    fc.world.camera.pitch_deg = 0;
    char geoms[512];
    std::snprintf(geoms, sizeof geoms,
                  "<geom type=\"box\" pos=\"%g 0 %g\" size=\"0.05 %g %g\" rgba=\"0.7 0.7 0.7 1\" "
                  "contype=\"0\" conaffinity=\"0\"/>\n"
                  "<geom type=\"box\" pos=\"%g 0 %g\" size=\"0.05 5 3\" rgba=\"0.7 0.7 0.7 1\" "
                  "contype=\"0\" conaffinity=\"0\"/>\n",
                  z_near + 0.05, kEye_m, kHalfWidth_m, kHalfHeight_m, z_far + 0.05, kEye_m);
    fc.world.extra_worldbody = geoms;
    fc.visibility = false;  // fc.sensor: the Kinect v1 defaults, projector shadow on
    // The geometric band (the matched outer part is sensor_check_test's).
    fc.sensor.kinect_v1.shadow_matched_min = fc.sensor.kinect_v1.shadow_matched_max = 0.0;
    FrameSource source(fc);
    SensorFrame frame;
    sim::TruthFrame truth;
    source.Next(&frame, &truth, nullptr, nullptr);

    const sim::CameraMount& cam = fc.world.camera;
    const double f = 0.5 * cam.height_px / std::tan(0.5 * cam.fovy_deg * M_PI / 180.0);
    const double cx = 0.5 * cam.width_px - 0.5, cy = 0.5 * cam.height_px - 0.5;
    const double b = fc.sensor.kinect_v1.baseline_m;
    const double x_lit = b + (-kHalfWidth_m - b) * z_far / z_near;
    const double u_edge = cx - f * kHalfWidth_m / z_near, u_lit = cx + f * x_lit / z_far;
    const double width = u_edge - u_lit;
    EXPECT_NEAR(width, f * b * (1 / z_near - 1 / z_far), 1e-9);  // the similar triangles, summed

    const uint8_t shadow = static_cast<uint8_t>(InvalidReason::kShadow);
    const int half_rows = static_cast<int>(0.5 * f * kHalfHeight_m / z_near);
    int rows = 0, bad_rows = 0, right_side = 0;
    double first_min = 1e9, first_max = -1e9, last_min = 1e9, last_max = -1e9;
    for (int r = static_cast<int>(cy) - half_rows; r <= static_cast<int>(cy) + half_rows; ++r) {
      const uint8_t* why = frame.invalid.ptr<uint8_t>(r);
      int first = -1, last = -1, count = 0;
      for (int c = 0; c < frame.invalid.cols; ++c) {
        if (why[c] != shadow) continue;
        if (c > cx) {
          ++right_side;
          continue;
        }
        if (first < 0) first = c;
        last = c, ++count;
      }
      ++rows;
      // One band, no holes, its ends where the rays put them.
      if (first < 0 || count != last - first + 1 || first < u_lit || first > u_lit + 2 ||
          last < u_edge - 1 || last > u_edge)
        ++bad_rows;
      first_min = std::min<double>(first_min, first), first_max = std::max<double>(first_max, first);
      last_min = std::min<double>(last_min, last), last_max = std::max<double>(last_max, last);
    }
    char at[200];
    std::snprintf(at, sizeof at,
                  "panel %.1f m, wall %.1f m: band expected in (%.2f, %.2f), shadow from column "
                  "%.0f–%.0f to %.0f–%.0f",
                  z_near, z_far, u_lit, u_edge, first_min, first_max, last_min, last_max);
    EXPECT_GT(rows, 40) << at;
    EXPECT_EQ(bad_rows, 0) << at;
    EXPECT_EQ(right_side, 0) << at;
  }
}

TEST(DepthSensorTest, EdgesAndGrazingAngles) {
  DepthSensorConfig c = Only(DepthModel::kKinectV1);
  c.kinect_v1.edge.enabled = true;
  DepthSensor s(c, kK);
  cv::Mat ideal = Flat(3.0), depth, why;
  ideal(cv::Rect(300, 0, 340, 480)).setTo(2.0);
  s.Apply(ideal, 0, &depth, &why);
  // Radius 1: one column on each side of the step.
  EXPECT_EQ(why.at<uint8_t>(200, 298), 0);
  EXPECT_EQ(why.at<uint8_t>(200, 299), uint8_t(InvalidReason::kEdge));
  EXPECT_EQ(why.at<uint8_t>(200, 300), uint8_t(InvalidReason::kEdge));
  EXPECT_EQ(why.at<uint8_t>(200, 301), 0);

  c = Only(DepthModel::kKinectV1);
  c.kinect_v1.grazing.enabled = true;  // within 8° of edge-on
  DepthSensor g(c, kK);
  // Exactly the pixels whose incidence exceeds 82° (±0.3° for the depth-map normals).
  for (double tilt_deg : {60.0, 75.0}) {
    const double tilt = tilt_deg * M_PI / 180;
    const cv::Mat plane = TiltedPlane(2.0, tilt);
    g.Apply(plane, 0, &depth, &why);
    const Eigen::Vector3d nrm(std::sin(tilt), 0, -std::cos(tilt));
    int grazing = 0, wrong = 0;
    for (int r = 1; r < 479; ++r)
      for (int cc = 1; cc < 639; ++cc) {
        const float z = plane.at<float>(r, cc);
        if (!(z > 0.5f && z < 10.0f)) continue;  // the plane's far side runs off to infinity
        const Eigen::Vector3d ray((cc - kK.cx) / kK.fx, (r - kK.cy) / kK.fy, 1.0);
        const double theta_deg = std::acos(std::abs(nrm.dot(ray.normalized()))) * 180 / M_PI;
        const bool marked = why.at<uint8_t>(r, cc) == uint8_t(InvalidReason::kGrazing);
        grazing += marked;
        if ((theta_deg > 82.3 && !marked) || (theta_deg < 81.7 && marked)) ++wrong;
      }
    EXPECT_EQ(wrong, 0) << tilt_deg;
    EXPECT_GT(grazing, 10000) << tilt_deg;  // 60°: the image's right seventh
  }
}

// The speckle law written out here from its definition (not taken from the code under test):
// the return a pixel's window sees is the mean of N exponential grains, a Gamma(N, ret / N)
// variable; P(that < m) is the Poisson tail P(X ≥ N), X ~ Poisson(N m / ret).
double GammaBelow(int grains, double mean_over_threshold) {
  const double x = grains / mean_over_threshold;
  double below = 0, term = std::exp(-x);
  for (int k = 0; k < grains; ++k) below += term, term *= x / (k + 1);
  return 1.0 - below;
}

// Four bands of reflectance at 1 m: the return at 0.5, 1, 2 and 4 × min_return. The share lost
// in each follows the speckle law within 4 binomial standard errors (≥ 0.6 % apart at the two
// middle bands: a linear ramp from m to 2m, the old rule, gives 100 % and 0 % there and fails);
// bright surfaces keep every pixel.
TEST(DepthSensorTest, DarkMaterialFollowsTheSpeckleLaw) {
  for (DepthModel model : {DepthModel::kKinectV1, DepthModel::kKinectV2}) {
    DepthSensorConfig c = Only(model);
    DarkMaterialConfig& dark = model == DepthModel::kKinectV1 ? c.kinect_v1.dark_material
                                                              : c.kinect_v2.dark_material;
    dark = {true, 0.004, 8};
    DepthSensor s(c, kK);
    const cv::Mat ideal = Flat(1.0);
    cv::Mat refl(ideal.size(), CV_32F), depth, why;
    const double ratios[] = {0.5, 1.0, 2.0, 4.0};
    for (int b = 0; b < 4; ++b) refl.colRange(128 * b, 128 * (b + 1)).setTo(ratios[b] * 0.004);
    refl.colRange(512, 640).setTo(0.5f);
    SensorInputs in;
    in.ideal_depth_m = &ideal;
    in.ir_reflectance = &refl;
    const uint8_t kDark = uint8_t(InvalidReason::kDarkMaterial);
    for (int b = 0; b < 4; ++b) {
      double lost = 0, n = 0;
      for (int frame = 0; frame < 4; ++frame) {
        s.Apply(in, frame, &depth, &why);
        lost += cv::countNonZero(why.colRange(128 * b, 128 * (b + 1)) == kDark), n += 128 * 480;
      }
      const double p = GammaBelow(8, ratios[b]), se = std::sqrt(p * (1 - p) / n);
      EXPECT_NEAR(lost / n, p, 4 * se + 1e-5) << DepthModelName(model) << " " << ratios[b];
    }
    EXPECT_EQ(cv::countNonZero(why.colRange(512, 640) == kDark), 0) << DepthModelName(model);
  }
}

// Isolated holes: each valid pixel lost with `probability`, hair at z with hair_probability ×
// (1 m / z)², independently: the shares within 4 binomial standard errors (hair at 2 m: a
// quarter of its 1 m figure), and pairs of horizontal neighbours both lost at the product of the
// two (clustering would raise it).
TEST(DepthSensorTest, IsolatedHolesAtTheirProbabilityHairMore) {
  for (DepthModel model : {DepthModel::kKinectV1, DepthModel::kKinectV2}) {
    DepthSensorConfig c = Only(model);
    (model == DepthModel::kKinectV1 ? c.kinect_v1.dropout : c.kinect_v2.dropout) = {true, 0.01, 0.2};
    DepthSensor s(c, kK);
    const cv::Mat ideal = Flat(2.0);
    cv::Mat hair(ideal.size(), CV_8U, cv::Scalar(0)), depth, why;
    hair.colRange(0, 160).setTo(1);
    SensorInputs in;
    in.ideal_depth_m = &ideal;
    in.ir_hair = &hair;
    double surface_lost = 0, surface_n = 0, hair_lost = 0, hair_n = 0, pairs = 0, pair_n = 0;
    for (int frame = 0; frame < 4; ++frame) {
      s.Apply(in, frame, &depth, &why);
      for (int r = 0; r < 480; ++r)
        for (int cc = 0; cc < 640; ++cc) {
          const bool lost = why.at<uint8_t>(r, cc) == uint8_t(InvalidReason::kDropout);
          (cc < 160 ? hair_lost : surface_lost) += lost;
          (cc < 160 ? hair_n : surface_n) += 1;
          if (cc > 160) pairs += lost && why.at<uint8_t>(r, cc - 1) != 0, pair_n += 1;
        }
    }
    auto se = [](double p, double n) { return std::sqrt(p * (1 - p) / n); };
    const std::string name = DepthModelName(model);
    EXPECT_NEAR(surface_lost / surface_n, 0.01, 4 * se(0.01, surface_n)) << name;
    const double hair_p = 0.2 / (2.0 * 2.0);
    EXPECT_NEAR(hair_lost / hair_n, hair_p, 4 * se(hair_p, hair_n)) << name;
    EXPECT_NEAR(pairs / pair_n, 1e-4, 4 * se(1e-4, pair_n)) << name;
  }
}

// The v2's illumination falls as cos^n of the angle α off the axis: on a wall at 1.4 m of
// reflectance 0.5 each pixel is lost with the speckle law's probability at its own return
// 0.5 cos^n α / z²; the corners' share matches the law's mean over the same pixels (computed
// here) within 4 binomial standard errors, and the image's middle keeps every pixel.
TEST(DepthSensorTest, KinectV2LosesItsCornersToTheIlluminationFallOff) {
  DepthSensorConfig c = Only(DepthModel::kKinectV2);
  c.kinect_v2.dark_material = {true, 0.0005, 8};
  c.kinect_v2.illumination_exponent = 23.0;
  const Intrinsics k2 = Intrinsics::FromFovy(60.22, 512, 424);
  DepthSensor s(c, k2);
  const cv::Mat ideal(424, 512, CV_32F, cv::Scalar(1.4f));
  const cv::Mat refl(ideal.size(), CV_32F, cv::Scalar(0.5f));
  SensorInputs in;
  in.ideal_depth_m = &ideal;
  in.ir_reflectance = &refl;
  double expected = 0, lost = 0, n = 0;
  int middle_lost = 0;
  for (int frame = 0; frame < 4; ++frame) {
    cv::Mat depth, why;
    s.Apply(in, frame, &depth, &why);
    for (int r = 0; r < 424; ++r)
      for (int cc = 0; cc < 512; ++cc) {
        const bool dark = why.at<uint8_t>(r, cc) == uint8_t(InvalidReason::kDarkMaterial);
        const bool corner = (r < 64 || r >= 360) && (cc < 64 || cc >= 448);
        if (std::abs(r - 212) < 100 && std::abs(cc - 256) < 100) middle_lost += dark;
        if (!corner) continue;
        const double x = (cc - k2.cx) / k2.fx, y = (r - k2.cy) / k2.fy;
        const double cos_alpha = 1.0 / std::sqrt(1 + x * x + y * y);
        const double ret = 0.5 * std::pow(cos_alpha, 23.0) / (1.4 * 1.4);
        expected += GammaBelow(8, ret / 0.0005), lost += dark, n += 1;
      }
  }
  const double p = expected / n;
  EXPECT_GT(p, 0.1);  // the law itself loses a real v2's share of the corners (15–33 %)
  EXPECT_NEAR(lost / n, p, 4 * std::sqrt(p * (1 - p) / n));
  EXPECT_EQ(middle_lost, 0);
}

TEST(DepthSensorTest, LateralNoiseJaggesEdgesOnlyNearThem) {
  DepthSensorConfig c = Only(DepthModel::kKinectV1);
  c.kinect_v1.lateral_noise = true;
  DepthSensor s(c, kK);
  cv::Mat ideal = Flat(4.0), depth, why;
  ideal.colRange(320, 640).setTo(2.0);
  s.Apply(ideal, 0, &depth, &why);
  int swapped_near = 0, swapped_far = 0;
  for (int r = 0; r < 480; ++r)
    for (int cc = 300; cc < 340; ++cc) {
      const bool swapped = depth.at<float>(r, cc) != ideal.at<float>(r, cc);
      (std::abs(cc - 319.5) < 3 ? swapped_near : swapped_far) += swapped;
    }
  // σ_L = 0.8 px: about a quarter of the pixels beside the edge read across it, none 4+ px away
  // (|offset| ≥ 4 px is a 5σ draw, beyond the quantile table's tail).
  EXPECT_GT(swapped_near, 480 * 6 * 0.08);
  EXPECT_EQ(swapped_far, 0);
}

TEST(DepthSensorTest, SameSeedSameNoiseOtherSeedOtherNoise) {
  DepthSensorConfig c;
  c.kinect_v1.dropout.enabled = true;
  const cv::Mat ideal = Busy();
  SensorInputs in;
  in.ideal_depth_m = &ideal;
  in.projector_depth_m = &ideal;
  DepthSensor a(c, kK);
  c.seed = 2;
  DepthSensor b(c, kK);
  cv::Mat d1, d2, d3, d4, w1, w2, w3;
  a.Apply(in, 3, &d1, &w1);
  a.Apply(in, 3, &d2, &w2);
  b.Apply(in, 3, &d3, &w3);
  a.Apply(in, 4, &d4, &w3);
  EXPECT_EQ(cv::norm(d1, d2, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(w1, w2, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(d1, d3, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(d1, d4, cv::NORM_INF), 0.0);
  cv::Mat c1(480, 640, CV_8UC3, cv::Scalar(90, 120, 200)), c2 = c1.clone(), c3 = c1.clone();
  a.ApplyColor(&c1, 3);
  a.ApplyColor(&c2, 3);
  b.ApplyColor(&c3, 3);
  EXPECT_EQ(cv::norm(c1, c2, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(c1, c3, cv::NORM_INF), 0.0);
}

// ICL-NUIM: σ(I) = √(I σ_s² + σ_c²) per channel, on [0, 1].
TEST(DepthSensorTest, ColourNoiseFollowsTheShotAndReadModel) {
  DepthSensorConfig c;
  DepthSensor s(c, kK);
  for (int level : {30, 128, 220}) {
    cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(level, level, level));
    s.ApplyColor(&bgr, 2);
    cv::Scalar mean, sd;
    cv::meanStdDev(bgr, mean, sd);
    for (int ch = 0; ch < 3; ++ch) {
      const double expected = 255.0 * s.ColorSigma(2 - ch, level / 255.0);  // BGR vs RGB
      EXPECT_NEAR(sd[ch], expected, 0.08 * expected) << "level " << level << " channel " << ch;
      EXPECT_NEAR(mean[ch], level, 0.05);
    }
  }
  EXPECT_NEAR(s.ColorSigma(0, 1.0), std::sqrt(0.0104 * 0.0104 + 0.0045 * 0.0045), 1e-12);
}

TEST(DepthSensorTest, MotionBlurAveragesAlongTheMotion) {
  DepthSensorConfig c = DepthSensorConfig::AllOff(DepthModel::kKinectV1);
  c.color.motion_blur = true;
  c.color.blur_taps = 11;
  DepthSensor s(c, kK);
  cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  bgr.colRange(300, 310).setTo(cv::Scalar(200, 200, 200));  // a 10 px stripe
  cv::Mat motion(480, 640, CV_32FC2, cv::Scalar(0, 0));
  motion.rowRange(0, 240).setTo(cv::Scalar(20, 0));  // the top half moves 20 px sideways
  s.ApplyColor(&bgr, 0, &motion);
  // Top: the stripe smeared over 10 + 20 px at about half its brightness in the middle.
  EXPECT_NEAR(bgr.at<cv::Vec3b>(100, 305)[0], 200 * 10 / 20.0, 25);
  EXPECT_GT(bgr.at<cv::Vec3b>(100, 315)[0], 0);
  EXPECT_GT(bgr.at<cv::Vec3b>(100, 295)[0], 0);
  // Bottom: unmoved, unchanged.
  EXPECT_EQ(bgr.at<cv::Vec3b>(300, 305)[0], 200);
  EXPECT_EQ(bgr.at<cv::Vec3b>(300, 315)[0], 0);
}

// Kinect v2: Fankhauser's σ_z within 15 % at 1–4 m (each pixel's spread over time: the
// difference of two frames over √2, which the device's fixed error leaves out), millimetre
// steps, flying pixels between the two surfaces at an edge.
TEST(DepthSensorTest, KinectV2NoiseLatticeAndFlyingPixels) {
  const Intrinsics k2 = Intrinsics::FromFovy(60.22, 512, 424);
  DepthSensorConfig c;
  c.model = DepthModel::kKinectV2;
  DepthSensor s(c, k2);
  for (double z : {1.0, 2.0, 3.0, 4.0}) {
    const cv::Mat ideal(424, 512, CV_32F, cv::Scalar(z));
    cv::Mat depth, why, depth2, why2;
    s.Apply(ideal, 1, &depth, &why);
    s.Apply(ideal, 2, &depth2, &why2);
    const double expected = 1e-3 * (1.5 - 0.5 * z + 0.3 * z * z);
    EXPECT_NEAR(s.AxialSigma(z), expected, 1e-12);
    EXPECT_NEAR(ResidualSd(depth, depth2) / std::sqrt(2.0), expected, 0.15 * expected) << "z=" << z;
    for (int i = 0; i < 3000; i += 3) {
      const double mm = 1000.0 * depth.at<float>(i / 512, i % 512);
      EXPECT_NEAR(mm, std::round(mm), 2e-3);
    }
  }
  cv::Mat ideal(424, 512, CV_32F, cv::Scalar(3.0)), depth, why;
  ideal.colRange(256, 512).setTo(1.0);
  s.Apply(ideal, 2, &depth, &why);
  int flying = 0, filtered = 0;
  for (int r = 0; r < 424; ++r)
    for (int cc : {255, 256}) {
      const float z = depth.at<float>(r, cc);
      if (why.at<uint8_t>(r, cc) == uint8_t(InvalidReason::kEdge)) ++filtered;
      else if (z > 1.05f && z < 2.95f) ++flying;
    }
  EXPECT_NEAR(filtered / (2.0 * 424), 0.5, 0.08);  // filtered_share
  EXPECT_GT(flying, 0.7 * (2 * 424 - filtered));   // the rest lie between the surfaces
  // U-shaped between them (real v2 frames: 1.6–1.9 × as many near either surface as in the
  // middle): the arcsine law puts 39.2 % in each outer third and 21.6 % in the middle one, a
  // ratio of 1.81; a uniform share gives 1. 20 frames: about 8 000 pixels, the ratio known to
  // about 4 %.
  int outer = 0, middle = 0;
  for (int f = 0; f < 20; ++f) {
    s.Apply(ideal, 10 + f, &depth, &why);
    for (int r = 0; r < 424; ++r)
      for (int cc : {255, 256}) {
        if (why.at<uint8_t>(r, cc) != 0) continue;
        const double share = (3.0 - depth.at<float>(r, cc)) / 2.0;  // 0 at 3 m, 1 at 1 m
        if (share < 1.0 / 3 || share > 2.0 / 3) ++outer;
        else ++middle;
      }
  }
  EXPECT_NEAR(0.5 * outer / middle, 1.81, 0.15);
}

// The v2's systematic error: what stays when many frames are averaged is a smooth field of
// systematic_error_m RMS (2.2 mm), the same for the same device (seed) and another for another.
// 40 frames leave σ_z / √40 ≈ 0.2 mm of noise in the mean; 512 × 424 px hold about 900
// independent cells of 16 px, so the field's RMS is known to about 3 %.
TEST(DepthSensorTest, KinectV2CarriesAFixedSmoothErrorPerDevice) {
  const Intrinsics k2 = Intrinsics::FromFovy(60.22, 512, 424);
  DepthSensorConfig c;
  c.model = DepthModel::kKinectV2;
  c.kinect_v2.output_step_m = 0.0;
  const cv::Mat ideal(424, 512, CV_32F, cv::Scalar(1.5));
  auto mean_error = [&](uint64_t seed) {
    DepthSensorConfig d = c;
    d.seed = seed;
    const DepthSensor s(d, k2);
    cv::Mat sum(ideal.size(), CV_64F, cv::Scalar(0)), depth, why, depth64;
    for (int f = 0; f < 40; ++f) {
      s.Apply(ideal, f, &depth, &why);
      depth.convertTo(depth64, CV_64F);
      sum += depth64 - 1.5;
    }
    return cv::Mat(sum / 40.0);
  };
  const cv::Mat a = mean_error(3), b = mean_error(4);
  const double rms_a = std::sqrt(cv::mean(a.mul(a))[0]);
  const double expected = std::hypot(0.0022, 1e-3 * (1.5 - 0.75 + 0.675) / std::sqrt(40.0));
  EXPECT_NEAR(rms_a, expected, 0.1 * expected);
  // Another device: an error of the same size but elsewhere (independent fields: the RMS of the
  // difference is √2 × theirs).
  const cv::Mat diff = a - b;
  EXPECT_NEAR(std::sqrt(cv::mean(diff.mul(diff))[0]), std::sqrt(2.0) * expected, 0.15 * expected);
  // Smooth: neighbouring pixels' mean errors are nearly equal.
  const cv::Mat dx = a.colRange(1, 512) - a.colRange(0, 511);
  EXPECT_LT(std::sqrt(cv::mean(dx.mul(dx))[0]), 0.4 * rms_a);
}

TEST(DepthSensorTest, ReasonImageColoursEachReason) {
  cv::Mat why(1, kInvalidReasonCount, CV_8U);
  for (int i = 0; i < kInvalidReasonCount; ++i) why.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
  const cv::Mat img = ReasonImage(why);
  for (int i = 0; i < kInvalidReasonCount; ++i)
    EXPECT_EQ(img.at<cv::Vec3b>(0, i), InvalidReasonColor(static_cast<InvalidReason>(i)));
  for (int i = 1; i < kInvalidReasonCount; ++i)
    for (int j = 0; j < i; ++j)
      EXPECT_NE(InvalidReasonColor(static_cast<InvalidReason>(i)),
                InvalidReasonColor(static_cast<InvalidReason>(j)));
}

}  // namespace
}  // namespace crowdbench::render
