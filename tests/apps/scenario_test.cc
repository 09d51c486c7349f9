// Scenario files: the schema of docs/scenario.md, its error messages and the seed-derived parts.
// Runs with the repository root as working directory (configs/, tests/data/ are relative).

#include "apps/scenario.h"
#include "apps/report.h"
#include "apps/runner.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/files.h"
#include "common/rng.h"
#include "crowds/crowd.h"
#include "crowds/kinds.h"

namespace crowdbench::apps {
namespace {

constexpr const char* kSource = "t.yaml";

/// The message ParseScenario throws for `yaml`; a test failure (and "") when it does not throw.
std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, kSource);
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    return message;
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return "";
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

#define EXPECT_CONTAINS(text, part) \
  EXPECT_TRUE(Contains(text, part)) << "expected \"" << (part) << "\" in: " << (text)

void ExpectSameVec(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::string& what) {
  EXPECT_EQ(a.x(), b.x()) << what;
  EXPECT_EQ(a.y(), b.y()) << what;
}

void ExpectSameAgent(const crowds::AgentSpec& a, const crowds::AgentSpec& b) {
  const std::string what = "agent " + std::to_string(a.id);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.kind, b.kind) << what;
  ASSERT_EQ(a.path_m.size(), b.path_m.size()) << what;
  for (size_t i = 0; i < a.path_m.size(); ++i) ExpectSameVec(a.path_m[i], b.path_m[i], what);
  EXPECT_EQ(a.speed_mps, b.speed_mps) << what;
  EXPECT_EQ(a.start_time_s, b.start_time_s) << what;
  EXPECT_EQ(a.end, b.end) << what;
  EXPECT_EQ(a.height_m, b.height_m) << what;
  EXPECT_EQ(a.appearance.shirt_rgb, b.appearance.shirt_rgb) << what;
  EXPECT_EQ(a.appearance.trousers_rgb, b.appearance.trousers_rgb) << what;
  EXPECT_EQ(a.appearance.skin_rgb, b.appearance.skin_rgb) << what;
}

/// Field-by-field equality of everything but `source`.
void ExpectSameScenario(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.frame_rate_hz, b.frame_rate_hz);
  const scenes::HallConfig &ha = a.world.hall, &hb = b.world.hall;
  ExpectSameVec(ha.min_m, hb.min_m, "hall.min_m");
  ExpectSameVec(ha.max_m, hb.max_m, "hall.max_m");
  EXPECT_EQ(ha.wall_height_m, hb.wall_height_m);
  EXPECT_EQ(ha.wall_thickness_m, hb.wall_thickness_m);
  EXPECT_EQ(ha.shadows, hb.shadows);
  ASSERT_EQ(ha.pillars.size(), hb.pillars.size());
  for (size_t i = 0; i < ha.pillars.size(); ++i) {
    ExpectSameVec(ha.pillars[i].center_m, hb.pillars[i].center_m, "pillar");
    EXPECT_EQ(ha.pillars[i].radius_m, hb.pillars[i].radius_m);
  }
  ASSERT_EQ(a.world.agents.size(), b.world.agents.size());
  for (size_t i = 0; i < a.world.agents.size(); ++i) {
    ExpectSameAgent(a.world.agents[i], b.world.agents[i]);
  }
  const sim::CameraMount &ca = a.world.camera, &cb = b.world.camera;
  EXPECT_EQ(ca.forward_m, cb.forward_m);
  EXPECT_EQ(ca.left_m, cb.left_m);
  ExpectSameVec(a.world.robot.position_m, b.world.robot.position_m, "robot.position_m");
  EXPECT_EQ(ca.height_m, cb.height_m);
  EXPECT_EQ(ca.yaw_deg, cb.yaw_deg);
  EXPECT_EQ(ca.pitch_deg, cb.pitch_deg);
  EXPECT_EQ(ca.fovy_deg, cb.fovy_deg);
  EXPECT_EQ(ca.width_px, cb.width_px);
  EXPECT_EQ(ca.height_px, cb.height_px);
  EXPECT_EQ(a.world.quality.offsamples, b.world.quality.offsamples);
  EXPECT_EQ(a.world.quality.numslices, b.world.quality.numslices);
  EXPECT_EQ(a.world.quality.numstacks, b.world.quality.numstacks);
  EXPECT_EQ(a.world.extra_worldbody, b.world.extra_worldbody);
  EXPECT_EQ(a.spawner.count, b.spawner.count);
  ExpectSameVec(a.spawner.region_min_m, b.spawner.region_min_m, "spawner.region_min_m");
  ExpectSameVec(a.spawner.region_max_m, b.spawner.region_max_m, "spawner.region_max_m");
  EXPECT_EQ(a.spawner.speed_mean_mps, b.spawner.speed_mean_mps);
  EXPECT_EQ(a.spawner.speed_sd_mps, b.spawner.speed_sd_mps);
  EXPECT_EQ(a.spawner.height_mean_m, b.spawner.height_mean_m);
  EXPECT_EQ(a.spawner.height_sd_m, b.spawner.height_sd_m);
  EXPECT_EQ(a.spawner.min_leg_m, b.spawner.min_leg_m);
  EXPECT_EQ(a.spawner.first_id, b.spawner.first_id);
  EXPECT_EQ(a.sensor.model, b.sensor.model);
  EXPECT_EQ(a.sensor.seed, b.sensor.seed);
  const render::KinectV1Config &ka = a.sensor.kinect_v1, &kb = b.sensor.kinect_v1;
  EXPECT_EQ(ka.range.min_m, kb.range.min_m);
  EXPECT_EQ(ka.range.max_m, kb.range.max_m);
  EXPECT_EQ(ka.projector_shadow, kb.projector_shadow);
  EXPECT_EQ(ka.lateral_noise, kb.lateral_noise);
  EXPECT_EQ(ka.edge.enabled, kb.edge.enabled);
  EXPECT_EQ(ka.dark_material.min_return, kb.dark_material.min_return);
  EXPECT_EQ(a.sensor.color.enabled, b.sensor.color.enabled);
  EXPECT_EQ(ka.baseline_m, kb.baseline_m);
  EXPECT_EQ(ka.disparity_step_px, kb.disparity_step_px);
  EXPECT_EQ(ka.axial_noise, kb.axial_noise);
  EXPECT_EQ(ka.quantisation, kb.quantisation);
  EXPECT_EQ(a.methods, b.methods);
  const perception::euclidean_clusters::EuclideanClustersConfig &ea = a.method_configs.Get<perception::euclidean_clusters::EuclideanClustersConfig>("euclidean_clusters"), &eb = b.method_configs.Get<perception::euclidean_clusters::EuclideanClustersConfig>("euclidean_clusters");
  EXPECT_EQ(ea.max_range_m, eb.max_range_m);
  EXPECT_EQ(ea.voxel_m, eb.voxel_m);
  EXPECT_EQ(ea.min_point_height_m, eb.min_point_height_m);
  EXPECT_EQ(ea.max_point_height_m, eb.max_point_height_m);
  EXPECT_EQ(ea.cluster_tolerance_m, eb.cluster_tolerance_m);
  EXPECT_EQ(ea.min_points, eb.min_points);
  EXPECT_EQ(ea.merge_distance_m, eb.merge_distance_m);
  EXPECT_EQ(ea.min_height_m, eb.min_height_m);
  EXPECT_EQ(ea.max_height_m, eb.max_height_m);
  EXPECT_EQ(ea.max_footprint_m, eb.max_footprint_m);
  EXPECT_EQ(ea.ground.distance_threshold_m, eb.ground.distance_threshold_m);
  EXPECT_EQ(ea.ground.max_tilt_deg, eb.ground.max_tilt_deg);
  EXPECT_EQ(ea.ground.max_iterations, eb.ground.max_iterations);
  EXPECT_EQ(ea.ground.min_inlier_fraction, eb.ground.min_inlier_fraction);
  EXPECT_EQ(a.scoring.match_radius_m, b.scoring.match_radius_m);
  EXPECT_EQ(a.scoring.min_visibility, b.scoring.min_visibility);
  EXPECT_EQ(a.scoring.min_visible_px, b.scoring.min_visible_px);
  EXPECT_EQ(a.save_frames, b.save_frames);
  EXPECT_EQ(a.visibility, b.visibility);
}

