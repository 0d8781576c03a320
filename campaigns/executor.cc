// The local executor: W worker processes (fork or posix_spawn), process groups, timeouts.
#include "campaigns/executor.h"
#include "campaigns/store.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/core.h>

#include <cerrno>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

#include "core/output/run_file.h"

extern char** environ;

namespace rotorsweep::campaigns {
namespace fs = std::filesystem;
namespace {

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "localhost";
  return name;
}

// The last result line of a worker log, or null.
nlohmann::json ReadResultLine(const fs::path& log) {
  std::ifstream in(log, std::ios::binary);
  std::string line;
  nlohmann::json found;
  const std::string tag = kWorkerResultTag;
  while (std::getline(in, line)) {
    if (line.compare(0, tag.size(), tag) == 0) {
      nlohmann::json j = nlohmann::json::parse(line.substr(tag.size()), nullptr, false);
      if (j.is_object()) found = std::move(j);
    }
  }
  return found;
}

class LocalExecutor final : public Executor {
 public:
  explicit LocalExecutor(LocalExecutorOptions options) : options_(std::move(options)) {
    if (options_.workers < 1) throw std::invalid_argument("local executor: workers must be >= 1");
    if (!(options_.timeout > 0)) throw std::invalid_argument("local executor: timeout must be > 0");
    host_ = HostName();
    // The worker's environment: ours plus the supervisor's pid (its parent check).
    for (char** e = environ; *e; ++e) {
      if (std::strncmp(*e, "ROTORSWEEP_SUPERVISOR_PID=", 26) != 0) env_strings_.emplace_back(*e);
    }
    env_strings_.push_back(fmt::format("ROTORSWEEP_SUPERVISOR_PID={}", ::getpid()));
    for (auto& s : env_strings_) env_.push_back(s.data());
    env_.push_back(nullptr);
  }

  std::string name() const override { return "local"; }
  int slots() const override { return options_.workers; }

  void Drive(RunQueue& queue) override {
    // SIGCHLD is blocked and waited for with sigtimedwait (pool: unblocked only inside ppoll, with
    // a no-op handler so that it interrupts the wait); SIGINT/SIGTERM keep their handlers and
    // interrupt the wait.
    sigset_t chld, previous;
    sigemptyset(&chld);
    sigaddset(&chld, SIGCHLD);
    sigprocmask(SIG_BLOCK, &chld, &previous);
    struct sigaction on_child {}, previous_action {};
    on_child.sa_handler = [](int) {};
    sigemptyset(&on_child.sa_mask);
    if (pool()) sigaction(SIGCHLD, &on_child, &previous_action);
    bool killed_all = false;
    for (;;) {
      const double now = MonotonicSeconds();
      if (now - last_tick_ >= 0.5) {
        last_tick_ = now;
        queue.Tick(static_cast<int>(running_.size()));
      }
      const StopLevel stop = queue.stop();
      if (stop == StopLevel::kNow && !killed_all) {
        for (auto& [pid, slot] : running_) {
          slot.stopped = true;
          ::kill(-pid, SIGKILL);
        }
        killed_all = true;
      }
      if (stop == StopLevel::kNone) {
        while (static_cast<int>(running_.size()) < options_.workers) {
          const std::optional<RunTask> task = queue.Next();
          if (!task) break;
          Spawn(queue, *task);
        }
      }
      if (Collect(queue) + Reap(queue) > 0) continue;  // a slot is free: fill it before waiting
      if (running_.empty() && (stop != StopLevel::kNone || queue.Drained())) break;
      // Wait for a child, the nearest deadline, a signal, or the next tick.
      const double before = MonotonicSeconds();
      double wait = 0.5;
      for (auto& [pid, slot] : running_) {
        if (!slot.timed_out && !slot.stopped) wait = std::min(wait, slot.deadline - before);
      }
      if (pool()) {
        WaitPool(std::max(running_.empty() ? 0.02 : wait, 0.0), previous);
      } else if (wait > 0 && !running_.empty()) {
        timespec ts;
        ts.tv_sec = static_cast<time_t>(wait);
        ts.tv_nsec = static_cast<long>((wait - static_cast<double>(ts.tv_sec)) * 1e9);
        siginfo_t info;
        (void)sigtimedwait(&chld, &info, &ts);
      } else if (running_.empty()) {
        // Nothing running and nothing to start now (a retry may come back): wait briefly.
        timespec ts{0, 20'000'000};
        siginfo_t info;
        (void)sigtimedwait(&chld, &info, &ts);
      }
      const double after = MonotonicSeconds();
      for (auto& [pid, slot] : running_) {
        if (!slot.timed_out && !slot.stopped && after >= slot.deadline) {
          slot.timed_out = true;
          ::kill(-pid, SIGKILL);
        }
      }
    }
    ShutDownPool();
    if (pool()) sigaction(SIGCHLD, &previous_action, nullptr);
    sigprocmask(SIG_SETMASK, &previous, nullptr);
  }

