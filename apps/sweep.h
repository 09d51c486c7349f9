#pragma once
// `crowdbench sweep SWEEP.yaml --out DIR`: a base scenario run over a grid of values of its keys
// (the axes, each a scenario key by its path) and several seeds per cell; every run a
// `crowdbench run` of its own (`jobs` at a time). DIR keeps each run's folder and log, and the
// results: sweep.csv (one row per cell and seed, every method's every metric), cells.csv (per
// cell and metric: mean, standard deviation and the 95 % confidence interval over the seeds),
// timing.csv (wall times, kept apart: they differ from run to run) and plots with confidence
// bands. docs/sweeps.md.
//
//   name: station_density
//   scenario: configs/station_rush_hour.yaml   # from the current folder, as crowdbench run
//   seeds: [1, 2, 3, 4, 5]
//   frames: 45                                 # default: the scenario's whole run
//   axes:
//     - key: density[0].target_ppm2            # list elements by index
//       from: 0.25
//       to: 2.5
//       steps: 8                               # or values: [...], or draws: N in [from, to]
//   plots:
//     - {x: density[0].target_ppm2, y: [recall, groups.covered_share]}
//
// Cells are the axes' product, in order (the last axis fastest); runs are cells × seeds. A run
// is finished when its folder holds report.json (`crowdbench run` renames its folder into place
// when it ends), so a sweep that was stopped, even by SIGKILL, goes on with --resume from the
// runs not finished, and never runs a finished one again. --shard K/N takes every N-th run from
// the K-th (shards may run at once into the same DIR); --merge writes the results from the
// runs' reports; --slurm N writes a Slurm job array over N shards and the merge after it.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/config.h"

namespace crowdbench::apps {

struct SweepAxis {
  std::string key;                  ///< A scenario key by its path: `density[0].target_ppm2`.
  std::vector<std::string> values;  ///< Values as the scenario file would write them.
  std::optional<double> from, to;
  int steps = 0;  ///< Evenly spaced from `from` to `to`, both included.
  int draws = 0;  ///< Uniform draws in [from, to] (the sweep's draw_seed and the key).
  bool log_scale = false;  ///< steps evenly spaced on a log scale.
  void Serialize(config::Archive& a);
};

struct SweepPlot {
  std::string x;               ///< An axis key; default the first axis.
  std::vector<std::string> y;  ///< Report paths; one without a top-level section is per method.
  void Serialize(config::Archive& a);
};

struct SweepCell {
  std::string id;                   ///< "c03".
  std::vector<std::string> values;  ///< One per axis.
  std::string yaml;                 ///< The base scenario with the cell's values.
};

struct SweepRun {
  size_t cell = 0;
  uint64_t seed = 0;
  std::string id;  ///< "c03_seed5": its folder DIR/runs/<id>, its log DIR/logs/<id>.log.
};

struct Sweep {
  std::string name = "sweep";
  std::string scenario;
  std::vector<int> seeds;  ///< Default: the scenario's seed.
  int frames = 0;          ///< 0: the scenario's whole run.
  uint64_t draw_seed = 1;
  std::vector<SweepAxis> axes;
  std::vector<SweepPlot> plots;
  void Serialize(config::Archive& a);

  // Made by LoadSweep.
  std::filesystem::path source;
  std::vector<std::string> methods;  ///< The base scenario's.
  std::vector<std::vector<std::string>> axis_values;
  std::vector<SweepCell> cells;
  std::vector<SweepRun> runs;  ///< Cells × seeds, cell-major.
  std::string plan_json;       ///< What identifies the sweep: base text, axes, cells, seeds, frames.
};

/// Reads a sweep and checks every cell before anything runs: each axis key against the
/// scenario's schema (an unknown key is named with the keys allowed there), each cell's scenario
/// through the scenario parser (its message, with the cell named), the cost (at most kMaxRuns).
/// @throws Error, one line.
Sweep LoadSweep(const std::filesystem::path& path);

/// `K/N` with 1 <= K <= N. @throws Error otherwise.
struct Shard {
  int index = 1, count = 1;
};
Shard ParseShard(const std::string& text);

struct SweepOptions {
  std::filesystem::path out;
  std::filesystem::path binary;  ///< The crowdbench the runs use.
  int jobs = 1;
  Shard shard;
  bool sharded = false;
  bool resume = false;
};

struct SweepOutcome {
  int runs_total = 0;     ///< In the sweep.
  int runs_selected = 0;  ///< In this shard.
  int runs_done_before = 0;  ///< Finished when this call began (not run again).
  int runs_ran = 0;
  int runs_failed = 0;
  std::string first_failure;  ///< "c03_seed5: the run's last line".
  double seconds = 0;
};

/// Runs the sweep's runs of this shard that are not finished. DIR must be new, empty, or hold
/// this same sweep (its sweep.json): with finished runs, only with `resume` or a shard.
/// @throws Error (DIR holds something else, or another sweep), Interrupted.
SweepOutcome RunSweep(const Sweep& sweep, const SweepOptions& options);

struct SweepResults {
  int rows = 0, missing = 0, failed = 0;
  std::string first_missing;
  std::vector<std::string> files;  ///< Written, relative to DIR.
  std::vector<std::string> notes;  ///< What was asked and not made (a plot of a value no run has).
  std::string table;               ///< Per cell: each method's recall, mean and 95 % interval.
};

/// Writes sweep.csv, cells.csv, timing.csv and the plots from the runs' reports in DIR (a run
/// not finished gives a row with its status and no values).
SweepResults MergeSweep(const Sweep& sweep, const std::filesystem::path& out);

struct SlurmOptions {
  int shards = 1;
  int cpus_per_task = 1;
  bool submit = false;
  bool wait = false;  ///< sbatch --wait on the merge: return when it has run.
};

/// Writes DIR/slurm/array.sbatch (one task per shard) and DIR/slurm/merge.sbatch (after every
/// task ended well); with `submit`, submits both (the merge depending on the array).
/// @returns what was written and submitted, for the terminal.
std::string WriteSlurm(const Sweep& sweep, const SweepOptions& options, const SlurmOptions& slurm);

}  // namespace crowdbench::apps
