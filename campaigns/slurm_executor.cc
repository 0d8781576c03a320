// The Slurm executor: batch scripts, sbatch/squeue/scancel, fragment journals.
#include "campaigns/slurm_executor.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/core.h>

#include <algorithm>
#include <csignal>
#include <deque>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "campaigns/layout/atomic_file.h"
#include "campaigns/print_stderr.h"
#include "campaigns/store.h"
#include "campaigns/worker.h"
#include "core/config/trim.h"

extern char** environ;

namespace rotorsweep::campaigns {
namespace fs = std::filesystem;
namespace {

struct ProgramResult {
  int rc = -1;
  std::string out, err;
};

// Runs a program found on PATH, without a shell, and collects its output.
ProgramResult RunProgram(const std::vector<std::string>& args) {
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  ProgramResult result;
  if (rc != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    throw std::runtime_error(fmt::format("cannot run {}: {} (is Slurm installed and on PATH?)",
                                         args[0], std::strerror(rc)));
  }
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  int open_fds = 2;
  char buffer[4096];
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[k].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[k]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::string Trim(const std::string& s) { return std::string(config::Trim(s)); }

// Single-quoted for bash.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Batch scripts and tables through the layout library's atomic writer (fsync'd, O_EXCL|O_NOFOLLOW).
void WriteSlurmFile(const fs::path& path, const std::string& text, bool executable) {
  WriteFileAtomically(path, text, executable ? 0755 : 0644);
}

void AppendLine(const fs::path& path, const nlohmann::json& j) {
  const std::string line = j.dump() + "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open {}: {}", path.string(), std::strerror(errno)));
  const ssize_t n = ::write(fd, line.data(), line.size());
  ::close(fd);
  if (n != static_cast<ssize_t>(line.size()))
    throw std::runtime_error(fmt::format("cannot append to {}", path.string()));
}

// "0-4,8-9%2" / "7" / "N/A" -> task indices.
std::vector<int> ParseTaskRange(const std::string& text) {
  std::vector<int> ids;
  std::string body = text.substr(0, text.find('%'));
  if (!body.empty() && body.front() == '[') body.erase(0, 1);
  if (!body.empty() && body.back() == ']') body.pop_back();
  std::stringstream parts(body);
  std::string part;
  while (std::getline(parts, part, ',')) {
    const auto dash = part.find('-');
    try {
      if (dash == std::string::npos) {
        ids.push_back(std::stoi(part));
      } else {
        const int a = std::stoi(part.substr(0, dash)), b = std::stoi(part.substr(dash + 1));
        for (int k = a; k <= b; ++k) ids.push_back(k);
      }
    } catch (const std::exception&) {
      // "N/A" (not an array task) or an unknown form: nothing to add
    }
  }
  return ids;
}

struct QueueEntry {
  std::string job;  // array job id
  int task = -1;    // array task index
  bool running = false;
};

// The campaign's array tasks in the queue (by job name). nullopt if squeue failed.
std::optional<std::vector<QueueEntry>> ListQueue(const std::string& job_name, std::string* error) {
  ProgramResult r;
  try {
    r = RunProgram({"squeue", "-h", "-n", job_name, "-o", "%F|%K|%T"});
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return std::nullopt;
  }
  if (r.rc != 0) {
    if (error) *error = Trim(r.err);
    return std::nullopt;
  }
  std::vector<QueueEntry> entries;
  std::stringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    const auto a = line.find('|'), b = line.rfind('|');
    if (a == std::string::npos || a == b) continue;
    const std::string job = line.substr(0, a), range = line.substr(a + 1, b - a - 1);
    const std::string state = line.substr(b + 1);
    const bool running = state == "RUNNING" || state == "COMPLETING" || state == "CONFIGURING";
    for (int task : ParseTaskRange(range)) entries.push_back({job, task, running});
  }
  return entries;
}

std::string JobName(const std::string& hash) { return "rs-" + hash.substr(0, 12); }

std::string SbatchLines(const SlurmOptions& o) {
  std::string s;
  if (!o.partition.empty()) s += fmt::format("#SBATCH --partition={}\n", o.partition);
  if (!o.account.empty()) s += fmt::format("#SBATCH --account={}\n", o.account);
  if (!o.time.empty()) s += fmt::format("#SBATCH --time={}\n", o.time);
  if (!o.mem.empty()) s += fmt::format("#SBATCH --mem={}\n", o.mem);
  for (const auto& e : o.extra) s += fmt::format("#SBATCH {}\n", e);
  return s;
}

// The parsable sbatch answer "JOBID[;CLUSTER]".
std::string Submit(const std::vector<std::string>& args) {
  const ProgramResult r = RunProgram(args);
  std::string id = Trim(r.out);
  id = id.substr(0, id.find(';'));
  if (r.rc != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    std::string command;
    for (const auto& a : args) command += (command.empty() ? "" : " ") + a;
    throw std::runtime_error(fmt::format("`{}` failed (exit {}): {}", command, r.rc,
                                         Trim(r.err.empty() ? r.out : r.err)));
  }
  return id;
}

