#pragma once
// One run of a campaign, as executed by `rotorsweep worker OUT RUN_ID` (and by `rotorsweep rerun`):
// the run's scenario is the frozen scenario with the plan row applied (dispersions::ApplyRun, then
// validated again against the scenario schema, so a sampled value out of a field's bounds is
// caught), simulated, and written to runs/NNNNNN.h5 with the campaign hash, the seed, the trade
// cell (extra attribute `trade_cell`) and /inputs holding the values that reached the model.
//
// Reproducibility: the file depends only on the frozen campaign and the run id. The wall time of a
// campaign run is recorded in the journal, not in the file (root attribute wall_time = 0), and HDF5
// object timestamps are off, so reruns, retries and any number of workers give identical bytes.
//
// The worker's exit code classifies the outcome (WorkerExit); any executor (local, Slurm, MPI)
// turns it, or the signal that ended the process, into a RunReport.
//
// Testing hook: the environment variable ROTORSWEEP_FAULT_INJECT, read only by the worker, holds
// comma-separated `kind:RUN_ID` items: crash (SIGSEGV before simulating), crash_once (only on
// attempt 1), hang (sleep until killed), hang_once, diverge (the run ends as diverged: the
// status a NaN state or integrator failure produces, so the classification path is the real one),
// and crash_first / hang_first: only the first execution of the run in the directory, whatever its
// attempt (a marker OUT/logs/fault-KIND-NNNNNN records it: a requeued Slurm task runs the same
// attempt again, and attempts are numbered on across resumes).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "campaigns/store.h"

namespace rotorsweep::campaigns {

/// Exit codes of `rotorsweep worker` (a contract between the worker and every executor).
enum WorkerExit : int {
  kWorkerResult = 0,           // file written; a physical outcome (landed, final_time, crashed, ...)
  kWorkerNumerical = 10,       // file written; the simulation diverged (numerical failure)
  kWorkerModelFailed = 11,     // the run's scenario is invalid or cannot be trimmed (no file)
  kWorkerInfrastructure = 12,  // cannot write the run file (I/O error; no file)
  kWorkerDiskFull = 13,        // no space left on the device (no file)
  kWorkerBadCampaign = 14,     // campaign.json missing, unreadable or changed; run id unknown
  kWorkerOrphaned = 15,        // the supervisor was gone before the run started
  kWorkerSoftwareError = 70,   // the kernel threw something other than a NumericalError: a bug,
                               // not a result (no file); a crash, retried (EX_SOFTWARE)
};

/// The failure taxonomy (journal field "failure", run-file attribute "failure").
enum class FailureKind { kNone, kPhysical, kNumerical, kTimeout, kCrash, kInfrastructure };
const char* FailureName(FailureKind kind);  // "", "physical", "numerical", ...

struct RunRequest {
  std::int64_t run_id = 0;
  int attempt = 1;
  std::vector<std::string> sets;  // "/pointer=value" on the run's scenario (rerun only)
  std::filesystem::path out_file;
  bool fault_injection = true;    // honour ROTORSWEEP_FAULT_INJECT (off for WarmUpForkedRuns)
  // Whether the file keeps its time series; unset: as the campaign's /outputs say for this run.
  // rerun sets it when asked for other logging (/logging is what is logged; the flight is the same).
  std::optional<bool> timeseries;
};

struct RunResult {
  int exit_code = kWorkerResult;  // WorkerExit
  FailureKind failure = FailureKind::kNone;
  std::string status;  // sim outcome word ("landed", "diverged"), "" when no simulation ran
  std::string reason;
  double sim_time = 0;
};

/// The scenario of one run: frozen scenario + plan row (+ sets), validated. Throws
/// config::ConfigErrors (invalid value) or std::invalid_argument (unknown run id).
nlohmann::json RunScenario(const FrozenCampaign& frozen, const dispersions::RunPlan& plan,
                           std::int64_t run_id, const std::vector<std::string>& sets = {});

/// Simulates one run and writes its file (keeping the time series as spec.outputs says); never
/// throws (every failure is a RunResult). `spec` and `plan`: the campaign's (PlannedCampaign).
RunResult ExecuteRun(const FrozenCampaign& frozen, const CampaignSpec& spec,
                     const dispersions::RunPlan& plan, const RunRequest& request);

/// ExecuteRun of one attempt into the campaign directory, then the result line on stdout
/// (kWorkerResultTag, executor.h) and a one-line reason on stderr for failures. Returns WorkerExit.
/// The body of every worker process: `rotorsweep worker` below, and the local executor's forked
/// children, which call it on the campaign the supervisor already holds in memory.
int WorkerRun(const FrozenCampaign& frozen, const CampaignSpec& spec,
              const dispersions::RunPlan& plan, std::int64_t run_id, int attempt);

/// Runs the first run of `run_ids` once in this process, shortened to one millisecond of flight and
/// written to a temporary file that is removed again, so that everything a run initialises once
/// per process (the HDF5 library, lazily bound symbols, the allocator's arenas, page faults of the
/// code) is done before the local executor forks its children, which inherit it. Never throws;
/// a run that cannot be built is left for its real attempt to report.
void WarmUpForkedRuns(const FrozenCampaign& frozen, const CampaignSpec& spec,
                      const dispersions::RunPlan& plan, const std::vector<std::int64_t>& run_ids);

/// The worker process: pdeath signal, supervisor check, load OUT, WorkerRun. Returns WorkerExit.
int WorkerMain(const std::filesystem::path& out_dir, std::int64_t run_id, int attempt);

}  // namespace rotorsweep::campaigns
