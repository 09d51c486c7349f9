#pragma once
// Output files that never leave a half-written result behind: everything is written to a
// temporary name in the same folder and renamed into place once complete.

#include <filesystem>
#include <string>
#include <string_view>

namespace crowdbench {

/// Writes `bytes` to `path` through `path.tmp-<pid>` + rename. @throws Error naming the path
/// (disk full, no permission, …); the previous content of `path`, if any, is kept on failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes);

/// Reads a whole file. @throws Error "cannot read FILE: reason".
std::string ReadFile(const std::filesystem::path& path);

/// Throws the error PrepareOutputDir would throw for an existing folder, without creating
/// anything (to fail before any work starts).
void CheckOutputDir(const std::filesystem::path& dir, bool force);

/// Makes `dir` ready for a new run. An existing non-empty folder is an error unless `force`, in
/// which case only the files the bench writes are replaced (one by one, atomically).
void PrepareOutputDir(const std::filesystem::path& dir, bool force);

}  // namespace crowdbench
