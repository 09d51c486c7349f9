#pragma once
// Pictures of a run, for people: the sensor's view with the ground truth and detections drawn in,
// and top-down maps of the floor.

#include <filesystem>
#include <opencv2/core.hpp>

#include "apps/scenario.h"
#include "perception/output.h"
#include "render/sensor_frame.h"
#include "scoring/score.h"
#include "sim/ground_truth.h"

namespace crowdbench::apps {

/// Encodes `image` as PNG and writes it atomically (temporary name, then rename).
/// @throws Error when encoding or writing fails.
void WritePng(const std::filesystem::path& path, const cv::Mat& image, int compression = 3);

/// The RGB image with ground-truth boxes (green found, red missed, grey not required) and
/// visibility, detections as feet-to-top lines (cyan, magenta when false), invalid depth tinted.
/// `out` and `score` may be null (no method).
cv::Mat DrawOverlay(const render::SensorFrame& frame, const sim::TruthFrame& truth,
                    const perception::PerceptionOutput* out, const scoring::FrameScore* score,
                    const scoring::ScoringConfig& scoring);

/// Top-down map of one frame: hall, pillars, the sensor's field of view and range, every agent
/// (coloured as in the overlay; light grey when hidden) with its velocity, detections and matches.
cv::Mat DrawTopDown(const Scenario& scenario, const sim::TruthFrame& truth,
                    const perception::PerceptionOutput* out, const scoring::FrameScore* score);

/// Top-down map of a whole run: every agent's track and every detection of the first method
/// (cyan hits, magenta false positives).
cv::Mat DrawTopDownRun(const Scenario& scenario, const std::vector<sim::TruthFrame>& truth,
                       const std::vector<perception::PerceptionOutput>* outputs,
                       const std::vector<scoring::FrameScore>* scores);

/// crowd_flow's flow vectors (its CrowdFlowOutput) on the (darkened) colour image: each grouped
/// vector as an arrow in its group's colour from its end point (3× its length), noise light grey,
/// static dark grey.
cv::Mat DrawFlowOverlay(const render::SensorFrame& frame, const perception::PerceptionOutput& out);

/// Top-down map of a crowd_flow frame: its costmap's lethal cells, flow end points, each group's
/// occlusion polygon and personal-space levels in its colour, the true people as grey circles
/// with their ids.
cv::Mat DrawGroupsTopDown(const Scenario& s, const sim::TruthFrame& truth,
                          const perception::PerceptionOutput& out);

}  // namespace crowdbench::apps
