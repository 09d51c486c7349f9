// `crowdbench edge-cases`: the family grid as the seed papers describe it (every case a scenario
// that parses, with the agents where the family puts them); then end to end through the binary,
// as a user runs it: a small run (one family and a search of 6 runs, 2 at a time) writes its
// cases, and replaying each one with `crowdbench run` gives exactly the score it recorded; the
// same seed with one job gives the same cases and scores; `random` draws the same first
// generation as `ce`; a bad method is one line and creates nothing; a user's folder is refused and
// left as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>

#include "apps/edge_cases.h"
#include "apps/scenario.h"
#include "common/format.h"
#include "tests/apps/shell.h"

namespace crowdbench::apps {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;
using crowdbench::testing::ReadText;

crowdbench::testing::ShellResult Crowdbench(const std::string& args) {
  return crowdbench::testing::RunShell(std::string(CROWDBENCH_BINARY) + " " + args + " 2>&1");
}
fs::path Scratch(const std::string& name) { return crowdbench::testing::ScratchPath("edge_cases_test", name); }

const GeneratedCase& Find(const std::vector<GeneratedCase>& cases, const std::string& name) {
  for (const GeneratedCase& c : cases)
    if (c.name == name) return c;
  ADD_FAILURE() << "no case " << name;
  return cases.front();
}

// ---------------------------------------------------------------------------------------------
// The families, without running anything.

TEST(EdgeCaseFamilies, EachHasItsBaseAndOneVariantPerParameter) {
  const std::vector<GeneratedCase> cases = FamilyCases("euclidean_clusters", 7);
  const std::vector<std::string> families = EdgeFamilies();
  ASSERT_EQ(families.size(), 6u);  // the six families of the seed papers
  ASSERT_EQ(cases.size(), families.size() * 5);  // base + distance, offset, speed, heading
  std::set<std::string> names;
  for (const GeneratedCase& c : cases) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name << " twice";
    EXPECT_EQ(c.generation, -1);
    const Scenario s = ParseScenario(c.yaml, c.name);  // a standalone scenario file
    EXPECT_EQ(s.name, c.name);
    EXPECT_EQ(s.seed, 7u);
    EXPECT_EQ(s.frame_count(), 30);  // 2 s at 15 Hz
    EXPECT_EQ(s.methods, std::vector<std::string>{"euclidean_clusters"});
    EXPECT_DOUBLE_EQ(s.world.camera.height_m, 1.2);
  }
  for (const std::string& f : families)
    for (const char* v : {"base", "distance", "offset", "speed", "heading"}) EXPECT_TRUE(names.count(f + "_" + v)) << f << v;
  // One family alone, and none.
  EXPECT_EQ(FamilyCases("crowd_flow", 1, {"too_close"}).size(), 5u);
  EXPECT_TRUE(FamilyCases("crowd_flow", 1, {"none"}).empty());
  try {
    FamilyCases("crowd_flow", 1, {"l_shaped"});
    ADD_FAILURE() << "an unknown family was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--families l_shaped is not a family (allowed: l_shaped_group,"), std::string::npos)
        << e.what();
  }
}

TEST(EdgeCaseFamilies, TheAgentsStandWhereTheSeedsPutThem) {
  const std::vector<GeneratedCase> cases = FamilyCases("euclidean_clusters", 1);
  const auto agents = [&](const std::string& name) { return ParseScenario(Find(cases, name).yaml, name).world.agents; };
  // Seed 000 Fig. 9f: a child behind an adult, both walking towards the sensor.
  const auto child = agents("child_behind_adult_base");
  ASSERT_EQ(child.size(), 2u);
  EXPECT_EQ(child[0].kind, crowds::AgentKind::kPerson);
  EXPECT_EQ(child[1].kind, crowds::AgentKind::kChild);
  EXPECT_GT(child[1].path_m[0].x(), child[0].path_m[0].x());  // farther from the sensor
  EXPECT_GT(child[0].path_m[0].x(), child[0].path_m[1].x());  // heading 180: towards it
  // Seed 000 Fig. 1: three in an L, the third behind the leading pair.
  const auto l = agents("l_shaped_group_base");
  ASSERT_EQ(l.size(), 3u);
  EXPECT_GT(l[2].path_m[0].x(), l[0].path_m[0].x());
  EXPECT_DOUBLE_EQ(l[0].path_m[0].x(), l[1].path_m[0].x());  // side by side
  // Its speed variant differs from the base in the speed alone.
  const auto slow = agents("l_shaped_group_speed");
  EXPECT_LT(slow[0].speed_mps, l[0].speed_mps);
  // Seed 001 Sec. 4.4: one person who comes within 1 m of the sensor.
  const auto close = agents("too_close_distance");
  ASSERT_EQ(close.size(), 1u);
  EXPECT_LT(close[0].path_m.back().norm(), 1.0);
  // Seed 001: the push_wheelchair walking away (its pusher nearest the sensor), a wheelchair beyond.
  const auto push = agents("pusher_hides_wheelchair_base");
  ASSERT_EQ(push.size(), 2u);
  EXPECT_EQ(push[0].kind, crowds::AgentKind::kPushWheelchair);
  EXPECT_EQ(push[1].kind, crowds::AgentKind::kWheelchair);
  EXPECT_LT(push[0].path_m[0].x(), push[0].path_m[1].x());  // heading 0: away
  // Seed 002 Fig. 3: two people whose footprints touch (offset 0), a shoulder breadth apart.
  const auto contact = agents("people_in_contact_base");
  ASSERT_EQ(contact.size(), 2u);
  const double breadth_m = 2 * 0.23 * contact[0].height_m / 1.75;  // crowds/kinds.cc's footprint
  EXPECT_NEAR((contact[0].path_m[0] - contact[1].path_m[0]).norm(), breadth_m, 0.002);
  // A standing variant: a one-point path.
  EXPECT_EQ(agents("people_in_contact_speed")[0].path_m.size(), 1u);
}

