// The runner with real processes: determinism across workers and reruns, kill -9 of workers and
// of the supervisor, hangs, crashes, divergence, Ctrl-C, a disk that fills. Fault injection uses
// the worker-only testing hook ROTORSWEEP_FAULT_INJECT (docs/campaigns.md).
#include <sys/mount.h>

#include <catch2/catch.hpp>

#include <cstdio>

#include "campaign_fixture.h"
#include "core/output/run_file.h"

namespace rotorsweep::campaigns {
namespace {
using namespace testing;

// The hash of a campaign directory.
std::string HashOf(const fs::path& out) {
  return nlohmann::json::parse(Slurp(out / "campaign.json"))["hash"].get<std::string>();
}

// Runs `campaign` undisturbed into dir/name and returns its run files.
std::map<std::string, std::string> Reference(const TempDir& dir, const fs::path& campaign,
                                             const std::string& name) {
  const Result r = Cli({"run", campaign.string(), "--out", (dir / name).string()}, dir.path);
  REQUIRE(r.code == 0);
  return RunFiles(dir / name);
}

// Waits until `out/runs` holds at least n final run files (or the timeout passes).
void WaitForFiles(const fs::path& out, std::size_t n, double timeout_s = 60) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    std::size_t count = 0;
    std::error_code ec;
    for (fs::directory_iterator it(out / "runs", ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".h5") ++count;
    if (count >= n) return;
    SleepMs(20);
  }
}

TEST_CASE("Results are identical for 1 and 2 workers, and rerun reproduces a run bit for bit") {
  TempDir dir("workers");
  const fs::path campaign = WriteJson(dir / "c.json", TinyCampaign(6));
  const Result one = Cli({"run", campaign.string(), "--out", (dir / "w1").string(), "--workers", "1"}, dir.path);
  const Result two = Cli({"run", campaign.string(), "--out", (dir / "w2").string(), "--workers", "2"}, dir.path);
  REQUIRE(one.code == 0);
  REQUIRE(two.code == 0);
  CHECK_THAT(two.out, Catch::Contains("efficiency"));
  const auto files1 = RunFiles(dir / "w1");
  CHECK(files1.size() == 6);
  CHECK(files1 == RunFiles(dir / "w2"));
  // Every way of starting a run's process gives the same bytes (the default is a pool).
  for (const char* launch : {"fork", "spawn"}) {
    const fs::path out = dir / (std::string("launch_") + launch);
    REQUIRE(Cli({"run", campaign.string(), "--out", out.string(), "--workers", "2", "--launch", launch},
                dir.path).code == 0);
    CHECK(RunFiles(out) == files1);
  }
  // A run records the campaign hash, its cell, seed and the inputs that reached the model.
  const output::RunFileData data = output::ReadRunFile(dir / "w2" / "runs" / "000004.h5");
  CHECK(data.attributes.campaign_hash == HashOf(dir / "w2"));
  CHECK(data.attributes.run_id == 4);
  CHECK(data.attributes.seed == 7);
  CHECK(data.attributes.extra_doubles.at("trade_cell") == 0);
  REQUIRE(data.inputs.count("environment.atmosphere.density"));
  CHECK(data.inputs.at("environment.atmosphere.density").pointer == "/environment/atmosphere/density");
  const nlohmann::json scenario = nlohmann::json::parse(data.scenario_json);
  CHECK(data.inputs.at("environment.wind.speed").value ==
        scenario["environment"]["wind"]["speed"].get<double>());
  // rerun without --set: the same bytes; with --set: a different run, not part of the campaign.
  const fs::path again = dir / "again.h5";
  REQUIRE(Cli({"rerun", (dir / "w2").string(), "4", "--out", again.string()}, dir.path).code == 0);
  CHECK(Slurp(again) == files1.at("000004.h5"));
  const fs::path changed = dir / "changed.h5";
  REQUIRE(Cli({"rerun", (dir / "w2").string(), "4", "--out", changed.string(), "--set",
               "/logging/rate=5 Hz"}, dir.path).code == 0);
  CHECK(Slurp(changed) != files1.at("000004.h5"));
  CHECK(!output::ProbeRunFile(changed, HashOf(dir / "w2")).ok);
  CHECK(Cli({"rerun", (dir / "w2").string(), "99", "--out", changed.string()}, dir.path).code == 2);
  // status counts; the journal holds one finished event per run.
  const Result status = Cli({"status", (dir / "w2").string()}, dir.path);
  CHECK_THAT(status.out, Catch::Contains("done       6"));
  const auto journal = Journal(dir / "w2");
  CHECK(CountEvents(journal, "finished") == 6);
  CHECK(CountEvents(journal, "queued") == 6);
  CHECK(journal.back()["event"] == "campaign_stopped");
  CHECK(journal.back()["reason"] == "complete");
}

TEST_CASE("A Slurm array task's process works its items in a pool worker and reports them in its fragment") {
  // What the batch script execs (campaigns/slurm_executor.h), run here without Slurm.
  TempDir dir("slurm_task");
  const fs::path campaign = WriteJson(dir / "c.json", TinyCampaign(4));
  const auto reference = Reference(dir, campaign, "ref");
  for (const auto& [name, bytes] : reference) fs::remove(dir / "ref" / "runs" / name);
  const fs::path fragment = dir / "fragment.jsonl";
  const Result r = Cli({"slurm-task", (dir / "ref").string(), "--items", "2:1 0:1 3:2", "--fragment",
                        fragment.string(), "--host", "node1", "--task", "7_0", "--timeout", "60"},
                       dir.path, {"ROTORSWEEP_FAULT_INJECT=crash:3"});
  CHECK(r.code == 0);
  std::vector<nlohmann::json> events;
  std::ifstream in(fragment);
  for (std::string line; std::getline(in, line);) events.push_back(nlohmann::json::parse(line));
  REQUIRE(events.size() == 6);  // began + ended for each item, in order
  CHECK(events[0]["event"] == "began");
  CHECK(events[0]["run"] == 2);
  CHECK(events[1]["event"] == "ended");
  CHECK(events[1]["rc"] == 0);
  CHECK(events[1]["task"] == "7_0");
  CHECK(events[1]["host"] == "node1");
  CHECK(events[5]["run"] == 3);
  CHECK(events[5]["attempt"] == 2);
  CHECK(events[5]["rc"] == 128 + SIGSEGV);  // the crash, as bash would report it
  CHECK(events[5]["cancelled"] == 0);
  CHECK(Slurp(dir / "ref" / "runs" / "000002.h5") == reference.at("000002.h5"));
  CHECK(Slurp(dir / "ref" / "runs" / "000000.h5") == reference.at("000000.h5"));
  CHECK(!fs::exists(dir / "ref" / "runs" / "000003.h5"));
  // A malformed item is refused before anything runs.
  const Result bad = Cli({"slurm-task", (dir / "ref").string(), "--items", "2:x", "--fragment",
                          (dir / "bad.jsonl").string()}, dir.path);
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Catch::Contains("not RUN:ATTEMPT"));
  CHECK(!fs::exists(dir / "bad.jsonl"));
}

