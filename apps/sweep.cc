#include "apps/sweep.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <yaml-cpp/yaml.h>

#include "apps/chart.h"
#include "apps/pictures.h"
#include "apps/processes.h"
#include "apps/scenario.h"
#include "common/config_schema.h"
#include "common/config_yaml.h"
#include "common/error.h"
#include "common/files.h"
#include "common/format.h"
#include "common/rng.h"
#include "common/stopwatch.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

constexpr int kMaxRuns = 10'000;
constexpr int kMaxAxisValues = 1000;
constexpr const char* kSweepFile = "sweep.json";  // the plan; marks a folder of crowdbench sweep
/// The report's sections that hold measurements (the others echo the configuration; timing
/// differs from run to run and goes to timing.csv).
const std::vector<std::string> kMeasuredSections = {"methods", "crowd", "ground_truth", "robot"};
/// Axis keys' types that take one scalar value.
const std::set<std::string> kScalarTypes = {"number", "integer", "boolean", "name", "string",
                                            "number, or ramp [[t, value], …]"};

// --- axis keys -----------------------------------------------------------------------------

struct Segment {
  std::string name;
  std::optional<size_t> index;
};

std::optional<std::vector<Segment>> ParseKeyPath(const std::string& path) {
  static const std::regex seg(R"(([A-Za-z_][A-Za-z0-9_]*)(\[([0-9]{1,6})\])?)");
  std::vector<Segment> out;
  std::stringstream in(path);
  std::string part;
  while (std::getline(in, part, '.')) {
    std::smatch m;
    if (!std::regex_match(part, m, seg)) return std::nullopt;
    out.push_back({m[1], m[3].matched ? std::optional<size_t>(std::stoul(m[3])) : std::nullopt});
  }
  if (out.empty() || path.back() == '.') return std::nullopt;
  return out;
}

std::string KeysIn(const std::vector<config::SchemaRow>& rows, const std::string& section) {
  std::string keys;
  for (const config::SchemaRow& r : rows)
    if (r.section == section) keys += (keys.empty() ? "" : ", ") + r.key;
  return keys;
}

bool IsSection(const std::vector<config::SchemaRow>& rows, const std::string& section) {
  return std::any_of(rows.begin(), rows.end(), [&](const config::SchemaRow& r) { return r.section == section; });
}

// Why `path` cannot be an axis, or "" when it can.
std::string AxisKeyProblem(const std::string& path, const std::vector<config::SchemaRow>& rows) {
  const auto segments = ParseKeyPath(path);
  if (!segments) return "\"" + path + "\" is not a key path (keys joined by '.', list elements as key[0])";
  if (path == "seed") return "the seeds are the sweep's `seeds`, not an axis";
  std::string section;  // schema form: "density[]"
  for (size_t i = 0; i < segments->size(); ++i) {
    const Segment& s = (*segments)[i];
    const std::string plain = section.empty() ? s.name : section + "." + s.name;
    const bool last = i + 1 == segments->size();
    if (last && !s.index) {
      for (const config::SchemaRow& r : rows) {
        if (r.section != section || r.key != s.name) continue;
        if (kScalarTypes.count(r.type)) return "";
        return path + " takes " + r.type + "; an axis sets a key of one value (a number, integer, boolean or name)";
      }
      return path + " is not a scenario key (keys in " + (section.empty() ? "the top level" : section) + ": " +
             KeysIn(rows, section) + ")";
    }
    if (IsSection(rows, plain + "[]")) {
      if (!s.index) return plain + " is a list: name an element, " + s.name + "[0]";
      section = plain + "[]";
    } else if (IsSection(rows, plain)) {
      if (s.index) return plain + " is a map, not a list";
      section = plain;
    } else {
      return path + " is not a scenario key (keys in " + (section.empty() ? "the top level" : section) + ": " +
             KeysIn(rows, section) + ")";
    }
    if (last) return path + " is a whole " + (s.index ? "list element" : "map") + "; an axis sets one key of it";
  }
  return "";
}

// The base document with `value` at `path`; the path's list elements must be in the base.
void SetAt(YAML::Node root, const std::string& path, const std::string& value) {
  const std::vector<Segment> segments = *ParseKeyPath(path);
  YAML::Node at = root;
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    const bool last = i + 1 == segments.size();
    if (last) {
      at[s.name] = YAML::Load(value);
      return;
    }
    YAML::Node next = at[s.name];
    if (s.index) {
      const size_t n = next.IsSequence() ? next.size() : 0;
      CB_CHECK(*s.index < n, path << ": the base scenario's " << s.name << " has " << n
                                  << (n == 1 ? " element" : " elements") << ", no " << s.name << "["
                                  << *s.index << "]");
      YAML::Node element = next[*s.index];
      at.reset(element);
    } else {
      at.reset(next);
    }
  }
}