// The report of an attempt whose run file is complete (CompletedRunStatus): a result, or a
// numerical failure when the file holds status diverged — what the worker's exit would have said.
RunReport ReportFromFile(const RunTask& task, const std::string& status, const std::string& why) {
  RunReport r;
  r.task = task;
  r.has_file = true;
  r.status = status;
  r.exit_code = status == "diverged" ? kWorkerNumerical : kWorkerResult;
  r.failure = status == "diverged"                                  ? FailureKind::kNumerical
              : status == "crashed" || status == "envelope_exceeded" ? FailureKind::kPhysical
                                                                     : FailureKind::kNone;
  r.reason = why;
  return r;
}

constexpr const char* kConsumedName = "consumed.json";  // OUT/slurm/: fragment -> bytes journaled

class SlurmExecutor final : public Executor {
 public:
  explicit SlurmExecutor(SlurmExecutorOptions options) : o_(std::move(options)) {
    const std::vector<std::string> errors = o_.slurm.Validate();
    if (!errors.empty()) {
      std::string text;
      for (const auto& e : errors) text += (text.empty() ? "" : "; ") + e;
      throw std::invalid_argument("slurm executor: " + text);
    }
    if (o_.campaign_hash.size() < 12) throw std::invalid_argument("slurm executor: campaign hash missing");
    dir_ = o_.command.out_dir / "slurm";
    job_name_ = JobName(o_.campaign_hash);
    CheckSlurmQueueIdle(o_.command.out_dir, o_.campaign_hash);
    max_array_ = o_.slurm.max_array_size > 0 ? o_.slurm.max_array_size : QueryMaxArraySize();
    for (const char* sub : {"", "journal", "logs"}) fs::create_directories(dir_ / sub);
    if (!fs::exists(dir_ / "options.json"))
      WriteSlurmFile(dir_ / "options.json", o_.slurm.ToJson().dump(2) + "\n", false);
    for (const auto& line : ReadJournal(dir_ / "jobs.jsonl"))
      next_index_ = std::max(next_index_, line.value("index", 0) + 1);
    next_index_ = std::max(next_index_, 1);
    LoadConsumed();
  }

  std::string name() const override { return "slurm"; }
  int slots() const override { return o_.slurm.max_running > 0 ? o_.slurm.max_running : 0; }

