// Seed 000's measures on hand-made frames with known answers.
#include "scoring/crowd_score.h"

#include <gtest/gtest.h>

#include <cmath>

#include "perception/crowd_flow/output.h"

namespace crowdbench::scoring {
namespace {

sim::AgentTruth Person(int id, Eigen::Vector2d p, int group, double visibility = 1.0) {
  sim::AgentTruth a;
  a.id = id;
  a.p_W = p;
  a.group_id = group;
  a.unoccluded_px = 500;
  a.visible_px = static_cast<int>(500 * visibility);
  a.visibility = visibility;
  a.centroid_depth_m = p.x();
  return a;
}

TEST(CrowdScoreTest, AdjustedRandIndexKnownValues) {
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({0, 0, 1, 1}, {5, 5, 7, 7}), 1.0);  // same up to names
  EXPECT_DOUBLE_EQ(AdjustedRandIndex({0, 0, 1, 1}, {0, 1, 0, 1}), -0.5);
  // Hubert & Arabie's worked example size: {0,0,0,1,1,1} vs {0,0,1,1,2,2}: ARI = 0.2424…
  EXPECT_NEAR(AdjustedRandIndex({0, 0, 0, 1, 1, 1}, {0, 0, 1, 1, 2, 2}), 0.242424, 1e-6);
  EXPECT_TRUE(std::isnan(AdjustedRandIndex({1}, {1})));
}

TEST(CrowdScoreTest, PearsonKnownValues) {
  EXPECT_NEAR(PearsonR({1, 2, 3, 4}, {2, 4, 6, 8}), 1.0, 1e-12);
  EXPECT_NEAR(PearsonR({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0, 1e-12);
  EXPECT_NEAR(PearsonR({1, 2, 3}, {1, 3, 2}), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(PearsonR({1, 1, 1}, {1, 2, 3})));
}

// Three people: A seen and hit by a vector, B hidden behind A inside A's group polygon, C in
// view but neither hit nor inside; D beyond the range; a pooled body inactive.
TEST(CrowdScoreTest, DetectedCoveredBandsAndFalseCoverage) {
  sim::TruthFrame t;
  t.agents = {Person(1, {2, 0}, 7), Person(2, {3, 0}, 7, 0.1), Person(3, {2, 2}, -1, 0.6),
              Person(4, {9, 0}, -1)};
  t.agents.push_back(Person(5, {2, -2}, -1));
  t.agents.back().active = false;
  cv::Mat index(100, 100, CV_32S, cv::Scalar(-1));
  index(cv::Rect(10, 10, 20, 40)).setTo(0);  // A's pixels
  index(cv::Rect(60, 10, 20, 40)).setTo(2);  // C's pixels
  perception::PerceptionOutput out;
  perception::crowd_flow::CrowdFlowOutput own;  // crowd_flow's vectors and regions
  perception::crowd_flow::FlowSample hit;
  hit.end_px = {20, 30};
  hit.group = 0;
  perception::crowd_flow::FlowSample noise = hit;
  noise.end_px = {70, 30};
  noise.group = -1;  // on C, but noise: not detected
  own.flow = {hit, noise};
  out.groups.resize(1);
  perception::crowd_flow::GroupRegion r;
  r.group = 0;
  r.polygon_W = {{1.5, -0.5}, {3.5, -0.5}, {3.5, 0.5}, {1.5, 0.5}};  // 2 m², holds A and B
  own.regions = {r};
  out.extension = own;
  CrowdScoringConfig c;
  c.range_m = 6.0;
  const CrowdFrameScore s = ScoreCrowdFrame(t, index, out, c);
  EXPECT_EQ(s.people, 3);
  EXPECT_EQ(s.detected, 1);
  EXPECT_EQ(s.covered, 2);
  EXPECT_EQ(s.band_people[0], 1);   // B at 10 %
  EXPECT_EQ(s.band_covered[0], 1);
  EXPECT_EQ(s.band_people[2], 1);   // C at 60 %
  EXPECT_EQ(s.band_detected[2], 0);
  EXPECT_NEAR(s.polygon_area_m2, 2.0, 0.02);
  // Empty: the polygon less two discs of 0.3 m (0.283 m² each).
  EXPECT_NEAR(s.empty_area_m2, 2.0 - 2 * M_PI * 0.09, 0.03);
  const CrowdSummary u = SummariseCrowd({s, s});
  EXPECT_NEAR(u.detected_share, 1.0 / 3, 1e-12);
  EXPECT_NEAR(u.covered_share, 2.0 / 3, 1e-12);
  EXPECT_NEAR(u.false_coverage, (2.0 - 2 * M_PI * 0.09) / 2.0, 0.02);
  EXPECT_TRUE(std::isnan(u.covered_vs_truth_r));  // no spread over two equal frames
}

// A box detector: detected when a box overlaps the person's visible box by IoU ≥ 0.5, one box
// for one person.
TEST(CrowdScoreTest, BoxDetectorsMatchByIntersectionOverUnion) {
  sim::TruthFrame t;
  t.agents = {Person(1, {2, 0}, -1), Person(2, {3, 0}, -1), Person(3, {4, 0}, -1)};
  t.agents[0].box = {10, 10, 29, 49};   // 20 × 40
  t.agents[1].box = {60, 10, 79, 49};
  t.agents[2].box = {62, 12, 81, 51};   // nearly the same place as 2
  perception::PerceptionOutput out;
  perception::Detection a, b;
  a.box_px = Eigen::Vector4i(12, 12, 31, 51);  // IoU with agent 1: 324 / 476 = 0.68
  b.box_px = Eigen::Vector4i(61, 11, 80, 50);  // overlaps 2 and 3; only one of them is matched
  out.detections = {a, b};
  const CrowdFrameScore s = ScoreCrowdFrame(t, cv::Mat(100, 100, CV_32S, cv::Scalar(-1)), out, {});
  EXPECT_EQ(s.people, 3);
  EXPECT_EQ(s.detected, 2);
  EXPECT_EQ(s.covered, 2);
  perception::Detection c;
  c.box_px = Eigen::Vector4i(10, 10, 29, 29);  // the top half of agent 1: IoU 0.5 exactly
  out.detections = {c};
  EXPECT_EQ(ScoreCrowdFrame(t, cv::Mat(100, 100, CV_32S, cv::Scalar(-1)), out, {}).detected, 1);
  c.box_px = Eigen::Vector4i(10, 10, 29, 28);  // a row less: below the criterion
  out.detections = {c};
  EXPECT_EQ(ScoreCrowdFrame(t, cv::Mat(100, 100, CV_32S, cv::Scalar(-1)), out, {}).detected, 0);
}

TEST(CrowdScoreTest, SplitsAndMergesWithinOneSecond) {
  using enum perception::GroupChangeType;
  auto at = [](perception::GroupChangeType type, double t_s) {
    return perception::GroupChange{type, t_s, {}, {}};
  };
  const std::vector<perception::GroupChange> truth{at(kSplit, 5.0), at(kMerge, 9.0)};
  const std::vector<perception::GroupChange> reported{at(kSplit, 5.6), at(kSplit, 9.2),
                                                      at(kMerge, 10.5)};
  const ChangeScore c = ScoreChanges(truth, reported);
  EXPECT_EQ(c.truth_found, 1);     // the split; the merge's report is 1.5 s late
  EXPECT_EQ(c.reported_true, 1);   // the split at 9.2 s matches no true split
  EXPECT_DOUBLE_EQ(c.recall, 0.5);
  EXPECT_NEAR(c.precision, 1.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(ScoreChanges(truth, reported, 2.0).recall, 1.0);
}

// The motion model's events become group changes of the same kind; a join is a merge.
TEST(CrowdScoreTest, TrueGroupChangesFromTheMotionModel) {
  using Type = crowds::GroupEvent::Type;
  auto event = [](Type type, double t_s, std::vector<int> from, std::vector<int> into) {
    crowds::GroupEvent e;
    e.type = type, e.time_s = t_s, e.from_groups = std::move(from), e.into_groups = std::move(into);
    return e;
  };
  const std::vector<perception::GroupChange> c = TrueGroupChanges(
      {event(Type::kSplit, 6, {1}, {1, 4}), event(Type::kMerge, 8, {2, 3}, {2}),
       event(Type::kJoin, 9, {-1}, {1})});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].type, perception::GroupChangeType::kSplit);
  EXPECT_EQ(c[0].to_ids, std::vector<int>({1, 4}));
  EXPECT_EQ(c[1].type, perception::GroupChangeType::kMerge);
  EXPECT_EQ(c[1].from_ids, std::vector<int>({2, 3}));
  EXPECT_EQ(c[2].type, perception::GroupChangeType::kMerge);
  EXPECT_DOUBLE_EQ(c[2].t_s, 9.0);
}

}  // namespace
}  // namespace crowdbench::scoring
