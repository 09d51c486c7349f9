// Whole-bench scenario tests: scenario file → MuJoCo → EGL renders → Kinect model → perception
// → scoring, on real renders.
#include <algorithm>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "apps/runner.h"
#include "apps/scenario.h"
#include "common/files.h"
#include "common/rng.h"
#include "perception/crowd_flow/output.h"

namespace crowdbench::apps {
namespace {
namespace fs = std::filesystem;

TEST(ScenarioRunsTest, ThreeWalkersInTheOpenAreFound) {
  const Scenario s = LoadScenarioFile("configs/three_walkers.yaml");
  const RunResult r = RunScenario(s, {});
  ASSERT_EQ(r.methods.size(), 1u);
  const scoring::Summary& u = r.methods[0].summary;
  // Every frame has all three walkers in view and required.
  for (const auto& f : r.methods[0].scores) EXPECT_EQ(f.agents_required, 3) << "frame " << f.frame;
  EXPECT_GE(u.recall, 0.9);
  EXPECT_GE(u.precision, 0.9);
  EXPECT_LT(u.mean_error_m, 0.25);
}

TEST(ScenarioRunsTest, PersonBehindPillarIsNeverVisible) {
  const Scenario s = LoadScenarioFile("configs/behind_pillar.yaml");
  const RunResult r = RunScenario(s, {});
  int in_view_frames = 0;
  for (const auto& f : r.truth) {
    const sim::AgentTruth& hidden = f.agents[0];
    ASSERT_EQ(hidden.id, 1);
    EXPECT_EQ(hidden.visible_px, 0) << "frame " << f.index;
    EXPECT_EQ(hidden.visibility, 0.0);
    EXPECT_EQ(scoring::AgentRequirement(hidden, s.scoring), 0);
    if (hidden.unoccluded_px > 0) ++in_view_frames;
    // The two others are seen.
    EXPECT_GT(f.agents[1].visibility, 0.5);
    EXPECT_GT(f.agents[2].visibility, 0.5);
  }
  EXPECT_EQ(in_view_frames, static_cast<int>(r.truth.size()));  // in the field of view all along
  for (const auto& f : r.methods[0].scores) {
    EXPECT_EQ(f.agents_required, 2);
    for (int a : f.missed_agents) EXPECT_NE(r.truth[f.frame].agents[a].id, 1);
  }
}

TEST(ScenarioRunsTest, SameScenarioSameFramesCsv) {
  const fs::path base = fs::temp_directory_path() / "crowdbench_determinism";
  fs::remove_all(base);
  Scenario s = DefaultScenario();
  RunOptions o;
  o.frames = 12;
  o.out_dir = base / "a";
  RunScenario(s, o);
  o.out_dir = base / "b";
  RunScenario(s, o);
  for (const char* file : {"frames.csv", "truth.csv", "detections.csv"}) {
    const std::string a = ReadFile(base / "a" / file), b = ReadFile(base / "b" / file);
    EXPECT_GT(a.size(), 100u) << file;
    EXPECT_EQ(a, b) << file;
  }
  fs::remove_all(base);
}


// The rush-hour crowd, rendered: repeatable bit for bit (its CSVs print every value), another
// seed moves everyone, and the crowd is what the file asks for.
TEST(ScenarioRunsTest, StationRushHourIsRepeatableAndMixed) {
  const fs::path base = fs::temp_directory_path() / "crowdbench_station";
  fs::remove_all(base);
  Scenario s = LoadScenarioFile("configs/station_rush_hour.yaml");
  RunOptions o;
  o.frames = 8;
  o.out_dir = base / "a";
  const RunResult a = RunScenario(s, o);
  o.out_dir = base / "b";
  RunScenario(s, o);
  for (const char* file : {"truth.csv", "crowd.csv", "frames.csv", "detections.csv"})
    EXPECT_EQ(ReadFile(base / "a" / file), ReadFile(base / "b" / file)) << file;
  Scenario other = s;
  other.seed += 1;
  other.world.crowd_seed = StreamSeed(other.seed, "crowd");
  o.out_dir = base / "c";
  RunScenario(other, o);
  EXPECT_NE(ReadFile(base / "a" / "truth.csv"), ReadFile(base / "c" / "truth.csv"));
  // Who is there after the warm-up: several kinds, most people in groups, no body overlaps.
  std::set<std::string> kinds;
  int agents = 0, grouped = 0;
  for (const sim::AgentTruth& t : a.truth.back().agents) {
    if (!t.active) continue;
    ++agents;
    grouped += t.group_id >= 0;
    kinds.insert(t.kind);
  }
  EXPECT_GT(agents, 30);
  EXPECT_GT(grouped, agents / 2);  // the flows put 70 % of people in groups
  EXPECT_GE(kinds.size(), 4u);
  for (const auto& f : a.truth) EXPECT_EQ(f.overlapping_pairs, 0) << "frame " << f.index;
  fs::remove_all(base);
}

// Seed 000's Fig. 1: the one behind the leading row is one group with it and partly hidden.
TEST(ScenarioRunsTest, LShapedGroupIsOneGroupWithAPartlyHiddenMember) {
  const Scenario s = LoadScenarioFile("configs/l_shaped_group.yaml");
  const RunResult r = RunScenario(s, {});
  double behind = 0, front = 0;
  for (const auto& f : r.truth) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(f.agents[i].group_id, 1) << "frame " << f.index;
    EXPECT_EQ(f.agents[3].group_id, -1);
    front += f.agents[0].visibility / r.truth.size();
    behind += f.agents[2].visibility / r.truth.size();
  }
  EXPECT_GT(front, 0.8);
  EXPECT_GT(behind, 0.05);  // seen in part …
  EXPECT_LT(behind, 0.7);   // … behind the nearer of the leading pair
}

// Seed 000's method on the L-shaped group of its Fig. 1: every person in view is detected or
// covered, the group comes out as one, and the paper's Farneback flow does as well as DIS.
TEST(ScenarioRunsTest, CrowdFlowFindsTheLShapedGroup) {
  using perception::crowd_flow::FlowAlgorithm;
  for (auto flow : {FlowAlgorithm::kDis, FlowAlgorithm::kFarneback}) {
    Scenario s = LoadScenarioFile("configs/l_shaped_group.yaml");
    s.methods = {"crowd_flow"};
    s.method_configs.Get<perception::crowd_flow::CrowdFlowConfig>("crowd_flow").flow = flow;
    const RunResult r = RunScenario(s, {});  // 4 s: the group walks from 7.5 m into range
    ASSERT_EQ(r.methods.size(), 1u);
    const scoring::CrowdSummary& c = r.methods[0].crowd_summary;
    EXPECT_GT(c.people, 60);
    EXPECT_GE(c.detected_share, 0.9);
    EXPECT_GE(c.covered_share, c.detected_share);
    EXPECT_GT(c.mean_ari, 0.5);
    EXPECT_LT(c.false_coverage, 0.8);
    EXPECT_EQ(c.changes.truth, 0);
    // The group holds together: at most one spurious split or merge outlasts a second (one of
    // the two flows reports one over the 4 s).
    EXPECT_LE(c.changes.reported, 1);
    int frames_with_groups = 0, frames_with_lethal = 0;
    for (const auto& out : r.methods[0].outputs) {
      frames_with_groups += !out.groups.empty();
      const auto* own = out.Extension<perception::crowd_flow::CrowdFlowOutput>();
      ASSERT_NE(own, nullptr);
      if (own->costmap)
        frames_with_lethal += own->costmap->CountAtLeast(perception::crowd_flow::Costmap::kLethal) > 0;
    }
    EXPECT_EQ(frames_with_lethal, frames_with_groups);  // every group's polygon is in the costmap
    EXPECT_GE(frames_with_groups, 35);  // from when the group is within the 6 m range
  }
}

}  // namespace
}  // namespace crowdbench::apps

