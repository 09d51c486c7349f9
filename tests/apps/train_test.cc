// `crowdbench train` and `crowdbench evaluate` end to end, through the binary as a user runs
// them, on a tiny export of a sparse corridor (tests/data/scenarios/aid_tiny.yaml): both of seed
// 001's detectors learn, a killed training goes on from its checkpoint to the same weights, and bad input gets
// one line and loses nothing.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <thread>

#include "perception/aid_net/detector.h"
#include "tests/apps/shell.h"

namespace crowdbench::apps {
namespace {
namespace fs = std::filesystem;

crowdbench::testing::ShellResult Crowdbench(const std::string& args) {
  return crowdbench::testing::RunShell(std::string(CROWDBENCH_BINARY) + " " + args + " 2>&1");
}

fs::path Scratch(const std::string& name) { return crowdbench::testing::ScratchPath("train_test", name); }
using crowdbench::testing::kSanitized;
using crowdbench::testing::ReadText;

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// Sixteen seeds of the corridor, 8 frames each (every 8th): train 8 sequences (64 images), val 4,
// test 4. Many seeds of few frames: the people and their aids differ from sample to sample.
// Under the sanitizers, which check no learned figure (kSanitized), half the seeds.
const fs::path& Dataset() {
  static const fs::path d = [] {
    const fs::path out = Scratch("tiny");
    const auto r = Crowdbench(std::string("export tests/data/scenarios/aid_tiny.yaml --seeds ") +
                              (kSanitized ? "1..8" : "1..16") + " --frames-per-scenario 8 "
                              "--every 8 --jobs 2 --split 0.5:0.25:0.25 --formats coco --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return out;
  }();
  return d;
}

// The tiny training: half the shipped net's width, 480 steps of 4 images, one thread (the
// weights depend on the thread count): about 80 s. Under the sanitizers 3 epochs of 8 steps.
const int kTinyEpochs = kSanitized ? 3 : 30;
const std::string kTiny = " --input-width 320 --channels 8 --epochs " + std::to_string(kTinyEpochs) + " --batch 4 --threads 1";

// A model trained on the tiny export with `args`.
fs::path TrainOnTiny(const std::string& name, const std::string& args) {
  const fs::path out = Scratch(name);
  const auto r = Crowdbench("train " + Dataset().string() + " --out " + out.string() + args);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return out;
}

const fs::path& TinyModel() {
  static const fs::path m = TrainOnTiny("tiny.pt", kTiny);
  return m;
}

TEST(Train, TheTinyDetectorLearnsFarAboveChance) {
  // Chance: the seeded initial weights score every cell alike (CenterNet's prior p = 0.1), so
  // their boxes fall anywhere and the val mAP is near 0. Trained for 480 steps on 64 images of
  // a sparse corridor, the detector must find people and tell their aids apart on seeds it did
  // not see: a val mAP (IoU 0.5, the classes with labels) of at least 0.1, and at least ten
  // times what the untrained net scores.
  const nlohmann::json report = ReadJson(fs::path(TinyModel().string() + ".training") / "report.json");
  const double untrained = report["untrained"]["val_map"];
  const double trained = report["epochs"].back()["val_map"];
  EXPECT_LT(untrained, 0.02);
  if (!kSanitized) {
    EXPECT_GE(trained, std::max(0.1, 10 * untrained)) << report["epochs"].dump();
  }
  EXPECT_EQ(report["epochs"].size(), static_cast<size_t>(kTinyEpochs));
  EXPECT_TRUE(fs::exists(fs::path(TinyModel().string() + ".training") / "curves.png"));
  // The model carries what the tracker needs: a 6 × 6 confusion matrix, and R where at least 10
  // val detections matched a label of their class (the report counts them and says so).
  const perception::aid_net::Detector d(TinyModel());
  EXPECT_EQ(d.info().confusion.size(), 36u);
  const int pairs = report["tracker_pairs"];
  EXPECT_EQ(d.info().R.size(), pairs >= 10 ? 9u : 0u) << pairs;
  EXPECT_NE(ReadText(fs::path(TinyModel().string() + ".training") / "report.md")
                .find(pairs >= 10 ? "tracker R estimated" : "tracker R not estimated"),
            std::string::npos);
  EXPECT_EQ(d.info().modality, "depth");
}

// Seed 001's prior pipeline [ref. 18] on the same tiny export: depth-cluster proposals, each crop
// classified by a network of 8 channels, 8 epochs of 64 crops, one thread (2 under the sanitizers).
const std::string kTinyPrior =
    std::string(" --detector proposal_net --channels 8 --epochs ") + (kSanitized ? "2" : "8") + " --threads 1";

const fs::path& TinyPriorModel() {
  static const fs::path m = TrainOnTiny("tiny_prior.pt", kTinyPrior);
  return m;
}

TEST(Train, TheTinyPriorPipelineLearnsFarAboveChance) {
  const nlohmann::json report = ReadJson(fs::path(TinyPriorModel().string() + ".training") / "report.json");
  EXPECT_EQ(report["detector"], "proposal_net");
  // In a sparse corridor most people stand apart, so most taught labels have a proposal: at
  // least two thirds (the hand-drawn cases of depth_proposals_test are the exact checks).
  EXPECT_GE(report["proposal_recall"].get<double>(), 2.0 / 3) << report.dump().substr(0, 1500);
  // Chance: the seeded classifier scores each proposal near 1/6 for every class, unrelated to
  // what it holds, so each class's detections are its proposals in an arbitrary order: its AP
  // is about its share of the proposals (times their recall). Trained, the scores must rank a
  // class's own proposals first: a val mAP at least 0.15 above and twice the untrained one.
  const double untrained = report["untrained"]["val_map"];
  const double trained = report["epochs"].back()["val_map"];
  if (!kSanitized) {
    EXPECT_GE(trained, std::max(untrained + 0.15, 2 * untrained)) << report["epochs"].dump();
    // The prior pipeline's depth is the mean of the cluster's points: its true positives keep
    // their depth within 0.5 m nearly always, so the distance AP at 0.5 m is close to the 2D AP.
    EXPECT_GE(report["epochs"].back()["val_map_0.5m"].get<double>(), 0.8 * trained);
  }
  EXPECT_GT(report["foreground_crops"].get<int>(), 0);
  // Its model file is a proposal_net model with what the tracker needs.
  EXPECT_EQ(perception::aid_net::ReadModelInfo(TinyPriorModel()).detector, "proposal_net");
  EXPECT_EQ(perception::aid_net::ReadModelInfo(TinyPriorModel()).confusion.size(), 36u);
}

TEST(Evaluate, ScoresThePriorPipelineAndRunsItInAScenario) {
  const fs::path out = Scratch("eval_prior");
  const auto r = Crowdbench("evaluate " + TinyPriorModel().string() + " " + Dataset().string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = ReadJson(out / "report.json");
  EXPECT_EQ(j["detector"], "proposal_net");
  EXPECT_GT(j["detections"].get<int>(), 0);
  // The whole stack with the prior pipeline's detector: every stage scored.
  const fs::path yaml = Scratch("prior_stack.yaml");
  std::ofstream(yaml) << "name: prior_stack\nseed: 31\nduration_s: 2\nframe_rate_hz: 15\n"
                      << "scene: {hall: {min_m: [-1.0, -1.8], max_m: [11.0, 1.8], wall_height_m: 2.8}}\n"
                      << "sensor: {model: kinect_v1, height_m: 1.1, pitch_deg: -6.0}\n"
                      << "agents:\n  - {id: 1, kind: wheelchair, path_m: [[4.0, 0.3], [9.0, 0.3]]}\n"
                      << "  - {id: 2, kind: person, path_m: [[3.0, -0.8], [8.0, -0.8]]}\n"
                      << "perception: {methods: [mobility_aids], mobility_aids: {model: " << TinyPriorModel().string()
                      << "}}\n";
  const fs::path run = Scratch("prior_run");
  const auto ran = Crowdbench("run " + yaml.string() + " --frames 10 --out " + run.string());
  ASSERT_EQ(ran.exit_code, 0) << ran.out;
  const nlohmann::json rj = ReadJson(run / "report.json");
  ASSERT_EQ(rj["methods"].size(), 1u) << rj.dump().substr(0, 2000);
  EXPECT_EQ(rj["methods"][0]["stages"].size(), 3u);
}

// A short training (4 epochs: 64 steps) for the kill-and-resume check, once without a stop.
const std::string kShort = " --input-width 320 --channels 8 --epochs 4 --batch 4 --threads 1 --checkpoint-every 20";

TEST(Train, AKilledTrainingGoesOnToTheSameWeights) {
  const fs::path whole = Scratch("whole.pt"), out = Scratch("killed.pt");
  const auto unstopped = Crowdbench("train " + Dataset().string() + " --out " + whole.string() + kShort);
  ASSERT_EQ(unstopped.exit_code, 0) << unstopped.out;
  const std::string args = "train " + Dataset().string() + " --out " + out.string() + kShort;
  std::vector<std::string> words;
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  const pid_t pid = crowdbench::testing::SpawnLogged(CROWDBENCH_BINARY, words, Scratch("killed.log"));
  ASSERT_GT(pid, 0);
  const fs::path checkpoint = fs::path(out.string() + ".training") / "checkpoint.pt";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(checkpoint) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_FALSE(fs::exists(out)) << "the training finished before it was killed";
  const auto resumed = Crowdbench(args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resumed at step"), std::string::npos) << resumed.out;
  // The same detections, to the bit, as the training that was never stopped.
  const perception::aid_net::Detector a(whole), b(out);
  const nlohmann::json coco = ReadJson(Dataset() / "coco" / "depth_val.json");
  const cv::Mat image = cv::imread((Dataset() / coco["images"][0]["depthjet_file_name"].get<std::string>()).string());
  const auto da = a.Detect(image, 0.05), db = b.Detect(image, 0.05);
  ASSERT_EQ(da.size(), db.size());
  ASSERT_FALSE(da.empty());
  for (size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(da[i].score, db[i].score);
    EXPECT_EQ(da[i].x0, db[i].x0);
    EXPECT_EQ(da[i].depth_m, db[i].depth_m);
  }
}

TEST(Evaluate, ScoresTheTestSplitAsSeed001) {
  const fs::path out = Scratch("eval");
  const auto r = Crowdbench("evaluate " + TinyModel().string() + " " + Dataset().string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = ReadJson(out / "report.json");
  EXPECT_EQ(j["split"], "test");
  // Fig. 6's sweep: 0, 0.25, …, 3.5 m (15 thresholds) and the plain 2D AP.
  ASSERT_EQ(j["distance_ap"].size(), 16u);
  EXPECT_TRUE(j["distance_ap"].back()["max_depth_error_m"].is_null());
  // A looser depth test keeps every true positive a tighter one keeps: the mAP cannot fall.
  for (size_t t = 1; t < j["distance_ap"].size(); ++t)
    EXPECT_GE(j["distance_ap"][t]["map"].get<double>(), j["distance_ap"][t - 1]["map"].get<double>() - 1e-12);
  EXPECT_EQ(j["by_depth"].size(), 8u);
  EXPECT_TRUE(fs::exists(out / "distance_ap.png"));
  EXPECT_TRUE(fs::exists(out / "report.md"));
}

TEST(Train, BadInputGetsOneLineAndLosesNothing) {
  auto one_line = [](const crowdbench::testing::ShellResult& r, const std::string& part) {
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_EQ(crowdbench::testing::Lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(part), std::string::npos) << r.out;
  };
  // Not a dataset.
  const fs::path empty = Scratch("empty_dir");
  fs::create_directories(empty);
  one_line(Crowdbench("train " + empty.string() + " --out " + Scratch("x.pt").string()), "not a crowdbench dataset");
  // A dataset whose categories are not seed 001's classes.
  const fs::path other = Scratch("other_classes");
  fs::create_directories(other / "coco");
  std::ofstream(other / "dataset.json") << R"({"categories": [{"id": 1, "name": "car"}]})";
  one_line(Crowdbench("train " + other.string() + " --out " + Scratch("x.pt").string()), "not seed 001's five classes");
  // An empty val split: export with no share for it.
  const fs::path no_val = Scratch("no_val");
  ASSERT_EQ(Crowdbench("export tests/data/scenarios/aid_tiny.yaml --seeds 1..2 --frames-per-scenario 2 --split 1:0:0 "
                       "--formats coco --out " + no_val.string()).exit_code, 0);
  one_line(Crowdbench("train " + no_val.string() + " --out " + Scratch("x.pt").string()), "the val split of camera depth is empty");
  // A user's file where the model would go: refused, untouched, with or without --force.
  const fs::path users = Scratch("notes.txt");
  std::ofstream(users) << "my notes\n";
  one_line(Crowdbench("train " + Dataset().string() + " --out " + users.string() + " --force"), "is not a crowdbench model");
  std::ifstream in(users);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "my notes");
  // A model file of the wrong kind given to evaluate, and to a scenario's method.
  one_line(Crowdbench("evaluate " + users.string() + " " + Dataset().string() + " --out " + Scratch("e2").string()),
           "not a torch model archive");
  EXPECT_FALSE(fs::exists(Scratch("e2")));
}

TEST(MobilityAidsMethod, TheShippedStackFindsMostPeopleOnASeedItNeverSaw) {
  // configs/hospital_corridor_tracking.yaml: the robot drives into both flows of the corridor;
  // its seed (31) is none of the seeds (1..8) the shipped weights were trained on. Detector +
  // EKF + HMM must find at least half the people the scoring requires, within 0.5 m on the floor.
  const fs::path out = Scratch("run");
  const auto r = Crowdbench("run configs/hospital_corridor_tracking.yaml --frames 45 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = ReadJson(out / "report.json");
  bool found = false;
  for (const auto& m : j["methods"]) {
    if (m["name"] != "mobility_aids") continue;
    found = true;
    EXPECT_GE(m["recall"].get<double>(), 0.5) << m.dump();
    // Every stage is scored (Fig. 9). The detector reports one person under two classes at
    // once (two heat maps peak on one body); the association puts both on one track, so the
    // tracks' class-blind precision must be above the boxes'.
    ASSERT_EQ(m["stages"].size(), 3u) << m.dump();
    EXPECT_EQ(m["stages"][0]["name"], "detector");
    EXPECT_EQ(m["stages"][2]["name"], "hmm");
    EXPECT_GT(m["stages"][1]["any_class"]["precision"].get<double>(),
              m["stages"][0]["any_class"]["precision"].get<double>()) << m["stages"].dump();
    // Tracks carry ids: CLEAR-MOT and HOTA, their counts adding up.
    const auto& mot = m["tracking"]["clear_mot"];
    ASSERT_TRUE(mot.is_object()) << m.dump();
    EXPECT_EQ(mot["tp"].get<long>() + mot["fn"].get<long>(), mot["truth"].get<long>());
    const double hota = m["tracking"]["hota"]["hota"];
    EXPECT_GT(hota, 0.0);
    EXPECT_LT(hota, 1.0);
  }
  EXPECT_TRUE(found) << j.dump().substr(0, 2000);
  for (const auto& m : j["methods"]) {
    if (m["name"] == "euclidean_clusters") {
      EXPECT_TRUE(m["tracking"].is_null()) << "it reports no track ids";
    }
  }
  // A wrong model file in the scenario: one line naming the key.
  const fs::path yaml = Scratch("wrong_model.yaml");
  std::ofstream(yaml) << "perception: {methods: [mobility_aids], mobility_aids: {model: configs/default.yaml}}\n";
  const auto bad = Crowdbench("run " + yaml.string() + " --frames 2 --out " + Scratch("bad_run").string());
  EXPECT_EQ(bad.exit_code, 1) << bad.out;
  EXPECT_EQ(crowdbench::testing::Lines(bad.out), 1) << bad.out;
  EXPECT_NE(bad.out.find("perception.mobility_aids.model"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(Scratch("bad_run")));
}

}  // namespace
}  // namespace crowdbench::apps
