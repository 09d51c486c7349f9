#include "apps/sensor_check.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "apps/chart.h"
#include "apps/depth_stats.h"
#include "apps/pictures.h"
#include "common/error.h"
#include "common/files.h"
#include "common/interrupt.h"
#include "common/format.h"
#include "common/stats.h"
#include "render/frame_source.h"

namespace crowdbench::apps {
namespace {

namespace fs = std::filesystem;
using render::DepthModel;
using render::InvalidReason;

constexpr double kCameraHeight_m = 1.5;
constexpr int kRoiHalf_px = 32;  // central 64 × 64 px

// The empty calibration room: the sensor at the origin looking along +x, level.
sim::WorldConfig CalibrationWorld(DepthModel model, const std::string& targets) {
  sim::WorldConfig c;
  c.hall.min_m = {-2, -12};
  c.hall.max_m = {12, 12};
  c.hall.wall_height_m = 5.0;
  c.hall.shadows = false;
  c.camera.height_m = kCameraHeight_m;
  c.camera.yaw_deg = 0;
  c.camera.pitch_deg = 0;
  const render::ImageFormat image = render::DepthImageFormat(model);
  c.camera.width_px = image.width_px;
  c.camera.height_px = image.height_px;
  c.camera.fovy_deg = image.fovy_deg;
  c.extra_worldbody = targets;
  return c;
}

// A flat panel whose front face has its centre at distance d on the optical axis, turned by
// `angle` about the vertical, `half_w` × `half_h` m.
std::string Panel(const std::string& name, double d, double angle_rad, double half_w,
                  double half_h) {
  constexpr double kHalfThickness_m = 0.05;
  const Eigen::Vector3d face(d, 0, kCameraHeight_m);
  const Eigen::Vector3d centre =
      face + kHalfThickness_m * Eigen::Vector3d(std::cos(angle_rad), std::sin(angle_rad), 0);
  return Format("<geom name=\"%s\" type=\"box\" pos=\"%.6f %.6f %.6f\" size=\"%.3f %.3f %.3f\" "
                "euler=\"0 0 %.9f\" rgba=\"0.7 0.7 0.7 1\" contype=\"0\" conaffinity=\"0\"/>\n",
                name.c_str(), centre.x(), centre.y(), centre.z(), kHalfThickness_m, half_w,
                half_h, angle_rad);
}

render::DepthSensorConfig ModelConfig(DepthModel model, uint64_t seed) {
  render::DepthSensorConfig c;
  c.model = model;
  c.seed = seed;
  return c;
}

struct Render {
  render::TruthImages images;
  render::Intrinsics K;
  Eigen::Isometry3d X_WC;
  std::string gl;
};

Render RenderScene(DepthModel model, const std::string& targets, uint64_t seed,
                   const std::vector<crowds::AgentSpec>& agents = {}) {
  render::FrameSourceConfig fc;
  fc.world = CalibrationWorld(model, targets);
  fc.world.agents = agents;
  fc.sensor = ModelConfig(model, seed);
  fc.visibility = false;
  render::FrameSource source(fc);
  render::SensorFrame frame;
  sim::TruthFrame truth;
  Render r;
  source.Next(&frame, &truth, &r.images, nullptr);
  r.K = source.intrinsics();
  r.X_WC = frame.X_WC;
  r.gl = source.gl_description();
  return r;
}

render::SensorInputs Inputs(const Render& r) {
  render::SensorInputs in;
  in.ideal_depth_m = &r.images.ideal_depth_m;
  in.projector_depth_m = r.images.projector_depth_m.empty() ? nullptr : &r.images.projector_depth_m;
  in.ir_reflectance = r.images.ir_reflectance.empty() ? nullptr : &r.images.ir_reflectance;
  in.ir_hair = r.images.ir_hair.empty() ? nullptr : &r.images.ir_hair;
  return in;
}

void AddReasons(const cv::Mat& reason, std::vector<double>* count) {
  for (int y = 0; y < reason.rows; ++y) {
    const uint8_t* w = reason.ptr<uint8_t>(y);
    for (int x = 0; x < reason.cols; ++x) (*count)[w[x]] += 1;
  }
}

ReasonRow Reasons(const std::string& model, const std::string& scene,
                  const std::vector<double>& count) {
  ReasonRow row{model, scene, {}};
  double total = 0;
  for (double c : count) total += c;
  for (int i = 0; i < render::kInvalidReasonCount; ++i)
    row.share[render::InvalidReasonName(static_cast<InvalidReason>(i))] =
        total > 0 ? count[i] / total : 0.0;
  return row;
}

// Median gap between neighbouring distinct values within [lo, hi].
double LatticeStep(std::vector<float> values, double lo, double hi) {
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  std::vector<double> gaps;
  for (size_t i = 1; i < values.size(); ++i)
    if (values[i - 1] >= lo && values[i] <= hi) gaps.push_back(values[i] - values[i - 1]);
  return gaps.empty() ? 0.0 : Median(gaps);
}

NoiseRow MeasureWall(DepthModel model, double d, double angle_deg, const SensorCheckOptions& o,
                     std::vector<ReasonRow>* reasons, std::string* gl) {
  const double angle = angle_deg * M_PI / 180.0;
  const Render r = RenderScene(model, Panel("wall", d, angle, 4.0, 3.0), o.seed);
  *gl = r.gl;
  render::DepthSensorConfig full = ModelConfig(model, o.seed);
  render::DepthSensorConfig axial = full;
  axial.kinect_v1.lateral_noise = false;
  const render::DepthSensor sensor(full, r.K), axial_only(axial, r.K);
  const cv::Mat& ideal = r.images.ideal_depth_m;
  // The wall's normal (towards the camera) in the camera frame.
  const Eigen::Vector3d n_C =
      r.X_WC.linear().transpose() * -Eigen::Vector3d(std::cos(angle), std::sin(angle), 0);
  const int cx = r.K.width / 2, cy = r.K.height / 2;
  const cv::Rect roi(cx - kRoiHalf_px, cy - kRoiHalf_px, 2 * kRoiHalf_px, 2 * kRoiHalf_px);
  double z_sum = 0, model_s2 = 0;
  int n_ideal = 0;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const double z = ideal.at<float>(y, x);
      const Eigen::Vector3d ray = Eigen::Vector3d((x - r.K.cx) / r.K.fx, (y - r.K.cy) / r.K.fy, 1).normalized();
      const double theta = std::acos(std::min(1.0, std::abs(n_C.dot(ray))));
      const double s = sensor.AxialSigma(z, theta);
      z_sum += z, model_s2 += s * s, ++n_ideal;
    }
  NoiseRow row;
  row.model = render::DepthModelName(model);
  row.distance_m = d;
  row.angle_deg = angle_deg;
  row.z_mean_m = z_sum / n_ideal;
  row.sigma_model_m = std::sqrt(model_s2 / n_ideal);
  row.step_model_m = sensor.QuantisationStep(row.z_mean_m);
  std::vector<double> count(render::kInvalidReasonCount, 0.0);
  std::vector<float> values;
  double corr_sum = 0, residual2_sum = 0, patch_corr_sum = 0;
  int corr_frames = 0, residual_frames = 0, patch_corr_frames = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const render::DepthSensor& s = pass == 0 ? sensor : axial_only;
    // Per pixel of the region: the sum and the sum of squares of its error over the frames.
    std::vector<double> sum(roi.area(), 0.0), sum2(roi.area(), 0.0);
    std::vector<int> n(roi.area(), 0);
    for (int f = 0; f < o.frames; ++f) {
      ThrowIfInterrupted();
      cv::Mat depth, why;
      s.Apply(Inputs(r), f, &depth, &why);
      if (pass == 0) AddReasons(why, &count);
      cv::Mat error(roi.size(), CV_64F, cv::Scalar(NAN));
      for (int y = roi.y; y < roi.y + roi.height; ++y)
        for (int x = roi.x; x < roi.x + roi.width; ++x) {
          const float z = depth.at<float>(y, x);
          if (z <= 0) continue;
          const double e = z - ideal.at<float>(y, x);
          const int k = (y - roi.y) * roi.width + (x - roi.x);
          sum[k] += e, sum2[k] += e * e, ++n[k];
          error.at<double>(y - roi.y, x - roi.x) = e;
          if (pass == 0 && angle_deg == 0) values.push_back(z);
        }
      if (pass != 0 || angle_deg != 0) continue;
      if (const auto rho = NeighbourCorrelation(error)) corr_sum += *rho, ++corr_frames;
      const cv::Rect patch(cx - 7, cy - 7, 15, 15);
      if (const auto rms = PlaneResidual_m(depth(patch))) residual2_sum += *rms * *rms, ++residual_frames;
      if (const auto res = PlaneResiduals_m(depth(patch)))
        if (const auto rho = NeighbourCorrelation(*res)) patch_corr_sum += *rho, ++patch_corr_frames;
    }
    double var_sum = 0, fixed2_sum = 0;
    int pixels = 0, valid = 0;
    for (int k = 0; k < roi.area(); ++k) {
      valid += n[k];
      if (n[k] < 2) continue;
      var_sum += std::max(0.0, (sum2[k] - sum[k] * sum[k] / n[k]) / (n[k] - 1));
      fixed2_sum += (sum[k] / n[k]) * (sum[k] / n[k]);
      ++pixels;
    }
    const double sd = pixels ? std::sqrt(var_sum / pixels) : 0.0;
    if (pass == 0) {
      row.sigma_m = sd;
      row.valid_share = static_cast<double>(valid) / (o.frames * roi.area());
      row.fixed_error_m = pixels ? std::sqrt(fixed2_sum / pixels) : 0.0;
    } else {
      row.sigma_axial_m = sd;
    }
  }
  row.neighbour_correlation = corr_frames ? corr_sum / corr_frames : 0.0;
  row.patch_residual_m = residual_frames ? std::sqrt(residual2_sum / residual_frames) : 0.0;
  row.patch_correlation = patch_corr_frames ? patch_corr_sum / patch_corr_frames : 0.0;
  if (angle_deg == 0) {
    const double spread = 3.0 * row.sigma_model_m + 2.0 * row.step_model_m + 1e-3;
    row.step_m = LatticeStep(values, row.z_mean_m - spread, row.z_mean_m + spread);
  }
  reasons->push_back(Reasons(row.model, Format("wall %.2f m %g deg", d, angle_deg), count));
  return row;
}

