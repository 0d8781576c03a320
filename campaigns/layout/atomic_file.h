#pragma once
// The one atomic file writer of rotorsweep, for every file of a campaign directory except the run
// files (core/output writes those): a reader sees the old file or the new one, never a part, and a
// crash or power loss after Commit leaves the new one.
//
//   1. a temporary beside the target, `<target>.tmp.<pid>.<n>`, created O_CREAT|O_EXCL|O_NOFOLLOW
//      (a name another process uses, or a file or link planted under that name, is never opened);
//   2. the content written to it (write(2) in full, or a writer given /proc/self/fd/N, which names
//      the file just created rather than whatever its name resolves to);
//   3. fsync of the file, close, rename(2) onto the target, fsync of the target's directory.
// On any failure the temporary is removed and the target is left as it was.
//
// Throws LayoutError (campaigns/layout/layout.h) naming the file and the reason:
// "cannot create T: ...", "cannot write T: ...", "cannot rename T: ...".
#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "campaigns/layout/layout.h"

namespace rotorsweep::campaigns {

/// A temporary file that becomes `target` on Commit; removed by the destructor if not committed.
class AtomicFile {
 public:
  /// Creates the temporary (step 1) with permission bits `mode` (less the umask).
  explicit AtomicFile(const std::filesystem::path& target, mode_t mode = 0644);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends `text` (write(2) until all is written).
  void Write(std::string_view text);
  /// "/proc/self/fd/N": for writers that take a path (HDF5, std::ofstream).
  std::string FdPath() const;
  const std::filesystem::path& temporary() const { return tmp_; }
  const std::filesystem::path& target() const { return target_; }
  /// How Commit makes the file last: kDurable fsyncs the file and its directory (step 3);
  /// kAtomicOnly renames without them — readers still see the old file or the new one, but a
  /// power loss may lose the new one. Only for outputs that are derived and regenerated (the
  /// report's per-run trajectory files, thousands of them).
  enum class Sync { kDurable, kAtomicOnly };
  /// fsync, close, rename onto the target, fsync of its directory (step 3; fsyncs per `sync`).
  void Commit(Sync sync = Sync::kDurable);

 private:
  void Discard();
  std::filesystem::path target_, tmp_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Writes `text` to `path` atomically.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view text, mode_t mode = 0644);

/// Writes `path` atomically through `write(fd_path)`, a writer that takes a path; an exception of
/// the writer becomes LayoutError "cannot write PATH: WHAT".
void WriteFileAtomicallyWith(const std::filesystem::path& path,
                             const std::function<void(const std::string&)>& write, mode_t mode = 0644);

}  // namespace rotorsweep::campaigns
