// Seed 002's head scores (Sec. IV) on hand-made lists: the 0.15 m match rule, the precision/
// recall curve, its EER ("the point where precision equals to recall") and AP, and the
// breakdowns. Each expected value is worked out in the comments.
#include "scoring/head_score.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

namespace crowdbench::scoring {
namespace {

HeadLabel Head(int frame, Eigen::Vector3d head_W, std::string pose = "", bool ignore = false) {
  HeadLabel l;
  l.frame = frame;
  l.head_W = head_W;
  l.pose = std::move(pose);
  l.ignore = ignore;
  return l;
}

TEST(HeadScore, TheRadiusIsThreeDimensionalAndInclusive) {
  const Eigen::Vector3d h(1, 2, 1.7);
  const std::vector<HeadLabel> heads = {Head(0, h), Head(1, h), Head(2, Eigen::Vector3d::Zero())};
  const std::vector<HeadDetection> dets = {
      {0, h + Eigen::Vector3d(0.04, 0.06, 0.12), 0.9},  // |(2, 3, 6)/7 · 0.14| = 0.14 m: TP
      {1, h + Eigen::Vector3d(0, 0, 0.16), 0.8},        // right above, 0 m on the floor, 0.16 m in 3D: FP
      {2, Eigen::Vector3d(0.15, 0, 0), 0.7}};           // exactly 0.15 m: "not apart more than": TP
  const std::vector<HeadMatch> m = MatchHeads(dets, heads);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].outcome, HeadOutcome::kTruePositive);
  EXPECT_EQ(m[0].label, 0);
  EXPECT_NEAR(m[0].error_m, 0.14, 1e-12);
  EXPECT_EQ(m[1].outcome, HeadOutcome::kFalsePositive);
  EXPECT_EQ(m[1].label, -1);
  EXPECT_EQ(m[2].outcome, HeadOutcome::kTruePositive);
  EXPECT_EQ(m[2].error_m, 0.15);  // sqrt(0.15²) is 0.15 exactly in binary floating point
  // The radius is a parameter: at 0.1 m the 0.14 m one is a FP too.
  EXPECT_EQ(MatchHeads(dets, heads, 0.1)[0].outcome, HeadOutcome::kFalsePositive);
}

TEST(HeadScore, TheBoxReadingMeasuresFromTheDetectedBox) {
  // Sec. IV's words: the head and "the detected bounding box" not apart more than 0.15 m. A
  // head section 0.25 × 0.25 × 0.35 m turned 90° about the vertical, its centre 0.20 m below
  // the true head: the centre reading misses (0.20 m), the box reading finds the head inside
  // the box (0 m); a head 0.30 m above the box's centre lies 0.30 − 0.175 = 0.125 m above its
  // top: a TP for the box only; one 0.40 m beside it, 0.40 − 0.125 = 0.275 m out: a FP for both.
  perception::OrientedBox box;
  box.X_WB = Eigen::Translation3d(1, 2, 1.5) * Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ());
  box.half_m = {0.125, 0.125, 0.175};
  const Eigen::Vector3d c(1, 2, 1.5);
  const std::vector<HeadLabel> heads = {Head(0, c + Eigen::Vector3d(0, 0, 0.1)), Head(1, c + Eigen::Vector3d(0, 0, 0.3)),
                                        Head(2, c + Eigen::Vector3d(0.4, 0, 0))};
  std::vector<HeadDetection> dets;
  for (int f = 0; f < 3; ++f) dets.push_back({f, c - Eigen::Vector3d(0, 0, 0.1), 0.9, box});
  const std::vector<HeadMatch> centre = MatchHeads(dets, heads, kHeadMatchRadius_m, HeadDistance::kCentre);
  const std::vector<HeadMatch> boxed = MatchHeads(dets, heads, kHeadMatchRadius_m, HeadDistance::kBox);
  EXPECT_EQ(centre[0].outcome, HeadOutcome::kFalsePositive);  // 0.20 m
  EXPECT_EQ(boxed[0].outcome, HeadOutcome::kTruePositive);
  EXPECT_EQ(boxed[0].error_m, 0.0);
  EXPECT_EQ(centre[1].outcome, HeadOutcome::kFalsePositive);  // 0.40 m
  EXPECT_EQ(boxed[1].outcome, HeadOutcome::kTruePositive);
  EXPECT_NEAR(boxed[1].error_m, 0.125, 1e-12);
  EXPECT_EQ(boxed[2].outcome, HeadOutcome::kFalsePositive);
  EXPECT_NEAR(HeadDistanceTo(dets[2], heads[2].head_W, HeadDistance::kBox), 0.275, 1e-12);
  // Without a box the box reading falls back on the estimate.
  dets[0].box_W.reset();
  EXPECT_EQ(MatchHeads(dets, heads, kHeadMatchRadius_m, HeadDistance::kBox)[0].outcome, HeadOutcome::kFalsePositive);
  // ScoreHeads takes the reading from its config and says which it used.
  HeadScoreConfig config;
  config.distance = HeadDistance::kBox;
  EXPECT_EQ(ScoreHeads(dets, heads, config).all.true_positives, 1);  // frame 1's
  EXPECT_EQ(ScoreHeads(dets, heads, config).distance, HeadDistance::kBox);
  EXPECT_EQ(ScoreHeads(dets, heads).all.true_positives, 0);
}

