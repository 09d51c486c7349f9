#include "apps/suite.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fcntl.h>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "apps/processes.h"
#include "apps/report.h"
#include "apps/runner.h"
#include "apps/scenario.h"
#include "common/config_yaml.h"
#include "common/error.h"
#include "common/files.h"
#include "common/format.h"
#include "common/interrupt.h"
#include "common/stopwatch.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;

namespace {

constexpr int kMaxCases = 1000;
constexpr int kMaxChecks = 1000;
constexpr const char* kJUnitMark = "<!-- crowdbench test -->";
constexpr const char* kSuiteFile = "suite.json";  // marks a folder of crowdbench test
const std::vector<std::string> kOps = {">=", "<=", "==", "!=", ">", "<"};

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!s.empty() && s.back() == sep) parts.push_back("");
  return parts;
}

// "PATH OP NUMBER", or why not.
std::optional<SuiteCheck> ParseCheck(const std::string& text, std::string* why) {
  std::istringstream in(text);
  std::string path, op, number, extra;
  in >> path >> op >> number;
  if (path.empty() || number.empty() || (in >> extra)) {
    *why = "\"" + text + "\" is not PATH OP NUMBER (e.g. methods.euclidean_clusters.recall >= 0.9)";
    return std::nullopt;
  }
  if (std::find(kOps.begin(), kOps.end(), op) == kOps.end()) {
    *why = "\"" + op + "\" is not a comparison (allowed: >=, <=, >, <, ==, !=)";
    return std::nullopt;
  }
  SuiteCheck c;
  c.text = text;
  c.op = op;
  c.path = Split(path, '.');
  if (std::any_of(c.path.begin(), c.path.end(), [](const std::string& p) { return p.empty(); })) {
    *why = "\"" + path + "\" has an empty key";
    return std::nullopt;
  }
  char* end = nullptr;
  c.bound = std::strtod(number.c_str(), &end);
  if (end == number.c_str() || *end != '\0' || !std::isfinite(c.bound)) {
    *why = "\"" + number + "\" is not a finite number";
    return std::nullopt;
  }
  return c;
}

bool Compare(double v, const std::string& op, double bound) {
  if (op == ">=") return v >= bound;
  if (op == "<=") return v <= bound;
  if (op == ">") return v > bound;
  if (op == "<") return v < bound;
  if (op == "==") return v == bound;
  return v != bound;
}

std::string Keys(const nlohmann::json& j) {
  std::string keys;
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) keys += (keys.empty() ? "" : ", ") + k;
  } else if (j.is_array()) {
    for (const auto& e : j)
      if (e.is_object() && e.contains("name") && e["name"].is_string())
        keys += (keys.empty() ? "" : ", ") + e["name"].get<std::string>();
    keys += std::string(keys.empty() ? "" : ", ") + "0.." + std::to_string(static_cast<int>(j.size()) - 1);
  }
  return keys.empty() ? "none" : keys;
}

std::string Xml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += (static_cast<unsigned char>(c) < 0x20 && c != '\n') ? ' ' : c;
    }
  }
  return out;
}

std::string Number(double v) { return Format("%.6g", v); }

}  // namespace

void SuiteCase::Serialize(config::Archive& a) {
  a.Visit({"name", "the case's name (its run folder, its JUnit class); default: the scenario's file name"}, &name);
  a.Visit({"scenario", "scenario file, from the current folder (as crowdbench run)"}, &scenario);
  config::VisitOptional(a, {"seed", "the run's seed (as --seed); default: the scenario's"}, &seed);
  a.Visit({"frames", "frames to run (as --frames); 0: the scenario's whole run"}, &frames,
          config::IntRange{0, 10'000'000});
  a.VisitNames({"checks", "PATH OP NUMBER: a value of the run's report.json against a floor or ceiling"}, &checks);
}

void Suite::Serialize(config::Archive& a) {
  a.Visit({"name", "the suite's name (JUnit's testsuite)"}, &name);
  config::VisitStructs(a, {"cases", "the scenarios and their checks"}, &cases);
}

