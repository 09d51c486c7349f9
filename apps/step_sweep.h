#pragma once
// `crowdbench step-sweep`: seed 000's Fig. 8 — Detected, Covered and run time of the crowd_flow
// method against its sampling step. The scenario is rendered once; every frame goes to one
// method instance per step, so all steps see the same frames.

#include <filesystem>
#include <string>
#include <vector>

#include "apps/scenario.h"
#include "scoring/crowd_score.h"

namespace crowdbench::apps {

struct StepSweepRow {
  int step_px = 0;
  scoring::CrowdSummary summary;
  double median_ms = 0;  ///< The method's time per frame.
  double vectors = 0;    ///< Median flow vectors per frame.
};

struct StepSweepResult {
  std::string scenario, flow;
  int frames = 0;
  std::vector<StepSweepRow> rows;
};

/// @param frames 0: the scenario's duration. `progress`: a bar on stderr.
/// @throws Interrupted (between frames) on SIGINT / SIGTERM.
StepSweepResult RunStepSweep(const Scenario& scenario, const std::vector<int>& steps, int frames,
                             bool progress);

std::string StepSweepTable(const StepSweepResult& r);
std::string StepSweepCsv(const StepSweepResult& r);
/// Writes step_sweep.csv, step_sweep.txt and step_sweep.png (staged, like a run).
void WriteStepSweep(const StepSweepResult& r, const std::filesystem::path& out_dir, bool force);

}  // namespace crowdbench::apps