TEST(HeadScore, TheHigherScoreTakesTheHeadAndTheOtherIsAFalsePositive) {
  // One head; the 0.6 detection is nearer (0.05 m) but comes first in the input, the 0.9 one
  // (0.10 m) first by score: it takes the head, and the 0.6 one finds it used up: FP.
  const std::vector<HeadLabel> heads = {Head(0, {0, 0, 1.7})};
  const std::vector<HeadDetection> dets = {{0, {0.05, 0, 1.7}, 0.6}, {0, {0.10, 0, 1.7}, 0.9}};
  const std::vector<HeadMatch> m = MatchHeads(dets, heads);
  EXPECT_EQ(m[1].outcome, HeadOutcome::kTruePositive);
  EXPECT_EQ(m[0].outcome, HeadOutcome::kFalsePositive);
  // Equal scores: input order decides; a NaN score sorts last.
  const std::vector<HeadMatch> tied = MatchHeads({{0, {0.1, 0, 1.7}, 0.5}, {0, {0, 0, 1.7}, 0.5}}, heads);
  EXPECT_EQ(tied[0].outcome, HeadOutcome::kTruePositive);
  EXPECT_EQ(tied[1].outcome, HeadOutcome::kFalsePositive);
  const std::vector<HeadMatch> nan = MatchHeads({{0, {0, 0, 1.7}, std::nan("")}, {0, {0, 0, 1.7}, 0.1}}, heads);
  EXPECT_EQ(nan[0].outcome, HeadOutcome::kFalsePositive);
  EXPECT_EQ(nan[1].outcome, HeadOutcome::kTruePositive);
}

TEST(HeadScore, ADetectionBetweenTwoHeadsTakesTheNearest) {
  // Heads 0.2 m apart; a detection at x = 0.12 m is 0.12 m from the first and 0.08 m from the
  // second: it takes the second. A weaker one at the same place finds the second used up and
  // takes the first, 0.12 m away, still within the radius.
  const std::vector<HeadLabel> heads = {Head(0, {0, 0, 1.6}), Head(0, {0.2, 0, 1.6})};
  const std::vector<HeadDetection> dets = {{0, {0.12, 0, 1.6}, 0.9}, {0, {0.12, 0, 1.6}, 0.8}};
  const std::vector<HeadMatch> m = MatchHeads(dets, heads);
  EXPECT_EQ(m[0].outcome, HeadOutcome::kTruePositive);
  EXPECT_EQ(m[0].label, 1);
  EXPECT_NEAR(m[0].error_m, 0.08, 1e-12);
  EXPECT_EQ(m[1].outcome, HeadOutcome::kTruePositive);
  EXPECT_EQ(m[1].label, 0);
  EXPECT_NEAR(m[1].error_m, 0.12, 1e-12);
}

