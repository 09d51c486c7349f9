#pragma once
// What a perception method reports for one frame. Plain types only: scoring reads this header
// and never sees the method's internals.

#include <Eigen/Core>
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
};

struct Group {
  int id = 0;
  std::vector<int> members;  ///< Indices into PerceptionOutput::detections.
  Eigen::Vector2d centroid_W{0, 0};
  Eigen::Vector2d velocity_W{0, 0};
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
};

}  // namespace crowdbench::perception
