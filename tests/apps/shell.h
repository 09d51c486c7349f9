#pragma once
// Running the real crowdbench binary through a shell, as a user does, for the CLI tests.

#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <string>

namespace crowdbench::testing {

struct ShellResult {
  int exit_code = -1;  ///< -1 when the shell did not exit normally
  std::string out;     ///< stdout (and stderr, where the command sends it there)
  double seconds = 0;  ///< wall-clock time
};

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

/// Lines in `s` (newlines counted).
inline int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace crowdbench::testing
