// `crowdbench sweep` end to end through the binary: the CSV holds one row per cell and seed with
// the values of each run's own report.json, the cells' means are the means of their seeds, a
// sweep killed by SIGKILL and resumed gives the same CSV as one never stopped without running a
// finished run again, shards merged give the same CSV as one local run, and bad sweeps get one
// line and run nothing.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "apps/scenario.h"
#include "apps/sweep.h"
#include "tests/apps/shell.h"

namespace crowdbench::apps {
namespace {
namespace fs = std::filesystem;

crowdbench::testing::ShellResult Crowdbench(const std::string& args) {
  return crowdbench::testing::RunShell(std::string(CROWDBENCH_BINARY) + " " + args + " 2>&1");
}
fs::path Scratch(const std::string& name) { return crowdbench::testing::ScratchPath("sweep_test", name); }
using crowdbench::testing::ReadText;

fs::path Write(const std::string& name, const std::string& text) {
  const fs::path p = Scratch(name);
  std::ofstream(p) << text;
  return p;
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(ReadText(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::istringstream l(line);
    for (std::string f; std::getline(l, f, ',');) row.push_back(f);
    if (!line.empty() && line.back() == ',') row.push_back("");
    rows.push_back(row);
  }
  return rows;
}

size_t Column(const std::vector<std::string>& head, const std::string& name) {
  return static_cast<size_t>(std::find(head.begin(), head.end(), name) - head.begin());
}

// The number of attempts a run's log records (the sweep writes one header line per start).
int Attempts(const fs::path& log) {
  std::istringstream in(ReadText(log));
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.rfind("== crowdbench sweep: run ", 0) == 0;
  return n;
}

// The default scenario (eight walkers, euclidean_clusters), 4 frames a run: two sensor heights
// by two seeds.
const std::string kSweep =
    "name: heights\nscenario: configs/default.yaml\nseeds: [3, 4]\nframes: 4\n"
    "axes:\n  - key: sensor.height_m\n    values: [1.0, 1.5]\n";

TEST(SweepRun, TheCsvHoldsEachRunsReportAndTheCellsTheirMeans) {
  const fs::path sweep = Write("heights.yaml", kSweep);
  const fs::path out = Scratch("local");
  const auto r = Crowdbench("sweep " + sweep.string() + " --out " + out.string() + " --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto rows = ReadCsv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 5u) << "a header and 2 cells x 2 seeds";
  const auto& head = rows[0];
  const size_t recall = Column(head, "methods.euclidean_clusters.recall");
  ASSERT_LT(recall, head.size());
  EXPECT_EQ(head[1], "sensor.height_m");
  std::map<std::string, double> sum;
  std::map<std::string, std::vector<double>> by_cell;
  for (size_t i = 1; i < rows.size(); ++i) {
    const std::string id = rows[i][0] + "_seed" + rows[i][Column(head, "seed")];
    EXPECT_EQ(rows[i][Column(head, "status")], "ok");
    const nlohmann::json report = nlohmann::json::parse(ReadText(out / "runs" / id / "report.json"));
    EXPECT_EQ(report["scenario"]["seed"].get<int>(), std::stoi(rows[i][Column(head, "seed")]));
    EXPECT_EQ(report["scenario"]["frames"].get<int>(), 4);
    const Scenario cell = LoadScenarioFile(out / "cells" / (rows[i][0] + ".yaml"));
    EXPECT_DOUBLE_EQ(cell.world.camera.height_m, std::stod(rows[i][1])) << "the cell's value is in its scenario";
    double run_recall = -1;
    for (const auto& m : report["methods"])
      if (m["name"] == "euclidean_clusters") run_recall = m["recall"].get<double>();
    EXPECT_DOUBLE_EQ(std::stod(rows[i][recall]), run_recall) << id;
    sum[rows[i][0]] += run_recall;
    by_cell[rows[i][0]].push_back(run_recall);
  }
  // cells.csv: the mean of each cell's two seeds.
  const auto cells = ReadCsv(out / "cells.csv");
  int seen = 0;
  for (const auto& c : cells) {
    if (c.size() < 5 || c[2] != "methods.euclidean_clusters.recall") continue;
    EXPECT_EQ(c[3], "2");
    EXPECT_NEAR(std::stod(c[4]), sum[c[0]] / 2, 1e-12);
    // Two seeds: sd = |a - b| / sqrt(2), and the 95 % interval is mean -+ t(0.975, 1 df) sd / sqrt(2)
    // with t = 12.706, i.e. -+ 12.706 |a - b| / 2.
    const double half = 12.706 * std::abs(by_cell[c[0]][0] - by_cell[c[0]][1]) / 2;
    if (half > 0) {
      EXPECT_NEAR(std::stod(c[7]) - std::stod(c[4]), half, 1e-9);
      EXPECT_NEAR(std::stod(c[4]) - std::stod(c[6]), half, 1e-9);
    }
    ++seen;
  }
  EXPECT_EQ(seen, 2);
  EXPECT_TRUE(fs::is_regular_file(out / "plots" / "recall_vs_sensor.height_m.png"));
  EXPECT_NE(r.out.find("euclidean_clusters recall"), std::string::npos) << r.out;

  // Again into the same folder: refused without --resume, and everything kept.
  const auto again = Crowdbench("sweep " + sweep.string() + " --out " + out.string());
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.out.find("4 of 4 runs finished: --resume"), std::string::npos) << again.out;
  // --resume with every run finished runs none and writes the same CSV.
  const std::string csv = ReadText(out / "sweep.csv");
  const auto resumed = Crowdbench("sweep " + sweep.string() + " --out " + out.string() + " --resume");
  EXPECT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("ran 0 of 4 runs"), std::string::npos) << resumed.out;
  EXPECT_EQ(ReadText(out / "sweep.csv"), csv);
  for (const auto& e : fs::directory_iterator(out / "logs")) EXPECT_EQ(Attempts(e.path()), 1) << e.path();

  // Shards 1/2 and 2/2 into another folder, merged: the same CSV. Before the second shard ran,
  // the merge names what is missing and fails.
  const fs::path sharded = Scratch("sharded");
  const std::string base = "sweep " + sweep.string() + " --out " + sharded.string();
  const auto s1 = Crowdbench(base + " --shard 1/2");
  ASSERT_EQ(s1.exit_code, 0) << s1.out;
  EXPECT_NE(s1.out.find("ran 2 of 2 runs of shard 1/2"), std::string::npos) << s1.out;
  const auto early = Crowdbench(base + " --merge");
  EXPECT_EQ(early.exit_code, 1);
  EXPECT_NE(early.out.find("2 not run"), std::string::npos) << early.out;
  ASSERT_EQ(Crowdbench(base + " --shard 2/2").exit_code, 0);
  ASSERT_EQ(Crowdbench(base + " --merge").exit_code, 0);
  EXPECT_EQ(ReadText(sharded / "sweep.csv"), csv);
  EXPECT_EQ(ReadText(sharded / "cells.csv"), ReadText(out / "cells.csv"));
}

TEST(SweepRun, ASweepKilledAndResumedGivesTheSameCsvAndRunsNothingTwice) {
  // 3 cells x 2 seeds, one run at a time; SIGKILL once two runs have finished.
  const std::string text =
      "name: pitches\nscenario: configs/default.yaml\nseeds: [1, 2]\nframes: 4\n"
      "axes:\n  - key: sensor.pitch_deg\n    from: -12\n    to: -4\n    steps: 3\n";
  const fs::path sweep = Write("pitches.yaml", text);
  const fs::path whole = Scratch("whole"), killed = Scratch("killed");
  ASSERT_EQ(Crowdbench("sweep " + sweep.string() + " --out " + whole.string() + " --jobs 2").exit_code, 0);
  const pid_t pid = crowdbench::testing::SpawnLogged(CROWDBENCH_BINARY, {"sweep", sweep.string(), "--out", killed.string()},
                                                     Scratch("killed.log"));
  ASSERT_GT(pid, 0);
  const auto finished = [&] {
    int n = 0;
    std::error_code ec;
    if (fs::is_directory(killed / "runs", ec))
      for (const auto& e : fs::directory_iterator(killed / "runs")) n += fs::exists(e.path() / "report.json");
    return n;
  };
  for (int i = 0; i < 3000 && finished() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  const int before = finished();
  ASSERT_GE(before, 2);
  ASSERT_LT(before, 6) << "killed too late to test a resume";
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(finished(), before) << "a run went on after its sweep was killed";
  std::map<std::string, fs::file_time_type> done_before;  // run -> its report's time
  for (const auto& e : fs::directory_iterator(killed / "runs"))
    if (fs::exists(e.path() / "report.json")) done_before[e.path().filename()] = fs::last_write_time(e.path() / "report.json");

  const auto resumed = Crowdbench("sweep " + sweep.string() + " --out " + killed.string() + " --resume --jobs 2");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("ran " + std::to_string(6 - before) + " of 6 runs"), std::string::npos) << resumed.out;
  EXPECT_EQ(ReadText(killed / "sweep.csv"), ReadText(whole / "sweep.csv"));
  for (const auto& [id, time] : done_before) {
    EXPECT_EQ(Attempts(killed / "logs" / (id + ".log")), 1) << id << " finished before the kill and ran again";
    EXPECT_EQ(fs::last_write_time(killed / "runs" / id / "report.json"), time) << id << " was rewritten";
  }
  for (const auto& e : fs::directory_iterator(killed / "logs")) EXPECT_LE(Attempts(e.path()), 2) << e.path();
  int total_attempts = 0;
  for (const auto& e : fs::directory_iterator(killed / "logs")) total_attempts += Attempts(e.path());
  EXPECT_LE(total_attempts, 6 + 1) << "at most the one run the kill cut short ran twice";
}

// A run that fails (here its method's model file is missing: found when the run builds its
// methods, after the scenario parsed) is said so: exit 1, the run's own last line in the
// summary and in its CSV row, the row without values.
TEST(SweepRun, AFailedRunIsNamedWithItsOwnMessage) {
  const fs::path sweep = Write("fails.yaml",
                               "name: fails\nscenario: configs/ktp_still.yaml\nframes: 2\n"
                               "axes:\n  - key: perception.pcl_people.model_path\n    values: [models/missing.yaml]\n");
  const fs::path out = Scratch("fails");
  const auto r = Crowdbench("sweep " + sweep.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("1 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("c00_seed"), std::string::npos) << r.out;
  const auto rows = ReadCsv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 2u);
  const std::string status = rows[1][Column(rows[0], "status")];
  EXPECT_NE(status.find("failed: crowdbench: error: perception.pcl_people.model_path: cannot read models/missing.yaml"),
            std::string::npos)
      << status;
  EXPECT_EQ(rows[0].size(), 4u) << "no run gave a value: cell, axis, seed, status";
}

TEST(SweepLoad, BadSweepsGetOneLineAndRunNothing) {
  const fs::path out = Scratch("never");
  const auto expect_one_line = [&](const std::string& yaml, const std::string& expected, const std::string& flags = "") {
    const fs::path p = Write("bad.yaml", yaml);
    const auto r = Crowdbench("sweep " + p.string() + " --out " + out.string() + flags);
    EXPECT_EQ(r.exit_code, 1) << yaml;
    EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "nothing is written for a bad sweep";
  };
  const std::string head = "name: bad\nscenario: configs/station_rush_hour.yaml\n";
  expect_one_line(head + "axes:\n  - key: density[0].target_ppmm2\n    values: [1]\n",
                  "density[0].target_ppmm2 is not a scenario key (keys in density[]: name, region, target_ppm2");
  expect_one_line(head + "axes:\n  - key: sensor.hieght_m\n    values: [1]\n",
                  "keys in sensor: model, kinect_v1, kinect_v2, color, height_m");
  // The scenario parser's own message (density is at most 3 persons/m²), with the cell named.
  expect_one_line(head + "axes:\n  - key: density[0].target_ppm2\n    values: [1, 9]\n",
                  "cell c01 (density[0].target_ppm2 = 9): density[0].target_ppm2: 9 is out of range (0, 3]");
  expect_one_line(head + "axes:\n  - key: density[1].target_ppm2\n    values: [1]\n",
                  "the base scenario's density has 1 element, no density[1]");
  expect_one_line(head + "axes:\n  - key: flows.group_share\n    values: [0.5]\n", "flows is a list: name an element, flows[0]");
  expect_one_line(head + "axes:\n  - key: sensor\n    values: [1]\n", "sensor takes map");
  expect_one_line(head + "axes:\n  - key: sensor.height_m\n    from: 1\n    steps: 3\n", "steps and draws need from and to");
  expect_one_line(head + "axes:\n  - key: sensor.height_m\n    values: [1]\n", "--shard 5/4: K must be from 1 to N",
                  " --shard 5/4");
  expect_one_line(head + "seeds: [1, 2]\naxes:\n  - key: sensor.height_m\n    from: 1\n    to: 2\n    steps: 1000\n"
                         "  - key: sensor.pitch_deg\n    from: -10\n    to: 0\n    steps: 10\n",
                  "10000 cells x 2 seeds = 20000 runs, more than the 10000");
}

TEST(SweepRun, AFolderOfSomethingElseIsRefusedAndKept) {
  const fs::path sweep = Write("heights.yaml", kSweep);
  const fs::path mine = Scratch("mine");
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "keep me";
  const auto r = Crowdbench("sweep " + sweep.string() + " --out " + mine.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("is not a folder of crowdbench sweep"), std::string::npos) << r.out;
  EXPECT_EQ(ReadText(mine / "notes.txt"), "keep me");
  EXPECT_EQ(std::distance(fs::directory_iterator(mine), fs::directory_iterator()), 1);
  // Another sweep's folder is refused too: its plan differs.
  const fs::path other = Scratch("other");
  ASSERT_EQ(Crowdbench("sweep " + sweep.string() + " --out " + other.string() + " --shard 1/2").exit_code, 0);
  const fs::path changed = Write("changed.yaml", kSweep + "    # more\n  - key: sensor.pitch_deg\n    values: [-5]\n");
  const auto c = Crowdbench("sweep " + changed.string() + " --out " + other.string() + " --resume");
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.out.find("holds another sweep"), std::string::npos) << c.out;
}

}  // namespace
}  // namespace crowdbench::apps
