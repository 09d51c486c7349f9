// crowdbench — the command line of the bench.
//   crowdbench run [SCENARIO.yaml] [--out DIR] [--force] [--frames N] [--seed N] [--save-frames]
//                  [--profile]
//   crowdbench validate SCENARIO.yaml
//   crowdbench schema [--csv] [--update docs/scenario.md]
//   crowdbench gallery --out DIR [--force]
//   crowdbench step-sweep [SCENARIO.yaml] [--steps 2,4,8,16] [--frames N] [--flow dis|farneback]
//                         [--out DIR] [--force]
//   crowdbench sensor-check [--out DIR] [--force] [--frames N] [--model kinect_v1|kinect_v2|both]
//   crowdbench sensor-compare REAL... [--scene SCENARIO] [--frames N] [--focal-px F] [--out DIR] [--force]
//   crowdbench crowd-check [--out DIR] [--force] [--quick] [--seed N] [--model NAME]
//   crowdbench export SCENARIO... --out DIR [--seeds A..B] [--frames-per-scenario N] [--every K]
//                     [--jobs N] [--split train:val:test] [--formats coco,mobility_aids,kitti,pcd]
//                     [--cameras sensor|depth|color,...] [--randomise] [--force]
//   crowdbench train DATASET --out MODEL [--detector aid_net|proposal_net|head_vfh_svm|pcl_people] [--modality depth|rgb] [--camera C]
//                    [--epochs N] [--batch N] [--learning-rate R] [--seed N] [--threads N] [--class-balance B]
//                    [--input-width PX] [--crop PX] [--channels N] [--max-train-samples N] [--force]
//   crowdbench evaluate MODEL DATASET --out DIR [--split test] [--camera C] [--threads N] [--force]
//   crowdbench test SUITE [--out DIR] [--jobs N] [--junit FILE]
// Exit status: 0 done, 1 error (one line on stderr), 2 crowd-check or test ran and a check
// failed (crowd-check: one line on stderr names them; test: its table), 130 / 143 stopped by
// SIGINT / SIGTERM.
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include "apps/crowd_check.h"
#include "apps/export.h"
#include "apps/gallery.h"
#include "apps/evaluate.h"
#include "apps/train.h"
#include "apps/train_heads.h"
#include "apps/train_pcl_people.h"
#include "apps/processes.h"
#include "apps/suite.h"
#include "apps/edge_cases.h"
#include "apps/sweep.h"
#include "common/format.h"
#include "apps/report.h"
#include "apps/runner.h"
#include "apps/scenario.h"
#include "apps/schema_doc.h"
#include "apps/sensor_check.h"
#include "apps/sensor_compare.h"
#include "apps/step_sweep.h"
#include "common/error.h"
#include "common/files.h"
#include "common/interrupt.h"

namespace cb = crowdbench;
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// The scenario

struct Loaded {
  cb::apps::Scenario scenario;
  std::string yaml;
};

/// The scenario at `path` (the built-in default when empty), with `seed` replacing the file's.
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

// ---------------------------------------------------------------------------------------------
// The subcommands: their options, then what each does. Each sets `*output` to its output
// folder before it starts writing, for the message when it is interrupted.

struct RunArgs {
  std::string scenario, out, seed;
  CLI::Option* seed_option = nullptr;
  bool force = false, save_frames = false, profile = false;
  int frames = -1;
};

struct StepSweepArgs {
  std::string scenario, out, flow;
  std::vector<int> steps{2, 4, 6, 8, 10, 12, 14, 16};
  bool force = false;
  int frames = -1;
};

struct CheckArgs {
  std::string out = "runs/sensor_check", model = "both";
  bool force = false;
  int frames = 40;
};

struct CompareArgs {
  std::vector<std::string> real;
  std::string scene, out = "runs/sensor_compare";
  bool force = false;
  int frames = 10;
  double focal_px = 0;
};

struct CrowdCheckArgs {
  std::string out = "runs/crowd_check", seed = "1", model, scenario;
  bool force = false, quick = false;
};

struct ExportArgs {
  std::vector<std::string> scenarios;
  std::string out, seeds, split = "0.8:0.1:0.1", formats = "coco,mobility_aids", cameras = "sensor";
  bool force = false, randomise = false;
  int frames_per_scenario = -1, every = 1, jobs = 1;
};

struct TrainArgs {
  cb::apps::TrainCommand c;
};

struct GalleryArgs {
  std::string out;
  bool force = false;
};

constexpr const char* kForceHelp =
    "Replace an earlier crowdbench run in the output folder (a folder holding anything else is "
    "never replaced)";

/// --out and --force of a command that writes a folder, `fallback` when no --out is given.
void AddOutput(CLI::App* command, std::string* out, bool* force, const std::string& fallback) {
  command->add_option("--out", *out, "Output folder (default: " + fallback + ")");
  command->add_flag("--force", *force, kForceHelp);
}

