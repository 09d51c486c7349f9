#pragma once
// `crowdbench train --detector pcl_people`: the HOG linear SVM of PCL's people detector
// (perception/pcl_people, Munaro & Menegatti, seed 002's ref. [8]) trained on a dataset of
// `crowdbench export`, as PCL's own was trained on people's windows and on windows of anything
// else, with the app's own windows among them.
//
// Each train image's colour and depth become the sensor frame the detector sees; PCL's app
// (without a classifier) cuts its person clusters and their HOG windows. The samples:
//   positive  every cluster whose head estimate lies within 0.15 m of a labelled head (the
//             scoring's rule), cut as the app cuts it; and the window of every person
//             (category 1) seen at least min_box_visibility, from its labelled box
//             (WindowOfBox): the crops PCL's own training set had;
//   negative  every cluster near no head (pillars, benches, parts of walls, two people merged
//             off their heads), and background_windows per image drawn at random (seeded by the
//             image), 15 % to 100 % of the image tall, overlapping no labelled box by more
//             than a fifth of their area;
//   left out  clusters on hardly seen heads (HeadsOf: neither taught nor scored).
// C of the linear SVM by k-fold cross-validation (pcl_people::TrainHogSvm). The model is
// scored on the val split by seed 002's head rule: every cluster of the app scored
// 1/(1+e^−confidence) by the trained SVM (the confidence PCL computes, hog_svm.h), heads at
// TTop lowered by 1/16 of the height (pcl_people.h). MODEL.training/ keeps report.md,
// report.json and heads.png. docs/pcl_people.md.

#include <filesystem>
#include <string>

#include "perception/pcl_people/hog_svm.h"
#include "perception/pcl_people/pcl_people.h"
#include "scoring/head_score.h"

namespace crowdbench::apps {

struct PclPeopleTrainCommand {
  std::filesystem::path dataset;
  std::filesystem::path out;  ///< The model file (PersonClassifier's format).
  std::string camera;         ///< The export camera; empty: the dataset's only one.
  int max_train_samples = 0;  ///< 0: all images; else the first N of the train split.
  int max_val_samples = 0;
  double min_visibility = 0.25;     ///< Heads seen less are neither taught nor scored.
  double min_box_visibility = 0.8;  ///< People whose labelled box gives a positive window.
  int background_windows = 4;       ///< Random negative windows per image.
  /// Samples taught at most: every positive, and every k-th negative.
  int max_samples = 8000;
  perception::pcl_people::PclPeopleConfig detector;  ///< Its voxel and height limits cut the clusters.
  perception::pcl_people::HogSvmTraining svm;
  bool force = false;
  bool progress = false;
  std::string command;
};

struct PclPeopleTrainSummary {
  std::filesystem::path model, report_dir;
  int train_images = 0, val_images = 0, train_heads = 0;
  int cluster_positives = 0, box_positives = 0;         ///< Positive windows: the app's, the labels'.
  int cluster_negatives = 0, background_negatives = 0;  ///< Negative windows.
  int left_out = 0;          ///< Clusters on hardly seen heads.
  int negatives_taught = 0;  ///< Of the negatives, under max_samples.
  double C = 0;
  double frame_ms_median = 0;  ///< Per image, PCL's app up to its clusters (both splits).
  double training_s = 0;
  scoring::HeadScore val;
  /// The share of the val split's counted heads that some cluster's head lies within 0.15 m
  /// of: the most the classifier can find.
  double cluster_recall = 0;
  int val_clusters = 0, val_clusters_on_heads = 0;  ///< Scored clusters; of them within 0.15 m of a counted head.
};

/// @throws Error (one line) for bad input: not a dataset, an empty split, too few windows of
/// either label, a model path that holds something else (or a model, without --force).
PclPeopleTrainSummary RunPclPeopleTraining(const PclPeopleTrainCommand& c);

std::string PclPeopleTrainSummaryTable(const PclPeopleTrainSummary& s);

}  // namespace crowdbench::apps
