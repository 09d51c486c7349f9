#pragma once
// `crowdbench edge-cases --method NAME --out DIR`: occlusion cases generated for one method,
// and those that break it kept as scenario files of their own. Two sources of cases:
//
//   - the families of the seed papers, each a fixed grid (a base case and one variant per
//     parameter: distance, offset, speed, heading; docs/edge_cases.md lists the values):
//     the L-shaped group (seed 000 Fig. 1), a child behind an adult (seed 000 Fig. 9f), the
//     trailing member of another group (seed 000 Ch. 7), a person too close to the sensor
//     (seed 001 Sec. 4.4), a pusher hiding the wheelchair users (seed 001 Sec. 4.1, 4.4),
//     people in contact (seed 002 Sec. III-C, Fig. 3);
//   - a seeded search over three agents' positions, headings, speeds and kinds that minimises
//     the method's score (report.json methods[NAME].recall, or --measure): the cross-entropy
//     method, or uniform draws from the same space (`random`) for comparison; `budget_runs`
//     is the search's number of runs, the families come on top.
//
// Every evaluation is one `crowdbench run` (a process of its own, `jobs` at a time) of a short
// scenario (30 frames at 15 Hz, a Kinect v1 at 1.2 m looking 8 deg down, scripted straight
// paths) written to DIR/runs/<case>.yaml, its run in DIR/runs/<case>/. A case whose score is
// below `keep_below` broke the method: its scenario is copied to DIR/cases/<case>.yaml (a
// normal scenario file with its seed and frames inside: `crowdbench run` replays it, to the
// same score) with its run's top-down picture, DIR/cases/<case>.png. DIR/cases.csv and
// DIR/edge_cases.json rank every case, worst first. Same seed and budget, same cases and scores,
// whatever `jobs`.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace crowdbench::apps {

enum class EdgeSearch { kCrossEntropy, kRandom };

struct EdgeCaseOptions {
  std::string method;            ///< A registered method (apps/methods.h).
  std::filesystem::path out;     ///< New, empty, or an earlier edge-cases folder.
  std::filesystem::path binary;  ///< The crowdbench the runs use.
  int budget_runs = 40;          ///< Runs of the search (0: the families only).
  uint64_t seed = 1;             ///< Every draw of the search, and each case's scenario seed.
  int jobs = 1;
  EdgeSearch search = EdgeSearch::kCrossEntropy;
  /// Minimised: a key of report.json's methods[NAME] where lower is worse (EdgeMeasures()).
  std::string measure = "recall";
  /// Cases scoring below it broke the method and are kept in DIR/cases/.
  double keep_below = 1.0;
  /// Families to run (EdgeFamilies() names); empty: every one. {"none"}: the search alone.
  std::vector<std::string> families;
};

/// The family names, in the order they run.
std::vector<std::string> EdgeFamilies();
/// The measures --measure takes.
std::vector<std::string> EdgeMeasures();

struct EdgeCase {
  std::string name;        ///< "l_shaped_group_distance", "ce_2_07".
  std::string family;      ///< A family name, or "search".
  std::string parameters;  ///< What was set, with units.
  int generation = -1;     ///< The search's generation (-1: a family case).
  std::optional<double> score;  ///< None: no score (see note).
  std::string note;        ///< Why there is no score: nobody to score, or the run's last line.
  bool kept = false;       ///< score < keep_below: in DIR/cases/.
  int worst_frame = -1;    ///< The frame with the most missed people (-1: none missed).
  int missed_frames = 0;   ///< Frames in which the method missed someone.
  std::filesystem::path yaml;     ///< DIR/cases/<name>.yaml when kept, else DIR/runs/<name>.yaml.
  std::filesystem::path picture;  ///< DIR/cases/<name>.png when kept, else empty.
  std::filesystem::path run;      ///< DIR/runs/<name>/.
};

struct EdgeSearchSummary {
  int runs = 0;                   ///< Search runs that gave a score.
  std::optional<double> lowest;   ///< The lowest score the search found.
  std::string lowest_case;
  int lowest_at_run = 0;          ///< 1-based: the search run that first found it.
  std::optional<double> mean_lowest5;  ///< Mean of its five lowest scores.
  int below_half = 0;             ///< Its cases scoring below 0.5.
};

struct EdgeCaseResult {
  std::string method, measure;
  EdgeSearch search = EdgeSearch::kCrossEntropy;
  int budget_runs = 0;
  uint64_t seed = 0;
  double keep_below = 1.0;
  /// Every case run: by score, lowest first, then those without a score; ties in the order they ran.
  std::vector<EdgeCase> cases;
  EdgeSearchSummary summary;
  double seconds = 0;
};

/// A generated case before it runs: its scenario text, parsed by ParseScenario when made.
struct GeneratedCase {
  std::string name, family, parameters;
  int generation = -1;
  std::string yaml;
};

/// The family cases for `method` (all families: empty `families`). @throws Error for an
/// unknown family or a scenario that does not parse.
std::vector<GeneratedCase> FamilyCases(const std::string& method, uint64_t seed,
                                       const std::vector<std::string>& families = {});

/// Checks the options (method, measure, budget, jobs, families) and every case it can make
/// before running (the families and the search's first generation), prepares DIR, runs
/// everything and writes cases/, cases.csv and edge_cases.json.
/// @throws Error (one line) for bad options or a DIR that holds something else; Interrupted on
/// SIGINT / SIGTERM (the runs stopped).
EdgeCaseResult RunEdgeCases(const EdgeCaseOptions& options);

/// The ranking: rank, score, case, family, worst frame, frames with a miss, parameters; then the
/// totals and the search's lowest score.
std::string EdgeCaseTable(const EdgeCaseResult& result);

/// "ce" or "random".
std::string EdgeSearchName(EdgeSearch search);

}  // namespace crowdbench::apps
