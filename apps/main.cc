// crowdbench — the command line of the bench.
//   crowdbench run [SCENARIO.yaml] [--out DIR] [--force] [--frames N] [--seed N] [--save-frames]
//                  [--profile]
//   crowdbench validate SCENARIO.yaml
//   crowdbench gallery --out DIR [--force]
//   crowdbench step-sweep [SCENARIO.yaml] [--steps 2,4,8,16] [--frames N] [--flow dis|farneback]
//                         [--out DIR] [--force]
//   crowdbench sensor-check [--out DIR] [--force] [--frames N] [--model kinect_v1|kinect_v2|both]
// Exit status: 0 done, 1 error (one line on stderr), 130 / 143 stopped by SIGINT / SIGTERM.
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>

#include "apps/gallery.h"
#include "apps/report.h"
#include "apps/runner.h"
#include "apps/scenario.h"
#include "apps/sensor_check.h"
#include "apps/step_sweep.h"
#include "common/error.h"
#include "common/files.h"
#include "common/interrupt.h"

namespace cb = crowdbench;

namespace {

struct Loaded {
  cb::apps::Scenario scenario;
  std::string yaml;
};

Loaded Load(const std::string& path, std::optional<uint64_t> seed) {
  Loaded l;
  l.yaml = path.empty() ? cb::apps::DefaultScenarioYaml() : cb::ReadFile(path, cb::kMaxScenarioBytes);
  const std::string source = path.empty() ? "<built-in default>" : path;
  l.scenario = cb::apps::ParseScenario(l.yaml, source);
  if (seed) {
    // Re-parse with the seed replaced, so everything derived from it follows.
    YAML::Node root = YAML::Load(l.yaml);
    root["seed"] = *seed;
    YAML::Emitter e;
    e << root;
    l.yaml = std::string(e.c_str()) + "\n";
    l.scenario = cb::apps::ParseScenario(l.yaml, source);
  }
  return l;
}

/// --seed as the file's `seed` key takes it: an integer in [0, 2^64 - 1], nothing clamped.
uint64_t ParseSeed(const std::string& text) {
  uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, seed);
  CB_CHECK(!text.empty() && r.ptr == end && r.ec == std::errc(),
           "--seed: expected an integer in [0, " << std::numeric_limits<uint64_t>::max()
                                                 << "], got '" << text << "'");
  return seed;
}

