#include "apps/train_pcl_people.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "apps/dataset_heads.h"
#include "apps/dataset_reader.h"
#include "apps/train.h"
#include "common/error.h"
#include "common/format.h"
#include "common/interrupt.h"
#include "common/stats.h"
#include "common/stopwatch.h"

namespace crowdbench::apps {
namespace {

namespace fs = std::filesystem;
namespace pp = perception::pcl_people;
using nlohmann::ordered_json;

constexpr const char* kDetector = "pcl_people";

bool IsHogSvmFile(const fs::path& p) {
  try {
    pp::ReadHogSvm(p);
    return true;
  } catch (const Error&) {
    return false;
  }
}

// What PCL's app (without a classifier) makes of one image: its frame and its person clusters.
struct ImageClusters {
  render::SensorFrame frame;
  std::vector<pp::PclCluster> clusters;
};
ImageClusters ClustersOf(const DatasetImage& d, const PclPeopleTrainCommand& c, std::vector<double>* ms) {
  ImageClusters r;
  r.frame = SensorFrameOf(d);
  pp::PclPeopleConfig config = c.detector;
  config.model_path.clear();
  pp::PclPeople app(config);  // one per image: no floor is carried over between images
  Stopwatch sw;
  const perception::PerceptionOutput out = app.Process(r.frame, nullptr);
  ms->push_back(sw.Lap());
  if (const auto* all = std::any_cast<pp::PclPeopleOutput>(&out.extension)) r.clusters = all->clusters;
  return r;
}

double OverlapShare(const pp::CropRect& r, const sim::BoxPx& b) {
  const int w = std::min(r.x + r.width, b.x1 + 1) - std::max(r.x, b.x0);
  const int h = std::min(r.y + r.height, b.y1 + 1) - std::max(r.y, b.y0);
  return w > 0 && h > 0 ? double(w) * h / (double(r.width) * r.height) : 0.0;
}

// Up to `n` windows inside the image, each overlapping every labelled box by at most a fifth.
std::vector<pp::PersonWindow> BackgroundWindows(const DatasetImage& d, int n) {
  std::mt19937 rng(static_cast<uint32_t>(d.id) * 2654435761u + 1u);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  std::vector<pp::PersonWindow> windows;
  for (int tries = 0; tries < 20 * n && static_cast<int>(windows.size()) < n; ++tries) {
    pp::PersonWindow w;
    w.height_px = d.height_px * (0.15f + 0.85f * unit(rng));
    w.xc_px = unit(rng) * (d.width_px - 1);
    w.yc_px = unit(rng) * (d.height_px - 1);
    const pp::CropRect r = pp::CropOf(w);
    if (r.height <= 0 || r.width <= 0) continue;
    if (std::all_of(d.objects.begin(), d.objects.end(),
                    [&](const DatasetObject& o) { return OverlapShare(r, o.box) <= 0.2; }))
      windows.push_back(w);
  }
  return windows;
}

struct Samples {
  std::vector<pp::HogSample> all;
  int cluster_pos = 0, box_pos = 0, cluster_neg = 0, background_neg = 0, left_out = 0, heads = 0;
};

void Add(Samples* s, pp::HogDescriptor descriptor, int label, int* count) {
  if (descriptor.empty()) return;  // a window PCL cannot cut either
  s->all.push_back({std::move(descriptor), label});
  ++*count;
}

Samples CutSamples(const std::vector<DatasetImage>& images, const PclPeopleTrainCommand& c, std::vector<double>* ms) {
  Samples s;
  for (size_t i = 0; i < images.size(); ++i) {
    ThrowIfInterrupted();
    const DatasetImage& d = images[i];
    const ImageHeads heads = HeadsOf(d, c.min_visibility);
    s.heads += static_cast<int>(heads.counted_C.size());
    const ImageClusters ic = ClustersOf(d, c, ms);
    const cv::Mat& bgr = ic.frame.bgr;
    for (const pp::PclCluster& k : ic.clusters) {
      const Eigen::Vector3d in_C = ic.frame.X_WC.inverse() * k.head_W;  // heads are labelled in C
      if (NearAny(in_C, heads.counted_C, scoring::kHeadMatchRadius_m))
        Add(&s, pp::ComputeHog(bgr, k.window), +1, &s.cluster_pos);
      else if (NearAny(in_C, heads.other_C, scoring::kHeadMatchRadius_m))
        ++s.left_out;
      else
        Add(&s, pp::ComputeHog(bgr, k.window), -1, &s.cluster_neg);
    }
    for (const DatasetObject& o : d.objects)
      if (o.category == 1 && o.heads.size() == 1 && o.visibility >= c.min_box_visibility && !o.box.empty())
        Add(&s, pp::ComputeHog(bgr, pp::WindowOfBox({o.box.x0, o.box.y0, o.box.x1, o.box.y1})), +1, &s.box_pos);
    for (const pp::PersonWindow& w : BackgroundWindows(d, c.background_windows))
      Add(&s, pp::ComputeHog(bgr, w), -1, &s.background_neg);
    ShowProgress(c.progress, "windows (train)", i + 1, images.size());
  }
  return s;
}

scoring::HeadScore ScoreVal(const std::vector<DatasetImage>& images, const pp::HogSvm& svm,
                            const PclPeopleTrainCommand& c, std::vector<double>* ms, PclPeopleTrainSummary* s) {
  std::vector<scoring::HeadDetection> found;
  std::vector<scoring::HeadLabel> labels;
  int counted = 0, reachable = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    ThrowIfInterrupted();
    const DatasetImage& d = images[i];
    const ImageClusters ic = ClustersOf(d, c, ms);
    std::vector<Eigen::Vector3d> heads_C;
    for (const pp::PclCluster& k : ic.clusters) {
      const pp::HogDescriptor hog = pp::ComputeHog(ic.frame.bgr, k.window);
      if (hog.empty()) continue;
      heads_C.push_back(ic.frame.X_WC.inverse() * k.head_W);
      found.push_back({static_cast<int>(i), heads_C.back(), pp::ScoreOfConfidence(svm.Confidence(hog))});
    }
    std::vector<Eigen::Vector3d> counted_C;
    for (const scoring::HeadLabel& l : HeadLabelsOf(static_cast<int>(i), d, c.min_visibility)) {
      labels.push_back(l);
      if (l.ignore) continue;
      ++counted;
      counted_C.push_back(l.head_W);
      reachable += NearAny(l.head_W, heads_C, scoring::kHeadMatchRadius_m);
    }
    s->val_clusters += static_cast<int>(heads_C.size());
    for (const Eigen::Vector3d& h : heads_C) s->val_clusters_on_heads += NearAny(h, counted_C, scoring::kHeadMatchRadius_m);
    ShowProgress(c.progress, "val", i + 1, images.size());
  }
  s->cluster_recall = counted ? double(reachable) / counted : 0.0;
  return scoring::ScoreHeads(found, labels);
}

std::string ReportMarkdown(const PclPeopleTrainCommand& c, const PclPeopleTrainSummary& s) {
  std::ostringstream o;
  const scoring::HeadCurve& v = s.val.all;
  o << "# Training report: " << c.out.filename().string() << "\n\n    " << c.command << "\n\n"
    << "Detector pcl_people (PCL's ground-based people detector, Munaro & Menegatti; seed 002's ref. [8]), "
    << "its HOG linear SVM. Dataset " << c.dataset.string() << ", camera " << c.camera << ": " << s.train_images
    << " training images with " << s.train_heads << " heads seen at least " << Format("%.0f %%", 100 * c.min_visibility)
    << ". Windows: " << s.cluster_positives << " of the app's clusters on a head and " << s.box_positives
    << " labelled people seen at least " << Format("%.0f %%", 100 * c.min_box_visibility) << " (positive); "
    << s.cluster_negatives << " clusters near no head and " << s.background_negatives
    << " random background windows (negative), of which " << s.negatives_taught << " taught (at most "
    << c.max_samples << " samples in all); " << s.left_out << " clusters on hardly seen heads left out. Linear SVM, C "
    << Format("%g", s.C) << " by " << c.svm.k_fold << "-fold cross-validation, " << Format("%.1f", s.training_s)
    << " s. PCL's app up to its clusters: median " << Format("%.1f", s.frame_ms_median) << " ms per image.\n\n"
    << "Val split (" << s.val_images << " images): " << v.labels << " heads; "
    << Format("%.1f %%", 100 * s.cluster_recall) << " of them have a cluster head within 0.15 m (the most the SVM "
    << "can find; the app keeps clusters " << c.detector.min_height_m << " to " << c.detector.max_height_m
    << " m tall). AP " << (v.ap ? Format("%.3f", *v.ap) : std::string("none")) << "; "
    << (v.eer.point ? Format("EER %.1f %% at score %.3f", 100 * v.eer.point->rate, v.eer.point->score_threshold)
                    : "no EER: " + v.eer.why_none)
    << ".\n\n| pose | heads | recall at the EER | AP |\n|---|---|---|---|\n";
  for (const scoring::HeadGroupScore& g : s.val.by_pose)
    o << "| " << (g.name.empty() ? "-" : g.name) << " | " << g.labels << " | "
      << (g.recall_at_eer ? Format("%.3f", *g.recall_at_eer) : "n/a") << " | "
      << (g.ap ? Format("%.3f", *g.ap) : "n/a") << " |\n";
  o << "\n![precision and recall](heads.png)\n";
  return o.str();
}

void WriteReport(const PclPeopleTrainCommand& c, const fs::path& dir, const PclPeopleTrainSummary& s) {
  const TrainingReport r{c.command, kDetector, c.camera, c.out, c.dataset, s.train_images, s.val_images, s.train_heads};
  const ordered_json fields = {{"cluster_positives", s.cluster_positives},
                               {"box_positives", s.box_positives},
                               {"cluster_negatives", s.cluster_negatives},
                               {"background_negatives", s.background_negatives},
                               {"negatives_taught", s.negatives_taught},
                               {"left_out", s.left_out},
                               {"C", s.C},
                               {"k_fold", c.svm.k_fold},
                               {"training_s", s.training_s},
                               {"frame_ms_median", s.frame_ms_median},
                               {"val_cluster_recall", s.cluster_recall},
                               {"val_clusters", s.val_clusters},
                               {"val_clusters_on_heads", s.val_clusters_on_heads}};
  WriteTrainingReport(dir, r, fields, ReportMarkdown(c, s), s.val);
}

}  // namespace