  void Drive(RunQueue& queue) override {
    std::vector<RunTask> batch;
    double batch_since = 0;
    double last_poll = -1e9, last_tick = 0;
    bool cancelled_pending = false, cancelled_all = false;
    for (;;) {
      const StopLevel stop = queue.stop();
      if (stop == StopLevel::kNow && !cancelled_all) {
        Cancel(false);
        cancelled_all = cancelled_pending = true;
      } else if (stop == StopLevel::kDrain && !cancelled_pending) {
        Cancel(true);
        cancelled_pending = true;
      }
      const double now = MonotonicSeconds();
      if (stop == StopLevel::kNone) {
        while (const std::optional<RunTask> t = queue.Next()) {
          if (batch.empty()) batch_since = now;
          batch.push_back(*t);
        }
        // The first round goes at once; retries are gathered for a few seconds into one array.
        if (!batch.empty() && (outstanding_.empty() || now - batch_since >= 5.0)) {
          SubmitRound(batch);
          batch.clear();
          last_poll = -1e9;
        }
      } else {
        batch.clear();  // never submitted: the supervisor keeps them missing (resume does them)
      }
      ReadFragments(queue);
      if (!outstanding_.empty() && now - last_poll >= o_.slurm.poll) {
        last_poll = now;
        CheckQueue(queue);
      }
      if (outstanding_.empty() && batch.empty() && (stop != StopLevel::kNone || queue.Drained())) break;
      if (now - last_tick >= 0.5) {
        last_tick = now;
        queue.Tick(Running());
      }
      if (consumed_dirty_ && now - last_save_ >= 2.0) SaveConsumed(now);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    SaveConsumed(MonotonicSeconds());
    WaitForArraysToLeave();
  }

 private:
  struct Outstanding {
    RunTask task;
    std::string job;
    int array_task = -1;
    bool started = false;
    bool cancelled = false;  // an execution of its task reported it cancelled (scancel, requeue)
    double vanished = -1;    // steady time it was first seen gone from the queue
  };

  // Every run is reported, but a task may still be exiting (COMPLETING): the executor returns once
  // its arrays have left the queue (up to 60 s), so that the next batch of the same process
  // (`run --until-decided`, CheckSlurmQueueIdle) does not find them and refuse to run twice.
  void WaitForArraysToLeave() {
    if (submitted_.empty()) return;
    const double deadline = MonotonicSeconds() + 60.0;
    while (MonotonicSeconds() < deadline) {
      const auto entries = ListQueue(job_name_, nullptr);
      if (!entries) return;
      const bool any = std::any_of(entries->begin(), entries->end(),
                                   [&](const QueueEntry& q) { return submitted_.count(q.job) > 0; });
      if (!any) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }

  int outstanding_runs(const std::string& job) const {
    int n = 0;
    for (const auto& [id, e] : outstanding_) n += e.job == job ? 1 : 0;
    return n;
  }

  int Running() const {
    int n = 0;
    for (const auto& [id, e] : outstanding_) n += e.started ? 1 : 0;
    return n;
  }

  void SubmitRound(const std::vector<RunTask>& tasks) {
    const std::vector<std::vector<RunTask>> shards = ShardTasks(tasks, o_.slurm.runs_per_task);
    const std::vector<int> sizes = SplitArray(static_cast<int>(shards.size()), max_array_);
    std::vector<std::string> arrays;
    std::size_t first = 0;
    for (int size : sizes) {
      const int index = next_index_++;
      const std::string stem = fmt::format("array-{:03d}", index);
      std::string table;
      for (int k = 0; k < size; ++k) {
        std::string line;
        for (const auto& t : shards[first + static_cast<std::size_t>(k)])
          line += fmt::format("{}{}:{}", line.empty() ? "" : " ", t.run_id, t.attempt);
        table += line + "\n";
      }
      WriteSlurmFile(dir_ / (stem + ".runs"), table, false);
      const std::string array_arg = fmt::format(
          "0-{}{}", size - 1, o_.slurm.max_running > 0 ? fmt::format("%{}", o_.slurm.max_running) : "");
      const fs::path script = dir_ / (stem + ".sh");
      WriteSlurmFile(script, ArrayScript(stem, size, array_arg), true);
      const std::string job = Submit({"sbatch", "--parsable", "--array=" + array_arg, script.string()});
      AppendLine(dir_ / "jobs.jsonl", {{"kind", "array"}, {"index", index}, {"job", job},
                                       {"script", script.string()}, {"tasks", size},
                                       {"runs", [&] {
                                          std::size_t n = 0;
                                          for (int k = 0; k < size; ++k) n += shards[first + static_cast<std::size_t>(k)].size();
                                          return n;
                                        }()},
                                       {"time", UnixNow()}});
      for (int k = 0; k < size; ++k) {
        for (const auto& t : shards[first + static_cast<std::size_t>(k)]) {
          Outstanding e;
          e.task = t;
          e.job = job;
          e.array_task = k;
          outstanding_[t.run_id] = e;
        }
      }
      arrays.push_back(job);
      submitted_.insert(job);
      PrintStderr("rotorsweep: submitted array {} (--array={}, {} run{}): {}\n", job, array_arg,
                 outstanding_runs(job), outstanding_runs(job) == 1 ? "" : "s", script.string());
      first += static_cast<std::size_t>(size);
    }
    SubmitReduce(arrays);
  }

  void SubmitReduce(const std::vector<std::string>& arrays) {
    const int index = next_index_++;
    const fs::path script = dir_ / fmt::format("reduce-{:03d}.sh", index);
    std::string dependency = "afterany";
    for (const auto& a : arrays) dependency += ":" + a;
    const std::string text = fmt::format(
        "#!/bin/bash\n"
        "# rotorsweep campaign {hash}: reduce after arrays {arrays} (afterany: reduce judges\n"
        "# completeness itself). Submitted as\n"
        "#   sbatch --parsable --dependency={dep} {script}\n"
        "#SBATCH --job-name={name}-reduce\n"
        "#SBATCH --output={logs}/reduce-%j.out\n"
        "#SBATCH --ntasks=1\n"
        "{lines}"
        "unset ROTORSWEEP_SUPERVISOR_PID\n"
        "exec {exe} reduce {out}\n",
        fmt::arg("hash", o_.campaign_hash.substr(0, 12)), fmt::arg("arrays", dependency.substr(9)),
        fmt::arg("dep", dependency), fmt::arg("script", script.string()), fmt::arg("name", job_name_),
        fmt::arg("logs", (dir_ / "logs").string()), fmt::arg("lines", SbatchLines(o_.slurm)),
        fmt::arg("exe", Quote(o_.command.executable)), fmt::arg("out", Quote(o_.command.out_dir.string())));
    WriteSlurmFile(script, text, true);
    const std::string job = Submit({"sbatch", "--parsable", "--dependency=" + dependency, script.string()});
    AppendLine(dir_ / "jobs.jsonl", {{"kind", "reduce"}, {"index", index}, {"job", job},
                                     {"script", script.string()}, {"after", arrays}, {"time", UnixNow()}});
    PrintStderr("rotorsweep: submitted reduce job {} (after {})\n", job, dependency.substr(9));
  }

  std::string ArrayScript(const std::string& stem, int size, const std::string& array_arg) const {
    return fmt::format(
        R"(#!/bin/bash
# rotorsweep campaign {hash}, {stem}: {size} array task{s} of up to {rpt} run{rs} each.
# Written by `rotorsweep run --backend slurm`, submitted as
#   sbatch --parsable --array={array} {script}
# Task k works the "run:attempt" items on line k+1 of {stem}.runs, one after another, in one
# `rotorsweep slurm-task` process: a pool worker forked from it runs them as the local executor's
# pool does (own process group, per-run timeout). Run files are written to a temporary name and
# renamed, so running a task again yields the same files; `rotorsweep resume OUT` resubmits only
# runs without a valid file. Events go to one journal fragment per task execution (one writer).
#SBATCH --job-name={name}
#SBATCH --output={logs}/%A_%a.out
#SBATCH --open-mode=append
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
{lines}set -u
LC_NUMERIC=C
out={out}
exe={exe}
timeout_s={timeout}
task=${{SLURM_ARRAY_TASK_ID:?run this script as an array job: sbatch --array=...}}
job=${{SLURM_ARRAY_JOB_ID:?run this script as an array job: sbatch --array=...}}
host=${{HOSTNAME:-$(hostname)}}
host=${{host%%.*}}
fragment="$out/slurm/journal/${{job}}_${{task}}.${{host}}.$$.jsonl"
unset ROTORSWEEP_SUPERVISOR_PID
items=$(sed -n "$((task + 1))p" "$out/slurm/{stem}.runs")
exec "$exe" slurm-task "$out" --items "$items" --fragment "$fragment" --host "$host" \
  --task "${{job}}_${{task}}" --timeout "$timeout_s"
)",
        fmt::arg("hash", o_.campaign_hash.substr(0, 12)), fmt::arg("stem", stem), fmt::arg("size", size),
        fmt::arg("s", size == 1 ? "" : "s"), fmt::arg("rpt", o_.slurm.runs_per_task),
        fmt::arg("rs", o_.slurm.runs_per_task == 1 ? "" : "s"), fmt::arg("array", array_arg),
        fmt::arg("script", (dir_ / (stem + ".sh")).string()), fmt::arg("name", job_name_),
        fmt::arg("logs", (dir_ / "logs").string()), fmt::arg("lines", SbatchLines(o_.slurm)),
        fmt::arg("out", Quote(o_.command.out_dir.string())), fmt::arg("exe", Quote(o_.command.executable)),
        fmt::arg("timeout", std::max(1L, std::lround(o_.timeout))));
  }

  // The bytes of each fragment already consumed (journaled) by this or an earlier supervisor of
  // the campaign (OUT/slurm/consumed.json), so each fragment line is turned into journal events
  // once: a resumed supervisor starts after them instead of reading every old attempt again.
  void LoadConsumed() {
    std::ifstream in(dir_ / kConsumedName, std::ios::binary);
    if (!in) return;
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_object()) return;
    for (const auto& [name, offset] : j.items())
      if (offset.is_number_unsigned()) offsets_[name] = offset.get<std::size_t>();
  }

