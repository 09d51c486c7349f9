#pragma once
// Reading back a dataset that `crowdbench export` wrote (docs/export.md): one camera's split as
// images with their labels, for training and scoring a detector on it.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "render/intrinsics.h"
#include "sim/ground_truth.h"

namespace crowdbench::apps {

/// A person's head of a labelled object (docs/export.md `heads[]`).
struct DatasetHead {
  Eigen::Vector3d head_C{0, 0, 0};  ///< Head centre, camera frame (m).
  bool in_image = false;
  std::string pose;  ///< The person's pose label (crowds::PoseLabel); empty in older exports.
};

struct DatasetObject {
  int category = 1;  ///< 1..5 in SeedClasses() order.
  sim::BoxPx box;    ///< Visible box, inclusive pixel corners.
  double centroid_depth_m = 0;
  double visibility = -1;  ///< −1: not computed.
  int area_px = 0;         ///< Visible pixels.
  int valid_depth_px = 0;
  int track_id = 0;
  std::vector<DatasetHead> heads;  ///< One per person of the agent.
};

/// Whether a label is VOC "difficult" for seed 001's detectors (neither taught nor scored):
/// less than `min_visibility` of it visible, or its visible box lower than `min_box_height_px`.
/// The Mobility Aids Dataset's annotators labelled the people they could see; the export labels
/// every agent with a visible pixel, so the threshold is the bench's choice (docs/mobility_aids.md).
inline bool IsDifficult(const DatasetObject& o, double min_visibility, int min_box_height_px) {
  return o.visibility < min_visibility || o.box.y1 - o.box.y0 + 1 < min_box_height_px;
}

struct DatasetImage {
  int id = 0;
  std::filesystem::path rgb, depthjet, depth;  ///< Absolute paths.
  int width_px = 0, height_px = 0;
  std::string sequence;
  int frame = 0;
  render::Intrinsics intrinsics;  ///< The sequence's camera (dataset.json).
  /// The camera in the robot's base, whose origin is on the floor (dataset.json X_BC): z up.
  Eigen::Isometry3d X_FC = Eigen::Isometry3d::Identity();
  std::vector<DatasetObject> objects;
};

/// The cameras the dataset has COCO files for (coco/<camera>_<split>.json), sorted.
/// @throws Error when `dir` is not a crowdbench dataset.
std::vector<std::string> DatasetCameras(const std::filesystem::path& dir);

/// The images of `camera`'s `split` (coco/<camera>_<split>.json) of the dataset in `dir`.
/// @throws Error (one line) when `dir` is not a crowdbench dataset, its categories are not seed
/// 001's five classes, the camera or split has no file, or the file breaks the layout.
std::vector<DatasetImage> ReadDatasetSplit(const std::filesystem::path& dir, const std::string& camera,
                                           const std::string& split);

}  // namespace crowdbench::apps
