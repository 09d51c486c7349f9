#pragma once
// Scores of a group method the way seed 000 scored its own (Sec. 6, Fig. 6–8), against exact
// ground truth. Definitions: docs/crowd_scoring.md.
//
// Per frame, the population is every active person whose body centre lies within the sensor's
// range (planar depth ≤ range_m) and whose silhouette falls at least partly inside the image
// (unoccluded_px > 0: in the field of view, seen or hidden). Of them:
//  - Detected: a flow vector the method put in a group ends on a pixel of theirs (the frame's
//    segmentation tells whose pixel it is);
//  - Covered: detected, or their footprint centre lies inside a group's occlusion polygon.
// The flow vectors and polygons are crowd_flow's own output (PerceptionOutput's extension).
// For a box detector (no flow vectors, detections with image boxes: the HOG baseline), detected
// means a box matches theirs with IoU ≥ 0.5, one to one; covered is detected.
// A push_wheelchair agent counts as its people (AgentTruth::persons).

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "crowds/crowd.h"
#include "perception/output.h"
#include "sim/ground_truth.h"

namespace crowdbench::scoring {

struct CrowdScoringConfig {
  double range_m = 6.0;            ///< The sensor's range (the scenario's sensor sets it).
  double person_radius_m = 0.3;    ///< A person's floor footprint, for the false coverage.
  double coverage_cell_m = 0.05;   ///< Grid of the polygon-area measurement.
};

/// Visibility bands 0–25 %, 25–50 %, 50–75 %, 75–100 %.
inline constexpr int kVisibilityBands = 4;

struct CrowdFrameScore {
  int frame = 0;
  int people = 0, detected = 0, covered = 0;  ///< Persons (a pushed wheelchair counts 2).
  std::array<int, kVisibilityBands> band_people{}, band_detected{}, band_covered{};
  double polygon_area_m2 = 0;  ///< Union of the groups' occlusion polygons.
  double empty_area_m2 = 0;    ///< Of it, farther than person_radius_m from every person.
  /// Adjusted Rand index of the method's grouping of the detected agents against the motion
  /// model's groups (alone = own group); NaN with fewer than two detected agents.
  double ari = 0;
  int ari_agents = 0;
};

struct ChangeScore {
  int truth = 0, reported = 0;
  int truth_found = 0;     ///< Truth events with a reported one of the same kind within the window.
  int reported_true = 0;   ///< Reported events with a truth one of the same kind within the window.
  double precision = 0, recall = 0;  ///< NaN when there is nothing to divide by.
};

struct CrowdSummary {
  int frames = 0;
  long people = 0, detected = 0, covered = 0;
  double detected_share = 0, covered_share = 0;
  /// Pearson r over frames of covered count against population (NaN if either is constant).
  double covered_vs_truth_r = 0;
  double detected_vs_truth_r = 0;
  std::array<double, kVisibilityBands> band_detected_share{}, band_covered_share{};
  std::array<long, kVisibilityBands> band_people{};
  double false_coverage = 0;  ///< Σ empty area / Σ polygon area (0 when no polygon).
  double mean_ari = 0;        ///< Over frames where it is defined.
  int ari_frames = 0;
  ChangeScore changes;        ///< Filled by the caller (needs the whole run's events).
};

/// The motion model's group events as group changes, where scoring compares them with a
/// method's: split → split; merge and join (a person taken into a group) → merge; from_ids and
/// to_ids are the model's group ids (from_groups, into_groups).
std::vector<perception::GroupChange> TrueGroupChanges(
    const std::vector<crowds::GroupEvent>& events);

/// Precision and recall of reported splits and merges against the true ones, each matched to
/// any change of the same type within window_s (seed 000 gives no protocol: 1 s here).
ChangeScore ScoreChanges(const std::vector<perception::GroupChange>& truth,
                         const std::vector<perception::GroupChange>& reported,
                         double window_s = 1.0);

/// @param agent_index the frame's segmentation (render::TruthImages::agent_index).
CrowdFrameScore ScoreCrowdFrame(const sim::TruthFrame& truth, const cv::Mat& agent_index,
                                const perception::PerceptionOutput& out,
                                const CrowdScoringConfig& config);

CrowdSummary SummariseCrowd(const std::vector<CrowdFrameScore>& frames);

/// Pearson correlation of two equally long series (NaN if either has no spread).
double PearsonR(const std::vector<double>& x, const std::vector<double>& y);

/// Adjusted Rand index (Hubert & Arabie 1985) of two labellings of the same items.
double AdjustedRandIndex(const std::vector<int>& a, const std::vector<int>& b);

}  // namespace crowdbench::scoring
