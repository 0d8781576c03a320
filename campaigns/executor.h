#pragma once
// Executors: how the runs of a campaign get executed. The supervisor (supervisor.h) owns the
// campaign's state — which runs are to do, retries, the journal, progress, Ctrl-C — and exposes it
// to an executor as a RunQueue. An executor pulls runs from the queue, executes each as the worker
// command (`rotorsweep worker OUT RUN_ID --attempt K`, the same for every backend, so every backend
// produces identical files) and reports every attempt back, with its failure classified.
//
//   local  (LocalExecutor, here)  W child processes — a pool forked from the supervisor, one
//          forked per run, or the worker command via posix_spawn per run (LocalExecutorOptions::
//          run_in_child, reuse_children; `--launch pool|fork|spawn`), no shell; each in its own
//          process group, so a timeout kills the whole group, and Ctrl-C on the terminal reaches
//          only the supervisor; the worker sets PR_SET_PDEATHSIG(SIGKILL) and checks its parent
//          (ROTORSWEEP_SUPERVISOR_PID), so it dies with the supervisor.
//   slurm  (issue 6) Drive() drains queue.Next() into shards, writes and submits a job array whose
//          tasks run the worker command per run id, polls squeue and the run files (the truth),
//          and calls queue.Finished() per run as results appear; retries that come back from the
//          queue go into a further submission. slots() = the array throttle.
//   mpi    (issue 6) rank 0's Drive() hands runs to ranks by message; each rank spawns the worker
//          command as a child (a crash is a failed run, not a dead mpirun) and sends back the
//          report; only rank 0 writes the journal.
//
// The worker's exit status is classified by ClassifyWorkerExit (worker.h lists the codes).
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "campaigns/worker.h"

namespace rotorsweep::campaigns {

/// One attempt of one run.
struct RunTask {
  std::int64_t run_id = 0;
  int attempt = 1;  // 1, 2, ...
};

/// What came of one attempt.
struct RunReport {
  RunTask task;
  FailureKind failure = FailureKind::kNone;  // kNone / kPhysical: the run produced a result
  bool has_file = false;     // a run file was written (results and numerical failures)
  bool disk_full = false;    // infrastructure failure for lack of space: stop starting runs
  bool interrupted = false;  // stopped by the supervisor (second Ctrl-C): neither result nor failure
  std::string status;        // sim outcome word when known ("landed", "crashed", "diverged")
  std::string reason;        // one line for people
  double wall = 0;           // s, start to end of the attempt
  std::string worker;        // "host:pid"
  int exit_code = -1;        // when it exited
  int signal = 0;            // when a signal ended it
  std::filesystem::path log; // worker output (stdout + stderr), "" if none
  bool result() const { return failure == FailureKind::kNone || failure == FailureKind::kPhysical; }
};

/// How hard the supervisor has been asked to stop.
enum class StopLevel { kNone, kDrain /* start nothing new */, kNow /* kill running runs */ };

/// The supervisor's side, as an executor sees it.
class RunQueue {
 public:
  virtual ~RunQueue() = default;
  /// A run to start now, or nullopt if none is pending at the moment.
  virtual std::optional<RunTask> Next() = 0;
  /// True when no run is pending and none can come back (every outstanding run has been reported).
  virtual bool Drained() const = 0;
  virtual void Started(const RunTask& task, const std::string& worker) = 0;
  /// Every attempt is reported exactly once; the queue may hand the run out again (a retry).
  virtual void Finished(const RunReport& report) = 0;
  virtual StopLevel stop() const = 0;
  /// Called at least every 0.5 s while the executor waits (progress line, journal fsync).
  virtual void Tick(int running) = 0;
};

class Executor {
 public:
  virtual ~Executor() = default;
  virtual std::string name() const = 0;
  /// Runs executed at once (local workers, MPI ranks − 1, array throttle).
  virtual int slots() const = 0;
  /// Executes runs from `queue` until it is drained or a stop is requested, and returns with
  /// nothing in flight: every started attempt reported through queue.Finished().
  virtual void Drive(RunQueue& queue) = 0;
};

/// The worker command line, shared by every backend.
struct WorkerCommand {
  std::string executable;           // absolute path of rotorsweep
  std::filesystem::path out_dir;    // the campaign directory
  std::vector<std::string> Argv(const RunTask& task) const;  // {exe, "worker", OUT, id, "--attempt", k}
};

/// The report of an attempt from its wait status (waitpid). `timed_out`: the executor killed it
/// for the timeout; `stopped`: it killed it on a stop request. The last line of `log` starting
/// with kWorkerResultTag carries the worker's status and reason.
RunReport ClassifyWorkerExit(const RunTask& task, int wait_status, bool timed_out, bool stopped,
                             double wall, const std::filesystem::path& log);

/// The worker prints one line "rotorsweep-result {json}" on stdout as it ends.
inline constexpr const char* kWorkerResultTag = "rotorsweep-result ";

struct LocalExecutorOptions {
  WorkerCommand command;
  int workers = 1;           // >= 1
  double timeout = 0;        // s per attempt, > 0 (the campaign's execution.timeout)
  // How an attempt's process starts. Set: it is fork()ed from this (single-threaded) process and
  // calls run_in_child(task) — WorkerRun on the campaign already in memory — then _exit()s with
  // its WorkerExit code; the child is in its own process group, dies with its parent
  // (PR_SET_PDEATHSIG), has stdin on /dev/null and stdout + stderr on the run's log, exactly as a
  // spawned worker. It skips the exec, the dynamic loading and the campaign parse that dominate a
  // short run (docs/performance.md, "Campaign runner"). Empty: the worker command is posix_spawn'ed
  // (no shell) — what MPI ranks use, where fork() is unsafe.
  std::function<int(const RunTask&)> run_in_child;
  // With run_in_child: keep each forked process and hand it further runs (a pool of W workers,
  // tasks and results over a socket). A run's crash, abort or timeout still ends only that
  // process and that run (the pool forks a replacement); a run no longer starts in a fresh
  // address space, which is what removes the page faults of a new process from every run.
  bool reuse_children = false;
  // Several campaigns through one executor (SuperviseBatch): the run ids the queue hands out are
  // batch ids, and locate(id) gives the campaign directory the run belongs to and its run id there
  // (its log, its temporary run file, a spawned worker's command line). Empty: every run is
  // command.out_dir's, its id as it is.
  std::function<std::pair<std::filesystem::path, std::int64_t>(std::int64_t)> locate;
};

/// W worker processes kept busy (see above). Throws std::invalid_argument for workers < 1.
std::unique_ptr<Executor> MakeLocalExecutor(const LocalExecutorOptions& options);

/// Absolute path of the running executable (/proc/self/exe).
std::string SelfExecutable();

/// Cores available to this process (sched_getaffinity), >= 1.
int AvailableCores();

}  // namespace rotorsweep::campaigns