TEST(ScenarioTest, DefaultIsConfigsDefaultYaml) {
  const std::string file_text = ReadFile("configs/default.yaml");
  EXPECT_EQ(DefaultScenarioYaml(), file_text);
  const Scenario built_in = DefaultScenario();
  const Scenario from_file = ParseScenario(file_text, "configs/default.yaml");
  EXPECT_EQ(built_in.source, "<built-in default>");
  EXPECT_EQ(from_file.source, "configs/default.yaml");
  ExpectSameScenario(built_in, from_file);
  ExpectSameScenario(LoadScenarioFile("configs/default.yaml"), from_file);

  // A few values as the file states them, so that "both wrong the same way" fails too.
  EXPECT_EQ(built_in.name, "default");
  EXPECT_EQ(built_in.seed, 7u);
  EXPECT_EQ(built_in.duration_s, 4.0);
  EXPECT_EQ(built_in.frame_rate_hz, 15.0);
  EXPECT_EQ(built_in.world.hall.min_m, Eigen::Vector2d(-2.0, -8.0));
  ASSERT_EQ(built_in.world.hall.pillars.size(), 1u);
  EXPECT_EQ(built_in.world.hall.pillars[0].center_m, Eigen::Vector2d(4.0, 0.8));
  EXPECT_EQ(built_in.sensor.model, render::DepthModel::kKinectV1);
  EXPECT_EQ(built_in.sensor.seed, StreamSeed(7, "sensor"));
  EXPECT_EQ(built_in.world.camera.pitch_deg, -8.0);
  ASSERT_EQ(built_in.world.agents.size(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(built_in.world.agents[i].id, i + 1);
  EXPECT_EQ(built_in.world.agents[2].end, crowds::PathEnd::kBounce);
  EXPECT_EQ(built_in.world.agents[5].start_time_s, 0.5);
  EXPECT_EQ(built_in.world.agents[6].path_m.size(), 1u);
  EXPECT_EQ(built_in.world.agents[6].speed_mps, crowds::AgentSpec{}.speed_mps);
  EXPECT_EQ(built_in.methods, std::vector<std::string>{"euclidean_clusters"});
  EXPECT_EQ(built_in.method_configs.Get<perception::euclidean_clusters::EuclideanClustersConfig>("euclidean_clusters").cluster_tolerance_m, 0.06);
  EXPECT_EQ(built_in.scoring.min_visible_px, 150);
  EXPECT_EQ(built_in.frame_count(), 60);
}

// Every scenario the bench ships loads: a schema change that breaks one fails here, not in a
// user's hands.
TEST(ScenarioTest, EveryShippedScenarioLoads) {
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator("configs")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(LoadScenarioFile(e.path().string()));
    ++files;
  }
  EXPECT_GE(files, 18);  // the 13 of the crowd and seed 000/001 scenes, poses, the 4 KTP-like
}

TEST(ScenarioTest, ThePosesSetHoldsEveryPose) {
  const Scenario s = LoadScenarioFile("configs/poses.yaml");
  std::set<crowds::Pose> poses;
  for (const crowds::AgentSpec& a : s.world.agents) poses.insert(a.pose);
  for (const auto& [name, pose] : crowds::kPoseNames)
    if (pose != crowds::Pose::kUpright) {
      EXPECT_TRUE(poses.count(pose)) << name;
    }
  EXPECT_EQ(s.sensor.model, render::DepthModel::kKinectV2);  // the sensor of the paper's own recordings
}

TEST(ScenarioTest, MissingKeysTakeStructDefaults) {
  Scenario expected;
  expected.sensor.seed = StreamSeed(expected.seed, "sensor");
  for (const char* text : {"", "# nothing but a comment\n", "{}", "scene:\nsensor: {}\n"}) {
    SCOPED_TRACE(text);
    const Scenario s = ParseScenario(text, kSource);
    ExpectSameScenario(s, expected);
    EXPECT_EQ(s.source, kSource);
  }
}

TEST(ScenarioTest, FrameCount) {
  Scenario s;
  s.duration_s = 4.0;
  s.frame_rate_hz = 15.0;
  EXPECT_EQ(s.frame_count(), 60);
  s.duration_s = 0.7;  // 0.7 * 30 = 20.999999999999996 in doubles
  s.frame_rate_hz = 30.0;
  EXPECT_EQ(s.frame_count(), 21);
  s.duration_s = 1.0;
  s.frame_rate_hz = 2.5;
  EXPECT_EQ(s.frame_count(), 2);
  s.duration_s = 0.01;  // less than one frame: still one
  EXPECT_EQ(s.frame_count(), 1);
  EXPECT_EQ(ParseScenario("duration_s: 2\nframe_rate_hz: 30\n", kSource).frame_count(), 60);
}

TEST(ScenarioTest, UnknownTopLevelKey) {
  EXPECT_EQ(ErrorOf("name: x\nscenee: {}\n"),
            "t.yaml:2:1: scenee: unknown key (allowed: name, seed, duration_s, frame_rate_hz, "
            "scene, sensor, robot, agents, spawner, groups, events, flows, density, crowd, render, "
            "perception, scoring, outputs, ground_truth, randomise)");
}

TEST(ScenarioTest, UnknownNestedKey) {
  const std::string e = ErrorOf("seed: 1\nsensor:\n  kinect_v1:\n    max_rang_m: 5\n");
  EXPECT_CONTAINS(e, "t.yaml:4:5: sensor.kinect_v1.max_rang_m: unknown key (allowed: ");
  EXPECT_CONTAINS(e, "range, baseline_m, disparity_step_px, axial_noise, "
                     "noise_includes_quantisation, lateral_noise, correlated_share, correlation_cell_px, "
                     "quantisation, projector_shadow, shadow_matched_min, shadow_matched_max, "
                     "edge, clean_side_edge_share, registration, grazing, dark_material, dropout)");
  EXPECT_CONTAINS(ErrorOf("sensor:\n  kinect_v2:\n    edge: {radius: 2}\n"),
                  "t.yaml:3:12: sensor.kinect_v2.edge.radius: unknown key (allowed: enabled, "
                  "radius_px, jump_ratio)");

  const std::string g = ErrorOf("perception:\n  euclidean_clusters:\n    ground: {tilt: 3}\n");
  EXPECT_CONTAINS(g, "t.yaml:3:14: perception.euclidean_clusters.ground.tilt: unknown key");

  // In a list, from a file: the path as given, the list index, the line.
  try {
    LoadScenarioFile("tests/data/scenarios/unknown_nested_key.yaml");
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    const std::string m = err.what();
    EXPECT_CONTAINS(m, "tests/data/scenarios/unknown_nested_key.yaml:7:5: agents[1].sped_mps: "
                       "unknown key (allowed: id, kind, motion, path_m, speed_mps, start_time_s, "
                       "end, height_m, second_height_m, appearance, pose, facing_deg)");
  }
}

TEST(ScenarioTest, DuplicateKey) {
  const std::string e = ErrorOf("seed: 1\nname: a\nseed: 2\n");
  EXPECT_CONTAINS(e, "t.yaml:3:1: seed: duplicate key (first given at line 1)");
}

TEST(ScenarioTest, NegativeSpeedIsOutOfRange) {
  const std::string e =
      ErrorOf("agents:\n  - {id: 1, path_m: [[0, 0], [1, 0]], speed_mps: -1}\n");
  EXPECT_CONTAINS(e, "t.yaml:2:50: agents[0].speed_mps: -1 is out of range [0, 3]");
}

TEST(ScenarioTest, OtherRangesAndCrossChecks) {
  EXPECT_CONTAINS(ErrorOf("duration_s: 0\n"), "duration_s: 0 is out of range (0, 3600]");
  EXPECT_CONTAINS(ErrorOf("frame_rate_hz: 121\n"), "frame_rate_hz: 121 is out of range (0, 120]");
  EXPECT_CONTAINS(ErrorOf("seed: -1\n"), "seed: -1 is out of range [0, 18446744073709551615]");
  EXPECT_EQ(ParseScenario("seed: 18446744073709551615\n", kSource).seed, UINT64_MAX);
  EXPECT_CONTAINS(ErrorOf("sensor: {width_px: 8}\n"), "sensor.width_px: 8 is out of range [16, 4096]");
  EXPECT_CONTAINS(ErrorOf("sensor: {pitch_deg: -90}\n"), "sensor.pitch_deg: -90 is out of range");
  EXPECT_CONTAINS(ErrorOf("scoring: {min_visibility: 1.5}\n"),
                  "scoring.min_visibility: 1.5 is out of range [0, 1]");
  EXPECT_CONTAINS(ErrorOf("render: {numslices: 2}\n"), "render.numslices: 2 is out of range [4, 64]");
  EXPECT_CONTAINS(ErrorOf("agents: [{path_m: [[3, 0]], appearance: {skin_rgb: [1, 0.5, 2]}}]\n"),
                  "agents[0].appearance.skin_rgb[2]: 2 is out of range [0, 1]");
  EXPECT_CONTAINS(ErrorOf("sensor:\n  kinect_v1:\n    range: {min_m: 2, max_m: 1}\n"),
                  "t.yaml:3:30: sensor.kinect_v1.range.max_m: 1 must be greater than min_m");
  EXPECT_CONTAINS(ErrorOf("sensor:\n  kinect_v1:\n    grazing: {limit_deg: 90}\n"),
                  "sensor.kinect_v1.grazing.limit_deg: 90 is out of range (0, 90)");
  EXPECT_CONTAINS(ErrorOf("sensor:\n  color: {read_rgb: [0.1, 0.2]}\n"),
                  "sensor.color.read_rgb: ");
  EXPECT_CONTAINS(ErrorOf("sensor: {fovy_deg: 50, f_px: 500}\n"),
                  "sensor.f_px: give fovy_deg or f_px, not both");
  EXPECT_CONTAINS(ErrorOf("scene:\n  hall: {min_m: [0, 0], max_m: [10, 0.2]}\n"),
                  "scene.hall.max_m: max_m must exceed min_m by at least 0.5 m");
  EXPECT_CONTAINS(ErrorOf("scene:\n  pillars:\n    - {center_m: [30, 0]}\n"),
                  "t.yaml:3:18: scene.pillars[0].center_m: centre [30, 0] lies outside the hall");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - path_m: [[1, 1], [1, 1]]\n"),
                  "t.yaml:2:22: agents[0].path_m[1]: [1, 1] repeats the point before it");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - path_m: []\n"), "agents[0].path_m: needs at least one");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - {id: 1}\n"), "t.yaml:2:5: agents[0]: path_m is required");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - {path_m: [[3, 0]], end: wrap}\n"),
                  "agents[0].end: unknown value \"wrap\" (allowed: stop, loop, bounce, leave)");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - {path_m: [[3, 0]], kind: robot}\n"),
                  "agents[0].kind: unknown value \"robot\" (allowed: person, child, standing, wheelchair, push_wheelchair, crutches, walking_frame)");
  EXPECT_CONTAINS(ErrorOf("sensor: {model: kinect2}\n"),
                  "sensor.model: unknown value \"kinect2\" (allowed: kinect_v1, kinect_v2, ideal)");
  EXPECT_CONTAINS(ErrorOf("perception: {methods: [yolo]}\n"),
                  "perception.methods[0]: unknown method \"yolo\" (allowed: euclidean_clusters, crowd_flow, hog, mobility_aids, head_vfh_svm, pcl_people)");
  EXPECT_CONTAINS(ErrorOf("perception:\n  crowd_flow: {flow: lucas_kanade}\n"),
                  "perception.crowd_flow.flow: unknown value \"lucas_kanade\" (allowed: dis, farneback)");
  EXPECT_CONTAINS(ErrorOf("perception:\n  crowd_flow: {step_px: 0}\n"),
                  "perception.crowd_flow.step_px: 0 is out of range [1, 64]");
  EXPECT_CONTAINS(ErrorOf("spawner: {count: 3, region_min_m: [0, 0], region_max_m: [1, 1]}\n"),
                  "t.yaml:1:10: spawner.min_leg_m: 2 (the default) is too long for the region: at most half its diagonal, 0.707 m");
  EXPECT_CONTAINS(ErrorOf("a: 1\n---\nb: 2\n"), "t.yaml:3:1: a scenario holds one YAML document");
  // Poses (docs/poses.md): an unknown name, a pose for a kind that cannot take it, a pose that
  // stays put on a path, and a sitting person with nothing to sit on.
  EXPECT_CONTAINS(ErrorOf("agents:\n  - {path_m: [[3, 0]], pose: cartwheel}\n"),
                  "agents[0].pose: unknown value \"cartwheel\" (allowed: upright, running, bending, leaning, "
                  "sitting, crouching, hands_up, waving, carrying_box, carrying_bag, talking, touching)");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - {path_m: [[3, 0]], kind: wheelchair, pose: waving}\n"),
                  "agents[0].pose: waving applies to kinds person, child and standing, not wheelchair");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - {path_m: [[3, 0], [5, 0]], pose: bending}\n"),
                  "agents[0].pose: bending keeps the person in place: give path_m one point");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - {path_m: [[3, 0], [5, 0]], facing_deg: 90}\n"),
                  "agents[0].facing_deg: applies to a one-point path only");
  EXPECT_CONTAINS(ErrorOf("agents:\n  - {path_m: [[3, 0]], pose: sitting}\n"),
                  "agents[0].pose: sitting needs something to sit on: no obstacle 0.3 to 0.6 m high under "
                  "the seat at [2.85, 0], 0.15 m behind the agent");
  // A table is no seat; a bench of seat height is, and gives its height to the seat.
  EXPECT_CONTAINS(ErrorOf("scene:\n  obstacles:\n    - {min_m: [2.5, -0.5], max_m: [3.1, 0.5], height_m: 0.75}\n"
                          "agents:\n  - {path_m: [[3, 0]], pose: sitting}\n"),
                  "sitting needs something to sit on");
  const Scenario seated = ParseScenario(
      "scene:\n  obstacles:\n    - {min_m: [2.5, -0.8], max_m: [3.0, 0.8], height_m: 0.42}\n"
      "agents:\n  - {path_m: [[3, 0]], pose: sitting}\n", kSource);
  EXPECT_EQ(seated.world.agents[0].pose, crowds::Pose::kSitting);
  EXPECT_DOUBLE_EQ(seated.world.agents[0].seat_height_m, 0.42);

  // An empty method list is allowed, and the model switch works.
  const Scenario s = ParseScenario("perception: {methods: []}\nsensor: {model: ideal}\n", kSource);
  EXPECT_TRUE(s.methods.empty());
  EXPECT_EQ(s.sensor.model, render::DepthModel::kIdeal);
}