ShadowRow MeasureBox(double z_box, double z_wall, const SensorCheckOptions& o,
                     std::vector<ReasonRow>* reasons, cv::Mat* picture) {
  const std::string targets =
      Panel("box", z_box, 0.0, 0.2, 0.3) + Panel("wall", z_wall, 0.0, 5.0, 3.0);
  const Render r = RenderScene(DepthModel::kKinectV1, targets, o.seed);
  const render::DepthSensor sensor(ModelConfig(DepthModel::kKinectV1, o.seed), r.K);
  const cv::Mat& ideal = r.images.ideal_depth_m;
  const float mid = static_cast<float>(0.5 * (z_box + z_wall));
  // The box's rows at the centre column; the middle half of them.
  const int cx = r.K.width / 2;
  int top = -1, bottom = -1;
  for (int y = 0; y < ideal.rows; ++y)
    if (ideal.at<float>(y, cx) > 0 && ideal.at<float>(y, cx) < mid) {
      if (top < 0) top = y;
      bottom = y;
    }
  CB_CHECK(top >= 0, "sensor-check: the box at " << z_box << " m is not in view");
  const int y0 = top + (bottom - top) / 4, y1 = bottom - (bottom - top) / 4;
  ShadowRow row;
  row.box_m = z_box;
  row.wall_m = z_wall;
  row.predicted_px = sensor.ShadowWidthPx(z_box, z_wall);
  std::vector<double> widths, count(render::kInvalidReasonCount, 0.0);
  const uint8_t shadow = static_cast<uint8_t>(InvalidReason::kShadow);
  double clean_sum = 0;
  int clean_zero = 0, clean_rows = 0;
  for (int f = 0; f < o.frames; ++f) {
    ThrowIfInterrupted();
    cv::Mat depth, why;
    sensor.Apply(Inputs(r), f, &depth, &why);
    AddReasons(why, &count);
    if (f == 0 && picture) *picture = render::ReasonImage(why);
    for (int y = y0; y <= y1; ++y) {
      const float* z = ideal.ptr<float>(y);
      const uint8_t* w = why.ptr<uint8_t>(y);
      int left = 0, right = ideal.cols - 1;
      while (left < ideal.cols && !(z[left] > 0 && z[left] < mid)) ++left;
      while (right >= 0 && !(z[right] > 0 && z[right] < mid)) --right;
      int k = 0;
      while (left - 1 - k >= 0 && w[left - 1 - k] == shadow) ++k;
      widths.push_back(k);
      for (int x = right + 1; x < ideal.cols; ++x)
        if (w[x] == shadow) row.other_side_clear = false;
      int lost = 0;
      for (int x = right; x >= left && w[x] != 0; --x) ++lost;
      for (int x = right + 1; x < ideal.cols && w[x] != 0; ++x) ++lost;
      clean_sum += lost, clean_zero += lost == 0, ++clean_rows;
    }
  }
  row.width_px = Median(widths);
  double sum = 0, sum2 = 0;
  for (double w : widths) sum += w, sum2 += w * w;
  if (widths.size() > 1)
    row.width_sd_px = std::sqrt(std::max(0.0, (sum2 - sum * sum / widths.size()) / (widths.size() - 1)));
  row.clean_side_mean_px = clean_rows ? clean_sum / clean_rows : 0.0;
  row.clean_side_zero_share = clean_rows ? static_cast<double>(clean_zero) / clean_rows : 0.0;
  reasons->push_back(Reasons("kinect_v1", Format("box %.1f m, wall %.1f m", z_box, z_wall), count));
  return row;
}

