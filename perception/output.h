#pragma once
// What a perception method reports for one frame. Plain types only: scoring reads this header
// and never sees the method's internals.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace crowdbench::perception {

struct Detection {
  Eigen::Vector2d p_W{0, 0};              ///< Position on the floor, world frame (m).
  std::optional<Eigen::Vector2d> v_W;     ///< Velocity (m/s), when the method estimates it.
  std::string class_name = "person";
  double score = 1.0;                     ///< Confidence in [0, 1].
  double height_m = 0.0;                  ///< Top of the detection above the floor (m), if known.
  int points = 0;                         ///< Supporting 3D points, if point-based.
  /// Image box (x0, y0, x1, y1, inclusive), for image-space detectors.
  std::optional<Eigen::Vector4i> box_px;
};

struct Group {
  int id = 0;
  std::vector<int> members;  ///< Indices into PerceptionOutput::detections.
  Eigen::Vector2d centroid_W{0, 0};
  Eigen::Vector2d velocity_W{0, 0};
};

/// One sampled flow vector of a flow-based method (seed 000): where it was measured in the image
/// and where it lies on the floor.
struct FlowSample {
  Eigen::Vector2f start_px{0, 0};  ///< In the previous image.
  Eigen::Vector2f end_px{0, 0};    ///< In the current image.
  Eigen::Vector2d start_W{0, 0}, end_W{0, 0};  ///< On the floor, world frame (m).
  int group = -1;                  ///< Index into PerceptionOutput::groups; -1 noise, -2 static.
};

/// What a group claims on the floor: its occlusion polygon (the people it may hide) and its
/// personal-space levels (ascending cost), world frame.
struct GroupRegion {
  int group = 0;  ///< Index into PerceptionOutput::groups.
  std::vector<Eigen::Vector2d> polygon_W;
  std::vector<double> levels;
  std::vector<std::vector<Eigen::Vector2d>> personal_space_W;  ///< Per level.
};

/// A split or merge of tracked groups the method reports (track ids as in Group::id).
struct GroupChange {
  std::string type;  ///< "split" or "merge".
  double t_s = 0;
  std::vector<int> from_ids, to_ids;
};

/// A ground-plane cost grid in the world frame (ROS costmap_2d values: 0 free, 254 lethal).
struct CostGrid {
  Eigen::Vector2d origin_W{0, 0};  ///< Corner of cell (0, 0).
  double resolution_m = 0.1;
  int width = 0, height = 0;
  std::vector<uint8_t> cost;       ///< Row-major, row = y cell.
};

struct PerceptionOutput {
  std::vector<Detection> detections;
  std::vector<Group> groups;
  /// Milliseconds per internal stage (e.g. "voxel", "ground", "clusters").
  std::map<std::string, double> stage_ms;
  /// Sizes along the way (e.g. "points_valid", "points_voxel", "clusters"), for profiling.
  std::map<std::string, int> counts;
  /// Estimated floor plane n·p + d = 0 in the camera frame, when the method estimates one.
  std::optional<Eigen::Vector4d> ground_C;
  /// Flow-based methods: the sampled vectors, each group's floor regions, group changes.
  std::vector<FlowSample> flow;
  std::vector<GroupRegion> regions;
  std::vector<GroupChange> group_changes;
  /// Occlusion polygons as lethal cells, personal space as a cost layer below them.
  std::optional<CostGrid> costmap;
};

}  // namespace crowdbench::perception