// Walls, doors and obstacles the file gets wrong: one line each, at the key's place.
// A scripted agent follows its path exactly: a leg through a wall or an obstacle is refused with
// the leg and the piece; through a door (1.2 m, the footprint 0.23 m round) it is not.
// Registered, the IR camera renders into the colour camera's image: a colour camera smaller than
// the Kinect v2's 512 x 424 IR camera is refused when the file is read.
TEST(ScenarioTest, RegisteredColourCameraMustHoldTheIrImage) {
  EXPECT_TRUE(Contains(ErrorOf("sensor:\n  model: kinect_v2\n  width_px: 320\n  height_px: 240\n"
                               "  kinect_v2:\n    registration: {enabled: true}\n"),
                       "sensor.width_px: with registration the colour camera (320 x 240 px) must be at "
                       "least the IR camera's 512 x 424"));
}

TEST(ScenarioTest, ScriptedPathsThroughWallsAreRefused) {
  const std::string agent = "agents:\n  - {path_m: [[4, 0], [8, 0]]}\n";
  EXPECT_TRUE(Contains(ErrorOf("scene:\n  walls: [{points_m: [[6, -3], [6, 3]]}]\n" + agent),
                       "t.yaml:4:14: agents[0].path_m: the leg [4, 0] to [8, 0] passes through the "
                       "wall from [6, -3] to [6, 3] (a scripted agent follows its path exactly"));
  EXPECT_TRUE(Contains(ErrorOf("scene:\n  obstacles: [{min_m: [5, -1], max_m: [7, 1]}]\n" + agent),
                       "passes through the obstacle's side"));
  EXPECT_NO_THROW(ParseScenario(
      "scene:\n  walls: [{points_m: [[6, -3], [6, 3]], doors: [{at_m: 3, width_m: 1.2}]}]\n" + agent,
      kSource));
}

TEST(ScenarioTest, BadWallsDoorsAndObstaclesAreNamedWhereTheyStand) {
  const std::string hall = "(min_m [-2, -8], max_m [18, 8])";  // the default hall
  const std::string walls = "scene:\n  walls:\n    - points_m: ", obstacles = "scene:\n  obstacles:\n    - ";
  const std::string wall = walls + "[[0, 0], [4, 0]]\n      doors: ";
  const std::pair<std::string, std::string> cases[] = {
      {walls + "[[0, 0], [30, 0]]\n",
       "t.yaml:3:26: scene.walls[0].points_m[1]: [30, 0] lies outside the hall " + hall},
      {walls + "[[1, 1]]\n", "t.yaml:3:17: scene.walls[0].points_m: a wall needs at least 2 points"},
      {wall + "[{at_m: 2, width_m: 5}]\n",
       "t.yaml:4:34: scene.walls[0].doors[0].width_m: a door 5 m wide does not fit in the wall (4 m "
       "long)"},
      {wall + "[{at_m: 3.8, width_m: 1}]\n",
       "t.yaml:4:22: scene.walls[0].doors[0].at_m: the door spans 3.3 to 4.3 m along the wall, past "
       "its ends (0 to 4 m)"},
      {wall + "[{at_m: 1, width_m: 1}, {at_m: 1.8, width_m: 1}]\n",
       "t.yaml:4:45: scene.walls[0].doors[1].at_m: the door (1.3 to 2.3 m along the wall) overlaps "
       "doors[0] (0.5 to 1.5 m)"},
      {obstacles + "polygon_m: [[0, 0], [2, 2], [2, 0], [0, 2]]\n",
       "t.yaml:3:18: scene.obstacles[0].polygon_m: the outline crosses itself: edge 0 ([0, 0] to "
       "[2, 2]) meets edge 2 ([2, 0] to [0, 2])"},
      {obstacles + "{min_m: [1, 1], max_m: [30, 2]}\n",
       "t.yaml:3:30: scene.obstacles[0].max_m: [30, 2] lies outside the hall " + hall},
      {obstacles + "polygon_m: [[0, 0], [1, 0], [1, 20]]\n",
       "t.yaml:3:35: scene.obstacles[0].polygon_m[2]: [1, 20] lies outside the hall " + hall},
      {obstacles + "{min_m: [1, 1], max_m: [3, 2], polygon_m: [[0, 0], [1, 0], [1, 1]]}\n",
       "t.yaml:3:7: scene.obstacles[0]: give exactly one of {min_m, max_m} or {polygon_m}"},
      {obstacles + "{min_m: [1, 1]}\n",
       "t.yaml:3:7: scene.obstacles[0].max_m: a box needs both min_m and max_m"},
      // The sensor (on the robot's centre by default) inside a wall or a block taller than it.
      {walls + "[[6, -8], [6, 8]]\nrobot: {position_m: [6, 0]}\n",
       "t.yaml:4:21: robot.position_m: puts the sensor at [6, 0], inside the wall from [6, -8] to "
       "[6, 8]"},
      {obstacles + "{min_m: [5, -1], max_m: [7, 1], height_m: 2}\nrobot: {position_m: [6, 0]}\n",
       "t.yaml:4:21: robot.position_m: puts the sensor at [6, 0], inside the obstacle at [5, -1]"},
  };
  for (const auto& [yaml, error] : cases) EXPECT_EQ(ErrorOf(yaml), error) << yaml;
}