TEST(HeadScore, ADetectionNeverMatchesAHeadOfAnotherFrame) {
  // Right on the frame-3 head, but in frame 4; and one in a frame with no heads at all.
  const std::vector<HeadLabel> heads = {Head(3, {1, 1, 1.7})};
  const std::vector<HeadMatch> m = MatchHeads({{4, {1, 1, 1.7}, 0.9}, {99, {1, 1, 1.7}, 0.8}}, heads);
  EXPECT_EQ(m[0].outcome, HeadOutcome::kFalsePositive);
  EXPECT_EQ(m[1].outcome, HeadOutcome::kFalsePositive);
  const HeadScore s = ScoreHeads({{4, {1, 1, 1.7}, 0.9}}, heads);
  EXPECT_EQ(s.all.true_positives, 0);
  EXPECT_EQ(s.all.false_positives, 1);
}

// 4 heads in two frames, 6 detections (given out of order) whose outcomes by score are
//   0.9 TP, 0.8 FP, 0.7 TP, 0.6 TP, 0.5 FP, 0.4 TP.
struct CurveCase {
  std::vector<HeadLabel> heads = {Head(0, {0, 0, 1.7}), Head(0, {1, 0, 1.7}), Head(1, {0, 0, 1.7}),
                                  Head(1, {2, 0, 1.7})};
  std::vector<HeadDetection> dets = {
      {1, {2.05, 0, 1.7}, 0.4},  // head 3
      {0, {0.02, 0, 1.7}, 0.9},  // head 0
      {1, {1, 0, 1.7}, 0.5},     // 1 m from heads 2 and 3: FP
      {0, {5, 5, 1.7}, 0.8},     // FP
      {1, {0, 0.1, 1.7}, 0.7},   // head 2
      {0, {1, 0, 1.8}, 0.6}};    // head 1
};

TEST(HeadScore, TheCurveItsEerAndItsAp) {
  const HeadScore s = ScoreHeads(CurveCase().dets, CurveCase().heads);
  // (R, P) after each: (1/4, 1), (1/4, 1/2), (2/4, 2/3), (3/4, 3/4), (3/4, 3/5), (1, 4/6).
  const std::vector<double> r = {0.25, 0.25, 0.5, 0.75, 0.75, 1.0}, p = {1, 0.5, 2.0 / 3, 0.75, 0.6, 4.0 / 6};
  ASSERT_EQ(s.all.points.size(), 6u);
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_DOUBLE_EQ(s.all.points[k].recall, r[k]) << k;
    EXPECT_DOUBLE_EQ(s.all.points[k].precision, p[k]) << k;
    EXPECT_DOUBLE_EQ(s.all.points[k].score, 0.9 - 0.1 * k) << k;
  }
  EXPECT_EQ(s.all.labels, 4);
  EXPECT_EQ(s.all.true_positives, 4);
  EXPECT_EQ(s.all.false_positives, 2);
  // P = R at the 4th point (n = 4 heads): 3/4, kept down to score 0.6. It is the only point
  // where they are equal, so no interpolation is involved.
  ASSERT_TRUE(s.all.eer.point.has_value());
  EXPECT_DOUBLE_EQ(s.all.eer.point->rate, 0.75);
  EXPECT_DOUBLE_EQ(s.all.eer.point->score_threshold, 0.6);
  EXPECT_EQ(s.all.eer.point->detections_kept, 4);
  EXPECT_TRUE(s.all.eer.why_none.empty());
  for (size_t k = 0; k < 6; ++k) EXPECT_EQ(s.all.points[k].precision == s.all.points[k].recall, k == 3) << k;
  // VOC all-point AP: the precision envelope is 1 up to R = 1/4, 3/4 up to 3/4 (the 3/4 reached
  // at R = 3/4 lifts the 1/2 and 2/3 before it), 2/3 up to 1:
  // 1/4 · 1 + 2/4 · 3/4 + 1/4 · 2/3 = 12/48 + 18/48 + 8/48 = 19/24.
  ASSERT_TRUE(s.all.ap.has_value());
  EXPECT_NEAR(*s.all.ap, 19.0 / 24.0, 1e-12);
}