TEST(EdgeCaseTable, ACaseWithNobodyToScoreIsSaidSoAndNotKept) {
  EdgeCaseResult r;
  r.method = "euclidean_clusters", r.measure = "recall", r.budget_runs = 2;
  EdgeCase broke;
  broke.name = "ce_0_00", broke.family = "search", broke.score = 0.25, broke.kept = true, broke.worst_frame = 4;
  EdgeCase nobody;
  nobody.name = "ce_0_01", nobody.family = "search", nobody.note = "nobody to score: no person was required in any frame";
  r.cases = {broke, nobody};
  const std::string table = EdgeCaseTable(r);
  EXPECT_NE(table.find("0.250"), std::string::npos) << table;
  EXPECT_NE(table.find("[nobody to score"), std::string::npos) << table;
  EXPECT_NE(table.find("1 of 2 cases broke euclidean_clusters (recall < 1)"), std::string::npos) << table;
  EXPECT_NE(table.find("1 with nobody to score; 0 runs failed"), std::string::npos) << table;
}

// ---------------------------------------------------------------------------------------------
// Through the binary.

// One family (5 cases) and a search of 6 runs: the population is 6 / 4 raised to 4, so the
// search runs generation 0 (4 cases) and generation 1 (the 2 left).
constexpr int kBudget = 6;
const std::string kSmall = "edge-cases --method euclidean_clusters --families l_shaped_group --seed 3 --budget 6";

json ReadJson(const fs::path& p) { return json::parse(ReadText(p), nullptr, false); }

struct SmallRun {
  fs::path out;
  crowdbench::testing::ShellResult shell;
  json results;
};

const SmallRun& Small() {
  static const SmallRun run = [] {
    SmallRun r;
    r.out = Scratch("small");
    r.shell = Crowdbench(kSmall + " --jobs 2 --out " + r.out.string());
    r.results = ReadJson(r.out / "edge_cases.json");
    return r;
  }();
  return run;
}

std::map<std::string, json> ScoresByName(const json& results) {
  std::map<std::string, json> scores;
  for (const json& c : results["cases"]) scores[c["name"]] = c["score"];
  return scores;
}

TEST(EdgeCasesRun, EveryCaseReplaysToTheScoreItRecorded) {
  const SmallRun& s = Small();
  ASSERT_EQ(s.shell.exit_code, 0) << s.shell.out;
  ASSERT_TRUE(s.results.is_object()) << "edge_cases.json does not parse";
  EXPECT_EQ(s.results["state"], "complete");
  const json& cases = s.results["cases"];
  ASSERT_EQ(cases.size(), 5u + kBudget);
  int search = 0, generation0 = 0, generation1 = 0;
  std::optional<double> previous;
  for (size_t i = 0; i < cases.size(); ++i) {
    const json& c = cases[i];
    const std::string name = c["name"];
    SCOPED_TRACE(name);
    EXPECT_EQ(c["rank"], i + 1);
    if (c["family"] == "search") {
      ++search;
      generation0 += c["generation"] == 0;
      generation1 += c["generation"] == 1;
    } else {
      EXPECT_EQ(c["family"], "l_shaped_group");
    }
    if (c["score"].is_null()) {  // not counted as 0: said why, not kept, ranked after the scores
      EXPECT_FALSE(c["note"].get<std::string>().empty());
      EXPECT_FALSE(c["kept"].get<bool>());
      previous = 2.0;
      continue;
    }
    const double score = c["score"];
    EXPECT_GE(score, 0.0);
    EXPECT_LE(score, 1.0);
    if (previous) {
      EXPECT_LE(*previous, score) << "not ranked worst first";
    }
    previous = score;
    EXPECT_EQ(c["kept"].get<bool>(), score < 1.0);  // --keep-below defaults to 1
    const fs::path yaml = s.out / c["yaml"].get<std::string>();
    EXPECT_EQ(c["yaml"].get<std::string>(), (score < 1.0 ? "cases/" : "runs/") + name + ".yaml");
    if (score < 1.0) {
      EXPECT_TRUE(fs::is_regular_file(s.out / "cases" / (name + ".png")));
    }
    // Replayed as any scenario: the same score, to the last bit.
    const fs::path replay = Scratch("replay_" + name);
    const auto r = Crowdbench("run " + yaml.string() + " --force --out " + replay.string());
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const json report = ReadJson(replay / "report.json");
    ASSERT_TRUE(report.is_object());
    EXPECT_EQ(report["methods"][0]["name"], "euclidean_clusters");
    EXPECT_EQ(report["methods"][0]["recall"].get<double>(), score);
  }
  EXPECT_EQ(search, kBudget);
  EXPECT_EQ(generation0, 4);
  EXPECT_EQ(generation1, 2);
  // The table and the CSV rank the same cases.
  EXPECT_NE(s.shell.out.find("search ce: lowest recall"), std::string::npos) << s.shell.out;
  EXPECT_EQ(crowdbench::testing::Lines(ReadText(s.out / "cases.csv")), 1 + 5 + kBudget);
}

