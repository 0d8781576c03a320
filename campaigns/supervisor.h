#pragma once
// The supervisor of a campaign: decides which runs to do (every run without a valid file), hands
// them to an executor through a RunQueue, retries attempts whose failure is in execution.retry_on
// (up to execution.retries further attempts per session; physical outcomes and numerical failures never),
// writes the journal (the only writer), prints progress, handles Ctrl-C and a full disk.
//
// Journal events (docs/dev/campaign-contract.md): analysis_updated {analysis_hash,
// previous_analysis_hash} (given by the caller: SuperviseOptions::events_before_start), campaign_started {runs, to_run, workers, backend,
// resumed}, queued {run, attempt} (one per run to do; attempts are numbered on across sessions, so
// (run, attempt) names one attempt in the whole history of the directory), started {run, attempt, worker}, finished {run, attempt,
// status, wall, worker[, failure: physical]}, failed {run, attempt, failure, reason, status?, wall},
// retried {run, attempt (the next one)}, campaign_stopped {reason: complete | interrupted |
// disk_full | journal_error, counts}.
//
// Signals: the first SIGINT/SIGTERM stops starting runs and lets the running ones finish; a second
// kills them (their runs stay missing; resume does them). A disk-full failure also drains.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "campaigns/executor.h"
#include "campaigns/executor_factory.h"
#include "campaigns/store.h"

namespace rotorsweep::campaigns {

struct SuperviseOptions {
  int workers = 0;               // 0: CampaignSpec::execution.workers; still 0: every core
  std::string backend = "local"; // "local", or a backend that make_executor builds
  // Builds the executor of a backend other than "local" (issue 6 plugs slurm and mpi in here):
  // it gets the same worker command, worker count and per-run timeout as the local executor.
  ExecutorFactory make_executor;
  std::string executable;        // "" = this executable
  // Local backend: "pool" (W workers forked from the supervisor, the campaign already loaded, each
  // doing runs in turn), "fork" (each attempt forked from the supervisor) or "spawn" (each attempt
  // a fresh `rotorsweep worker` process). Same files every way (executor.h, LocalExecutorOptions).
  std::string launch = "pool";
  bool resumed = false;
  // The directory's lock when the caller holds it already (ClaimCampaignDirectory); null: Supervise
  // takes it itself.
  const DirectoryLock* lock = nullptr;
  // Events journaled just before campaign_started (ClaimedCampaign::analysis_updated).
  std::vector<nlohmann::json> events_before_start;
  int progress = -1;             // 1 live line (TTY), 0 plain lines, -1 decide by isatty(stderr)
  double plain_interval = 5.0;   // s between plain progress lines
};

struct CampaignTotals {
  std::int64_t runs = 0, already_done = 0, to_run = 0;
  std::int64_t results = 0;   // run files written this session (numerical failures excluded)
  std::int64_t failed = 0;    // runs that ended without a result this session
  std::int64_t failed_with_file = 0;  // of them: diverged, their file holds status diverged
  std::int64_t missing = 0;   // runs neither done nor failed (interrupted, disk full)
  std::map<std::string, std::int64_t> by_outcome;  // "landed", "crashed", "numerical", "timeout"...
  double wall = 0, run_time_sum = 0;
  int workers = 0;
  bool interrupted = false, disk_full = false;
  int exit_code = 0;          // 0 all runs have results, 3 some failed or missing, 130 interrupted
};

/// The highest attempt number the journal names for each run (any event with "run" and
/// "attempt"); a run's next attempt is one more, so attempts are numbered across resumes.
std::map<std::int64_t, int> LastAttempts(const std::filesystem::path& journal);

/// The runner's closing line: what this session's runs ended as, most frequent first, e.g.
/// "27 done: 23 landed, 4 crashed" ("; 3 missing" when interrupted, "; 12 done before" when
/// continuing). Failure kinds read as people say them ("2 timed out", "1 worker crashed").
std::string ClosingLine(const CampaignTotals& totals, std::int64_t missing);

/// The words ClosingLine uses for a by_outcome key ("timeout" -> "timed out"; a status as it is).
std::string OutcomeLabel(const std::string& outcome);

/// Runs every missing run of the campaign in `frozen` (the directory must exist: see
/// CreateCampaignDirectory) with `spec` and `plan` its settings and plan (PlannedCampaign), retries
/// and timeout from spec.execution. Holds the directory lock. Throws StoreError for an unusable
/// directory (bad_input) and std::invalid_argument for bad options (unknown backend).
CampaignTotals Supervise(const FrozenCampaign& frozen, const CampaignSpec& spec,
                         const dispersions::RunPlan& plan, const SuperviseOptions& options);

/// One campaign of a batch (SuperviseBatch): its directory (claimed: `lock` held by the caller),
/// settings and plan, as Supervise takes them.
struct SuperviseJob {
  const FrozenCampaign* frozen = nullptr;
  const CampaignSpec* spec = nullptr;
  const dispersions::RunPlan* plan = nullptr;
  const DirectoryLock* lock = nullptr;
  bool resumed = false;
  std::vector<nlohmann::json> events_before_start;
};

/// Several campaigns at once through one executor, for callers that have several small campaigns
/// ready together (optimize's evaluations of one iteration): the local backend's W workers (pool,
/// fork or spawn) take the runs of job 0, then job 1, ..., without a barrier between campaigns,
/// so a worker that finishes its last run of one campaign starts a run of the next. Each campaign
/// gets its own journal, exactly the events Supervise writes, and its own totals (returned in job
/// order); the per-attempt timeout is job 0's execution.timeout, retries each job's own. Other
/// backends (whose executors serve one campaign per submission) supervise the jobs one after
/// another. options.lock, resumed and events_before_start are the jobs' own. Throws as Supervise.
std::vector<CampaignTotals> SuperviseBatch(const std::vector<SuperviseJob>& jobs,
                                           const SuperviseOptions& options);

}  // namespace rotorsweep::campaigns
