// `crowdbench test SUITE.yaml` end to end through the binary, as a CI job runs it: a suite with a
// deliberately failing floor exits 2 (the bench's status for "ran, and a check failed") and says which check failed and with what value, its JUnit
// file parses with Python's xml module and counts the same; a suite that passes exits 0; bad
// suites get one line and run nothing. And the report-path lookup on hand-made JSON.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "apps/suite.h"
#include "tests/apps/shell.h"

namespace crowdbench::apps {
namespace {
namespace fs = std::filesystem;

crowdbench::testing::ShellResult Crowdbench(const std::string& args) {
  return crowdbench::testing::RunShell(std::string(CROWDBENCH_BINARY) + " " + args + " 2>&1");
}
fs::path Scratch(const std::string& name) { return crowdbench::testing::ScratchPath("suite_test", name); }
using crowdbench::testing::ReadText;

fs::path WriteSuite(const std::string& name, const std::string& yaml) {
  const fs::path p = Scratch(name);
  std::ofstream(p) << yaml;
  return p;
}

TEST(SuiteLookUp, WalksObjectsListsByNameAndByIndex) {
  const std::string report =
      R"({"methods": [{"name": "a", "recall": 0.5, "ok": true}, {"name": "b", "recall": null}],
          "timing": {"wall_s": 2}})";
  EXPECT_EQ(LookUp(report, {"methods", "a", "recall"}).value, 0.5);  // keys as JSON sorts them, below
  EXPECT_EQ(LookUp(report, {"methods", "0", "ok"}).value, 1.0);  // index; true reads as 1
  EXPECT_EQ(LookUp(report, {"timing", "wall_s"}).value, 2.0);
  const ReportValue none = LookUp(report, {"methods", "b", "recall"});
  EXPECT_FALSE(none.value);
  EXPECT_NE(none.why_none.find("null"), std::string::npos) << none.why_none;
  const ReportValue missing = LookUp(report, {"methods", "a", "recal"});
  EXPECT_FALSE(missing.value);
  EXPECT_NE(missing.why_none.find("no methods.a.recal (there: name, ok, recall)"), std::string::npos) << missing.why_none;
  EXPECT_NE(LookUp(report, {"methods", "c"}).why_none.find("(there: a, b, 0..1)"), std::string::npos);
  EXPECT_NE(LookUp(report, {"timing"}).why_none.find("not a number"), std::string::npos);
}

TEST(SuiteLoad, TheShippedExampleSuiteLoads) {
  const Suite s = LoadSuite("configs/suites/smoke.yaml");  // scenarios, checks and methods checked
  EXPECT_EQ(s.name, "smoke");
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.cases[1].name, "ktp_still");
  EXPECT_EQ(s.checks[1][1].path, (std::vector<std::string>{"methods", "pcl_people", "heads", "ap"}));
  EXPECT_EQ(s.checks[1][1].op, ">=");
}

// Five frames of the default scenario (the corridor walkers and euclidean_clusters): two checks
// that hold whatever the detector does (its recall lies in [0, 1]; the run has 5 frames), one
// that no run can meet (a recall above 1).
const std::string kCase = "  - scenario: configs/default.yaml\n    frames: 5\n    seed: 4\n";

