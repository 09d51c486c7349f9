// Whole-bench scenario tests: scenario file → MuJoCo → EGL renders → Kinect model → perception
// → scoring, on real renders.
#include <gtest/gtest.h>

#include <filesystem>

#include "apps/runner.h"
#include "apps/scenario.h"
#include "common/files.h"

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

}  // namespace
}  // namespace crowdbench::apps
