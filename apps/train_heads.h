#pragma once
// `crowdbench train --detector head_vfh_svm`: seed 002's head classifier (Sec. III-F) trained on
// a dataset of `crowdbench export`. Every head candidate of the train split's depth images
// (perception/head_detector: voxels, ground, clusters, slices, PCA crops, VFH) is a sample:
// positive when it lies within 0.15 m of a labelled head (the paper's true-positive distance),
// negative otherwise. The RBF SVM's C and γ come from k-fold cross-validation; the model is
// scored on the val split by seed 002's head rule (scoring/head_score.h: EER, AP, per pose).
// MODEL.training/ keeps the report (report.md, report.json, heads.png). docs/head_detector.md.

#include <filesystem>
#include <string>

#include "perception/head_detector/extraction.h"
#include "perception/head_detector/head_svm.h"
#include "scoring/head_score.h"

namespace crowdbench::apps {

struct HeadTrainCommand {
  std::filesystem::path dataset;
  std::filesystem::path out;  ///< The model file.
  std::string camera;         ///< The export camera; empty: the dataset's only one.
  int max_train_samples = 0;  ///< 0: all images; else the first N of the train split.
  int max_val_samples = 0;
  /// Heads of objects seen less than this share are neither taught as heads nor scored (a
  /// candidate on one is not a negative either): the scoring's min_visibility.
  double min_visibility = 0.25;
  /// Samples taught at most: every head candidate, and every k-th other one (an SVM's training
  /// grows faster than linearly with its samples).
  int max_samples = 8000;
  perception::head_detector::ExtractionConfig extraction;
  perception::head_detector::SvmTraining svm;
  bool force = false;
  bool progress = false;
  std::string command;
};

struct HeadTrainSummary {
  std::filesystem::path model, report_dir;
  int train_images = 0, val_images = 0;
  int positives = 0, negatives = 0, left_out = 0;  ///< Candidates: heads, others, on hardly seen heads.
  int negatives_taught = 0;                        ///< Of the others, under max_samples.
  int train_heads = 0;  ///< Labelled heads taught (seen enough).
  double C = 0, gamma = 0;
  int support_vectors = 0;
  double extraction_ms_median = 0;  ///< Per image, the candidates (both splits).
  double training_s = 0;            ///< The SVM's cross-validated training.
  scoring::HeadScore val;           ///< The trained detector on the val split.
  /// The share of the val split's counted heads that some candidate lies within 0.15 m of:
  /// the most the SVM can find.
  double candidate_recall = 0;
};

/// @throws Error (one line) for bad input: not a dataset, an empty split, a split without heads
/// or without candidates of either label, a model path that holds something else (or a model,
/// without --force).
HeadTrainSummary RunHeadTraining(const HeadTrainCommand& c);

std::string HeadTrainSummaryTable(const HeadTrainSummary& s);

}  // namespace crowdbench::apps