// A person of 1.75 m standing with the front of the torso `front_m` before the sensor, facing it.
crowds::AgentSpec FacingPerson(double front_m) {
  constexpr double kTorsoHalfDepth_m = 0.12;
  crowds::AgentSpec a;
  a.id = 1;
  const double x = front_m + kTorsoHalfDepth_m;
  a.path_m = {{x + 0.01, 0.0}, {x, 0.0}};  // a centimetre's walk towards the sensor: it faces it
  a.height_m = 1.75;
  return a;
}

// Share of `mask`'s pixels (CV_8U) that `why` marks invalid.
void CountInvalid(const cv::Mat& why, const cv::Mat& mask, double* invalid, double* total) {
  for (int y = 0; y < why.rows; ++y) {
    const uint8_t* w = why.ptr<uint8_t>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < why.cols; ++x)
      if (m[x]) *total += 1, *invalid += w[x] != 0;
  }
}

void MeasurePersonHoles(double front_m, const SensorCheckOptions& o, std::vector<HoleRow>* rows,
                        std::vector<ReasonRow>* reasons) {
  const crowds::AgentSpec person = FacingPerson(front_m);
  const Render r = RenderScene(DepthModel::kKinectV1, "", o.seed, {person});
  const render::DepthSensor sensor(ModelConfig(DepthModel::kKinectV1, o.seed), r.K);
  const cv::Mat& ideal = r.images.ideal_depth_m;
  cv::Mat body = r.images.agent_index == 0, inside, head(ideal.size(), CV_8U, cv::Scalar(0));
  cv::erode(body, inside, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
  // The head: above 0.87 of the stature (the camera is level at kCameraHeight_m).
  for (int y = 0; y < ideal.rows; ++y)
    for (int x = 0; x < ideal.cols; ++x) {
      const double z_up = kCameraHeight_m - (y - r.K.cy) * ideal.at<float>(y, x) / r.K.fy;
      if (inside.at<uint8_t>(y, x) && z_up > 0.87 * person.height_m) head.at<uint8_t>(y, x) = 1;
    }
  double in_bad = 0, in_total = 0, head_bad = 0, head_total = 0;
  std::vector<double> count(render::kInvalidReasonCount, 0.0);
  for (int f = 0; f < o.frames; ++f) {
    ThrowIfInterrupted();
    cv::Mat depth, why;
    sensor.Apply(Inputs(r), f, &depth, &why);
    AddReasons(why, &count);
    CountInvalid(why, inside, &in_bad, &in_total);
    CountInvalid(why, head, &head_bad, &head_total);
  }
  const std::string scene = Format("person %.1f m", front_m);
  rows->push_back({"kinect_v1", scene, "inside the person", front_m,
                   in_total > 0 ? in_bad / in_total : 0.0, cv::countNonZero(inside)});
  rows->push_back({"kinect_v1", scene, "inside the head", front_m,
                   head_total > 0 ? head_bad / head_total : 0.0, cv::countNonZero(head)});
  reasons->push_back(Reasons("kinect_v1", scene, count));
}

void MeasureCornerHoles(double d, const SensorCheckOptions& o, std::vector<HoleRow>* rows) {
  constexpr int kCorner_px = 64;
  const Render r = RenderScene(DepthModel::kKinectV2, Panel("wall", d, 0.0, 4.0, 3.0), o.seed);
  const render::DepthSensor sensor(ModelConfig(DepthModel::kKinectV2, o.seed), r.K);
  const cv::Mat& ideal = r.images.ideal_depth_m;
  cv::Mat corners(ideal.size(), CV_8U, cv::Scalar(0)), all(ideal.size(), CV_8U, cv::Scalar(1));
  for (const cv::Point& at : {cv::Point(0, 0), cv::Point(ideal.cols - kCorner_px, 0),
                              cv::Point(0, ideal.rows - kCorner_px),
                              cv::Point(ideal.cols - kCorner_px, ideal.rows - kCorner_px)})
    corners(cv::Rect(at.x, at.y, kCorner_px, kCorner_px)).setTo(1);
  double c_bad = 0, c_total = 0, a_bad = 0, a_total = 0;
  for (int f = 0; f < o.frames; ++f) {
    ThrowIfInterrupted();
    cv::Mat depth, why;
    sensor.Apply(Inputs(r), f, &depth, &why);
    CountInvalid(why, corners, &c_bad, &c_total);
    CountInvalid(why, all, &a_bad, &a_total);
  }
  const std::string scene = Format("wall %.1f m", d);
  rows->push_back({"kinect_v2", scene, "64 px corners", d, c_bad / c_total, cv::countNonZero(corners)});
  rows->push_back({"kinect_v2", scene, "whole image", d, a_bad / a_total, cv::countNonZero(all)});
}

}  // namespace