std::vector<std::string> AxisValues(const SweepAxis& a, uint64_t draw_seed) {
  if (!a.values.empty()) return a.values;
  std::vector<std::string> v;
  const double from = *a.from, to = *a.to;
  if (a.steps > 0) {
    for (int i = 0; i < a.steps; ++i) {
      const double t = a.steps == 1 ? 0.0 : static_cast<double>(i) / (a.steps - 1);
      const double x = a.log_scale ? from * std::pow(to / from, t) : from + (to - from) * t;
      v.push_back(config::Num(i == a.steps - 1 ? to : x));
    }
    return v;
  }
  Rng rng(StreamSeed(draw_seed, "sweep axis " + a.key));
  for (int i = 0; i < a.draws; ++i) v.push_back(config::Num(rng.Uniform(from, to)));
  return v;
}

// "SOURCE:LINE:COL: message" of the scenario parser without its position in the generated text.
std::string WithoutPosition(const std::string& message, const std::string& source) {
  if (message.rfind(source, 0) != 0) return message;
  static const std::regex pos(R"(^(:[0-9]+)*: )");
  return std::regex_replace(message.substr(source.size()), pos, "", std::regex_constants::format_first_only);
}

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

bool IsNumber(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end != s.c_str() && *end == '\0';
}

// A value as the table shows it: a number to 4 digits, a name as it is.
std::string Shown(const std::string& v) { return IsNumber(v) ? Format("%.4g", std::strtod(v.c_str(), nullptr)) : v; }

