#pragma once
// The campaign directory OUT/ (docs/dev/campaign-contract.md, docs/campaigns.md):
//
//   campaign.json   frozen normalized campaign + hash, written once, under the lock (unique
//                   O_EXCL|O_NOFOLLOW temporary + fsync + rename: campaigns/layout/atomic_file.h)
//   plan.csv/.json  the run table (dispersions::WritePlanCsv / WritePlanJson)
//   journal.jsonl   append-only event log, one writer (the supervisor): O_APPEND writes of whole
//                   lines, fsync at campaign start/stop and at most once a second otherwise
//   runs/NNNNNN.h5  one file per finished run (written by the worker, atomically)
//   logs/NNNNNN.log worker output, kept for failed runs
//   .lock           flock'ed from the moment a process claims the directory (before it writes
//                   anything else) until its supervisor ends: one writer per directory
//
// A run is done only if runs/NNNNNN.h5 opens and carries the campaign hash
// (output::ProbeRunFile). Temporary files (`*.tmp.<pid>`) and files that do not probe are
// discarded by ScanRuns. No file of the campaign's own names is opened through a symbolic link
// (CheckOwnNames, O_NOFOLLOW).
//
// Errors: StoreError (std::runtime_error) with a message for people; `bad_input()` says whether it
// is the user's to fix (another campaign in the directory, unwritable directory: exit 2) rather than
// an I/O failure during the campaign.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "campaigns/campaign_schema.h"
#include "campaigns/layout/layout.h"

namespace rotorsweep::campaigns {

inline constexpr int kCampaignFormatVersion = 1;

// CampaignHash (the run-defining part), LegacyCampaignHash: campaigns/layout/campaign_hash.h.

class StoreError : public std::runtime_error {
 public:
  StoreError(const std::string& message, bool bad_input)
      : std::runtime_error(message), bad_input_(bad_input) {}
  bool bad_input() const { return bad_input_; }

 private:
  bool bad_input_;
};

// Names, paths, RunFileName, LogFileName and ReadJournal: campaigns/layout/layout.h.

/// One generation of a campaign's growth (`rotorsweep extend`; campaign.json "generations").
/// Generation 0 is the campaign as frozen (runs = /sampling/runs, chain = the campaign hash);
/// generation g adds runs and chains: chain_g = GenerationChain(chain_{g-1}, runs_g), so the
/// last chain names the whole history (which sizes, in which order) and an edited count is caught.
struct Generation {
  int generation = 0;
  std::int64_t runs = 0;   // runs per trade cell once this generation is added
  std::string created;     // ISO-8601 UTC
  std::string chain;       // SHA-256 hex (generation 0: the campaign hash)
};

/// SHA-256 hex of "<previous_chain>:<runs>".
std::string GenerationChain(const std::string& previous_chain, std::int64_t runs);

/// The frozen campaign of a directory (campaign.json).
struct FrozenCampaign {
  std::filesystem::path dir;
  // Normalized. For an extended campaign /sampling/runs is the last generation's (campaign.json
  // keeps generation 0's, which the hash covers): every plan made from it has all the runs.
  nlohmann::json campaign;
  std::vector<Generation> generations;  // empty: never extended (generation 0 only)
  int generation() const { return generations.empty() ? 0 : generations.back().generation; }
  std::string hash;           // in every run file: CampaignHash, or LegacyCampaignHash (legacy_hash)
  bool legacy_hash = false;   // made before the hash left out analysis and description
  std::string tool_version, git_revision, created;

