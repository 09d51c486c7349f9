#include "apps/train_heads.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "apps/dataset_reader.h"
#include "apps/head_plot.h"
#include "apps/pictures.h"
#include "apps/train.h"
#include "common/error.h"
#include "common/files.h"
#include "common/format.h"
#include "common/interrupt.h"
#include "common/stats.h"
#include "common/stopwatch.h"
#include "perception/ground_plane/ground_plane.h"
#include "perception/head_detector/head_detector.h"

namespace crowdbench::apps {
namespace {

namespace fs = std::filesystem;
namespace hd = perception::head_detector;
using nlohmann::ordered_json;

// The camera-frame cloud of a 16-bit depth PNG (millimetres, 0 = no depth).
pcl::PointCloud<pcl::PointXYZ> CloudOf(const DatasetImage& d) {
  const cv::Mat mm = cv::imread(d.depth.string(), cv::IMREAD_UNCHANGED);
  CB_CHECK(!mm.empty() && mm.type() == CV_16U, "cannot read " << d.depth.string() << " as 16-bit depth (the dataset is incomplete)");
  CB_CHECK(mm.cols == d.width_px && mm.rows == d.height_px,
           d.depth.string() << ": " << mm.cols << " x " << mm.rows << " px where the labels say " << d.width_px << " x "
                            << d.height_px);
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

// An image's heads: those of objects seen enough (taught and scored) and the others.
struct ImageHeads {
  std::vector<Eigen::Vector3d> counted_C, other_C;
  std::vector<const DatasetHead*> counted;
  std::vector<double> counted_visibility;
};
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

bool Near(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& heads, double r_m) {
  return std::any_of(heads.begin(), heads.end(), [&](const Eigen::Vector3d& h) { return (h - p).norm() <= r_m; });
}

// Refuses what must not be replaced: anything but a head_vfh_svm model (or one, without --force).
fs::path PrepareOutput(const HeadTrainCommand& c) {
  std::error_code ec;
  CheckModelOut(
      c.out, c.force,
      [](const fs::path& p) {
        std::ifstream in(p);
        std::string first;
        std::getline(in, first);
        return first == hd::kModelHeader;
      },
      "head_vfh_svm model");
  fs::path dir = c.out;
  dir += ".training";
  if (fs::exists(fs::symlink_status(dir, ec))) {
    CB_CHECK(fs::is_directory(fs::symlink_status(dir, ec)), dir.string() << " exists and is not a training folder");
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      CB_CHECK(n == "report.json" || n == "report.md" || n == "heads.png",
               dir.string() << " holds " << n << ", which training did not write: the folder is not used");
    }
  }
  return dir;  // made when the report is written: a training stopped before leaves nothing
}

void Progress(const HeadTrainCommand& c, const char* what, size_t done, size_t total) {
  if (c.progress) std::fprintf(stderr, "\r%s %zu/%zu", what, done, total);
  if (done == total && c.progress) std::fputc('\n', stderr);
  if (done == total && !c.progress) std::fprintf(stderr, "%s: %zu images\n", what, total);
}

// At most `most` samples: every head candidate, and every k-th other one (k as small as fits).
std::vector<hd::LabelledDescriptor> Capped(std::vector<hd::LabelledDescriptor> all, int most, int positives) {
  const int others = static_cast<int>(all.size()) - positives;
  const int room = std::max(most - positives, 1);
  if (others <= room) return all;
  const int step = (others + room - 1) / room;
  std::vector<hd::LabelledDescriptor> kept;
  int seen = 0;
  for (hd::LabelledDescriptor& d : all)
    if (d.label > 0 || seen++ % step == 0) kept.push_back(std::move(d));
  return kept;
}

struct Samples {
  std::vector<hd::LabelledDescriptor> all;
  int left_out = 0, heads = 0;
};

Samples CutSamples(const std::vector<DatasetImage>& images, const HeadTrainCommand& c, std::vector<double>* ms) {
  Samples s;
  for (size_t i = 0; i < images.size(); ++i) {
    ThrowIfInterrupted();
    const DatasetImage& d = images[i];
    const ImageHeads heads = HeadsOf(d, c.min_visibility);
    s.heads += static_cast<int>(heads.counted_C.size());
    Stopwatch sw;
    const hd::Extraction ex =
        hd::ExtractHeadCandidates(CloudOf(d), perception::ground_plane::UpInCamera(d.X_FC), c.extraction);
    ms->push_back(sw.Lap());
    for (const hd::HeadCandidate& k : ex.candidates) {
      if (Near(k.head_C, heads.counted_C, scoring::kHeadMatchRadius_m)) {
        s.all.push_back({k.vfh, +1, k.head_C});
      } else if (Near(k.head_C, heads.other_C, scoring::kHeadMatchRadius_m)) {
        ++s.left_out;  // a hardly seen head: neither taught as one nor as clutter
      } else {
        s.all.push_back({k.vfh, -1, k.head_C});
      }
    }
    Progress(c, "candidates (train)", i + 1, images.size());
  }
  return s;
}

// The trained detector on the val split, each image its own frame; heads in the camera frame.
scoring::HeadScore ScoreVal(const std::vector<DatasetImage>& images, const hd::HeadSvm& svm,
                            const HeadTrainCommand& c, std::vector<double>* ms, double* candidate_recall) {
  std::vector<scoring::HeadDetection> found;
  std::vector<scoring::HeadLabel> labels;
  int counted = 0, reachable = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    ThrowIfInterrupted();
    const DatasetImage& d = images[i];
    Stopwatch sw;
    const hd::Extraction ex =
        hd::ExtractHeadCandidates(CloudOf(d), perception::ground_plane::UpInCamera(d.X_FC), c.extraction);
    ms->push_back(sw.Lap());
    for (const hd::ScoredHead& h : hd::MergeHeads(hd::ScoreHeads(ex.candidates, svm)))
      found.push_back({static_cast<int>(i), h.candidate.head_C, h.score});
    const ImageHeads heads = HeadsOf(d, c.min_visibility);
    for (size_t k = 0; k < heads.counted.size(); ++k) {
      const DatasetHead& h = *heads.counted[k];
      labels.push_back({static_cast<int>(i), h.head_C, h.pose, h.head_C.norm(), heads.counted_visibility[k],
                        std::numeric_limits<double>::quiet_NaN(), false});
      ++counted;
      reachable += std::any_of(ex.candidates.begin(), ex.candidates.end(), [&](const hd::HeadCandidate& k2) {
        return (k2.head_C - h.head_C).norm() <= scoring::kHeadMatchRadius_m;
      });
    }
    for (const Eigen::Vector3d& h : heads.other_C)
      labels.push_back({static_cast<int>(i), h, "", h.norm(), -1, std::numeric_limits<double>::quiet_NaN(), true});
    Progress(c, "val", i + 1, images.size());
  }
  *candidate_recall = counted ? double(reachable) / counted : 0.0;
  return scoring::ScoreHeads(found, labels);
}

std::string ReportMarkdown(const HeadTrainCommand& c, const HeadTrainSummary& s) {
  std::ostringstream o;
  const scoring::HeadCurve& v = s.val.all;
  o << "# Training report: " << c.out.filename().string() << "\n\n    " << c.command << "\n\n"
    << "Detector head_vfh_svm (seed 002, Sec. III). Dataset " << c.dataset.string() << ", camera " << c.camera
    << ": " << s.train_images << " training images with " << s.train_heads << " heads seen at least "
    << Format("%.0f %%", 100 * c.min_visibility) << "; " << s.positives << " head and " << s.negatives
    << " other candidates (" << s.left_out << " on hardly seen heads left out), of which " << s.negatives_taught
    << " others taught (every k-th, at most " << c.max_samples << " samples in all). RBF SVM, C "
    << Format("%g", s.C) << ", γ " << Format("%g", s.gamma) << " by " << c.svm.k_fold << "-fold cross-validation, "
    << s.support_vectors << " support vectors, " << Format("%.1f", s.training_s) << " s. Candidates: median "
    << Format("%.1f", s.extraction_ms_median) << " ms per image.\n\n"
    << "Val split (" << s.val_images << " images): " << v.labels << " heads; "
    << Format("%.1f %%", 100 * s.candidate_recall) << " of them have a candidate within 0.15 m (the most the SVM "
    << "can find). AP " << (v.ap ? Format("%.3f", *v.ap) : std::string("none")) << "; "
    << (v.eer.point ? Format("EER %.1f %% at score %.3f", 100 * v.eer.point->rate, v.eer.point->score_threshold)
                    : "no EER: " + v.eer.why_none)
    << " (the paper: 87.6 % on KTP, 86.5 % on its own poses).\n\n| pose | heads | recall at the EER | AP |\n|---|---|---|---|\n";
  for (const scoring::HeadGroupScore& g : s.val.by_pose)
    o << "| " << (g.name.empty() ? "-" : g.name) << " | " << g.labels << " | "
      << (g.recall_at_eer ? Format("%.3f", *g.recall_at_eer) : "n/a") << " | "
      << (g.ap ? Format("%.3f", *g.ap) : "n/a") << " |\n";
  o << "\n![precision and recall](heads.png)\n";
  return o.str();
}

void WriteReport(const HeadTrainCommand& c, const fs::path& dir, const HeadTrainSummary& s) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  CB_CHECK(!ec, "cannot create " << dir.string() << ": " << ec.message());
  const ordered_json j = {{"command", c.command},
                          {"model", c.out.string()},
                          {"detector", hd::kModelName},
                          {"dataset", c.dataset.string()},
                          {"camera", c.camera},
                          {"train_images", s.train_images},
                          {"val_images", s.val_images},
                          {"train_heads", s.train_heads},
                          {"positives", s.positives},
                          {"negatives", s.negatives},
                          {"negatives_taught", s.negatives_taught},
                          {"left_out", s.left_out},
                          {"C", s.C},
                          {"gamma", s.gamma},
                          {"k_fold", c.svm.k_fold},
                          {"support_vectors", s.support_vectors},
                          {"training_s", s.training_s},
                          {"extraction_ms_median", s.extraction_ms_median},
                          {"val_candidate_recall", s.candidate_recall},
                          {"val", scoring::HeadScoreJson(s.val, 50)}};
  WriteFileAtomic(dir / "report.json", j.dump(2) + "\n");
  WriteFileAtomic(dir / "report.md", ReportMarkdown(c, s));
  WritePng(dir / "heads.png", DrawHeadCurve("head_vfh_svm on " + c.dataset.filename().string() + " (val)", s.val));
}

}  // namespace