TEST(HeadScore, ACurveThatNeverReachesPrecisionEqualsRecallSaysSo) {
  // 4 heads, only 3 detections, all TPs: (1/4, 1), (2/4, 1), (3/4, 1): P > R to the end.
  CurveCase c;
  c.dets = {c.dets[1], c.dets[4], c.dets[5]};
  const HeadScore s = ScoreHeads(c.dets, c.heads);
  EXPECT_FALSE(s.all.eer.point.has_value());
  EXPECT_EQ(s.all.eer.why_none, "precision stays above recall: 3 counted detections for 4 heads");
  EXPECT_NEAR(*s.all.ap, 0.75, 1e-12);
  // No heads at all: no EER and no AP (not 0, not NaN).
  const HeadScore none = ScoreHeads(c.dets, {});
  EXPECT_FALSE(none.all.eer.point.has_value());
  EXPECT_EQ(none.all.eer.why_none, "no heads to find");
  EXPECT_FALSE(none.all.ap.has_value());
  EXPECT_EQ(none.all.false_positives, 3);
  // Only FPs, as many as heads: P = R = 0 at the 4th; an EER of 0, not a missing one.
  const HeadScore bad = ScoreHeads({{0, {9, 9, 9}, 0.9}, {0, {9, 9, 9}, 0.8}, {0, {9, 9, 9}, 0.7},
                                    {0, {9, 9, 9}, 0.6}}, c.heads);
  ASSERT_TRUE(bad.all.eer.point.has_value());
  EXPECT_EQ(bad.all.eer.point->rate, 0.0);
}

TEST(HeadScore, IgnoredHeadsCountNeitherWay) {
  // A counted head A and an ignored one B (out of view). Detections by score: 0.9 and 0.8 on B
  // (ignored, both: B is never used up), 0.7 on A (TP), 0.6 on nothing (FP). Counted: TP
  // (1, 1), FP (1, 1/2) over 1 head: AP 1, EER at the 1st point, 1, kept down to 0.7.
  const std::vector<HeadLabel> heads = {Head(0, {0, 0, 1.7}), Head(0, {3, 0, 1.7}, "", true)};
  const std::vector<HeadDetection> dets = {
      {0, {3, 0, 1.7}, 0.9}, {0, {3.1, 0, 1.7}, 0.8}, {0, {0, 0, 1.7}, 0.7}, {0, {6, 0, 1.7}, 0.6}};
  const HeadScore s = ScoreHeads(dets, heads);
  EXPECT_EQ(s.all.labels, 1);
  EXPECT_EQ(s.ignored_labels, 1);
  EXPECT_EQ(s.all.ignored, 2);
  EXPECT_EQ(s.all.true_positives, 1);
  EXPECT_EQ(s.all.false_positives, 1);
  EXPECT_NEAR(*s.all.ap, 1.0, 1e-12);
  ASSERT_TRUE(s.all.eer.point.has_value());
  EXPECT_DOUBLE_EQ(s.all.eer.point->score_threshold, 0.7);
  // The nearest head decides: 0.05 m from B (ignored) and 0.1 m from a counted C: ignored, and
  // C is still free for the next one.
  const std::vector<HeadLabel> close = {Head(0, {0, 0, 1.7}, "", true), Head(0, {0.15, 0, 1.7})};
  const std::vector<HeadMatch> m = MatchHeads({{0, {0.05, 0, 1.7}, 0.9}, {0, {0.15, 0, 1.7}, 0.8}}, close);
  EXPECT_EQ(m[0].outcome, HeadOutcome::kIgnored);
  EXPECT_EQ(m[1].outcome, HeadOutcome::kTruePositive);
  EXPECT_EQ(m[1].label, 1);
}