CLI::App* AddRun(CLI::App& app, RunArgs* a) {
  CLI::App* run = app.add_subcommand("run", "Run a scenario (the built-in default without a file)");
  run->add_option("scenario", a->scenario, "Scenario YAML (see docs/scenario.md)");
  run->add_option("--out", a->out, "Output folder (default: runs/<scenario name>)");
  run->add_flag("--force", a->force, kForceHelp);
  run->add_option("--frames", a->frames, "Number of frames (overrides duration_s)")
      ->check(CLI::Range(1, 1000000));
  a->seed_option = run->add_option("--seed", a->seed,
                                   "Scenario seed in [0, 18446744073709551615] (overrides the file's)");
  run->add_flag("--save-frames", a->save_frames, "Also write RGB, 16-bit depth and overlay PNGs");
  run->add_flag("--profile", a->profile, "Print per-stage milliseconds per frame");
  return run;
}

CLI::App* AddValidate(CLI::App& app, std::string* path) {
  CLI::App* validate = app.add_subcommand("validate", "Check a scenario file without running it");
  validate->add_option("scenario", *path, "Scenario YAML")->required();
  return validate;
}

CLI::App* AddGallery(CLI::App& app, GalleryArgs* a) {
  CLI::App* gallery = app.add_subcommand(
      "gallery", "Render one agent of each kind and one person in each pose: kind_*.png, kinds.png, pose_*.png, poses.png");
  gallery->add_option("--out", a->out, "Output folder")->required();
  gallery->add_flag("--force", a->force, kForceHelp);
  return gallery;
}

CLI::App* AddSensorCheck(CLI::App& app, CheckArgs* a) {
  CLI::App* check = app.add_subcommand(
      "sensor-check",
      "Measure the sensor models on rendered calibration scenes against their formulas");
  AddOutput(check, &a->out, &a->force, "runs/sensor_check");
  check->add_option("--frames", a->frames, "Noise draws per scene")->check(CLI::Range(2, 1000));
  check->add_option("--model", a->model, "kinect_v1, kinect_v2 or both")
      ->check(CLI::IsMember({"kinect_v1", "kinect_v2", "both"}));
  return check;
}

CLI::App* AddSensorCompare(CLI::App& app, CompareArgs* a) {
  CLI::App* compare = app.add_subcommand(
      "sensor-compare",
      "Compare your own recorded depth frames with the bench's frames of a matching scene");
  compare->add_option("real", a->real, "Recorded frames: 16-bit depth PNG (mm) or organised PCD")
      ->required();
  compare->add_option("--scene", a->scene, "Scenario of the bench's frames (the built-in default without one)");
  compare->add_option("--frames", a->frames, "Bench frames from the scenario's start")
      ->check(CLI::Range(1, 1000));
  compare->add_option("--focal-px", a->focal_px,
                      "Focal length of the recorded frames (default: from a cloud's points, else the bench's)")
      ->check(CLI::Range(1.0, 10000.0));
  AddOutput(compare, &a->out, &a->force, "runs/sensor_compare");
  return compare;
}

CLI::App* AddCrowdCheck(CLI::App& app, CrowdCheckArgs* a) {
  CLI::App* check = app.add_subcommand(
      "crowd-check",
      "Run the pedestrian-dynamics validation scenes on the crowd model against published figures");
  AddOutput(check, &a->out, &a->force, "runs/crowd_check");
  check->add_flag("--quick", a->quick, "Fewer densities and people, shorter runs (about 20 s)");
  check->add_option("--seed", a->seed, "Seed of the scenes in [0, 18446744073709551615] (default 1)");
  check->add_option("--model", a->model, "The crowd model checked (crowd.model; default collision_free_speed, or the scenario's)")
      ->check(CLI::IsMember({"collision_free_speed", "social_force"}));
  check->add_option("--scenario", a->scenario,
                    "Check the crowd model and parameters of this scenario file (its crowd section; the scenes are crowd-check's own)");
  return check;
}

CLI::App* AddExport(CLI::App& app, ExportArgs* a) {
  CLI::App* e = app.add_subcommand(
      "export", "Render scenarios over seeds into a labelled training dataset (COCO, Mobility Aids, KITTI, PCD)");
  e->add_option("scenario", a->scenarios, "Scenario YAML files")->required();
  e->add_option("--out", a->out, "Dataset folder")->required();
  e->add_flag("--force", a->force,
              "Replace an earlier crowdbench dataset in the folder, or start over an unfinished "
              "export of another command (a folder holding anything else is never replaced)");
  e->add_option("--seeds", a->seeds, "Seeds A..B (inclusive; default: each scenario's own)");
  e->add_option("--frames-per-scenario", a->frames_per_scenario,
                "Samples per scenario and seed (default: the scenario's duration)")
      ->check(CLI::Range(1, 1000000));
  e->add_option("--every", a->every, "Keep every K-th frame")->check(CLI::Range(1, 10000));
  e->add_option("--jobs", a->jobs, "Parallel jobs (processes)")->check(CLI::Range(1, 256));
  e->add_option("--split", a->split, "Shares of the sequences train:val:test (default 0.8:0.1:0.1)");
  e->add_option("--formats", a->formats, "Label formats: coco, mobility_aids, kitti, pcd (default coco,mobility_aids)");
  e->add_option("--cameras", a->cameras,
                "Cameras: sensor (the scenario's), depth (the IR camera), color (depth registered "
                "into the colour camera); comma-separated (default sensor)");
  e->add_flag("--randomise", a->randomise,
              "Domain randomisation: draw each sequence's sensor pose, lights and surfaces from its seed "
              "(the scenarios' `randomise` section, turned on)");
  return e;
}