const std::vector<RealHoleFigure>& RealHoleFigures() {
  // The sensor issue's measurements on real frames; five_people: ../shared/data/real-depth.
  static const std::vector<RealHoleFigure> figures{
      {"kinect_v1", "person 0.9 m", "inside the person", 0.0060, 0.0060, ""},
      {"kinect_v1", "person 0.9 m", "inside the head", 0.026, 0.026, ""},
      {"kinect_v1", "person 2.5 m", "inside the person", 0.0005, 0.0053,
       ""},  // five_people, per person
      {"kinect_v2", "wall 1.4 m", "64 px corners", 0.15, 0.33, ""},
      {"kinect_v2", "wall 1.4 m", "whole image", 0.047, 0.047,
       "the real frame's 4.7 % includes a desk before the wall (dark objects, the concave corner's "
       "multipath); a bare wall has neither"},
  };
  return figures;
}

const std::vector<RealFrameFigure>& RealFrameFigures() {
  // The sensor issue's measurements: a Kinect v1 frame of a person's torso at 0.8–1.0 m, a
  // Kinect v2 frame of a wall at 1.4 m.
  static const std::vector<RealFrameFigure> figures{
      {"kinect_v1", 1.0, 0.54, 1.22e-3},
      {"kinect_v2", 1.4, 0.63, 0.0},
  };
  return figures;
}