TEST_CASE("kill -9 of random workers: the runs are retried and equal an undisturbed campaign's") {
  TempDir dir("killworkers");
  nlohmann::json j = TinyCampaign(8, 60.0);  // runs of ~0.4 s: long enough to be killed mid-run
  j["execution"]["retries"] = 4;
  const fs::path campaign = WriteJson(dir / "c.json", j);
  const auto reference = Reference(dir, campaign, "ref");
  const fs::path out = dir / "out";
  const Proc sup = Start({"run", campaign.string(), "--out", out.string(), "--workers", "2"}, dir.path);
  int kills = 0;
  unsigned pick = 12345;  // a fixed sequence: which of the running workers to kill
  for (int tries = 0; tries < 400 && kills < 3; ++tries) {
    SleepMs(60);
    const auto workers = ChildrenOf(sup.pid);
    if (workers.empty()) continue;
    pick = pick * 1103515245u + 12345u;
    if (::kill(workers[(pick >> 16) % workers.size()], SIGKILL) == 0) ++kills;
    SleepMs(150);
  }
  const Result r = Wait(sup);
  CHECK(kills == 3);
  CHECK(r.code == 0);
  const auto journal = Journal(out);
  int crash_kills = 0;
  for (const auto& e : journal)
    if (e.value("event", "") == "failed" && e.value("failure", "") == "crash" && e.value("signal", 0) == 9)
      ++crash_kills;
  // A worker that had already finished its run when the signal arrived (kill() still succeeds on
  // an exiting process) ends normally: at least one kill must land, and every one that lands is a
  // crash that is retried.
  CHECK(crash_kills >= 1);
  CHECK(crash_kills <= kills);
  CHECK(CountEvents(journal, "retried") == crash_kills);
  CHECK(RunFiles(out) == reference);
}