// ",value" at the end of a CSV line.
void AddField(std::string* csv, const std::string& value) {
  csv->push_back(',');
  csv->append(value);
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

void SweepAxis::Serialize(config::Archive& a) {
  a.Visit({"key", "a scenario key by its path (docs/scenario.md): sensor.height_m, density[0].target_ppm2"}, &key);
  a.VisitNames({"values", "the values, as the scenario file writes them"}, &values);
  config::VisitOptional(a, {"from", "first value of a range, or the low end of the draws"}, &from,
                        config::Closed(-1e9, 1e9));
  config::VisitOptional(a, {"to", "last value of a range, or the high end of the draws"}, &to,
                        config::Closed(-1e9, 1e9));
  a.Visit({"steps", "values evenly spaced from `from` to `to`, both ends included"}, &steps,
          config::IntRange{0, kMaxAxisValues});
  a.Visit({"draws", "values drawn uniformly in [from, to] (draw_seed)"}, &draws, config::IntRange{0, kMaxAxisValues});
  a.Visit({"log_scale", "steps evenly spaced on a log scale (from and to > 0)"}, &log_scale);
  if (!a.Checking()) return;
  const int forms = !values.empty() + (steps > 0) + (draws > 0);
  a.Check(forms == 1, "", "give one of values, steps (with from and to) or draws (with from and to)");
  a.Check(values.empty() || !from, "from", "from goes with steps or draws, not with values");
  a.Check(!values.empty() || (from.has_value() && to.has_value()), "", "steps and draws need from and to");
  a.Check(!log_scale || (from && *from > 0 && to && *to > 0), "log_scale", "a log scale needs from and to > 0");
}

void SweepPlot::Serialize(config::Archive& a) {
  a.Visit({"x", "the axis along x (its key); default: the first axis"}, &x);
  a.VisitNames({"y", "report values: a path under methods.NAME (recall, groups.covered_share) gives a line per method"}, &y);
}

void Sweep::Serialize(config::Archive& a) {
  a.Visit({"name", "the sweep's name"}, &name);
  a.Visit({"scenario", "the base scenario file, from the current folder"}, &scenario);
  a.VisitIntegers({"seeds", "the seeds every cell runs with; default: the scenario's"}, &seeds,
                  config::IntRange{0, 2'000'000'000});
  a.Visit({"frames", "frames per run (as crowdbench run --frames); 0: the scenario's whole run"}, &frames,
          config::IntRange{0, 10'000'000});
  a.Visit({"draw_seed", "seed of the axes' random draws"}, &draw_seed);
  config::VisitStructs(a, {"axes", "the scenario keys swept; cells are their product"}, &axes);
  config::VisitStructs(a, {"plots", "pictures of report values against an axis, with 95 % bands over the seeds"}, &plots);
}

Shard ParseShard(const std::string& text) {
  static const std::regex form(R"(([0-9]{1,6})/([0-9]{1,6}))");
  std::smatch m;
  CB_CHECK(std::regex_match(text, m, form), "--shard: \"" << text << "\" is not K/N (e.g. 2/4)");
  Shard s{std::stoi(m[1]), std::stoi(m[2])};
  CB_CHECK(s.count >= 1 && s.index >= 1 && s.index <= s.count,
           "--shard " << text << ": K must be from 1 to N (" << s.count << " shards: 1/" << s.count << " … "
                      << s.count << "/" << s.count << ")");
  return s;
}

Sweep LoadSweep(const fs::path& path) {
  const std::string text = ReadFile(path);
  config::YamlDocument doc(text, path.string());
  Sweep s;
  doc.Read([&s](config::Archive& a) { s.Serialize(a); });
  s.source = path;
  if (s.scenario.empty()) doc.FailAt("scenario", "a sweep needs its base scenario");
  if (s.axes.empty()) doc.FailAt("axes", "a sweep needs at least one axis");
  std::string base;
  Scenario scenario;
  try {
    base = ReadFile(s.scenario);
    scenario = ParseScenario(base, s.scenario);
  } catch (const Error& e) {
    doc.FailAt("scenario", e.what());
  }
  s.methods = scenario.methods;
  if (s.seeds.empty()) s.seeds.push_back(static_cast<int>(scenario.seed));
  const std::vector<config::SchemaRow> rows = ScenarioSchema();
  double cells = 1;
  std::set<std::string> keys;
  for (size_t i = 0; i < s.axes.size(); ++i) {
    const SweepAxis& a = s.axes[i];
    const std::string at = Format("axes[%zu]", i);
    if (const std::string why = AxisKeyProblem(a.key, rows); !why.empty()) doc.FailAt(at + ".key", why);
    if (!keys.insert(a.key).second) doc.FailAt(at + ".key", a.key + " is an earlier axis too");
    s.axis_values.push_back(AxisValues(a, s.draw_seed));
    cells *= static_cast<double>(s.axis_values.back().size());
  }
  const double runs = cells * static_cast<double>(s.seeds.size());
  if (runs > kMaxRuns)
    doc.FailAt("axes", Format("%.0f cells x %zu seeds = %.0f runs, more than the %d a sweep may hold", cells,
                              s.seeds.size(), runs, kMaxRuns));
  for (const SweepPlot& p : s.plots) {
    if (!p.x.empty() && !keys.count(p.x)) doc.FailAt("plots", "x: " + p.x + " is not one of the sweep's axes");
  }
  const YAML::Node root = YAML::Load(base);
  const int width = static_cast<int>(std::to_string(static_cast<long>(cells) - 1).size());
  for (long c = 0; c < static_cast<long>(cells); ++c) {
    SweepCell cell;
    cell.id = "c" + Format("%0*ld", std::max(2, width), c);
    YAML::Node doc_c = YAML::Clone(root);
    std::string label;
    long rest = c;
    std::vector<size_t> pick(s.axes.size());
    for (size_t i = s.axes.size(); i-- > 0;) {
      pick[i] = static_cast<size_t>(rest % static_cast<long>(s.axis_values[i].size()));
      rest /= static_cast<long>(s.axis_values[i].size());
    }
    for (size_t i = 0; i < s.axes.size(); ++i) {
      cell.values.push_back(s.axis_values[i][pick[i]]);
      label += (label.empty() ? "" : ", ") + s.axes[i].key + " = " + cell.values.back();
      try {
        SetAt(doc_c, s.axes[i].key, cell.values.back());
      } catch (const Error& e) {
        doc.FailAt(Format("axes[%zu].key", i), e.what());
      } catch (const YAML::Exception& e) {
        doc.FailAt(Format("axes[%zu]", i), cell.values.back() + " is not a YAML value: " + e.msg);
      }
    }
    YAML::Emitter e;
    e << doc_c;
    cell.yaml = "# " + s.name + ", cell " + cell.id + ": " + label + " (base: " + s.scenario + ")\n" + e.c_str() + "\n";
    const std::string source = "cell";
    try {
      ParseScenario(cell.yaml, source);
    } catch (const Error& err) {
      doc.FailAt("axes", "cell " + cell.id + " (" + label + "): " + WithoutPosition(err.what(), source));
    }
    s.cells.push_back(std::move(cell));
  }
  for (size_t c = 0; c < s.cells.size(); ++c)
    for (int seed : s.seeds)
      s.runs.push_back({c, static_cast<uint64_t>(seed), s.cells[c].id + "_seed" + std::to_string(seed)});

  ordered_json plan;
  plan["sweep"] = s.name;
  plan["scenario"] = s.scenario;
  plan["scenario_text"] = base;
  plan["frames"] = s.frames;
  plan["seeds"] = s.seeds;
  ordered_json axes = ordered_json::array();
  for (size_t i = 0; i < s.axes.size(); ++i) axes.push_back({{"key", s.axes[i].key}, {"values", s.axis_values[i]}});
  plan["axes"] = axes;
  plan["runs"] = s.runs.size();
  s.plan_json = plan.dump(2);
  return s;
}

// --- running -----------------------------------------------------------------------------------

namespace {

bool Finished(const fs::path& out, const SweepRun& r) {
  std::error_code ec;
  return fs::is_regular_file(out / "runs" / r.id / "report.json", ec);
}

// DIR made or taken: new, empty, or holding this sweep's plan (sweep.json); the cells written.
void PrepareOut(const Sweep& sweep, const fs::path& out) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(out, ec))) {
    CB_CHECK(fs::is_directory(fs::symlink_status(out, ec)), out.string() << " exists and is not a folder");
    if (fs::is_regular_file(out / kSweepFile, ec)) {
      const nlohmann::json held = nlohmann::json::parse(ReadFile(out / kSweepFile), nullptr, false);
      CB_CHECK(!held.is_discarded() && held.contains("plan") && held["plan"] == nlohmann::json::parse(sweep.plan_json),
               out.string() << " holds another sweep (its sweep.json differs: another file, axes, seeds, frames or "
                               "base scenario): use another --out");
    } else {
      CB_CHECK(fs::is_empty(out, ec), out.string() << " exists and is not a folder of crowdbench sweep (no "
                                                   << kSweepFile << "): it is not used");
    }
  }
  for (const char* sub : {"", "runs", "logs", "cells"}) {
    fs::create_directories(out / sub, ec);
    CB_CHECK(!ec, "cannot create " << (out / sub).string() << ": " << ec.message());
  }
  if (!fs::exists(out / kSweepFile, ec)) {
    ordered_json j;
    j["written_by"] = "crowdbench sweep";
    j["source"] = sweep.source.string();
    j["plan"] = ordered_json::parse(sweep.plan_json);
    WriteFileAtomic(out / kSweepFile, j.dump(2) + "\n");
  }
  for (const SweepCell& c : sweep.cells) {
    const fs::path file = out / "cells" / (c.id + ".yaml");
    if (!fs::exists(file, ec)) WriteFileAtomic(file, c.yaml);
  }
}

// An exclusive lock on DIR/NAME for the life of the sweep: one process per shard.
class FolderLock {
 public:
  FolderLock(const fs::path& file, const std::string& what) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    CB_CHECK(fd_ >= 0, "cannot open " << file.string() << ": " << std::strerror(errno));
    CB_CHECK(::flock(fd_, LOCK_EX | LOCK_NB) == 0, "another crowdbench sweep is running " << what << " in "
                                                                                       << file.parent_path().string());
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

void AppendLine(const fs::path& file, const std::string& line) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  CB_CHECK(fd >= 0, "cannot write " << file.string() << ": " << std::strerror(errno));
  const ssize_t n = ::write(fd, line.data(), line.size());
  ::close(fd);
  CB_CHECK(n == static_cast<ssize_t>(line.size()), "cannot write " << file.string());
}

}  // namespace

