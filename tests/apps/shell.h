#pragma once
// Running the real crowdbench binary through a shell, as a user does, for the CLI tests.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern char** environ;

namespace crowdbench::testing {

/// Whether the binaries run under AddressSanitizer (scripts/sanitize.sh, CI's third stage). A
/// test whose point is what a training learns runs the same commands there with fewer steps and
/// leaves that figure to the plain build (CI's first stage): the sanitizers check what the code
/// does with memory, which a short training exercises as a long one does.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

struct ShellResult {
  int exit_code = -1;  ///< -1 when the shell did not exit normally
  std::string out;     ///< stdout (and stderr, where the command sends it there)
  double seconds = 0;  ///< wall-clock time
};

/// A scratch path for a test's files: TMPDIR/crowdbench_TEST_PID/NAME (its folder made).
inline std::filesystem::path ScratchPath(const std::string& test, const std::string& name) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("crowdbench_" + test + "_" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(p.parent_path());
  return p;
}

/// A whole file as text ("" when it cannot be read).
inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline ShellResult RunShell(const std::string& command) {
  const auto start = std::chrono::steady_clock::now();
  ShellResult r;
  FILE* p = popen(command.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

/// `binary ARGS` started in the background, stdout and stderr into `log`; -1 when it cannot start.
inline pid_t SpawnLogged(const std::string& binary, const std::vector<std::string>& args,
                         const std::filesystem::path& log) {
  std::vector<std::string> argv_text = {binary};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

/// Lines in `s` (newlines counted).
inline int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace crowdbench::testing
