#pragma once
// Runs of `crowdbench` as child processes, a few at a time: the workflows (`test`, `sweep`,
// `edge-cases`) run each scenario as its own `crowdbench run`, so that one run's crash or
// memory is its own, and the runs go in parallel on every core without sharing state.
//
// A child dies with its parent (PR_SET_PDEATHSIG): a workflow killed by SIGKILL leaves no run
// going on behind it that could finish after a resumed workflow started the same run again.
// SIGINT / SIGTERM to the parent stop every child (SIGTERM, which lets `crowdbench run` remove
// its temporary folder) before Interrupted is thrown.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace crowdbench::apps {

struct ProcessTask {
  std::vector<std::string> args;  ///< After the program's name.
  std::filesystem::path log;      ///< stdout and stderr (appended: a rerun's attempt follows).
};

struct ProcessEnd {
  size_t index = 0;     ///< In the task list.
  int exit_status = 0;  ///< 0 ok; 1… the child's status; 128 + N when signal N ended it.
  double seconds = 0;
};

/// Runs `tasks` with `binary`, at most `jobs` at once, in order of the list. `started(i)` is
/// called before task i starts, `ended(end)` when it ends (from this thread, in the order they
/// end). @throws Error when a child cannot be started; Interrupted on SIGINT / SIGTERM (the
/// children stopped and waited for).
void RunProcesses(const std::filesystem::path& binary, const std::vector<ProcessTask>& tasks, int jobs,
                  const std::function<void(size_t)>& started, const std::function<void(const ProcessEnd&)>& ended);

/// The last non-empty line of a log (a run's own message when it failed; progress lines with
/// a carriage return are skipped), or a line saying that there is none.
std::string LastLogLine(const std::filesystem::path& log);

/// The running crowdbench binary (/proc/self/exe).
std::filesystem::path SelfBinary();

}  // namespace crowdbench::apps
