// The campaign's analysis section against the runs (issue #15 items 5 and 13): the whole campaign,
// units included, is checked before anything runs; an analysis-only change keeps every run (the
// campaign hash covers only what defines the runs); reduce trusts neither an edited campaign.json
// nor an edited plan.csv. Each case drives real `rotorsweep` processes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "campaign_fixture.h"
#include "campaigns/layout/campaign_hash.h"
#include "campaigns/layout/layout.h"
#include "core/output/run_file.h"

namespace rotorsweep::campaigns {
namespace {
using namespace testing;

// TinyCampaign with an analysis: one requirement "max of `metric` below `threshold`" (max_speed for
// the short hops that end before touchdown, whose touchdown speed has no value).
nlohmann::json WithRequirement(nlohmann::json campaign, const nlohmann::json& threshold,
                               const std::string& metric = "touchdown_vertical_speed") {
  campaign["analysis"] = {{"requirements",
                           {{{"name", "soft touchdown"}, {"metric", metric}, {"kind", "max"},
                             {"threshold", threshold}}}}};
  return campaign;
}

nlohmann::json Frozen(const fs::path& out) { return nlohmann::json::parse(Slurp(out / "campaign.json")); }

// The header and the row of run `id` of summary.csv, split at commas.
std::pair<std::vector<std::string>, std::vector<std::string>> SummaryRow(const fs::path& out, int id) {
  std::ifstream in(out / "summary.csv");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = SplitCsvLine(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitCsvLine(line);
    if (!f.empty() && f[0] == std::to_string(id)) return {header, f};
  }
  return {header, {}};
}

TEST_CASE("A bad analysis is refused at run and config check with file and pointer, before any run file exists") {
  TempDir dir("bad_analysis");
  struct Case {
    const char* what;
    nlohmann::json campaign;
    std::string where, rule;
  };
  nlohmann::json bowtie = TinyCampaign(2);
  bowtie["analysis"] = {{"airfield", {{"vertices", {{-8, -6}, {8, 6}, {8, -6}, {-8, 6}}}}}};
  nlohmann::json bad_mesh = TinyCampaign(2);
  bad_mesh["analysis"] = {{"clearance",
                           {{"envelope", {{{"type", "capsule"}, {"p0", {0, 0, 0}}, {"p1", {0, 0, 0.1}}, {"radius", 0.5}}}},
                            {"obstacles", {{{"type", "mesh"}, {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
                                            {"triangles", {{0, 1, 5}}}}}}}}};
  const std::vector<Case> cases = {
      {"a mass threshold on a speed", WithRequirement(TinyCampaign(2), "1 kg"),
       "/analysis/requirements/0/threshold", "is a mass (kg), but metric touchdown_vertical_speed is a velocity (m/s)"},
      {"an unknown metric", WithRequirement(TinyCampaign(2), "1 m/s", "touchdown_vertical_sped"),
       "/analysis/requirements/0/metric", "did you mean \"touchdown_vertical_speed\"?"},
      {"a self-intersecting airfield", bowtie, "/analysis/airfield/vertices", "self-intersects"},
      {"a mesh obstacle whose triangle names no vertex", bad_mesh, "/analysis/clearance/obstacles/0",
       "triangle index 5"},
      {"a metric that needs an airfield", WithRequirement(TinyCampaign(2), 0.0, "airfield_margin"),
       "/analysis/requirements/0/metric", "needs analysis.airfield"},
  };
  int k = 0;
  for (const Case& c : cases) {
    INFO(c.what);
    const fs::path file = WriteJson(dir / ("c" + std::to_string(k) + ".json"), c.campaign);
    const fs::path out = dir / ("out" + std::to_string(k++));
    const Result run = Cli({"run", file.string(), "--out", out.string()}, dir.path);
    CHECK(run.code == 2);
    CHECK_THAT(run.err, Catch::Contains(file.string() + ": " + c.where + ": "));
    CHECK_THAT(run.err, Catch::Contains(c.rule));
    CHECK(!fs::exists(out));  // nothing claimed, nothing run
    const Result check = Cli({"config", "check", file.string()}, dir.path);
    CHECK(check.code == 2);
    CHECK_THAT(check.err, Catch::Contains(c.where));
  }
  // The same threshold in its own unit, or as a bare SI number, is fine.
  for (const nlohmann::json& threshold : {nlohmann::json("2 m/s"), nlohmann::json("200 cm/s"), nlohmann::json(2.0)}) {
    const fs::path file = WriteJson(dir / "ok.json", WithRequirement(TinyCampaign(2), threshold));
    CHECK(Cli({"config", "check", file.string()}, dir.path).code == 0);
  }
}

TEST_CASE("An analysis-only change keeps every run: run records it, resume reruns nothing, reduce judges by it") {
  TempDir dir("analysis_only");
  const fs::path out = dir / "camp";
  const fs::path lenient = WriteJson(dir / "a.json", WithRequirement(TinyCampaign(3, 0.2), "100 m/s", "max_speed"));
  REQUIRE(Cli({"run", lenient.string(), "--out", out.string()}, dir.path).code == 0);
  const auto runs_before = RunFiles(out);
  const std::string hash = Frozen(out)["hash"].get<std::string>();
  const int started = CountEvents(Journal(out), "started");
  CHECK(Cli({"reduce", out.string(), "-q", "--check"}, dir.path).code == 0);

  // A stricter threshold and another description: the same runs.
  nlohmann::json strict_campaign = WithRequirement(TinyCampaign(3, 0.2), "-1 m/s", "max_speed");
  strict_campaign["description"] = "the same runs, judged strictly";
  const fs::path strict = WriteJson(dir / "b.json", strict_campaign);
  const Result rerun = Cli({"run", strict.string(), "--out", out.string()}, dir.path);
  CHECK(rerun.code == 0);
  CHECK_THAT(rerun.out, Catch::Contains("another analysis or description: the new ones are recorded"));
  CHECK_THAT(rerun.out, Catch::Contains("0 to do, 3 done before"));
  const nlohmann::json frozen = Frozen(out);
  CHECK(frozen["hash"] == hash);
  CHECK(frozen["campaign"]["analysis"]["requirements"][0]["threshold"] == "-1 m/s");
  CHECK(frozen["campaign"]["description"] == "the same runs, judged strictly");
  CHECK(CountEvents(Journal(out), "analysis_updated") == 1);
  CHECK(CountEvents(Journal(out), "started") == started);
  CHECK(RunFiles(out) == runs_before);

  const Result resume = Cli({"resume", out.string()}, dir.path);
  CHECK(resume.code == 0);
  CHECK_THAT(resume.out, Catch::Contains("0 to do, 3 done before"));
  CHECK(CountEvents(Journal(out), "started") == started);
  CHECK(RunFiles(out) == runs_before);
  const Result reduce = Cli({"reduce", out.string(), "--check"}, dir.path);
  CHECK(reduce.code == 4);  // judged by the stored, stricter analysis
  CHECK_THAT(reduce.out, Catch::Contains("FAIL"));

  // campaign.json's analysis edited by hand: also no run redone, and reduce uses it.
  nlohmann::json edited = Frozen(out);
  edited["campaign"]["analysis"]["requirements"][0]["threshold"] = 100.0;
  WriteJson(out / "campaign.json", edited);
  CHECK(Cli({"status", out.string()}, dir.path).code == 0);
  CHECK(Cli({"resume", out.string()}, dir.path).code == 0);
  CHECK(CountEvents(Journal(out), "started") == started);
  CHECK(RunFiles(out) == runs_before);
  CHECK(Cli({"reduce", out.string(), "-q", "--check"}, dir.path).code == 0);

  // ... but an edited analysis is checked like a new one: resume and reduce refuse a bad one.
  edited["campaign"]["analysis"]["requirements"][0]["threshold"] = "1 kg";
  WriteJson(out / "campaign.json", edited);
  const std::string campaign_file = (out / "campaign.json").string();
  for (const char* command : {"resume", "reduce"}) {
    INFO(command);
    const Result r = Cli({command, out.string()}, dir.path);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains(campaign_file + ": /analysis/requirements/0/threshold: \"1 kg\" is a mass"));
  }
  CHECK(CountEvents(Journal(out), "started") == started);
}

TEST_CASE("A run-defining change given to run is still another campaign") {
  TempDir dir("run_defining");
  const fs::path out = dir / "camp";
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(2, 0.2));
  REQUIRE(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
  const auto runs_before = RunFiles(out);
  nlohmann::json other = TinyCampaign(2, 0.2);
  other["sampling"]["seed"] = 8;
  const fs::path b = WriteJson(dir / "b.json", other);
  const Result run = Cli({"run", b.string(), "--out", out.string()}, dir.path);
  CHECK(run.code == 2);
  CHECK_THAT(run.err, Catch::Contains("holds another campaign"));
  CHECK(RunFiles(out) == runs_before);

  CHECK(!fs::exists(out / "summary.csv"));
  // The same edit made in campaign.json: hardening_test.cc ("reduce refuses a campaign.json edited
  // after it was frozen").
}

TEST_CASE("A directory made before the hash left analysis out is still resumed and reduced, but keeps its analysis") {
  TempDir dir("legacy");
  const fs::path out = dir / "camp";
  const fs::path a = WriteJson(dir / "a.json", WithRequirement(TinyCampaign(2, 0.2), "100 m/s", "max_speed"));
  REQUIRE(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
  // As the previous definition froze it: the hash of the whole campaign, runs carrying it.
  nlohmann::json frozen = Frozen(out);
  const std::string legacy = LegacyCampaignHash(frozen["campaign"]);
  REQUIRE(legacy != frozen["hash"].get<std::string>());
  frozen["hash"] = legacy;
  WriteJson(out / "campaign.json", frozen);
  fs::remove_all(out / "runs");
  fs::remove(out / "journal.jsonl");
  REQUIRE(Cli({"resume", out.string()}, dir.path).code == 0);
  for (const auto& [name, bytes] : RunFiles(out)) {
    INFO(name);
    CHECK(output::ProbeRunFile(out / "runs" / name, legacy).ok);
  }
  CHECK(Cli({"status", out.string()}, dir.path).code == 0);
  CHECK(Cli({"reduce", out.string(), "-q", "--check"}, dir.path).code == 0);
  const int started = CountEvents(Journal(out), "started");
  const Result same = Cli({"run", a.string(), "--out", out.string()}, dir.path);
  CHECK(same.code == 0);
  CHECK_THAT(same.out, Catch::Contains("0 to do, 2 done before"));
  // Another analysis cannot be recorded there (its runs carry a hash that covers the analysis).
  const fs::path b = WriteJson(dir / "b.json", WithRequirement(TinyCampaign(2, 0.2), "-1 m/s", "max_speed"));
  const Result changed = Cli({"run", b.string(), "--out", out.string()}, dir.path);
  CHECK(changed.code == 2);
  CHECK_THAT(changed.err, Catch::Contains("made before the campaign hash left those out"));
  CHECK_THAT(changed.err, Catch::Contains("run the campaign into a new --out"));
  CHECK(Frozen(out)["hash"] == legacy);
  CHECK(CountEvents(Journal(out), "started") == started);
}

TEST_CASE("reduce takes each run's inputs from its own file, not from an edited plan.csv") {
  TempDir dir("plan_edit");
  const fs::path out = dir / "camp";
  const fs::path a = WriteJson(dir / "a.json", TinyCampaign(2, 0.2));
  REQUIRE(Cli({"run", a.string(), "--out", out.string()}, dir.path).code == 0);
  // Run 1's wind speed in plan.csv replaced by 99.
  std::vector<std::string> lines;
  {
    std::ifstream in(out / "plan.csv");
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  const std::vector<std::string> header = SplitCsvLine(lines.at(0));
  const auto column = std::find(header.begin(), header.end(), "environment.wind.speed [m/s]") - header.begin();
  REQUIRE(column < static_cast<long>(header.size()));
  std::vector<std::string> row = SplitCsvLine(lines.at(2));
  REQUIRE(row.at(0) == "1");
  row.at(column) = "99";
  std::string edited;
  for (std::size_t i = 0; i < row.size(); ++i) edited += (i ? "," : "") + row[i];
  lines.at(2) = edited;
  {
    std::ofstream o(out / "plan.csv");
    for (const auto& l : lines) o << l << "\n";
  }
  REQUIRE(Cli({"reduce", out.string(), "-q"}, dir.path).code == 0);
  const auto [summary_header, summary_row] = SummaryRow(out, 1);
  const auto at = std::find(summary_header.begin(), summary_header.end(), "environment.wind.speed [m/s]") - summary_header.begin();
  REQUIRE(at < static_cast<long>(summary_header.size()));
  REQUIRE(summary_row.size() == summary_header.size());
  double in_file = NAN;
  for (const auto& in : output::RunFileReader(out / "runs" / RunFileName(1)).ReadInputs())
    if (in.first == "environment.wind.speed") in_file = in.second.value;
  REQUIRE(std::isfinite(in_file));
  CHECK(std::stod(summary_row[at]) == Approx(in_file).epsilon(1e-12));
  CHECK(std::stod(summary_row[at]) != 99.0);
}

}  // namespace
}  // namespace rotorsweep::campaigns
