#pragma once
// `crowdbench train`: one of seed 001's two detectors trained on a dataset of `crowdbench export`:
// its own learned detector (--detector aid_net, perception/aid_net) or its prior pipeline's crop
// classifier (--detector proposal_net: perception/depth_proposals, perception/proposal_net). From
// the train split, scored on its val split after every epoch (VOC AP at
// IoU 0.5 per class and the distance AP at 0.5 m). Seeded and resumable: MODEL.training/ keeps
// the plan, a checkpoint and the report; the same command goes on from the checkpoint and ends
// with the same weights as a run that was never stopped. docs/mobility_aids.md.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "perception/aid_net/training.h"

namespace crowdbench::apps {

struct TrainCommand {
  std::filesystem::path dataset;
  std::filesystem::path out;          ///< The model file.
  std::string detector = "aid_net";   ///< aid_net or proposal_net
  std::string modality = "depth";     ///< depth: the DepthJet image; rgb: the colour image.
  std::string camera;                 ///< The export camera trained on; empty: the dataset's only one.
  /// train.batch 0: the detector's default (aid_net 8 images, proposal_net 64 crops).
  perception::aid_net::TrainOptions train{.batch = 0};
  int input_width_px = 320;           ///< aid_net: the network's input width.
  int crop_px = 48;                   ///< proposal_net: the side of the square crop it classifies.
  int channels = 16;
  int threads = 2;                    ///< Torch's intra-op threads (the result depends on them).
  int max_train_samples = 0;          ///< 0: all; else the first N of the train split.
  int max_val_samples = 0;
  /// Labels that are taught (others are VOC "difficult": neither taught nor scored): at least
  /// this visible share and this visible box height at the dataset's resolution.
  double min_visibility = 0.3;
  int min_box_height_px = 24;
  int checkpoint_every_steps = 200;
  bool force = false;
  bool progress = false;
  std::string command;
};

struct EpochRecord {
  int epoch = 0;  ///< 1-based
  std::vector<double> loss;              ///< Mean over the epoch's steps, per TrainSummary::loss_names.
  double val_map = 0, val_map_05m = 0;   ///< mAP at IoU 0.5; with the depth within 0.5 m.
  std::vector<double> val_ap;            ///< Per class.
  std::vector<int> val_labels;           ///< Per class.
  double seconds = 0;                    ///< Of this epoch's steps.
};

struct TrainSummary {
  std::filesystem::path model, report_dir;
  int train_images = 0, val_images = 0, taught_boxes = 0, ignored_boxes = 0;
  int foreground_crops = 0, background_crops = 0;  ///< proposal_net's training crops.
  double proposals_per_image = 0;   ///< proposal_net, over train and val.
  double proposal_recall = -1;      ///< proposal_net: share of the taught labels a proposal overlaps (IoU ≥ 0.5).
  int steps = 0, resumed_from_step = 0;
  /// Val detections matched to a label of their own class, from which the tracker's R is
  /// estimated (at least kMinPairsForR; else the model carries none and the tracker its default).
  int tracker_pairs = 0;
  static constexpr int kMinPairsForR = 10;
  /// The loss's parts: "total" first, then aid_net's heatmap, offset, size, depth or
  /// proposal_net's class, box.
  std::vector<std::string> loss_names;
  std::vector<double> class_weights;  ///< The heat map's, per class (--class-balance).
  /// The val mAP of the seeded initial weights, before any step: the chance level to beat.
  EpochRecord untrained;
  double training_s = 0;
  std::vector<EpochRecord> epochs;
};

/// @throws Error (one line) for bad input: not a dataset, no classes, an empty split, a model
/// path that holds something else; Interrupted (the checkpoint kept for the next run).
TrainSummary RunTraining(const TrainCommand& c);

/// A training's --out: a file name in a folder that exists. A file already there is replaced
/// only when `is_model` says it is a `kind` ("crowdbench model"), and only with `force`.
/// @throws Error (one line).
void CheckModelOut(const std::filesystem::path& out, bool force,
                   const std::function<bool(const std::filesystem::path&)>& is_model, const std::string& kind);

std::string TrainSummaryTable(const TrainSummary& s);

}  // namespace crowdbench::apps
