#include "apps/dataset_heads.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "apps/head_plot.h"
#include "apps/pictures.h"
#include "common/error.h"
#include "common/files.h"

namespace crowdbench::apps {
namespace {

namespace fs = std::filesystem;

cv::Mat ReadDepthMm(const DatasetImage& d) {
  const cv::Mat mm = cv::imread(d.depth.string(), cv::IMREAD_UNCHANGED);
  CB_CHECK(!mm.empty() && mm.type() == CV_16U, "cannot read " << d.depth.string() << " as 16-bit depth (the dataset is incomplete)");
  CB_CHECK(mm.cols == d.width_px && mm.rows == d.height_px,
           d.depth.string() << ": " << mm.cols << " x " << mm.rows << " px where the labels say " << d.width_px << " x "
                            << d.height_px);
  return mm;
}

}  // namespace

pcl::PointCloud<pcl::PointXYZ> DepthPointsOf(const DatasetImage& d) {
  const cv::Mat mm = ReadDepthMm(d);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  const render::Intrinsics& k = d.intrinsics;
  for (int v = 0; v < mm.rows; ++v)
    for (int u = 0; u < mm.cols; ++u) {
      const uint16_t z_mm = mm.at<uint16_t>(v, u);
      if (z_mm == 0) continue;
      const double z = z_mm * 1e-3;
      cloud.push_back(pcl::PointXYZ(static_cast<float>((u - k.cx) / k.fx * z), static_cast<float>((v - k.cy) / k.fy * z),
                                    static_cast<float>(z)));
    }
  return cloud;
}

render::SensorFrame SensorFrameOf(const DatasetImage& d) {
  render::SensorFrame f;
  f.index = d.frame;
  f.bgr = cv::imread(d.rgb.string(), cv::IMREAD_COLOR);
  CB_CHECK(!f.bgr.empty(), "cannot read " << d.rgb.string() << " as a colour image (the dataset is incomplete)");
  CB_CHECK(f.bgr.cols == d.width_px && f.bgr.rows == d.height_px,
           d.rgb.string() << ": " << f.bgr.cols << " x " << f.bgr.rows << " px where the labels say " << d.width_px
                          << " x " << d.height_px);
  ReadDepthMm(d).convertTo(f.depth_m, CV_32F, 1e-3);
  f.intrinsics = d.intrinsics;
  f.X_WC = f.X_BC = d.X_FC;
  f.cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  render::BuildCloud(f.depth_m, f.bgr, f.intrinsics, f.cloud.get());
  return f;
}

ImageHeads HeadsOf(const DatasetImage& d, double min_visibility) {
  ImageHeads h;
  for (const DatasetObject& o : d.objects)
    for (const DatasetHead& head : o.heads) {
      const bool counted = head.in_image && o.visibility >= min_visibility;
      (counted ? h.counted_C : h.other_C).push_back(head.head_C);
      if (counted) h.counted.push_back(&head), h.counted_visibility.push_back(o.visibility);
    }
  return h;
}

bool NearAny(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& heads, double r_m) {
  return std::any_of(heads.begin(), heads.end(), [&](const Eigen::Vector3d& h) { return (h - p).norm() <= r_m; });
}

std::vector<scoring::HeadLabel> HeadLabelsOf(int frame, const DatasetImage& d, double min_visibility) {
  const ImageHeads heads = HeadsOf(d, min_visibility);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<scoring::HeadLabel> labels;
  for (size_t k = 0; k < heads.counted.size(); ++k) {
    const DatasetHead& h = *heads.counted[k];
    labels.push_back({frame, h.head_C, h.pose, h.head_C.norm(), heads.counted_visibility[k], nan, false});
  }
  for (const Eigen::Vector3d& h : heads.other_C) labels.push_back({frame, h, "", h.norm(), -1, nan, true});
  return labels;
}

TrainingSplits ReadTrainingSplits(const fs::path& dataset, std::string* camera, int max_train, int max_val) {
  if (camera->empty()) {
    const std::vector<std::string> cameras = DatasetCameras(dataset);
    CB_CHECK(cameras.size() == 1, dataset.string() << ": " << (cameras.empty() ? "no COCO files in coco/" : "several cameras: choose one with --camera"));
    *camera = cameras[0];
  }
  TrainingSplits s{ReadDatasetSplit(dataset, *camera, "train"), ReadDatasetSplit(dataset, *camera, "val")};
  CB_CHECK(!s.train.empty(), dataset.string() << ": the train split of camera " << *camera << " is empty");
  CB_CHECK(!s.val.empty(), dataset.string() << ": the val split of camera " << *camera
                                            << " is empty: the model is scored on it (export with --split giving val a share)");
  if (max_train > 0 && static_cast<int>(s.train.size()) > max_train) s.train.resize(max_train);
  if (max_val > 0 && static_cast<int>(s.val.size()) > max_val) s.val.resize(max_val);
  return s;
}

void ShowProgress(bool progress, const char* what, size_t done, size_t total) {
  if (progress) std::fprintf(stderr, "\r%s %zu/%zu", what, done, total);
  if (done == total && progress) std::fputc('\n', stderr);
  if (done == total && !progress) std::fprintf(stderr, "%s: %zu images\n", what, total);
}

void WriteTrainingReport(const fs::path& dir, const TrainingReport& r, const nlohmann::ordered_json& fields,
                         const std::string& markdown, const scoring::HeadScore& val) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  CB_CHECK(!ec, "cannot create " << dir.string() << ": " << ec.message());
  nlohmann::ordered_json j = {{"command", r.command},           {"model", r.model.string()},
                              {"detector", r.detector},         {"dataset", r.dataset.string()},
                              {"camera", r.camera},             {"train_images", r.train_images},
                              {"val_images", r.val_images},     {"train_heads", r.train_heads}};
  for (const auto& [key, value] : fields.items()) j[key] = value;
  j["val"] = scoring::HeadScoreJson(val, 50);
  WriteFileAtomic(dir / "report.json", j.dump(2) + "\n");
  WriteFileAtomic(dir / "report.md", markdown);
  WritePng(dir / "heads.png", DrawHeadCurve(r.detector + " on " + r.dataset.filename().string() + " (val)", val));
}

fs::path TrainingFolder(const fs::path& model, std::initializer_list<const char*> files) {
  std::error_code ec;
  fs::path dir = model;
  dir += ".training";
  if (fs::exists(fs::symlink_status(dir, ec))) {
    CB_CHECK(fs::is_directory(fs::symlink_status(dir, ec)), dir.string() << " exists and is not a training folder");
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      CB_CHECK(std::any_of(files.begin(), files.end(), [&](const char* f) { return n == f; }),
               dir.string() << " holds " << n << ", which training did not write: the folder is not used");
    }
  }
  return dir;
}

}  // namespace crowdbench::apps
