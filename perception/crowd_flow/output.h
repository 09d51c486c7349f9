#pragma once
// What crowd_flow reports beyond the common output (perception/output.h): the sampled flow
// vectors with their groups, each group's floor regions, and the costmap. It travels in
// PerceptionOutput::extension; readers that know the method (scoring's seed-000 measures, the
// report, the pictures) take it with out.Extension<crowd_flow::CrowdFlowOutput>().

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "perception/crowd_flow/costmap.h"

namespace crowdbench::perception::crowd_flow {

/// One sampled flow vector (Alg. 1): where it was measured in the image and where it lies on the
/// floor.
struct FlowSample {
  Eigen::Vector2f start_px{0, 0};  ///< In the previous image.
  Eigen::Vector2f end_px{0, 0};    ///< In the current image.
  Eigen::Vector2d start_W{0, 0}, end_W{0, 0};  ///< On the floor, world frame (m).
  int group = -1;                  ///< Index into PerceptionOutput::groups; -1 noise, -2 static.
};

/// What a group claims on the floor: its occlusion polygon (the people it may hide, Ch. 4) and
/// its personal-space levels (ascending cost, Ch. 5), world frame.
struct GroupRegion {
  int group = 0;  ///< Index into PerceptionOutput::groups.
  std::vector<Eigen::Vector2d> polygon_W;
  std::vector<double> levels;
  std::vector<std::vector<Eigen::Vector2d>> personal_space_W;  ///< Per level.
};

struct CrowdFlowOutput {
  std::vector<FlowSample> flow;
  std::vector<GroupRegion> regions;  ///< One per group, in PerceptionOutput::groups order.
  /// World frame: occlusion polygons as lethal cells, personal space as a cost layer below
  /// them (ROS costmap_2d values). None on frames without flow (the first, or no ground plane).
  std::optional<Costmap> costmap;
};

}  // namespace crowdbench::perception::crowd_flow
