#pragma once
// The labels of one exported sample and the formats they are written in: COCO detection JSON
// (with the bench's extra fields), the Mobility Aids Dataset's VOC-style YAML, KITTI label text,
// and the DepthJet picture seed 001 feeds its depth detector. Layout: docs/export.md.

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "render/intrinsics.h"
#include "sim/ground_truth.h"

namespace crowdbench::apps {

/// Seed 001's five classes in its detector's order (mobilityaids_detector, `classnames`
/// without the background): COCO category id = index + 1.
const std::vector<std::string>& SeedClasses();

/// COCO's uncompressed run-length encoding of a binary mask: runs in column-major order,
/// alternating 0 and 1, starting with 0 (a leading run of 0 pixels may be empty).
struct Rle {
  int height = 0, width = 0;
  std::vector<int> counts;
};

/// `mask` (CV_8U, non-zero = inside) as COCO RLE.
Rle EncodeRle(const cv::Mat& mask);
/// The mask back (CV_8U, 1 inside).
cv::Mat DecodeRle(const Rle& rle);

struct HeadLabel {
  Eigen::Vector3d head_C{0, 0, 0};  ///< Head centre in the camera frame (m).
  Eigen::Vector2d uv_px{0, 0};      ///< Its pixel (valid when in_image).
  bool in_image = false;            ///< In front of the camera and inside the image.
  std::string pose;                 ///< The person's pose label (sim::PersonTruth::pose).
};

/// One agent the camera sees (at least one visible pixel).
struct ObjectLabel {
  int track_id = 0;   ///< The agent's id: the same in every frame of a sequence.
  int group_id = -1;  ///< The motion model's group; -1 alone.
  std::string category;  ///< One of SeedClasses().
  std::string kind;      ///< The bench's agent kind (person, child, standing, wheelchair, …).
  sim::BoxPx box;         ///< Visible pixels' box (inclusive corners).
  sim::BoxPx amodal_box;  ///< The whole silhouette's, not clipped to the image; empty if unknown.
  int visible_px = 0, silhouette_px = 0, valid_depth_px = 0;
  double visibility = 0;  ///< visible / silhouette pixels; -1 when not computed.
  bool truncated = false;
  /// Share of the silhouette outside the image (1 − unoccluded / silhouette pixels); 0 unknown.
  double truncation = 0;
  Eigen::Vector3d centroid_C{0, 0, 0};  ///< Whole body's centroid in the camera frame (m).
  double centroid_depth_m = 0;          ///< Its z: the Mobility Aids Dataset's depth label.
  Eigen::Vector3d visible_centroid_C{0, 0, 0};  ///< Mean of the visible surface points.
  std::vector<HeadLabel> heads;  ///< One per person (a push_wheelchair has two).
  Rle mask;                      ///< The visible pixels.
};

struct SampleLabels {
  int frame = 0;  ///< Frame index in the sequence.
  double t_s = 0;
  std::string stem;  ///< File name without extension, the same in every image folder.
  int width_px = 0, height_px = 0;
  sim::RobotTruth robot;
  std::vector<ObjectLabel> objects;
};

/// The labels of one frame in the camera whose true pose is X_WC: every agent with a visible
/// pixel, its mask from `agent_index` (TruthImages::agent_index).
SampleLabels LabelSample(const sim::TruthFrame& truth, const cv::Mat& agent_index,
                         const render::Intrinsics& k, const Eigen::Isometry3d& X_WC,
                         const std::string& stem);

nlohmann::ordered_json ToJson(const SampleLabels& s);
SampleLabels SampleFromJson(const nlohmann::json& j);

/// The Mobility Aids Dataset's annotation of one image (VOC-style YAML: annotation.size,
/// filename, object[].name, object[].bndbox{xmin, ymin, xmax, ymax, depth}).
std::string MobilityAidsYaml(const SampleLabels& s, const std::string& filename);

/// KITTI object label lines: type, truncated, occluded (0 fully visible … 3 unknown), alpha,
/// bbox (left top right bottom, px), dimensions and location (-1: not given), rotation_y, score.
std::string KittiLabels(const SampleLabels& s);

}  // namespace crowdbench::apps