// A room [2, 5] × [2, 5] without a door: nothing gets in or out.
TEST(ScenarioTest, WaysThatWallsCloseAreRefused) {
  const std::string room =
      "scene:\n  walls:\n    - {points_m: [[2, 2], [5, 2], [5, 5], [2, 5]], closed: true}\n";
  const std::string in_room = "{min_m: [3, 3], max_m: [4, 4]}", outside = "{min_m: [10, -5], max_m: [12, 5]}";
  EXPECT_EQ(ErrorOf(room + "flows:\n  - name: out\n    source: " + in_room + "\n    sink: " + outside + "\n"),
            "t.yaml:7:11: flows[0].sink: flow out: no route from the source to the sink (walls or "
            "obstacles close the way)");
  EXPECT_EQ(ErrorOf(room + "flows:\n  - name: in\n    source: " + outside + "\n    via_m: [[3.5, 3.5]]\n"
                    "    sink: " + outside + "\n"),
            "t.yaml:7:13: flows[0].via_m[0]: flow in: no route from the source to via_m[0] [3.5, "
            "3.5] (walls or obstacles close the way)");
  EXPECT_EQ(ErrorOf(room + "agents:\n  - {motion: social_force, path_m: [[10, 0], [3.5, 3.5]]}\n"),
            "t.yaml:5:46: agents[0].path_m[1]: agent 1: no route from [10, 0] to [3.5, 3.5] (walls "
            "or obstacles close the way)");
  // With a door in the room's first side the same flow and agent are fine.
  const std::string door =
      "scene:\n  walls:\n    - {points_m: [[2, 2], [5, 2], [5, 5], [2, 5]], closed: true, "
      "doors: [{at_m: 1.5, width_m: 1}]}\n";
  EXPECT_NO_THROW(ParseScenario(door + "flows:\n  - name: out\n    source: " + in_room + "\n    sink: " +
                                    outside + "\n", kSource));
  EXPECT_NO_THROW(ParseScenario(door + "agents:\n  - {motion: social_force, path_m: [[10, 0], [3.5, 3.5]]}\n",
                                kSource));
}

// The inner walls become box geoms, cut at their doors, as thick and tall as declared.
TEST(ScenarioTest, WallsAndObstaclesAreBoxesInTheModel) {
  scenes::HallConfig hall;
  hall.min_m = {0, 0};
  hall.max_m = {10, 6};
  scenes::InnerWall wall;
  wall.points_m = {{5, 0}, {5, 6}};
  wall.thickness_m = 0.2;
  wall.height_m = 2.5;
  wall.doors = {{3.0, 1.0}};  // from y = 2.5 to 3.5
  hall.walls = {wall};
  scenes::Obstacle kiosk;
  kiosk.min_m = Eigen::Vector2d(7, 1);
  kiosk.max_m = Eigen::Vector2d(8, 3);
  kiosk.height_m = 1.2;
  scenes::Obstacle bench;
  bench.polygon_m = {{1, 1}, {3, 1}, {2, 2}};
  hall.obstacles = {kiosk, bench};
  const std::string xml = scenes::HallMjcf(hall).worldbody;
  // Pieces end 0.1 m (half the thickness) before the door's edges, boxes reach 0.1 m past them:
  // y from −0.1 to 2.5, centre 1.2, half-length 1.3; and 3.5 to 6.1, centre 4.8.
  EXPECT_CONTAINS(xml, "<geom name=\"partition_0\" type=\"box\" pos=\"5 1.2 1.25\" size=\"1.3 0.1 1.25\"");
  EXPECT_CONTAINS(xml, "<geom name=\"partition_1\" type=\"box\" pos=\"5 4.8 1.25\" size=\"1.3 0.1 1.25\"");
  EXPECT_FALSE(Contains(xml, "partition_2"));
  EXPECT_CONTAINS(xml, "<geom name=\"obstacle_0\" type=\"box\" pos=\"7.5 2 0.6\" size=\"0.5 1 0.6\"");
  // The triangle: three edges, kObstacleEdge_m thick.
  EXPECT_CONTAINS(xml, "<geom name=\"obstacle_1_2\" type=\"box\"");
  EXPECT_FALSE(Contains(xml, "obstacle_1_3"));
  EXPECT_CONTAINS(xml, "size=\"1.05 0.05 0.5\"");  // edge 0: 2 m long, + 0.05 each end
  // Nothing in the scene collides.
  size_t geoms = 0;
  for (size_t at = xml.find("<geom"); at != std::string::npos; at = xml.find("<geom", at + 1)) {
    ++geoms;
    EXPECT_NE(xml.find("contype=\"0\" conaffinity=\"0\"", at), std::string::npos);
  }
  EXPECT_EQ(geoms, 1u + 4u + 2u + 1u + 3u);  // floor, hall walls, pieces, kiosk, triangle edges
}

TEST(ScenarioTest, WrongTypesNameTheExpectedType) {
  EXPECT_CONTAINS(ErrorOf("duration_s: long\n"),
                  "t.yaml:1:13: duration_s: expected a number, got \"long\"");
  EXPECT_CONTAINS(ErrorOf("duration_s: \"4\"\n"),
                  "duration_s: expected a number, got the quoted string \"4\"");
  EXPECT_CONTAINS(ErrorOf("agents: {id: 1}\n"), "t.yaml:1:9: agents: expected a list of agents, "
                                                "got a map");
  EXPECT_CONTAINS(ErrorOf("scene: [1, 2]\n"), "scene: expected a map (keys: hall, pillars, walls, "
                                              "obstacles, look), got a list");
  EXPECT_CONTAINS(ErrorOf("sensor: {width_px: 640.5}\n"),
                  "sensor.width_px: expected an integer, got 640.5");
  EXPECT_CONTAINS(ErrorOf("seed: 1.5\n"), "seed: expected a non-negative integer, got 1.5");
  EXPECT_CONTAINS(ErrorOf("outputs: {save_frames: yes}\n"),
                  "outputs.save_frames: expected a boolean (true or false), got \"yes\"");
  EXPECT_CONTAINS(ErrorOf("ground_truth: {visibility: 1}\n"),
                  "ground_truth.visibility: expected a boolean (true or false), got 1");
  EXPECT_CONTAINS(ErrorOf("scene:\n  hall: {min_m: [0, 0, 0]}\n"),
                  "scene.hall.min_m: expected [x, y] (a list of 2 numbers), got a list of 3 items");
  EXPECT_CONTAINS(ErrorOf("robot: {position_m: 3}\n"),
                  "robot.position_m: expected [x, y] (a list of 2 numbers), got 3");
  EXPECT_CONTAINS(ErrorOf("name: [a]\n"), "name: expected a string, got a list");
  EXPECT_CONTAINS(ErrorOf("- 1\n- 2\n"), "t.yaml:1:1: expected a map (keys: name, seed,");
  EXPECT_CONTAINS(ErrorOf("duration_s:\n"), "t.yaml:1:1: duration_s: expected a number, got "
                                            "nothing (null)");
}

