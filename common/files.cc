#include "common/files.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace crowdbench {
namespace fs = std::filesystem;

void WriteFileAtomic(const fs::path& path, std::string_view bytes) {
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  CB_CHECK(f != nullptr, "cannot write " << path.string() << ": " << std::strerror(errno));
  const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
  const int write_errno = errno;
  const bool flushed = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const int flush_errno = errno;
  std::fclose(f);
  if (written != bytes.size() || !flushed) {
    std::remove(tmp.c_str());
    CB_FAIL("cannot write " << path.string() << ": "
                            << std::strerror(written != bytes.size() ? write_errno : flush_errno));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    CB_FAIL("cannot write " << path.string() << ": " << ec.message());
  }
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  CB_CHECK(in.good(), "cannot read " << path.string() << ": "
                                     << (fs::exists(path) ? std::strerror(errno) : "no such file"));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void CheckOutputDir(const fs::path& dir, bool force) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  CB_CHECK(fs::is_directory(dir, ec), "output " << dir.string() << " exists and is not a folder");
  const bool empty = fs::is_empty(dir, ec);
  CB_CHECK(empty || force, "output folder " << dir.string()
                                            << " already exists; pass --force to replace its "
                                               "results or choose another --out");
}

void PrepareOutputDir(const fs::path& dir, bool force) {
  CheckOutputDir(dir, force);
  std::error_code ec;
  if (fs::exists(dir, ec)) return;
  fs::create_directories(dir, ec);
  CB_CHECK(!ec, "cannot create output folder " << dir.string() << ": " << ec.message());
}

}  // namespace crowdbench
