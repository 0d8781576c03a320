// The atomic file writer: unique O_EXCL|O_NOFOLLOW temporary, fsync, rename, fsync of the folder.
#include "campaigns/layout/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/core.h>

#include <cerrno>
#include <cstring>
#include <exception>

namespace rotorsweep::campaigns {
namespace fs = std::filesystem;
namespace {

void FsyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

AtomicFile::AtomicFile(const fs::path& target, mode_t mode) : target_(target) {
  for (int n = 0; n < 1000; ++n) {
    tmp_ = target.string() + fmt::format(".tmp.{}.{}", ::getpid(), n);
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
    if (fd_ >= 0) return;
    const int err = errno;
    if (err != EEXIST) throw LayoutError(fmt::format("cannot create {}: {}", tmp_.string(), std::strerror(err)));
  }
  throw LayoutError(fmt::format("cannot create a temporary file beside {}", target.string()));
}

AtomicFile::~AtomicFile() {
  if (!committed_) Discard();
}

void AtomicFile::Discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFile::Write(std::string_view text) {
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      Discard();
      throw LayoutError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(err)));
    }
    written += static_cast<std::size_t>(n);
  }
}

std::string AtomicFile::FdPath() const { return fmt::format("/proc/self/fd/{}", fd_); }

void AtomicFile::Commit(Sync sync) {
  if (fd_ < 0) throw LayoutError(fmt::format("cannot write {}: already discarded", tmp_.string()));
  const bool durable = sync == Sync::kDurable;
  int err = 0;
  if (durable && ::fsync(fd_) != 0) err = errno;
  if (::close(fd_) != 0 && err == 0) err = errno;
  fd_ = -1;
  if (err != 0) {
    Discard();
    throw LayoutError(fmt::format("cannot write {}: {}", tmp_.string(), std::strerror(err)));
  }
  if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
    err = errno;
    Discard();
    throw LayoutError(fmt::format("cannot rename {}: {}", tmp_.string(), std::strerror(err)));
  }
  committed_ = true;
  if (durable) FsyncDirectory(target_.parent_path().empty() ? fs::path(".") : target_.parent_path());
}

void WriteFileAtomically(const fs::path& path, std::string_view text, mode_t mode) {
  AtomicFile file(path, mode);
  file.Write(text);
  file.Commit();
}

void WriteFileAtomicallyWith(const fs::path& path, const std::function<void(const std::string&)>& write,
                             mode_t mode) {
  AtomicFile file(path, mode);
  try {
    write(file.FdPath());
  } catch (const std::exception& e) {
    throw LayoutError(fmt::format("cannot write {}: {}", path.string(), e.what()));
  }
  file.Commit();
}

}  // namespace rotorsweep::campaigns
