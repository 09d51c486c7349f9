#pragma once
// Output files that never leave a half-written result behind: everything is written to a
// temporary name in the same folder and renamed into place once complete.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace crowdbench {

/// Writes `bytes` to `path` through `path.tmp-<pid>` + rename. @throws Error naming the path
/// (disk full, no permission, …); the previous content of `path`, if any, is kept on failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes);

/// Largest scenario file the bench reads: the biggest in configs/ holds 3 KB, so 16 MiB
/// leaves room for generated scenarios with thousands of agents and scripted paths, while a
/// wrong file (a video, a disk image) is refused before it is read into memory.
inline constexpr std::uintmax_t kMaxScenarioBytes = std::uintmax_t{16} << 20;

/// Reads a whole regular file of at most `max_bytes` bytes. Anything else — missing, a folder,
/// a FIFO, a device such as /dev/zero, a socket, a larger file — is refused without a blocking
/// read. @throws Error "cannot read FILE: reason".
std::string ReadFile(const std::filesystem::path& path, std::uintmax_t max_bytes = kMaxScenarioBytes);

/// Throws unless `dir` can receive a new run: absent, empty, or replaced with `force`.
void CheckOutputDir(const std::filesystem::path& dir, bool force);

/// A run's output folder, filled under a temporary name beside it and put in place by Commit():
/// an interrupted or failed run leaves the previous folder as it was (and no half-written one);
/// with `force` an existing folder is replaced whole, so no stale file of an earlier run stays.
class StagedDir {
 public:
  /// @throws Error as CheckOutputDir, or when the temporary folder cannot be created.
  StagedDir(const std::filesystem::path& dir, bool force);
  ~StagedDir();  ///< Removes the temporary folder unless committed.
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;
  /// Where to write now.
  const std::filesystem::path& path() const { return staging_; }
  /// Renames the temporary folder to the final name (replacing the old one).
  void Commit();

 private:
  std::filesystem::path final_, staging_;
  bool force_ = false, committed_ = false;
};

}  // namespace crowdbench
