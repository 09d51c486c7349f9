#include "perception/crowd_flow/group_tracker.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace crowdbench::perception::crowd_flow {
namespace {

// Points of one person: a cols × rows lattice, 5 cm apart, centred on c.
std::vector<Eigen::Vector2d> Person(const Eigen::Vector2d& c, int cols, int rows) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < cols; ++i)
    for (int j = 0; j < rows; ++j)
      pts.push_back(c + 0.05 * Eigen::Vector2d(i - (cols - 1) / 2.0, j - (rows - 1) / 2.0));
  return pts;
}

GroupObservation Group(const std::vector<std::vector<Eigen::Vector2d>>& people,
                       const Eigen::Vector2d& v) {
  GroupObservation g;
  g.velocity_mps = v;
  for (const auto& p : people) g.points_m.insert(g.points_m.end(), p.begin(), p.end());
  for (const auto& p : g.points_m) g.centroid_m += p;
  g.centroid_m /= static_cast<double>(g.points_m.size());
  return g;
}

// Three people walking +x at 1 m/s, frames every 0.1 s (seed 000, Fig. 9a: person 2 splits from
// person 1 and joins person 3):
//   person 1 (25 points) at (t, 0);
//   person 2 (20 points) at (t, 0.5) until 0.2 s, then veering left at 2 m/s: (t, 0.5 + 2(t − 0.2));
//   person 3 (30 points) at (t, 1.8), a group of its own.
// DBSCAN's groups: t ≤ 0.2: {1, 2} and {3}; 0.3–0.5: {1}, {2}, {3}; from 0.6 (2 is 0.5 m from 3):
// {1} and {2, 3}.
TEST(GroupTrackerTest, SplitThenMerge) {
  GroupTracker tracker;
  std::vector<std::vector<int>> ids;
  for (int k = 0; k <= 7; ++k) {
    const double t = 0.1 * k;
    const Eigen::Vector2d p1(t, 0), p3(t, 1.8);
    const Eigen::Vector2d p2(t, t <= 0.2 + 1e-9 ? 0.5 : 0.5 + 2 * (t - 0.2));
    const auto a = Person(p1, 5, 5), b = Person(p2, 5, 4), c = Person(p3, 6, 5);
    std::vector<GroupObservation> groups;
    if (k <= 2) {
      groups = {Group({a, b}, {1, 0}), Group({c}, {1, 0})};
    } else if (k <= 5) {
      groups = {Group({a}, {1, 0}), Group({b}, {1, 2}), Group({c}, {1, 0})};
    } else {
      groups = {Group({a}, {1, 0}), Group({b, c}, {1, 0})};
    }
    ids.push_back(tracker.Update(t, groups).ids);
  }
  const auto& h = tracker.history();
  ASSERT_EQ(h.size(), 4u);
  EXPECT_EQ(h[0].type, GroupEventType::kBirth);
  EXPECT_EQ(h[1].type, GroupEventType::kBirth);
  EXPECT_DOUBLE_EQ(h[0].t_s, 0.0);
  // The split at 0.3 s: group 0 into 0 (person 1, the larger part, keeps the id) and new 2.
  EXPECT_EQ(h[2].type, GroupEventType::kSplit);
  EXPECT_NEAR(h[2].t_s, 0.3, 1e-12);
  EXPECT_EQ(h[2].from_ids, std::vector<int>({0}));
  EXPECT_EQ(h[2].to_ids, std::vector<int>({0, 2}));
  // The merge at 0.6 s: 2 (person 2) and 1 (person 3, the larger) into 1.
  EXPECT_EQ(h[3].type, GroupEventType::kMerge);
  EXPECT_NEAR(h[3].t_s, 0.6, 1e-12);
  EXPECT_EQ(h[3].from_ids, std::vector<int>({1, 2}));
  EXPECT_EQ(h[3].to_ids, std::vector<int>({1}));
  // Splits and merges leave the tracker as the shared type; births do not.
  EXPECT_FALSE(AsGroupChange(h[0]).has_value());
  const std::optional<perception::GroupChange> split = AsGroupChange(h[2]);
  const std::optional<perception::GroupChange> merge = AsGroupChange(h[3]);
  ASSERT_TRUE(split && merge);
  EXPECT_EQ(split->type, perception::GroupChangeType::kSplit);
  EXPECT_EQ(split->to_ids, h[2].to_ids);
  EXPECT_EQ(merge->type, perception::GroupChangeType::kMerge);
  EXPECT_DOUBLE_EQ(merge->t_s, h[3].t_s);
  // Ids frame by frame.
  const std::vector<std::vector<int>> gt_ids = {{0, 1}, {0, 1}, {0, 1}, {0, 2, 1},
                                                {0, 2, 1}, {0, 2, 1}, {0, 1}, {0, 1}};
  EXPECT_EQ(ids, gt_ids);
}

TEST(GroupTrackerTest, BirthDeathAndCentroidFallback) {
  GroupTracker tracker;
  GroupObservation a;  // no points: linked by predicted centroid
  a.centroid_m = {0, 0};
  a.velocity_mps = {1, 0};
  tracker.Update(0.0, {a});
  a.centroid_m = {0.55, 0};  // 0.5 m predicted + 5 cm: within the 1 m gate
  auto u = tracker.Update(0.5, {a});
  EXPECT_TRUE(u.events.empty());
  EXPECT_EQ(u.ids, std::vector<int>({0}));
  GroupObservation far = a;
  far.centroid_m = {5, 5};
  u = tracker.Update(1.0, {far});  // a vanishes, far appears
  ASSERT_EQ(u.events.size(), 2u);
  EXPECT_EQ(u.events[0].type, GroupEventType::kBirth);
  EXPECT_EQ(u.events[0].to_ids, std::vector<int>({1}));
  EXPECT_EQ(u.events[1].type, GroupEventType::kDeath);
  EXPECT_EQ(u.events[1].from_ids, std::vector<int>({0}));
  EXPECT_DOUBLE_EQ(u.events[1].t_s, 1.0);
  EXPECT_THROW(tracker.Update(1.0, {}), Error);  // time must increase
  EXPECT_STREQ(ToString(GroupEventType::kMerge), "merge");
}

TEST(GroupTrackerTest, NeighbouringGroupsStaySeparate) {
  // Two groups 0.8 m apart walking in parallel: never linked to each other.
  GroupTracker tracker;
  for (int k = 0; k < 5; ++k) {
    const double t = 0.1 * k;
    const auto u = tracker.Update(t, {Group({Person({t, 0}, 5, 5)}, {1, 0}),
                                      Group({Person({t, 0.8}, 5, 5)}, {1, 0})});
    EXPECT_EQ(u.ids, std::vector<int>({0, 1}));
    if (k > 0) {
      EXPECT_TRUE(u.events.empty());
    }
  }
}

}  // namespace
}  // namespace crowdbench::perception::crowd_flow
