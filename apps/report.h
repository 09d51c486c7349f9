#pragma once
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

std::string ReportJson(const RunResult& run);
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
