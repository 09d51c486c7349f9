#include "perception/pcl_people/pcl_people.h"

#include <pcl/console/print.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/people/ground_based_people_detection_app.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "common/error.h"
#include "common/stopwatch.h"
#include "perception/ground_plane/ground_plane.h"
#include "perception/pcl_people/hog_svm.h"

namespace crowdbench::perception::pcl_people {

namespace {

constexpr const char* kName = "pcl_people";
constexpr const char* kModelKey = "perception.pcl_people.model_path";
// PCL's app (people/apps/main_ground_based_people_detection.cpp) and its class's defaults.
constexpr float kMinWidthM = 0.1f, kMaxWidthM = 8.0f;
constexpr float kMaxFovM = 50.f;  // the app's voxel grid keeps z in [0, 50] m

using PointT = pcl::PointXYZRGBA;
using Cluster = pcl::people::PersonCluster<PointT>;

// PCL's app, with its refined floor in view (a protected member there).
class App : public pcl::people::GroundBasedPeopleDetectionApp<PointT> {
 public:
  std::optional<Eigen::Vector4f> RefinedGround() const {
    if (ground_coeffs_transformed_.size() != 4) return std::nullopt;
    return Eigen::Vector4f(ground_coeffs_transformed_.head<4>());
  }
};

pcl::people::PersonClassifier<pcl::RGB> Classifier(const std::string& path) {
  pcl::people::PersonClassifier<pcl::RGB> classifier;
  if (path.empty()) {
    // No model: zero weights, so that the app still forms and counts its clusters.
    classifier.setSVM(kWindowHeight, kWindowWidth, std::vector<float>(kHogLength, 0.f), 0.f);
    return classifier;
  }
  HogSvm svm;
  try {
    svm = ReadHogSvm(path);  // checked here: PCL prints and returns false, or reads past its buffers
  } catch (const Error& e) {
    throw ConfigError(kModelKey, e.what());
  }
  if (!classifier.loadSVMFromFile(path))
    throw ConfigError(kModelKey, OneLine(path + ": PCL's PersonClassifier::loadSVMFromFile refused it"));
  int height = 0, width = 0;
  std::vector<float> weights;
  float offset = 0;
  classifier.getSVM(height, width, weights, offset);
  if (height != svm.window_height || width != svm.window_width || weights != svm.weights ||
      offset != svm.offset)
    throw ConfigError(kModelKey, OneLine(path + ": PCL's PersonClassifier reads it otherwise than "
                                                "its check did (it changed meanwhile?)"));
  return classifier;
}

std::string Metres(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

struct PclPeople::Pcl {
  App app;
  pcl::PointCloud<PointT>::Ptr cloud = std::make_shared<pcl::PointCloud<PointT>>();
  pcl::PointCloud<pcl::PointXYZ>::Ptr valid = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::PointCloud<pcl::PointXYZ> voxels;
};

void PclPeopleConfig::Serialize(config::Archive& a) {
  using config::Closed;
  using config::OpenClosed;
  a.Visit({"model_path",
           "PersonClassifier's HOG SVM file (pcl_people::WriteHogSvm); empty: none, said in health"},
          &model_path);
  a.Visit({"min_confidence",
           "person clusters whose HOG SVM confidence is not above it are dropped (PCL's app: -1.5)"},
          &min_confidence, Closed(-100, 100));
  a.Visit({"voxel_m", "voxel grid leaf of PCL's app and of the floor fit (PCL's default)"},
          &voxel_m, Closed(0.03, 0.3));
  a.Visit({"min_height_m", "lowest person cluster above the floor (PCL's default)"},
          &min_height_m, Closed(0, 3));
  a.Visit({"max_height_m", "highest person cluster above the floor (PCL's default)"},
          &max_height_m, OpenClosed(0, 3));
  a.CheckLess("min_height_m", min_height_m, "max_height_m", max_height_m);
}

double ScoreOfConfidence(double confidence) { return 1.0 / (1.0 + std::exp(-confidence)); }

MethodInfo Info() {
  return Describe<PclPeople, PclPeopleConfig>(
      kName,
      "PCL's ground-based people detector (Munaro & Menegatti, seed 002's ref. [8]): clusters "
      "above the floor, HOG + linear SVM",
      {.head_estimates = true});
}

PclPeople::PclPeople(const PclPeopleConfig& c) : config_(c), pcl_(std::make_unique<Pcl>()) {
  config::ValidateOrThrow(config_);
  // A frame with nothing above the floor is a result here: PCL's app would print an error for
  // it (and "No groundplane update!" for a small floor), as its RANSAC does elsewhere.
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  WarmUpPclHog();
  App& app = pcl_->app;
  app.setClassifier(Classifier(config_.model_path));
  has_model_ = !config_.model_path.empty();
  app.setVoxelSize(static_cast<float>(config_.voxel_m));
  app.setPersonClusterLimits(static_cast<float>(config_.min_height_m),
                             static_cast<float>(config_.max_height_m), kMinWidthM, kMaxWidthM);
}

PclPeople::~PclPeople() = default;

std::string PclPeople::name() const { return kName; }

PerceptionOutput PclPeople::Process(const render::SensorFrame& frame,
                                    const render::SensorFrame* /*previous*/) {
  PerceptionOutput out;
  Stopwatch sw;
  const pcl::PointCloud<pcl::PointXYZRGB>* in = frame.cloud.get();
  if (in == nullptr || in->empty()) {
    out.health.why_nothing = "the frame has no cloud";
    return out;
  }
  if (in->height < 2 || static_cast<size_t>(in->width) * in->height != in->size()) {
    out.health.why_nothing = "the cloud is not organised (PCL's app takes its image from it)";
    return out;
  }
  const render::Intrinsics& in_k = frame.intrinsics;
  if (!(in_k.fx > 0 && in_k.fy > 0 && std::isfinite(in_k.fx) && std::isfinite(in_k.fy) &&
        std::isfinite(in_k.cx) && std::isfinite(in_k.cy))) {
    out.health.why_nothing = "the frame has no intrinsics (PCL's app projects the clusters with them)";
    return out;
  }
  // 1. The organised cloud as PointXYZRGBA (NaN kept); its valid points for the floor fit.
  pcl::PointCloud<PointT>& cloud = *pcl_->cloud;
  cloud.width = in->width;
  cloud.height = in->height;
  cloud.is_dense = false;
  cloud.points.resize(in->size());
  pcl::PointCloud<pcl::PointXYZ>& valid = *pcl_->valid;
  valid.clear();
  for (size_t i = 0; i < in->size(); ++i) {
    const pcl::PointXYZRGB& p = in->points[i];
    PointT& q = cloud.points[i];
    q.x = p.x, q.y = p.y, q.z = p.z;
    q.r = p.r, q.g = p.g, q.b = p.b, q.a = 255;
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.z >= 0 && p.z <= kMaxFovM)
      valid.push_back(pcl::PointXYZ(p.x, p.y, p.z));
  }
  out.counts["points_valid"] = static_cast<int>(valid.size());
  out.stage_ms["convert"] = sw.Lap();
  if (valid.size() < 3) {
    out.health.ground_plane = false;
    out.health.why_nothing = "no valid points in the cloud";
    return out;
  }

  // 2. The floor (RANSAC on the voxelised valid points, vertical from the pose).
  pcl::VoxelGrid<pcl::PointXYZ> voxel;
  const float leaf = static_cast<float>(config_.voxel_m);
  voxel.setLeafSize(leaf, leaf, leaf);
  voxel.setInputCloud(pcl_->valid);
  voxel.filter(pcl_->voxels);
  out.counts["points_voxel"] = static_cast<int>(pcl_->voxels.size());
  out.stage_ms["voxel"] = sw.Lap();
  const Eigen::Vector3d up_C = ground_plane::UpInCamera(frame.X_WC);
  out.health.ground_plane =
      ground_plane::FitOrKeepGroundPlane(pcl_->voxels, up_C, ground_plane::GroundPlaneConfig{}, &last_plane_C_);
  out.stage_ms["ground"] = sw.Lap();
  if (!last_plane_C_) {
    out.health.why_nothing = "no ground plane found";
    return out;
  }

  // 3. PCL's app.
  App& app = pcl_->app;
  Eigen::VectorXf ground = last_plane_C_->cast<float>();
  app.setGround(ground);
  Eigen::Matrix3f k;
  k << static_cast<float>(in_k.fx), 0, static_cast<float>(in_k.cx), 0, static_cast<float>(in_k.fy),
      static_cast<float>(in_k.cy), 0, 0, 1;
  app.setIntrinsics(k);
  app.setInputCloud(pcl_->cloud);
  std::vector<Cluster> clusters;
  const bool computed = app.compute(clusters);
  out.stage_ms["pcl"] = sw.Lap();
  if (!computed) {
    out.health.why_nothing = "PCL's people detector refused the frame";
    return out;
  }
  out.ground_C = *last_plane_C_;
  if (const auto refined = app.RefinedGround(); refined && refined->head<3>().norm() > 0) {
    Eigen::Vector4d plane = refined->cast<double>() / refined->head<3>().cast<double>().norm();
    if (plane.head<3>().dot(up_C) < 0) plane = -plane;
    if (plane.allFinite()) out.ground_C = plane;
  }
  const auto no_ground = app.getNoGroundCloud();
  out.health.points_used = no_ground ? static_cast<int>(no_ground->size()) : 0;
  out.counts["clusters"] = static_cast<int>(clusters.size());

  // 4. The person clusters above min_confidence; all of them, with their windows, in the
  // extension.
  PclPeopleOutput all;
  const auto project = [&k](const Eigen::Vector3f& p) {  // as the app projects them
    Eigen::Vector3f q = k * p;
    q /= q(2);
    return Eigen::Vector2f(q.x(), q.y());
  };
  for (Cluster& c : clusters) {
    const double confidence =
        has_model_ ? c.getPersonConfidence() : std::numeric_limits<double>::quiet_NaN();
    const Eigen::Vector3d bottom_C = c.getTBottom().cast<double>(), top_C = c.getTTop().cast<double>();
    PclCluster& cluster = all.clusters.emplace_back();
    cluster.window = WindowOfProjections(project(c.getTTop()), project(c.getTBottom()),
                                         project(c.getTCenter()));
    cluster.confidence = confidence;
    cluster.p_W = (frame.X_WC * bottom_C).head<2>();
    cluster.head_W = frame.X_WC * Eigen::Vector3d(top_C + (bottom_C - top_C) / 16.0);
    cluster.height_m = c.getHeight();
    cluster.points = c.getNumberPoints();
    if (!has_model_ || !bottom_C.allFinite() || !top_C.allFinite() || !std::isfinite(confidence)) continue;
    Detection d;
    d.p_W = cluster.p_W;
    d.height_m = cluster.height_m;
    d.head_W = cluster.head_W;
    d.score = ScoreOfConfidence(confidence);
    d.points = cluster.points;
    (confidence > config_.min_confidence ? out.detections : out.rejected).push_back(d);
  }
  out.extension = std::move(all);
  out.counts["people"] = static_cast<int>(out.detections.size());
  out.stage_ms["detect"] = sw.Lap();
  const std::string n = std::to_string(clusters.size());
  if (!has_model_) {
    out.health.why_nothing = "no model: perception.pcl_people.model_path is empty, so " + n +
                             " person clusters are unclassified";
  } else if (clusters.empty()) {
    out.health.why_nothing = out.health.points_used == 0
                                 ? "no points above the floor"
                                 : "no cluster of a person's size (PCL's person clusters of " +
                                       Metres(config_.min_height_m) + " to " +
                                       Metres(config_.max_height_m) + " m)";
  } else if (out.detections.empty()) {
    out.health.why_nothing = n + " person clusters, none with a HOG SVM confidence above " +
                             Metres(config_.min_confidence);
  }
  return out;
}

}  // namespace crowdbench::perception::pcl_people