// The value under `key` in `at`: an object's key; in a list, the element of that "name" or at
// that index. nullptr when there is none.
const nlohmann::json* Step(const nlohmann::json& at, const std::string& key) {
  if (at.is_object()) return at.contains(key) ? &at[key] : nullptr;
  if (!at.is_array()) return nullptr;
  for (const auto& e : at)
    if (e.is_object() && e.contains("name") && e["name"] == key) return &e;
  if (!key.empty() && key.size() < 9 && std::all_of(key.begin(), key.end(), ::isdigit) && std::stoul(key) < at.size())
    return &at[std::stoul(key)];
  return nullptr;
}

std::string NoKey(const std::string& walked, const std::string& key, const nlohmann::json& at) {
  return "report.json has no " + (walked.empty() ? "" : walked + ".") + key + " (there: " + Keys(at) + ")";
}

// The report a run of `scenario` writes, with no frames: every section and key it can hold
// (each method's groups, tracking and heads sections included, as if it had them), null where a
// run fills in more.
nlohmann::json ReportSkeleton(const Scenario& scenario) {
  RunResult run;
  run.scenario = scenario;
  for (const std::string& name : scenario.methods) {
    MethodRun m;
    m.name = name;
    m.groups = m.tracked = m.heads = true;
    run.methods.push_back(std::move(m));
  }
  return nlohmann::json::parse(ReportJson(run));
}

// Why `path` names nothing in reports like `skeleton`, or "" when it may (a path that goes on
// past a null there is left to the run).
std::string MissingFromReport(const nlohmann::json& skeleton, const std::vector<std::string>& path) {
  const nlohmann::json* at = &skeleton;
  std::string walked;
  for (const std::string& key : path) {
    if (at->is_null() || (at->is_object() && at->empty())) return "";  // what a run fills in
    const bool index = !key.empty() && std::all_of(key.begin(), key.end(), ::isdigit);
    if (at->is_array() && (at->empty() || index)) return "";  // a list a run fills
    const nlohmann::json* next = Step(*at, key);
    if (!next) return NoKey(walked, key, *at);
    walked += (walked.empty() ? "" : ".") + key;
    at = next;
  }
  if (at->is_object() || (at->is_array() && !at->empty()))
    return walked + " is not one value in report.json but holds " + Keys(*at);
  return "";
}

Suite LoadSuite(const fs::path& path) {
  const std::string text = ReadFile(path);
  config::YamlDocument doc(text, path.string());
  Suite s;
  doc.Read([&s](config::Archive& a) { s.Serialize(a); });
  s.source = path;
  if (s.cases.empty()) doc.FailAt("cases", "a suite needs at least one case");
  if (s.cases.size() > kMaxCases) doc.FailAt("cases", Format("more than %d cases", kMaxCases));
  std::map<std::string, int> names;
  for (size_t i = 0; i < s.cases.size(); ++i) {
    SuiteCase& c = s.cases[i];
    const std::string at = Format("cases[%zu]", i);
    if (c.scenario.empty()) doc.FailAt(at, "scenario is required");
    if (c.checks.empty()) doc.FailAt(at, "checks: a case needs at least one");
    if (c.checks.size() > kMaxChecks) doc.FailAt(at + ".checks", Format("more than %d checks", kMaxChecks));
    if (c.name.empty()) c.name = fs::path(c.scenario).stem().string();
    if (c.name != PortableFileName(c.name))
      doc.FailAt(at + ".name", "\"" + c.name + "\" is not a plain file name (letters, digits, - _ .)");
    if (++names[c.name] > 1) doc.FailAt(at + ".name", "\"" + c.name + "\" names an earlier case too: give each a name");
    Scenario scenario;
    try {
      scenario = LoadScenarioFile(c.scenario);
    } catch (const Error& e) {
      doc.FailAt(at + ".scenario", e.what());
    }
    const nlohmann::json skeleton = ReportSkeleton(scenario);
    std::vector<SuiteCheck> parsed;
    for (size_t k = 0; k < c.checks.size(); ++k) {
      std::string why;
      const auto check = ParseCheck(c.checks[k], &why);
      const std::string where = Format("%s.checks[%zu]", at.c_str(), k);
      if (!check) doc.FailAt(where, why);
      const std::vector<std::string>& p = check->path;
      if (p[0] == "methods" && p.size() > 1 &&
          std::find(scenario.methods.begin(), scenario.methods.end(), p[1]) == scenario.methods.end() &&
          !std::all_of(p[1].begin(), p[1].end(), ::isdigit)) {
        std::string runs;
        for (const std::string& m : scenario.methods) runs += (runs.empty() ? "" : ", ") + m;
        doc.FailAt(where, "methods." + p[1] + ": " + c.scenario + " runs no method " + p[1] + " (it runs: " + runs + ")");
      }
      if (const std::string why = MissingFromReport(skeleton, p); !why.empty()) doc.FailAt(where, why);
      parsed.push_back(*check);
    }
    s.checks.push_back(std::move(parsed));
  }
  return s;
}

