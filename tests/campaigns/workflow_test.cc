// The analyst's workflow through real `rotorsweep` processes (docs/campaigns.md "Growing a
// campaign", docs/reduce.md "Running until the verdict is decided"): extend, run --until-decided,
// rerun with other logging, the closing line, status and the lock.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <bit>
#include <cstdint>
#include <set>
#include <variant>

#include "campaign_fixture.h"
#include "core/output/run_file.h"

namespace rotorsweep::campaigns::testing {
namespace {

struct FileStamp {
  ino_t inode = 0;
  std::int64_t mtime_ns = 0;
  bool operator==(const FileStamp&) const = default;
};

FileStamp Stamp(const fs::path& p) {
  struct stat st{};
  REQUIRE(::stat(p.c_str(), &st) == 0);
  return {st.st_ino, static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec};
}

// Equal bit for bit (a NaN metric of a run that never landed equals itself).
bool SameBits(const output::SummaryValue& a, const output::SummaryValue& b) {
  if (a.index() != b.index()) return false;
  if (const double* x = std::get_if<double>(&a))
    return std::bit_cast<std::uint64_t>(*x) == std::bit_cast<std::uint64_t>(std::get<double>(b));
  return a == b;
}

std::set<long> StartedRuns(const std::vector<nlohmann::json>& journal) {
  std::set<long> runs;
  for (const auto& e : journal)
    if (e.value("event", "") == "started") runs.insert(e.value("run", -1L));
  return runs;
}

// plan.csv without its header: one line per run.
std::vector<std::string> PlanLines(const fs::path& dir) {
  std::istringstream in(Slurp(dir / "plan.csv"));
  std::vector<std::string> lines;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

void CheckExtension(const std::string& method) {
  TempDir tmp("extend-" + method);
  nlohmann::json c = TinyCampaign(4, 1.0);
  c["sampling"]["method"] = method;
  const fs::path file = WriteJson(tmp / "c.json", c);
  const fs::path dir = tmp / "out";
  REQUIRE(Cli({"run", file.string(), "--out", dir.string(), "--progress", "plain"}, tmp.path).code == 0);
  const std::map<std::string, std::string> before = RunFiles(dir);
  REQUIRE(before.size() == 4);
  std::map<std::string, FileStamp> stamps;
  for (const auto& [name, bytes] : before) stamps[name] = Stamp(dir / "runs" / name);
  const std::string hash = nlohmann::json::parse(Slurp(dir / "campaign.json"))["hash"];

  const Result r = Cli({"extend", dir.string(), "--runs", "7", "--progress", "plain"}, tmp.path);
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("generation 1 (4 → 7 runs") != std::string::npos);
  const std::map<std::string, std::string> after = RunFiles(dir);
  REQUIRE(after.size() == 7);
  // The first runs are the same files, never rewritten, and were not started again.
  for (const auto& [name, bytes] : before) {
    CHECK(after.at(name) == bytes);
    CHECK(Stamp(dir / "runs" / name) == stamps.at(name));
  }
  const auto journal = Journal(dir);
  CHECK(CountEvents(journal, "campaign_extended") == 1);
  for (long id = 0; id < 4; ++id) CHECK(CountEvents(journal, "started", id) == 1);
  for (long id = 4; id < 7; ++id) CHECK(CountEvents(journal, "started", id) == 1);
  // The identity: the same hash (the same design), and the growth recorded as a chain.
  const nlohmann::json frozen = nlohmann::json::parse(Slurp(dir / "campaign.json"));
  CHECK(frozen["hash"] == hash);
  CHECK(frozen["campaign"]["sampling"]["runs"] == 4);
  REQUIRE(frozen["generations"].size() == 2);
  CHECK(frozen["generations"][0]["chain"] == hash);
  CHECK(frozen["generations"][1]["runs"] == 7);
  // The grown plan is the plan a 7-run campaign of the same design samples: the prefix is stable.
  c["sampling"]["runs"] = 7;
  const fs::path seven = WriteJson(tmp / "c7.json", c);
  REQUIRE(Cli({"sample", seven.string(), "--out", (tmp / "plan7").string()}, tmp.path).code == 0);
  CHECK(PlanLines(dir) == PlanLines(tmp / "plan7"));
  // status, resume and reduce see 7 runs.
  const Result s = Cli({"status", dir.string()}, tmp.path);
  CHECK(s.out.find("runs       7 in 1 cell") != std::string::npos);
  CHECK(s.out.find("generation 1") != std::string::npos);
  CHECK(s.out.find("pending    0") != std::string::npos);
  const Result resume = Cli({"resume", dir.string(), "--progress", "plain"}, tmp.path);
  CHECK(resume.code == 0);
  CHECK(resume.out.find("0 to do, 7 done before") != std::string::npos);
  const Result reduce = Cli({"reduce", dir.string()}, tmp.path);
  INFO(reduce.out << reduce.err);
  CHECK(reduce.code == 0);
  CHECK(StartedRuns(Journal(dir)).size() == 7);
  // A run of the original campaign file continues the grown directory, all 7 runs.
  const Result again = Cli({"run", file.string(), "--out", dir.string(), "--progress", "plain"}, tmp.path);
  CHECK(again.code == 0);
  CHECK(again.out.find("0 to do, 7 done before") != std::string::npos);
  // Not growing: refused, nothing written.
  const std::string frozen_text = Slurp(dir / "campaign.json");
  const Result smaller = Cli({"extend", dir.string(), "--runs", "5"}, tmp.path);
  CHECK(smaller.code == 2);
  CHECK(smaller.err.find("has 7 runs already") != std::string::npos);
  CHECK(Slurp(dir / "campaign.json") == frozen_text);
}

TEST_CASE("extend: monte_carlo keeps its runs bit for bit and not recomputed; the plan is a 7-run one's",
          "[workflow]") {
  CheckExtension("monte_carlo");
}

TEST_CASE("extend: sobol keeps its runs bit for bit and not recomputed; the plan is a 7-run one's",
          "[workflow]") {
  CheckExtension("sobol");
}

TEST_CASE("extend: a Latin hypercube is refused with the reason and a design that can grow", "[workflow]") {
  TempDir tmp("extend-lhs");
  nlohmann::json c = TinyCampaign(4, 1.0);
  c["sampling"]["method"] = "latin_hypercube";
  const fs::path file = WriteJson(tmp / "c.json", c);
  const fs::path dir = tmp / "out";
  REQUIRE(Cli({"run", file.string(), "--out", dir.string(), "--progress", "plain"}, tmp.path).code == 0);
  const std::string frozen = Slurp(dir / "campaign.json"), plan = Slurp(dir / "plan.csv");
  const auto files = RunFiles(dir);
  const Result r = Cli({"extend", dir.string(), "--runs", "8"}, tmp.path);
  CHECK(r.code == 2);
  CHECK(r.err.find("campaign.json: cannot extend: /sampling/method is latin_hypercube") != std::string::npos);
  CHECK(r.err.find("strata") != std::string::npos);
  CHECK(r.err.find("\"sobol\"") != std::string::npos);
  CHECK(Slurp(dir / "campaign.json") == frozen);
  CHECK(Slurp(dir / "plan.csv") == plan);
  CHECK(RunFiles(dir) == files);
  // So is --until-decided, before anything is written.
  c["analysis"]["requirements"] = {{{"name", "lands"}, {"metric", "landed"}, {"kind", "probability"},
                                    {"probability", 0.5}}};
  const fs::path with_req = WriteJson(tmp / "r.json", c);
  const Result u = Cli({"run", with_req.string(), "--out", (tmp / "u").string(), "--until-decided"}, tmp.path);
  CHECK(u.code == 2);
  CHECK(u.err.find("/sampling/method") != std::string::npos);
  CHECK_FALSE(fs::exists(tmp / "u"));
}

TEST_CASE("run --until-decided: grows in planned looks until every requirement is decided", "[workflow]") {
  TempDir tmp("until");
  nlohmann::json c = TinyCampaign(4, 1.0);
  // Two requirements every run meets / misses: with K = 3 looks each is judged at 1 - 0.1/3, which 4
  // runs cannot show (0.5^4 = 0.0625 > 0.033) and 8 can (0.5^8 = 0.0039).
  c["analysis"]["requirements"] = {
      {{"name", "low_tilt"}, {"metric", "max_tilt"}, {"kind", "percentile_max"}, {"threshold", "90 deg"},
       {"probability", 0.5}, {"confidence", 0.9}},
      {{"name", "no_tilt"}, {"metric", "max_tilt"}, {"kind", "percentile_max"}, {"threshold", "-1 deg"},
       {"probability", 0.5}, {"confidence", 0.9}}};
  const fs::path file = WriteJson(tmp / "c.json", c);
  const fs::path dir = tmp / "out";
  const Result r = Cli({"run", file.string(), "--out", dir.string(), "--until-decided", "--max-runs", "16",
                        "--looks", "3", "--progress", "plain"}, tmp.path);
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("3 planned looks at 4, 8, 16 runs") != std::string::npos);
  CHECK(r.out.find("look       1/3 at 4 runs: low_tilt open, no_tilt open") != std::string::npos);
  CHECK(r.out.find("look       2/3 at 8 runs: low_tilt PASS, no_tilt FAIL") != std::string::npos);
  CHECK(r.out.find("decided    every requirement after 2 looks, 8 runs") != std::string::npos);
  CHECK(RunFiles(dir).size() == 8);
  const auto journal = Journal(dir);
  CHECK(CountEvents(journal, "sequential_plan") == 1);
  CHECK(CountEvents(journal, "sequential_look") == 2);
  CHECK(CountEvents(journal, "campaign_extended") == 1);
  for (long id = 0; id < 8; ++id) CHECK(CountEvents(journal, "started", id) == 1);
  // Again on the decided directory: the journal's plan is continued, no new plan, no run.
  const Result again = Cli({"run", file.string(), "--out", dir.string(), "--until-decided", "--progress", "plain"},
                           tmp.path);
  INFO(again.out << again.err);
  CHECK(again.code == 0);
  CHECK(again.out.find("continuing the plan in the journal") != std::string::npos);
  CHECK(again.out.find("decided    every requirement") != std::string::npos);
  CHECK(CountEvents(Journal(dir), "sequential_plan") == 1);
  CHECK(RunFiles(dir).size() == 8);
}

// Whether two run files hold the same flight: summary values and events bit for bit.
bool SameFlight(const output::RunFileReader& a, const output::RunFileReader& b) {
  const auto sa = a.ReadSummary(), sb = b.ReadSummary();
  if (sa.size() != sb.size()) return false;
  for (const auto& [name, m] : sa) {
    const auto it = sb.find(name);
    if (it == sb.end() || !SameBits(it->second.value, m.value)) return false;
  }
  const auto ea = a.ReadEvents(), eb = b.ReadEvents();
  if (ea.size() != eb.size()) return false;
  for (std::size_t i = 0; i < ea.size(); ++i)
    if (std::bit_cast<std::uint64_t>(ea[i].time) != std::bit_cast<std::uint64_t>(eb[i].time) || ea[i].kind != eb[i].kind)
      return false;
  return a.ReadAttributes().status == b.ReadAttributes().status;
}

TEST_CASE("rerun: all signals, a glob, --timeseries on a run that kept no time series; the flight bit-identical",
          "[workflow]") {
  TempDir tmp("rerun-log");
  nlohmann::json c = TinyCampaign(2, 6.0);  // airborne: the flight metrics are numbers
  c["outputs"] = {{"timeseries", "none"}};
  const fs::path file = WriteJson(tmp / "c.json", c);
  const fs::path dir = tmp / "out";
  REQUIRE(Cli({"run", file.string(), "--out", dir.string(), "--progress", "plain"}, tmp.path).code == 0);
  const output::RunFileReader original(dir / "runs" / "000001.h5");
  REQUIRE(original.ReadTime().empty());
  REQUIRE(std::get<double>(original.ReadSummary().at("takeoff_time").value) > 0);
  struct Case {
    std::vector<std::string> args;
    std::string only_prefix;  // every logged signal starts with it ("" any)
  };
  const std::vector<Case> cases = {{{"--set", "/logging/signals=[\"*\"]"}, ""},
                                   {{"--set", "/logging/signals=[\"body.*\"]"}, "body."},
                                   {{"--timeseries"}, ""}};
  int k = 0;
  for (const Case& cs : cases) {
    const fs::path out = tmp / ("rerun" + std::to_string(k++) + ".h5");
    std::vector<std::string> args = {"rerun", dir.string(), "1", "--out", out.string()};
    args.insert(args.end(), cs.args.begin(), cs.args.end());
    const Result r = Cli(args, tmp.path);
    INFO(r.out << r.err);
    REQUIRE(r.code == 0);
    const output::RunFileReader rerun(out);
    CHECK(rerun.ReadTime().size() == 61);  // 6 s at the campaign's 10 Hz, both ends
    const auto names = rerun.SignalNames();
    REQUIRE_FALSE(names.empty());
    for (const auto& n : names) CHECK(n.rfind(cs.only_prefix, 0) == 0);
    CHECK(SameFlight(original, rerun));
    if (cs.args.front() == "--set") CHECK(r.out.find("flight     the campaign's: summary and events") != std::string::npos);
  }
  // Another rate: the time series at that rate, and the same flight bit for bit (the simulator logs
  // after the tick has read everything it needs: core/sim/simulator.cc RecordLogRow).
  const fs::path fast = tmp / "fast.h5";
  const Result r = Cli({"rerun", dir.string(), "1", "--out", fast.string(), "--set", "/logging/rate=20 Hz"}, tmp.path);
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  const output::RunFileReader rerun(fast);
  CHECK(rerun.ReadTime().size() == 121);
  CHECK(SameFlight(original, rerun));
  CHECK(r.out.find("flight     the campaign's: summary and events") != std::string::npos);
  // A glob that is no signal is bad input (the scenario's rule), exit 2, nothing written.
  const Result bad = Cli({"rerun", dir.string(), "1", "--out", (tmp / "bad.h5").string(), "--set",
                          "/logging/signals=[\"nosuch.*\"]"}, tmp.path);
  CHECK(bad.code == 2);
  CHECK(bad.err.find("/logging/signals") != std::string::npos);
  CHECK_FALSE(fs::exists(tmp / "bad.h5"));
}

TEST_CASE("The closing line says outcomes; status shows rate, ETA and running runs; .lock keeps no pid",
          "[workflow]") {
  TempDir tmp("closing");
  nlohmann::json c = TinyCampaign(4, 1.0);
  const fs::path file = WriteJson(tmp / "c.json", c);
  const fs::path dir = tmp / "out";
  const Result r = Cli({"run", file.string(), "--out", dir.string(), "--progress", "plain"}, tmp.path,
                       {"ROTORSWEEP_FAULT_INJECT=diverge:2"});
  INFO(r.out << r.err);
  CHECK(r.err.find("4 done: 3 reached final time, 1 numerical failure") != std::string::npos);
  CHECK(r.err.find("4/4 done, 1 failed") == std::string::npos);
  CHECK(Slurp(dir / ".lock").empty());  // the pid left with the supervisor
  const Result s = Cli({"status", dir.string()}, tmp.path);
  CHECK(s.out.find("supervisor not running") != std::string::npos);
  CHECK(s.out.find("runs/s (4 runs ended in") != std::string::npos);

  // While it runs: the supervisor's pid, the rate, an ETA and the runs in flight.
  TempDir tmp2("status");
  nlohmann::json slow = TinyCampaign(3, 1.0);
  slow["execution"]["workers"] = 1;
  const fs::path file2 = WriteJson(tmp2 / "c.json", slow);
  const fs::path dir2 = tmp2 / "out";
  const Proc p = Start({"run", file2.string(), "--out", dir2.string(), "--progress", "plain"}, tmp2.path,
                       {"ROTORSWEEP_FAULT_INJECT=hang:1"});
  std::string seen;
  for (int i = 0; i < 400 && seen.find("running    1 (run 1)") == std::string::npos; ++i) {
    SleepMs(50);
    if (fs::exists(dir2 / "campaign.json")) seen = Cli({"status", dir2.string()}, tmp2.path).out;
  }
  ::kill(p.pid, SIGINT);
  SleepMs(200);
  ::kill(p.pid, SIGINT);
  (void)Wait(p);
  INFO(seen);
  CHECK(seen.find("running    1 (run 1)") != std::string::npos);
  CHECK(seen.find("supervisor running (pid " + std::to_string(p.pid) + ")") != std::string::npos);
  CHECK(seen.find("; ETA ") != std::string::npos);
  CHECK(Slurp(dir2 / ".lock").empty());
}

}  // namespace
}  // namespace rotorsweep::campaigns::testing