SweepOutcome RunSweep(const Sweep& sweep, const SweepOptions& o) {
  Stopwatch sw;
  PrepareOut(sweep, o.out);
  const std::string shard_text = Format("%d/%d", o.shard.index, o.shard.count);
  FolderLock lock(o.out / Format(".lock-shard-%d-of-%d", o.shard.index, o.shard.count),
                  o.sharded ? "shard " + shard_text : std::string("this sweep"));
  SweepOutcome r;
  r.runs_total = static_cast<int>(sweep.runs.size());
  std::vector<const SweepRun*> todo;
  for (size_t i = 0; i < sweep.runs.size(); ++i) {
    if (static_cast<int>(i % o.shard.count) != o.shard.index - 1) continue;
    ++r.runs_selected;
    if (Finished(o.out, sweep.runs[i]))
      ++r.runs_done_before;
    else
      todo.push_back(&sweep.runs[i]);
  }
  CB_CHECK(r.runs_done_before == 0 || o.resume || o.sharded,
           o.out.string() << " holds this sweep with " << r.runs_done_before << " of " << r.runs_selected
                          << " runs finished: --resume goes on from there (finished runs are kept), or use another --out");
  std::vector<ProcessTask> tasks;
  for (const SweepRun* run : todo) {
    ProcessTask t;
    t.args = {"run", (o.out / "cells" / (sweep.cells[run->cell].id + ".yaml")).string(), "--seed",
              std::to_string(run->seed), "--out", (o.out / "runs" / run->id).string()};
    if (sweep.frames > 0) t.args.insert(t.args.end(), {"--frames", std::to_string(sweep.frames)});
    t.log = o.out / "logs" / (run->id + ".log");
    tasks.push_back(std::move(t));
  }
  if (r.runs_done_before > 0)
    std::fprintf(stderr, "sweep: %d of %d runs%s already finished: kept\n", r.runs_done_before, r.runs_selected,
                 o.sharded ? (" of shard " + shard_text).c_str() : "");
  int ended_count = 0;
  const auto started = [&](size_t i) {
    AppendLine(tasks[i].log, "== crowdbench sweep: run " + todo[i]->id + " started " + UtcNow() + " (pid " +
                                 std::to_string(::getpid()) + ", shard " + shard_text + ")\n");
  };
  const auto ended = [&](const ProcessEnd& end) {
    const SweepRun& run = *todo[end.index];
    ++ended_count;
    const bool ok = end.exit_status == 0 && Finished(o.out, run);
    if (ok) {
      ++r.runs_ran;
    } else {
      ++r.runs_failed;
      if (r.first_failure.empty()) r.first_failure = run.id + ": " + LastLogLine(tasks[end.index].log);
    }
    std::fprintf(stderr, "sweep: %s %s in %.1f s (%d of %zu)\n", run.id.c_str(), ok ? "done" : "FAILED", end.seconds,
                 ended_count, todo.size());
  };
  RunProcesses(o.binary, tasks, o.jobs, started, ended);
  r.seconds = sw.ElapsedMs() / 1000.0;
  return r;
}