TEST(ScenarioTest, YamlSyntaxErrorGivesFileAndLine) {
  const std::string e = ErrorOf("name: x\nagents: [1, 2\nseed: 3\n");
  EXPECT_EQ(e.rfind("t.yaml:3:", 0), 0u) << e;
  EXPECT_CONTAINS(e, "YAML syntax error: end of sequence flow not found");

  try {
    LoadScenarioFile("tests/data/scenarios/syntax_error.yaml");
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    const std::string m = err.what();
    EXPECT_EQ(m.rfind("tests/data/scenarios/syntax_error.yaml:5:", 0), 0u) << m;
    EXPECT_CONTAINS(m, "YAML syntax error: ");
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(ScenarioTest, MissingFile) {
  try {
    LoadScenarioFile("tests/data/scenarios/no_such_scenario.yaml");
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    EXPECT_STREQ(err.what(), "cannot read tests/data/scenarios/no_such_scenario.yaml: no such file");
  }
}

TEST(ScenarioTest, DuplicateIdsNameBothAgents) {
  const std::string e = ErrorOf(
      "agents:\n"
      "  - {id: 3, path_m: [[3, 0]]}\n"
      "  - {id: 4, path_m: [[1, 0]]}\n"
      "  - {id: 3, path_m: [[2, 0]]}\n");
  EXPECT_CONTAINS(e, "t.yaml:4:10: agents[2].id: 3 is already the id of agents[0] (line 2)");

  // An implicit id (index + 1) collides too.
  const std::string f = ErrorOf(
      "agents:\n"
      "  - {id: 2, path_m: [[3, 0]]}\n"
      "  - {path_m: [[1, 0]]}\n");
  EXPECT_CONTAINS(f, "t.yaml:3:5: agents[1].id: 2 (list index + 1, as id is not given) is already "
                     "the id of agents[0] (line 2)");

  // Implicit ids are the index + 1.
  const Scenario s = ParseScenario("agents: [{path_m: [[3, 0]]}, {path_m: [[1, 0]]}]\n", kSource);
  ASSERT_EQ(s.world.agents.size(), 2u);
  EXPECT_EQ(s.world.agents[0].id, 1);
  EXPECT_EQ(s.world.agents[1].id, 2);
}

std::string SpawnerYaml(int seed) {
  return "seed: " + std::to_string(seed) +
         "\n"
         "agents: [{id: 5, path_m: [[3, 0]]}]\n"
         "spawner:\n"
         "  count: 6\n"
         "  region_min_m: [0, -3]\n"
         "  region_max_m: [8, 3]\n"
         "  first_id: 100\n";
}

TEST(ScenarioTest, SpawnerAppendsAgentsDeterministically) {
  const Scenario a = ParseScenario(SpawnerYaml(11), kSource);
  ASSERT_EQ(a.world.agents.size(), 7u);
  EXPECT_EQ(a.world.agents[0].id, 5);
  EXPECT_EQ(a.spawner.count, 6);
  for (int i = 0; i < 6; ++i) {
    const crowds::AgentSpec& s = a.world.agents[1 + i];
    EXPECT_EQ(s.id, 100 + i);
    ASSERT_EQ(s.path_m.size(), 2u);
    EXPECT_GE(s.path_m[0].x(), 0.0);
    EXPECT_LE(s.path_m[0].x(), 8.0);
  }
  // The spawner's own stream: what SpawnAgents gives for the "spawner" stream of seed 11.
  const std::vector<crowds::AgentSpec> direct =
      crowds::SpawnAgents(a.spawner, StreamSeed(11, "spawner"));
  for (int i = 0; i < 6; ++i) ExpectSameAgent(a.world.agents[1 + i], direct[i]);

  ExpectSameScenario(ParseScenario(SpawnerYaml(11), kSource), a);
  const Scenario b = ParseScenario(SpawnerYaml(12), kSource);
  ASSERT_EQ(b.world.agents.size(), 7u);
  int differing = 0;
  for (int i = 1; i < 7; ++i) {
    differing += a.world.agents[i].path_m[0] != b.world.agents[i].path_m[0];
  }
  EXPECT_EQ(differing, 6);

  // Without a spawner section, or with count 0, nothing is spawned.
  EXPECT_EQ(ParseScenario("spawner: {count: 0}\n", kSource).world.agents.size(), 0u);
}

TEST(ScenarioTest, SpawnedIdsMustNotCollide) {
  const std::string e = ErrorOf(
      "agents:\n"
      "  - {id: 102, path_m: [[3, 0]]}\n"
      "spawner: {count: 6, first_id: 100}\n");
  EXPECT_CONTAINS(e, "t.yaml:3:31: spawner.first_id: spawned ids 100 to 105 include the id 102 of "
                     "agents[0] (line 2)");
  // With first_id left at its default (1000), the spawner section is pointed at.
  const std::string f = ErrorOf(
      "agents:\n"
      "  - {id: 1001, path_m: [[3, 0]]}\n"
      "spawner: {count: 2}\n");
  EXPECT_CONTAINS(f, "t.yaml:3:10: spawner.first_id: spawned ids 1000 to 1001 include the id 1001");
}

// Reading a scenario costs time bounded by its size, however crowded the scene it asks for.
// Each case below used to take minutes to hours; found with tests/fuzz/scenario_fuzz.
double SecondsToParse(const std::string& yaml, Scenario* out = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  Scenario sc = ParseScenario(yaml, kSource);
  if (out) *out = std::move(sc);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The social-force spawner looked at every earlier agent's footprint, rebuilt, for each of its
// 2000 tries per agent: 300 agents in 12 m × 7 m took a minute under the sanitizers, 2000 hours.
TEST(ScenarioTest, JammedSocialForceSpawnTakesBoundedTime) {
  Scenario sc;
  const double seconds = SecondsToParse(
      "scene: {hall: {min_m: [0, -3.5], max_m: [12, 3.5]}}\n"
      "robot: {position_m: [0.3, 0]}\n"
      "sensor: {height_m: 1.2}\n"
      "spawner: {count: 2000, motion: social_force, region_min_m: [0, -3.5], region_max_m: [12, 3.5]}\n"
      "perception: {methods: []}\n",
      &sc);
  EXPECT_LT(seconds, 60.0);
  ASSERT_EQ(sc.world.agents.size(), 2000u);
  for (const crowds::AgentSpec& a : sc.world.agents) {
    EXPECT_TRUE(a.path_m[0].x() >= 0 && a.path_m[0].x() <= 12 && std::abs(a.path_m[0].y()) <= 3.5);
  }
}

// The trial assembly of the crowd settled its start, pushing overlapping agents apart in
// passes over every overlapping pair: 20 000 agents given at one spot (a list of aliases) made
// 2 × 10^8 pairs. The reader now runs the crowd's checks only.
TEST(ScenarioTest, AgentsStartingAtOneSpotParseWithoutSettling) {
  std::string yaml = "agents: [&a {motion: social_force, path_m: [[2, 0], [8, 0]]}";
  for (int i = 1; i < 20000; ++i) yaml += ", *a";
  yaml += "]\nperception: {methods: []}\n";
  Scenario sc;
  EXPECT_LT(SecondsToParse(yaml, &sc), 60.0);
  ASSERT_EQ(sc.world.agents.size(), 20000u);
  EXPECT_EQ(sc.world.agents.back().id, 20000);
  // The checks still run: a group naming an agent that is not there.
  EXPECT_CONTAINS(ErrorOf(yaml + "groups: [{id: 1, agents: [1, 20001]}]\n"), "groups[0].agents[1]");
}

// The flows' pools were all built (and the crowd assembled from them) before the limit of
// 20 000 bodies was checked: 300 flows of capacity 5000 in 16 kB of aliases took 1.5 million
// bodies and more than 2 GB. The limit now stops the pools as they are added.
TEST(ScenarioTest, FlowPoolsStopAtTheBodyLimit) {
  std::string yaml =
      "flows:\n"
      "  - {name: f0, source: &s {min_m: [0, -3], max_m: [1, 3]}, sink: &k {min_m: [7, -3], max_m: [8, 3]}, capacity: 5000}\n";
  for (int i = 1; i < 300; ++i) {
    yaml += "  - {name: f" + std::to_string(i) + ", source: *s, sink: *k, capacity: 5000}\n";
  }
  EXPECT_EQ(ErrorOf(yaml), "t.yaml:1:1: the scene would hold 25000 bodies (agents, spawned and the "
                           "flows' pools); at most 20000");
}

// Routing round walls is bounded while reading: a wall across a 2 km hall with its door at the
// far end, and walkers whose legs cross it near the other end, each route a search of millions
// of the 1 m cells; the reader refuses once the searches together pass 10 M cells (about a
// second) instead of spending minutes.
TEST(ScenarioTest, RoutingRoundWallsIsBoundedWhileReading) {
  std::string yaml =
      "scene:\n"
      "  hall: {min_m: [-1000, -1000], max_m: [1000, 1000]}\n"
      "  walls: [{points_m: [[0, -1000], [0, 1000]], doors: [{at_m: 1990, width_m: 3}]}]\n"
      "robot: {position_m: [-900, -990]}\n"
      "perception: {methods: []}\n"
      "agents:\n";
  for (int i = 0; i < 8; ++i)
    yaml += "  - {id: " + std::to_string(i + 1) + ", motion: social_force, path_m: [[-5, " +
            std::to_string(-900 + i) + "], [5, " + std::to_string(-900 + i) + "]]}\n";
  const auto start = std::chrono::steady_clock::now();
  EXPECT_CONTAINS(ErrorOf(yaml), "would look at more than 10000000 grid cells of 1 m");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 60.0);
}

TEST(ScenarioTest, AppearanceDependsOnlyOnSeedAndId) {
  const Scenario a = ParseScenario(
      "seed: 21\nagents:\n"
      "  - {id: 4, path_m: [[3, 0]]}\n"
      "  - {id: 9, path_m: [[1, 0]]}\n",
      kSource);
  // Same seed and ids, other order, other fields, and an agent in front.
  const Scenario b = ParseScenario(
      "seed: 21\nname: other\nagents:\n"
      "  - {id: 1, path_m: [[5, 5]]}\n"
      "  - {id: 9, path_m: [[3, 0], [4, 0]], speed_mps: 2, height_m: 1.5}\n"
      "  - {id: 4, path_m: [[7, 1]], end: loop}\n",
      kSource);
  const Scenario c = ParseScenario("seed: 22\nagents: [{id: 4, path_m: [[3, 0]]}]\n", kSource);
  const crowds::Appearance& a4 = a.world.agents[0].appearance;
  const crowds::Appearance& a9 = a.world.agents[1].appearance;
  EXPECT_EQ(a4.shirt_rgb, b.world.agents[2].appearance.shirt_rgb);
  EXPECT_EQ(a4.trousers_rgb, b.world.agents[2].appearance.trousers_rgb);
  EXPECT_EQ(a4.skin_rgb, b.world.agents[2].appearance.skin_rgb);
  EXPECT_EQ(a9.shirt_rgb, b.world.agents[1].appearance.shirt_rgb);
  EXPECT_NE(a4.shirt_rgb, a9.shirt_rgb);                            // other id
  EXPECT_NE(a4.shirt_rgb, c.world.agents[0].appearance.shirt_rgb);  // other seed

  // The documented stream.
  Rng rng(StreamSeed(21, "appearance") ^ Mix64(4));
  const crowds::Appearance expected = crowds::RandomAppearance(rng);
  EXPECT_EQ(a4.shirt_rgb, expected.shirt_rgb);
  EXPECT_EQ(a4.trousers_rgb, expected.trousers_rgb);

  // Given colours replace the drawn ones; colours left out stay as drawn.
  const Scenario d = ParseScenario(
      "seed: 21\nagents:\n"
      "  - {id: 4, path_m: [[3, 0]], appearance: {shirt_rgb: [1, 0, 0.5]}}\n",
      kSource);
  EXPECT_EQ(d.world.agents[0].appearance.shirt_rgb, Eigen::Vector3f(1.0f, 0.0f, 0.5f));
  EXPECT_EQ(d.world.agents[0].appearance.trousers_rgb, expected.trousers_rgb);
  EXPECT_EQ(d.world.agents[0].appearance.skin_rgb, expected.skin_rgb);
}

TEST(ScenarioTest, SeedOverrideThroughEmitter) {
  // What the CLI does for --seed: edit the node, emit, parse again.
  YAML::Node root = YAML::Load(DefaultScenarioYaml());
  root["seed"] = 99;
  YAML::Emitter out;
  out << root;
  ASSERT_TRUE(out.good()) << out.GetLastError();
  const Scenario s = ParseScenario(out.c_str(), "<default, --seed 99>");
  const Scenario d = DefaultScenario();
  EXPECT_EQ(s.seed, 99u);
  EXPECT_EQ(s.sensor.seed, StreamSeed(99, "sensor"));
  ASSERT_EQ(s.world.agents.size(), d.world.agents.size());
  EXPECT_EQ(s.world.agents[0].path_m, d.world.agents[0].path_m);
  EXPECT_NE(s.world.agents[0].appearance.shirt_rgb, d.world.agents[0].appearance.shirt_rgb);
  EXPECT_EQ(s.method_configs.Get<perception::euclidean_clusters::EuclideanClustersConfig>("euclidean_clusters").voxel_m, d.method_configs.Get<perception::euclidean_clusters::EuclideanClustersConfig>("euclidean_clusters").voxel_m);
  EXPECT_EQ(s.world.hall.pillars.size(), d.world.hall.pillars.size());

  // The checks still apply to emitted text.
  root["scenee"] = 1;
  YAML::Emitter bad;
  bad << root;
  EXPECT_CONTAINS(ErrorOf(bad.c_str()), "scenee: unknown key");
}

// ---- Domain randomisation ----------------------------------------------------------------------

TEST(RandomiseTest, DrawsStayInTheirRangesDifferPerSeedAndRepeatPerSeed) {
  const auto parse = [](int seed, const std::string& extra) {
    return ParseScenario("seed: " + std::to_string(seed) + "\nrandomise: {enabled: true" + extra + "}\n", kSource);
  };
  const Randomisation ranges;
  std::set<double> heights;
  for (int seed = 1; seed <= 20; ++seed) {
    const Scenario s = parse(seed, "");
    const sim::CameraMount& cam = s.world.camera;
    EXPECT_GE(cam.height_m, ranges.sensor_height_m[0]);
    EXPECT_LE(cam.height_m, ranges.sensor_height_m[1]);
    EXPECT_GE(cam.pitch_deg, ranges.sensor_pitch_deg[0]);
    EXPECT_LE(cam.pitch_deg, ranges.sensor_pitch_deg[1]);
    const scenes::SceneLook& l = s.world.hall.look;
    EXPECT_LT(l.sun_direction[2], 0.0);
    EXPECT_GE(l.floor_tile_m, ranges.floor_tile_m[0]);
    EXPECT_LE(l.floor_tile_m, ranges.floor_tile_m[1]);
    heights.insert(cam.height_m);
    EXPECT_EQ(parse(seed, "").world.camera.height_m, cam.height_m) << "seed " << seed;
  }
  EXPECT_EQ(heights.size(), 20u);  // a continuous draw: no two seeds alike
  // A switch off leaves what the file sets.
  const Scenario fixed = ParseScenario("seed: 3\nsensor: {height_m: 1.1}\nrandomise: {enabled: true, sensor: false}\n", kSource);
  EXPECT_EQ(fixed.world.camera.height_m, 1.1);
  const Scenario off = ParseScenario("seed: 3\n", kSource);
  EXPECT_EQ(off.world.hall.look.floor_tile_m, scenes::SceneLook{}.floor_tile_m);
}

TEST(RandomiseTest, ColourTemperatureIsWarmBelowDaylightAndBlueAbove) {
  // Helland's fit to the blackbody table: ≈ white at 6600 K, orange at 3000 K, bluish at 10000 K.
  const Eigen::Vector3f day = ColorTemperatureRgb(6600), warm = ColorTemperatureRgb(3000),
                        cold = ColorTemperatureRgb(10000);
  EXPECT_GT(day.minCoeff(), 0.97f);
  EXPECT_FLOAT_EQ(warm.x(), 1.0f);
  EXPECT_GT(warm.y(), warm.z() + 0.2f);
  EXPECT_NEAR(warm.z(), 0.42f, 0.05f);  // Charity's table: 3000 K ≈ (255, 180, 107)
  EXPECT_LT(cold.x(), cold.z());
}

TEST(RandomiseTest, ARangeTheWrongWayRoundIsRefused) {
  EXPECT_TRUE(Contains(ErrorOf("randomise: {sensor_height_m: [1.5, 1.0]}\n"), "min must not exceed max"));
  EXPECT_TRUE(Contains(ErrorOf("scene: {look: {sun_direction: [0, 0, 1]}}\n"), "downwards"));
}

}  // namespace
}  // namespace crowdbench::apps

