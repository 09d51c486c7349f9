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
  std::error_code ec;
  CB_CHECK(!fs::is_directory(path, ec), "cannot read " << path.string() << ": it is a folder");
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

namespace {
fs::path Normalised(const fs::path& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p;
}
}  // namespace

StagedDir::StagedDir(const fs::path& dir, bool force) : final_(Normalised(dir)), force_(force) {
  CheckOutputDir(final_, force_);
  staging_ = final_.parent_path() / (final_.filename().string() + ".tmp-" +
                                     std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  CB_CHECK(!ec, "cannot create output folder " << dir.string() << ": " << ec.message());
}

StagedDir::~StagedDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedDir::Commit() {
  CheckOutputDir(final_, force_);  // nothing appeared there meanwhile
  std::error_code ec;
  const fs::path old = final_.string() + ".old-" + std::to_string(::getpid());
  const bool replace = fs::exists(final_, ec);
  if (replace) {
    fs::rename(final_, old, ec);
    CB_CHECK(!ec, "cannot replace " << final_.string() << ": " << ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    if (replace) fs::rename(old, final_);
    CB_FAIL("cannot write " << final_.string() << ": " << ec.message());
  }
  committed_ = true;
  if (replace) fs::remove_all(old, ec);
}

}  // namespace crowdbench
