// `crowdbench train --detector head_vfh_svm` and `--detector pcl_people` (PCL's people detector,
// its peer) and the head scoring of a run, end to end through the binary as a user runs them, on
// a tiny export of the poses scene (configs/poses.yaml): each SVM ranks far above chance, a run
// with each model scores its heads, and bad input gets one line and loses nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/apps/shell.h"

namespace crowdbench::apps {
namespace {
namespace fs = std::filesystem;

crowdbench::testing::ShellResult Crowdbench(const std::string& args) {
  return crowdbench::testing::RunShell(std::string(CROWDBENCH_BINARY) + " " + args + " 2>&1");
}

fs::path Scratch(const std::string& name) { return crowdbench::testing::ScratchPath("head_train_test", name); }
using crowdbench::testing::ReadText;

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadText(p)); }

// Three seeds of the poses scene, 6 frames each (every 20th, 0.67 s apart): two sequences to
// train on (12 images), one to score (6).
const fs::path& Dataset() {
  static const fs::path data = [] {
    const fs::path out = Scratch("poses");
    const auto r = Crowdbench("export configs/poses.yaml --seeds 1..3 --frames-per-scenario 6 --every 20 --jobs 2 "
                              "--split 0.67:0.33:0 --formats coco --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return out;
  }();
  return data;
}

const fs::path& Model() {
  static const fs::path model = [] {
    const fs::path out = Scratch("heads.yml");
    const auto r = Crowdbench("train " + Dataset().string() + " --detector head_vfh_svm --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return out;
  }();
  return model;
}

TEST(HeadTrain, TheSvmRanksHeadsFarAboveChance) {
  ASSERT_EQ(ReadText(Model()).rfind("crowdbench head_vfh_svm model 1\n", 0), 0u);
  const nlohmann::json j = ReadJson(fs::path(Model().string() + ".training") / "report.json");
  const double positives = j.at("positives"), negatives = j.at("negatives_taught");
  ASSERT_GT(positives, 10);
  ASSERT_GT(negatives, 10);
  // A ranking by chance has an AP of about the share of heads among the candidates, times the
  // share of heads a candidate reaches; the SVM must more than double it.
  const double chance = positives / (positives + negatives) * j.at("val_candidate_recall").get<double>();
  const nlohmann::json& val = j.at("val");
  ASSERT_TRUE(val.at("ap").is_number()) << val.dump();
  EXPECT_GT(val.at("ap").get<double>(), 2 * chance) << "chance " << chance;
  EXPECT_GT(val.at("heads").get<int>(), 10);
  EXPECT_TRUE(fs::exists(fs::path(Model().string() + ".training") / "heads.png"));
}

TEST(HeadTrain, ARunWithTheModelScoresItsHeads) {
  std::string yaml = ReadText("configs/poses.yaml");
  const std::string from = "model_path: models/head_vfh_svm.yml";
  ASSERT_NE(yaml.find(from), std::string::npos);
  yaml.replace(yaml.find(from), from.size(), "model_path: " + Model().string());
  const fs::path scene = Scratch("poses.yaml"), out = Scratch("run");
  std::ofstream(scene) << yaml;
  const auto r = Crowdbench("run " + scene.string() + " --frames 6 --seed 9 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("head_vfh_svm         heads within 0.15 m:"), std::string::npos) << r.out;
  const nlohmann::json report = ReadJson(out / "report.json");
  const nlohmann::json& m = report.at("methods").at(0);
  ASSERT_EQ(m.at("name"), "head_vfh_svm");
  const nlohmann::json& heads = m.at("heads");
  EXPECT_GT(heads.at("heads").get<int>(), 20);  // about 10 people in view, 6 frames
  EXPECT_GT(heads.at("tp").get<int>(), 0);
  EXPECT_FALSE(heads.at("by_pose").empty());
  EXPECT_TRUE(fs::exists(out / "head_vfh_svm_heads.png"));
}

TEST(HeadTrain, BadInputGetsOneLineAndLosesNothing) {
  // A model path that holds something else is not replaced.
  const fs::path other = Scratch("notes.txt");
  std::ofstream(other) << "my notes\n";
  auto r = Crowdbench("train " + Dataset().string() + " --detector head_vfh_svm --out " + other.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find(other.string() + " exists and is not a head_vfh_svm model: it is not replaced"),
            std::string::npos) << r.out;
  EXPECT_EQ(ReadText(other), "my notes\n");
  // The model file of another detector, given to the head detector: one line naming it.
  const fs::path scene = Scratch("wrong_model.yaml");
  std::ofstream(scene) << "perception:\n  methods: [head_vfh_svm]\n  head_vfh_svm: {model_path: models/aid_net_depth.pt}\n";
  r = Crowdbench("run " + scene.string() + " --frames 1 --out " + Scratch("wrong_run").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("models/aid_net_depth.pt: not a head_vfh_svm model"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(fs::exists(Scratch("wrong_run")));
}

// PCL's people detector, trained on the same export.
const fs::path& PclModel() {
  static const fs::path model = [] {
    const fs::path out = Scratch("pcl_people.yaml");
    const auto r = Crowdbench("train " + Dataset().string() + " --detector pcl_people --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return out;
  }();
  return model;
}

TEST(PclPeopleTrain, TheHogSvmRanksPeopleAboveChance) {
  ASSERT_EQ(ReadText(PclModel()).rfind("window_height: 128\nwindow_width: 64\nSVM_offset: ", 0), 0u);
  const nlohmann::json j = ReadJson(fs::path(PclModel().string() + ".training") / "report.json");
  EXPECT_GT(j.at("cluster_positives").get<int>() + j.at("box_positives").get<int>(), 10);
  EXPECT_GT(j.at("background_negatives").get<int>(), 10);  // 4 per image asked
  // Ranked by chance, the val clusters' AP is about the share of them on a head times the share
  // of heads a cluster reaches (the most any ranking finds). Trained, the SVM must close at
  // least half the gap between the two.
  const double clusters = j.at("val_clusters"), on_heads = j.at("val_clusters_on_heads");
  ASSERT_GT(clusters, 5);
  const double ceiling = j.at("val_cluster_recall"), chance = on_heads / clusters * ceiling;
  const nlohmann::json& val = j.at("val");
  ASSERT_TRUE(val.at("ap").is_number()) << val.dump();
  EXPECT_GT(val.at("ap").get<double>(), chance + 0.5 * (ceiling - chance)) << "chance " << chance << ", ceiling " << ceiling;
  EXPECT_TRUE(fs::exists(fs::path(PclModel().string() + ".training") / "heads.png"));
}

TEST(PclPeopleTrain, ARunWithTheModelScoresItsHeads) {
  const fs::path scene = Scratch("poses_pcl.yaml"), out = Scratch("run_pcl");
  const std::string yaml = ReadText("configs/poses.yaml");
  ASSERT_NE(yaml.find("\nperception:\n"), std::string::npos);
  std::ofstream(scene) << yaml.substr(0, yaml.find("\nperception:\n")) << "\nperception: {methods: [pcl_people], "
                       << "pcl_people: {model_path: " << PclModel().string() << "}}\n";
  const auto r = Crowdbench("run " + scene.string() + " --frames 6 --seed 9 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("heads within 0.15 m:"), std::string::npos) << r.out;
  const nlohmann::json report = ReadJson(out / "report.json");
  const nlohmann::json& m = report.at("methods").at(0);
  ASSERT_EQ(m.at("name"), "pcl_people");
  EXPECT_GT(m.at("heads").at("heads").get<int>(), 20);
  EXPECT_TRUE(fs::exists(out / "pcl_people_heads.png"));
}

TEST(PclPeopleTrain, BadInputGetsOneLineAndLosesNothing) {
  // The head detector's model where PCL's would go: not replaced, even with --force.
  const std::string head_model = ReadText(Model());
  auto r = Crowdbench("train " + Dataset().string() + " --detector pcl_people --force --out " + Model().string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("is not a pcl_people HOG SVM"), std::string::npos) << r.out;
  EXPECT_EQ(ReadText(Model()), head_model);
  // The head detector's model given to PCL's: one line naming the key.
  const fs::path scene = Scratch("pcl_wrong_model.yaml");
  std::ofstream(scene) << "perception:\n  methods: [pcl_people]\n  pcl_people: {model_path: " << Model().string() << "}\n";
  r = Crowdbench("run " + scene.string() + " --frames 1 --out " + Scratch("pcl_wrong_run").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("perception.pcl_people.model_path"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(fs::exists(Scratch("pcl_wrong_run")));
}

}  // namespace
}  // namespace crowdbench::apps
