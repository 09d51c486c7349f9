#pragma once
// `crowdbench test SUITE.yaml`: a suite of scenarios, each with floors and ceilings on values of
// its run's report.json, run headless, as a CI job runs them. Each case is one `crowdbench run`
// (a process of its own, `jobs` at a time), its report kept in OUT/<case>/ and OUT/suite.json
// the results (OUT must be new, empty or an earlier suite's); then a table of
// every check with its measured value, JUnit XML for CI servers (GitLab, Jenkins, GitHub
// Actions reporters), and an exit status of 2 when any check fails. docs/suites.md.
//
//   name: smoke
//   cases:
//     - scenario: configs/default.yaml        # from the current folder, as `crowdbench run`
//       seed: 3                                # default: the scenario's
//       frames: 30                             # default: the scenario's whole run
//       checks:
//         - methods.euclidean_clusters.recall >= 0.9
//         - timing.per_frame_ms.total.median_ms <= 80
//
// A check is `PATH OP NUMBER`. PATH walks report.json by its keys, dot-separated; in a list, a
// key picks the element whose "name" it is (`methods.crowd_flow`), a number the element at that
// index. OP is one of >= <= > < == !=. true and false read as 1 and 0.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/config.h"

namespace crowdbench::apps {

struct SuiteCheck {
  std::string text;  ///< As written.
  std::vector<std::string> path;
  std::string op;
  double bound = 0;
};

struct SuiteCase {
  std::string name;  ///< Default: the scenario file's stem (made unique by its position).
  std::string scenario;
  std::optional<uint64_t> seed;
  int frames = 0;  ///< 0: the scenario's whole run.
  std::vector<std::string> checks;
  void Serialize(config::Archive& a);
};

struct Suite {
  std::string name = "suite";
  std::filesystem::path source;
  std::vector<SuiteCase> cases;
  std::vector<std::vector<SuiteCheck>> checks;  ///< Parsed, per case.
  void Serialize(config::Archive& a);
};

/// Reads and checks a suite before anything runs: the YAML, each check's form, each scenario
/// (loaded as `crowdbench run` loads it), and that a check's `methods.NAME` names one of its
/// scenario's methods. @throws Error, one line "FILE:LINE:COL: KEY: what is wrong".
Suite LoadSuite(const std::filesystem::path& path);

/// The value at `path` in `report` (JSON text), or why there is none: the key that is missing
/// and the keys there are at that point. @throws nothing.
struct ReportValue {
  std::optional<double> value;
  std::string why_none;
};
ReportValue LookUp(const std::string& report_json, const std::vector<std::string>& path);

struct CheckResult {
  SuiteCheck check;
  std::optional<double> value;
  bool passed = false;
  std::string message;  ///< Why it failed (the value and the bound, or no value).
};

struct CaseResult {
  std::string name;
  double seconds = 0;
  std::string error;  ///< The run's own last line when it failed; then every check fails.
  std::vector<CheckResult> checks;
  bool passed() const;
};

struct SuiteOptions {
  std::filesystem::path out;    ///< Each case's run in out/<case>/.
  std::filesystem::path binary; ///< The crowdbench to run the cases with.
  int jobs = 1;
  bool force = false;           ///< Replace the runs of an earlier `test` in `out`.
};

struct SuiteResult {
  std::string name;
  std::vector<CaseResult> cases;
  double seconds = 0;
  int failed_checks() const;
};

/// Runs every case (`jobs` at a time) and evaluates its checks. @throws Error for an `out` that
/// holds something else, Interrupted on SIGINT / SIGTERM (the runs stopped).
SuiteResult RunSuite(const Suite& suite, const SuiteOptions& options);

/// One row per check: case, check, measured value, PASS / FAIL; then the totals.
std::string SuiteTable(const SuiteResult& r);

/// JUnit XML: one <testsuite>, a <testcase> per check (classname the case), <failure> for
/// each failed one.
std::string SuiteJUnit(const SuiteResult& r);

}  // namespace crowdbench::apps
