#include "common/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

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

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

const char* FileKind(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

std::string Size(std::uintmax_t bytes) {
  constexpr std::uintmax_t kMiB = std::uintmax_t{1} << 20;
  if (bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  return std::to_string(bytes) + " bytes";
}

void CheckReadable(const std::string& name, const struct stat& st, std::uintmax_t max_bytes) {
  CB_CHECK(!S_ISDIR(st.st_mode), "cannot read " << name << ": it is a folder");
  CB_CHECK(S_ISREG(st.st_mode),
           "cannot read " << name << ": it is " << FileKind(st.st_mode) << ", not a regular file");
  CB_CHECK(static_cast<std::uintmax_t>(st.st_size) <= max_bytes,
           "cannot read " << name << ": it holds " << st.st_size << " bytes, over the limit of "
                          << Size(max_bytes));
}

}  // namespace

std::string ReadFile(const fs::path& path, std::uintmax_t max_bytes) {
  const std::string name = path.string();
  struct stat st {};
  CB_CHECK(::stat(path.c_str(), &st) == 0,
           "cannot read " << name << ": " << (errno == ENOENT ? "no such file" : std::strerror(errno)));
  CheckReadable(name, st, max_bytes);
  // Opened without blocking in case it became a FIFO since, and checked again on the descriptor.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  CB_CHECK(fd >= 0, "cannot read " << name << ": " << std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  CB_CHECK(::fstat(fd, &st) == 0, "cannot read " << name << ": " << std::strerror(errno));
  CheckReadable(name, st, max_bytes);
  std::string bytes;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    CB_CHECK(n >= 0, "cannot read " << name << ": " << std::strerror(errno));
    if (n == 0) return bytes;
    bytes.append(buffer, static_cast<size_t>(n));
    CB_CHECK(bytes.size() <= max_bytes,
             "cannot read " << name << ": it grew over the limit of " << Size(max_bytes));
  }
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
