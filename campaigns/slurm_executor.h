#pragma once
// The Slurm executor (issue 6): the runs of a campaign as Slurm job arrays on a shared filesystem.
//
// What it writes, all under OUT/slurm/ (docs/cluster.md):
//   array-NNN.sh      the batch script of one submitted array, readable and resubmittable as it is
//                     (`sbatch --array=0-(K-1)%M OUT/slurm/array-NNN.sh`); its #SBATCH lines hold
//                     partition, account, time, memory and the extra arguments.
//   array-NNN.runs    the shard table: line k (0-based) = the "run:attempt" items of array task k.
//   reduce-NNN.sh     the reduce job (`rotorsweep reduce OUT`), submitted with
//                     --dependency=afterany:<every array of the round>; reduce judges completeness.
//   jobs.jsonl        one line per submission {"kind": "array"|"reduce", "job": id, "script", ...};
//                     written by the supervisor only; status and resume find the campaign's jobs here.
//   options.json      the Slurm options of the first submission (resume reuses them).
//   journal/          one fragment per array task execution, JOB_TASK.HOST.PID.jsonl, written only
//                     by that task's slurm-task process (whole-line O_APPEND writes, one writer):
//                     {"event": "began"|"ended", "run", "attempt", "rc", "wall", "timed_out",
//                     "cancelled", "host", "task"}; an item whose run file is complete already is
//                     not flown: one "ended" line with "skipped": 1 and the file's "status".
//   consumed.json     {fragment name: bytes the supervisor has journaled}, so a later supervisor
//                     reads each fragment line once (written by the supervisor, atomically).
//   logs/             Slurm's own output of each task (%A_%a.out) and of the reduce jobs.
//
// Each array task execs `rotorsweep slurm-task` (SlurmTaskMain below), which works the runs of
// its shard one after another in a pool worker forked from it — the local executor's pool with one
// worker, so the campaign is parsed once per task, not once per run — with the per-run timeout and
// each run's output appended to OUT/logs/NNNNNN.log. The run files are the truth: a worker writes to a temporary name and
// renames, so a task that runs twice (after a controller restart) yields the same file.
//
// Journal consistency without file locks: journal.jsonl keeps exactly one writer, the
// supervisor. It polls the fragments (every 0.1 s, opening only those that grew, reading only new
// whole lines after consumed.json's offsets) and squeue (every `poll` seconds), and turns every
// fragment event into the queue's Started / Finished, which journals it. Each attempt is reported
// once: the supervisor numbers attempts across sessions (supervisor.h), so a line of an earlier
// session never matches an outstanding (run, attempt); a (run, attempt) reported by two executions
// of a task (a requeue) is taken from the first that ends it; and an execution's "cancelled" (its
// SIGTERM) ends the attempt only when this supervisor cancelled the tasks (StopLevel::kNow) —
// otherwise the task may run again (requeue) or has left the queue (below). If the supervisor is
// gone, the fragments remain the record of every attempt and the run files the truth; `resume`
// redoes only runs without a valid file.
//
// The run file is the authority for "done" (CompletedRunStatus, store.h): an array task skips a
// run whose file is complete, and a run whose array task left the queue without reporting it
// (scancel, time limit, node failure) is reported finished if its file is complete, else as
// interrupted after `lost_grace` seconds: it is not retried by this supervisor (the user or the
// site stopped it) and stays missing for `rotorsweep resume`. Retries of failed attempts
// (execution.retry_on) go into a further submission. Drive() returns once every run is reported
// and its arrays have left the queue (up to 60 s), so a next batch in the same process
// (`run --until-decided`) finds the queue idle.
//
// Throws std::invalid_argument for bad options and std::runtime_error when sbatch/squeue/scontrol
// cannot be run or refuse a submission (their message is included).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "campaigns/executor.h"