HeadTrainSummary RunHeadTraining(const HeadTrainCommand& command) {
  HeadTrainCommand c = command;
  if (c.camera.empty()) {
    const std::vector<std::string> cameras = DatasetCameras(c.dataset);
    CB_CHECK(cameras.size() == 1, c.dataset.string() << ": " << (cameras.empty() ? "no COCO files in coco/" : "several cameras: choose one with --camera"));
    c.camera = cameras[0];
  }
  std::vector<DatasetImage> train = ReadDatasetSplit(c.dataset, c.camera, "train");
  std::vector<DatasetImage> val = ReadDatasetSplit(c.dataset, c.camera, "val");
  CB_CHECK(!train.empty(), c.dataset.string() << ": the train split of camera " << c.camera << " is empty");
  CB_CHECK(!val.empty(), c.dataset.string() << ": the val split of camera " << c.camera
                                            << " is empty: the model is scored on it (export with --split giving val a share)");
  if (c.max_train_samples > 0 && static_cast<int>(train.size()) > c.max_train_samples) train.resize(c.max_train_samples);
  if (c.max_val_samples > 0 && static_cast<int>(val.size()) > c.max_val_samples) val.resize(c.max_val_samples);
  const fs::path dir = PrepareOutput(c);

  HeadTrainSummary s;
  s.model = c.out;
  s.report_dir = dir;
  s.train_images = static_cast<int>(train.size());
  s.val_images = static_cast<int>(val.size());
  std::vector<double> ms;
  const Samples samples = CutSamples(train, c, &ms);
  s.train_heads = samples.heads;
  s.left_out = samples.left_out;
  for (const hd::LabelledDescriptor& d : samples.all) (d.label > 0 ? s.positives : s.negatives)++;
  CB_CHECK(s.positives >= c.svm.k_fold && s.negatives >= c.svm.k_fold,
           c.dataset.string() << ": the train split gives " << s.positives << " head and " << s.negatives
                              << " other candidates; " << c.svm.k_fold
                              << "-fold cross-validation needs that many of each (export more frames, or people in view)");
  const std::vector<hd::LabelledDescriptor> taught = Capped(samples.all, c.max_samples, s.positives);
  s.negatives_taught = static_cast<int>(taught.size()) - s.positives;
  std::fprintf(stderr, "training the SVM on %d head and %d other candidates (C and gamma on at most %d)\n",
               s.positives, s.negatives_taught, c.svm.max_search_samples);
  Stopwatch sw;
  const hd::HeadSvm svm = hd::HeadSvm::Train(taught, c.svm);
  s.training_s = sw.Lap() / 1000.0;
  s.C = svm.C(), s.gamma = svm.gamma(), s.support_vectors = svm.support_vectors();
  s.val = ScoreVal(val, svm, c, &ms, &s.candidate_recall);
  s.extraction_ms_median = Median(ms);
  svm.Save(c.out);
  WriteReport(c, dir, s);
  return s;
}

std::string HeadTrainSummaryTable(const HeadTrainSummary& s) {
  const scoring::HeadCurve& v = s.val.all;
  std::string out = Format("head_vfh_svm: %s (report: %s/report.md)\n", s.model.string().c_str(), s.report_dir.string().c_str());
  out += Format("train: %d images, %d heads; %d head and %d other candidates; C %g, gamma %g, %d support vectors, %.1f s\n",
                s.train_images, s.train_heads, s.positives, s.negatives, s.C, s.gamma, s.support_vectors, s.training_s);
  out += Format("val:   %d images, %d heads, %.1f%% within 0.15 m of a candidate; AP %s; %s\n", s.val_images, v.labels,
                100 * s.candidate_recall, v.ap ? Format("%.3f", *v.ap).c_str() : "none",
                v.eer.point ? Format("EER %.1f%% at score %.3f", 100 * v.eer.point->rate, v.eer.point->score_threshold).c_str()
                            : ("no EER: " + v.eer.why_none).c_str());
  return out;
}

}  // namespace crowdbench::apps