TEST(EdgeCasesRun, TheSameSeedGivesTheSameCasesAndScoresWithOneJob) {
  const SmallRun& s = Small();
  ASSERT_EQ(s.shell.exit_code, 0) << s.shell.out;
  const fs::path out = Scratch("small_one_job");
  const auto r = Crowdbench(kSmall + " --jobs 1 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json again = ReadJson(out / "edge_cases.json");
  ASSERT_EQ(again["cases"].size(), s.results["cases"].size());
  for (size_t i = 0; i < again["cases"].size(); ++i) {
    const json &a = s.results["cases"][i], &b = again["cases"][i];
    EXPECT_EQ(a["name"], b["name"]) << "rank " << i + 1;
    EXPECT_EQ(a["score"], b["score"]) << a["name"];  // exact: JSON numbers as written
    EXPECT_EQ(a["parameters"], b["parameters"]) << a["name"];
    const std::string name = a["name"];
    EXPECT_EQ(ReadText(s.out / "runs" / (name + ".yaml")), ReadText(out / "runs" / (name + ".yaml"))) << name;
  }
}

TEST(EdgeCasesRun, RandomDrawsTheSameFirstGenerationAndReusesItsOwnFolder) {
  const SmallRun& s = Small();
  ASSERT_EQ(s.shell.exit_code, 0) << s.shell.out;
  const std::map<std::string, json> ce = ScoresByName(s.results);
  // Both searches draw generation 0 uniformly from the same stream of the seed: with a budget
  // of 4 random's one generation is ce's first, scene for scene.
  const fs::path out = Scratch("random");
  const std::string args = "edge-cases --method euclidean_clusters --families none --seed 3 --search random --out " + out.string();
  auto r = Crowdbench(args + " --budget 4");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json random = ReadJson(out / "edge_cases.json");
  EXPECT_EQ(random["search"], "random");
  ASSERT_EQ(random["cases"].size(), 4u);
  for (const auto& [name, score] : ScoresByName(random)) {
    ASSERT_EQ(name.rfind("random_0_", 0), 0u) << name;
    EXPECT_EQ(score, ce.at("ce_0_" + name.substr(9))) << name;
  }
  // Again into the same folder, with less: it is edge-cases' own, and the files the first wrote
  // for the cases this one does not make (scenarios, logs, kept copies) are gone.
  EXPECT_TRUE(fs::exists(out / "runs" / "random_0_03.yaml"));
  r = Crowdbench(args + " --budget 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(ReadJson(out / "edge_cases.json")["cases"].size(), 2u);
  for (const char* name : {"random_0_02", "random_0_03"})
    for (const char* file : {"runs/%s.yaml", "runs/%s.log", "cases/%s.yaml", "cases/%s.png"})
      EXPECT_FALSE(fs::exists(out / Format(file, name))) << Format(file, name);
  EXPECT_TRUE(fs::exists(out / "runs" / "random_0_01.yaml"));
}

TEST(EdgeCasesRun, AnUnknownMethodIsOneLineAndCreatesNothing) {
  const fs::path out = Scratch("never");
  const auto r = Crowdbench("edge-cases --method nope --budget 2 --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(crowdbench::testing::Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("--method nope is not a method (allowed: euclidean_clusters, crowd_flow"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  const auto m = Crowdbench("edge-cases --method euclidean_clusters --measure speed --out " + out.string());
  EXPECT_EQ(m.exit_code, 1) << m.out;
  EXPECT_NE(m.out.find("--measure speed is not a measure (allowed: recall,"), std::string::npos) << m.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST(EdgeCasesRun, AFolderOfSomethingElseIsRefusedAndLeftAsItWas) {
  const fs::path mine = Scratch("my_folder");
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "mine\n";
  const auto r = Crowdbench("edge-cases --method euclidean_clusters --budget 2 --families none --out " + mine.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(crowdbench::testing::Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("is not a folder of crowdbench edge-cases (no edge_cases.json): it is not used"), std::string::npos)
      << r.out;
  EXPECT_EQ(ReadText(mine / "notes.txt"), "mine\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(mine), fs::directory_iterator()), 1);  // nothing added
}

}  // namespace
}  // namespace crowdbench::apps