SensorCheckResult RunSensorCheck(const SensorCheckOptions& o) {
  CB_CHECK(o.frames >= 2, "sensor-check: frames must be >= 2");
  SensorCheckResult r;
  for (DepthModel model : o.models) {
    const double max_m = model == DepthModel::kKinectV2 ? render::KinectV2Config().range.max_m
                                                        : render::KinectV1Config().range.max_m;
    // Walls inside the range (a wall at the limit itself would straddle it).
    for (double d : o.wall_distances_m)
      if (d < max_m) r.noise.push_back(MeasureWall(model, d, 0.0, o, &r.reasons, &r.gl_renderer));
    for (double angle : {30.0, 60.0})
      for (double d : o.turned_distances_m)
        if (d < max_m) r.noise.push_back(MeasureWall(model, d, angle, o, &r.reasons, &r.gl_renderer));
  }
  if (std::find(o.models.begin(), o.models.end(), DepthModel::kKinectV1) != o.models.end())
    for (const auto& [z_box, z_wall] : o.boxes_m)
      r.shadow.push_back(MeasureBox(z_box, z_wall, o, &r.reasons,
                                    r.box_reasons.empty() ? &r.box_reasons : nullptr));
  if (std::find(o.models.begin(), o.models.end(), DepthModel::kKinectV1) != o.models.end())
    for (double d : o.person_distances_m) MeasurePersonHoles(d, o, &r.holes, &r.reasons);
  if (std::find(o.models.begin(), o.models.end(), DepthModel::kKinectV2) != o.models.end())
    MeasureCornerHoles(1.4, o, &r.holes);
  return r;
}

