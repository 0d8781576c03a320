// The directory lock where flock is unsupported (campaigns/store.h DirectoryLock; issue 18, item
// 6): real `rotorsweep` processes with flock(2) failing ENOSYS (LD_PRELOAD of no_flock_shim.cc, as
// on Lustre without -o flock) lock with OUT/.lock.owner (host, pid, heartbeat): they say so, refuse
// a live holder naming its host and pid (not "another supervisor" when there is none), take over a
// dead one's file, and remove their own when they end.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/core.h>

#include "campaign_fixture.h"

namespace rotorsweep::campaigns::testing {
namespace {

const std::string kNoFlock = std::string("LD_PRELOAD=") + RS_NO_FLOCK_SHIM;

std::string Host() {
  char name[256] = {};
  REQUIRE(::gethostname(name, sizeof name - 1) == 0);
  return name;
}

void WriteOwner(const fs::path& dir, const std::string& host, long pid, double age_s) {
  const fs::path owner = dir / ".lock.owner";
  std::ofstream(owner) << nlohmann::json{{"host", host}, {"pid", pid}, {"since", 0}}.dump() << "\n";
  struct timespec times[2];
  REQUIRE(::clock_gettime(CLOCK_REALTIME, &times[0]) == 0);
  times[0].tv_sec -= static_cast<time_t>(age_s);
  times[1] = times[0];
  REQUIRE(::utimensat(AT_FDCWD, owner.c_str(), times, 0) == 0);
}

long DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST_CASE("without flock a campaign locks with .lock.owner, says so, and removes it when it ends", "[lock]") {
  TempDir tmp("noflock");
  const fs::path file = WriteJson(tmp / "c.json", TinyCampaign(2, 0.3));
  const fs::path dir = tmp / "out";
  const Result r = Cli({"run", file.string(), "--out", dir.string(), "--progress", "plain"}, tmp.path, {kNoFlock});
  INFO(r.out << r.err);
  CHECK(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("does not support flock (Function not implemented)"));
  CHECK_THAT(r.err, Catch::Contains(".lock.owner (host, pid, heartbeat)"));
  CHECK_FALSE(r.err.find("another rotorsweep") != std::string::npos);
  CHECK(RunFiles(dir).size() == 2);
  CHECK_FALSE(fs::exists(dir / ".lock.owner"));
  // With flock working, the same directory locks as before (a stray .lock.owner is not looked at).
  WriteOwner(dir, Host(), static_cast<long>(::getpid()), 0);
  const Result with_flock = Cli({"resume", dir.string(), "--progress", "plain"}, tmp.path);
  INFO(with_flock.err);
  CHECK(with_flock.code == 0);
}

TEST_CASE("without flock a live holder is refused by name, and a dead one's lock is taken over", "[lock]") {
  TempDir tmp("noflock-held");
  const fs::path file = WriteJson(tmp / "c.json", TinyCampaign(2, 0.3));
  const fs::path dir = tmp / "out";
  REQUIRE(Cli({"run", file.string(), "--out", dir.string(), "--progress", "plain"}, tmp.path, {kNoFlock}).code == 0);
  const std::string host = Host();

  // A live process on this host (this test) holds it: refused, exit 2, naming pid and host.
  WriteOwner(dir, host, static_cast<long>(::getpid()), 0);
  const Result held = Cli({"resume", dir.string(), "--progress", "plain"}, tmp.path, {kNoFlock});
  CHECK(held.code == 2);
  CHECK_THAT(held.err, Catch::Contains(fmt::format("pid {} on host {}", ::getpid(), host)));
  CHECK_THAT(held.err, Catch::Contains("this filesystem has no flock"));
  CHECK(fs::exists(dir / ".lock.owner"));
  const Result status = Cli({"status", dir.string()}, tmp.path, {kNoFlock});
  CHECK_THAT(status.out, Catch::Contains("supervisor running"));

  // On another host with a fresh heartbeat: refused too (its pid cannot be checked from here).
  WriteOwner(dir, "elsewhere-node", 4242, 5);
  const Result remote = Cli({"resume", dir.string(), "--progress", "plain"}, tmp.path, {kNoFlock});
  CHECK(remote.code == 2);
  CHECK_THAT(remote.err, Catch::Contains("pid 4242 on host elsewhere-node"));

  // A dead pid on this host: taken over, and removed again at the end.
  WriteOwner(dir, host, DeadPid(), 0);
  const Result dead = Cli({"resume", dir.string(), "--progress", "plain"}, tmp.path, {kNoFlock});
  INFO(dead.err);
  CHECK(dead.code == 0);
  CHECK_THAT(dead.err, Catch::Contains("took over the lock file"));
  CHECK_THAT(dead.err, Catch::Contains("that process is gone"));
  CHECK_FALSE(fs::exists(dir / ".lock.owner"));
  CHECK_THAT(Cli({"status", dir.string()}, tmp.path, {kNoFlock}).out, Catch::Contains("supervisor not running"));

  // Another host that stopped beating (older than kLockStale): taken over.
  WriteOwner(dir, "elsewhere-node", 4242, 2 * 120 + 10);
  const Result stale = Cli({"resume", dir.string(), "--progress", "plain"}, tmp.path, {kNoFlock});
  INFO(stale.err);
  CHECK(stale.code == 0);
  CHECK_THAT(stale.err, Catch::Contains("its heartbeat stopped"));
  CHECK_FALSE(fs::exists(dir / ".lock.owner"));
}

}  // namespace
}  // namespace rotorsweep::campaigns::testing