CLI::App* AddTrain(CLI::App& app, TrainArgs* a) {
  cb::apps::TrainCommand& c = a->c;
  CLI::App* t = app.add_subcommand(
      "train", "Train a detector on an exported dataset: seed 001's (resumable) or seed 002's head SVM (report in MODEL.training/)");
  t->add_option("dataset", c.dataset, "Dataset folder of crowdbench export")->required();
  t->add_option("--out", c.out, "Model file to write")->required();
  t->add_flag("--force", c.force,
              "Replace an earlier crowdbench model, or start over an unfinished training of another command");
  t->add_option("--detector", c.detector,
                "aid_net (the paper's own: box, class and depth from the image) or proposal_net (its prior "
                "pipeline: depth-cluster proposals, each crop classified), seed 001's; head_vfh_svm: seed 002's "
                "head classifier (VFH + RBF SVM, C and gamma cross-validated); pcl_people: the HOG linear SVM of PCL's "
                "people detector, its peer (default aid_net)")
      ->check(CLI::IsMember({"aid_net", "proposal_net", "head_vfh_svm", "pcl_people"}));
  t->add_option("--modality", c.modality, "depth (the DepthJet image) or rgb (default depth)")
      ->check(CLI::IsMember({"depth", "rgb"}));
  t->add_option("--camera", c.camera, "Export camera: sensor, depth or color (default: the dataset's only camera)");
  t->add_option("--epochs", c.train.epochs, "Passes over the train split (default 12)")->check(CLI::Range(1, 1000));
  t->add_option("--batch", c.train.batch, "Images per step (aid_net, default 8) or crops (proposal_net, default 64)")
      ->check(CLI::Range(1, 256));
  t->add_option("--learning-rate", c.train.learning_rate, "Adam's peak learning rate (default 0.001)");
  t->add_option("--seed", c.train.seed, "Initial weights, order and flips (default 1)");
  t->add_option("--class-balance", c.train.class_balance_beta,
                "Cui et al.'s beta: class-balanced weights on each class's loss from its counts; 0 off (default 0)");
  t->add_option("--threads", c.threads, "Torch threads; the weights depend on them (default 2)")->check(CLI::Range(1, 64));
  t->add_option("--input-width", c.input_width_px, "Network input width in px, a multiple of 16 (default 320)")
      ->check(CLI::Range(32, 4096));
  t->add_option("--crop", c.crop_px, "proposal_net: side of the square crop in px, a multiple of 16 (default 48)")
      ->check(CLI::Range(32, 256));
  t->add_option("--channels", c.channels, "Width of the first stage (default 16)")->check(CLI::Range(4, 64));
  t->add_option("--max-train-samples", c.max_train_samples, "Train on the first N images only (default all)")
      ->check(CLI::Range(0, 100000000));
  t->add_option("--max-val-samples", c.max_val_samples, "Score on the first N val images only (default all)")
      ->check(CLI::Range(0, 100000000));
  t->add_option("--checkpoint-every", c.checkpoint_every_steps, "Steps between checkpoints within an epoch (default 200)")
      ->check(CLI::Range(1, 100000000));
  return t;
}