TEST(SuiteRun, AFailingFloorExitsTwoAndTheJUnitFileSaysWhich) {
  const fs::path suite = WriteSuite("failing.yaml", "name: floors\ncases:\n" + kCase +
                                                        "    checks:\n"
                                                        "      - methods.euclidean_clusters.recall >= 0\n"
                                                        "      - methods.euclidean_clusters.recall > 1\n"
                                                        "      - timing.frames == 5\n");
  const fs::path junit = Scratch("floors.xml"), out = Scratch("floors_runs");
  const auto r = Crowdbench("test " + suite.string() + " --out " + out.string() + " --junit " + junit.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("methods.euclidean_clusters.recall > 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not > 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("floors: 2 of 3 checks passed in 1 cases"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "default" / "report.json"));
  EXPECT_NE(ReadText(out / "suite.json").find("\"failed_checks\": 1"), std::string::npos);
  // Run again into the same folder: it is the suite's own, so its runs are replaced.
  EXPECT_EQ(Crowdbench("test " + suite.string() + " --out " + out.string() + " --junit " + junit.string()).exit_code, 2);
  // The JUnit file as a CI server reads it: Python's own XML parser, the counts and the failure.
  const auto py = crowdbench::testing::RunShell(
      "env -u LD_PRELOAD -u ASAN_OPTIONS /usr/bin/python3 -c \"import xml.etree.ElementTree as E; "
      "r = E.parse('" + junit.string() + "').getroot(); s = r.find('testsuite'); "
      "c = s.findall('testcase'); f = [t for t in c if t.find('failure') is not None]; "
      "print(r.tag, s.get('tests'), s.get('failures'), len(c), len(f), f[0].get('name'), f[0].get('classname'))\" 2>&1");
  ASSERT_EQ(py.exit_code, 0) << py.out;
  EXPECT_EQ(py.out, "testsuites 3 1 3 1 methods.euclidean_clusters.recall > 1 floors.default\n");
}

TEST(SuiteRun, APassingSuiteExitsZeroWithTwoJobs) {
  const fs::path suite = WriteSuite("passing.yaml", "name: ok\ncases:\n" + kCase +
                                                        "    checks: [methods.euclidean_clusters.recall <= 1,"
                                                        " timing.per_frame_ms.total.median_ms > 0]\n"
                                                        "  - {name: second, scenario: configs/default.yaml, frames: 3,"
                                                        " checks: [timing.frames == 3]}\n");
  const auto r = Crowdbench("test " + suite.string() + " --jobs 2 --out " + Scratch("ok_runs").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("ok: 3 of 3 checks passed in 2 cases"), std::string::npos) << r.out;
}

TEST(SuiteRun, BadSuitesGetOneLineAndRunNothing) {
  const fs::path out = Scratch("never");
  auto one_line = [&](const std::string& yaml, const std::string& part) {
    const fs::path suite = WriteSuite("bad.yaml", yaml);
    const auto r = Crowdbench("test " + suite.string() + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_EQ(crowdbench::testing::Lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(part), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "a bad suite ran";
  };
  one_line("cases:\n" + kCase + "    checks: [methods.euclidean_clusters.recall at least 0.9]\n",
           "bad.yaml:5:14: cases[0].checks[0]: \"methods.euclidean_clusters.recall at least 0.9\" is not PATH OP NUMBER");
  one_line("cases:\n" + kCase + "    checks: [recall => 0.9]\n", "\"=>\" is not a comparison");
  one_line("cases:\n" + kCase + "    checks: [methods.crowd_flow.recall >= 0.9]\n",
           "configs/default.yaml runs no method crowd_flow (it runs: euclidean_clusters)");
  one_line("cases:\n  - {scenario: configs/nothing_here.yaml, checks: [timing.frames == 1]}\n",
           "cases[0].scenario: cannot read configs/nothing_here.yaml");
  one_line("cases:\n" + kCase + "    checks: [timing.frames == 5]\n    speed: 2\n", "cases[0].speed");
  one_line("cases: []\n", "a suite needs at least one case");
  // Report values that no run of the scenario has: named with the keys there are at that point.
  one_line("cases:\n" + kCase + "    checks: [methods.euclidean_clusters.recal >= 0.9]\n",
           "report.json has no methods.euclidean_clusters.recal (there: f1, fn, fp, frames, groups");
  one_line("cases:\n" + kCase + "    checks: [timing.framez == 5]\n", "report.json has no timing.framez (there: ");
  one_line("cases:\n" + kCase + "    checks: [crowd.footprint_overlap >= 0]\n",
           "crowd.footprint_overlap is not one value in report.json but holds frames_with_overlap, max_depth_m");
  // A user's file where the JUnit file would go: refused before anything runs, untouched.
  const fs::path notes = Scratch("notes.xml");
  std::ofstream(notes) << "<my/>\n";
  const fs::path suite = WriteSuite("good.yaml", "cases:\n" + kCase + "    checks: [timing.frames == 5]\n");
  const auto r = Crowdbench("test " + suite.string() + " --out " + out.string() + " --junit " + notes.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("is not a JUnit file of crowdbench test: it is not replaced"), std::string::npos) << r.out;
  EXPECT_EQ(ReadText(notes), "<my/>\n");
  EXPECT_FALSE(fs::exists(out));
  // A user's folder as --out (the cases' logs would go there): refused, untouched.
  const fs::path mine = Scratch("my_folder");
  fs::create_directories(mine);
  std::ofstream(mine / "default.log") << "mine\n";
  const auto m = Crowdbench("test " + suite.string() + " --out " + mine.string());
  EXPECT_EQ(m.exit_code, 1) << m.out;
  EXPECT_NE(m.out.find("is not a folder of crowdbench test (no suite.json): it is not used"), std::string::npos) << m.out;
  EXPECT_EQ(ReadText(mine / "default.log"), "mine\n");
  EXPECT_FALSE(fs::exists(mine / "default"));
}

}  // namespace
}  // namespace crowdbench::apps