std::string SensorCheckTable(const SensorCheckResult& r) {
  std::ostringstream o;
  o << "Depth noise on a flat wall (central 64 x 64 px; sigma of measured - ideal depth):\n";
  o << Format("%-10s %6s %5s %7s %10s %10s %10s %7s %10s %10s %6s\n", "model", "dist_m", "deg",
              "z_m", "sigma_mm", "axial_mm", "model_mm", "ratio", "step_mm", "model_mm", "valid");
  for (const NoiseRow& n : r.noise)
    o << Format("%-10s %6.2f %5.0f %7.3f %10.2f %10.2f %10.2f %7.3f %10s %10s %6.3f\n",
                n.model.c_str(), n.distance_m, n.angle_deg, n.z_mean_m, 1e3 * n.sigma_m,
                1e3 * n.sigma_axial_m, 1e3 * n.sigma_model_m,
                n.sigma_model_m > 0 ? n.sigma_axial_m / n.sigma_model_m : 0.0,
                n.angle_deg == 0 ? Format("%.2f", 1e3 * n.step_m).c_str() : "-",
                n.angle_deg == 0 ? Format("%.2f", 1e3 * n.step_model_m).c_str() : "-",
                n.valid_share);
  o << "(sigma: each pixel's spread over the frames, every effect on; axial: lateral noise off, "
       "against the model's axial formula; ratio = axial / model)\n";
  o << "\nThe error's shape in one frame (straight-on walls, every effect on):\n";
  o << Format("%-10s %6s %12s %12s %10s %10s\n", "model", "dist_m", "neighbour_r", "patch_rms_mm",
              "patch_r", "fixed_mm");
  for (const NoiseRow& n : r.noise)
    if (n.angle_deg == 0)
      o << Format("%-10s %6.2f %12.3f %12.2f %10.3f %10.2f\n", n.model.c_str(), n.distance_m,
                  n.neighbour_correlation, 1e3 * n.patch_residual_m, n.patch_correlation,
                  1e3 * n.fixed_error_m);
  o << "(neighbour_r: correlation of horizontally neighbouring errors; patch_rms: left on 15 x 15 "
       "px after a plane fit; patch_r: neighbour correlation of that residual, as sensor-compare "
       "measures a real frame; fixed: RMS of each pixel's mean error over the frames)\n";
  o << "\nAgainst real frames (within 25 %):\n";
  for (const RealFrameFigure& real : RealFrameFigures())
    for (const NoiseRow& n : r.noise) {
      if (n.model != real.model || n.angle_deg != 0 || std::abs(n.distance_m - real.distance_m) > 1e-6)
        continue;
      auto verdict = [](double bench, double ref) {
        return std::abs(bench - ref) <= 0.25 * ref ? "pass" : "FAIL";
      };
      o << Format("%-10s %4.1f m  neighbour correlation %.3f (real %.2f) %s\n", n.model.c_str(),
                  n.distance_m, n.neighbour_correlation, real.neighbour_correlation,
                  verdict(n.neighbour_correlation, real.neighbour_correlation));
      if (real.patch_residual_m > 0)
        o << Format("%-10s %4.1f m  15 x 15 px plane residual %.2f mm (real %.2f mm) %s\n",
                    n.model.c_str(), n.distance_m, 1e3 * n.patch_residual_m, 1e3 * real.patch_residual_m,
                    verdict(n.patch_residual_m, real.patch_residual_m));
    }
  if (!r.shadow.empty()) {
    o << "\nProjector shadow left of a box before a wall (Kinect v1, baseline 7.5 cm):\n";
    o << Format("%6s %7s %12s %9s %13s %7s %18s %14s %15s\n", "box_m", "wall_m", "measured_px",
                "sd_px", "predicted_px", "ratio", "right_side_clear", "right_lost_px", "right_none_rows");
    for (const ShadowRow& s : r.shadow)
      o << Format("%6.2f %7.2f %12.1f %9.2f %13.2f %7.3f %18s %14.2f %15.2f\n", s.box_m, s.wall_m,
                  s.width_px, s.width_sd_px, s.predicted_px,
                  s.predicted_px > 0 ? s.width_px / s.predicted_px : 0.0,
                  s.other_side_clear ? "yes" : "NO", s.clean_side_mean_px, s.clean_side_zero_share);
    o << "(predicted: the geometry b f (1/z_box - 1/z_wall); ratio = measured / predicted, real v1 "
         "raw frames 0.60-0.76; sd: the band's spread over rows and frames)\n";
    o << "(right_lost_px: invalid pixels across the box's right edge per row, away from the shadow; "
         "right_none_rows: share of rows with none; real v1 frames: none in 0.68-0.73 of edges)\n";
  }
  if (!r.holes.empty()) {
    o << "\nHoles where the geometry lets the sensor measure (share of the region invalid):\n";
    o << Format("%-10s %-14s %-18s %8s %9s %15s %8s\n", "model", "scene", "region", "pixels",
                "bench", "real", "verdict");
    std::string notes;
    for (const HoleRow& h : r.holes) {
      std::string real = "-", verdict = "-";
      for (const RealHoleFigure& f : RealHoleFigures())
        if (f.model == h.model && f.scene == h.scene && f.region == h.region) {
          real = f.lo == f.hi ? Format("%.4f", f.lo) : Format("%.4f-%.4f", f.lo, f.hi);
          verdict = !f.not_comparable.empty()                              ? "note"
                    : h.share >= 0.75 * f.lo && h.share <= 1.25 * f.hi ? "pass"
                                                                       : "FAIL";
          if (!f.not_comparable.empty()) notes += "(note: " + f.not_comparable + ")\n";
        }
      o << Format("%-10s %-14s %-18s %8d %9.4f %15s %8s\n", h.model.c_str(), h.scene.c_str(),
                  h.region.c_str(), h.pixels, h.share, real.c_str(), verdict.c_str());
    }
    o << "(person: its silhouette less 3 px, facing the sensor; head: above 0.87 of the stature; "
         "pass: within 25 % of the real figure or range; real: a v1 frame of a person at 0.8-1.0 m, "
         "PCL's five_people at 1.8-3.1 m per person, a v2 frame of a wall at 1.4 m)\n"
      << notes;
  }
  o << "\nInvalid pixels per reason (share of the image, all frames):\n";
  o << Format("%-10s %-24s", "model", "scene");
  for (int i = 1; i < render::kInvalidReasonCount; ++i)
    o << Format(" %9.9s", render::InvalidReasonName(static_cast<InvalidReason>(i)));
  o << "\n";
  for (const ReasonRow& row : r.reasons) {
    o << Format("%-10s %-24s", row.model.c_str(), row.scene.c_str());
    for (int i = 1; i < render::kInvalidReasonCount; ++i)
      o << Format(" %9.4f", row.share.at(render::InvalidReasonName(static_cast<InvalidReason>(i))));
    o << "\n";
  }
  return o.str();
}