TEST_CASE("kill -9 of the supervisor, then resume: no completed run redone, no half-written file taken") {
  TempDir dir("killsupervisor");
  const fs::path campaign = WriteJson(dir / "c.json", TinyCampaign(8, 5.0));
  const auto reference = Reference(dir, campaign, "ref");
  const fs::path out = dir / "out";
  const Proc sup = Start({"run", campaign.string(), "--out", out.string(), "--workers", "1"}, dir.path);
  WaitForFiles(out, 3);
  ::kill(sup.pid, SIGKILL);
  Wait(sup);
  SleepMs(300);  // the worker dies with it (PR_SET_PDEATHSIG)
  std::map<std::string, fs::file_time_type> done;
  for (const auto& [name, bytes] : RunFiles(out)) {
    if (fs::path(name).extension() == ".h5") done[name] = fs::last_write_time(out / "runs" / name);
  }
  REQUIRE(done.size() >= 3);
  REQUIRE(done.size() < 8);
  // Plant a half-written file under a final name and an abandoned temporary file.
  std::string missing;
  for (int id = 0; id < 8; ++id) {
    char name_buf[16];
    std::snprintf(name_buf, sizeof name_buf, "%06d.h5", id);
    const std::string name = name_buf;
    if (!done.count(name)) missing = name;
  }
  const std::string full = reference.at(missing);
  std::ofstream(out / "runs" / missing, std::ios::binary) << full.substr(0, full.size() / 2);
  std::ofstream(out / "runs" / (missing + ".tmp.999999"), std::ios::binary) << full.substr(0, 100);
  const Result status = Cli({"status", out.string()}, dir.path);
  CHECK_THAT(status.out, Catch::Contains("supervisor not running"));
  const std::size_t journal_before = Journal(out).size();

  const Result r = Cli({"resume", out.string()}, dir.path);
  CHECK(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("discarded runs/" + missing));
  const auto journal = Journal(out);
  for (const auto& [name, mtime] : done) {
    INFO(name);
    CHECK(fs::last_write_time(out / "runs" / name) == mtime);
    const long id = std::stol(name.substr(0, 6));
    for (std::size_t k = journal_before; k < journal.size(); ++k)
      CHECK(!(journal[k].value("event", "") == "started" && journal[k].value("run", -1L) == id));
  }
  CHECK(!fs::exists(out / "runs" / (missing + ".tmp.999999")));
  CHECK(RunFiles(out) == reference);
}

TEST_CASE("A hanging run times out, a crash is retried, a divergence is numerical and not retried") {
  // Each way of starting runs: a pool worker that crashes or hangs takes only its own run down.
  const std::string launch = GENERATE("pool", "fork", "spawn");
  INFO("--launch " << launch);
  TempDir dir("faults_" + launch);
  nlohmann::json j = TinyCampaign(6);
  j["execution"]["timeout"] = "4 s";
  j["execution"]["retries"] = 1;
  const fs::path campaign = WriteJson(dir / "c.json", j);
  const fs::path out = dir / "out";
  const Result r = Cli({"run", campaign.string(), "--out", out.string(), "--workers", "2", "--launch", launch},
                       dir.path, {"ROTORSWEEP_FAULT_INJECT=hang:1,crash:2,crash_once:3,diverge:4,throw:5"});
  CHECK(r.code == 3);
  const auto journal = Journal(out);
  auto failures = [&](long run, const std::string& kind) {
    int n = 0;
    for (const auto& e : journal)
      if (e.value("event", "") == "failed" && e.value("run", -1L) == run && e.value("failure", "") == kind) ++n;
    return n;
  };
  CHECK(failures(1, "timeout") == 2);  // attempt 1 and its retry
  CHECK(failures(2, "crash") == 2);
  CHECK(failures(3, "crash") == 1);
  CHECK(CountEvents(journal, "finished", 3) == 1);
  CHECK(failures(4, "numerical") == 1);
  CHECK(CountEvents(journal, "retried", 4) == 0);
  // An exception out of the simulator that is not a NumericalError is a bug: a crash, retried,
  // with the exception's text as the reason — never a "diverged" result (issue 16 item 5).
  CHECK(failures(5, "crash") == 2);
  for (const auto& e : journal) {
    if (e.value("event", "") == "failed" && e.value("run", -1L) == 5) {
      CHECK_THAT(e.value("reason", ""), Catch::Contains("a bug, not a numerical outcome") &&
                                            Catch::Contains("thrown on request"));
    }
  }
  CHECK(!fs::exists(out / "runs" / "000005.h5"));
  // The diverged run still has its file, marked numerical; failed runs keep their logs.
  const output::RunFileData diverged = output::ReadRunFile(out / "runs" / "000004.h5");
  CHECK(diverged.attributes.status == "diverged");
  CHECK(diverged.attributes.extra_strings.at("failure") == "numerical");
  CHECK(!fs::exists(out / "runs" / "000001.h5"));
  CHECK(!fs::exists(out / "runs" / "000002.h5"));
  CHECK(fs::exists(out / "logs" / "000002.log"));
  CHECK(fs::exists(out / "logs" / "000004.log"));
  CHECK(!fs::exists(out / "logs" / "000000.log"));
  const Result status = Cli({"status", out.string()}, dir.path);
  CHECK_THAT(status.out, Catch::Contains("crash 2"));  // runs 2 and 5
  CHECK_THAT(status.out, Catch::Contains("timeout 1"));
  CHECK_THAT(status.out, Catch::Contains("diverged 1"));
  // Without the faults, resume completes the three missing runs only.
  const auto diverged_time = fs::last_write_time(out / "runs" / "000004.h5");
  const Result resumed = Cli({"resume", out.string()}, dir.path);
  CHECK(resumed.code == 0);
  CHECK(RunFiles(out).size() == 6);
  CHECK(fs::last_write_time(out / "runs" / "000004.h5") == diverged_time);
}