 private:
  // Pool messages on a worker's SOCK_SEQPACKET socket (one message per datagram).
  struct TaskMessage {
    std::int64_t run_id;
    std::int32_t attempt;
  };
  struct ResultMessage {
    std::int64_t run_id;
    std::int32_t exit_code;
    std::int32_t retiring;  // the worker exits after this run (kPoolWorkerRuns done)
  };
  // Runs one pool worker does before it makes way for a fresh one: bounds what a slow leak or
  // heap fragmentation can accumulate (Python's maxtasksperchild, Basilisk's worker pool).
  static constexpr int kPoolWorkerRuns = 256;

  bool pool() const { return options_.run_in_child && options_.reuse_children; }
  struct Slot {
    RunTask task;
    double start = 0, deadline = 0;
    fs::path log;
    bool timed_out = false;
    bool stopped = false;
  };

  void Spawn(RunQueue& queue, const RunTask& task) {
    if (pool()) {
      StartInPool(queue, task);
      return;
    }
    if (options_.run_in_child) {
      Fork(queue, task);
      return;
    }
    const auto [dir, run_id] = Locate(task.run_id);
    const std::vector<std::string> argv_strings =
        WorkerCommand{options_.command.executable, dir}.Argv({run_id, task.attempt});
    std::vector<char*> argv;
    for (const auto& a : argv_strings) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const fs::path log = LogPath(task.run_id);
    DropForeignLog(log);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t empty, defaults;
    sigemptyset(&empty);
    sigemptyset(&defaults);
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGCHLD}) sigaddset(&defaults, s);
    posix_spawnattr_setsigmask(&attr, &empty);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setpgroup(&attr, 0);  // its own process group
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK |
                                        POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_USEVFORK);
    pid_t pid = -1;
    const double start = MonotonicSeconds();
    const int rc = posix_spawn(&pid, argv[0], &actions, &attr, argv.data(), env_.data());
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      FailToStart(queue, task, fmt::format("cannot start the worker {}: {}", argv_strings[0], std::strerror(rc)));
      return;
    }
    Track(queue, task, pid, start, log);
  }

  // A forked child's set-up, as a spawned worker's: own process group, dies with its parent,
  // default signal handling, stdin on /dev/null. Exits if the parent is already gone.
  static void ChildSetUp(pid_t parent) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(kWorkerOrphaned);
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGCHLD}) ::signal(s, SIG_DFL);
    sigset_t empty;
    sigemptyset(&empty);
    ::sigprocmask(SIG_SETMASK, &empty, nullptr);
    const int in = ::open("/dev/null", O_RDONLY);
    if (in < 0) ::_exit(kWorkerInfrastructure);
    ::dup2(in, 0);
    if (in > 0) ::close(in);
  }

  // A log name that is a symbolic link, or a file with a second hard link, is not the run's log:
  // it is removed (the name is ours, in logs/), so the log is never written through it.
  static void DropForeignLog(const fs::path& log) {
    struct stat st{};
    if (::lstat(log.c_str(), &st) == 0 && (!S_ISREG(st.st_mode) || st.st_nlink != 1)) {
      ::unlink(log.c_str());
    }
  }

  // stdout and stderr onto the run's log (appended, as a spawned worker's).
  static bool RedirectOutput(const fs::path& log) {
    std::fflush(stdout);
    std::fflush(stderr);
    DropForeignLog(log);
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW, 0644);
    if (out < 0) return false;
    ::dup2(out, 1);
    ::dup2(out, 2);
    if (out > 2) ::close(out);
    return true;
  }

  // run_in_child(task), an exception turned into a message and an infrastructure exit code.
  int RunInChild(const RunTask& task) const {
    int code = kWorkerInfrastructure;
    try {
      code = options_.run_in_child(task);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "worker: run %lld: %s\n", static_cast<long long>(task.run_id), e.what());
    } catch (...) {
      std::fprintf(stderr, "worker: run %lld: unknown exception\n", static_cast<long long>(task.run_id));
    }
    std::fflush(stdout);
    std::fflush(stderr);
    return code;
  }

  // The campaign directory and run id of a queue's run id (LocalExecutorOptions::locate).
  std::pair<fs::path, std::int64_t> Locate(std::int64_t run_id) const {
    return options_.locate ? options_.locate(run_id) : std::pair{options_.command.out_dir, run_id};
  }

  fs::path LogPath(std::int64_t run_id) const {
    const auto [dir, id] = Locate(run_id);
    return dir / "logs" / LogFileName(id);
  }

  // The child of Fork(): one run, then _exit.
  [[noreturn]] void ChildMain(const RunTask& task, const fs::path& log, pid_t parent) {
    ChildSetUp(parent);
    if (!RedirectOutput(log)) ::_exit(kWorkerInfrastructure);
    ::_exit(RunInChild(task));
  }

  // The child of a pool worker: runs the tasks that arrive on `fd` in turn until end of file.
  [[noreturn]] void PoolWorkerMain(int fd, pid_t parent) {
    ChildSetUp(parent);
    for (const auto& [pid, other] : pool_fds_) ::close(other);  // the other workers' sockets
    for (int done = 1;; ++done) {
      TaskMessage m{};
      if (::recv(fd, &m, sizeof m, 0) != static_cast<ssize_t>(sizeof m)) ::_exit(0);
      const RunTask task{m.run_id, m.attempt};
      const int code = RedirectOutput(LogPath(task.run_id)) ? RunInChild(task) : kWorkerInfrastructure;
      const ResultMessage r{m.run_id, code, done >= kPoolWorkerRuns ? 1 : 0};
      if (::send(fd, &r, sizeof r, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof r) || r.retiring) ::_exit(0);
    }
  }

  // Hands `task` to an idle pool worker, forking a new one when none is idle.
  void StartInPool(RunQueue& queue, const RunTask& task) {
    const double start = MonotonicSeconds();
    for (int tries = 0; tries < 2; ++tries) {
      pid_t pid = -1;
      if (!idle_.empty()) {
        pid = idle_.back();
        idle_.pop_back();
      } else {
        int sv[2];
        if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) {
          FailToStart(queue, task, fmt::format("cannot create a worker socket: {}", std::strerror(errno)));
          return;
        }
        std::fflush(stdout);
        std::fflush(stderr);
        const pid_t parent = ::getpid();
        pid = ::fork();
        if (pid == 0) {
          ::close(sv[0]);
          PoolWorkerMain(sv[1], parent);
        }
        ::close(sv[1]);
        if (pid < 0) {
          ::close(sv[0]);
          FailToStart(queue, task, fmt::format("cannot fork a worker: {}", std::strerror(errno)));
          return;
        }
        ::setpgid(pid, pid);
        pool_fds_[pid] = sv[0];
      }
      const TaskMessage m{task.run_id, static_cast<std::int32_t>(task.attempt)};
      if (::send(pool_fds_[pid], &m, sizeof m, MSG_NOSIGNAL) == static_cast<ssize_t>(sizeof m)) {
        Track(queue, task, pid, start, LogPath(task.run_id));
        return;
      }
      ::kill(pid, SIGKILL);  // a worker that cannot take work: Reap collects it
      ::close(pool_fds_[pid]);
      pool_fds_.erase(pid);
    }
    FailToStart(queue, task, "no pool worker could take the run");
  }

  // Results that pool workers have sent (a result arrives before its worker can be reaped).
  int Collect(RunQueue& queue) {
    if (!pool()) return 0;
    int collected = 0;
    for (auto it = running_.begin(); it != running_.end();) {
      const pid_t pid = it->first;
      ResultMessage r{};
      const auto fd = pool_fds_.find(pid);
      if (fd == pool_fds_.end() ||
          ::recv(fd->second, &r, sizeof r, MSG_DONTWAIT) != static_cast<ssize_t>(sizeof r) ||
          r.run_id != it->second.task.run_id) {
        ++it;
        continue;
      }
      const Slot slot = it->second;
      it = running_.erase(it);
      if (r.retiring) {
        ::close(fd->second);  // it exits by itself; Reap or ShutDownPool collects it
        pool_fds_.erase(fd);
        retired_.push_back(pid);
      } else {
        idle_.push_back(pid);
      }
      RunReport report = ClassifyWorkerExit(slot.task, W_EXITCODE(r.exit_code, 0), false, false,
                                            MonotonicSeconds() - slot.start, slot.log);
      report.worker = fmt::format("{}:{}", host_, pid);
      queue.Finished(report);
      ++collected;
    }
    return collected;
  }

  // Waits up to `wait` s for a pool result, a child's end or a signal.
  void WaitPool(double wait, const sigset_t& unblocked) {
    std::vector<pollfd> fds;
    for (const auto& [pid, slot] : running_) {
      const auto fd = pool_fds_.find(pid);
      if (fd != pool_fds_.end()) fds.push_back({fd->second, POLLIN, 0});
    }
    timespec ts;
    ts.tv_sec = static_cast<time_t>(wait);
    ts.tv_nsec = static_cast<long>((wait - static_cast<double>(ts.tv_sec)) * 1e9);
    sigset_t mask = unblocked;
    sigdelset(&mask, SIGCHLD);
    (void)::ppoll(fds.data(), fds.size(), &ts, &mask);
  }

  // At the end of Drive nothing is running: the idle pool workers are killed and reaped, and
  // retired ones that have not been reaped yet are waited for (they are exiting by themselves).
  void ShutDownPool() {
    int status = 0;
    for (const auto& [pid, fd] : pool_fds_) {
      ::close(fd);
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
    for (const pid_t pid : retired_) ::waitpid(pid, &status, 0);
    pool_fds_.clear();
    idle_.clear();
    retired_.clear();
  }

  void Fork(RunQueue& queue, const RunTask& task) {
    const fs::path log = LogPath(task.run_id);
    std::fflush(stdout);  // nothing buffered may be written twice
    std::fflush(stderr);
    const pid_t parent = ::getpid();
    const double start = MonotonicSeconds();
    const pid_t pid = ::fork();
    if (pid == 0) ChildMain(task, log, parent);
    if (pid < 0) {
      FailToStart(queue, task, fmt::format("cannot fork a worker: {}", std::strerror(errno)));
      return;
    }
    ::setpgid(pid, pid);  // also here, so a timeout kill of the group cannot race the child's own
    Track(queue, task, pid, start, log);
  }

  void Track(RunQueue& queue, const RunTask& task, pid_t pid, double start, const fs::path& log) {
    Slot slot;
    slot.task = task;
    slot.start = start;
    slot.deadline = start + options_.timeout;
    slot.log = log;
    running_.emplace(pid, slot);
    queue.Started(task, fmt::format("{}:{}", host_, pid));
  }

  void FailToStart(RunQueue& queue, const RunTask& task, const std::string& reason) {
    RunReport report;
    report.task = task;
    report.failure = FailureKind::kInfrastructure;
    report.reason = reason;
    report.worker = host_;
    queue.Finished(report);
  }

  int Reap(RunQueue& queue) {
    int reaped = 0;
    for (;;) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid <= 0) return reaped;
      ++reaped;
      if (pool()) {
        reaped += Collect(queue);  // a result it sent before it ended
        std::erase(idle_, pid);
        std::erase(retired_, pid);
        if (auto fd = pool_fds_.find(pid); fd != pool_fds_.end()) {
          ::close(fd->second);
          pool_fds_.erase(fd);
        }
      }
      auto it = running_.find(pid);
      if (it == running_.end()) continue;
      const Slot slot = it->second;
      running_.erase(it);
      // A pool worker ends normally only between runs: an exit during a run is a crash.
      if (pool() && WIFEXITED(status) && WEXITSTATUS(status) == kWorkerResult) status = W_EXITCODE(255, 0);
      RunReport report = ClassifyWorkerExit(slot.task, status, slot.timed_out, slot.stopped,
                                            MonotonicSeconds() - slot.start, slot.log);
      report.worker = fmt::format("{}:{}", host_, pid);
      if (!report.has_file) {
        std::error_code ec;
        const auto [dir, id] = Locate(slot.task.run_id);
        fs::remove(output::TemporaryRunFilePath(dir / "runs" / RunFileName(id), pid), ec);
      }
      queue.Finished(report);
    }
  }

  LocalExecutorOptions options_;
  std::string host_;
  std::vector<std::string> env_strings_;
  std::vector<char*> env_;
  std::map<pid_t, Slot> running_;  // busy processes
  std::map<pid_t, int> pool_fds_;  // pool workers (busy or idle) and their sockets
  std::vector<pid_t> idle_;        // pool workers waiting for a run
  std::vector<pid_t> retired_;     // pool workers that did kPoolWorkerRuns runs and are exiting
  double last_tick_ = 0;
};

}  // namespace

