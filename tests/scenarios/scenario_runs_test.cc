// Whole-bench scenario tests: scenario file → MuJoCo → EGL renders → Kinect model → perception
// → scoring, on real renders.
#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>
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

// The camera's geometry, written out from the robot's start pose and the mount on it
// (docs/robot.md: yaw from the robot's heading towards its left, negative pitch looks down;
// square pixels, fy = (H/2) / tan(fovy/2), docs/ground_truth.md).
struct View {
  Eigen::Vector3d eye, forward;
  double yaw_rad, half_hfov_rad;
  View(const sim::CameraMount& m, const robot::RobotConfig& r) {
    const double heading = r.heading_deg * M_PI / 180;
    yaw_rad = heading + m.yaw_deg * M_PI / 180;
    const double yaw = yaw_rad, pitch = m.pitch_deg * M_PI / 180;
    eye = {r.position_m.x() + std::cos(heading) * m.forward_m - std::sin(heading) * m.left_m,
           r.position_m.y() + std::sin(heading) * m.forward_m + std::cos(heading) * m.left_m, m.height_m};
    forward = {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch)};
    const double f = 0.5 * m.height_px / std::tan(0.5 * m.fovy_deg * M_PI / 180);
    half_hfov_rad = std::atan(0.5 * m.width_px / f);
  }
  double PlanarDepth(const Eigen::Vector3d& p) const { return (p - eye).dot(forward); }
  /// On the floor, within range_m of the sensor and inside the horizontal field of view.
  bool InSector(const Eigen::Vector2d& p, double range_m) const {
    const Eigen::Vector2d d = p - eye.head<2>();
    const double bearing = std::remainder(std::atan2(d.y(), d.x()) - yaw_rad, 2 * M_PI);
    return d.norm() <= range_m && std::abs(bearing) <= half_hfov_rad;
  }
};

// Where an agent walking its polyline at constant speed from t = 0 is at time t.
Eigen::Vector2d AlongPath(const crowds::AgentSpec& a, double t_s) {
  double left = a.speed_mps * t_s;
  for (size_t i = 0; i + 1 < a.path_m.size(); ++i) {
    const Eigen::Vector2d leg = a.path_m[i + 1] - a.path_m[i];
    if (left <= leg.norm()) return a.path_m[i] + left / leg.norm() * leg;
    left -= leg.norm();
  }
  return a.path_m.back();
}

