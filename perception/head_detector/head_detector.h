#pragma once
// Seed 002's pose-invariant people detector (Hacinecipoglu et al., Sec. III) as a method:
// head candidates (extraction.h: voxel grid, ground, clusters, slices, iterative PCA crops,
// VFH), the RBF SVM of a model file (head_svm.h), then the merge of heads found twice by
// overlapping slices (Sec. III-F). One detection per head:
//   p_W      the floor point below the head centre (along the floor's normal), world frame;
//   head_W   the head centre (the head section's centroid), world frame;
//   height_m the head centre's height above the floor;
//   score    1 / (1 + e^−margin) of the SVM's decision value (0.5 at its boundary);
//   points   the head section's voxels.
// Without a model file (model_path empty) the method runs the extraction, reports its stages
// and says in health.why_nothing that it has no classifier; a model_path that cannot be loaded
// throws at construction (ConfigError naming the key, one line naming the file).
//
// Where the paper is read rather than followed word for word:
//   - "vertical axis of the optical frame" (III-E): the world's vertical in the camera frame
//     (the robot's pose gives it), which is the optical frame's −y for a level camera; slices
//     run along the camera's x made horizontal (III-D: "starting from left-most point").
//   - the crops' width is measured across the view (x of the aligned frame), centred on the
//     centroid; heights "referenced from the centroid" run from it upwards.
//   - classification: OpenCV's C-SVC with an RBF kernel, C and γ cross-validated (trainAuto), and
//     a fixed logistic of the decision value as score instead of LIBSVM's fitted sigmoid.
//   - the merge's "overlap more than 50 % in projected area to ground plane [19]": intersection
//     over union of the floor boxes, ref. [19] taken to be PASCAL VOC's measure.
//   - not in the paper: max_range_m, min_section_points, normal_radius_m (extraction.h).

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "common/config.h"
#include "perception/head_detector/extraction.h"
#include "perception/head_detector/head_svm.h"
#include "perception/method.h"
#include "perception/registry.h"

namespace crowdbench::perception::head_detector {

struct HeadDetectorConfig {
  /// The model file of HeadSvm::Save (relative paths: from the current folder); empty: none.
  std::string model_path;
  ExtractionConfig extraction;  ///< Its keys sit at this level.
  double min_score = 0.5;       ///< Below it: no detection, only PerceptionOutput::rejected (0.5: the SVM's decision).
  double merge_overlap = 0.5;   ///< Sec. III-F: merged above 50 % overlap on the floor.
  void Serialize(config::Archive& a);
};

/// A candidate with the SVM's verdict.
struct ScoredHead {
  HeadCandidate candidate;
  double margin = 0;  ///< The SVM's decision value, > 0 a head.
  double score = 0;   ///< HeadSvm::ScoreOfMargin(margin).
};

/// Sec. III-F: each candidate classified by `svm`, in the candidates' order.
std::vector<ScoredHead> ScoreHeads(const std::vector<HeadCandidate>& candidates, const HeadSvm& svm);

/// The overlap of two floor boxes: intersection over union of their areas (the PASCAL VOC
/// measure, which the paper's ref. [19] for "overlap more than 50 % in projected area to ground
/// plane" is taken to be). 0 when either is empty or both have no area.
double FloorOverlap(const Eigen::AlignedBox2d& a, const Eigen::AlignedBox2d& b);

/// Sec. III-F: heads by decreasing score; a head whose floor box overlaps a kept one by more
/// than `min_overlap` is merged into it (dropped: the higher score survives).
std::vector<ScoredHead> MergeHeads(std::vector<ScoredHead> heads, double min_overlap = 0.5);

/// The whole detector on one cloud: candidates, scores, those ≥ min_score merged.
std::vector<ScoredHead> DetectHeads(const pcl::PointCloud<pcl::PointXYZ>& cloud_C,
                                    const Eigen::Vector3d& up_C, const HeadSvm& svm,
                                    const HeadDetectorConfig& config);

/// The method's entry in the registry: "head_vfh_svm".
MethodInfo Info();

class HeadDetector final : public Method {
 public:
  /// Loads the model when model_path is given. @throws ConfigError naming
  /// perception.head_vfh_svm.model_path when it cannot be loaded.
  explicit HeadDetector(const HeadDetectorConfig& config = {});
  std::string name() const override;
  /// Stages (ms): voxel, ground, clusters, slices, pca, vfh, svm, merge.
  PerceptionOutput Process(const render::SensorFrame& current,
                           const render::SensorFrame* previous) override;

 private:
  HeadDetectorConfig config_;
  std::optional<HeadSvm> svm_;
  std::optional<Eigen::Vector4d> last_plane_C_;  ///< Kept when RANSAC fails on a frame.
  pcl::PointCloud<pcl::PointXYZ> cloud_;          ///< The frame's valid points (reused).
};

}  // namespace crowdbench::perception::head_detector
