// `rotorsweep reduce OUT [--check]` and `rotorsweep report OUT [--check]` (docs/reduce.md).
#include <fmt/core.h>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "campaigns/campaign_schema.h"
#include "campaigns/print_stderr.h"
#include "campaigns/store.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "reduce/reduce.h"
#include "reduce/report.h"

namespace rotorsweep::cli {
namespace {

// Reduce only what the campaign wrote: campaign.json must still carry its own hash (an edited
// campaign is refused, as status and resume refuse it) and no run file may differ from the
// SHA-256 journaled when it was written (resume redoes such a file).
void CheckIntegrity(const std::filesystem::path& dir) {
  const campaigns::FrozenCampaign frozen = campaigns::OpenCampaignDirectory(dir);
  const dispersions::RunPlan plan = campaigns::PlanFrozenCampaign(frozen).plan;
  std::vector<std::int64_t> ids;
  ids.reserve(plan.rows.size());
  for (const auto& row : plan.rows) ids.push_back(row.run_id);
  const campaigns::RunScan scan = campaigns::ScanRuns(frozen, ids, /*discard=*/false);
  if (scan.changed.empty()) return;
  std::string names;
  for (const std::int64_t id : scan.changed) {
    if (names.size() > 200) {
      names += ", ...";
      break;
    }
    names += (names.empty() ? "" : ", ") + ("runs/" + campaigns::RunFileName(id));
  }
  throw std::runtime_error(fmt::format(
      "{}: {} run file{} changed since written (SHA-256 differs from the journal: {}); "
      "`rotorsweep resume {}` redoes {}", dir.string(), scan.changed.size(),
      scan.changed.size() == 1 ? "" : "s", names, dir.string(), scan.changed.size() == 1 ? "it" : "them"));
}

int Run(const ReduceCommandOptions& o, bool report) {
  const char* name = report ? "report" : "reduce";
  try {
    std::filesystem::path web;
    if (report) web = reduce::FindWebModules();  // fail before reading thousands of runs
    CheckIntegrity(o.dir);
    reduce::ReduceOptions options;
    options.threads = o.threads;
    if (report) {
      options.keep_tracks = true;
      options.trajectory_dir = std::filesystem::path(o.dir) / "report" / "trajectories";
    }
    const reduce::ReduceResult r = reduce::Reduce(o.dir, options);
    reduce::WriteSummary(r);
    if (report) reduce::WriteReport(r, std::filesystem::path(o.dir) / "report", web);
    if (!o.quiet) {
      fmt::print("{}", reduce::TerminalSummary(r));
      fmt::print("written      {}, {}{}\n", (r.info.dir / "summary.h5").string(), (r.info.dir / "summary.csv").string(),
                 report ? fmt::format(", {}", (r.info.dir / "report" / "index.html").string()) : "");
      fmt::print("time         {:.2f} s reading, {:.2f} s statistics\n", r.read_seconds, r.analysis_seconds);
    }
    if (const int code = CheckExitCode(r.stats, o.check, o.strict); code != kExitOk) {
      std::string names;
      for (const reduce::RequirementResult& q : r.stats.requirements)
        if (q.verdict == (code == kExitRequirementFailed ? reduce::Verdict::kFail : reduce::Verdict::kNotDemonstrable))
          names += (names.empty() ? "\"" : ", \"") + q.name + "\"";
      campaigns::PrintStderr("rotorsweep {}: {} ({}): {}: exit {}\n", name,
                             code == kExitRequirementFailed ? "a requirement failed" : "a requirement is NOT DEMONSTRATED",
                             o.strict ? "--check --strict" : "--check", names, code);
      return code;
    }
    return kExitOk;
  } catch (const std::exception& e) {
    campaigns::PrintStderr("rotorsweep {}: {}\n", name, e.what());
    return kExitBadInput;
  }
}

}  // namespace

int CheckExitCode(const reduce::Statistics& s, bool check, bool strict) {
  if (!check && !strict) return kExitOk;
  bool failed = false, undecided = false;
  for (const reduce::RequirementResult& q : s.requirements) {
    failed |= q.verdict == reduce::Verdict::kFail;
    undecided |= q.verdict == reduce::Verdict::kNotDemonstrable;
  }
  if (failed || s.requirement_failed) return kExitRequirementFailed;
  if (strict && undecided) return kExitRequirementNotDemonstrated;
  return kExitOk;
}

int Reduce(const ReduceCommandOptions& options) { return Run(options, false); }
int Report(const ReduceCommandOptions& options) { return Run(options, true); }

}  // namespace rotorsweep::cli