std::string NoiseCsv(const SensorCheckResult& r) {
  std::ostringstream o;
  o << "model,distance_m,angle_deg,z_mean_m,sigma_m,sigma_axial_m,sigma_model_m,step_m,"
       "step_model_m,valid_share,neighbour_correlation,patch_residual_m,patch_correlation,"
       "fixed_error_m\n";
  for (const NoiseRow& n : r.noise)
    o << Format("%s,%.3f,%.1f,%.6f,%.7f,%.7f,%.7f,%.7f,%.7f,%.5f,%.4f,%.7f,%.4f,%.7f\n", n.model.c_str(),
                n.distance_m, n.angle_deg, n.z_mean_m, n.sigma_m, n.sigma_axial_m, n.sigma_model_m,
                n.step_m, n.step_model_m, n.valid_share, n.neighbour_correlation,
                n.patch_residual_m, n.patch_correlation, n.fixed_error_m);
  return o.str();
}

std::string ShadowCsv(const SensorCheckResult& r) {
  std::ostringstream o;
  o << "box_m,wall_m,width_px,predicted_px,right_side_clear,right_lost_px,right_none_rows\n";
  for (const ShadowRow& s : r.shadow)
    o << Format("%.3f,%.3f,%.1f,%.3f,%d,%.3f,%.4f\n", s.box_m, s.wall_m, s.width_px, s.predicted_px,
                s.other_side_clear ? 1 : 0, s.clean_side_mean_px, s.clean_side_zero_share);
  return o.str();
}

