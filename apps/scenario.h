#pragma once
// Scenario files: the one place where YAML becomes the bench's typed configuration.
// Schema: docs/scenario.md. Every key is checked: unknown keys, wrong types and out-of-range
// values throw crowdbench::Error with "FILE:LINE:COL: KEY.PATH: what is wrong (allowed: …)".

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "apps/methods.h"
#include "common/config_schema.h"
#include "crowds/spawner.h"
#include "perception/crowd_flow/flow_method.h"
#include "perception/euclidean_clusters/euclidean_clusters.h"
#include "render/depth_sensor.h"
#include "render/frame_source.h"
#include "scoring/crowd_score.h"
#include "scoring/head_score.h"
#include "scoring/score.h"
#include "sim/world.h"

namespace crowdbench::apps {

/// Domain randomisation for training data (`randomise`): per seed, the sensor's height and
/// pitch, the lights and the floor and wall surfaces the file sets are replaced by draws within
/// these ranges (stream "randomise" of the seed). Clothing colours and patterns, statures and
/// speeds are drawn per seed whether or not this is on. The ranges are the bench's choice.
struct Randomisation {
  bool enabled = false;
  bool sensor = true, lighting = true, surfaces = true;
  std::array<double, 2> sensor_height_m{0.8, 1.6};  ///< Robots' RGB-D mounts (seed 001: 1 m).
  std::array<double, 2> sensor_pitch_deg{-15.0, 0.0};
  std::array<double, 2> light_scale{0.6, 1.4};           ///< Intensity of every light.
  std::array<double, 2> sun_tilt_deg{10.0, 60.0};        ///< From the vertical; any azimuth.
  std::array<double, 2> color_temperature_k{3000.0, 7500.0};  ///< Warm indoor to overcast daylight.
  std::array<double, 2> floor_value{0.2, 0.8};   ///< Brightness of the floor's lighter squares.
  std::array<double, 2> floor_tile_m{0.3, 2.0};  ///< Checker square (drawn on a log scale).
  std::array<double, 2> wall_value{0.4, 0.9};

  void Serialize(config::Archive& a);
};

/// The light's colour at `kelvin`, white (1, 1, 1) near 6600 K: Helland's fit (2012) to Mitchell
/// Charity's blackbody table, each channel in [0, 1].
Eigen::Vector3f ColorTemperatureRgb(double kelvin);

struct Scenario {
  std::string name = "default";
  std::string source = "<built-in default>";  ///< File it came from, for messages.
  uint64_t seed = 1;
  std::optional<uint64_t> sensor_seed;  ///< sensor.seed: the noise's own seed, if given.
  double duration_s = 4.0;
  double frame_rate_hz = 15.0;
  /// world.agents holds explicit agents followed by the spawned ones (ids ≥ spawner.first_id).
  sim::WorldConfig world;
  crowds::SpawnerConfig spawner;  ///< count 0 = none.
  render::DepthSensorConfig sensor;  ///< sensor.seed derived from `seed` ("sensor" stream).
  /// The methods to run; by default the first registered one (apps/methods.cc).
  std::vector<std::string> methods{BuiltInMethods().methods().front().name};
  /// Every registered method's parameters (read and checked whether or not it runs).
  perception::MethodConfigs method_configs = DefaultMethodConfigs();
  scoring::ScoringConfig scoring;
  /// Seed 000's group measures (scoring.groups); range_m is set by CrowdScoring().
  scoring::CrowdScoringConfig group_scoring;
  /// Seed 002's head match (scoring.heads), for the methods that estimate heads.
  scoring::HeadScoreConfig head_scoring;
  bool save_frames = false;
  bool visibility = true;
  Randomisation randomise;

  int frame_count() const;
  /// "8 agents" or "6 agents + 108 bodies for 2 flows": what the scene holds.
  std::string AgentsText() const;
  /// The frame generator's settings for this scenario.
  render::FrameSourceConfig SourceConfig() const;
  /// The group measures' settings: the population ends at the sensor's range or at crowd_flow's
  /// maximum depth, whichever is nearer.
  scoring::CrowdScoringConfig CrowdScoring() const;
};

/// Parses scenario YAML. `source` names the text in messages (a path or "<built-in default>").
/// @throws Error with file, line, key path and the allowed values.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source);

/// Every key of a scenario file with its type, unit, range, default and meaning (the reference
/// tables of docs/scenario.md are made from it: `crowdbench schema`).
std::vector<config::SchemaRow> ScenarioSchema();

/// Reads and parses a file. @throws Error "cannot read FILE: …" when it is missing.
Scenario LoadScenarioFile(const std::filesystem::path& path);

/// The default scenario compiled into the binary (same text as configs/default.yaml).
const std::string& DefaultScenarioYaml();
Scenario DefaultScenario();

}  // namespace crowdbench::apps
