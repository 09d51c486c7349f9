#include "crowds/motion.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "crowds/spawner.h"

namespace crowdbench::crowds {
namespace {

AgentSpec Walker(PathEnd end) {
  AgentSpec s;
  s.id = 1;
  s.path_m = {{0, 0}, {4, 0}, {4, 3}};
  s.speed_mps = 1.0;
  s.end = end;
  return s;
}

TEST(ScriptedPathsTest, WalksPolylineAtConstantSpeed) {
  ScriptedPaths m({Walker(PathEnd::kStop)});
  for (int i = 0; i < 50; ++i) m.Advance(0.1);  // t = 5 s: 1 m up the second leg
  const AgentState& s = m.states()[0];
  EXPECT_NEAR(s.p_W.x(), 4.0, 1e-9);
  EXPECT_NEAR(s.p_W.y(), 1.0, 1e-9);
  EXPECT_NEAR(s.v_W.x(), 0.0, 1e-9);
  EXPECT_NEAR(s.v_W.y(), 1.0, 1e-9);
  EXPECT_NEAR(s.heading_rad, M_PI / 2, 1e-9);
  for (int i = 0; i < 50; ++i) m.Advance(0.1);  // t = 10 s: stopped at the end
  EXPECT_NEAR(m.states()[0].p_W.y(), 3.0, 1e-9);
  EXPECT_EQ(m.states()[0].speed_mps, 0.0);
}

TEST(ScriptedPathsTest, BounceReturnsAndLoopCloses) {
  ScriptedPaths bounce({Walker(PathEnd::kBounce)});
  ScriptedPaths loop({Walker(PathEnd::kLoop)});
  for (int i = 0; i < 80; ++i) bounce.Advance(0.1), loop.Advance(0.1);  // t = 8 s
  // Bounce: 7 m long, so at 8 m walked it is 1 m back from the end, walking back down.
  EXPECT_NEAR(bounce.states()[0].p_W.y(), 2.0, 1e-9);
  EXPECT_NEAR(bounce.states()[0].v_W.y(), -1.0, 1e-9);
  // Loop: 12 m around; at 8 m it is 1 m along the closing edge from (4, 3) to (0, 0).
  EXPECT_NEAR(loop.states()[0].p_W.x(), 4.0 - 0.8, 1e-9);
  EXPECT_NEAR(loop.states()[0].p_W.y(), 3.0 - 0.6, 1e-9);
}

TEST(ScriptedPathsTest, WaitsUntilStartTime) {
  AgentSpec s = Walker(PathEnd::kStop);
  s.start_time_s = 2.0;
  ScriptedPaths m({s});
  for (int i = 0; i < 15; ++i) m.Advance(0.1);
  EXPECT_EQ(m.states()[0].p_W.x(), 0.0);
  EXPECT_EQ(m.states()[0].speed_mps, 0.0);
  for (int i = 0; i < 10; ++i) m.Advance(0.1);
  EXPECT_NEAR(m.states()[0].p_W.x(), 0.5, 1e-9);
}

TEST(ScriptedPathsTest, RejectsCoincidentPoints) {
  AgentSpec s = Walker(PathEnd::kStop);
  s.path_m = {{1, 1}, {1, 1}};
  EXPECT_THROW(ScriptedPaths({s}), Error);
}

TEST(SpawnerTest, DeterministicPerSeed) {
  SpawnerConfig c;
  c.count = 20;
  const auto a = SpawnAgents(c, 9), b = SpawnAgents(c, 9), d = SpawnAgents(c, 10);
  ASSERT_EQ(a.size(), 20u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].path_m, b[i].path_m);
    EXPECT_EQ(a[i].speed_mps, b[i].speed_mps);
    EXPECT_GE((a[i].path_m[1] - a[i].path_m[0]).norm(), c.min_leg_m);
    EXPECT_GE(a[i].speed_mps, 0.5);
    EXPECT_LE(a[i].speed_mps, 2.0);
  }
  EXPECT_NE(a[0].path_m, d[0].path_m);
}

}  // namespace
}  // namespace crowdbench::crowds