int Train(TrainArgs& a, const std::string& command, std::string* output) {
  a.c.command = command;
  a.c.progress = ::isatty(STDERR_FILENO);
  *output = a.c.out.string() + ".training";
  try {
    if (a.c.detector == "head_vfh_svm") {
      cb::apps::HeadTrainCommand h;
      h.dataset = a.c.dataset, h.out = a.c.out, h.camera = a.c.camera, h.force = a.c.force;
      h.max_train_samples = a.c.max_train_samples, h.max_val_samples = a.c.max_val_samples;
      h.progress = a.c.progress, h.command = command;
      std::cout << cb::apps::HeadTrainSummaryTable(cb::apps::RunHeadTraining(h));
      return 0;
    }
    if (a.c.detector == "pcl_people") {
      cb::apps::PclPeopleTrainCommand p;
      p.dataset = a.c.dataset, p.out = a.c.out, p.camera = a.c.camera, p.force = a.c.force;
      p.max_train_samples = a.c.max_train_samples, p.max_val_samples = a.c.max_val_samples;
      p.progress = a.c.progress, p.command = command;
      std::cout << cb::apps::PclPeopleTrainSummaryTable(cb::apps::RunPclPeopleTraining(p));
      return 0;
    }
    const cb::apps::TrainSummary s = cb::apps::RunTraining(a.c);
    std::cout << cb::apps::TrainSummaryTable(s);
  } catch (const cb::Interrupted& e) {
    if (::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
    std::fprintf(stderr, "crowdbench: %s; the checkpoint is kept in %s: run the same command again to go on\n",
                 e.what(), cb::OneLine(*output).c_str());
    return e.exit_status();
  }
  return 0;
}

CLI::App* AddEvaluate(CLI::App& app, cb::apps::EvaluateCommand* c) {
  CLI::App* e = app.add_subcommand(
      "evaluate", "Score a trained detector on a dataset split as seed 001 does (AP per class, distance AP, Fig. 6)");
  e->add_option("model", c->model, "Model file of crowdbench train")->required();
  e->add_option("dataset", c->dataset, "Dataset folder of crowdbench export")->required();
  e->add_option("--out", c->out, "Output folder")->required();
  e->add_flag("--force", c->force, kForceHelp);
  e->add_option("--split", c->split, "train, val or test (default test)")->check(CLI::IsMember({"train", "val", "test"}));
  e->add_option("--camera", c->camera, "Export camera (default: the dataset's only camera)");
  e->add_option("--threads", c->threads, "Torch threads (default 2)")->check(CLI::Range(1, 64));
  return e;
}

CLI::App* AddStepSweep(CLI::App& app, StepSweepArgs* a) {
  CLI::App* sweep = app.add_subcommand(
      "step-sweep", "Detected, Covered and time of crowd_flow against its sampling step (seed 000, Fig. 8)");
  sweep->add_option("scenario", a->scenario, "Scenario YAML (the built-in default without one)");
  sweep->add_option("--steps", a->steps, "Steps in px")->delimiter(',')->check(CLI::Range(1, 64));
  sweep->add_option("--frames", a->frames, "Number of frames")->check(CLI::Range(2, 100000));
  sweep->add_option("--flow", a->flow, "Optical flow")->check(CLI::IsMember({"dis", "farneback"}));
  sweep->add_option("--out", a->out, "Output folder (default: runs/<scenario>_step_sweep)");
  sweep->add_flag("--force", a->force, kForceHelp);
  return sweep;
}

int Validate(const std::string& path) {
  const Loaded l = Load(path, std::nullopt);
  std::printf("%s: valid (%s, %s, %d frames at %g Hz)\n", path.c_str(), l.scenario.name.c_str(),
              l.scenario.AgentsText().c_str(), l.scenario.frame_count(), l.scenario.frame_rate_hz);
  return 0;
}

struct SchemaArgs {
  bool csv = false;
  std::string update;  ///< A Markdown file whose schema blocks to regenerate.
};

CLI::App* AddSchema(CLI::App& app, SchemaArgs* a) {
  CLI::App* schema = app.add_subcommand(
      "schema", "Every scenario key with its type, unit, range, default and meaning");
  schema->add_flag("--csv", a->csv, "As CSV (default: Markdown tables)");
  schema->add_option("--update", a->update,
                     "Regenerate the schema blocks of this Markdown file (docs/scenario.md)");
  return schema;
}

std::string Quoted(const std::string& v) {
  std::string o = "\"";
  for (char c : v) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

int Schema(const SchemaArgs& a) {
  const std::vector<cb::config::SchemaRow> rows = cb::apps::ScenarioSchema();
  if (!a.update.empty()) {
    const std::string before = cb::ReadFile(a.update);
    const std::string after = cb::apps::UpdateSchemaBlocks(before, rows);
    for (const std::string& s : cb::apps::SectionsWithoutBlock(after, rows))
      std::fprintf(stderr, "schema: no block lists %s\n", s.empty() ? "the top level" : s.c_str());
    if (after != before) cb::WriteFileAtomic(a.update, after);
    std::printf("%s: %s\n", a.update.c_str(), after != before ? "updated" : "up to date");
    return 0;
  }
  if (!a.csv) {
    std::fputs(cb::config::SchemaMarkdown(rows).c_str(), stdout);
    return 0;
  }
  std::printf("path,type,unit,range,default,meaning\n");
  for (const auto& r : rows) {
    std::printf("%s,%s,%s,%s,%s,%s\n", Quoted(r.Path()).c_str(), Quoted(r.type).c_str(),
                Quoted(r.unit).c_str(), Quoted(r.range).c_str(), Quoted(r.default_value).c_str(),
                Quoted(r.meaning).c_str());
  }
  return 0;
}

int Gallery(const GalleryArgs& a, std::string* output) {
  *output = a.out;
  cb::apps::WriteKindGallery(a.out, a.force);
  std::printf("gallery: %s/ (kind_*.png, kinds.png, pose_*.png, poses.png)\n", a.out.c_str());
  return 0;
}

int StepSweep(const StepSweepArgs& a, std::string* output) {
  Loaded l = Load(a.scenario, std::nullopt);
  namespace crowd_flow = cb::perception::crowd_flow;
  auto& flow_config =
      l.scenario.method_configs.Get<crowd_flow::CrowdFlowConfig>(crowd_flow::kMethodName);
  if (a.flow == "dis") flow_config.flow = crowd_flow::FlowAlgorithm::kDis;
  if (a.flow == "farneback") flow_config.flow = crowd_flow::FlowAlgorithm::kFarneback;
  *output = a.out.empty() ? "runs/" + cb::PortableFileName(l.scenario.name) + "_step_sweep" : a.out;
  cb::CheckOutputDir(*output, a.force);  // before minutes of rendering
  const cb::apps::StepSweepResult r =
      cb::apps::RunStepSweep(l.scenario, a.steps, a.frames, ::isatty(STDERR_FILENO));
  cb::apps::WriteStepSweep(r, *output, a.force);
  std::cout << cb::apps::StepSweepTable(r);
  std::cout << "results: " << *output << "/ (step_sweep.csv, step_sweep.txt, step_sweep.png)\n";
  return 0;
}

int SensorCheck(const CheckArgs& a, std::string* output) {
  cb::apps::SensorCheckOptions o;
  o.frames = a.frames;
  if (a.model == "kinect_v1") o.models = {cb::render::DepthModel::kKinectV1};
  if (a.model == "kinect_v2") o.models = {cb::render::DepthModel::kKinectV2};
  *output = a.out;
  cb::CheckOutputDir(a.out, a.force);  // before minutes of rendering
  std::fprintf(stderr, "sensor-check: rendering calibration scenes...\n");
  const cb::apps::SensorCheckResult r = cb::apps::RunSensorCheck(o);
  cb::apps::WriteSensorCheck(r, a.out, a.force);
  std::cout << cb::apps::SensorCheckTable(r);
  std::cout << "results: " << a.out
            << "/ (sensor_noise.csv, sensor_shadow.csv, sensor_reasons.csv, sensor_check.png, "
               "box_reasons.png)\n";
  return 0;
}

int SensorCompare(const CompareArgs& a, std::string* output) {
  cb::apps::SensorCompareOptions o;
  for (const std::string& p : a.real) o.real.emplace_back(p);
  if (!a.scene.empty()) o.scene = a.scene;
  o.frames = a.frames;
  if (a.focal_px > 0) o.focal_px = a.focal_px;
  *output = a.out;
  cb::CheckOutputDir(a.out, a.force);
  o.progress = [](const std::string& line) { std::fprintf(stderr, "sensor-compare: %s\n", line.c_str()); };
  const cb::apps::SensorCompareResult r = cb::apps::RunSensorCompare(o);
  cb::apps::WriteSensorCompare(r, a.out, a.force);
  std::cout << cb::apps::SensorCompareTable(r);
  std::cout << "results: " << a.out << "/ (sensor_compare.txt, sensor_compare.csv, sensor_compare.png)\n";
  return 0;
}

int CrowdCheck(const CrowdCheckArgs& a, std::string* output) {
  cb::apps::CrowdCheckOptions o = a.quick ? cb::apps::CrowdCheckOptions::Quick()
                                          : cb::apps::CrowdCheckOptions{};
  o.seed = ParseSeed(a.seed);
  if (!a.scenario.empty()) o.base_config = cb::apps::LoadScenarioFile(a.scenario).world.crowd;
  if (!a.model.empty())
    o.base_config.model = a.model == "social_force" ? cb::crowds::CrowdModel::kSocialForce
                                                    : cb::crowds::CrowdModel::kCollisionFreeSpeed;
  o.progress = [](const std::string& line) { std::fprintf(stderr, "crowd-check: %s\n", line.c_str()); };
  *output = a.out;
  cb::CheckOutputDir(a.out, a.force);  // before minutes of simulation
  const cb::apps::CrowdCheckResult r = cb::apps::RunCrowdCheck(o);
  cb::apps::WriteCrowdCheck(r, a.out, a.force);
  const std::vector<cb::apps::CrowdCheckLine> lines = cb::apps::JudgeCrowdCheck(r);
  std::cout << cb::apps::CrowdCheckTable(lines);
  std::cout << "results: " << a.out
            << "/ (fundamental_diagram, single_file, bottleneck, lanes, groups, rimea .csv; "
               "fundamental_diagram, single_file, bottleneck, lanes .png; crowd_check.txt)\n";
  const std::vector<std::string> failed = cb::apps::FailedChecks(lines);
  if (failed.empty()) return 0;
  std::cout.flush();
  std::string which;
  for (const std::string& f : failed) which += (which.empty() ? "" : "; ") + f;
  std::fprintf(stderr, "crowd-check: %zu checks failed: %s\n", failed.size(), which.c_str());
  return 2;
}

std::string CommandLine(int argc, char** argv) {
  std::string line = "crowdbench";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool plain = arg.find_first_not_of(
                           "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.,:/=+") ==
                       std::string::npos;
    line += " " + (plain && !arg.empty() ? arg : "'" + arg + "'");
  }
  return line;
}

int Export(const ExportArgs& a, const std::string& command, std::string* output) {
  cb::apps::ExportOptions o;
  o.scenarios = a.scenarios;
  o.out = a.out;
  o.force = a.force;
  if (!a.seeds.empty()) cb::apps::ParseSeedRange(a.seeds, &o);
  o.frames_per_scenario = a.frames_per_scenario;
  o.every = a.every;
  o.jobs = a.jobs;
  o.split = cb::apps::ParseSplit(a.split);
  o.formats = cb::apps::ParseFormats(a.formats);
  o.cameras.clear();
  std::stringstream cameras(a.cameras);
  for (std::string c; std::getline(cameras, c, ',');) o.cameras.push_back(c);
  o.randomise = a.randomise;
  o.progress = ::isatty(STDERR_FILENO);
  o.command = command;
  *output = a.out;
  try {
    const cb::apps::ExportSummary s = cb::apps::RunExport(o);
    std::cout << cb::apps::ExportSummaryTable(s);
    std::cout << "dataset: " << a.out << "/ (CARD.md, dataset.json, coco/, sequences/)\n";
  } catch (const cb::Interrupted& e) {
    if (::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
    std::fprintf(stderr, "crowdbench: %s; the finished sequences are kept in %s.partial: run the same command again to go on\n",
                 e.what(), cb::OneLine(a.out).c_str());
    return e.exit_status();
  }
  return 0;
}

int Run(const RunArgs& a, std::string* output) {
  std::optional<uint64_t> seed;
  if (a.seed_option->count() > 0) seed = ParseSeed(a.seed);
  const Loaded l = Load(a.scenario, seed);
  cb::apps::RunOptions options;
  options.out_dir = a.out.empty() ? "runs/" + cb::PortableFileName(l.scenario.name) : a.out;
  options.force = a.force;
  options.frames = a.frames;
  options.save_frames = a.save_frames;
  options.progress = ::isatty(STDERR_FILENO);
  options.scenario_yaml = l.yaml;
  *output = options.out_dir.string();
  const cb::apps::RunResult result = cb::apps::RunScenario(l.scenario, options);
  std::cout << cb::apps::SummaryTable(result);
  if (a.profile) std::cout << "\n" << cb::apps::ProfileTable(result);
  std::cout << "results: " << options.out_dir.string() << "/ (report.json, frames.csv, truth.csv"
            << (a.save_frames || l.scenario.save_frames ? ", frames/*.png" : "") << ")\n";
  return 0;
}

struct SweepArgs {
  std::string sweep, out, shard;
  int jobs = 1, slurm = 0, cpus_per_task = 1;
  bool resume = false, merge = false, submit = false, wait = false;
};

CLI::App* AddSweep(CLI::App& app, SweepArgs* a) {
  CLI::App* s = app.add_subcommand(
      "sweep", "Run a scenario over a grid of its keys' values and seeds; a CSV and plots with 95 % bands (docs/sweeps.md)");
  s->add_option("sweep", a->sweep, "Sweep file (YAML: a base scenario, its axes, the seeds)")->required();
  s->add_option("--out", a->out, "Folder of the runs and results (default runs/sweep_<sweep name>)");
  s->add_option("--jobs", a->jobs, "Runs at once (default 1)")->check(CLI::Range(1, 256));
  s->add_option("--shard", a->shard, "K/N: run every N-th run from the K-th only (no results; --merge after)");
  s->add_flag("--resume", a->resume, "Go on with a sweep that was stopped (finished runs are kept, never rerun)");
  s->add_flag("--merge", a->merge, "Run nothing: write the results from the runs that finished");
  s->add_option("--slurm", a->slurm, "Write a Slurm job array of this many shards and the merge after it")
      ->check(CLI::Range(1, 10000));
  s->add_option("--cpus-per-task", a->cpus_per_task, "With --slurm: CPUs of each shard's task (its --jobs)")
      ->check(CLI::Range(1, 256));
  s->add_flag("--submit", a->submit, "With --slurm: submit the array and the merge (sbatch)");
  s->add_flag("--wait", a->wait, "With --submit: return when the merge has run (sbatch --wait)");
  return s;
}

int Sweep(const SweepArgs& a, std::string* output) {
  CB_CHECK(!(a.merge && !a.shard.empty()), "--merge and --shard: a merge runs nothing");
  CB_CHECK(a.slurm == 0 || (a.shard.empty() && !a.merge), "--slurm writes the shards and the merge: not with --shard or --merge");
  CB_CHECK(a.slurm > 0 || (!a.submit && !a.wait), "--submit and --wait go with --slurm N");
  cb::apps::SweepOptions o;
  if (!a.shard.empty()) o.shard = cb::apps::ParseShard(a.shard), o.sharded = true;
  const cb::apps::Sweep sweep = cb::apps::LoadSweep(a.sweep);
  o.out = a.out.empty() ? "runs/sweep_" + cb::PortableFileName(sweep.name) : a.out;
  o.jobs = a.jobs;
  o.resume = a.resume;
  o.binary = cb::apps::SelfBinary();
  (void)output;  // finished runs stay: a stop does not leave "nothing written"
  if (a.slurm > 0) {
    cb::apps::SlurmOptions slurm;
    slurm.shards = a.slurm;
    slurm.cpus_per_task = a.cpus_per_task;
    slurm.submit = a.submit;
    slurm.wait = a.wait;
    std::cout << cb::apps::WriteSlurm(sweep, o, slurm);
    return 0;
  }
  std::fprintf(stderr, "sweep: %s: %zu cells x %zu seeds = %zu runs%s\n", sweep.name.c_str(), sweep.cells.size(),
               sweep.seeds.size(), sweep.runs.size(),
               o.sharded ? (", shard " + a.shard).c_str() : "");
  if (!a.merge) {
    const cb::apps::SweepOutcome r = cb::apps::RunSweep(sweep, o);
    std::cout << "sweep: ran " << r.runs_ran << " of " << r.runs_selected << " runs"
              << (o.sharded ? " of shard " + a.shard : std::string()) << " in " << cb::Format("%.1f", r.seconds)
              << " s (" << r.runs_done_before << " finished before, " << r.runs_failed << " failed)\n";
    if (r.runs_failed > 0) std::cout << "sweep: first failure: " << r.first_failure << "\n";
    if (o.sharded) {
      std::cout << "runs: " << o.out.string() << "/runs/ (the results: crowdbench sweep " << a.sweep << " --out "
                << o.out.string() << " --merge)\n";
      return r.runs_failed > 0 ? 1 : 0;
    }
  }
  const cb::apps::SweepResults m = cb::apps::MergeSweep(sweep, o.out);
  std::cout << m.table;
  std::cout << "results: " << o.out.string() << "/ (";
  for (size_t i = 0; i < m.files.size(); ++i) std::cout << (i ? ", " : "") << m.files[i];
  std::cout << ")\n";
  for (const std::string& note : m.notes) std::cout << "warning: " << note << "\n";
  if (m.missing + m.failed > 0) {
    std::cout << "sweep: " << m.rows << " of " << sweep.runs.size() << " runs have results; " << m.failed
              << " failed, " << m.missing << " not run (first: " << m.first_missing << ")"
              << (m.missing > 0 ? ": run the missing shards, or --resume" : "") << "\n";
    return 1;
  }
  return 0;
}

struct TestArgs {
  std::string suite, out, junit;
  int jobs = 1;
};

CLI::App* AddTest(CLI::App& app, TestArgs* a) {
  CLI::App* t = app.add_subcommand(
      "test", "Run a suite of scenarios with floors and ceilings on their reports; exit 2 when a check fails (docs/suites.md)");
  t->add_option("suite", a->suite, "Suite file (YAML: cases of a scenario and its checks)")->required();
  t->add_option("--out", a->out, "Folder of the cases' runs (default runs/test_<suite name>)");
  t->add_option("--jobs", a->jobs, "Cases run at once (default 1)")->check(CLI::Range(1, 64));
  t->add_option("--junit", a->junit, "Write JUnit XML there, for CI servers");
  return t;
}

// A --junit path: a new file, or one an earlier `crowdbench test` wrote.
void CheckJUnitOut(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(p, ec))) return;
  CB_CHECK(fs::is_regular_file(p, ec), p.string() << " exists and is not a file: it is not replaced");
  std::string head;
  try {
    head = cb::ReadFile(p, 1 << 30).substr(0, 200);
  } catch (const cb::Error&) {
  }
  CB_CHECK(head.find("<!-- crowdbench test -->") != std::string::npos,
           p.string() << " exists and is not a JUnit file of crowdbench test: it is not replaced");
}

