#pragma once
// One run of a scenario: frames from the FrameSource go through every perception method and are
// scored against the ground truth of the same frame; results land in an output folder.
//
// Output folder (all files written atomically):
//   report.json     summary per method, timings per stage, sensor, machine
//   frames.csv      per frame and method: counts, TP/FP/FN, error (no timings: reproducible)
//   truth.csv       per frame and agent: the exact ground truth
//   group_events.csv  splits, merges and joins of the motion model's groups
//   crowd.csv       per frame: agents, persons, density per controlled region, overlaps
//   detections.csv  per frame, method and detection: position, match
//   timings.csv     per frame: milliseconds per stage
//   METHOD_tracking.png  for a method with stages or track ids: precision/recall per stage,
//                   CLEAR-MOT by distance (apps/tracking_plot.h)
//   METHOD_heads.png  for a head detector: precision/recall over its score, the EER marked
//   scene.xml       the generated MuJoCo model;  scenario.yaml  the scenario as run
//   .crowdbench     the marker: what wrote the folder and every entry it wrote (common/files.h)
//   frames/NNNNNN_{rgb,depth,overlay}.png with save_frames (depth: 16-bit millimetres)

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "apps/scenario.h"
#include "crowds/crowd.h"
#include "perception/output.h"
#include "scoring/crowd_score.h"
#include "scoring/head_score.h"
#include "scoring/score.h"
#include "scoring/tracking.h"
#include "sim/ground_truth.h"

namespace crowdbench::apps {

struct RunOptions {
  std::filesystem::path out_dir;  ///< Empty: nothing is written.
  bool force = false;             ///< Replace results in an existing folder.
  int frames = -1;                ///< > 0: override the scenario's frame count.
  bool save_frames = false;       ///< Also write PNGs per frame.
  bool progress = false;          ///< Progress bar on stderr.
  std::string scenario_yaml;      ///< Text written as scenario.yaml.
};

/// One stage of a method (PerceptionOutput::stages) over the run.
struct StageRun {
  std::string name;
  std::vector<scoring::FrameScore> any_class, same_class;  ///< Per frame.
  scoring::Summary any_class_summary, same_class_summary;
  /// Of the any-class matches: those whose class is the agent's seed 001 class.
  long class_checked = 0, class_correct = 0;
  /// The same matches by true class, then reported class.
  std::map<std::string, std::map<std::string, long>> class_confusion;
  /// Of the any-class matches with a depth estimate: |estimate − true centroid depth| (their Fig. 10).
  long depth_checked = 0;
  double depth_abs_error_sum_m = 0;
  /// NaN without matches.
  double ClassAccuracy() const { return class_checked ? double(class_correct) / class_checked : NAN; }
  double DepthAbsError_m() const { return depth_checked ? depth_abs_error_sum_m / depth_checked : NAN; }
};

struct MethodRun {
  std::string name;
  std::vector<perception::PerceptionOutput> outputs;  ///< Per frame.
  std::vector<scoring::FrameScore> scores;            ///< Per frame.
  scoring::Summary summary;
  /// Group methods (those that report flow vectors): seed 000's per-frame measures.
  bool groups = false;
  std::vector<scoring::CrowdFrameScore> crowd_scores;
  scoring::CrowdSummary crowd_summary;
  std::vector<StageRun> stages;  ///< Empty for single-stage methods.
  /// Methods that report track ids: CLEAR-MOT and HOTA over the run.
  std::vector<scoring::TrackingFrame> tracking_frames;  ///< Per frame.
  bool tracked = false;
  scoring::ClearMotResult clear_mot;
  scoring::HotaResult hota;
  /// Methods whose detections carry head centres: seed 002's head scoring over the run.
  bool heads = false;
  std::vector<scoring::HeadDetection> head_detections;  ///< All frames'.
  std::vector<scoring::HeadLabel> head_labels;
  scoring::HeadScore head_score;
  /// The same under the other reading of the 0.15 m (scoring.heads.distance's other value), when
  /// some detection carries a head box: the two readings side by side in every run.
  std::optional<scoring::HeadScore> head_score_other;
};

/// Milliseconds per frame of each stage, in frame order.
using StageTimes = std::map<std::string, std::vector<double>>;

struct RunResult {
  Scenario scenario;
  int frames = 0;
  int width_px = 0, height_px = 0;
  std::string gl_renderer;
  std::vector<sim::TruthFrame> truth;
  std::vector<MethodRun> methods;
  StageTimes stage_ms;  ///< "sim", "render_rgb", "depth", "segmentation", "sensor", …
  std::vector<std::string> stage_order;
  std::vector<int> visibility_passes;  ///< Extra id passes per frame for the ground truth.
  double wall_s = 0;
  std::map<std::string, double> invalid_fraction;  ///< Per invalid-pixel reason, all frames.
  std::vector<crowds::GroupEvent> group_events;    ///< Of the whole run, in time order.
  std::vector<crowds::DensityHoldStats> density_stats;  ///< Per density region, the whole run.
};

/// Runs `scenario`; with `options.out_dir`, writes its folder (staged: see common/files.h).
/// @throws Error naming the output folder the user gave; Interrupted (between frames) on
/// SIGINT / SIGTERM, the temporary folder removed and the previous one as it was.
RunResult RunScenario(const Scenario& scenario, const RunOptions& options);

}  // namespace crowdbench::apps
