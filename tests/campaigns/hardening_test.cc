// The campaign directory under an adversarial user (issue #15): two runs racing for one --out,
// links planted in a campaign directory, a directory that is no campaign, rerun --out into a
// campaign, resume after runs/ was deleted, a run count no memory holds, stderr that cannot be
// written. Each case drives real `rotorsweep` processes.
#include <sys/file.h>
#include <sys/stat.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

#include "campaign_fixture.h"
#include "campaigns/slurm_executor.h"
#include "core/output/run_file.h"

namespace rotorsweep::campaigns {
namespace {
using namespace testing;

std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    names.push_back(it->path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string HashOf(const fs::path& out) {
  return nlohmann::json::parse(Slurp(out / "campaign.json"))["hash"].get<std::string>();
}

// Starts `rotorsweep args...` with standard error on `stderr_path` (e.g. /dev/full).
Proc StartWithStderr(const std::vector<std::string>& args, const fs::path& logs_dir,
                     const std::string& stderr_path) {
  static int counter = 0;
  Proc p;
  p.out = logs_dir / ("full-" + std::to_string(counter++) + ".out");
  p.err = "/dev/null";
  std::vector<std::string> argv_s = {Exe()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, stderr_path.c_str(), O_WRONLY, 0);
  posix_spawn(&p.pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return p;
}

// The directory is one consistent campaign: plan.json and the run files belong to campaign.json,
// every run is done, and status agrees.
void CheckConsistent(const fs::path& out, const fs::path& logs) {
  const nlohmann::json frozen = nlohmann::json::parse(Slurp(out / "campaign.json"));
  const std::string hash = frozen["hash"].get<std::string>();
  const std::int64_t runs = frozen["campaign"]["sampling"]["runs"].get<std::int64_t>();
  const nlohmann::json plan = nlohmann::json::parse(Slurp(out / "plan.json"));
  CHECK(plan["runs"].get<std::int64_t>() == runs);
  const auto files = RunFiles(out);
  CHECK(static_cast<std::int64_t>(files.size()) == runs);
  for (const auto& [name, bytes] : files) {
    INFO(name);
    CHECK(output::ProbeRunFile(out / "runs" / name, hash).ok);
  }
  for (const auto& e : testing::Journal(out)) {
    if (e.value("event", "") == "campaign_started") CHECK(e.value("runs", -1L) == runs);
  }
  const Result status = Cli({"status", out.string()}, logs);
  CHECK(status.code == 0);
  CHECK_THAT(status.out, Catch::Contains("done       " + std::to_string(runs) + " "));
}

TEST_CASE("A run into a directory another process holds exits 2 and writes nothing there") {
  TempDir dir("held");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(1, 0.2));
  const fs::path out = dir / "out";
  fs::create_directories(out);
  // Another process claimed `out` a moment ago: it holds the lock, campaign.json is not written yet.
  const int fd = ::open((out / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  REQUIRE(fd >= 0);
  REQUIRE(::flock(fd, LOCK_EX | LOCK_NB) == 0);
  REQUIRE(::write(fd, "4242\n", 5) == 5);
  const Result r = Cli({"run", a.string(), "--out", out.string()}, dir.path);
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("another rotorsweep process (pid 4242) holds this directory"));
  CHECK(Listing(out) == std::vector<std::string>{".lock"});
  ::close(fd);
  // Released: the same command claims it.
  CHECK(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
  CheckConsistent(out, dir.path);
}

TEST_CASE("Two runs started together on one new --out never mix: one wins, the other exits 2") {
  TempDir dir("race");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(3, 0.2));
  for (int trial = 0; trial < 8; ++trial) {
    INFO("trial " << trial);
    const fs::path out = dir / ("out" + std::to_string(trial));
    const Proc first = Start({"run", a.string(), "--out", out.string(), "--workers", "1"}, dir.path);
    if (trial % 2) SleepMs(trial);
    const Proc second = Start({"run", a.string(), "--out", out.string(), "--workers", "1", "--set",
                               "/sampling/runs=2"}, dir.path);
    const Result r1 = Wait(first), r2 = Wait(second);
    INFO(r1.err << "\n----\n" << r2.err);
    CHECK(std::multiset<int>{r1.code, r2.code} == std::multiset<int>{0, 2});
    const Result& loser = r1.code == 2 ? r1 : r2;
    const bool clear = loser.err.find("another rotorsweep process") != std::string::npos ||
                       loser.err.find("holds another campaign") != std::string::npos;
    CHECK(clear);
    CheckConsistent(out, dir.path);
  }
}

TEST_CASE("The same campaign started twice at once never fails on a temporary file") {
  TempDir dir("twice");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(2, 0.2));
  for (int trial = 0; trial < 6; ++trial) {
    INFO("trial " << trial);
    const fs::path out = dir / ("out" + std::to_string(trial));
    const Proc first = Start({"run", a.string(), "--out", out.string(), "--workers", "1"}, dir.path);
    const Proc second = Start({"run", a.string(), "--out", out.string(), "--workers", "1"}, dir.path);
    const Result r1 = Wait(first), r2 = Wait(second);
    INFO(r1.err << "\n----\n" << r2.err);
    for (const Result* r : {&r1, &r2}) {
      CHECK((r->code == 0 || r->code == 2));
      CHECK_THAT(r->err, !Catch::Contains("cannot rename"));
      if (r->code == 2) CHECK_THAT(r->err, Catch::Contains("another rotorsweep process"));
    }
    CHECK((r1.code == 0 || r2.code == 0));
    CheckConsistent(out, dir.path);
  }
}

TEST_CASE("Links planted in an output directory are never followed; their targets stay intact") {
  TempDir dir("links");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(2, 0.2));
  const fs::path victim = dir / "victim.txt";
  const std::string precious = "precious, not rotorsweep's\n";
  std::ofstream(victim) << precious;
  const fs::path victim_dir = dir / "victim_dir";
  fs::create_directories(victim_dir);

  SECTION("in a new directory") {
    for (const char* name : {".lock", "campaign.json.tmp", "plan.csv.tmp", "plan.json.tmp",
                             "journal.jsonl", "campaign.json"}) {
      INFO(name);
      const fs::path out = dir / (std::string("new") + name);
      fs::create_directories(out);
      fs::create_symlink(victim, out / name);
      const Result r = Cli({"run", a.string(), "--out", out.string()}, dir.path);
      CHECK(r.code == 2);
      CHECK(Slurp(victim) == precious);
      CHECK(Listing(out) == std::vector<std::string>{name});
    }
    const fs::path out = dir / "newruns";
    fs::create_directories(out);
    fs::create_directory_symlink(victim_dir, out / "runs");
    const Result r = Cli({"run", a.string(), "--out", out.string()}, dir.path);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("symbolic link"));
    CHECK(fs::is_empty(victim_dir));
  }