int Test(const TestArgs& a, std::string* output) {
  const cb::apps::Suite suite = cb::apps::LoadSuite(a.suite);
  if (!a.junit.empty()) CheckJUnitOut(a.junit);
  cb::apps::SuiteOptions o;
  o.out = a.out.empty() ? "runs/test_" + cb::PortableFileName(suite.name) : a.out;
  o.jobs = a.jobs;
  o.binary = cb::apps::SelfBinary();
  (void)output;  // the cases that finished keep their runs: a stop does not leave "nothing written"
  const cb::apps::SuiteResult r = cb::apps::RunSuite(suite, o);
  std::cout << cb::apps::SuiteTable(r);
  if (!a.junit.empty()) {
    cb::WriteFileAtomic(a.junit, cb::apps::SuiteJUnit(r));
    std::cout << "junit: " << a.junit << "\n";
  }
  std::cout << "runs: " << o.out.string() << "/ (each case's run folder and log)\n";
  return r.failed_checks() > 0 ? 2 : 0;
}

struct EdgeCasesArgs {
  std::string method, out, seed = "1", search = "ce", measure = "recall", families;
  int budget = 40, jobs = 1;
  double keep_below = 1.0;
};

CLI::App* AddEdgeCases(CLI::App& app, EdgeCasesArgs* a) {
  CLI::App* e = app.add_subcommand(
      "edge-cases", "Generate occlusion cases and keep those that break a method, as replayable scenarios (docs/edge_cases.md)");
  e->add_option("--method", a->method, "The method to break (a registered one)")->required();
  e->add_option("--out", a->out, "Folder of the cases, their runs and the ranking")->required();
  e->add_option("--budget", a->budget, "Runs of the search (default 40; the families' 30 come on top)")->check(CLI::Range(0, 10000));
  e->add_option("--seed", a->seed, "Seed of the search's draws and of every case's scenario (default 1)");
  e->add_option("--jobs", a->jobs, "Runs at once (default 1)")->check(CLI::Range(1, 256));
  e->add_option("--search", a->search, "ce (cross-entropy method, default) or random (uniform draws)")
      ->check(CLI::IsMember({"ce", "random"}));
  e->add_option("--measure", a->measure, "What is minimised: a key of report.json's methods[NAME] (default recall)");
  e->add_option("--keep-below", a->keep_below, "Cases scoring below it are kept in cases/ (default 1)");
  e->add_option("--families", a->families, "Comma-separated families to run, or none (default: every one)");
  return e;
}

