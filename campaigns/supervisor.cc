// The supervisor: runs to do, retries, journal, progress, signals.
#include "campaigns/supervisor.h"

#include <signal.h>
#include <unistd.h>

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>
#include <memory>
#include <optional>
#include <set>

#include "campaigns/print_stderr.h"
#include "campaigns/layout/sha256.h"

namespace rotorsweep::campaigns {
namespace fs = std::filesystem;
namespace {

volatile sig_atomic_t g_interrupts = 0;

void OnInterrupt(int) {
  g_interrupts = g_interrupts + 1;
  if (g_interrupts == 1) {
    static const char kMsg[] =
        "\nrotorsweep: stopping: no new runs are started, running runs finish (Ctrl-C again to "
        "kill them)\n";
    (void)!::write(2, kMsg, sizeof kMsg - 1);
  }
}

std::string Clock(double seconds) {
  if (!(seconds >= 0) || seconds > 359999) return "--:--";
  const long s = std::lround(seconds);
  return s >= 3600 ? fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60)
                   : fmt::format("{:02d}:{:02d}", s / 60, s % 60);
}

}  // namespace

std::map<std::int64_t, int> LastAttempts(const fs::path& journal) {
  std::map<std::int64_t, int> last;
  for (const auto& e : ReadJournal(journal)) {
    if (!e.contains("run") || !e["run"].is_number_integer() || !e.contains("attempt") ||
        !e["attempt"].is_number_integer())
      continue;
    int& a = last[e["run"].get<std::int64_t>()];
    a = std::max(a, e["attempt"].get<int>());
  }
  return last;
}

std::string OutcomeLabel(const std::string& outcome) {
  if (outcome == "timeout") return "timed out";
  if (outcome == "crash") return "worker crashed";
  if (outcome == "numerical") return "numerical failure";
  if (outcome == "infrastructure") return "infrastructure failure";
  if (outcome == "final_time") return "reached final time";
  if (outcome == "envelope_exceeded") return "left the envelope";
  return outcome;
}

