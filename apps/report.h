#pragma once
#include <map>
// Text forms of a run: machine-readable files and the tables printed on the terminal.

#include <string>

#include "apps/runner.h"

namespace crowdbench::apps {

struct StageStats {
  double median_ms = 0, mean_ms = 0, p90_ms = 0;
};
StageStats StatsOf(const std::vector<double>& ms);

/// The sensor model's cost beside the render it post-processes (medians over frames, ms).
struct SensorShare {
  double sensor_ms = 0;     ///< depth + colour models
  double render_ms = 0;     ///< colour/depth pass + depth linearisation + id pass
  double projector_ms = 0;  ///< the projector's depth pass (v1 shadow), counted apart
};
SensorShare SensorCostShare(const RunResult& run);

/// The robot over the run: distance, waits, the closest any person came, the odometry's drift.
struct RobotRun {
  double distance_m = 0.0;
  int frames_blocked = 0;
  double min_clearance_m = 1e9;  ///< 1e9: nobody in the scene
  int min_clearance_frame = -1, min_clearance_agent_id = -1;
  double final_position_error_m = 0.0, max_position_error_m = 0.0;
  double final_heading_error_deg = 0.0, max_heading_error_deg = 0.0;
};
RobotRun RobotRunOf(const RunResult& run);

/// A method's health over the run (perception::Health per frame) and the set it was held to.
struct MethodHealth {
  int frames = 0;
  int frames_with_nothing = 0;            ///< No detection and no group.
  std::map<std::string, int> why_nothing;  ///< Reason → frames.
  int ground_plane_frames = -1;           ///< Frames it found a ground plane; −1: needs none.
  long required = 0, optional = 0, hidden = 0;  ///< Agent-frames (scoring's classes).
  long in_view = 0;  ///< Agent-frames with a visible pixel.
  std::string MostCommonReason() const;
};
MethodHealth HealthOf(const MethodRun& method, const RunResult& run);
/// The summary's warnings: a method that gave nothing in most frames (and why), a required set
/// that is a small share of the people in view. Empty when there is nothing to say.
std::string HealthWarnings(const RunResult& run);
/// Per frame and method: detections, ground plane found, points used, why it gave nothing.
std::string HealthCsv(const RunResult& run);

std::string ReportJson(const RunResult& run);
/// Per frame: the robot's true and odometry poses, speed, distance, waits and clearance.
std::string RobotCsv(const RunResult& run);
std::string FramesCsv(const RunResult& run);
std::string TruthCsv(const RunResult& run);
std::string GroupEventsCsv(const RunResult& run);
/// Per frame: agents and persons in the scene, density per controlled region, overlaps.
std::string CrowdCsv(const RunResult& run);
std::string DetectionsCsv(const RunResult& run);
std::string TimingsCsv(const RunResult& run);
/// The summary table: one row per method.
std::string SummaryTable(const RunResult& run);
/// Median / mean / p90 milliseconds per frame for each stage.
std::string ProfileTable(const RunResult& run);

}  // namespace crowdbench::apps
