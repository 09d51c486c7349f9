// Seed 000's measures on hand-made frames with known answers.
#include "scoring/crowd_score.h"

#include <gtest/gtest.h>

#include <cmath>

#include "perception/crowd_flow/output.h"

namespace crowdbench::scoring {
namespace {

sim::AgentTruth Person(int id, Eigen::Vector2d p, int group, double visibility = 1.0,
                       bool moving = true) {
  sim::AgentTruth a;
  a.moving = moving;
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
  hit.end_W = {2.1, 0.05};  // on A's footprint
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
  EXPECT_EQ(s.all.people, 3);
  EXPECT_EQ(s.all.detected, 1);
  EXPECT_EQ(s.all.covered, 2);
  EXPECT_EQ(s.hidden.people, 0);  // B's 10 % is above the 5 % threshold
  EXPECT_EQ(s.band_people[0], 1);   // B at 10 %
  EXPECT_EQ(s.band_covered[0], 1);
  EXPECT_EQ(s.band_people[2], 1);   // C at 60 %
  EXPECT_EQ(s.band_detected[2], 0);
  EXPECT_NEAR(s.polygon_area_m2, 2.0, 0.02);
  // Empty: the polygon less two discs of 0.3 m (0.283 m² each).
  EXPECT_NEAR(s.empty_area_m2, 2.0 - 2 * M_PI * 0.09, 0.03);
  const CrowdSummary u = SummariseCrowd({s, s});
  EXPECT_NEAR(u.all.detected_share, 1.0 / 3, 1e-12);
  EXPECT_NEAR(u.all.covered_share, 2.0 / 3, 1e-12);
  EXPECT_NEAR(u.all.detected_share_pooled, 1.0 / 3, 1e-12);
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
  EXPECT_EQ(s.all.people, 3);
  EXPECT_EQ(s.all.detected, 2);
  EXPECT_EQ(s.all.covered, 2);
  perception::Detection c;
  c.box_px = Eigen::Vector4i(10, 10, 29, 29);  // the top half of agent 1: IoU 0.5 exactly
  out.detections = {c};
  EXPECT_EQ(ScoreCrowdFrame(t, cv::Mat(100, 100, CV_32S, cv::Scalar(-1)), out, {}).all.detected, 1);
  c.box_px = Eigen::Vector4i(10, 10, 29, 28);  // a row less: below the criterion
  out.detections = {c};
  EXPECT_EQ(ScoreCrowdFrame(t, cv::Mat(100, 100, CV_32S, cv::Scalar(-1)), out, {}).all.detected, 0);
}

// A full-body box on a person whose lower half is hidden behind someone: against the amodal box
// (the whole silhouette, clipped to the image) it matches; against the box of the visible top
// half (IoU = 20·20 / 20·40 = 0.5 would need the box to be exactly that half) the full box
// reaches only 0.5 · 0.95 and misses. An amodal box reaching past the image's bottom edge is
// clipped to the image before the IoU.
TEST(CrowdScoreTest, BoxesMatchTheAmodalBoxAndTheVisibleBoxFigureIsKept) {
  sim::TruthFrame t;
  t.agents = {Person(1, {2, 0}, -1)};
  t.agents[0].visibility = 0.45;
  t.agents[0].box = {10, 10, 29, 29};         // the visible top half, 20 × 20
  t.agents[0].amodal_box = {10, 10, 29, 109};  // the whole body, past the 100-row image
  perception::PerceptionOutput out;
  perception::Detection full;
  full.box_px = Eigen::Vector4i(10, 11, 29, 99);  // the full body inside the image: IoU 89/90
  out.detections = {full};
  const CrowdFrameScore s = ScoreCrowdFrame(t, cv::Mat(100, 100, CV_32S, cv::Scalar(-1)), out, {});
  EXPECT_EQ(s.all.people, 1);
  EXPECT_EQ(s.all.detected, 1) << "matched against the amodal box clipped to the image";
  EXPECT_EQ(s.visible_boxes.people, 1);
  EXPECT_EQ(s.visible_boxes.detected, 0) << "IoU with the visible half: 19 x 20 / (20 x 20 + 20 x 89 - 380)";
  const CrowdSummary u = SummariseCrowd({s});
  EXPECT_EQ(u.visible_boxes.detected_share, 0.0);
  EXPECT_EQ(u.all.detected_share, 1.0);
}

// Seed 000 gives the share of people captured per frame, averaged over frames (Sec. 6.1–6.2);
// the pooled share weighs crowded frames more. Frames without people do not count.
TEST(CrowdScoreTest, PerFrameShareAveragedOverFramesWithPeople) {
  auto frame = [](int people, int detected, int covered) {
    CrowdFrameScore f;
    f.all = {people, detected, covered};
    f.moving = {people / 2, detected / 2, covered / 2};
    return f;
  };
  const std::vector<CrowdFrameScore> frames{frame(2, 2, 2), frame(8, 2, 4), frame(0, 0, 0),
                                            frame(4, 1, 3)};
  double detected = 0, covered = 0;
  long people = 0, det_sum = 0, cov_sum = 0;
  int with_people = 0;
  for (const CrowdFrameScore& f : frames) {
    people += f.all.people, det_sum += f.all.detected, cov_sum += f.all.covered;
    if (f.all.people == 0) continue;
    ++with_people;
    detected += static_cast<double>(f.all.detected) / f.all.people;
    covered += static_cast<double>(f.all.covered) / f.all.people;
  }
  const CrowdSummary u = SummariseCrowd(frames);
  EXPECT_EQ(u.all.frames, with_people);
  EXPECT_NEAR(u.all.detected_share, detected / with_people, 1e-12);   // (1 + 1/4 + 1/4) / 3
  EXPECT_NEAR(u.all.covered_share, covered / with_people, 1e-12);     // (1 + 1/2 + 3/4) / 3
  EXPECT_NEAR(u.all.detected_share_pooled, static_cast<double>(det_sum) / people, 1e-12);  // 5/14
  EXPECT_NEAR(u.all.covered_share_pooled, static_cast<double>(cov_sum) / people, 1e-12);
  EXPECT_GT(std::abs(u.all.detected_share - u.all.detected_share_pooled), 0.1);
  // Moving: {1,1,1}, {4,1,2}, {2,0,1}: (1 + 1/4 + 0) / 3 per frame, 2/7 pooled.
  EXPECT_NEAR(u.moving.detected_share, (1 + 0.25 + 0) / 3, 1e-12);
  EXPECT_NEAR(u.moving.detected_share_pooled, 2.0 / 7, 1e-12);
  EXPECT_TRUE(std::isnan(SummariseCrowd({frame(0, 0, 0)}).all.detected_share));
}

// The population ends at min_visible_share of the silhouette; below it a person in range and
// view is hidden, scored apart with the share the occlusion polygon covered.
TEST(CrowdScoreTest, HiddenBelowTheVisibleShare) {
  sim::TruthFrame t;
  t.agents = {Person(1, {2, 0}, 7, 0.06), Person(2, {3, 0}, 7, 0.04), Person(3, {3, 2}, -1, 0.0)};
  cv::Mat index(100, 100, CV_32S, cv::Scalar(-1));
  perception::PerceptionOutput out;
  perception::crowd_flow::CrowdFlowOutput own;
  perception::crowd_flow::GroupRegion r;
  r.polygon_W = {{1.5, -0.5}, {3.5, -0.5}, {3.5, 0.5}, {1.5, 0.5}};  // holds 1 and 2, not 3
  own.regions = {r};
  out.groups.resize(1);
  out.extension = own;
  CrowdScoringConfig c;
  ASSERT_DOUBLE_EQ(c.min_visible_share, 0.05);
  CrowdFrameScore s = ScoreCrowdFrame(t, index, out, c);
  EXPECT_EQ(s.all.people, 1);      // 6 % ≥ 5 %
  EXPECT_EQ(s.hidden.people, 2);   // 4 % and 0 % (fully behind someone, still in view)
  EXPECT_EQ(s.hidden.covered, 1);  // the polygon holds person 2 only
  const CrowdSummary u = SummariseCrowd({s});
  EXPECT_NEAR(u.hidden.covered_share, 0.5, 1e-12);
  EXPECT_TRUE(u.visibility_computed);
  EXPECT_TRUE(u.visibility_note.empty());
  c.min_visible_share = 0.03;  // now person 2 is in the population
  s = ScoreCrowdFrame(t, index, out, c);
  EXPECT_EQ(s.all.people, 2);
  EXPECT_EQ(s.hidden.people, 1);
  c.min_visible_share = 1.5;
  EXPECT_THROW(config::ValidateOrThrow(c), std::exception);
}

// A grouped vector that ends on someone's pixels detects them only when its floor end point
// lies on their footprint: a vector of the person in front that ends on an edge pixel of the
// person 2.5 m behind (where depth is missing and the lifted point is the front one's) does not.
TEST(CrowdScoreTest, DetectedNeedsTheEndPointOnThePerson) {
  sim::TruthFrame t;
  t.agents = {Person(1, {2, 0}, 7), Person(2, {4.5, 0}, 7, 0.3)};
  cv::Mat index(100, 100, CV_32S, cv::Scalar(-1));
  index(cv::Rect(10, 10, 20, 40)).setTo(0);
  index(cv::Rect(30, 10, 5, 40)).setTo(1);  // the part of person 2 seen beside person 1
  perception::PerceptionOutput out;
  perception::crowd_flow::CrowdFlowOutput own;
  perception::crowd_flow::FlowSample f;
  f.end_px = {31, 30};  // on person 2's pixels …
  f.end_W = {2.1, 0.1};  // … but on the floor at person 1
  f.group = 0;
  own.flow = {f};
  out.groups.resize(1);
  out.extension = own;
  CrowdScoringConfig c;
  auto detected = [&] { return ScoreCrowdFrame(t, index, out, c).all.detected; };
  EXPECT_EQ(detected(), 0);
  // On person 2's footprint: just inside and just outside the radius.
  const double r = c.person_radius_m;
  own.flow[0].end_W = t.agents[1].p_W + Eigen::Vector2d(0.6, 0.8) * (0.98 * r);
  out.extension = own;
  EXPECT_EQ(detected(), 1);
  own.flow[0].end_W = t.agents[1].p_W + Eigen::Vector2d(0.6, 0.8) * (1.02 * r);
  out.extension = own;
  EXPECT_EQ(detected(), 0);
}

// Seed 000 clusters moving points: the measures for the moving people beside those for all. A
// standing person "detected" by depth-noise flow counts for all, not for the moving.
TEST(CrowdScoreTest, MovingPeopleApart) {
  sim::TruthFrame t;
  t.agents = {Person(1, {2, 0}, -1, 1.0, /*moving=*/true), Person(2, {3, 1}, -1, 1.0, false),
              Person(3, {3, -1}, -1, 1.0, true)};
  cv::Mat index(100, 100, CV_32S, cv::Scalar(-1));
  index(cv::Rect(10, 10, 20, 40)).setTo(0);
  index(cv::Rect(60, 10, 20, 40)).setTo(1);
  perception::PerceptionOutput out;
  perception::crowd_flow::CrowdFlowOutput own;
  perception::crowd_flow::FlowSample on1, on2;
  on1.end_px = {20, 30}, on1.end_W = {2, 0}, on1.group = 0;
  on2.end_px = {70, 30}, on2.end_W = {3, 1}, on2.group = 1;  // noise flow on the standing one
  own.flow = {on1, on2};
  out.groups.resize(2);
  out.extension = own;
  const CrowdFrameScore s = ScoreCrowdFrame(t, index, out, {});
  EXPECT_EQ(s.all.people, 3);
  EXPECT_EQ(s.all.detected, 2);
  EXPECT_EQ(s.moving.people, 2);
  EXPECT_EQ(s.moving.detected, 1);
  const CrowdSummary u = SummariseCrowd({s});
  EXPECT_NEAR(u.all.detected_share, 2.0 / 3, 1e-12);
  EXPECT_NEAR(u.moving.detected_share, 1.0 / 2, 1e-12);
}

// ground_truth.visibility: false leaves visibility −1 and no silhouettes: the population is by
// visible pixels, hidden people and the bands are refused with a note — never NaN silently.
TEST(CrowdScoreTest, WithoutSilhouettesPopulationByVisiblePixels) {
  sim::TruthFrame t;
  t.agents = {Person(1, {2, 0}, -1), Person(2, {3, 0}, -1), Person(3, {3, 1}, -1)};
  CrowdScoringConfig c;
  const int px[] = {c.min_visible_px + 10, c.min_visible_px - 1, 0};
  for (int a = 0; a < 3; ++a) {
    t.agents[a].visibility = -1, t.agents[a].unoccluded_px = 0, t.agents[a].silhouette_px = 0;
    t.agents[a].visible_px = px[a];
  }
  cv::Mat index(100, 100, CV_32S, cv::Scalar(-1));
  index(cv::Rect(10, 10, 20, 40)).setTo(0);
  perception::PerceptionOutput out;
  perception::crowd_flow::CrowdFlowOutput own;
  perception::crowd_flow::FlowSample f;
  f.end_px = {20, 30}, f.end_W = {2, 0}, f.group = 0;
  own.flow = {f};
  out.groups.resize(1);
  out.extension = own;
  const CrowdFrameScore s = ScoreCrowdFrame(t, index, out, c);
  EXPECT_FALSE(s.visibility_computed);
  EXPECT_EQ(s.all.people, 1);
  EXPECT_EQ(s.all.detected, 1);
  EXPECT_EQ(s.hidden.people, 0);
  const CrowdSummary u = SummariseCrowd({s, s}, c);
  EXPECT_DOUBLE_EQ(u.all.detected_share, 1.0);
  EXPECT_FALSE(u.visibility_computed);
  EXPECT_NE(u.visibility_note.find("visibility"), std::string::npos);
  EXPECT_NE(u.visibility_note.find(std::to_string(c.min_visible_px)), std::string::npos);
  EXPECT_TRUE(std::isnan(u.hidden.covered_share));
  EXPECT_TRUE(std::isnan(u.band_detected_share[3]));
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