  /// The runs per cell of each generation (dispersions::SamplingSpec::generation_runs); empty when
  /// never extended.
  std::vector<std::int64_t> GenerationRuns() const {
    std::vector<std::int64_t> runs;
    for (const Generation& g : generations) runs.push_back(g.runs);
    return runs;
  }
  std::filesystem::path RunPath(std::int64_t run_id) const { return CampaignPaths{dir}.Run(run_id); }
  std::filesystem::path LogPath(std::int64_t run_id) const { return CampaignPaths{dir}.Log(run_id); }
  std::filesystem::path JournalPath() const { return CampaignPaths{dir}.Journal(); }
};

/// Checks that `dir` can take the campaign with `hash`, without writing anything lasting: it does
/// not exist (and can be created), or it is a directory whose own names are no symbolic links
/// (CheckOwnNames) and which is empty, holds only what `sample --out` and an earlier claim leave
/// (plan.csv, plan.json, .lock, empty runs/ and logs/), or holds the same campaign. Returns true if
/// it already holds this campaign (a run there continues it). Throws StoreError (bad_input) naming
/// the other campaign's hash, or the entry that makes it no campaign directory, and telling to
/// choose a new --out.
bool CheckDirectory(const std::filesystem::path& dir, const std::string& hash);

/// Refuses (StoreError, bad_input) a campaign's own name in `dir` that is a symbolic link or not of
/// its kind: campaign.json, plan.csv, plan.json, journal.jsonl, .lock, summary.h5, summary.csv must
/// be regular files with one link, runs/, logs/, report/, slurm/ real directories (when present).
/// rotorsweep never follows a link planted in a campaign directory.
void CheckOwnNames(const std::filesystem::path& dir);

/// Writes plan.csv and plan.json into `dir` (created if needed) for `sample --out`: claims it like
/// a run would (CheckDirectory, lock), writes the plan files, releases it.
void WritePlanFiles(const std::filesystem::path& dir, const dispersions::RunPlan& plan,
                    const std::string& hash);

/// Reads OUT/campaign.json and checks that the stored hash is a hash of its content (either
/// definition, campaign_hash.h): only analysis and description may have changed since it was
/// frozen. Throws StoreError (bad_input) if it is missing, unreadable or its runs' part changed.
FrozenCampaign OpenCampaignDirectory(const std::filesystem::path& dir);

/// The settings and run plan of the campaign in a directory, with its generations (PlanCampaign of
/// frozen.campaign, named dir/campaign.json in errors). Every plan of a frozen campaign is made
/// here: a grown latin_hypercube's runs depend on its generations. Throws as PlanCampaign.
PlannedCampaign PlanFrozenCampaign(const FrozenCampaign& frozen);

struct RunScan {
  std::set<std::int64_t> done;      // file opens, carries the hash, matches its journaled checksum
  int discarded_temporary = 0;      // `*.tmp.<pid>` files removed
  std::vector<std::string> discarded_invalid;  // final-named files that did not probe (removed)
  std::set<std::int64_t> changed;   // probe, but differ from the SHA-256 journaled when written
};

/// Probes runs/ for the runs in `run_ids`; removes temporary files and final-named files that do
/// not probe (half-written, foreign hash, not HDF5) or whose SHA-256 differs from the one the
/// journal recorded when the run finished (bytes changed since: corrupted) when `discard` is true.
/// A run without a journaled checksum (its supervisor was killed before journaling it) is judged
/// by the probe alone.
RunScan ScanRuns(const FrozenCampaign& frozen, const std::vector<std::int64_t>& run_ids, bool discard);

/// The status attribute of run `run_id`'s file in the campaign directory `dir` if that file is a
/// complete run of the campaign with `hash`: it probes (output::ProbeRunFile) and, when the journal
/// recorded its SHA-256 as the run ended, still has it. nullopt otherwise (no file, half-written,
/// foreign, changed since). The run file, not a report about it, is what says a run is done: the
/// Slurm executor and its array tasks ask this before counting a run as lost or flying it again.
/// Reads the journal only when the file probes. Never throws.
std::optional<std::string> CompletedRunStatus(const std::filesystem::path& dir, const std::string& hash,
                                              std::int64_t run_id);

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

/// Exclusive advisory lock on OUT/.lock held for the life of the object (flock, released by the
/// kernel if the process dies). .lock is opened O_NOFOLLOW and must be a regular file with one
/// link. Throws StoreError (bad_input) if another process holds it (naming its pid) or .lock is a
/// link.
///
/// Filesystems without flock (Lustre mounted without -o flock, NFS without a lock manager) fail
/// flock with ENOSYS, ENOLCK or EOPNOTSUPP. Then the lock is the file OUT/.lock.owner, created
/// O_CREAT|O_EXCL (atomic on NFS v3+ and Lustre) holding {"host", "pid", "since"}; its mtime is
/// the heartbeat, refreshed by Heartbeat() (the supervisor calls it at every progress tick; at
/// most every kLockHeartbeat s). It is removed when the object is destroyed. A .lock.owner whose
/// holder is gone — same host and the pid no longer runs, or another host and no heartbeat for
/// kLockStale s — is taken over (renamed away, then created again), saying so on stderr. The
/// messages say which lock is in use: a refusal names the holder's host, pid and heartbeat age.
class DirectoryLock {
 public:
  static constexpr double kLockHeartbeat = 10;  // s between heartbeats of .lock.owner
  static constexpr double kLockStale = 120;     // s without a heartbeat: the holder is gone

