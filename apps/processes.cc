#include "apps/processes.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <thread>

#include "common/error.h"
#include "common/files.h"
#include "common/interrupt.h"
#include "common/stopwatch.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;

namespace {

// fork + exec with the child tied to this process's life. Only async-signal-safe calls run
// between fork and exec.
pid_t Start(const fs::path& binary, const ProcessTask& task) {
  std::vector<std::string> words = {binary.string()};
  words.insert(words.end(), task.args.begin(), task.args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const int log = ::open(task.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  CB_CHECK(log >= 0, "cannot write " << task.log.string() << ": " << std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const int err = errno;
  ::close(log);
  CB_CHECK(pid > 0, "cannot start " << binary.string() << ": " << std::strerror(err));
  return pid;
}

int ExitStatus(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace

void RunProcesses(const fs::path& binary, const std::vector<ProcessTask>& tasks, int jobs,
                  const std::function<void(size_t)>& started, const std::function<void(const ProcessEnd&)>& ended) {
  struct Running {
    size_t index;
    Stopwatch sw;
  };
  std::map<pid_t, Running> running;
  const auto stop_all = [&running] {
    for (const auto& [pid, run] : running) ::kill(pid, SIGTERM);
    for (const auto& [pid, run] : running) ::waitpid(pid, nullptr, 0);
    running.clear();
  };
  size_t next = 0;
  jobs = std::max(1, jobs);
  try {
    while (next < tasks.size() || !running.empty()) {
      while (next < tasks.size() && static_cast<int>(running.size()) < jobs) {
        if (InterruptSignal() != 0) break;
        if (started) started(next);
        running.emplace(Start(binary, tasks[next]), Running{next, Stopwatch()});
        ++next;
      }
      if (const int signal = InterruptSignal(); signal != 0) {
        stop_all();
        throw Interrupted(signal);
      }
      int status = 0;
      const pid_t done = ::waitpid(-1, &status, WNOHANG);
      if (done <= 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      const auto it = running.find(done);
      if (it == running.end()) continue;
      ProcessEnd end;
      end.index = it->second.index;
      end.exit_status = ExitStatus(status);
      end.seconds = it->second.sw.Lap() / 1000.0;
      running.erase(it);
      if (ended) ended(end);
    }
  } catch (const Error&) {
    stop_all();
    throw;
  }
}

std::string LastLogLine(const fs::path& log) {
  // The end of the log only: a long run's log (a rerun appends to it) is not read whole.
  constexpr std::streamoff kTailBytes = 64 << 10;
  std::ifstream in(log, std::ios::binary);
  if (!in) return "the run left no log";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(std::max<std::streamoff>(0, size - kTailBytes));
  std::string last, line;
  while (std::getline(in, line))
    if (!line.empty() && line.find('\r') == std::string::npos) last = line;
  return last.empty() ? "the run failed without a message" : last;
}

fs::path SelfBinary() { return fs::read_symlink("/proc/self/exe"); }

}  // namespace crowdbench::apps