TEST(HeadScore, RecallApAndEerPerPose) {
  // Frame 0: standing S1, S2, S3 and bending B1. By score: 0.9 S1 TP, 0.8 B1 TP, 0.7 FP,
  // 0.6 FP, 0.5 S2 TP. Overall: (1/4, 1), (2/4, 1), (2/4, 2/3), (2/4, 2/4), (3/4, 3/5): EER 1/2
  // at the 4th (score 0.6).
  const std::vector<HeadLabel> heads = {Head(0, {0, 0, 1.7}, "standing"), Head(0, {1, 0, 1.7}, "standing"),
                                        Head(0, {2, 0, 1.7}, "standing"), Head(0, {3, 0, 1.0}, "bending")};
  const std::vector<HeadDetection> dets = {{0, {0, 0, 1.7}, 0.9}, {0, {3, 0, 1.0}, 0.8}, {0, {9, 0, 1}, 0.7},
                                           {0, {9, 1, 1}, 0.6}, {0, {1, 0, 1.7}, 0.5}};
  const HeadScore s = ScoreHeads(dets, heads);
  ASSERT_TRUE(s.all.eer.point.has_value());
  EXPECT_DOUBLE_EQ(s.all.eer.point->rate, 0.5);
  ASSERT_EQ(s.by_pose.size(), 2u);
  const HeadGroupScore &bending = s.by_pose[0], &standing = s.by_pose[1];  // alphabetical
  EXPECT_EQ(bending.name, "bending");
  EXPECT_EQ(standing.name, "standing");
  // Recall over all detections: 2 of 3 standing, 1 of 1 bending; they add up to the 3 TPs.
  EXPECT_EQ(standing.labels, 3);
  EXPECT_EQ(standing.true_positives, 2);
  EXPECT_DOUBLE_EQ(*standing.recall, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*bending.recall, 1.0);
  // At the overall EER cut (first 4: S1, B1, FP, FP): standing 1/3, bending 1.
  EXPECT_DOUBLE_EQ(*standing.recall_at_eer, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(*bending.recall_at_eer, 1.0);
  // Standing's own curve (B1's TP left out, every FP kept): (1/3, 1), (1/3, 1/2), (1/3, 1/3),
  // (2/3, 2/4). EER at its 3rd point (n = 3): 1/3, score 0.6. AP: envelope 1 up to 1/3, then
  // 1/2 up to 2/3: 1/3 + 1/3 · 1/2 = 1/2.
  ASSERT_TRUE(standing.eer.point.has_value());
  EXPECT_DOUBLE_EQ(standing.eer.point->rate, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(standing.eer.point->score_threshold, 0.6);
  EXPECT_NEAR(*standing.ap, 0.5, 1e-12);
  // Bending's: (1, 1), (1, 1/2), (1, 1/3): AP 1, EER 1 at its 1st point (score 0.8).
  EXPECT_NEAR(*bending.ap, 1.0, 1e-12);
  ASSERT_TRUE(bending.eer.point.has_value());
  EXPECT_DOUBLE_EQ(bending.eer.point->rate, 1.0);
  EXPECT_DOUBLE_EQ(bending.eer.point->score_threshold, 0.8);
}

TEST(HeadScore, RecallPerDistanceVisibilityAndDensityBand) {
  // Three heads, only the first found. Distance 1, 2 (an edge: the upper band), 6.5 m;
  // visibility 0.1, 1 (the last band, closed at 1), −1 (unknown: no band); density 0.3, 0.5, 3.
  std::vector<HeadLabel> heads = {Head(0, {0, 0, 1.7}), Head(0, {1, 0, 1.7}), Head(0, {2, 0, 1.7})};
  const double distance_m[] = {1, 2, 6.5}, visibility[] = {0.1, 1, -1}, density[] = {0.3, 0.5, 3};
  for (int i = 0; i < 3; ++i)
    heads[i].distance_m = distance_m[i], heads[i].visibility = visibility[i], heads[i].density_ppm2 = density[i];
  const HeadScore s = ScoreHeads({{0, {0, 0, 1.7}, 0.9}}, heads);
  auto check = [](const std::vector<HeadGroupScore>& bands, std::vector<std::string> names, std::vector<int> labels,
                  std::vector<double> recall) {
    ASSERT_EQ(bands.size(), names.size());
    for (size_t b = 0; b < bands.size(); ++b) {
      EXPECT_EQ(bands[b].name, names[b]);
      EXPECT_EQ(bands[b].labels, labels[b]) << names[b];
      if (recall[b] < 0) {
        EXPECT_FALSE(bands[b].recall.has_value()) << names[b];  // no heads: no recall
      } else {
        ASSERT_TRUE(bands[b].recall.has_value()) << names[b];
        EXPECT_DOUBLE_EQ(*bands[b].recall, recall[b]) << names[b];
      }
    }
  };
  check(s.by_distance, {"0-2 m", "2-4 m", "4-6 m", "6+ m"}, {1, 1, 0, 1}, {1, 0, -1, 0});
  check(s.by_visibility, {"0-0.25", "0.25-0.5", "0.5-0.75", "0.75-1"}, {1, 0, 0, 1}, {1, -1, -1, 0});
  check(s.by_density, {"0-0.5 p/m2", "0.5-1 p/m2", "1-2 p/m2", "2+ p/m2"}, {1, 1, 0, 1}, {1, 0, -1, 0});
  // Bands are parameters.
  HeadScoreConfig config;
  config.distance_edges_m = {0, 5};
  check(ScoreHeads({{0, {0, 0, 1.7}, 0.9}}, heads, config).by_distance, {"0-5 m", "5+ m"}, {2, 1}, {0.5, 0});
}

TEST(HeadScore, LabelsFromTheGroundTruthOnePerPerson) {
  // A person, a push_wheelchair (two people), an agent out of view, and a pooled (inactive) body.
  auto person = [](double x_m, double y_m, std::string pose = "walking") {
    sim::PersonTruth p;
    p.feet_W = {x_m, y_m};
    p.head_W = {x_m, y_m, 1.7};
    p.pose = std::move(pose);
    return p;
  };
  auto agent = [](std::string kind, std::vector<sim::PersonTruth> people, int visible_px, double visibility) {
    sim::AgentTruth a;
    a.kind = std::move(kind);
    a.persons = static_cast<int>(people.size());
    a.people = std::move(people);
    a.visible_px = visible_px;
    a.visibility = visibility;
    return a;
  };
  std::vector<sim::AgentTruth> agents = {agent("person", {person(0, 0)}, 100, 0.8),
                                         agent("push_wheelchair", {person(0.5, 0), person(1.4, 0, "wheelchair")}, 50, 0.4),
                                         agent("person", {person(10, 0)}, 0, 0.0),
                                         agent("person", {person(0, 0.1)}, 0, 0.0)};
  agents[3].active = false;
  const Eigen::Vector3d sensor_W(0, -3, 1.2);
  agents.push_back(agent("person", {person(20, 0)}, 400, 0.1));  // seen, but 10 %: not required
  // Required: at least 25 % and 1 pixel seen (the depth's validity aside).
  ScoringConfig counted;
  counted.min_visible_px = 1;
  counted.require_valid_depth = false;
  const std::vector<HeadLabel> heads = HeadLabelsOf(7, agents, sensor_W, counted);
  ASSERT_EQ(heads.size(), 5u);  // 1 + 2 + 1 + 1; the pooled body gives none
  EXPECT_EQ(heads[0].frame, 7);
  EXPECT_EQ(heads[1].pose, "walking");  // the pusher
  EXPECT_EQ(heads[2].pose, "wheelchair");  // the seated person: each person's own
  EXPECT_EQ(heads[2].head_W, Eigen::Vector3d(1.4, 0, 1.7));
  EXPECT_NEAR(heads[0].distance_m, std::sqrt(9.0 + 0.25), 1e-12);  // (0, 3, 0.5) away
  EXPECT_DOUBLE_EQ(heads[2].visibility, 0.4);                       // the agent's
  // Feet within 1 m, self included, per π m²: the person has the pusher (0.5 m): 2; the pusher
  // has both others (0.5 and 0.9 m): 3; the seated one the pusher only (the person is 1.4 m
  // off): 2; the far one itself: 1. The inactive body at (0, 0.1) counts for nobody.
  const double pi = std::numbers::pi;
  EXPECT_NEAR(heads[0].density_ppm2, 2 / pi, 1e-12);
  EXPECT_NEAR(heads[1].density_ppm2, 3 / pi, 1e-12);
  EXPECT_NEAR(heads[2].density_ppm2, 2 / pi, 1e-12);
  EXPECT_NEAR(heads[3].density_ppm2, 1 / pi, 1e-12);
  EXPECT_FALSE(heads[0].ignore);
  EXPECT_FALSE(heads[1].ignore);
  EXPECT_TRUE(heads[3].ignore);  // the sensor sees none of it
  EXPECT_TRUE(heads[4].ignore);  // too little of it
  // A wider disc: the person has itself and both wheelchair people within 2 m, per 4π m².
  EXPECT_NEAR(HeadLabelsOf(0, agents, sensor_W, counted, 2.0)[0].density_ppm2, 3 / (4 * pi), 1e-12);
}

TEST(HeadScore, DetectionsThatCarryAHeadEstimate) {
  // Of a method's detections only those with a head estimate become head detections.
  std::vector<perception::Detection> dets(2);
  dets[0].head_W = Eigen::Vector3d(1, 2, 3);
  dets[0].score = 0.7;
  const std::vector<HeadDetection> h = HeadDetectionsOf(5, dets);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].frame, 5);
  EXPECT_EQ(h[0].head_W, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(h[0].score, 0.7);
}

TEST(HeadScore, TheReportSection) {
  const nlohmann::json j = HeadScoreJson(ScoreHeads(CurveCase().dets, CurveCase().heads), 3);
  EXPECT_EQ(j["heads"], 4);
  EXPECT_EQ(j["tp"], 4);
  EXPECT_EQ(j["fp"], 2);
  EXPECT_DOUBLE_EQ(j["eer"]["rate"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(j["eer"]["score_threshold"].get<double>(), 0.6);
  EXPECT_TRUE(j["eer_note"].is_null());
  EXPECT_NEAR(j["ap"].get<double>(), 19.0 / 24.0, 1e-12);
  ASSERT_EQ(j["curve"].size(), 3u);  // points 1, 3 and 6 of 6 (indices 0, 2, 5)
  EXPECT_DOUBLE_EQ(j["curve"][1]["precision"].get<double>(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(j["curve"][2]["recall"].get<double>(), 1.0);
  EXPECT_EQ(j["by_pose"][0]["pose"], "");
  EXPECT_EQ(j["by_distance"].size(), 4u);
  // Without an EER: null, and the note says why.
  CurveCase c;
  const nlohmann::json short_list = HeadScoreJson(ScoreHeads({c.dets[1]}, c.heads));
  EXPECT_TRUE(short_list["eer"].is_null());
  EXPECT_EQ(short_list["eer_note"], "precision stays above recall: 1 counted detections for 4 heads");
  EXPECT_TRUE(short_list["curve"].empty());
}

}  // namespace
}  // namespace crowdbench::scoring
