#pragma once
// What a perception method reports for one frame: the output every method shares. Plain types
// only: scoring reads this header and never sees the method's internals.
//
// A method's own results beyond these (crowd_flow's flow samples, group regions and costmap)
// travel in `extension`, typed by the method's own header (perception/<method>/); a reader that
// knows the method asks for them by type: out.Extension<crowd_flow::CrowdFlowOutput>() — null
// when the output came from another method. This header never names them.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <any>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "perception/group_change.h"

namespace crowdbench::perception {

/// A box in the world frame: its centre and axes (X_WB) and its half sides along them (m).
struct OrientedBox {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_m{0, 0, 0};
  /// Distance (m) from `p_W` to the box: 0 inside it.
  double DistanceTo(const Eigen::Vector3d& p_W) const {
    return ((X_WB.inverse() * p_W).cwiseAbs() - half_m).cwiseMax(0.0).norm();
  }
};

struct Detection {
  Eigen::Vector2d p_W{0, 0};              ///< Position on the floor, world frame (m).
  std::optional<Eigen::Vector2d> v_W;     ///< Velocity (m/s), when the method estimates it.
  std::string class_name = "person";
  double score = 1.0;                     ///< Confidence in [0, 1].
  /// Height above the floor (m), if known: the top of the detection; for a head detector (head_W
  /// set) the head centre's.
  double height_m = 0.0;
  int points = 0;                         ///< Supporting 3D points, if point-based.
  /// Image box (x0, y0, x1, y1, inclusive), for image-space detectors.
  std::optional<Eigen::Vector4i> box_px;
  /// Centroid depth along the optical axis (m), for detectors that estimate it (seed 001).
  std::optional<double> depth_m;
  std::optional<Eigen::Vector3d> head_W;  ///< Head centre, world frame (m), for head detectors (seed 002).
  /// The detected head's bounding box, for head detectors that cut one (seed 002's head section).
  std::optional<OrientedBox> head_box_W;
  /// Track id, for methods that track (≥ 1).
  std::optional<int> track_id;
};

struct Group {
  int id = 0;
  std::vector<int> members;  ///< Indices into PerceptionOutput::detections.
  Eigen::Vector2d centroid_W{0, 0};
  Eigen::Vector2d velocity_W{0, 0};
};

/// How the frame went for the method: what its result rests on and, when it gave nothing, why.
struct Health {
  std::optional<bool> ground_plane;  ///< Found in this frame (methods that need one).
  int points_used = 0;               ///< Points, vectors or windows the result rests on.
  std::string why_nothing;           ///< Empty when it gave detections or groups.
};

/// One of a method's earlier stages, reported the way `detections` is.
struct StageDetections {
  std::string name;
  std::vector<Detection> detections;
};

struct PerceptionOutput {
  std::vector<Detection> detections;
  /// Candidates the method scored and turned down (below its score threshold), for curves over
  /// the score (seed 002's precision/recall and EER); the counts and matches of `detections`
  /// never include them.
  std::vector<Detection> rejected;
  /// The method's stages, in pipeline order, each scored as `detections` is (seed 001's
  /// "detector", "ekf", "hmm": its Fig. 9); empty for single-stage methods.
  std::vector<StageDetections> stages;
  std::vector<Group> groups;
  /// Splits and merges of the method's tracked groups, reported in this frame.
  std::vector<GroupChange> group_changes;
  /// Milliseconds per internal stage (e.g. "voxel", "ground", "clusters").
  std::map<std::string, double> stage_ms;
  /// Sizes along the way (e.g. "points_valid", "points_voxel", "clusters"), for profiling.
  std::map<std::string, int> counts;
  /// Estimated floor plane n·p + d = 0 in the camera frame, when the method estimates one.
  std::optional<Eigen::Vector4d> ground_C;
  Health health;
  /// The method's own output, of a type its folder declares (empty when it has none).
  std::any extension;

  /// The method's own output if it is a T, else null.
  template <typename T>
  const T* Extension() const {
    return std::any_cast<T>(&extension);
  }
};

}  // namespace crowdbench::perception