namespace crowdbench::apps {
namespace {

TEST(ScenarioTest, SensorModelsEffectsAndSeed) {
  const Scenario v2 = ParseScenario("sensor: {model: kinect_v2}\n", kSource);
  EXPECT_EQ(v2.sensor.model, render::DepthModel::kKinectV2);
  EXPECT_EQ(v2.world.camera.width_px, 512);
  EXPECT_EQ(v2.world.camera.height_px, 424);
  EXPECT_NEAR(render::Intrinsics::FromFovy(v2.world.camera.fovy_deg, 512, 424).fx, 365.5, 1e-9);
  // Given sizes win over the model's defaults; f_px sets the field of view.
  const Scenario f = ParseScenario("sensor: {model: kinect_v2, height_px: 400, f_px: 400}\n", kSource);
  EXPECT_NEAR(render::Intrinsics::FromFovy(f.world.camera.fovy_deg, 512, 400).fy, 400.0, 1e-9);
  const Scenario e = ParseScenario(
      "sensor:\n  kinect_v1:\n    projector_shadow: false\n    edge: {radius_px: 2}\n"
      "    dropout: {enabled: true, probability: 0.01}\n  color: {motion_blur: true, exposure_s: 0.05}\n",
      kSource);
  EXPECT_FALSE(e.sensor.kinect_v1.projector_shadow);
  EXPECT_EQ(e.sensor.kinect_v1.edge.radius_px, 2);
  EXPECT_TRUE(e.sensor.kinect_v1.edge.enabled);
  EXPECT_TRUE(e.sensor.kinect_v1.dropout.enabled);
  EXPECT_EQ(e.sensor.kinect_v1.dropout.probability, 0.01);
  EXPECT_TRUE(e.sensor.color.motion_blur);
  EXPECT_EQ(e.sensor.color.exposure_s, 0.05);
  // sensor.seed pins the noise whatever the scenario seed.
  const Scenario a = ParseScenario("seed: 1\nsensor: {seed: 9}\n", kSource);
  const Scenario b = ParseScenario("seed: 2\nsensor: {seed: 9}\n", kSource);
  const Scenario c = ParseScenario("seed: 2\n", kSource);
  EXPECT_EQ(a.sensor.seed, b.sensor.seed);
  EXPECT_NE(b.sensor.seed, c.sensor.seed);
}

TEST(ScenarioTest, SensorMustStandInsideTheHall) {
  EXPECT_EQ(ErrorOf("robot: {position_m: [-5, 0]}\n"),
            "t.yaml:1:21: robot.position_m: [-5, 0]: the footprint (radius 0.25 m) leaves the hall "
            "[-2, -8] to [18, 8]");
  EXPECT_EQ(ErrorOf("sensor: {height_m: 4}\n"),
            "t.yaml:1:20: sensor.height_m: 4 is not below the hall's wall_height_m 3");
  // The default position (0, 0) outside a hall that does not contain it.
  EXPECT_EQ(ErrorOf("scene: {hall: {min_m: [1, 1], max_m: [9, 9]}}\n"),
            "t.yaml:1:1: robot.position_m: [0, 0]: the footprint (radius 0.25 m) leaves the hall "
            "[1, 1] to [9, 9] (the default)");
}

// Bad robot input: one line each, with file, line and key (docs/robot.md lists the checks).
TEST(ScenarioTest, RobotInputIsCheckedWithFileLineAndKey) {
  // The extrinsic puts the camera 1 m ahead of a robot 0.5 m from the wall it faces.
  EXPECT_EQ(ErrorOf("robot: {position_m: [17.5, 0]}\nsensor: {forward_m: 1.0}\n"),
            "t.yaml:2:21: sensor.forward_m: puts the sensor at [18.5, 0], outside the hall [-2, -8] "
            "to [18, 8] (inside a wall)");
  // Below the floor: the mount's height is out of range.
  EXPECT_TRUE(Contains(ErrorOf("sensor: {height_m: -0.2}\n"), "t.yaml:1:20: sensor.height_m: -0.2"));
  // A route through a pillar at (4, 0.8), radius 0.3.
  EXPECT_EQ(ErrorOf("scene: {pillars: [{center_m: [4, 0.8], radius_m: 0.3}]}\n"
                    "robot:\n  motion: route\n  route_m: [[8, 1]]\n"),
            "t.yaml:4:12: robot.route_m: route_m[0] the leg [0, 0] to [8, 1] passes 0.298 m from the "
            "pillar at [4, 0.8] (radius 0.3 m): the footprint (radius 0.25 m) would hit it");
  // A route through a wall (from (6, -3) to (6, 3), 0.2 m thick).
  EXPECT_TRUE(Contains(ErrorOf("scene:\n  walls: [{points_m: [[6, -3], [6, 3]]}]\n"
                               "robot:\n  motion: route\n  route_m: [[8, 0]]\n"),
                       "t.yaml:5:12: robot.route_m: route_m[0] the leg [0, 0] to [8, 0] passes "
                       "through the wall from [6, -3] to [6, 3]: the footprint (radius 0.25 m) would hit it"));
  EXPECT_TRUE(Contains(ErrorOf("robot: {odometry: {translation_sd_m: -0.01}}\n"),
                       "t.yaml:1:38: robot.odometry.translation_sd_m: -0.01"));
  EXPECT_TRUE(Contains(ErrorOf("robot: {motion: route}\n"),
                       "robot.route_m: motion route and guide need a route_m"));
  EXPECT_TRUE(Contains(ErrorOf("robot: {motion: follow, agent: 7}\n"),
                       "t.yaml:1:32: robot.agent: no agent of the file has the id 7"));
  // A scripted agent walking through a standing robot.
  EXPECT_TRUE(Contains(ErrorOf("agents:\n  - {path_m: [[3, 0.1], [-1, 0.1]]}\n"),
                       "t.yaml:2:14: agents[0].path_m: the leg [3, 0.1] to [-1, 0.1] runs through the robot "
                       "at [0, 0] (a scripted agent gives way to nobody; route it 0.38 m wider"));
}

TEST(ScenarioTest, LoopRepeatingItsStartAndPathLikeNamesAreRefused) {
  EXPECT_NE(ErrorOf("agents:\n  - {path_m: [[1, 0], [2, 0], [1, 0]], end: loop}\n")
                .find("agents[0].path_m[2]: [1, 0] is the first point again"),
            std::string::npos);
  EXPECT_NE(ErrorOf("name: ../x\n").find("name: \"../x\" cannot name a folder"),
            std::string::npos);
  const Scenario s = ParseScenario("scoring: {require_valid_depth: false}\n", kSource);
  EXPECT_FALSE(s.scoring.require_valid_depth);
}

}  // namespace
}  // namespace crowdbench::apps