  void SaveConsumed(double now) {
    if (!consumed_dirty_) return;
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [name, offset] : offsets_)
      if (offset > 0) j[name] = offset;
    try {
      WriteSlurmFile(dir_ / kConsumedName, j.dump() + "\n", false);
      consumed_dirty_ = false;
    } catch (const std::exception& e) {
      if (!warned_consumed_) PrintStderr("\nrotorsweep: cannot record the fragments read: {}\n", e.what());
      warned_consumed_ = true;
    }
    last_save_ = now;
  }

  // New whole lines of every fragment (a fragment whose size has not grown is not opened).
  void ReadFragments(RunQueue& queue) {
    std::error_code ec;
    for (fs::directory_iterator it(dir_ / "journal", ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path path = it->path();
      if (path.extension() != ".jsonl") continue;
      std::size_t& offset = offsets_[path.filename().string()];
      std::error_code size_ec;
      const std::uintmax_t size = fs::file_size(path, size_ec);
      if (size_ec || size <= offset) continue;
      std::ifstream in(path, std::ios::binary);
      in.seekg(static_cast<std::streamoff>(offset));
      std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::size_t begin = 0;
      for (std::size_t nl; (nl = text.find('\n', begin)) != std::string::npos; begin = nl + 1) {
        nlohmann::json e = nlohmann::json::parse(text.substr(begin, nl - begin), nullptr, false);
        if (e.is_object()) OnEvent(queue, e);
      }
      offset += begin;  // a torn last line is read again once complete
      if (begin > 0) consumed_dirty_ = true;
    }
  }

  void OnEvent(RunQueue& queue, const nlohmann::json& e) {
    const std::int64_t run = e.value("run", std::int64_t{-1});
    const int attempt = e.value("attempt", 0);
    auto it = outstanding_.find(run);
    if (it == outstanding_.end() || it->second.task.attempt != attempt) return;  // done or foreign
    Outstanding& o = it->second;
    const std::string worker = fmt::format("{}:slurm {}", e.value("host", "?"), e.value("task", "?"));
    if (!o.started) {
      o.started = true;
      queue.Started(o.task, worker);
    }
    if (e.value("event", "") != "ended") return;
    if (e.value("skipped", 0) != 0) {
      // The task found the run's file complete (a requeued task's second execution, or a run
      // done by hand): the file decides, checked here again.
      if (const auto status = CompletedRunStatus(o_.command.out_dir, o_.campaign_hash, run)) {
        RunReport report = ReportFromFile(o.task, *status, "its file was complete already");
        report.worker = worker;
        outstanding_.erase(it);
        queue.Finished(report);
      }
      return;  // otherwise: left to the queue check (lost, for resume)
    }
    const int rc = e.value("rc", -1);
    const bool timed_out = e.value("timed_out", 0) != 0;
    const bool cancelled = e.value("cancelled", 0) != 0;
    if (cancelled && queue.stop() != StopLevel::kNow) {
      // One execution of the task was stopped (scancel, time limit, `scontrol requeue`, a
      // preemption): not the attempt's end while the task may run again. A requeued task reports
      // the same attempt from its next execution; a task that has left the queue is judged by the
      // queue check (its file, else lost and left for resume).
      o.cancelled = true;
      return;
    }
    int status = (rc & 0xff) << 8;                        // exited with rc
    if (timed_out || cancelled) status = SIGKILL;         // ended by timeout(1) or scancel
    else if (rc > 128 && rc < 128 + 65) status = rc - 128;  // ended by a signal (bash: 128 + N)
    const double wall = e.value("t1", 0.0) - e.value("t0", 0.0);
    RunReport report = ClassifyWorkerExit(o.task, status, timed_out, cancelled, wall,
                                          o_.command.out_dir / "logs" / LogFileName(run));
    report.worker = worker;
    if (!report.has_file) RemoveTemporaries(run);
    outstanding_.erase(it);
    queue.Finished(report);
  }

  void RemoveTemporaries(std::int64_t run) {
    const std::string prefix = RunFileName(run) + ".tmp.";
    std::error_code ec;
    for (fs::directory_iterator it(o_.command.out_dir / "runs", ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.compare(0, prefix.size(), prefix) == 0) fs::remove(it->path(), ec);
    }
  }

  // squeue: tasks that left the queue without reporting their runs are lost after a grace time.
  void CheckQueue(RunQueue& queue) {
    std::string error;
    const auto entries = ListQueue(job_name_, &error);
    if (!entries) {
      if (!warned_) PrintStderr("\nrotorsweep: squeue failed ({}); retrying\n", error);
      warned_ = true;
      return;
    }
    std::set<std::pair<std::string, int>> alive;
    for (const auto& q : *entries) alive.insert({q.job, q.task});
    ReadFragments(queue);  // what finished before it left the queue
    const double now = MonotonicSeconds();
    std::vector<std::int64_t> lost;
    for (auto& [run, o] : outstanding_) {
      if (alive.count({o.job, o.array_task})) {
        o.vanished = -1;
      } else if (o.vanished < 0) {
        o.vanished = now;
      } else if (now - o.vanished >= o_.slurm.lost_grace) {
        lost.push_back(run);
      }
    }
    for (std::int64_t run : lost) {
      Outstanding o = outstanding_.at(run);
      outstanding_.erase(run);
      if (const auto status = CompletedRunStatus(o_.command.out_dir, o_.campaign_hash, run)) {
        // Its task left without reporting it, but the run file is complete: the file decides.
        RunReport done = ReportFromFile(o.task, *status, "its file is complete (its task left without reporting it)");
        done.worker = fmt::format("slurm {}_{}", o.job, o.array_task);
        if (!o.started) queue.Started(o.task, done.worker);
        queue.Finished(done);
        continue;
      }
      RunReport r;
      r.task = o.task;
      r.interrupted = true;
      r.failure = FailureKind::kInfrastructure;
      r.reason = o.cancelled
                     ? fmt::format("array task {}_{} was stopped while it ran (scancel, time limit or "
                                   "preemption) and left the queue; resume does it", o.job, o.array_task)
                     : fmt::format("array task {}_{} left the queue without running it (scancel, time "
                                   "limit or node failure); resume does it", o.job, o.array_task);
      r.worker = fmt::format("slurm {}_{}", o.job, o.array_task);
      if (!o.started) queue.Started(o.task, r.worker);
      queue.Finished(r);
      ++lost_now_;
    }
    if (lost_now_ > 0) {
      PrintStderr("\nrotorsweep: {} run{} lost with their array tasks (left for resume)\n",
                 lost_now_, lost_now_ == 1 ? "" : "s");
      lost_now_ = 0;
    }
  }

  // scancel the campaign's arrays (only their pending tasks when `pending_only`).
  void Cancel(bool pending_only) {
    std::set<std::string> jobs;
    for (const auto& [run, o] : outstanding_) jobs.insert(o.job);
    if (jobs.empty()) return;
    std::vector<std::string> args = {"scancel"};
    if (pending_only) args.push_back("--state=PENDING");
    for (const auto& j : jobs) args.push_back(j);
    try {
      const ProgramResult r = RunProgram(args);
      if (r.rc != 0) PrintStderr("\nrotorsweep: scancel failed: {}\n", Trim(r.err));
    } catch (const std::exception& e) {
      PrintStderr("\nrotorsweep: {}\n", e.what());
    }
  }

  SlurmExecutorOptions o_;
  fs::path dir_;
  std::string job_name_;
  int max_array_ = 1001;
  int next_index_ = 1;
  std::map<std::int64_t, Outstanding> outstanding_;
  std::map<std::string, std::size_t> offsets_;  // fragment name -> bytes consumed
  bool consumed_dirty_ = false, warned_consumed_ = false;
  double last_save_ = 0;
  std::size_t lost_now_ = 0;
  std::set<std::string> submitted_;  // array jobs this executor submitted
  bool warned_ = false;
};

}  // namespace

