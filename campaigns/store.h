#pragma once
// The campaign directory OUT/ (docs/dev/campaign-contract.md, docs/campaigns.md):
//
//   campaign.json   frozen normalized campaign + hash, written once (tmp + rename + fsync)
//   plan.csv/.json  the run table (dispersions::WritePlanCsv / WritePlanJson)
//   journal.jsonl   append-only event log, one writer (the supervisor): O_APPEND writes of whole
//                   lines, fsync at campaign start/stop and at most once a second otherwise
//   runs/NNNNNN.h5  one file per finished run (written by the worker, atomically)
//   logs/NNNNNN.log worker output, kept for failed runs
//   .lock           flock'ed by the supervisor while it runs (one supervisor per directory)
//
// A run is done only if runs/NNNNNN.h5 opens and carries the campaign hash
// (output::ProbeRunFile). Temporary files (`*.tmp.<pid>`) and files that do not probe are
// discarded by ScanRuns.
//
// Errors: StoreError (std::runtime_error) with a message for people; `bad_input()` says whether it
// is the user's to fix (another campaign in the directory, unwritable directory: exit 2) rather than
// an I/O failure during the campaign.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "campaigns/campaign_schema.h"

namespace rotorsweep::campaigns {

inline constexpr int kCampaignFormatVersion = 1;

class StoreError : public std::runtime_error {
 public:
  StoreError(const std::string& message, bool bad_input)
      : std::runtime_error(message), bad_input_(bad_input) {}
  bool bad_input() const { return bad_input_; }

 private:
  bool bad_input_;
};

/// "000042.h5" / "000042.log".
std::string RunFileName(std::int64_t run_id);
std::string LogFileName(std::int64_t run_id);

/// The frozen campaign of a directory (campaign.json).
struct FrozenCampaign {
  std::filesystem::path dir;
  nlohmann::json campaign;  // normalized
  std::string hash;
  std::string tool_version, git_revision, created;

  std::filesystem::path RunPath(std::int64_t run_id) const { return dir / "runs" / RunFileName(run_id); }
  std::filesystem::path LogPath(std::int64_t run_id) const { return dir / "logs" / LogFileName(run_id); }
  std::filesystem::path JournalPath() const { return dir / "journal.jsonl"; }
};

/// Checks that `dir` can take `campaign` (it does not exist, is empty, holds only plan files, or
/// holds the same campaign) and that it is writable, without writing anything lasting. Returns
/// true if it already holds this campaign (a run there continues it). Throws StoreError
/// (bad_input) naming the other campaign's hash and telling to choose a new --out.
bool CheckDirectory(const std::filesystem::path& dir, const std::string& hash);

/// Creates the directory layout and freezes campaign.json (unless it holds this campaign already),
/// writes plan.csv and plan.json. Calls CheckDirectory first.
FrozenCampaign CreateCampaignDirectory(const std::filesystem::path& dir, const LoadedCampaign& loaded);

/// Writes plan.csv and plan.json into `dir` (created if needed) for `sample --out`.
void WritePlanFiles(const std::filesystem::path& dir, const dispersions::RunPlan& plan);

/// Reads OUT/campaign.json and checks that the stored hash matches its content. Throws StoreError
/// (bad_input) if it is missing, unreadable or changed since it was frozen.
FrozenCampaign OpenCampaignDirectory(const std::filesystem::path& dir);

struct RunScan {
  std::set<std::int64_t> done;      // file opens and carries the hash
  int discarded_temporary = 0;      // `*.tmp.<pid>` files removed
  std::vector<std::string> discarded_invalid;  // final-named files that did not probe (removed)
};

/// Probes runs/ for the runs in `run_ids`; removes temporary files and final-named files that do
/// not probe (half-written, foreign hash, not HDF5) when `discard` is true.
RunScan ScanRuns(const FrozenCampaign& frozen, const std::vector<std::int64_t>& run_ids, bool discard);

/// The append-only journal. One writer; each Append is one write(2) of one whole line.
class Journal {
 public:
  explicit Journal(const std::filesystem::path& path);  // throws StoreError
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Appends `event` with "time" (unix seconds) added. Returns false (and remembers the errno)
  /// when the write fails (e.g. disk full); never throws.
  bool Append(nlohmann::json event);
  /// Appends several events in one write.
  bool AppendAll(std::vector<nlohmann::json> events);
  /// fsync now. Returns false on failure.
  bool Sync();
  /// fsync if the last one is older than `seconds`.
  void SyncIfOlder(double seconds);
  int last_errno() const { return last_errno_; }

 private:
  bool WriteAll(const std::string& text);
  int fd_ = -1;
  int last_errno_ = 0;
  double last_sync_ = 0;
};

/// Every complete line of a journal (a torn last line is skipped).
std::vector<nlohmann::json> ReadJournal(const std::filesystem::path& path);

/// Exclusive advisory lock on OUT/.lock held for the life of the object (flock, released by the
/// kernel if the process dies). Throws StoreError (bad_input) if another process holds it.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::filesystem::path& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  /// True if a live process holds the lock of `dir` (used by status).
  static bool Held(const std::filesystem::path& dir);

 private:
  int fd_ = -1;
};

/// What `rotorsweep status` prints.
struct CampaignStatus {
  std::int64_t runs = 0;
  int cells = 1;
  std::int64_t done = 0;                        // valid run files
  std::map<std::string, std::int64_t> by_status;  // of done runs: landed, crashed, diverged, ...
  std::map<std::string, std::int64_t> failed_without_file;  // journal: timeout, crash, ...
  std::int64_t pending = 0;                     // neither
  bool supervisor_running = false;
  std::string last_event;                       // event name of the journal's last line
};

CampaignStatus ReadStatus(const FrozenCampaign& frozen, const dispersions::RunPlan& plan);

/// Unix time now, seconds.
double UnixNow();
/// Seconds on the monotonic clock (steady_clock): for durations, timeouts and deadlines.
double MonotonicSeconds();

}  // namespace rotorsweep::campaigns
