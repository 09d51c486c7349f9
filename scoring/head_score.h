#pragma once
// Seed 002's head-detection scores (Hacinecipoglu et al., Sec. IV): a detection is a true
// positive when "ground truth position of head and the detected bounding box are not apart more
// than 0.15 m" (here: the method's 3D head estimate, perception::Detection::head_W, stands for
// the box), and the detector is summarised by precision/recall curves and the "Equal Error
// Rate (EER), which is the point where precision equals to recall" (their Fig. 6, Table I). Here
// also VOC's all-point AP of the same curve (detection_ap.h) and recall by the head's pose,
// distance, visibility and local density, which the paper does not break down.

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/config.h"
#include "perception/output.h"
#include "scoring/score.h"
#include "sim/ground_truth.h"

namespace crowdbench::scoring {

/// Seed 002's radius: "nearly half width of a human head" (Sec. IV).
inline constexpr double kHeadMatchRadius_m = 0.15;

/// What the 0.15 m is measured from. Sec. IV: "ground truth position of head and the detected
/// bounding box are not apart more than 0.15 m".
enum class HeadDistance {
  /// From the method's head estimate (Detection::head_W): the point the method gives for the
  /// head. The default; the stricter reading.
  kCentre,
  /// From the detected head's bounding box (Detection::head_box_W): 0 when the true head centre
  /// is inside it. The paper's words; a detection without a box is measured from its estimate.
  kBox,
};
inline constexpr std::pair<std::string_view, HeadDistance> kHeadDistanceNames[] = {
    {"centre", HeadDistance::kCentre}, {"box", HeadDistance::kBox}};

/// A method's head estimate in one frame, world frame.
struct HeadDetection {
  int frame = 0;
  Eigen::Vector3d head_W{0, 0, 0};
  double score = 0;  ///< Higher: more confident. NaN sorts last.
  std::optional<perception::OrientedBox> box_W = std::nullopt;  ///< The detected head's box, when the method cuts one.
};

/// The distance `distance` measures from `d` to the head centre `head_W`.
double HeadDistanceTo(const HeadDetection& d, const Eigen::Vector3d& head_W, HeadDistance distance);

/// A true head in one frame, with the attributes recall is broken down by.
struct HeadLabel {
  int frame = 0;
  Eigen::Vector3d head_W{0, 0, 0};
  std::string pose;           ///< Free label ("standing", "bending", …); may be empty.
  double distance_m = 0;      ///< From the sensor to the head centre.
  double visibility = 1;      ///< Share of the person the sensor sees, [0, 1]; < 0: unknown.
  double density_ppm2 = 0;    ///< Persons per m² around the person.
  /// VOC's "difficult" (detection_ap.h): not in any recall, and a detection that matches it is
  /// neither a true nor a false positive. For heads the sensor cannot see (out of view).
  bool ignore = false;
};

/// What a detection turned out to be.
enum class HeadOutcome { kTruePositive, kFalsePositive, kIgnored };

struct HeadMatch {
  HeadOutcome outcome = HeadOutcome::kFalsePositive;
  int label = -1;       ///< Index into the labels (TP and ignored); −1 for a FP.
  double error_m = 0;   ///< The distance (HeadDistance) to that label's head.
};

/// The match rule (Sec. IV), one entry per detection in input order. Detections are taken by
/// descending score (ties: input order); each goes to the nearest head of its frame within
/// `radius_m` (distance ≤ radius: "not apart more than") among the heads not yet matched and
/// the ignored ones (never used up); nearest equal: the first label. A counted head makes it a
/// TP and is used up, an ignored one makes it kIgnored; no head in reach: FP.
std::vector<HeadMatch> MatchHeads(const std::vector<HeadDetection>& detections,
                                  const std::vector<HeadLabel>& labels,
                                  double radius_m = kHeadMatchRadius_m,
                                  HeadDistance distance = HeadDistance::kCentre);

/// The curve after each counted detection (ignored ones are no points), by descending score.
struct HeadCurvePoint {
  double score = 0;  ///< Keeping this detection and those above it (ties: see MatchHeads).
  double recall = 0, precision = 0;
};

/// The equal error rate point, when the curve has one.
struct HeadEerPoint {
  double rate = 0;             ///< Precision = recall there.
  /// Score of the last detection kept (the curve point's). Where the next detection has the
  /// same score, "score ≥ threshold" keeps more than `detections_kept`: the point is the
  /// curve's (ties in input order), which no threshold alone reproduces.
  double score_threshold = 0;
  int detections_kept = 0;     ///< Counted detections kept: always the number of heads.
};

/// The EER, or why the curve has none. The paper defines it only as "the point where precision
/// equals to recall" (Sec. IV-A). After the k-th of the counted detections, for n counted heads,
/// P − R = TP·(1/k − 1/n): the sign of n − k (0 while TP = 0), so P = R falls exactly on a curve
/// point, the n-th, and no interpolation between points is ever needed: EER = TP(n)/n, 0 when
/// none of the first n is a TP. With fewer than n counted detections precision stays above
/// recall to the end: no EER, and `why_none` says so.
struct HeadEer {
  std::optional<HeadEerPoint> point;
  std::string why_none;  ///< Empty when there is a point.
};

struct HeadCurve {
  int labels = 0;  ///< Counted heads (ignored ones aside): the recall's denominator.
  int true_positives = 0, false_positives = 0, ignored = 0;
  std::vector<HeadCurvePoint> points;
  std::optional<double> ap;  ///< VOC all-point AP (VocAllPointAp); none without heads.
  HeadEer eer;
};

/// Recall, AP and EER of one group of heads (a pose or a band).
struct HeadGroupScore {
  std::string name;  ///< The pose, or the band ("2-4 m", "6+ m").
  int labels = 0, true_positives = 0;
  std::optional<double> recall;         ///< Over all detections; none without heads.
  std::optional<double> recall_at_eer;  ///< Keeping what the overall EER keeps.
  /// The group's own curve: TPs on its heads and every FP, detections on other groups' heads
  /// left out (see ScoreHeads).
  std::optional<double> ap;
  HeadEer eer;
};

/// Bands are [e0, e1), [e1, e2), …, [e_last, ∞) (visibility's last one is named "…-1", as it
/// cannot exceed 1); a value below e0 (or NaN, or visibility −1: unknown) is in no band.
struct HeadScoreConfig {
  double match_radius_m = kHeadMatchRadius_m;
  HeadDistance distance = HeadDistance::kCentre;
  std::vector<double> distance_edges_m = {0, 2, 4, 6};
  std::vector<double> visibility_edges = {0, 0.25, 0.5, 0.75};
  std::vector<double> density_edges_ppm2 = {0, 0.5, 1, 2};
  /// scoring.heads: the radius and what it is measured from (the bands are fixed).
  void Serialize(config::Archive& a);
};

struct HeadScore {
  double match_radius_m = kHeadMatchRadius_m;
  HeadDistance distance = HeadDistance::kCentre;
  int ignored_labels = 0;
  HeadCurve all;
  std::vector<HeadGroupScore> by_pose;  ///< Poses in alphabetical order ("" first, if any).
  std::vector<HeadGroupScore> by_distance, by_visibility, by_density;  ///< One per band.
};

/// Everything over many frames. Per group the paper gives nothing; a false positive has no
/// pose (nor distance, …), so a group's precision is formed as detection benchmarks do for a
/// subset of the labels (Caltech's reasonable/occlusion subsets, COCO's area ranges): the heads
/// of other groups are ignored (a detection on one is neither TP nor FP) and every FP stays. Its
/// AP and EER thus read "how well this pose is found among all the clutter". The match is made
/// once over all heads, so the groups' TPs add up to the overall TPs. `recall_at_eer` applies the
/// overall EER's cut (its first n detections) to the group: what a user of the one operating
/// point the paper reports would see for that pose.
HeadScore ScoreHeads(const std::vector<HeadDetection>& detections, const std::vector<HeadLabel>& labels,
                     const HeadScoreConfig& config = {});

/// One label per person (PersonTruth) of each active agent: a push_wheelchair gives two. The pose
/// is PersonTruth::pose; the distance is 3D from `sensor_W`; visibility is the agent's (its
/// people share it); density counts the people whose feet lie within `density_radius_m` of this
/// person's, the person included, per disc area; ignored unless `counted` requires the agent
/// (scoring/score.h AgentRequirement: seen enough; a head of a person hardly seen is neither
/// a miss nor, when found, a false positive).
std::vector<HeadLabel> HeadLabelsOf(int frame, const std::vector<sim::AgentTruth>& agents,
                                    const Eigen::Vector3d& sensor_W, const ScoringConfig& counted,
                                    double density_radius_m = 1.0);

/// The head detections of one frame: a method's detections that carry a head estimate
/// (perception::Detection::head_W), with their scores.
std::vector<HeadDetection> HeadDetectionsOf(int frame, const std::vector<perception::Detection>& detections);

/// The report's "head_score" section (apps/report.cc style: absent values are null), with at
/// most `curve_points` points of the overall curve (evenly spaced, the last one included).
nlohmann::json HeadScoreJson(const HeadScore& score, int curve_points = 0);

}  // namespace crowdbench::scoring
