#pragma once
// Seed 000's crowd method as a perception::Method ("crowd_flow"): dense optical flow between the
// previous and the current colour image, sampled every step_px rows and columns and lifted to 3D
// flow vectors (start from the previous cloud, end from the current one; invalid depth filled
// from the L*a*b*-nearest valid neighbour within k px, Sec. 3.2), points above the robot removed,
// both ends projected on the averaged ground plane (Sec. 3.1), DBSCAN into groups of coherent
// motion (Sec. 3.3), and per group the occlusion polygon (Alg. 2, Ch. 4) and the group personal
// space (Ch. 5); groups tracked across frames for splits and merges.
//
// Output (perception::PerceptionOutput): one group per cluster (track id, centroid, mean
// velocity), one detection per individual inside a group (its sub-cluster, with the group's
// velocity) and the group changes; in its extension a CrowdFlowOutput (perception/crowd_flow/
// output.h): the sampled vectors with their groups, each group's regions, the costmap.
// Floor coordinates are the world's x, y: the sensor's pose is the robot's calibration.

#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include "perception/crowd_flow/dbscan.h"
#include "perception/crowd_flow/ground_plane_average.h"
#include "perception/crowd_flow/group_tracker.h"
#include "perception/crowd_flow/occlusion_polygon.h"
#include "perception/crowd_flow/output.h"
#include "perception/crowd_flow/personal_space.h"
#include "perception/method.h"

namespace crowdbench::perception::crowd_flow {

enum class FlowAlgorithm {
  kFarneback,  ///< The paper's choice (Farnebäck 2003), OpenCV's calcOpticalFlowFarneback.
  kDis,        ///< Dense Inverse Search (Kroeger et al. 2016), OpenCV's DISOpticalFlow: faster.
};

struct CrowdFlowConfig {
  FlowAlgorithm flow = FlowAlgorithm::kDis;
  int step_px = 8;                ///< Every n-th row and column (Alg. 1; Fig. 8 sweeps it).
  int lab_fill_radius_px = 3;     ///< k of the L*a*b* fill (Sec. 3.2).
  double robot_height_m = 1.4;    ///< Points above it are removed (Alg. 1).
  double min_height_m = 0.05;     ///< Points on the floor carry no motion: removed too.
  double max_range_m = 6.0;       ///< Farther points are left out.
  /// The costmap: `costmap_extent_m` ahead and to each side of the sensor, this resolution.
  double costmap_resolution_m = 0.1;
  double costmap_extent_m = 8.0;
  /// Sec. 3.1: averaged over the first 10 valid estimates, refreshed every 30 frames (2 s at 15 Hz).
  GroundPlaneAverageConfig ground = [] {
    GroundPlaneAverageConfig g;
    g.refresh_every_frames = 30;
    return g;
  }();
  DbscanConfig dbscan;
  OcclusionPolygonConfig polygon;
  PersonalSpaceConfig personal_space;
  GroupTrackerConfig tracker;
  /// A split or merge is reported once the groups it made have lasted this long (the tracker's
  /// raw events follow every frame-to-frame flicker of the clustering).
  double change_persistence_s = 1.0;

  /// @throws Error naming the field when a value is out of range.
  void Validate() const;
};

class CrowdFlowMethod : public perception::Method {
 public:
  explicit CrowdFlowMethod(const CrowdFlowConfig& config);
  std::string name() const override { return "crowd_flow"; }
  perception::PerceptionOutput Process(const render::SensorFrame& current,
                                       const render::SensorFrame* previous) override;

 private:
  /// Dense flow from the previous grey image to `grey`: DIS or Farnebäck (Alg. 1).
  cv::Mat DenseFlow(const cv::Mat& grey);
  /// The tracker's ids onto out->groups; its splits and merges held back until the groups they
  /// made have lasted change_persistence_s, then reported in out->group_changes.
  void ReportChanges(const GroupTrackerUpdate& tracked, double t_s,
                     perception::PerceptionOutput* out);

  CrowdFlowConfig config_;
  GroundPlaneAverager ground_;
  GroupTracker tracker_;
  cv::Ptr<cv::DISOpticalFlow> dis_;
  cv::Mat previous_grey_, previous_lab_;
  std::vector<perception::GroupChange> pending_changes_;  ///< Not yet lasted long enough.
  int previous_index_ = -1;
};

}  // namespace crowdbench::perception::crowd_flow