std::string ReasonsCsv(const SensorCheckResult& r) {
  std::ostringstream o;
  o << "model,scene";
  for (int i = 0; i < render::kInvalidReasonCount; ++i)
    o << "," << render::InvalidReasonName(static_cast<InvalidReason>(i));
  o << "\n";
  for (const ReasonRow& row : r.reasons) {
    o << row.model << "," << row.scene;
    for (int i = 0; i < render::kInvalidReasonCount; ++i)
      o << Format(",%.6f", row.share.at(render::InvalidReasonName(static_cast<InvalidReason>(i))));
    o << "\n";
  }
  return o.str();
}

cv::Mat SensorCheckPlot(const SensorCheckResult& r) {
  cv::Mat img(500, 1000, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar v1(200, 90, 20), v2(20, 120, 230), ink(40, 40, 40);  // BGR: blue, orange
  render::DepthSensorConfig c1, c2;
  c2.model = DepthModel::kKinectV2;
  const render::Intrinsics K1 = render::Intrinsics::FromFovy(45.6, 640, 480);
  const render::Intrinsics K2 = render::Intrinsics::FromFovy(60.22, 512, 424);
  const render::DepthSensor s1(c1, K1), s2(c2, K2);
  const Chart sigma{&img, {70, 60, 400, 320}, 0, 5, 0, 60};
  sigma.Axes("axial noise, straight-on wall", "distance (m)", "sigma_z (mm)", 1, 10);
  sigma.Curve([&](double z) { return 1e3 * s1.AxialSigma(z); }, v1);
  sigma.Curve([&](double z) { return 1e3 * s2.AxialSigma(z); }, v2);
  const Chart step{&img, {560, 60, 400, 320}, 0, 5, 0, 80};
  step.Axes("output depth step", "distance (m)", "step (mm)", 1, 10);
  step.Curve([&](double z) { return 1e3 * s1.QuantisationStep(z); }, v1);
  step.Curve([&](double z) { return 1e3 * s2.QuantisationStep(z); }, v2);
  for (const NoiseRow& n : r.noise) {
    if (n.angle_deg != 0 || n.valid_share == 0) continue;
    const cv::Scalar& col = n.model == "kinect_v2" ? v2 : v1;
    sigma.Dot(n.z_mean_m, 1e3 * n.sigma_m, col, false);
    step.Dot(n.z_mean_m, 1e3 * n.step_m, col, false);
  }
  const int ly = 445;
  cv::line(img, {70, ly}, {100, ly}, v1, 2, cv::LINE_AA);
  cv::putText(img, "Kinect v1 model (Nguyen 2012; 1/8 px disparity)", {108, ly + 5},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  cv::line(img, {500, ly}, {530, ly}, v2, 2, cv::LINE_AA);
  cv::putText(img, "Kinect v2 model (Fankhauser 2015; 1 mm)", {538, ly + 5},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  cv::circle(img, {85, ly + 25}, 5, ink, 2, cv::LINE_AA);
  cv::putText(img, "measured on rendered walls (every effect on)", {108, ly + 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  return img;
}

void WriteSensorCheck(const SensorCheckResult& r, const fs::path& out_dir, bool force) {
  WriteStaged(out_dir, force, "sensor-check", [&r](const fs::path& p) {
    WriteFileAtomic(p / "sensor_noise.csv", NoiseCsv(r));
    WriteFileAtomic(p / "sensor_shadow.csv", ShadowCsv(r));
    WriteFileAtomic(p / "sensor_reasons.csv", ReasonsCsv(r));
    WriteFileAtomic(p / "sensor_check.txt", SensorCheckTable(r));
    WritePng(p / "sensor_check.png", SensorCheckPlot(r));
    if (!r.box_reasons.empty()) WritePng(p / "box_reasons.png", r.box_reasons);
  });
}

}  // namespace crowdbench::apps