// Three walkers in the open, and a man behind a pillar: checked from their runs' reports in configs/suites/scenarios.yaml
// (ctest: scenario_suite), as a user's CI suite checks a scene.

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
  // Who is there after the 60 s warm-up. The file asks for 1 person/m² in the sensor's field of
  // view out to 5 m: counted here from the positions, over that sector (½ r² · 2 · 29.3° =
  // 12.8 m²), its density must be the target's within a factor of 2 (the controller's excursions:
  // docs/crowds.md, median 0.86 and at most 1.81 over a minute).
  ASSERT_EQ(s.world.crowd.density.size(), 1u);
  const double target_ppm2 = s.world.crowd.density[0].target_ppm2;
  const sim::CameraMount& cam = s.world.camera;
  const View view(cam, s.world.robot);
  const double sector_m2 = 5.0 * 5.0 * view.half_hfov_rad;
  double in_view = 0;
  for (const auto& f : a.truth)
    for (const sim::AgentTruth& t : f.agents)
      if (t.active && view.InSector(t.p_W, 5.0))
        in_view += t.persons;
  in_view /= a.truth.size();
  EXPECT_GT(in_view / sector_m2, 0.5 * target_ppm2);
  EXPECT_LT(in_view / sector_m2, 2.0 * target_ppm2);
  // The hall beyond the view: a party walks ≈ 12 m from a platform (source centre (8.25, ±4.25))
  // by (4, ±0.9) to an exit beside the sensor (sink centre (−1.2, ±5.15)), ≈ 2.2 m of it in the
  // sector (the last 1 m before the via point, the first 1.3 m after it). At one speed the hall
  // would hold 5.4 times the people in view; they are densest, so slowest, in view: at least 3.
  std::set<std::string> kinds;
  int agents = 0, grouped = 0;
  for (const sim::AgentTruth& t : a.truth.back().agents) {
    if (!t.active) continue;
    ++agents;
    grouped += t.group_id >= 0;
    kinds.insert(t.kind);
  }
  EXPECT_GT(agents, 3 * in_view);
  // The flows put 70 % of people in parties of 2–6 (mostly pairs): ~90 people are ~50 draws of a
  // party or one person, and the grouped share's sampling error is ~6 %: more than half.
  EXPECT_GT(grouped, agents / 2);
  // Five kinds besides "person" with weights 3–6 % each: with ~90 agents each is missing with
  // probability ≤ 0.97⁹⁰ = 6 %, so at least three of them are there.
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
    // The population from the file alone: each agent walks its path at its speed from t = 0;
    // a person counts in a frame when the planar depth of the body centre (half stature) is
    // within the sensor's range (6 m) and it is in the field of view. The three of the group
    // enter the range at 1.24 s and 1.99 s (41 + 41 + 30 person-frames of 60 frames); the
    // fourth crosses at 10 m, never in range. A frame at a crossing may go either way
    // (0.08 m of walking per frame): one per agent.
    const View view(s.world.camera, s.world.robot);
    const double range_m = s.CrowdScoring().range_m;
    int expected_people = 0, frames_in_range = 0, expected_leaders = 0;
    double first_in_range_s = -1;
    for (const sim::TruthFrame& f : r.truth) {
      bool any = false;
      for (size_t i = 0; i < s.world.agents.size(); ++i) {
        const crowds::AgentSpec& a = s.world.agents[i];
        const Eigen::Vector2d p = AlongPath(a, f.t_s);
        const Eigen::Vector3d centre(p.x(), p.y(), 0.5 * a.height_m), c_rel = centre - view.eye;
        const double depth = view.PlanarDepth(centre);
        const double side = std::abs(std::atan2(c_rel.y(), c_rel.x()));  // yaw 0
        if (depth > 0 && depth <= range_m && side < view.half_hfov_rad) {
          ++expected_people, any = true;
          expected_leaders += i < 2;  // the file's first two walk side by side in front
        }
      }
      frames_in_range += any;
      if (any && first_in_range_s < 0) first_in_range_s = f.t_s;
    }
    ASSERT_EQ(s.world.agents.size(), 4u);
    EXPECT_NEAR(c.all.people, expected_people, 3);
    // The leading pair walk at 1.2 m/s, six times the method's static speed (0.2 m/s), in full
    // view: detected. The third walks 0.9 m behind the nearer leader; the vectors that end on
    // the edge of it that shows and are lifted from the leader's depth end on the floor 0.9 m
    // in front of it, beyond the 0.3 m footprint: only those on its own measured pixels detect
    // it, so Detected stays below what pixel ownership alone would credit (all three in every
    // frame).
    const int expected_third = expected_people - expected_leaders;
    ASSERT_GT(expected_third, 20);
    EXPECT_GE(c.all.detected, 0.9 * expected_leaders);
    EXPECT_LT(c.all.detected, expected_leaders + expected_third);
    // The third is in the leaders' occlusion polygon (Ext = 0.9 m behind the front) in part of
    // its frames: Covered ≥ Detected.
    EXPECT_GE(c.all.covered, c.all.detected);
    // Per frame the ARI is 1 when the detected members are one group and 0 when they are split
    // (the truth is one group): its mean is the share of frames with the group whole.
    EXPECT_GT(c.mean_ari, 0.5);
    // The occlusion polygon reaches Ext = 0.9 m behind the group's front along the sensor's rays
    // (×1.5 if the third's points need it). Whole, it spans the leading pair (centres 0.75 m
    // apart, radius 0.23 m: ≈ 1.2 m): 1.1–1.6 m². Split, each part still spans its person
    // (≥ 0.44 m × 0.9 m): the union holds ≥ 0.8 m² in any frame with both leaders detected.
    double polygon_m2 = 0;
    int frames_with_polygon = 0;
    for (const scoring::CrowdFrameScore& f : r.methods[0].crowd_scores)
      if (f.polygon_area_m2 > 0) polygon_m2 += f.polygon_area_m2, ++frames_with_polygon;
    ASSERT_GT(frames_with_polygon, 0);
    EXPECT_GT(polygon_m2 / frames_with_polygon, 0.8);
    // False coverage: of 1.1–1.6 m², the parts within 0.3 m of someone are at least the back of
    // the leading pair's discs (2 × 0.26 m², centres ≈ 0.2 m behind the front): the empty share
    // is at most 1 − 0.52 / 1.6 = 0.68.
    EXPECT_LT(c.false_coverage, 0.7);
    EXPECT_EQ(c.changes.truth, 0);  // the file's group has no events
    // Every reported change is spurious. One is reported only when the groups it made have
    // lasted 1 s (change_persistence_s), and groups exist only while someone is in range: each
    // happens after the first frame in range and is reported at least 1 s after it happened.
    // The group holds together: at most one spurious split and its merge back.
    EXPECT_LE(c.changes.reported, 2);
    int frames_with_groups = 0, frames_with_lethal = 0;
    for (size_t i = 0; i < r.methods[0].outputs.size(); ++i) {
      const auto& out = r.methods[0].outputs[i];
      frames_with_groups += !out.groups.empty();
      const auto* own = out.Extension<perception::crowd_flow::CrowdFlowOutput>();
      ASSERT_NE(own, nullptr);
      if (own->costmap)
        frames_with_lethal += own->costmap->CountAtLeast(perception::crowd_flow::Costmap::kLethal) > 0;
      for (const perception::GroupChange& ch : out.group_changes) {
        EXPECT_GT(ch.t_s, first_in_range_s) << "frame " << i;
        EXPECT_GE(r.truth[i].t_s - ch.t_s, 1.0 - 1e-6) << "frame " << i;
      }
    }
    EXPECT_EQ(frames_with_lethal, frames_with_groups);  // every group's polygon is in the costmap
    // Groups from when the first person is within range to the end: the first frame in range
    // may lack the previous frame's cloud at its vectors' start, and the torso's front
    // (0.1–0.2 m nearer than the centre) is in range up to 2 frames earlier.
    EXPECT_GE(frames_with_groups, frames_in_range - 2);
    EXPECT_LE(frames_with_groups, frames_in_range + 3);
  }
}

}  // namespace
}  // namespace crowdbench::apps