ReportValue LookUp(const std::string& report_json, const std::vector<std::string>& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(report_json);
  } catch (const std::exception&) {
    return {std::nullopt, "report.json cannot be read"};
  }
  const nlohmann::json* at = &j;
  std::string walked;
  for (const std::string& key : path) {
    const nlohmann::json* next = Step(*at, key);
    if (!next) return {std::nullopt, NoKey(walked, key, *at)};
    walked += (walked.empty() ? "" : ".") + key;
    at = next;
  }
  if (at->is_boolean()) return {at->get<bool>() ? 1.0 : 0.0, ""};
  if (at->is_number()) return {at->get<double>(), ""};
  if (at->is_null()) return {std::nullopt, walked + " is null in report.json (the run measured none)"};
  return {std::nullopt, walked + " is not a number in report.json (" + std::string(at->type_name()) + ")"};
}

bool CaseResult::passed() const {
  return error.empty() && std::all_of(checks.begin(), checks.end(), [](const CheckResult& c) { return c.passed; });
}

int SuiteResult::failed_checks() const {
  int n = 0;
  for (const CaseResult& c : cases)
    for (const CheckResult& k : c.checks) n += !k.passed;
  return n;
}

namespace {

// `out` made, or taken when it is empty or an earlier suite's (it holds suite.json): the logs
// and suite.json are written there, so a folder of anything else is not used.
void PrepareOut(const Suite& suite, const fs::path& out) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(out, ec))) {
    CB_CHECK(fs::is_directory(fs::symlink_status(out, ec)), out.string() << " exists and is not a folder");
    const bool ours = fs::is_regular_file(out / kSuiteFile, ec);
    CB_CHECK(ours || fs::is_empty(out, ec),
             out.string() << " exists and is not a folder of crowdbench test (no " << kSuiteFile << "): it is not used");
  }
  fs::create_directories(out, ec);
  CB_CHECK(!ec, "cannot create " << out.string() << ": " << ec.message());
  WriteFileAtomic(out / kSuiteFile, nlohmann::json{{"suite", suite.name}, {"source", suite.source.string()}}.dump(2) + "\n");
}

nlohmann::json ResultJson(const SuiteResult& r) {
  nlohmann::json cases = nlohmann::json::array();
  for (const CaseResult& c : r.cases) {
    nlohmann::json checks = nlohmann::json::array();
    for (const CheckResult& k : c.checks)
      checks.push_back({{"check", k.check.text}, {"value", k.value ? nlohmann::json(*k.value) : nlohmann::json(nullptr)},
                        {"passed", k.passed}, {"message", k.message}});
    cases.push_back({{"name", c.name}, {"seconds", c.seconds}, {"error", c.error}, {"checks", checks}});
  }
  return {{"suite", r.name}, {"seconds", r.seconds}, {"failed_checks", r.failed_checks()}, {"cases", cases}};
}

}  // namespace