/// The one line of a command stopped by SIGINT / SIGTERM; @returns its exit status.
int ReportInterrupted(const cb::Interrupted& e, const std::string& output) {
  if (::isatty(STDERR_FILENO)) std::fputc('\n', stderr);  // past the progress bar
  if (output.empty())
    std::fprintf(stderr, "crowdbench: %s\n", e.what());
  else
    std::fprintf(stderr, "crowdbench: %s; nothing written to %s\n", e.what(),
                 cb::OneLine(output).c_str());
  return e.exit_status();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "CrowdBench: a test bench for people and crowd perception on simulated Kinect RGB-D "
      "streams, scored against exact ground truth.",
      "crowdbench"};
  app.require_subcommand(1);

  std::string scenario_path, out_dir;
  bool force = false, save_frames = false, profile = false;
  int frames = -1;
  std::string seed_text;
  CLI::App* run = app.add_subcommand("run", "Run a scenario (the built-in default without a file)");
  run->add_option("scenario", scenario_path, "Scenario YAML (see docs/scenario.md)");
  run->add_option("--out", out_dir, "Output folder (default: runs/<scenario name>)");
  run->add_flag("--force", force, "Replace an earlier crowdbench run in the output folder");
  run->add_option("--frames", frames, "Number of frames (overrides duration_s)")
      ->check(CLI::Range(1, 1000000));
  CLI::Option* seed_option = run->add_option(
      "--seed", seed_text, "Scenario seed in [0, 18446744073709551615] (overrides the file's)");
  run->add_flag("--save-frames", save_frames, "Also write RGB, 16-bit depth and overlay PNGs");
  run->add_flag("--profile", profile, "Print per-stage milliseconds per frame");

  std::string validate_path;
  CLI::App* validate = app.add_subcommand("validate", "Check a scenario file without running it");
  validate->add_option("scenario", validate_path, "Scenario YAML")->required();

  std::string gallery_dir;
  CLI::App* gallery = app.add_subcommand(
      "gallery", "Render one agent of each kind and write kind_<name>.png and kinds.png");
  bool gallery_force = false;
  gallery->add_option("--out", gallery_dir, "Output folder")->required();
  gallery->add_flag("--force", gallery_force, "Replace an earlier gallery in the output folder");

  std::string check_dir = "runs/sensor_check", check_model = "both";
  bool check_force = false;
  int check_frames = 20;
  CLI::App* check = app.add_subcommand(
      "sensor-check",
      "Measure the sensor models on rendered calibration scenes against their formulas");
  check->add_option("--out", check_dir, "Output folder (default: runs/sensor_check)");
  check->add_flag("--force", check_force, "Replace an earlier sensor-check in the output folder");
  check->add_option("--frames", check_frames, "Noise draws per scene")->check(CLI::Range(2, 1000));
  check->add_option("--model", check_model, "kinect_v1, kinect_v2 or both")
      ->check(CLI::IsMember({"kinect_v1", "kinect_v2", "both"}));

  std::string sweep_path, sweep_dir, sweep_flow;
  std::vector<int> sweep_steps{2, 4, 6, 8, 10, 12, 14, 16};
  bool sweep_force = false;
  int sweep_frames = -1;
  CLI::App* sweep = app.add_subcommand(
      "step-sweep", "Detected, Covered and time of crowd_flow against its sampling step (seed 000, Fig. 8)");
  sweep->add_option("scenario", sweep_path, "Scenario YAML (the built-in default without one)");
  sweep->add_option("--steps", sweep_steps, "Steps in px")->delimiter(',')->check(CLI::Range(1, 64));
  sweep->add_option("--frames", sweep_frames, "Number of frames")->check(CLI::Range(2, 100000));
  sweep->add_option("--flow", sweep_flow, "Optical flow")->check(CLI::IsMember({"dis", "farneback"}));
  sweep->add_option("--out", sweep_dir, "Output folder (default: runs/<scenario>_step_sweep)");
  sweep->add_flag("--force", sweep_force, "Replace an earlier step-sweep in the output folder");

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "crowdbench: error: %s (see crowdbench --help)\n", e.what());
    return 1;
  }

  std::string output;  // the running command's output folder, once known
  try {
    if (!*validate) cb::InstallInterruptHandlers();
    if (*validate) {
      const Loaded l = Load(validate_path, std::nullopt);
      std::printf("%s: valid (%s, %s, %d frames at %g Hz)\n", validate_path.c_str(),
                  l.scenario.name.c_str(), l.scenario.AgentsText().c_str(),
                  l.scenario.frame_count(), l.scenario.frame_rate_hz);
      return 0;
    }
    if (*gallery) {
      output = gallery_dir;
      cb::apps::WriteKindGallery(gallery_dir, gallery_force);
      std::printf("gallery: %s/ (kind_*.png, kinds.png)\n", gallery_dir.c_str());
      return 0;
    }
    if (*sweep) {
      Loaded l = Load(sweep_path, std::nullopt);
      if (sweep_flow == "dis") l.scenario.crowd_flow.flow = cb::crowdflow::FlowAlgorithm::kDis;
      if (sweep_flow == "farneback")
        l.scenario.crowd_flow.flow = cb::crowdflow::FlowAlgorithm::kFarneback;
      const std::string dir =
          sweep_dir.empty() ? "runs/" + cb::PortableFileName(l.scenario.name) + "_step_sweep" : sweep_dir;
      output = dir;
      cb::CheckOutputDir(dir, sweep_force);
      const cb::apps::StepSweepResult r =
          cb::apps::RunStepSweep(l.scenario, sweep_steps, sweep_frames, ::isatty(STDERR_FILENO));
      cb::apps::WriteStepSweep(r, dir, sweep_force);
      std::cout << cb::apps::StepSweepTable(r);
      std::cout << "results: " << dir << "/ (step_sweep.csv, step_sweep.txt, step_sweep.png)\n";
      return 0;
    }
    if (*check) {
      cb::apps::SensorCheckOptions o;
      o.frames = check_frames;
      if (check_model == "kinect_v1") o.models = {cb::render::DepthModel::kKinectV1};
      if (check_model == "kinect_v2") o.models = {cb::render::DepthModel::kKinectV2};
      output = check_dir;
      cb::CheckOutputDir(check_dir, check_force);  // before minutes of rendering
      std::fprintf(stderr, "sensor-check: rendering calibration scenes...\n");
      const cb::apps::SensorCheckResult r = cb::apps::RunSensorCheck(o);
      cb::apps::WriteSensorCheck(r, check_dir, check_force);
      std::cout << cb::apps::SensorCheckTable(r);
      std::cout << "results: " << check_dir
                << "/ (sensor_noise.csv, sensor_shadow.csv, sensor_reasons.csv, sensor_check.png, "
                   "box_reasons.png)\n";
      return 0;
    }
    std::optional<uint64_t> seed;
    if (seed_option->count() > 0) seed = ParseSeed(seed_text);
    const Loaded l = Load(scenario_path, seed);
    cb::apps::RunOptions options;
    options.out_dir = out_dir.empty() ? "runs/" + cb::PortableFileName(l.scenario.name) : out_dir;
    options.force = force;
    options.frames = frames;
    options.save_frames = save_frames;
    options.progress = ::isatty(STDERR_FILENO);
    options.scenario_yaml = l.yaml;
    output = options.out_dir.string();
    const cb::apps::RunResult result = cb::apps::RunScenario(l.scenario, options);
    std::cout << cb::apps::SummaryTable(result);
    if (profile) std::cout << "\n" << cb::apps::ProfileTable(result);
    std::cout << "results: " << options.out_dir.string() << "/ (report.json, frames.csv, truth.csv"
              << (save_frames || l.scenario.save_frames ? ", frames/*.png" : "") << ")\n";
    return 0;
  } catch (const cb::Interrupted& e) {
    return ReportInterrupted(e, output);
  } catch (const std::exception& e) {
    // An error that a signal caused (a read or write it cut short) is the signal's.
    if (cb::InterruptSignal() != 0) return ReportInterrupted(cb::Interrupted(cb::InterruptSignal()), output);
    std::fprintf(stderr, "crowdbench: error: %s\n", cb::OneLine(e.what()).c_str());
    return 1;
  }
}