std::string ClosingLine(const CampaignTotals& totals, std::int64_t missing) {
  const std::int64_t finished = totals.results + totals.failed;
  // Most frequent outcome first; ties by name, so the line is the same for the same runs.
  std::vector<std::pair<std::string, std::int64_t>> outcomes(totals.by_outcome.begin(), totals.by_outcome.end());
  std::stable_sort(outcomes.begin(), outcomes.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string text = fmt::format("{} done", finished);
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    text += fmt::format("{}{} {}", i == 0 ? ": " : ", ", outcomes[i].second, OutcomeLabel(outcomes[i].first));
  if (missing > 0) text += fmt::format("; {} missing", missing);
  if (totals.already_done > 0) text += fmt::format("; {} done before", totals.already_done);
  return text;
}

namespace {

class CampaignQueue final : public RunQueue {
 public:
  CampaignQueue(const FrozenCampaign& frozen, Journal& journal, CampaignTotals& totals,
                std::deque<RunTask> to_run, int retries, std::set<std::string> retry_on,
                bool live, double plain_interval)
      : frozen_(frozen), journal_(journal), totals_(totals), pending_(std::move(to_run)),
        retries_(retries), retry_on_(std::move(retry_on)), live_(live),
        plain_interval_(plain_interval), start_(MonotonicSeconds()), last_plain_(start_) {
    for (const RunTask& t : pending_) first_attempt_[t.run_id] = t.attempt;
  }

  std::optional<RunTask> Next() override {
    if (pending_.empty() || stop() != StopLevel::kNone) return std::nullopt;
    RunTask t = pending_.front();
    pending_.pop_front();
    return t;
  }

  bool Drained() const override { return pending_.empty() && in_flight_.empty(); }

  void Started(const RunTask& task, const std::string& worker) override {
    in_flight_.insert(task.run_id);
    Write({{"event", "started"}, {"run", task.run_id}, {"attempt", task.attempt}, {"worker", worker}});
  }

  void Finished(const RunReport& r) override {
    in_flight_.erase(r.task.run_id);
    totals_.run_time_sum += r.wall;
    std::error_code ec;
    if (r.interrupted) {
      interrupted_runs_.push_back(r.task.run_id);
      return;
    }
    if (r.result()) {
      nlohmann::json e = {{"event", "finished"}, {"run", r.task.run_id}, {"attempt", r.task.attempt},
                          {"status", r.status}, {"wall", r.wall}, {"worker", r.worker}};
      if (r.failure == FailureKind::kPhysical) e["failure"] = "physical";
      AddChecksum(e, r.task.run_id);
      Write(std::move(e));
      ++totals_.results;
      ++totals_.by_outcome[r.status.empty() ? "result" : r.status];
      if (!r.log.empty()) fs::remove(r.log, ec);
      return;
    }
    nlohmann::json e = {{"event", "failed"}, {"run", r.task.run_id}, {"attempt", r.task.attempt},
                        {"failure", FailureName(r.failure)}, {"reason", r.reason},
                        {"wall", r.wall}, {"worker", r.worker}};
    if (!r.status.empty()) e["status"] = r.status;
    if (r.failure == FailureKind::kNumerical) AddChecksum(e, r.task.run_id);  // diverged: a file
    const bool left_a_file = e.contains("sha256");
    if (r.exit_code >= 0) e["exit_code"] = r.exit_code;
    if (r.signal) e["signal"] = r.signal;
    Write(std::move(e));
    if (r.disk_full) {
      // Every further run would fail the same way: stop cleanly; resume does the rest.
      if (!disk_full_) {
        PrintStderr("\nrotorsweep: no space left for run files ({}); stopping\n", r.reason);
      }
      disk_full_ = true;
      totals_.disk_full = true;
      missing_runs_.insert(r.task.run_id);
      return;
    }
    // execution.retries further attempts per session: attempts are numbered on across resumes
    // (Supervise), so this session's count starts at its first attempt of the run.
    const auto first = first_attempt_.find(r.task.run_id);
    const int this_session = r.task.attempt - (first == first_attempt_.end() ? 1 : first->second) + 1;
    const bool retry = retry_on_.count(FailureName(r.failure)) > 0 && this_session <= retries_;
    if (retry && stop() == StopLevel::kNone) {
      Write({{"event", "retried"}, {"run", r.task.run_id}, {"attempt", r.task.attempt + 1}});
      pending_.push_back({r.task.run_id, r.task.attempt + 1});
      return;
    }
    if (retry) {
      missing_runs_.insert(r.task.run_id);  // would have been retried: left for resume
      return;
    }
    ++totals_.failed;
    ++totals_.by_outcome[FailureName(r.failure)];
    if (left_a_file) ++totals_.failed_with_file;
  }

  StopLevel stop() const override {
    if (g_interrupts >= 2) return StopLevel::kNow;
    if (g_interrupts == 1 || disk_full_ || journal_failed_) return StopLevel::kDrain;
    return StopLevel::kNone;
  }

  void Tick(int running) override {
    journal_.SyncIfOlder(1.0);
    if (lock_) lock_->Heartbeat();  // the fallback lock file's heartbeat (no flock here)
    running_ = running;
    const double now = MonotonicSeconds();
    if (live_ || now - last_plain_ >= plain_interval_) {
      last_plain_ = now;
      PrintProgress(now, false);
    }
  }

  void PrintProgress(double now, bool final_line) const {
    const std::int64_t finished = totals_.results + totals_.failed;
    const double elapsed = std::max(now - start_, 1e-9);
    const double rate = finished / elapsed;
    const std::int64_t left = totals_.to_run - finished;
    const std::string text =
        final_line ? ClosingLine(totals_, static_cast<std::int64_t>(missing_runs_.size() + pending_.size() +
                                                                    interrupted_runs_.size()))
                   : fmt::format("{}/{} done, {} failed, {} running, {:.2f} runs/s, ETA {}",
                                 totals_.already_done + finished, totals_.runs, totals_.failed, running_, rate,
                                 rate > 0 ? Clock(static_cast<double>(left) / rate) : "--:--");
    if (live_) PrintStderr("\r\033[K{}{}", text, final_line ? "\n" : "");
    else PrintStderr("{}\n", text);
    std::fflush(stderr);
  }

  void set_lock(const DirectoryLock* lock) { lock_ = lock; }
  bool disk_full() const { return disk_full_; }
  bool journal_failed() const { return journal_failed_; }
  const std::vector<std::int64_t>& interrupted_runs() const { return interrupted_runs_; }
  std::int64_t leftover() const {
    return static_cast<std::int64_t>(pending_.size() + missing_runs_.size() + interrupted_runs_.size());
  }

  // The SHA-256 of the run's file as its attempt left it, so status and resume can tell a file
  // changed later (bit rot, a stray write) from the one the run wrote.
  void AddChecksum(nlohmann::json& e, std::int64_t run_id) const {
    std::error_code ec;
    const fs::path file = frozen_.RunPath(run_id);
    if (!fs::is_regular_file(fs::symlink_status(file, ec))) return;
    try {
      e["sha256"] = Sha256FileHex(file.string());
    } catch (const std::exception&) {
      // Unreadable right after it was written: the next scan finds it without a checksum.
    }
  }

  void Write(nlohmann::json e) {
    if (!journal_.Append(std::move(e)) && !journal_failed_) {
      journal_failed_ = true;
      PrintStderr("\nrotorsweep: cannot append to the journal ({}); stopping\n",
                 std::strerror(journal_.last_errno()));
    }
  }

 private:
  const FrozenCampaign& frozen_;
  Journal& journal_;
  CampaignTotals& totals_;
  std::deque<RunTask> pending_;
  int retries_;
  std::set<std::string> retry_on_;
  bool live_;
  double plain_interval_;
  double start_, last_plain_;
  std::set<std::int64_t> in_flight_;
  std::map<std::int64_t, int> first_attempt_;  // the attempt each run started this session with
  const DirectoryLock* lock_ = nullptr;
  int running_ = 0;
  bool disk_full_ = false;
  bool journal_failed_ = false;
  std::vector<std::int64_t> interrupted_runs_;
  std::set<std::int64_t> missing_runs_;
};

// SIGINT, SIGTERM and SIGHUP (the terminal closed, an ssh session dropped) all stop the campaign
// the same way, so the journal always ends with campaign_stopped.
struct SignalGuard {
  struct sigaction old_int{}, old_term{}, old_hup{};
  SignalGuard() {
    g_interrupts = 0;
    struct sigaction sa{};
    sa.sa_handler = OnInterrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: waits return EINTR
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    sigaction(SIGHUP, &sa, &old_hup);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    sigaction(SIGHUP, &old_hup, nullptr);
  }
};

}  // namespace

CampaignTotals Supervise(const FrozenCampaign& frozen, const CampaignSpec& spec,
                         const dispersions::RunPlan& plan, const SuperviseOptions& options) {
  if (options.backend != "local" && !options.make_executor) {
    throw std::invalid_argument(fmt::format(
        "--backend {}: not available in this build (local only; slurm and mpi: issue #6)",
        options.backend));
  }
  std::optional<DirectoryLock> own_lock;
  if (options.lock == nullptr) own_lock.emplace(frozen.dir);
  const ExecutionOptions& execution = spec.execution;
  CampaignTotals totals;
  totals.workers = options.workers > 0 ? options.workers : execution.workers;
  if (totals.workers <= 0) totals.workers = AvailableCores();

  std::vector<std::int64_t> ids;
  for (const auto& row : plan.rows) ids.push_back(row.run_id);
  const RunScan scan = ScanRuns(frozen, ids, /*discard=*/true);
  for (const auto& why : scan.discarded_invalid) {
    PrintStderr("rotorsweep: discarded runs/{}\n", why);
  }
  // Attempts are numbered on across sessions: a run's first attempt here is one more than any
  // attempt the journal has handed out for it (queued, retried, started, finished, failed). An
  // executor that finds a report of an older attempt (a Slurm fragment of an earlier session, a
  // requeued task's first execution) can then never take it for this session's attempt.
  const std::map<std::int64_t, int> last_attempt = LastAttempts(frozen.JournalPath());
  std::deque<RunTask> to_run;
  for (std::int64_t id : ids) {
    if (scan.done.count(id)) continue;
    const auto last = last_attempt.find(id);
    to_run.push_back({id, last == last_attempt.end() ? 1 : last->second + 1});
  }
  totals.runs = static_cast<std::int64_t>(ids.size());
  totals.already_done = static_cast<std::int64_t>(scan.done.size());
  totals.to_run = static_cast<std::int64_t>(to_run.size());

  Journal journal(frozen.JournalPath());
  const bool live = options.progress >= 0 ? options.progress == 1 : ::isatty(2) == 1;

  SignalGuard signals;
  const double t0 = MonotonicSeconds();
  CampaignQueue queue(frozen, journal, totals, to_run, execution.retries, execution.retry_on, live,
                      options.plain_interval);
  queue.set_lock(options.lock != nullptr ? options.lock : &*own_lock);
  {
    std::vector<nlohmann::json> events = options.events_before_start;
    events.push_back({{"event", "campaign_started"}, {"runs", totals.runs}, {"to_run", totals.to_run},
                      {"workers", totals.workers}, {"backend", options.backend},
                      {"resumed", options.resumed}, {"pid", ::getpid()}});
    for (const auto& t : to_run)
      events.push_back({{"event", "queued"}, {"run", t.run_id}, {"attempt", t.attempt}});
    if (!journal.AppendAll(std::move(events)) || !journal.Sync()) {
      throw StoreError(fmt::format("cannot write the journal {}: {}", frozen.JournalPath().string(),
                                   std::strerror(journal.last_errno())), false);
    }
  }
  if (totals.to_run > 0) {
    LocalExecutorOptions local;
    local.command.executable = options.executable.empty() ? SelfExecutable() : options.executable;
    local.command.out_dir = frozen.dir;
    local.workers = static_cast<int>(std::min<std::int64_t>(totals.workers, totals.to_run));
    local.timeout = execution.timeout;
    if (options.backend == "local" && options.launch != "spawn") {
      local.reuse_children = options.launch == "pool";
      local.run_in_child = [&frozen, &spec, &plan](const RunTask& task) {
        return WorkerRun(frozen, spec, plan, task.run_id, task.attempt);
      };
      std::vector<std::int64_t> ids;
      for (const auto& t : to_run) ids.push_back(t.run_id);
      WarmUpForkedRuns(frozen, spec, plan, ids);
    }
    std::unique_ptr<Executor> executor =
        options.backend == "local" ? MakeLocalExecutor(local) : options.make_executor(local);
    executor->Drive(queue);
    queue.PrintProgress(MonotonicSeconds(), true);
  }
  totals.wall = MonotonicSeconds() - t0;
  totals.interrupted = g_interrupts > 0;
  totals.missing = queue.leftover();
  const char* reason = totals.interrupted        ? "interrupted"
                       : queue.disk_full()       ? "disk_full"
                       : queue.journal_failed()  ? "journal_error"
                                                 : "complete";
  queue.Write({{"event", "campaign_stopped"}, {"reason", reason}, {"results", totals.results},
               {"failed", totals.failed}, {"missing", totals.missing}, {"wall", totals.wall},
               {"interrupted_runs", queue.interrupted_runs()}});
  journal.Sync();
  totals.exit_code = totals.interrupted                          ? 130
                     : (totals.failed > 0 || totals.missing > 0) ? 3
                                                                 : 0;
  return totals;
}

namespace {

// The runs of several CampaignQueues as one queue: batch id = offset of the job + run id.
class BatchQueue final : public RunQueue {
 public:
  BatchQueue(std::vector<CampaignQueue*> queues, std::vector<std::int64_t> offsets)
      : queues_(std::move(queues)), offsets_(std::move(offsets)) {}

  std::size_t Job(std::int64_t batch_id) const {
    const auto it = std::upper_bound(offsets_.begin(), offsets_.end(), batch_id);
    return static_cast<std::size_t>(it - offsets_.begin()) - 1;
  }
  RunTask Local(const RunTask& t) const { return {t.run_id - offsets_[Job(t.run_id)], t.attempt}; }

  std::optional<RunTask> Next() override {
    for (std::size_t j = 0; j < queues_.size(); ++j) {
      if (std::optional<RunTask> t = queues_[j]->Next()) return RunTask{t->run_id + offsets_[j], t->attempt};
    }
    return std::nullopt;
  }
  bool Drained() const override {
    return std::all_of(queues_.begin(), queues_.end(), [](const CampaignQueue* q) { return q->Drained(); });
  }
  void Started(const RunTask& task, const std::string& worker) override {
    queues_[Job(task.run_id)]->Started(Local(task), worker);
  }
  void Finished(const RunReport& report) override {
    RunReport local = report;
    local.task = Local(report.task);
    queues_[Job(report.task.run_id)]->Finished(local);
  }
  StopLevel stop() const override {
    StopLevel level = StopLevel::kNone;
    for (const CampaignQueue* q : queues_) level = std::max(level, q->stop());
    return level;
  }
  void Tick(int running) override {
    for (CampaignQueue* q : queues_) q->Tick(running);
  }

 private:
  std::vector<CampaignQueue*> queues_;
  std::vector<std::int64_t> offsets_;
};

}  // namespace

std::vector<CampaignTotals> SuperviseBatch(const std::vector<SuperviseJob>& jobs,
                                           const SuperviseOptions& options) {
  std::vector<CampaignTotals> all;
  if (jobs.empty()) return all;
  if (options.backend != "local") {
    for (const SuperviseJob& job : jobs) {
      SuperviseOptions one = options;
      one.lock = job.lock;
      one.resumed = job.resumed;
      one.events_before_start = job.events_before_start;
      all.push_back(Supervise(*job.frozen, *job.spec, *job.plan, one));
      if (all.back().interrupted) break;
    }
    return all;
  }
  std::vector<std::optional<DirectoryLock>> own_locks(jobs.size());
  std::vector<std::unique_ptr<Journal>> journals;
  std::vector<std::unique_ptr<CampaignQueue>> queues;
  std::vector<std::deque<RunTask>> to_run(jobs.size());
  all.resize(jobs.size());
  int workers = options.workers > 0 ? options.workers : jobs.front().spec->execution.workers;
  if (workers <= 0) workers = AvailableCores();
  const bool live = options.progress >= 0 ? options.progress == 1 : ::isatty(2) == 1;
  std::int64_t total_to_run = 0;
  SignalGuard signals;
  const double t0 = MonotonicSeconds();
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const SuperviseJob& job = jobs[j];
    if (job.lock == nullptr) own_locks[j].emplace(job.frozen->dir);
    CampaignTotals& totals = all[j];
    totals.workers = workers;
    std::vector<std::int64_t> ids;
    for (const auto& row : job.plan->rows) ids.push_back(row.run_id);
    const RunScan scan = ScanRuns(*job.frozen, ids, /*discard=*/true);
    for (const auto& why : scan.discarded_invalid) PrintStderr("rotorsweep: discarded runs/{}\n", why);
    for (std::int64_t id : ids)
      if (!scan.done.count(id)) to_run[j].push_back({id, 1});
    totals.runs = static_cast<std::int64_t>(ids.size());
    totals.already_done = static_cast<std::int64_t>(scan.done.size());
    totals.to_run = static_cast<std::int64_t>(to_run[j].size());
    total_to_run += totals.to_run;
    journals.push_back(std::make_unique<Journal>(job.frozen->JournalPath()));
    queues.push_back(std::make_unique<CampaignQueue>(*job.frozen, *journals.back(), totals, to_run[j],
                                                     job.spec->execution.retries,
                                                     job.spec->execution.retry_on, live,
                                                     options.plain_interval));
    std::vector<nlohmann::json> events = job.events_before_start;
    events.push_back({{"event", "campaign_started"}, {"runs", totals.runs}, {"to_run", totals.to_run},
                      {"workers", totals.workers}, {"backend", options.backend},
                      {"resumed", job.resumed}, {"pid", ::getpid()}});
    for (const auto& t : to_run[j]) events.push_back({{"event", "queued"}, {"run", t.run_id}});
    if (!journals.back()->AppendAll(std::move(events)) || !journals.back()->Sync()) {
      throw StoreError(fmt::format("cannot write the journal {}: {}", job.frozen->JournalPath().string(),
                                   std::strerror(journals.back()->last_errno())), false);
    }
  }
  std::vector<std::int64_t> offsets;
  std::int64_t next = 0;
  for (const SuperviseJob& job : jobs) {
    offsets.push_back(next);
    next += static_cast<std::int64_t>(job.plan->rows.size());
  }
  if (total_to_run > 0) {
    std::vector<CampaignQueue*> raw;
    for (auto& q : queues) raw.push_back(q.get());
    BatchQueue batch(raw, offsets);
    LocalExecutorOptions local;
    local.command.executable = options.executable.empty() ? SelfExecutable() : options.executable;
    local.command.out_dir = jobs.front().frozen->dir;
    local.workers = static_cast<int>(std::min<std::int64_t>(workers, total_to_run));
    local.timeout = jobs.front().spec->execution.timeout;
    local.locate = [&jobs, &batch](std::int64_t id) {
      const std::size_t j = batch.Job(id);
      return std::pair{jobs[j].frozen->dir, batch.Local({id, 1}).run_id};
    };
    if (options.launch != "spawn") {
      local.reuse_children = options.launch == "pool";
      local.run_in_child = [&jobs, &batch](const RunTask& task) {
        const SuperviseJob& job = jobs[batch.Job(task.run_id)];
        return WorkerRun(*job.frozen, *job.spec, *job.plan, batch.Local(task).run_id, task.attempt);
      };
      for (std::size_t j = 0; j < jobs.size(); ++j) {
        if (to_run[j].empty()) continue;
        WarmUpForkedRuns(*jobs[j].frozen, *jobs[j].spec, *jobs[j].plan, {to_run[j].front().run_id});
        break;
      }
    }
    MakeLocalExecutor(local)->Drive(batch);
    for (std::size_t j = 0; j < jobs.size(); ++j)
      if (all[j].to_run > 0) queues[j]->PrintProgress(MonotonicSeconds(), true);
  }
  const double wall = MonotonicSeconds() - t0;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    CampaignTotals& totals = all[j];
    CampaignQueue& queue = *queues[j];
    totals.wall = wall;
    totals.interrupted = g_interrupts > 0;
    totals.missing = queue.leftover();
    const char* reason = totals.interrupted        ? "interrupted"
                         : queue.disk_full()       ? "disk_full"
                         : queue.journal_failed()  ? "journal_error"
                                                   : "complete";
    queue.Write({{"event", "campaign_stopped"}, {"reason", reason}, {"results", totals.results},
                 {"failed", totals.failed}, {"missing", totals.missing}, {"wall", totals.wall},
                 {"interrupted_runs", queue.interrupted_runs()}});
    journals[j]->Sync();
    totals.exit_code = totals.interrupted                          ? 130
                       : (totals.failed > 0 || totals.missing > 0) ? 3
                                                                   : 0;
  }
  return all;
}

}  // namespace rotorsweep::campaigns