  SECTION("in an existing campaign (resume)") {
    const fs::path out = dir / "camp";
    REQUIRE(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
    fs::remove(out / "runs" / RunFileName(1));
    for (const char* name : {".lock", "journal.jsonl"}) {
      INFO(name);
      const std::string saved = Slurp(out / name);
      fs::rename(out / name, dir / "saved");
      fs::create_symlink(victim, out / name);
      const Result r = Cli({"resume", out.string()}, dir.path);
      CHECK(r.code == 2);
      CHECK_THAT(r.err, Catch::Contains("symbolic link"));
      CHECK(Slurp(victim) == precious);
      fs::remove(out / name);
      fs::rename(dir / "saved", out / name);
    }
    // runs/ replaced by a link to another folder: refused, nothing written there.
    fs::rename(out / "runs", dir / "runs_saved");
    fs::create_directory_symlink(victim_dir, out / "runs");
    const Result r = Cli({"resume", out.string()}, dir.path);
    CHECK(r.code == 2);
    CHECK(fs::is_empty(victim_dir));
    // A hard link as .lock would make the lock truncate another file.
    fs::remove(out / "runs");
    fs::rename(dir / "runs_saved", out / "runs");
    fs::remove(out / ".lock");
    fs::create_hard_link(victim, out / ".lock");
    CHECK(Cli({"resume", out.string()}, dir.path).code == 2);
    CHECK(Slurp(victim) == precious);
    fs::remove(out / ".lock");
    // A worker log name linked to another file: the link is dropped, the file left alone (every
    // launch mode opens the log).
    for (const char* launch : {"pool", "fork", "spawn"}) {
      INFO(launch);
      fs::remove(out / "runs" / RunFileName(1));
      fs::create_symlink(victim, out / "logs" / LogFileName(1));
      CHECK(Cli({"resume", out.string(), "--launch", launch}, dir.path).code == 0);
      CHECK(Slurp(victim) == precious);
      CHECK(!fs::is_symlink(out / "logs" / LogFileName(1)));
    }
    CheckConsistent(out, dir.path);
  }
}

TEST_CASE("A non-empty directory that holds no campaign is refused and left alone") {
  TempDir dir("nonempty");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(1, 0.2));
  const fs::path out = dir / "home";
  fs::create_directories(out / "thesis");
  std::ofstream(out / "notes.txt") << "mine\n";
  const Result r = Cli({"run", a.string(), "--out", out.string()}, dir.path);
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("not empty and holds no campaign"));
  CHECK_THAT(r.err, Catch::Contains("choose a new --out"));
  CHECK(Listing(out) == std::vector<std::string>{"notes.txt", "thesis"});
  CHECK(Cli({"sample", a.string(), "--out", out.string()}, dir.path).code == 2);
  CHECK(Listing(out) == std::vector<std::string>{"notes.txt", "thesis"});
  // What `sample --out` leaves is no obstacle to running the campaign there.
  const fs::path planned = dir / "planned";
  REQUIRE(Cli({"sample", a.string(), "--out", planned.string()}, dir.path).code == 0);
  CHECK(Cli({"run", a.string(), "--out", planned.string()}, dir.path).code == 0);
  CheckConsistent(planned, dir.path);
}