int EdgeCases(const EdgeCasesArgs& a, std::string* output) {
  cb::apps::EdgeCaseOptions o;
  o.method = a.method;
  o.out = a.out;
  o.binary = cb::apps::SelfBinary();
  o.budget_runs = a.budget;
  o.seed = ParseSeed(a.seed);
  o.jobs = a.jobs;
  o.search = a.search == "random" ? cb::apps::EdgeSearch::kRandom : cb::apps::EdgeSearch::kCrossEntropy;
  o.measure = a.measure;
  o.keep_below = a.keep_below;
  std::istringstream families(a.families);
  for (std::string f; std::getline(families, f, ',');) o.families.push_back(f);
  (void)output;  // the runs that finished stay: a stop does not leave "nothing written"
  const cb::apps::EdgeCaseResult r = cb::apps::RunEdgeCases(o);
  std::cout << cb::apps::EdgeCaseTable(r);
  std::cout << "results: " << o.out.string() << "/ (cases/, cases.csv, edge_cases.json, runs/)\n";
  return 0;
}

/// The one line of a run stopped by SIGINT / SIGTERM; @returns its exit status.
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
  RunArgs run_args;
  std::string validate_path;
  GalleryArgs gallery_args;
  CheckArgs check_args;
  CompareArgs compare_args;
  CrowdCheckArgs crowd_check_args;
  StepSweepArgs step_sweep_args;
  SweepArgs sweep_args;
  SchemaArgs schema_args;
  ExportArgs export_args;
  TrainArgs train_args;
  cb::apps::EvaluateCommand evaluate_args;
  TestArgs test_args;
  EdgeCasesArgs edge_args;
  CLI::App* run = AddRun(app, &run_args);
  CLI::App* validate = AddValidate(app, &validate_path);
  CLI::App* gallery = AddGallery(app, &gallery_args);
  CLI::App* check = AddSensorCheck(app, &check_args);
  CLI::App* compare = AddSensorCompare(app, &compare_args);
  CLI::App* crowd_check = AddCrowdCheck(app, &crowd_check_args);
  CLI::App* step_sweep = AddStepSweep(app, &step_sweep_args);
  CLI::App* sweep = AddSweep(app, &sweep_args);
  CLI::App* schema = AddSchema(app, &schema_args);
  CLI::App* export_ = AddExport(app, &export_args);
  CLI::App* train = AddTrain(app, &train_args);
  CLI::App* evaluate = AddEvaluate(app, &evaluate_args);
  CLI::App* test = AddTest(app, &test_args);
  CLI::App* edge = AddEdgeCases(app, &edge_args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "crowdbench: error: %s (see crowdbench --help)\n", e.what());
    return 1;
  }

  std::string output;  // the running subcommand's output folder, once known
  try {
    if (*validate) return Validate(validate_path);
    if (*schema) return Schema(schema_args);
    cb::InstallInterruptHandlers();
    if (*gallery) return Gallery(gallery_args, &output);
    if (*step_sweep) return StepSweep(step_sweep_args, &output);
    if (*sweep) return Sweep(sweep_args, &output);
    if (*check) return SensorCheck(check_args, &output);
    if (*compare) return SensorCompare(compare_args, &output);
    if (*crowd_check) return CrowdCheck(crowd_check_args, &output);
    if (*run) return Run(run_args, &output);
    if (*test) return Test(test_args, &output);
    if (*edge) return EdgeCases(edge_args, &output);
    if (*export_) return Export(export_args, CommandLine(argc, argv), &output);
    if (*train) return Train(train_args, CommandLine(argc, argv), &output);
    if (*evaluate) {
      evaluate_args.command = CommandLine(argc, argv);
      evaluate_args.progress = ::isatty(STDERR_FILENO);
      output = evaluate_args.out.string();
      std::cout << cb::apps::EvaluateSummaryTable(cb::apps::RunEvaluate(evaluate_args));
      std::cout << "report: " << output << "/report.md\n";
      return 0;
    }
    return 1;
  } catch (const cb::Interrupted& e) {
    return ReportInterrupted(e, output);
  } catch (const std::exception& e) {
    // An error that a signal caused (a read or write it cut short) is the signal's.
    if (cb::InterruptSignal() != 0) return ReportInterrupted(cb::Interrupted(cb::InterruptSignal()), output);
    std::fprintf(stderr, "crowdbench: error: %s\n", cb::OneLine(e.what()).c_str());
    return 1;
  }
}