std::vector<std::string> WorkerCommand::Argv(const RunTask& task) const {
  return {executable, "worker", out_dir.string(), std::to_string(task.run_id), "--attempt",
          std::to_string(task.attempt)};
}

RunReport ClassifyWorkerExit(const RunTask& task, int wait_status, bool timed_out, bool stopped,
                             double wall, const fs::path& log) {
  RunReport r;
  r.task = task;
  r.wall = wall;
  r.log = log;
  if (WIFSIGNALED(wait_status)) {
    r.signal = WTERMSIG(wait_status);
    if (stopped) {
      r.interrupted = true;
      r.failure = FailureKind::kInfrastructure;
      r.reason = "stopped by the supervisor";
    } else if (timed_out) {
      r.failure = FailureKind::kTimeout;
      r.reason = fmt::format("killed after the timeout ({:.1f} s)", wall);
    } else {
      r.failure = FailureKind::kCrash;
      r.reason = fmt::format("killed by signal {} ({})", r.signal, ::strsignal(r.signal));
    }
    return r;
  }
  r.exit_code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
  const nlohmann::json line = ReadResultLine(log);
  if (line.is_object()) {
    r.status = line.value("status", "");
    r.reason = line.value("reason", "");
  }
  switch (r.exit_code) {
    case kWorkerResult:
      r.has_file = true;
      r.failure = r.status == "crashed" || r.status == "envelope_exceeded" ? FailureKind::kPhysical
                                                                          : FailureKind::kNone;
      break;
    case kWorkerNumerical:
      r.has_file = true;
      r.failure = FailureKind::kNumerical;
      break;
    case kWorkerModelFailed:
      r.failure = FailureKind::kNumerical;
      break;
    case kWorkerDiskFull:
      r.disk_full = true;
      r.failure = FailureKind::kInfrastructure;
      break;
    case kWorkerSoftwareError:
      r.failure = FailureKind::kCrash;
      if (r.reason.empty()) r.reason = "the simulation threw (a bug, not a numerical outcome)";
      break;
    case kWorkerInfrastructure:
    case kWorkerBadCampaign:
    case kWorkerOrphaned:
      r.failure = FailureKind::kInfrastructure;
      if (r.reason.empty()) r.reason = fmt::format("worker exit code {}", r.exit_code);
      break;
    default:
      r.failure = FailureKind::kCrash;
      r.reason = fmt::format("worker exited with code {} without a result{}", r.exit_code,
                             r.reason.empty() ? "" : ": " + r.reason);
      break;
  }
  return r;
}

std::unique_ptr<Executor> MakeLocalExecutor(const LocalExecutorOptions& options) {
  return std::make_unique<LocalExecutor>(options);
}

std::string SelfExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the rotorsweep executable: " + ec.message());
  return p.string();
}

int AvailableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
}

}  // namespace rotorsweep::campaigns