TEST_CASE("A dangling symbolic link as --out is named as such; nothing is created at its target") {
  TempDir dir("dangling");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(1, 0.2));
  fs::create_directory_symlink(dir / "nowhere", dir / "link");
  const Result r = Cli({"run", a.string(), "--out", (dir / "link").string()}, dir.path);
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("is a dangling symbolic link"));
  CHECK(!fs::exists(dir / "nowhere"));
}

TEST_CASE("rerun --out refuses a path inside a campaign directory, and an existing file without --force") {
  TempDir dir("rerun-out");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(4, 0.2));
  const fs::path out = dir / "camp";
  REQUIRE(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
  const std::string frozen = Slurp(out / "campaign.json");
  const auto runs = RunFiles(out);
  for (const fs::path& target : {out / "campaign.json", out / "runs" / RunFileName(3),
                                 out / "runs" / "new.h5", out / "x.h5"}) {
    INFO(target);
    const Result r = Cli({"rerun", out.string(), "1", "--out", target.string(), "--force"}, dir.path);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("inside the campaign directory"));
  }
  CHECK(Slurp(out / "campaign.json") == frozen);
  CHECK(RunFiles(out) == runs);
  CHECK(!fs::exists(out / "x.h5"));
  // Outside: an existing file only with --force; the rerun equals the campaign's run.
  const fs::path mine = dir / "mine.h5";
  std::ofstream(mine) << "keep me\n";
  const Result refused = Cli({"rerun", out.string(), "1", "--out", mine.string()}, dir.path);
  CHECK(refused.code == 2);
  CHECK_THAT(refused.err, Catch::Contains("exists; pass --force"));
  CHECK(Slurp(mine) == "keep me\n");
  CHECK(Cli({"rerun", out.string(), "1", "--out", mine.string(), "--force"}, dir.path).code == 0);
  CHECK(Slurp(mine) == runs.at(RunFileName(1)));
  CHECK(Cli({"rerun", out.string(), "2", "--out", (dir / "fresh.h5").string()}, dir.path).code == 0);
  CHECK(Slurp(dir / "fresh.h5") == runs.at(RunFileName(2)));
  CHECK(Cli({"rerun", out.string(), "2", "--out", dir.path.string()}, dir.path).code == 2);
}

TEST_CASE("resume after runs/ was deleted recreates it and redoes the runs, identical") {
  TempDir dir("rmruns");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(3, 0.2));
  const fs::path out = dir / "camp";
  REQUIRE(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
  const auto before = RunFiles(out);
  fs::remove_all(out / "runs");
  fs::remove_all(out / "logs");
  const std::size_t journal_lines = testing::Journal(out).size();
  const Result r = Cli({"resume", out.string()}, dir.path);
  CHECK(r.code == 0);
  CHECK(RunFiles(out) == before);
  const auto journal = testing::Journal(out);
  const std::vector<nlohmann::json> session(journal.begin() + static_cast<long>(journal_lines), journal.end());
  CHECK(CountEvents(session, "failed") == 0);
  CHECK(CountEvents(session, "finished") == 3);
  CHECK(fs::is_directory(out / "logs"));
}