PclPeopleTrainSummary RunPclPeopleTraining(const PclPeopleTrainCommand& command) {
  PclPeopleTrainCommand c = command;
  TrainingSplits splits = ReadTrainingSplits(c.dataset, &c.camera, c.max_train_samples, c.max_val_samples);
  const std::vector<DatasetImage>& train = splits.train;
  const std::vector<DatasetImage>& val = splits.val;
  CheckModelOut(c.out, c.force, IsHogSvmFile, "pcl_people HOG SVM");
  const fs::path dir = TrainingFolder(c.out, {"report.json", "report.md", "heads.png"});

  PclPeopleTrainSummary s;
  s.model = c.out;
  s.report_dir = dir;
  s.train_images = static_cast<int>(train.size());
  s.val_images = static_cast<int>(val.size());
  std::vector<double> ms;
  Samples samples = CutSamples(train, c, &ms);
  s.train_heads = samples.heads;
  s.cluster_positives = samples.cluster_pos, s.box_positives = samples.box_pos;
  s.cluster_negatives = samples.cluster_neg, s.background_negatives = samples.background_neg;
  s.left_out = samples.left_out;
  const int positives = s.cluster_positives + s.box_positives;
  const int negatives = s.cluster_negatives + s.background_negatives;
  CB_CHECK(positives >= c.svm.k_fold && negatives >= c.svm.k_fold,
           c.dataset.string() << ": the train split gives " << positives << " person and " << negatives
                              << " other windows; " << c.svm.k_fold
                              << "-fold cross-validation needs that many of each (export more frames, or people in view)");
  const std::vector<pp::HogSample> taught = CappedSamples(std::move(samples.all), c.max_samples, positives);
  s.negatives_taught = static_cast<int>(taught.size()) - positives;
  std::fprintf(stderr, "training the linear SVM on %d person and %d other windows (C on at most %d)\n", positives,
               s.negatives_taught, c.svm.max_search_samples);
  Stopwatch sw;
  const pp::HogSvm svm = pp::TrainHogSvm(taught, c.svm);
  s.training_s = sw.Lap() / 1000.0;
  s.C = svm.c;
  s.val = ScoreVal(val, svm, c, &ms, &s);
  s.frame_ms_median = Median(ms);
  pp::WriteHogSvm(c.out, svm);
  WriteReport(c, dir, s);
  return s;
}

std::string PclPeopleTrainSummaryTable(const PclPeopleTrainSummary& s) {
  const scoring::HeadCurve& v = s.val.all;
  std::string out = Format("pcl_people: %s (report: %s/report.md)\n", s.model.string().c_str(), s.report_dir.string().c_str());
  out += Format("train: %d images, %d heads; windows: %d + %d person, %d + %d other (clusters + %s); C %g, %.1f s\n",
                s.train_images, s.train_heads, s.cluster_positives, s.box_positives, s.cluster_negatives,
                s.background_negatives, "labels/background", s.C, s.training_s);
  out += Format("val:   %d images, %d heads, %.1f%% within 0.15 m of a cluster; AP %s; %s\n", s.val_images, v.labels,
                100 * s.cluster_recall, v.ap ? Format("%.3f", *v.ap).c_str() : "none",
                v.eer.point ? Format("EER %.1f%% at score %.3f", 100 * v.eer.point->rate, v.eer.point->score_threshold).c_str()
                            : ("no EER: " + v.eer.why_none).c_str());
  return out;
}

}  // namespace crowdbench::apps