  explicit DirectoryLock(const std::filesystem::path& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  /// True if a live process holds the lock of `dir` (used by status).
  static bool Held(const std::filesystem::path& dir);
  /// The pid written into .lock by the process that holds it; "" when nobody holds it (a pid left
  /// by a supervisor killed with SIGKILL is ignored). The holder empties .lock when it lets go.
  static std::string HolderPid(const std::filesystem::path& dir);
  /// Refreshes .lock.owner's heartbeat when this lock is the fallback one (no-op otherwise, and
  /// when the last heartbeat is younger than kLockHeartbeat). Never throws.
  void Heartbeat() const;
  /// Whether this lock is the O_EXCL fallback (flock unsupported here).
  bool fallback() const { return owner_fd_ >= 0; }

 private:
  void TakeFallback(const std::filesystem::path& dir, int flock_errno);
  int fd_ = -1;
  int owner_fd_ = -1;            // .lock.owner, when flock is unsupported
  std::filesystem::path owner_path_;
  mutable double last_beat_ = 0;
};

/// A campaign directory this process holds: created if needed, its .lock held (flock) for the life
/// of `lock`, runs/ and logs/ present, campaign.json frozen.
struct ClaimedCampaign {
  FrozenCampaign frozen;
  std::unique_ptr<DirectoryLock> lock;
  bool continued = false;  // the directory held this campaign already
  // Set when the directory held this campaign's runs with another analysis or description:
  // campaign.json was rewritten with the new ones (every run kept); the journal event to record it
  // ({"event": "analysis_updated", "analysis_hash", "previous_analysis_hash": AnalysisHash}), which
  // the supervisor, the journal's one writer, appends before campaign_started.
  std::optional<nlohmann::json> analysis_updated;
  // Set by ExtendCampaignDirectory: the campaign_extended journal event.
  std::optional<nlohmann::json> extended;
};

/// Claims `dir` for `loaded` atomically with respect to every other rotorsweep process: checks it
/// (CheckDirectory, nothing written when it is refused), creates it, takes its lock, checks it again
/// under the lock, and only then writes campaign.json, plan.csv and plan.json (unique temporary
/// names opened O_EXCL|O_NOFOLLOW, fsync, rename). Of two processes claiming one directory exactly
/// one wins; the other gets StoreError (bad_input): another process holds it, or it holds another
/// campaign. A directory that holds the same runs (same hash) with another analysis or
/// description keeps them: campaign.json is rewritten atomically, under the lock, with the analysis
/// and description of `loaded` (ClaimedCampaign::analysis_updated). A directory made before the
/// hash left them out (legacy_hash) continues the identical campaign only; another analysis there
/// is refused (StoreError, bad_input) naming the fix.
ClaimedCampaign ClaimCampaignDirectory(const std::filesystem::path& dir, const LoadedCampaign& loaded);

/// Why the campaign `spec` (with `cells` trade cells) cannot grow by `rotorsweep extend` while its
/// first runs stay as they are ("" when it can): monte_carlo and sobol draw run i independently of
/// the run count, a latin_hypercube grows by integer factors (ExtendedLatinHypercubeSample,
/// samplers.h); grid and one_at_a_time are fixed designs; Iman–Conover reorders the whole sample
/// (kept only by a latin_hypercube, which reorders each generation's new runs on their own); a
/// trade's run ids (cell * runs + j) would be renumbered. The text says why and which design can grow.
std::string ExtensionRefusal(const CampaignSpec& spec, int cells);

/// Why `spec`, now with `current` runs per cell, cannot grow to `runs` ("" when it can): not more
/// than now, more than 1e8, and for a latin_hypercube not an integer multiple of `current` (the
/// text names the valid sizes) or, with iman_conover, fewer than 3 new runs.
std::string ExtensionSizeRefusal(const CampaignSpec& spec, std::int64_t current, std::int64_t runs);

/// Grows the campaign in `dir` to `runs` runs per cell (`rotorsweep extend`): opens it, refuses
/// (StoreError, bad_input) a design that cannot grow (ExtensionRefusal) or a count it cannot grow
/// to (ExtensionSizeRefusal), claims it (as ReclaimCampaignDirectory), checks that the first rows of the grown
/// plan are those of the current plan bit for bit (else refuses: nothing written), then writes
/// plan.csv, plan.json and last campaign.json with the new generation appended (atomically). The
/// journal event ({"event": "campaign_extended", generation, runs_before, runs, chain}) is left in
/// ClaimedCampaign::extended for the supervisor to append. The run files are not touched.
/// `held`: this process's lock of `dir` (from an earlier claim, kept between the batches of
/// `run --until-decided`); null: the lock is taken here.
ClaimedCampaign ExtendCampaignDirectory(const std::filesystem::path& dir, std::int64_t runs,
                                        std::unique_ptr<DirectoryLock> held = nullptr);

/// Claims an existing campaign directory (resume): opens campaign.json, takes the lock, checks it
/// again, and recreates runs/ and logs/ if they were removed.
ClaimedCampaign ReclaimCampaignDirectory(const std::filesystem::path& dir);

/// What `rotorsweep status` prints.
struct CampaignStatus {
  std::int64_t runs = 0;
  int cells = 1;
  std::int64_t done = 0;                        // valid run files
  std::map<std::string, std::int64_t> by_status;  // of done runs: landed, crashed, diverged, ...
  std::map<std::string, std::int64_t> failed_without_file;  // journal: timeout, crash, ...
  std::int64_t pending = 0;                     // neither (corrupted files included)
  std::int64_t corrupt = 0;                     // run files changed since they were written
  bool supervisor_running = false;
  std::string supervisor_pid;                   // of the running supervisor ("" when none)
  std::string last_event;                       // event name of the journal's last line
  // The last session (from its campaign_started): attempts ended (finished or failed), their rate
  // over its wall time (up to now while it runs), the runs started and not yet ended, and the ETA of
  // the pending runs at that rate (-1: unknown, or no supervisor running).
  std::int64_t session_ended_runs = 0;
  double session_seconds = 0, rate = 0, eta_seconds = -1;
  std::vector<std::int64_t> running;            // run ids, ascending
};

CampaignStatus ReadStatus(const FrozenCampaign& frozen, const dispersions::RunPlan& plan);

/// Unix time now, seconds.
double UnixNow();
/// Seconds on the monotonic clock (steady_clock): for durations, timeouts and deadlines.
double MonotonicSeconds();

}  // namespace rotorsweep::campaigns