namespace rotorsweep::campaigns {

struct SlurmOptions {
  std::string partition;           // --slurm-partition ("" = the site's default)
  std::string account;             // --slurm-account
  std::string time;                // --slurm-time, Slurm's syntax: minutes, "H:MM:SS", "D-HH" ...
  std::string mem;                 // --slurm-mem, Slurm's syntax: "2G", "500M"
  int runs_per_task = 10;          // --runs-per-task, >= 1: runs worked one after another per task
  int max_running = 0;             // --slurm-max-running: array throttle %M (0 = no throttle)
  std::vector<std::string> extra;  // --slurm-extra, split at blanks: more #SBATCH arguments
  double poll = 2.0;               // s between squeue queries
  double lost_grace = 5.0;         // s a task must be gone from squeue before its runs count as lost
  int max_array_size = 0;          // 0 = ask `scontrol show config` (MaxArraySize)

  /// Messages naming each field that is out of range; empty if valid.
  std::vector<std::string> Validate() const;
  nlohmann::json ToJson() const;
  static SlurmOptions FromJson(const nlohmann::json& j);
};

struct SlurmExecutorOptions {
  WorkerCommand command;
  SlurmOptions slurm;
  double timeout = 0;    // s per attempt (execution.timeout), enforced in the task by timeout(1)
  std::string campaign_hash;
};

/// The executor; throws std::invalid_argument for invalid options, and std::runtime_error (with
/// the job ids) if tasks of this campaign are still queued or running in Slurm — resume then
/// would run them twice: wait for them or scancel them first.
std::unique_ptr<Executor> MakeSlurmExecutor(const SlurmExecutorOptions& options);

/// Throws std::runtime_error naming the job ids if array tasks of the campaign with this hash are
/// still queued or running (a new submission would run them twice), or if squeue cannot answer.
/// The CLI calls it before anything is journaled; MakeSlurmExecutor calls it again.
void CheckSlurmQueueIdle(const std::filesystem::path& out_dir, const std::string& campaign_hash);

/// MaxArraySize of the cluster (`scontrol show config`), 1001 if it does not say.
int QueryMaxArraySize();

/// The campaign's array tasks Slurm still knows as queued or running.
struct SlurmQueueState {
  std::vector<std::string> jobs;  // array job ids of the campaign (jobs.jsonl) still in the queue
  int pending_tasks = 0, running_tasks = 0;
  std::string error;              // squeue could not be asked ("" if it answered)
};

/// The queue state of the campaign in `out_dir`, or nullopt if it was never submitted to Slurm.
std::optional<SlurmQueueState> QuerySlurmQueue(const std::filesystem::path& out_dir);

/// The Slurm options a campaign directory was first submitted with (OUT/slurm/options.json),
/// or nullopt if it never was.
std::optional<SlurmOptions> StoredSlurmOptions(const std::filesystem::path& out_dir);

/// One array task (the hidden `rotorsweep slurm-task OUT --items "RUN:ATTEMPT ..." --fragment F
/// --host H --task JOB_TASK --timeout S` that the batch script execs): works its runs one after
/// another in a pool worker forked from it (the local executor's pool, one worker, per-run timeout
/// that kills the run's process group), appending began/ended events to the fragment. SIGTERM
/// (scancel, time limit) kills the running run and records it as cancelled; the rest of the items
/// are left for the supervisor to find missing. Returns 0, or a WorkerExit code when the campaign
/// or the fragment cannot be opened.
struct SlurmTaskOptions {
  std::filesystem::path out_dir;
  std::vector<RunTask> items;
  std::filesystem::path fragment;
  std::string host, task;
  double timeout = 600;
};
int SlurmTaskMain(const SlurmTaskOptions& options);
/// "12:1 13:2" -> {{12, 1}, {13, 2}}; throws std::invalid_argument for a malformed item.
std::vector<RunTask> ParseSlurmItems(const std::string& items);

/// Splits the blank-separated --slurm-extra text into arguments (no shell quoting rules).
std::vector<std::string> SplitSlurmExtra(const std::string& text);

/// The shards: `tasks` cut into consecutive groups of at most `runs_per_task`.
std::vector<std::vector<RunTask>> ShardTasks(const std::vector<RunTask>& tasks, int runs_per_task);

/// Array sizes for `shards` tasks under a MaxArraySize of `max_array_size` (each <= it).
std::vector<int> SplitArray(int shards, int max_array_size);

}  // namespace rotorsweep::campaigns