SuiteResult RunSuite(const Suite& suite, const SuiteOptions& o) {
  PrepareOut(suite, o.out);
  SuiteResult r;
  r.name = suite.name;
  r.cases.resize(suite.cases.size());
  Stopwatch all;
  std::vector<ProcessTask> tasks;
  for (const SuiteCase& c : suite.cases) {
    ProcessTask t;
    t.args = {"run", c.scenario, "--out", (o.out / c.name).string(), "--force"};
    if (c.seed) t.args.insert(t.args.end(), {"--seed", std::to_string(*c.seed)});
    if (c.frames > 0) t.args.insert(t.args.end(), {"--frames", std::to_string(c.frames)});
    t.log = o.out / (c.name + ".log");
    std::error_code ec;
    fs::remove(t.log, ec);  // an earlier test's log in a folder of crowdbench test
    tasks.push_back(std::move(t));
  }
  const auto started = [&](size_t i) {
    std::fprintf(stderr, "test: %s (%zu of %zu)\n", suite.cases[i].name.c_str(), i + 1, suite.cases.size());
  };
  const auto ended = [&](const ProcessEnd& end) {
    const SuiteCase& c = suite.cases[end.index];
    CaseResult& cr = r.cases[end.index];
    cr.name = c.name;
    cr.seconds = end.seconds;
    std::string report;
    if (end.exit_status != 0) {
      cr.error = LastLogLine(tasks[end.index].log);
    } else {
      try {
        report = ReadFile(o.out / c.name / "report.json", 256u << 20);
      } catch (const Error& e) {
        cr.error = e.what();
      }
    }
    for (const SuiteCheck& k : suite.checks[end.index]) {
      CheckResult res;
      res.check = k;
      if (!cr.error.empty()) {
        res.message = "the run failed: " + cr.error;
      } else {
        const ReportValue v = LookUp(report, k.path);
        res.value = v.value;
        if (!v.value) {
          res.message = v.why_none;
        } else {
          res.passed = Compare(*v.value, k.op, k.bound);
          if (!res.passed) res.message = "measured " + Number(*v.value) + ", not " + k.op + " " + Number(k.bound);
        }
      }
      cr.checks.push_back(res);
    }
  };
  RunProcesses(o.binary, tasks, o.jobs, started, ended);
  r.seconds = all.Lap() / 1000.0;
  nlohmann::json j = ResultJson(r);
  j["source"] = suite.source.string();
  WriteFileAtomic(o.out / kSuiteFile, j.dump(2) + "\n");
  return r;
}

std::string SuiteTable(const SuiteResult& r) {
  size_t w_case = 4, w_check = 5;
  for (const CaseResult& c : r.cases) {
    w_case = std::max(w_case, c.name.size());
    for (const CheckResult& k : c.checks) w_check = std::max(w_check, k.check.text.size());
  }
  std::string out = Format("%-*s  %-*s  %12s  %s\n", int(w_case), "case", int(w_check), "check", "measured", "result");
  int checks = 0;
  for (const CaseResult& c : r.cases)
    for (const CheckResult& k : c.checks) {
      ++checks;
      out += Format("%-*s  %-*s  %12s  %s\n", int(w_case), c.name.c_str(), int(w_check), k.check.text.c_str(),
                    k.value ? Number(*k.value).c_str() : "-", k.passed ? "PASS" : ("FAIL: " + k.message).c_str());
    }
  const int failed = r.failed_checks();
  out += Format("%s: %d of %d checks passed in %zu cases (%.1f s)%s\n", r.name.c_str(), checks - failed, checks,
                r.cases.size(), r.seconds, failed ? "; FAILED" : "");
  return out;
}

std::string SuiteJUnit(const SuiteResult& r) {
  int checks = 0;
  for (const CaseResult& c : r.cases) checks += static_cast<int>(c.checks.size());
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" << kJUnitMark << "\n"
    << "<testsuites name=\"" << Xml(r.name) << "\" tests=\"" << checks << "\" failures=\"" << r.failed_checks()
    << "\" time=\"" << Format("%.3f", r.seconds) << "\">\n"
    << "  <testsuite name=\"" << Xml(r.name) << "\" tests=\"" << checks << "\" failures=\"" << r.failed_checks()
    << "\" errors=\"0\" time=\"" << Format("%.3f", r.seconds) << "\">\n";
  for (const CaseResult& c : r.cases)
    for (const CheckResult& k : c.checks) {
      o << "    <testcase classname=\"" << Xml(r.name + "." + c.name) << "\" name=\"" << Xml(k.check.text)
        << "\" time=\"" << Format("%.3f", c.seconds / std::max<size_t>(1, c.checks.size())) << "\"";
      if (k.passed) {
        o << "/>\n";
      } else {
        o << ">\n      <failure message=\"" << Xml(k.message) << "\">" << Xml(k.message) << "</failure>\n    </testcase>\n";
      }
    }
  o << "  </testsuite>\n</testsuites>\n";
  return o.str();
}

}  // namespace crowdbench::apps