// --- merging -----------------------------------------------------------------------------------

namespace {

using Row = std::map<std::string, double>;

void Flatten(const nlohmann::json& j, const std::string& path, Row* row, std::vector<std::string>* order,
             std::set<std::string>* seen) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) Flatten(v, path + "." + k, row, order, seen);
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      const nlohmann::json& e = j[i];
      const std::string name = e.is_object() && e.contains("name") && e["name"].is_string() ? e["name"].get<std::string>()
                                                                                          : std::to_string(i);
      Flatten(e, path + "." + name, row, order, seen);
    }
  } else if (j.is_number() || j.is_boolean()) {
    const std::string key = path.substr(1);
    (*row)[key] = j.is_boolean() ? (j.get<bool>() ? 1.0 : 0.0) : j.get<double>();
    if (seen->insert(key).second) order->push_back(key);
  }
}

/// Two-sided 95 % quantile of Student's t with `df` degrees of freedom.
double T95(int df) {
  static const double t[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                             2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                             2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  return df >= 1 && df <= 30 ? t[df - 1] : 1.960;
}

struct Summary {
  int n = 0;
  double mean = 0, sd = 0, half = 0;  ///< half: the 95 % interval's half width (0 when n < 2).
};

Summary Summarise(const std::vector<double>& v) {
  Summary s;
  s.n = static_cast<int>(v.size());
  if (s.n == 0) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  if (s.n < 2) return s;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(ss / (s.n - 1));
  s.half = T95(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
  return s;
}

struct Loaded {
  std::vector<std::string> status;  // per run
  std::vector<Row> rows, timing;
  std::vector<std::string> columns, timing_columns;
};

Loaded LoadRuns(const Sweep& sweep, const fs::path& out) {
  Loaded l;
  std::set<std::string> seen, seen_t;
  for (const SweepRun& run : sweep.runs) {
    Row row, t;
    std::string status = "not run";
    std::error_code ec;
    if (Finished(out, run)) {
      const nlohmann::json j = nlohmann::json::parse(ReadFile(out / "runs" / run.id / "report.json", 256u << 20), nullptr, false);
      if (j.is_discarded() || !j.is_object()) {
        status = "unreadable report";
      } else {
        status = "ok";
        for (const std::string& section : kMeasuredSections)
          if (j.contains(section)) Flatten(j[section], "." + section, &row, &l.columns, &seen);
        if (j.contains("timing")) Flatten(j["timing"], ".timing", &t, &l.timing_columns, &seen_t);
      }
    } else if (fs::exists(out / "logs" / (run.id + ".log"), ec)) {
      status = "failed: " + LastLogLine(out / "logs" / (run.id + ".log"));
    }
    l.status.push_back(status);
    l.rows.push_back(std::move(row));
    l.timing.push_back(std::move(t));
  }
  return l;
}

std::string RunsCsv(const Sweep& sweep, const std::vector<std::string>& columns, const std::vector<Row>& rows,
                    const std::vector<std::string>& status) {
  std::string csv = "cell";
  for (const SweepAxis& a : sweep.axes) AddField(&csv, Csv(a.key));
  csv += ",seed,status";
  for (const std::string& c : columns) AddField(&csv, Csv(c));
  csv += "\n";
  for (size_t i = 0; i < sweep.runs.size(); ++i) {
    const SweepRun& run = sweep.runs[i];
    csv += sweep.cells[run.cell].id;
    for (const std::string& v : sweep.cells[run.cell].values) AddField(&csv, Csv(v));
    AddField(&csv, std::to_string(run.seed));
    AddField(&csv, Csv(status[i]));
    for (const std::string& c : columns) {
      const auto it = rows[i].find(c);
      AddField(&csv, it == rows[i].end() ? std::string() : config::Num(it->second));
    }
    csv += "\n";
  }
  return csv;
}

// Per cell and metric, over the seeds that finished.
std::string CellsCsv(const Sweep& sweep, const Loaded& l) {
  std::string csv = "cell";
  for (const SweepAxis& a : sweep.axes) AddField(&csv, Csv(a.key));
  csv += ",metric,n,mean,sd,ci95_low,ci95_high\n";
  for (size_t c = 0; c < sweep.cells.size(); ++c) {
    for (const std::string& m : l.columns) {
      std::vector<double> v;
      for (size_t i = 0; i < sweep.runs.size(); ++i) {
        if (sweep.runs[i].cell != c) continue;
        const auto it = l.rows[i].find(m);
        if (it != l.rows[i].end()) v.push_back(it->second);
      }
      if (v.empty()) continue;
      const Summary s = Summarise(v);
      csv += sweep.cells[c].id;
      for (const std::string& value : sweep.cells[c].values) AddField(&csv, Csv(value));
      for (const std::string& f : {Csv(m), std::to_string(s.n), config::Num(s.mean)}) AddField(&csv, f);
      for (const double f : {s.sd, s.mean - s.half, s.mean + s.half}) AddField(&csv, s.n > 1 ? config::Num(f) : "");
      csv += "\n";
    }
  }
  return csv;
}

std::vector<double> ValuesOf(const Sweep& sweep, const Loaded& l, size_t cell, const std::string& metric) {
  std::vector<double> v;
  for (size_t i = 0; i < sweep.runs.size(); ++i) {
    if (sweep.runs[i].cell != cell) continue;
    const auto it = l.rows[i].find(metric);
    if (it != l.rows[i].end()) v.push_back(it->second);
  }
  return v;
}

struct Series {
  std::string label;
  std::vector<std::tuple<double, double, double>> points;  // x, mean, half width
};

// One picture: `y` against axis `x`, a line per method (for a per-method path) and per value of
// the other axes, with its 95 % band.
bool Plot(const Sweep& sweep, const Loaded& l, size_t x_axis, const std::string& y, const fs::path& file) {
  const bool per_method = std::find(kMeasuredSections.begin(), kMeasuredSections.end(), y.substr(0, y.find('.'))) ==
                          kMeasuredSections.end();
  std::vector<std::string> metrics, names;
  if (per_method) {
    for (const std::string& m : sweep.methods) metrics.push_back("methods." + m + "." + y), names.push_back(m);
  } else {
    metrics.push_back(y), names.push_back("");
  }
  std::map<std::string, Series> series;
  std::vector<std::string> order;
  double lo = 0, hi = 1, xlo = 1e300, xhi = -1e300;
  for (size_t k = 0; k < metrics.size(); ++k) {
    for (size_t c = 0; c < sweep.cells.size(); ++c) {
      const SweepCell& cell = sweep.cells[c];
      char* end = nullptr;
      const double x = std::strtod(cell.values[x_axis].c_str(), &end);
      if (end == cell.values[x_axis].c_str() || *end != '\0') return false;  // not a numeric axis
      const std::vector<double> v = ValuesOf(sweep, l, c, metrics[k]);
      if (v.empty()) continue;
      std::string label = names[k];
      for (size_t a = 0; a < sweep.axes.size(); ++a)
        if (a != x_axis) label += (label.empty() ? "" : ", ") + sweep.axes[a].key + " " + cell.values[a];
      if (!series.count(label)) order.push_back(label), series[label].label = label;
      const Summary s = Summarise(v);
      series[label].points.emplace_back(x, s.mean, s.half);
      lo = std::min(lo, s.mean - s.half), hi = std::max(hi, s.mean + s.half);
      xlo = std::min(xlo, x), xhi = std::max(xhi, x);
    }
  }
  if (series.empty() || !(xhi > xlo)) return false;
  if (hi > 1 || lo < 0) {
    const double pad = 0.05 * (hi - lo);
    lo -= pad, hi += pad;
  }
  const auto nice = [](double span) {
    const double p = std::pow(10.0, std::floor(std::log10(span / 5)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (span / (m * p) <= 6) return m * p;
    return 10 * p;
  };
  const double ystep = nice(hi - lo), xstep = nice(xhi - xlo);
  lo = std::floor(lo / ystep) * ystep, hi = std::ceil(hi / ystep) * ystep;
  const double x0 = std::floor(xlo / xstep) * xstep, x1 = std::ceil(xhi / xstep) * xstep;
  const int legend_h = 22 * static_cast<int>(std::min<size_t>(order.size(), 12));
  cv::Mat img(470 + legend_h, 760, CV_8UC3, cv::Scalar(255, 255, 255));
  const Chart chart{&img, {80, 60, 640, 340}, x0, x1, lo, hi};
  chart.Axes("", sweep.axes[x_axis].key, "", xstep, ystep);
  cv::putText(img, sweep.name + ": " + y, {80, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  cv::putText(img, "mean over the seeds; band: its 95 % interval (Student's t)", {80, 48}, cv::FONT_HERSHEY_SIMPLEX,
              0.42, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  static const cv::Scalar palette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                       {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};
  const size_t shown = std::min<size_t>(order.size(), 12);
  for (size_t k = 0; k < shown; ++k) std::sort(series[order[k]].points.begin(), series[order[k]].points.end());
  for (size_t k = 0; k < shown; ++k) {  // the bands first, see-through, so that no band hides a line
    const Series& s = series[order[k]];
    std::vector<cv::Point> band;
    for (const auto& [x, m, h] : s.points) band.push_back(chart.P(x, m + h));
    for (auto it = s.points.rbegin(); it != s.points.rend(); ++it)
      band.push_back(chart.P(std::get<0>(*it), std::get<1>(*it) - std::get<2>(*it)));
    cv::Mat layer = img.clone();
    cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{band}, palette[k % 8], cv::LINE_AA);
    cv::addWeighted(layer, 0.22, img, 0.78, 0, img);
  }
  for (size_t k = 0; k < shown; ++k) {
    const Series& s = series[order[k]];
    std::vector<std::pair<double, double>> line;
    for (const auto& [x, m, h] : s.points) line.emplace_back(x, m);
    chart.Polyline(line, palette[k % 8]);
    for (const auto& [x, m, h] : s.points) chart.Dot(x, m, palette[k % 8], true);
    Chart::LegendEntry(&img, {90, 455 + 22 * static_cast<int>(k)}, palette[k % 8], s.label.empty() ? y : s.label);
  }
  cv::rectangle(img, {80, 60, 640, 340}, cv::Scalar(40, 40, 40), 1);
  WritePng(file, img);
  return true;
}

std::string Table(const Sweep& sweep, const Loaded& l) {
  std::vector<std::string> head;
  for (const SweepAxis& a : sweep.axes) head.push_back(a.key);
  head.push_back("runs");
  for (const std::string& m : sweep.methods) head.push_back(m + " recall");
  std::vector<std::vector<std::string>> cells;
  for (size_t c = 0; c < sweep.cells.size(); ++c) {
    std::vector<std::string> row;
    for (const std::string& v : sweep.cells[c].values) row.push_back(Shown(v));
    int ok = 0, all = 0;
    for (size_t i = 0; i < sweep.runs.size(); ++i)
      if (sweep.runs[i].cell == c) ++all, ok += l.status[i] == "ok";
    row.push_back(Format("%d/%d", ok, all));
    for (const std::string& m : sweep.methods) {
      const std::vector<double> v = ValuesOf(sweep, l, c, "methods." + m + ".recall");
      const Summary s = Summarise(v);
      row.push_back(v.empty() ? "none" : s.n > 1 ? Format("%.3f +- %.3f", s.mean, s.half) : Format("%.3f", s.mean));
    }
    cells.push_back(row);
  }
  std::vector<size_t> w(head.size());
  for (size_t k = 0; k < head.size(); ++k) {
    w[k] = head[k].size();
    for (const auto& r : cells) w[k] = std::max(w[k], r[k].size());
  }
  std::string t;
  const auto line = [&](const std::vector<std::string>& r) {
    for (size_t k = 0; k < r.size(); ++k) t += Format("%-*s  ", static_cast<int>(w[k]), r[k].c_str());
    t.resize(t.find_last_not_of(' ') + 1);
    t += "\n";
  };
  line(head);
  for (const auto& r : cells) line(r);
  return t + "(recall: mean over the seeds +- the 95 % interval's half width, Student's t)\n";
}

}  // namespace

SweepResults MergeSweep(const Sweep& sweep, const fs::path& out) {
  PrepareOut(sweep, out);
  const Loaded l = LoadRuns(sweep, out);
  SweepResults r;
  for (size_t i = 0; i < sweep.runs.size(); ++i) {
    if (l.status[i] == "ok") {
      ++r.rows;
      continue;
    }
    ++(l.status[i] == "not run" ? r.missing : r.failed);
    if (r.first_missing.empty()) r.first_missing = sweep.runs[i].id + " (" + l.status[i] + ")";
  }
  WriteFileAtomic(out / "sweep.csv", RunsCsv(sweep, l.columns, l.rows, l.status));
  WriteFileAtomic(out / "cells.csv", CellsCsv(sweep, l));
  WriteFileAtomic(out / "timing.csv", RunsCsv(sweep, l.timing_columns, l.timing, l.status));
  r.files = {"sweep.csv", "cells.csv", "timing.csv"};
  std::vector<SweepPlot> plots = sweep.plots;
  if (plots.empty()) {
    SweepPlot p;
    p.y = {"recall"};
    if (std::find(l.columns.begin(), l.columns.end(), "methods.crowd_flow.groups.covered_share") != l.columns.end())
      p.y.push_back("groups.covered_share");
    plots.push_back(p);
  }
  std::error_code ec;
  fs::create_directories(out / "plots", ec);
  for (const SweepPlot& p : plots) {
    size_t x = 0;
    for (size_t a = 0; a < sweep.axes.size(); ++a)
      if (sweep.axes[a].key == p.x) x = a;
    for (const std::string& y : p.y) {
      std::string stem = y + "_vs_" + sweep.axes[x].key;
      stem.erase(std::remove_if(stem.begin(), stem.end(), [](char c) { return c == '[' || c == ']'; }), stem.end());
      const std::string name = "plots/" + PortableFileName(stem) + ".png";
      if (Plot(sweep, l, x, y, out / name))
        r.files.push_back(name);
      else
        r.notes.push_back("no plot of " + y + " against " + sweep.axes[x].key + ": " +
                          (std::any_of(sweep.cells.begin(), sweep.cells.end(),
                                       [&](const SweepCell& c) { return !IsNumber(c.values[x]); })
                               ? "the axis is not numeric"
                               : "no run reports it (sweep.csv's columns are the report's paths)"));
    }
  }
  r.table = Table(sweep, l);
  return r;
}

// --- Slurm -------------------------------------------------------------------------------------

namespace {

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs a program, returning its stdout; @throws Error with its output when it fails.
std::string Capture(const std::vector<std::string>& args) {
  int pipe_fd[2];
  CB_CHECK(::pipe(pipe_fd) == 0, "cannot make a pipe");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fd[1], STDOUT_FILENO);
    ::dup2(pipe_fd[1], STDERR_FILENO);
    ::close(pipe_fd[0]);
    std::vector<std::string> words = args;
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(pipe_fd[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fd[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(n));
  ::close(pipe_fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  CB_CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0,
           args[0] << " failed" << (WIFEXITED(status) && WEXITSTATUS(status) == 127 ? " (is Slurm installed?)" : "")
                   << ": " << OneLine(text));
  return text;
}

}  // namespace

std::string WriteSlurm(const Sweep& sweep, const SweepOptions& o, const SlurmOptions& slurm) {
  CB_CHECK(slurm.shards >= 1 && slurm.shards <= static_cast<int>(sweep.runs.size()),
           "--slurm " << slurm.shards << ": from 1 to the sweep's " << sweep.runs.size() << " runs");
  PrepareOut(sweep, o.out);
  const fs::path dir = fs::absolute(o.out / "slurm");
  std::error_code ec;
  fs::create_directories(dir, ec);
  CB_CHECK(!ec, "cannot create " << dir.string() << ": " << ec.message());
  const std::string cwd = fs::current_path().string();
  const std::string command = Quote(o.binary.string()) + " sweep " + Quote(fs::absolute(sweep.source).string()) +
                              " --out " + Quote(fs::absolute(o.out).string());
  const std::string name = PortableFileName("cb_" + sweep.name);
  std::string array = "#!/bin/bash\n# crowdbench sweep " + sweep.name + ": one task per shard.\n";
  array += "#SBATCH --job-name=" + name + "\n";
  array += Format("#SBATCH --array=1-%d\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=%d\n", slurm.shards, slurm.cpus_per_task);
  array += "#SBATCH --output=" + (dir / "shard_%a.out").string() + "\n";
  array += "cd " + Quote(cwd) + " || exit 1\n";
  array += "exec " + command + Format(" --shard \"${SLURM_ARRAY_TASK_ID}/%d\" --jobs \"${SLURM_CPUS_PER_TASK:-1}\"\n", slurm.shards);
  std::string merge = "#!/bin/bash\n# crowdbench sweep " + sweep.name + ": the results, after every shard.\n";
  merge += "#SBATCH --job-name=" + name + "_merge\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  merge += "#SBATCH --output=" + (dir / "merge.out").string() + "\n";
  merge += "cd " + Quote(cwd) + " || exit 1\n";
  merge += "exec " + command + " --merge\n";
  WriteFileAtomic(dir / "array.sbatch", array);
  WriteFileAtomic(dir / "merge.sbatch", merge);
  std::string said = "slurm: " + (dir / "array.sbatch").string() + " (" + std::to_string(slurm.shards) +
                     " shards) and " + (dir / "merge.sbatch").string() + "\n";
  if (!slurm.submit) {
    return said + "submit with:\n  id=$(sbatch --parsable " + Quote((dir / "array.sbatch").string()) +
           ")\n  sbatch --dependency=afterok:$id " + Quote((dir / "merge.sbatch").string()) + "\n";
  }
  std::string id = Capture({"sbatch", "--parsable", (dir / "array.sbatch").string()});
  id = id.substr(0, id.find_first_of(";\n"));
  said += "slurm: submitted the array as job " + id + "\n";
  std::vector<std::string> args = {"sbatch", "--parsable", "--dependency=afterok:" + id};
  if (slurm.wait) args.push_back("--wait");
  args.push_back((dir / "merge.sbatch").string());
  std::string merge_id = Capture(args);
  merge_id = merge_id.substr(0, merge_id.find_first_of(";\n"));
  said += "slurm: " + std::string(slurm.wait ? "ran" : "submitted") + " the merge as job " + merge_id + " (after " + id +
          ")\n";
  return said;
}

}  // namespace crowdbench::apps