TEST_CASE("A run file whose bytes changed after it was written is found by status and redone by resume") {
  TempDir dir("corrupt");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(3, 0.2));
  const fs::path out = dir / "camp";
  REQUIRE(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
  const auto before = RunFiles(out);
  for (const auto& e : testing::Journal(out))
    if (e.value("event", "") == "finished") CHECK(e.value("sha256", "").size() == 64);
  // Overwrite bytes in the middle of run 1 (the file still opens and carries the hash).
  const fs::path victim = out / "runs" / RunFileName(1);
  {
    std::fstream f(victim, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(victim) / 2));
    f << std::string(64, '\x5a');
  }
  REQUIRE(output::ProbeRunFile(victim, HashOf(out)).ok);
  const Result status = Cli({"status", out.string()}, dir.path);
  CHECK(status.code == 0);
  CHECK_THAT(status.out, Catch::Contains("done       2 "));
  CHECK_THAT(status.out, Catch::Contains("corrupt    1 run file changed since written"));
  const Result reduce = Cli({"reduce", out.string(), "-q"}, dir.path);
  CHECK(reduce.code == 2);
  CHECK_THAT(reduce.err, Catch::Contains("1 run file changed since written"));
  CHECK_THAT(reduce.err, Catch::Contains("runs/000001.h5"));
  CHECK(!fs::exists(out / "summary.csv"));
  const Result resume = Cli({"resume", out.string()}, dir.path);
  CHECK(resume.code == 0);
  CHECK_THAT(resume.err, Catch::Contains("discarded runs/000001.h5: changed since it was written"));
  CHECK(RunFiles(out) == before);
  CheckConsistent(out, dir.path);
  CHECK(Cli({"reduce", out.string(), "-q"}, dir.path).code == 0);
}

TEST_CASE("reduce refuses a campaign.json edited after it was frozen, as status and resume do") {
  TempDir dir("edited");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(2, 0.2));
  const fs::path out = dir / "camp";
  REQUIRE(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
  nlohmann::json frozen = nlohmann::json::parse(Slurp(out / "campaign.json"));
  // A run-defining value (the analysis may change: analysis_test.cc).
  frozen["campaign"]["sampling"]["seed"] = 8;
  WriteJson(out / "campaign.json", frozen);
  for (const char* command : {"reduce", "report", "status", "resume"}) {
    INFO(command);
    const Result r = Cli({command, out.string()}, dir.path);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("changed after it was frozen"));
  }
  CHECK(!fs::exists(out / "summary.csv"));
}

TEST_CASE("A run count no run table can hold is refused at /sampling/runs with exit 2") {
  TempDir dir("huge");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(1, 0.2));
  for (const char* command : {"run", "sample"}) {
    INFO(command);
    std::vector<std::string> args = {command, a.string(), "--set", "/sampling/runs=1000000000"};
    if (std::string(command) == "run") args.insert(args.end(), {"--out", (dir / "out").string()});
    const Result r = Cli(args, dir.path);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("--set: /sampling/runs: must be <= 100000000"));
    CHECK(!fs::exists(dir / "out"));
  }
}

TEST_CASE("A standard error that cannot be written changes no exit code (2>/dev/full)") {
  if (!fs::exists("/dev/full")) {
    WARN("SKIPPED: no /dev/full");
    return;
  }
  TempDir dir("devfull");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(2, 0.2));
  nlohmann::json bad = TinyCampaign(2, 0.2);
  bad["sampling"]["runs"] = 0;
  const fs::path b = WriteJson(dir / "b.json", bad);
  const fs::path out = dir / "out";
  const auto code = [&](const std::vector<std::string>& args) {
    return Wait(StartWithStderr(args, dir.path, "/dev/full")).code;
  };
  CHECK(code({"run", b.string(), "--out", out.string()}) == 2);
  CHECK(code({"config", "check", b.string()}) == 2);
  CHECK(code({"resume", (dir / "nowhere").string()}) == 2);
  CHECK(code({"run", a.string(), "--out", out.string(), "--progress", "plain"}) == 0);
  CheckConsistent(out, dir.path);
  CHECK(code({"run", a.string(), "--out", out.string()}) == 0);  // "continuing it" unprintable
  CHECK(code({"rerun", out.string(), "0", "--out", (out / "x.h5").string()}) == 2);
}

