#include "apps/train_heads.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/dataset_heads.h"
#include "apps/dataset_reader.h"
#include "apps/train.h"
#include "common/error.h"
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

// Refuses what must not be replaced: anything but a head_vfh_svm model (or one, without --force).
fs::path PrepareOutput(const HeadTrainCommand& c) {
  CheckModelOut(
      c.out, c.force,
      [](const fs::path& p) {
        std::ifstream in(p);
        std::string first;
        std::getline(in, first);
        return first == hd::kModelHeader;
      },
      "head_vfh_svm model");
  const fs::path dir = TrainingFolder(c.out, {"report.json", "report.md", "heads.png"});
  return dir;  // made when the report is written: a training stopped before leaves nothing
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
        hd::ExtractHeadCandidates(DepthPointsOf(d), perception::ground_plane::UpInCamera(d.X_FC), c.extraction);
    ms->push_back(sw.Lap());
    for (const hd::HeadCandidate& k : ex.candidates) {
      if (NearAny(k.head_C, heads.counted_C, scoring::kHeadMatchRadius_m)) {
        s.all.push_back({k.vfh, +1, k.head_C});
      } else if (NearAny(k.head_C, heads.other_C, scoring::kHeadMatchRadius_m)) {
        ++s.left_out;  // a hardly seen head: neither taught as one nor as clutter
      } else {
        s.all.push_back({k.vfh, -1, k.head_C});
      }
    }
    ShowProgress(c.progress, "candidates (train)", i + 1, images.size());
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
        hd::ExtractHeadCandidates(DepthPointsOf(d), perception::ground_plane::UpInCamera(d.X_FC), c.extraction);
    ms->push_back(sw.Lap());
    for (const hd::ScoredHead& h : hd::MergeHeads(hd::ScoreHeads(ex.candidates, svm)))
      found.push_back({static_cast<int>(i), h.candidate.head_C, h.score});
    for (const scoring::HeadLabel& l : HeadLabelsOf(static_cast<int>(i), d, c.min_visibility)) {
      labels.push_back(l);
      if (l.ignore) continue;
      ++counted;
      reachable += std::any_of(ex.candidates.begin(), ex.candidates.end(), [&](const hd::HeadCandidate& k) {
        return (k.head_C - l.head_W).norm() <= scoring::kHeadMatchRadius_m;
      });
    }
    ShowProgress(c.progress, "val", i + 1, images.size());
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
  const TrainingReport r{c.command, hd::kModelName, c.camera, c.out, c.dataset, s.train_images, s.val_images, s.train_heads};
  const ordered_json fields = {{"positives", s.positives},
                               {"negatives", s.negatives},
                               {"negatives_taught", s.negatives_taught},
                               {"left_out", s.left_out},
                               {"C", s.C},
                               {"gamma", s.gamma},
                               {"k_fold", c.svm.k_fold},
                               {"support_vectors", s.support_vectors},
                               {"training_s", s.training_s},
                               {"extraction_ms_median", s.extraction_ms_median},
                               {"val_candidate_recall", s.candidate_recall}};
  WriteTrainingReport(dir, r, fields, ReportMarkdown(c, s), s.val);
}

}  // namespace

HeadTrainSummary RunHeadTraining(const HeadTrainCommand& command) {
  HeadTrainCommand c = command;
  TrainingSplits splits = ReadTrainingSplits(c.dataset, &c.camera, c.max_train_samples, c.max_val_samples);
  const std::vector<DatasetImage>& train = splits.train;
  const std::vector<DatasetImage>& val = splits.val;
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
  const std::vector<hd::LabelledDescriptor> taught = CappedSamples(samples.all, c.max_samples, s.positives);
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