namespace {

// Whether every character of `s` is in `allowed` (and s is not empty).
bool OnlyOf(const std::string& s, const char* allowed) {
  return !s.empty() && s.find_first_not_of(allowed) == std::string::npos;
}

constexpr const char* kNameChars =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-";

// Slurm's time syntax (sbatch(1) --time): "minutes", "minutes:seconds", "hours:minutes:seconds",
// "days-hours", "days-hours:minutes", "days-hours:minutes:seconds", or UNLIMITED / INFINITE.
bool SlurmTime(const std::string& t) {
  if (t == "UNLIMITED" || t == "INFINITE" || t == "unlimited" || t == "infinite") return true;
  if (!OnlyOf(t, "0123456789:-")) return false;
  const auto dash = t.find('-');
  if (dash != std::string::npos && (t.find('-', dash + 1) != std::string::npos || dash == 0)) return false;
  const std::string clock = dash == std::string::npos ? t : t.substr(dash + 1);
  if (clock.empty() || clock.front() == ':' || clock.back() == ':' ||
      clock.find("::") != std::string::npos) {
    return false;
  }
  const auto colons = std::count(clock.begin(), clock.end(), ':');
  return colons <= 2;
}

// Slurm's memory syntax (sbatch(1) --mem): a whole number with an optional K, M, G or T suffix.
bool SlurmMemory(const std::string& m) {
  if (m.empty()) return false;
  const std::size_t digits = m.find_first_not_of("0123456789");
  if (digits == 0) return false;
  if (digits == std::string::npos) return true;
  return digits + 1 == m.size() && std::string("KMGTkmgt").find(m[digits]) != std::string::npos;
}

}  // namespace