// ---------------------------------------------------------------------------------------------
// The crowd sections: groups, events, flows, density and crowd (docs/scenario.md).

namespace crowdbench::apps {
namespace {

/// Two walking social-force agents (ids 1, 2) and a third one (id 3).
constexpr const char* kThreeWalkers =
    "agents:\n"
    "  - {id: 1, motion: social_force, path_m: [[2, 0], [8, 0]]}\n"
    "  - {id: 2, motion: social_force, path_m: [[2, 1], [8, 1]]}\n"
    "  - {id: 3, motion: social_force, path_m: [[2, 2], [8, 2]]}\n";

/// One flow "east" inside the default hall [-2, -8] to [18, 8].
constexpr const char* kEastFlow =
    "flows:\n"
    "  - {name: east, source: {min_m: [0, -2], max_m: [1, 2]}, "
    "sink: {min_m: [15, -2], max_m: [16, 2]}}\n";

TEST(ScenarioCrowdTest, UnknownEventType) {
  EXPECT_EQ(ErrorOf("events:\n  - {time_s: 1, type: teleport}\n"),
            "t.yaml:2:23: events[0].type: unknown value \"teleport\" (allowed: split, merge, "
            "stop, join)");
}

TEST(ScenarioCrowdTest, KeyThatDoesNotApplyToTheEventType) {
  EXPECT_EQ(ErrorOf(std::string(kThreeWalkers) +
                    "events:\n  - {time_s: 1, type: stop, agent: 1, absorb: 2}\n"),
            "t.yaml:6:47: events[0].absorb: does not apply to a stop event (keys: time_s, type, "
            "agent, duration_s)");
  // A key the type needs is named when it is missing.
  EXPECT_CONTAINS(ErrorOf("events:\n  - {time_s: 1, type: merge, group: 1}\n"),
                  "t.yaml:2:5: events[0]: a merge event needs absorb");
}

TEST(ScenarioCrowdTest, DensityRegionNamingAMissingFlow) {
  EXPECT_EQ(ErrorOf(std::string(kEastFlow) +
                    "density:\n"
                    "  - {name: near, region: {sensor_range_m: 4}, target_ppm2: 0.5, "
                    "flows: [west]}\n"),
            "t.yaml:4:73: density[0].flows[0]: no flow is called \"west\" (flows: east)");
}

TEST(ScenarioCrowdTest, FlowKindsAreCheckedAndStandingIsRefused) {
  const std::string flow =
      "flows:\n"
      "  - name: east\n"
      "    source: {min_m: [0, -2], max_m: [1, 2]}\n"
      "    sink: {min_m: [15, -2], max_m: [16, 2]}\n";
  EXPECT_EQ(ErrorOf(flow + "    kinds: {person: 1, robot: 1}\n"),
            "t.yaml:5:24: flows[0].kinds.robot: unknown key (allowed: person, child, "
            "wheelchair, push_wheelchair, crutches, walking_frame)");
  EXPECT_EQ(ErrorOf(flow + "    kinds: {standing: 1}\n"),
            "t.yaml:5:13: flows[0].kinds.standing: unknown key (allowed: person, child, "
            "wheelchair, push_wheelchair, crutches, walking_frame)");
  EXPECT_CONTAINS(ErrorOf(flow + "    kinds: {person: 0}\n"),
                  "flows[0].kinds: needs at least one kind with a positive weight");
  // The spawner allows standing.
  const Scenario s = ParseScenario("spawner: {kinds: {standing: 2, person: 1}}\n", kSource);
  EXPECT_EQ(s.spawner.kind_weights[static_cast<int>(crowds::AgentKind::kStanding)], 2.0);
  EXPECT_EQ(s.spawner.kind_weights[static_cast<int>(crowds::AgentKind::kPerson)], 1.0);
}

TEST(ScenarioCrowdTest, SplitOfAGroupThatNoLongerExistsIsReportedAtTheEvent) {
  // Events run in time order: group 2 is absorbed at 1 s (events[1]), so the split at 3 s
  // (events[0]) finds no group 2. The crowd's message is placed at the events[0] element.
  const std::string yaml = std::string(
                               "agents:\n"
                               "  - {id: 1, motion: social_force, path_m: [[2, 0], [8, 0]]}\n"
                               "  - {id: 2, motion: social_force, path_m: [[2, 1], [8, 1]]}\n"
                               "  - {id: 3, motion: social_force, path_m: [[2, 2], [8, 2]]}\n"
                               "  - {id: 4, motion: social_force, path_m: [[2, 3], [8, 3]]}\n") +
                           "groups:\n"
                           "  - {id: 1, agents: [1, 2]}\n"
                           "  - {id: 2, agents: [3, 4]}\n"
                           "events:\n"
                           "  - {time_s: 3, type: split, group: 2, agents: [4]}\n"
                           "  - {time_s: 1, type: merge, group: 1, absorb: 2}\n";
  EXPECT_EQ(ErrorOf(yaml), "t.yaml:10:5: events[0]: group 2 does not exist at 3 s");
  // Without the merge the same split is valid.
  const std::string valid = yaml.substr(0, yaml.rfind("  - {time_s: 1"));
  const Scenario s = ParseScenario(valid, kSource);
  ASSERT_EQ(s.world.crowd.events.size(), 1u);
  EXPECT_EQ(s.world.crowd.events[0].type, crowds::CrowdEvent::Type::kSplit);
  EXPECT_EQ(s.world.crowd.events[0].group, 2);
  EXPECT_EQ(s.world.crowd.events[0].agent_ids, std::vector<int>{4});
}

TEST(ScenarioCrowdTest, SplitListingAnAgentTwiceIsRefused) {
  // Found by the scenario fuzzer: [3, 3] passes "each is in the group" and "someone stays"
  // (2 < 3 members), but the second 3 can no longer be taken out of the group.
  const std::string yaml = std::string(kThreeWalkers) +
                           "groups:\n"
                           "  - {id: 1, agents: [1, 2, 3]}\n"
                           "events:\n"
                           "  - {time_s: 1, type: split, group: 1, agents: [3, 3]}\n";
  EXPECT_CONTAINS(ErrorOf(yaml), "events[0]: agent 3 is listed twice");
}

TEST(ScenarioCrowdTest, GroupNamingAnUnknownAgent) {
  EXPECT_EQ(ErrorOf(std::string(kThreeWalkers) +
                    "groups:\n"
                    "  - {id: 4, agents: [1, 2]}\n"
                    "  - {id: 5, agents: [3, 99]}\n"),
            "t.yaml:7:25: groups[1].agents[1]: group 5: no agent has id 99");
}

TEST(ScenarioCrowdTest, FlowRegionsMustStayInTheHall) {
  EXPECT_EQ(ErrorOf("flows:\n"
                    "  - name: east\n"
                    "    source: {min_m: [-5, 0], max_m: [0, 1]}\n"
                    "    sink: {min_m: [15, -2], max_m: [16, 2]}\n"),
            "t.yaml:3:13: flows[0].source: the box [-5, 0] to [0, 1] leaves the hall [-2, -8] "
            "to [18, 8]");
  EXPECT_EQ(ErrorOf("flows:\n"
                    "  - name: east\n"
                    "    source: {min_m: [0, -2], max_m: [1, 2]}\n"
                    "    sink: {polygon_m: [[15, 0], [20, 0], [15, 2]]}\n"),
            "t.yaml:4:33: flows[0].sink.polygon_m[1]: [20, 0] lies outside the hall [-2, -8] to "
            "[18, 8]");
  // A flow region cannot be the sensor's view (density regions only).
  EXPECT_CONTAINS(ErrorOf("flows:\n"
                          "  - name: east\n"
                          "    source: {sensor_range_m: 3}\n"
                          "    sink: {min_m: [15, -2], max_m: [16, 2]}\n"),
                  "t.yaml:3:14: flows[0].source.sensor_range_m: unknown key (allowed: min_m, "
                  "max_m, polygon_m)");
}

TEST(ScenarioCrowdTest, RampTimesMustIncrease) {
  EXPECT_EQ(ErrorOf(std::string(kEastFlow) +
                    "density:\n"
                    "  - region: {min_m: [2, -2], max_m: [6, 2]}\n"
                    "    flows: [east]\n"
                    "    target_ppm2: [[0, 0.5], [10, 1], [10, 1.5]]\n"),
            "t.yaml:6:38: density[0].target_ppm2[2]: times must increase along the ramp");
}

TEST(ScenarioCrowdTest, ValidCrowdScenarioParses) {
  const Scenario s = LoadScenarioFile("tests/data/scenarios/crowd_flows.yaml");
  const crowds::CrowdConfig& c = s.world.crowd;
  EXPECT_EQ(s.name, "crowd_flows");
  EXPECT_EQ(s.world.crowd_seed, StreamSeed(5, "crowd"));

  // Agents: kind, motion, end, and the stature of the kind when height_m is not given.
  ASSERT_GE(s.world.agents.size(), 3u);
  const crowds::AgentSpec& child = s.world.agents[2];
  EXPECT_EQ(child.id, 2500);
  EXPECT_EQ(child.kind, crowds::AgentKind::kChild);
  EXPECT_EQ(child.motion, crowds::Motion::kSocialForce);
  EXPECT_EQ(child.end, crowds::PathEnd::kLeave);
  EXPECT_EQ(child.height_m, crowds::Profile(crowds::AgentKind::kChild).height_mean_m);
  EXPECT_EQ(s.world.agents[0].height_m, 1.72);

  ASSERT_EQ(c.groups.size(), 1u);
  EXPECT_EQ(c.groups[0].id, 7);
  EXPECT_EQ(c.groups[0].agent_ids, (std::vector<int>{1, 2}));
  ASSERT_EQ(c.events.size(), 1u);
  EXPECT_EQ(c.events[0].type, crowds::CrowdEvent::Type::kJoin);
  EXPECT_EQ(c.events[0].time_s, 1.5);
  EXPECT_EQ(c.events[0].group, 7);
  EXPECT_EQ(c.events[0].agent_ids, std::vector<int>{2500});

  ASSERT_EQ(c.flows.size(), 1u);
  const crowds::FlowSpec& f = c.flows[0];
  EXPECT_EQ(f.name, "east");
  EXPECT_EQ(f.rate_pps, 0.4);
  EXPECT_EQ(f.group_share, 0.3);
  ASSERT_EQ(f.via_m.size(), 1u);
  EXPECT_EQ(f.via_m[0], Eigen::Vector2d(8, 0));
  EXPECT_EQ(f.kind_weights[static_cast<int>(crowds::AgentKind::kPerson)], 3.0);
  EXPECT_EQ(f.kind_weights[static_cast<int>(crowds::AgentKind::kWheelchair)], 1.0);
  EXPECT_EQ(f.kind_weights[static_cast<int>(crowds::AgentKind::kChild)], 0.0);
  EXPECT_EQ(f.source.Area_m2(), 6.0);
  EXPECT_GE(f.capacity, 8);  // computed (no capacity given)

  // Arrivals are numbered from the first multiple of 1000 above every id of the file.
  EXPECT_EQ(c.first_arrival_id, 3000);

  // The flow's pooled bodies follow the three agents of the file, of its kinds only.
  int pooled = 0, wheelchairs = 0;
  for (size_t i = 3; i < s.world.agents.size(); ++i) {
    const crowds::AgentSpec& b = s.world.agents[i];
    EXPECT_EQ(b.motion, crowds::Motion::kPool) << b.id;
    EXPECT_EQ(b.pool_flow, 0) << b.id;
    EXPECT_TRUE(b.kind == crowds::AgentKind::kPerson || b.kind == crowds::AgentKind::kWheelchair)
        << b.id;
    EXPECT_GT(b.id, 1000000000) << b.id;
    ++pooled;
    wheelchairs += b.kind == crowds::AgentKind::kWheelchair;
  }
  EXPECT_GT(pooled, 0);
  EXPECT_GT(wheelchairs, 0);
  EXPECT_LT(wheelchairs, pooled - wheelchairs);
  // The bodies' statures and clothes come from the "flow.bodies.east" stream.
  const std::vector<crowds::AgentSpec> direct =
      crowds::FlowPoolSpecs(f, s.world.agents[3].id, StreamSeed(5, "flow.bodies.east"));
  ASSERT_EQ(direct.size(), static_cast<size_t>(pooled));
  for (int i = 0; i < pooled; ++i) {
    EXPECT_EQ(s.world.agents[3 + i].height_m, direct[i].height_m);
    EXPECT_EQ(s.world.agents[3 + i].appearance.shirt_rgb, direct[i].appearance.shirt_rgb);
  }

  ASSERT_EQ(c.density.size(), 1u);
  const crowds::DensityControl& d = c.density[0];
  EXPECT_EQ(d.region.name, "view");
  EXPECT_GE(d.region.polygon_m.size(), 3u);
  EXPECT_GT(d.region.Area_m2(), 1.0);
  EXPECT_EQ(d.flows, std::vector<std::string>{"east"});
  EXPECT_FALSE(d.prefill);
  ASSERT_EQ(d.schedule.size(), 2u);
  EXPECT_EQ(d.schedule[0], std::make_pair(0.0, 0.3));
  EXPECT_EQ(d.schedule[1], std::make_pair(10.0, 0.8));
  EXPECT_EQ(d.target_ppm2, 0.3);

  EXPECT_EQ(c.substep_s, 0.05);
  EXPECT_EQ(c.social_force.fluctuation_mps2, 0.2);
  EXPECT_EQ(c.social_force.relaxation_time_s, crowds::SocialForceParams{}.relaxation_time_s);
  EXPECT_EQ(c.projection_iterations, 10);
}

}  // namespace
}  // namespace crowdbench::apps