TEST_CASE("SIGHUP stops a campaign like Ctrl-C: the journal ends with campaign_stopped; resume completes") {
  TempDir dir("hup");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(6, 3.0));
  const fs::path out = dir / "out";
  const Proc sup = Start({"run", a.string(), "--out", out.string(), "--workers", "1"}, dir.path);
  for (int i = 0; i < 600 && Listing(out / "runs").empty(); ++i) SleepMs(20);
  ::kill(sup.pid, SIGHUP);
  const Result r = Wait(sup);
  CHECK(r.code == 130);
  const auto journal = testing::Journal(out);
  REQUIRE(!journal.empty());
  CHECK(journal.back()["event"] == "campaign_stopped");
  CHECK(journal.back()["reason"] == "interrupted");
  CHECK(Cli({"resume", out.string()}, dir.path).code == 0);
  CheckConsistent(out, dir.path);
}

TEST_CASE("A diverged run is reported by run as diverged with a file, not as a run without a result") {
  TempDir dir("diverged");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(2, 0.2));
  const fs::path out = dir / "out";
  const Result r = Cli({"run", a.string(), "--out", out.string()}, dir.path,
                       {"ROTORSWEEP_FAULT_INJECT=diverge:1"});
  CHECK(r.code == 3);
  CHECK_THAT(r.out, Catch::Contains("diverged   1 run: the file holds status diverged"));
  CHECK_THAT(r.out, !Catch::Contains("without a result"));
  CHECK(fs::exists(out / "runs" / RunFileName(1)));
}

TEST_CASE("Slurm options accept only Slurm's syntax: no newline or shell character reaches the batch "
          "script") {
  SlurmOptions ok;
  ok.partition = "gpu,long-2";
  ok.account = "mars_heli.team";
  ok.time = "1-02:30:00";
  ok.mem = "16G";
  ok.extra = {"--qos=long", "--constraint=avx2", "--mail-user=a@b.org", "--gres=gpu:1"};
  CHECK(ok.Validate().empty());
  for (const char* t : {"30", "30:00", "2:30:00", "1-2", "1-2:30", "1-2:30:00", "UNLIMITED"}) {
    ok.time = t;
    CHECK(ok.Validate().empty());
  }
  const auto refused = [](auto set) {
    SlurmOptions o;
    set(o);
    return !o.Validate().empty();
  };
  CHECK(refused([](SlurmOptions& o) { o.partition = "debug\ntouch /tmp/pwned"; }));
  CHECK(refused([](SlurmOptions& o) { o.partition = "a b"; }));
  CHECK(refused([](SlurmOptions& o) { o.account = "x;rm"; }));
  CHECK(refused([](SlurmOptions& o) { o.account = "a,b"; }));
  CHECK(refused([](SlurmOptions& o) { o.time = "1:00\n#!"; }));
  CHECK(refused([](SlurmOptions& o) { o.time = "1::0"; }));
  CHECK(refused([](SlurmOptions& o) { o.time = "1-2-3"; }));
  CHECK(refused([](SlurmOptions& o) { o.time = "$(id)"; }));
  CHECK(refused([](SlurmOptions& o) { o.mem = "2G\necho"; }));
  CHECK(refused([](SlurmOptions& o) { o.mem = "G"; }));
  CHECK(refused([](SlurmOptions& o) { o.mem = "2GB"; }));
  CHECK(refused([](SlurmOptions& o) { o.extra = {"--qos=long\ntouch"}; }));
  CHECK(refused([](SlurmOptions& o) { o.extra = {"--comment=`id`"}; }));
  CHECK(refused([](SlurmOptions& o) { o.extra = {"--comment=$HOME"}; }));
}

TEST_CASE("run --backend slurm with an injected newline exits 2 before the directory is claimed") {
  TempDir dir("slurm-bad");
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(1, 0.2));
  const fs::path out = dir / "out";
  for (const char* option : {"--slurm-partition", "--slurm-account", "--slurm-time", "--slurm-mem",
                             "--slurm-extra"}) {
    INFO(option);
    const Result r = Cli({"run", a.string(), "--out", out.string(), "--backend", "slurm",
                          std::string(option) + "=--x\ntouch " + (dir / "pwned").string()}, dir.path);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("--backend slurm: "));
    CHECK(!fs::exists(out));
    CHECK(!fs::exists(dir / "pwned"));
  }
}

}  // namespace
}  // namespace rotorsweep::campaigns