std::vector<std::string> SlurmOptions::Validate() const {
  std::vector<std::string> errors;
  // Each value becomes part of an #SBATCH line of a batch script: only Slurm's own syntax passes,
  // so no newline, quote or shell character can reach the script.
  if (!partition.empty() && !OnlyOf(partition, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.,-"))
    errors.push_back(fmt::format("partition '{}': must be Slurm partition names (letters, digits, "
                                 "'_', '.', '-', comma-separated)", partition));
  if (!account.empty() && !OnlyOf(account, kNameChars))
    errors.push_back(fmt::format("account '{}': must be a Slurm account name (letters, digits, '_', "
                                 "'.', '-')", account));
  if (!time.empty() && !SlurmTime(time))
    errors.push_back(fmt::format("time '{}': must be Slurm's time syntax (minutes, M:S, H:M:S, D-H, "
                                 "D-H:M, D-H:M:S)", time));
  if (!mem.empty() && !SlurmMemory(mem))
    errors.push_back(fmt::format("mem '{}': must be Slurm's memory syntax (a whole number with an "
                                 "optional K, M, G or T suffix, e.g. 2G)", mem));
  if (runs_per_task < 1) errors.push_back(fmt::format("runs_per_task = {}: must be >= 1", runs_per_task));
  if (max_running < 0) errors.push_back(fmt::format("max_running = {}: must be >= 0", max_running));
  if (!(poll > 0)) errors.push_back(fmt::format("poll = {}: must be > 0 s", poll));
  if (!(lost_grace >= 0)) errors.push_back(fmt::format("lost_grace = {}: must be >= 0 s", lost_grace));
  if (max_array_size < 0) errors.push_back(fmt::format("max_array_size = {}: must be >= 0", max_array_size));
  for (const auto& e : extra) {
    if (e.empty() || e[0] != '-') errors.push_back(fmt::format("extra argument '{}': must start with '-'", e));
    else if (!OnlyOf(e, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.,:=+%@/-"))
      errors.push_back(fmt::format("extra argument '{}': only letters, digits and _ . , : = + % @ / - "
                                   "may appear (no blanks, quotes or shell characters)", e));
    if (e.rfind("--array", 0) == 0 || e.rfind("--dependency", 0) == 0)
      errors.push_back(fmt::format("extra argument '{}': set by rotorsweep itself", e));
  }
  return errors;
}

nlohmann::json SlurmOptions::ToJson() const {
  return {{"partition", partition}, {"account", account}, {"time", time}, {"mem", mem},
          {"runs_per_task", runs_per_task}, {"max_running", max_running}, {"extra", extra}};
}

SlurmOptions SlurmOptions::FromJson(const nlohmann::json& j) {
  SlurmOptions o;
  o.partition = j.value("partition", "");
  o.account = j.value("account", "");
  o.time = j.value("time", "");
  o.mem = j.value("mem", "");
  o.runs_per_task = j.value("runs_per_task", 10);
  o.max_running = j.value("max_running", 0);
  o.extra = j.value("extra", std::vector<std::string>{});
  return o;
}

namespace {

volatile std::sig_atomic_t g_task_stop = 0;

// The runs of one array task, handed to a local pool executor; every attempt's start and end
// go to the task's journal fragment (whole-line O_APPEND writes) for the supervisor to read.
class FragmentQueue final : public RunQueue {
 public:
  FragmentQueue(const SlurmTaskOptions& o, int fd, std::string hash)
      : o_(o), fd_(fd), hash_(std::move(hash)), pending_(o.items.begin(), o.items.end()) {}
  std::optional<RunTask> Next() override {
    while (!pending_.empty() && !g_task_stop) {
      RunTask t = pending_.front();
      pending_.pop_front();
      // A run whose file is complete is not flown again (a requeued task's second execution,
      // a task resubmitted by hand): the file, not this task's item list, says it is done.
      if (const auto status = CompletedRunStatus(o_.out_dir, hash_, t.run_id)) {
        const double now = UnixNow();
        Append({{"event", "ended"}, {"run", t.run_id}, {"attempt", t.attempt}, {"rc", 0}, {"skipped", 1},
                {"status", *status}, {"timed_out", 0}, {"cancelled", 0}, {"host", o_.host},
                {"task", o_.task}, {"t0", now}, {"t1", now}});
        continue;
      }
      ++outstanding_;
      return t;
    }
    return std::nullopt;
  }
  bool Drained() const override { return (pending_.empty() || g_task_stop) && outstanding_ == 0; }
  void Started(const RunTask& task, const std::string&) override {
    t0_[task.run_id] = UnixNow();
    Append({{"event", "began"}, {"run", task.run_id}, {"attempt", task.attempt}, {"host", o_.host},
            {"task", o_.task}, {"t0", t0_[task.run_id]}});
  }
  void Finished(const RunReport& r) override {
    --outstanding_;
    const bool timed_out = r.failure == FailureKind::kTimeout;
    const int rc = timed_out ? 124 : r.signal != 0 ? 128 + r.signal : r.exit_code;
    Append({{"event", "ended"}, {"run", r.task.run_id}, {"attempt", r.task.attempt}, {"rc", rc},
            {"timed_out", timed_out ? 1 : 0}, {"cancelled", g_task_stop || r.interrupted ? 1 : 0},
            {"host", o_.host}, {"task", o_.task}, {"t0", t0_[r.task.run_id]}, {"t1", UnixNow()}});
  }
  StopLevel stop() const override { return g_task_stop ? StopLevel::kNow : StopLevel::kNone; }
  void Tick(int) override {}

 private:
  void Append(const nlohmann::json& e) {
    const std::string line = e.dump() + "\n";
    if (::write(fd_, line.data(), line.size()) != static_cast<ssize_t>(line.size()))
      std::fprintf(stderr, "rotorsweep slurm-task: cannot append to %s: %s\n", o_.fragment.c_str(),
                   std::strerror(errno));
  }
  const SlurmTaskOptions& o_;
  int fd_;
  std::string hash_;
  std::deque<RunTask> pending_;
  int outstanding_ = 0;
  std::map<std::int64_t, double> t0_;
};

}  // namespace

std::vector<RunTask> ParseSlurmItems(const std::string& items) {
  std::vector<RunTask> tasks;
  std::istringstream in(items);
  std::string item;
  while (in >> item) {
    const auto colon = item.find(':');
    const std::string run = item.substr(0, colon);
    const std::string attempt = colon == std::string::npos ? "" : item.substr(colon + 1);
    const auto digits = [](const std::string& x) {
      return !x.empty() && x.size() < 10 && std::all_of(x.begin(), x.end(), [](char c) { return c >= '0' && c <= '9'; });
    };
    if (!digits(run) || !digits(attempt) || std::stoi(attempt) < 1)
      throw std::invalid_argument("slurm-task: item '" + item + "' is not RUN:ATTEMPT");
    RunTask t;
    t.run_id = std::stoll(run);
    t.attempt = std::stoi(attempt);
    tasks.push_back(t);
  }
  return tasks;
}

int SlurmTaskMain(const SlurmTaskOptions& o) {
  FrozenCampaign frozen;
  PlannedCampaign planned;
  try {
    frozen = OpenCampaignDirectory(o.out_dir);
    planned = PlanFrozenCampaign(frozen);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorsweep slurm-task: %s\n", e.what());
    return kWorkerBadCampaign;
  }
  const int fd = ::open(o.fragment.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    std::fprintf(stderr, "rotorsweep slurm-task: cannot open %s: %s\n", o.fragment.c_str(), std::strerror(errno));
    return kWorkerInfrastructure;
  }
  // scancel and the time limit send SIGTERM: stop, kill the running run, record it as cancelled.
  struct sigaction on_stop {};
  on_stop.sa_handler = [](int) { g_task_stop = 1; };
  sigemptyset(&on_stop.sa_mask);
  sigaction(SIGTERM, &on_stop, nullptr);
  sigaction(SIGINT, &on_stop, nullptr);
  LocalExecutorOptions local;
  local.command.executable = SelfExecutable();
  local.command.out_dir = o.out_dir;
  local.workers = 1;
  local.timeout = o.timeout;
  local.reuse_children = true;
  local.run_in_child = [&frozen, &planned](const RunTask& task) {
    return WorkerRun(frozen, planned.spec, planned.plan, task.run_id, task.attempt);
  };
  FragmentQueue queue(o, fd, frozen.hash);
  MakeLocalExecutor(local)->Drive(queue);
  ::close(fd);
  return 0;
}

std::unique_ptr<Executor> MakeSlurmExecutor(const SlurmExecutorOptions& options) {
  return std::make_unique<SlurmExecutor>(options);
}

void CheckSlurmQueueIdle(const fs::path& out_dir, const std::string& campaign_hash) {
  std::string error;
  const auto queue = ListQueue(JobName(campaign_hash), &error);
  if (!queue) throw std::runtime_error("cannot ask squeue about the campaign's jobs: " + error);
  if (queue->empty()) return;
  std::set<std::string> jobs;
  for (const auto& e : *queue) jobs.insert(e.job);
  std::string list;
  for (const auto& j : jobs) list += (list.empty() ? "" : ",") + j;
  throw std::runtime_error(fmt::format(
      "{} array task{} of this campaign {} still queued or running in Slurm (job {}); wait for "
      "them (rotorsweep status {}) or cancel them (scancel {}), then resume",
      queue->size(), queue->size() == 1 ? "" : "s", queue->size() == 1 ? "is" : "are", list,
      out_dir.string(), list));
}

int QueryMaxArraySize() {
  const ProgramResult r = RunProgram({"scontrol", "show", "config"});
  if (r.rc != 0) throw std::runtime_error("scontrol show config failed: " + Trim(r.err));
  std::stringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) break;
    try {
      return std::max(1, std::stoi(line.substr(eq + 1)));
    } catch (const std::exception&) {
      break;
    }
  }
  return 1001;
}

std::optional<SlurmQueueState> QuerySlurmQueue(const fs::path& out_dir) {
  const fs::path jobs_file = out_dir / "slurm" / "jobs.jsonl";
  if (!fs::exists(jobs_file)) return std::nullopt;
  std::set<std::string> ours;
  for (const auto& line : ReadJournal(jobs_file))
    if (line.value("kind", "") == "array") ours.insert(line.value("job", ""));
  SlurmQueueState state;
  const FrozenCampaign frozen = OpenCampaignDirectory(out_dir);
  const auto entries = ListQueue(JobName(frozen.hash), &state.error);
  if (!entries) return state;
  std::set<std::string> jobs;
  for (const auto& e : *entries) {
    if (!ours.count(e.job)) continue;
    jobs.insert(e.job);
    (e.running ? state.running_tasks : state.pending_tasks) += 1;
  }
  state.jobs.assign(jobs.begin(), jobs.end());
  return state;
}

std::optional<SlurmOptions> StoredSlurmOptions(const fs::path& out_dir) {
  const fs::path path = out_dir / "slurm" / "options.json";
  if (!fs::exists(path)) return std::nullopt;
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object()) return std::nullopt;
  return SlurmOptions::FromJson(j);
}

std::vector<std::string> SplitSlurmExtra(const std::string& text) {
  std::vector<std::string> args;
  std::stringstream words(text);
  std::string w;
  while (words >> w) args.push_back(w);
  return args;
}

std::vector<std::vector<RunTask>> ShardTasks(const std::vector<RunTask>& tasks, int runs_per_task) {
  if (runs_per_task < 1) throw std::invalid_argument("runs per task must be >= 1");
  std::vector<std::vector<RunTask>> shards;
  for (std::size_t k = 0; k < tasks.size(); k += static_cast<std::size_t>(runs_per_task)) {
    const std::size_t end = std::min(tasks.size(), k + static_cast<std::size_t>(runs_per_task));
    shards.emplace_back(tasks.begin() + static_cast<std::ptrdiff_t>(k), tasks.begin() + static_cast<std::ptrdiff_t>(end));
  }
  return shards;
}

std::vector<int> SplitArray(int shards, int max_array_size) {
  if (max_array_size < 1) throw std::invalid_argument("MaxArraySize must be >= 1");
  std::vector<int> sizes;
  for (int left = shards; left > 0; left -= max_array_size) sizes.push_back(std::min(left, max_array_size));
  return sizes;
}

}  // namespace rotorsweep::campaigns