TEST_CASE("Ctrl-C lets running runs finish, a second Ctrl-C stops at once; resume completes") {
  TempDir dir("interrupt");
  const fs::path campaign = WriteJson(dir / "c.json", TinyCampaign(8, 5.0));
  const fs::path out = dir / "out";
  {
    const Proc sup = Start({"run", campaign.string(), "--out", out.string(), "--workers", "1"}, dir.path);
    WaitForFiles(out, 1);
    ::kill(sup.pid, SIGINT);
    const Result r = Wait(sup);
    CHECK(r.code == 130);
    CHECK_THAT(r.out, Catch::Contains("rotorsweep resume " + out.string()));
    const auto journal = Journal(out);
    CHECK(journal.back()["event"] == "campaign_stopped");
    CHECK(journal.back()["reason"] == "interrupted");
    CHECK(journal.back()["interrupted_runs"].empty());  // the running run finished
    // Every started run ended with an event: the journal is consistent.
    CHECK(CountEvents(journal, "started") == CountEvents(journal, "finished"));
    CHECK(RunFiles(out).size() < 8);
  }
  {
    const Proc sup = Start({"resume", out.string(), "--workers", "1"}, dir.path,
                           {"ROTORSWEEP_FAULT_INJECT=hang:7,hang:6,hang:5,hang:4,hang:3,hang:2"});
    SleepMs(400);
    ::kill(sup.pid, SIGINT);
    SleepMs(100);
    ::kill(sup.pid, SIGINT);
    const auto t0 = std::chrono::steady_clock::now();
    const Result r = Wait(sup);
    CHECK(r.code == 130);
    CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5));
    const auto journal = Journal(out);
    CHECK(journal.back()["reason"] == "interrupted");
  }
  const Result r = Cli({"resume", out.string()}, dir.path);
  CHECK(r.code == 0);
  CHECK(RunFiles(out).size() == 8);
}

// Unmounts on every exit of the test.
struct Mount {
  fs::path where;
  bool ok = false;
  Mount(const fs::path& p, const std::string& options) : where(p) {
    fs::create_directories(p);
    ok = ::mount("tmpfs", p.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  ~Mount() {
    if (ok) ::umount2(where.c_str(), MNT_DETACH);
  }
};

TEST_CASE("A disk that fills mid-campaign stops the runner cleanly; resume finishes later") {
  TempDir dir("diskfull");
  const fs::path campaign = WriteJson(dir / "c.json", TinyCampaign(8));
  const auto reference = Reference(dir, campaign, "ref");
  const std::size_t file_size = reference.begin()->second.size();
  // Room for campaign.json, plans, journal and about three run files.
  Mount disk(dir / "disk", "size=" + std::to_string(3 * file_size + 48 * 1024));
  if (!disk.ok) {
    WARN("SKIPPED: cannot mount a tmpfs (needs root): the disk-full test did not run");
    return;
  }
  const fs::path out = dir / "disk" / "out";
  const Result r = Cli({"run", campaign.string(), "--out", out.string(), "--workers", "2"}, dir.path);
  CHECK(r.code == 3);
  CHECK_THAT(r.out + r.err, Catch::Contains("resume " + out.string()));
  const auto files = RunFiles(out);
  CHECK(files.size() < 8);
  for (const auto& [name, bytes] : files) {
    INFO(name);
    CHECK(fs::path(name).extension() == ".h5");  // no temporary file left behind
    CHECK(bytes == reference.at(name));          // what was written is complete
  }
  const auto journal = Journal(out);
  bool infrastructure = false;
  for (const auto& e : journal) infrastructure |= e.value("failure", "") == "infrastructure";
  CHECK(infrastructure);
  // Free space, resume.
  REQUIRE(::mount("tmpfs", disk.where.c_str(), "tmpfs", MS_REMOUNT, "size=64m") == 0);
  const Result resumed = Cli({"resume", out.string()}, dir.path);
  CHECK(resumed.code == 0);
  CHECK(RunFiles(out) == reference);
}

}  // namespace
}  // namespace rotorsweep::campaigns