namespace crowdbench::apps {
namespace {

// The summary's health warnings, on a run built by hand: ten people in view every frame; the
// first method gives nothing in 3 of 4 frames (no ground plane) and is held to one person per
// frame (4 of 40 agent-frames: below the 30 % the warning is for); the second gives a detection
// every frame and is held to all ten. Only the first is warned about, twice.
TEST(ReportTest, HealthWarnsOfAMethodThatGaveNothingAndOfASmallRequiredSet) {
  RunResult run;
  for (int f = 0; f < 4; ++f) {
    sim::TruthFrame t;
    t.index = f;
    for (int a = 0; a < 10; ++a) {
      sim::AgentTruth agent;
      agent.id = a + 1;
      agent.visible_px = agent.unoccluded_px = 500;
      t.agents.push_back(agent);
    }
    run.truth.push_back(t);
  }
  for (const std::string name : {"weak", "healthy"}) {
    MethodRun m;
    m.name = name;
    for (int f = 0; f < 4; ++f) {
      perception::PerceptionOutput out;
      scoring::FrameScore s;
      s.frame = f;
      s.agents_required = name == "weak" ? 1 : 10;
      if (name == "healthy" || f == 3) out.detections.emplace_back();
      else out.health.why_nothing = "no ground plane found", out.health.ground_plane = false;
      m.outputs.push_back(out);
      m.scores.push_back(s);
    }
    run.methods.push_back(m);
  }
  const std::string w = HealthWarnings(run);
  EXPECT_NE(w.find("warning: weak gave nothing in 3 of 4 frames (most often: no ground plane found); "
                   "ground plane found in 0 frames"), std::string::npos) << w;
  EXPECT_NE(w.find("warning: weak was held to 4 of 40 agent-frames in view (10%)"), std::string::npos) << w;
  EXPECT_EQ(w.find("healthy"), std::string::npos) << w;
}

}  // namespace
}  // namespace crowdbench::apps
