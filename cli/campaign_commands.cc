// `rotorsweep sample | run | resume | status | rerun | worker`: thin layers over campaigns/.
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <cstdio>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <variant>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "campaigns/campaign_schema.h"
#include "campaigns/executor.h"
#include "campaigns/mpi_launch.h"
#include "campaigns/print_stderr.h"
#include "campaigns/sequential.h"
#include "campaigns/slurm_executor.h"
#include "campaigns/store.h"
#include "campaigns/supervisor.h"
#include "campaigns/worker.h"
#include "cli/analysis_validation.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/guarded.h"
#include "core/config/error.h"
#include "core/output/run_file.h"
#include "core/scenario/build.h"
#include "reduce/reduce.h"

namespace rotorsweep::cli {
namespace fs = std::filesystem;
namespace {

std::string Join(const std::map<std::string, std::int64_t>& counts) {
  std::string text;
  for (const auto& [name, n] : counts) text += fmt::format("{}{} {}", text.empty() ? "" : ", ", name, n);
  return text.empty() ? "none" : text;
}

// "mm:ss" or "h:mm:ss"; "--:--" when unknown.
std::string ClockText(double seconds) {
  if (!(seconds >= 0) || seconds > 359999) return "--:--";
  const long t = std::lround(seconds);
  return t >= 3600 ? fmt::format("{}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60)
                   : fmt::format("{:02d}:{:02d}", t / 60, t % 60);
}

// "none", or "3 (runs 4, 7, 9)", the first 20 ids named.
std::string RunList(const std::vector<std::int64_t>& ids) {
  if (ids.empty()) return "none";
  std::string text;
  for (std::size_t i = 0; i < ids.size() && i < 20; ++i) text += fmt::format("{}{}", i ? ", " : "", ids[i]);
  if (ids.size() > 20) text += ", ...";
  return fmt::format("{} (run{} {})", ids.size(), ids.size() == 1 ? "" : "s", text);
}

// "48 → 96 → 230 runs, chain 1a2b3c4d5e6f".
std::string GenerationText(const campaigns::FrozenCampaign& frozen) {
  std::string text;
  for (const auto& g : frozen.generations) text += fmt::format("{}{}", text.empty() ? "" : " → ", g.runs);
  return text + fmt::format(" runs, chain {}", frozen.generations.back().chain.substr(0, 12));
}

// The Slurm options: those stored with the campaign's first submission (if any), then the ones given.
campaigns::SlurmOptions SlurmOptionsFor(const CampaignOptions& o, const fs::path& dir) {
  campaigns::SlurmOptions s = campaigns::StoredSlurmOptions(dir).value_or(campaigns::SlurmOptions{});
  if (!o.slurm_partition.empty()) s.partition = o.slurm_partition;
  if (!o.slurm_account.empty()) s.account = o.slurm_account;
  if (!o.slurm_time.empty()) s.time = o.slurm_time;
  if (!o.slurm_mem.empty()) s.mem = o.slurm_mem;
  if (!o.slurm_extra.empty()) s.extra = campaigns::SplitSlurmExtra(o.slurm_extra);
  if (o.runs_per_task > 0) s.runs_per_task = o.runs_per_task;
  if (o.slurm_max_running >= 0) s.max_running = o.slurm_max_running;
  return s;
}

// --backend as given; when continuing without it, slurm if the campaign was last run on Slurm.
std::string BackendFor(const CampaignOptions& o, const fs::path& dir) {
  if (o.backend_given) return o.backend;
  std::string last = "local";
  for (const auto& e : campaigns::ReadJournal(dir / "journal.jsonl"))
    if (e.value("event", "") == "campaign_started") last = e.value("backend", "local");
  return last == "slurm" ? "slurm" : "local";
}

// The Slurm options are checked before the directory is claimed (bad input writes nothing).
void CheckBackendOptions(const CampaignOptions& o, const fs::path& dir, bool resumed) {
  if ((resumed ? BackendFor(o, dir) : o.backend) != "slurm") return;
  const std::vector<std::string> errors = SlurmOptionsFor(o, dir).Validate();
  if (errors.empty()) return;
  std::string text;
  for (const auto& e : errors) text += (text.empty() ? "" : "; ") + e;
  throw std::invalid_argument("--backend slurm: " + text);
}

// --backend mpi in the plain rotorsweep (no MPI executor given): become the MPI launcher
// (campaigns/mpi_launch.h).
void EnterMpiIfAsked(const CampaignOptions& options) {
  if (options.backend == "mpi" && !options.mpi_executor) campaigns::ExecMpiLauncher();
}

int Supervise(const campaigns::ClaimedCampaign& claimed, const campaigns::CampaignSpec& spec,
              const dispersions::RunPlan& plan, const CampaignOptions& options, bool resumed,
              const std::vector<nlohmann::json>& extra_events = {}) {
  const campaigns::FrozenCampaign& frozen = claimed.frozen;
  campaigns::SuperviseOptions so;
  so.lock = claimed.lock.get();
  so.workers = options.workers;
  so.backend = resumed ? BackendFor(options, frozen.dir) : options.backend;
  if (so.backend == "slurm") {
    const campaigns::SlurmOptions slurm = SlurmOptionsFor(options, frozen.dir);
    campaigns::CheckSlurmQueueIdle(frozen.dir, frozen.hash);  // before anything is journaled
    so.make_executor = [slurm, hash = frozen.hash](const campaigns::LocalExecutorOptions& local) {
      campaigns::SlurmExecutorOptions s;
      s.command = local.command;
      s.slurm = slurm;
      s.timeout = local.timeout;
      s.campaign_hash = hash;
      return campaigns::MakeSlurmExecutor(s);
    };
  }
  if (so.backend == "mpi") so.make_executor = options.mpi_executor;
  so.resumed = resumed;
  if (claimed.analysis_updated) so.events_before_start.push_back(*claimed.analysis_updated);
  if (claimed.extended) so.events_before_start.push_back(*claimed.extended);
  for (const auto& e : extra_events) so.events_before_start.push_back(e);
  so.launch = options.launch;
  so.progress = options.progress == "live" ? 1 : options.progress == "plain" ? 0 : -1;
  const campaigns::CampaignTotals t = campaigns::Supervise(frozen, spec, plan, so);
  const std::string dir = frozen.dir.string();
  fmt::print("campaign   {} (hash {})\n", dir, frozen.hash.substr(0, 12));
  fmt::print("runs       {} in {} cell{}: {} to do, {} done before\n", t.runs, plan.cells,
             plan.cells == 1 ? "" : "s", t.to_run, t.already_done);
  if (frozen.generation() > 0) fmt::print("generation {} ({})\n", frozen.generation(), GenerationText(frozen));
  fmt::print("outcomes   {}\n", Join(t.by_outcome));
  if (t.to_run > 0) {
    const double efficiency = t.wall > 0 ? t.run_time_sum / (t.wall * t.workers) : 0.0;
    fmt::print("wall       {:.2f} s on {} worker{}; run time {:.2f} s; efficiency {:.1f} %\n", t.wall,
               t.workers, t.workers == 1 ? "" : "s", t.run_time_sum, 100 * efficiency);
  }
  if (t.failed > t.failed_with_file) {
    const std::int64_t n = t.failed - t.failed_with_file;
    fmt::print("failed     {} run{} without a result (journal.jsonl, logs/)\n", n, n == 1 ? "" : "s");
  }
  if (t.failed_with_file > 0) {
    fmt::print("diverged   {} run{}: the file{} hold{} status diverged (reduce counts {} as done, "
               "not landed)\n", t.failed_with_file, t.failed_with_file == 1 ? "" : "s",
               t.failed_with_file == 1 ? "" : "s", t.failed_with_file == 1 ? "s" : "",
               t.failed_with_file == 1 ? "it" : "them");
  }
  if (t.interrupted) {
    fmt::print("stopped    interrupted; {} run{} missing. Continue with: rotorsweep resume {}\n",
               t.missing, t.missing == 1 ? "" : "s", dir);
  } else if (t.disk_full) {
    fmt::print("stopped    the disk is full; {} run{} missing. Free space, then: rotorsweep "
               "resume {}\n", t.missing, t.missing == 1 ? "" : "s", dir);
  } else if (t.missing > 0) {
    fmt::print("stopped    {} run{} missing. Continue with: rotorsweep resume {}\n", t.missing,
               t.missing == 1 ? "" : "s", dir);
  } else {
    fmt::print("next       rotorsweep report {}   (statistics, landing ellipses, requirements and "
               "the HTML report)\n", dir);
  }
  return t.exit_code;
}

// Whether `dir` holds a frozen campaign (a campaign.json with a hash; a campaign's input file has
// none).
bool HoldsFrozenCampaign(const fs::path& dir) {
  std::error_code ec;
  const fs::path path = dir / "campaign.json";
  if (!fs::is_regular_file(fs::symlink_status(path, ec))) return false;
  std::ifstream in(path, std::ios::binary);
  const nlohmann::json doc = nlohmann::json::parse(in, nullptr, false);
  return doc.is_object() && doc.contains("hash") && doc.contains("campaign") &&
         doc.contains("format_version");
}

// rerun --out: never a file inside a campaign directory (it would replace the campaign's own
// files or runs), never a directory, an existing file only with --force.
void CheckRerunOut(const fs::path& out, bool force) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(out, ec);
  const fs::path folder = fs::weakly_canonical(absolute.parent_path(), ec);
  for (fs::path p = folder; !p.empty(); p = p.parent_path()) {
    if (HoldsFrozenCampaign(p)) {
      throw std::invalid_argument(fmt::format(
          "--out {}: lies inside the campaign directory {}; rerun writes outside campaigns (it "
          "would replace the campaign's own files): choose a path elsewhere", out.string(),
          p.string()));
    }
    if (p == p.parent_path()) break;
  }
  const fs::file_status st = fs::symlink_status(out, ec);
  if (fs::is_directory(fs::status(out, ec))) {
    throw std::invalid_argument(fmt::format("--out {}: is a directory; give a file name", out.string()));
  }
  if (fs::exists(st) && !force) {
    throw std::invalid_argument(fmt::format("--out {}: exists; pass --force to replace it",
                                            out.string()));
  }
}

// --until-decided needs requirements to decide and a design that can grow (before anything runs).
void CheckCanRunUntilDecided(const campaigns::LoadedCampaign& loaded) {
  const nlohmann::json::json_pointer requirements("/analysis/requirements");
  if (!loaded.campaign.contains(requirements) || loaded.campaign.at(requirements).empty()) {
    throw config::ConfigErrors({config::ConfigError{
        loaded.file, "/analysis/requirements",
        "--until-decided runs until every requirement is decided, and the campaign declares none"}});
  }
  if (const std::string why = campaigns::ExtensionRefusal(loaded.spec, loaded.plan.cells); !why.empty()) {
    throw config::ConfigErrors({config::ConfigError{
        loaded.file, "/sampling/method", "--until-decided adds runs, which this campaign cannot: " + why}});
  }
  if (loaded.spec.plan.sampling.method == dispersions::SamplingMethod::kLatinHypercube) {
    throw config::ConfigErrors({config::ConfigError{
        loaded.file, "/sampling/method",
        "--until-decided grows the campaign to geometrically spaced looks, and a latin_hypercube grows only "
        "by integer factors (rotorsweep extend DIR --runs k×N); use /sampling/method = \"sobol\" or "
        "\"monte_carlo\" for --until-decided"}});
  }
}

// The sequential plan of the directory (the journal's last sequential_plan, with the decisions of
// the looks taken since), or a new one from the campaign's current run count.
struct SequentialState {
  campaigns::SequentialDesign design;
  std::vector<nlohmann::json> looks;  // sequential_look events of this plan
  bool stored = false;
};

SequentialState SequentialStateOf(const fs::path& dir, std::int64_t runs, const CampaignOptions& options) {
  SequentialState state;
  for (const auto& e : campaigns::ReadJournal(dir / "journal.jsonl")) {
    const std::string event = e.value("event", "");
    if (event == "sequential_plan") {
      state.design = campaigns::SequentialDesign::FromJournalEvent(e);
      state.looks.clear();
      state.stored = true;
    } else if (event == "sequential_look" && state.stored) {
      state.looks.push_back(e);
    }
  }
  if (state.stored) {
    if (state.design.LookAt(runs) < 0) {
      throw std::invalid_argument(fmt::format(
          "{}: its sequential plan (journal: looks at {} runs) has no look at its {} runs (grown by hand "
          "since?): a look outside the plan would spend error the plan did not reserve, so the verdicts "
          "could not keep their confidence. Reduce it as it is, or run the campaign into a new --out",
          dir.string(), fmt::join(state.design.looks, ", "), runs));
    }
    return state;
  }
  const std::int64_t cap = options.max_runs > 0 ? options.max_runs : 8 * runs;
  state.design = campaigns::PlanLooks(runs, cap, options.looks);
  return state;
}

// `run --until-decided`: look, decide, grow to the next planned look, run, look again.
int UntilDecided(campaigns::ClaimedCampaign claimed, campaigns::PlannedCampaign planned,
                 const CampaignOptions& options) {
  const fs::path dir = claimed.frozen.dir;
  SequentialState state = SequentialStateOf(dir, planned.plan.runs_per_cell, options);
  std::vector<nlohmann::json> plan_event;
  if (!state.stored) plan_event.push_back(state.design.ToJournalEvent());
  fmt::print("sequential {} planned looks at {} runs; each requirement judged at 1 - (1 - C)/{} per look "
             "(Bonferroni over the looks, exact binomial bounds){}\n",
             state.design.planned_looks(), fmt::join(state.design.looks, ", "), state.design.planned_looks(),
             state.stored ? "; continuing the plan in the journal" : "");
  int code = Supervise(claimed, planned.spec, planned.plan, options, claimed.continued, plan_event);
  std::optional<campaigns::SequentialVerdicts> verdicts;
  for (;;) {
    const std::int64_t runs = planned.plan.runs_per_cell;
    const int look = state.design.LookAt(runs);
    reduce::ReduceResult r = reduce::Reduce(dir);
    if (r.missing + r.corrupt + r.foreign > 0 || code == kExitInterrupted) {
      fmt::print("sequential stopped before look {}: {} run{} without a result; `rotorsweep resume {}`, then "
                 "`rotorsweep run ... --until-decided` again continues the plan\n",
                 look + 1, r.missing + r.corrupt + r.foreign, r.missing + r.corrupt + r.foreign == 1 ? "" : "s",
                 dir.string());
      return code == kExitOk ? kExitRunsFailed : code;
    }
    reduce::AnalysisOptions at_look = r.analysis;
    for (auto& q : at_look.requirements) q.confidence = state.design.LookConfidence(q.confidence);
    const reduce::Statistics stats = reduce::Analyse(r.info, at_look, r.table);
    if (!verdicts) {
      verdicts.emplace(stats.requirements.size());
      for (const auto& e : state.looks) {  // the looks of an earlier session of this plan
        std::vector<campaigns::Decision> before;
        for (const auto& d : e.value("decisions", nlohmann::json::array()))
          before.push_back(d == "pass" ? campaigns::Decision::kPass
                           : d == "fail" ? campaigns::Decision::kFail : campaigns::Decision::kOpen);
        if (before.size() == stats.requirements.size()) verdicts->Look(e.value("look", 0), before);
      }
    }
    std::vector<campaigns::Decision> now;
    for (const auto& q : stats.requirements)
      now.push_back(q.verdict == reduce::Verdict::kPass   ? campaigns::Decision::kPass
                    : q.verdict == reduce::Verdict::kFail ? campaigns::Decision::kFail
                                                          : campaigns::Decision::kOpen);
    verdicts->Look(look, now);
    nlohmann::json decisions = nlohmann::json::array(), names = nlohmann::json::array();
    std::string line;
    for (std::size_t i = 0; i < stats.requirements.size(); ++i) {
      const campaigns::Decision d = verdicts->decisions()[i];
      decisions.push_back(campaigns::ToString(d));
      names.push_back(stats.requirements[i].name);
      line += fmt::format("{}{} {}", line.empty() ? "" : ", ", stats.requirements[i].name,
                          d == campaigns::Decision::kPass   ? "PASS"
                          : d == campaigns::Decision::kFail ? "FAIL"
                                                            : "open");
    }
    {
      campaigns::Journal journal(claimed.frozen.JournalPath());  // this process holds the lock
      journal.Append({{"event", "sequential_look"}, {"look", look}, {"runs", runs},
                      {"confidence_factor", 1.0 / state.design.planned_looks()},
                      {"requirements", names}, {"decisions", decisions}});
    }
    fmt::print("look       {}/{} at {} runs: {}\n", look + 1, state.design.planned_looks(), runs, line);
    if (verdicts->AllDecided()) {
      fmt::print("decided    every requirement after {} look{}, {} runs; next: rotorsweep report {}\n", look + 1,
                 look == 0 ? "" : "s", runs, dir.string());
      return code;
    }
    const std::int64_t next = state.design.NextLookAfter(runs);
    if (next < 0) {
      fmt::print("cap        {} runs reached (the last planned look): the open requirements stay NOT "
                 "DEMONSTRATED\n", runs);
      return code;
    }
    claimed = campaigns::ExtendCampaignDirectory(dir, next, std::move(claimed.lock));
    planned = campaigns::PlanFrozenCampaign(claimed.frozen);
    code = Supervise(claimed, planned.spec, planned.plan, options, true);
  }
}

// After a rerun with --set: whether the flight is the campaign's, bit for bit (summary values and
// events of runs/NNNNNN.h5, when it is there and valid).
void PrintFlightComparison(const campaigns::FrozenCampaign& frozen, std::int64_t run_id, const fs::path& out) {
  const fs::path original = frozen.RunPath(run_id);
  if (!output::ProbeRunFile(original, frozen.hash).ok) return;
  try {
    const output::RunFileReader a(original), b(out);
    const auto sa = a.ReadSummary(), sb = b.ReadSummary();
    const auto ea = a.ReadEvents(), eb = b.ReadEvents();
    int differ = 0;
    double worst = 0;
    std::string first;
    for (const auto& [name, m] : sa) {
      const auto it = sb.find(name);
      const double* x = std::get_if<double>(&m.value);
      const double* y = it == sb.end() ? nullptr : std::get_if<double>(&it->second.value);
      const bool same = it != sb.end() && (x && y ? std::memcmp(x, y, sizeof(double)) == 0 : m.value == it->second.value);
      if (same) continue;
      ++differ;
      if (first.empty()) first = name;
      if (x && y && std::isfinite(*x) && std::isfinite(*y))
        worst = std::max(worst, std::abs(*x - *y) / std::max({std::abs(*x), std::abs(*y), 1e-300}));
    }
    bool events_same = ea.size() == eb.size();
    for (std::size_t i = 0; events_same && i < ea.size(); ++i)
      events_same = std::memcmp(&ea[i].time, &eb[i].time, sizeof(double)) == 0 && ea[i].kind == eb[i].kind;
    if (differ == 0 && events_same) {
      fmt::print("flight     the campaign's: summary and events of runs/{} bit for bit\n", campaigns::RunFileName(run_id));
    } else {
      fmt::print("flight     differs from runs/{}: {} of {} summary values (first {}, largest relative "
                 "difference {:.1e}){}. The simulator refreshes every derived signal on the ticks it logs, "
                 "so another /logging/rate moves round-off (docs/campaigns.md); other signals at the "
                 "campaign's rate keep the flight\n",
                 campaigns::RunFileName(run_id), differ, sa.size(), first.empty() ? "-" : first, worst,
                 events_same ? "" : ", and the events");
    }
  } catch (const std::exception& e) {
    campaigns::PrintStderr("rotorsweep rerun: cannot compare with {}: {}\n", original.string(), e.what());
  }
}

}  // namespace

int Extend(const CampaignOptions& options) {
  return Guarded("extend", [&] {
    EnterMpiIfAsked(options);
    {
      const campaigns::FrozenCampaign frozen = campaigns::OpenCampaignDirectory(options.dir);
      ValidateCampaignAnalysis(frozen.campaign, campaigns::CampaignPaths{frozen.dir}.CampaignFile().string(),
                               frozen.dir);
    }
    CheckBackendOptions(options, options.dir, true);
    const campaigns::ClaimedCampaign claimed = campaigns::ExtendCampaignDirectory(options.dir, options.runs);
    const campaigns::PlannedCampaign planned =
        campaigns::PlanFrozenCampaign(claimed.frozen);
    fmt::print("extended   {} to {} runs: generation {}; the {} runs done are kept\n", options.dir,
               planned.plan.runs_per_cell, claimed.frozen.generation(),
               claimed.extended->value("runs_before", std::int64_t{0}));
    return Supervise(claimed, planned.spec, planned.plan, options, true);
  });
}

int Sample(const CampaignOptions& options) {
  return Guarded("sample", [&] {
    const campaigns::LoadedCampaign loaded = campaigns::LoadCampaign(options.files, options.sets);
    if (options.out.empty()) {
      // Through a private temporary file: the writer takes a path.
      char name[] = "/tmp/rotorsweep-plan-XXXXXX";
      const int fd = ::mkstemp(name);
      if (fd < 0) throw std::runtime_error("cannot create a temporary file for the plan");
      ::close(fd);
      dispersions::WritePlanCsv(name, loaded.plan);
      std::ifstream in(name, std::ios::binary);
      std::cout << in.rdbuf();
      std::cout.flush();
      ::unlink(name);
      return kExitOk;
    }
    campaigns::WritePlanFiles(options.out, loaded.plan, loaded.hash);
    fmt::print("{} runs in {} cell{}, {} inputs: {}/plan.csv, {}/plan.json (nothing run)\n",
               loaded.plan.rows.size(), loaded.plan.cells, loaded.plan.cells == 1 ? "" : "s",
               loaded.plan.inputs.size(), options.out, options.out);
    return kExitOk;
  });
}

int RunCampaign(const CampaignOptions& options) {
  return Guarded("run", [&] {
    if (options.dir.empty()) throw std::invalid_argument("--out DIR is required");
    EnterMpiIfAsked(options);
    const campaigns::LoadedCampaign loaded = campaigns::LoadCampaign(options.files, options.sets);
    // The whole campaign is checked before the directory is claimed: analysis included.
    ValidateCampaignAnalysis(loaded.campaign, loaded.file, fs::absolute(loaded.file).parent_path());
    if (options.until_decided) CheckCanRunUntilDecided(loaded);
    CheckBackendOptions(options, options.dir, false);
    campaigns::ClaimedCampaign claimed = campaigns::ClaimCampaignDirectory(options.dir, loaded);
    if (claimed.continued)
      campaigns::PrintStderr("rotorsweep run: {} holds this campaign; continuing it\n", options.dir);
    if (claimed.analysis_updated) {
      fmt::print("analysis   {} holds these runs with another analysis or description: the new ones "
                 "are recorded in campaign.json (journal: analysis_updated); every run is kept\n",
                 options.dir);
    }
    // A directory grown by `extend` has more runs than the campaign file says: its plan is the
    // grown one (the same hash: the same design, more of it).
    const campaigns::PlannedCampaign planned =
        claimed.frozen.generations.empty()
            ? campaigns::PlannedCampaign{loaded.spec, loaded.plan}
            : campaigns::PlanFrozenCampaign(claimed.frozen);
    if (!options.until_decided) return Supervise(claimed, planned.spec, planned.plan, options, claimed.continued);
    return UntilDecided(std::move(claimed), planned, options);
  });
}

int Resume(const CampaignOptions& options) {
  return Guarded("resume", [&] {
    EnterMpiIfAsked(options);
    {
      // The stored analysis (editable in campaign.json) is checked before anything is claimed.
      const campaigns::FrozenCampaign frozen = campaigns::OpenCampaignDirectory(options.dir);
      ValidateCampaignAnalysis(frozen.campaign, campaigns::CampaignPaths{frozen.dir}.CampaignFile().string(),
                               frozen.dir);
    }
    CheckBackendOptions(options, options.dir, true);
    const campaigns::ClaimedCampaign claimed = campaigns::ReclaimCampaignDirectory(options.dir);
    const campaigns::PlannedCampaign planned = campaigns::PlanFrozenCampaign(claimed.frozen);
    return Supervise(claimed, planned.spec, planned.plan, options, true);
  });
}

int Status(const CampaignOptions& options) {
  return Guarded("status", [&] {
    const campaigns::FrozenCampaign frozen = campaigns::OpenCampaignDirectory(options.dir);
    const dispersions::RunPlan plan =
        campaigns::PlanFrozenCampaign(frozen).plan;
    const campaigns::CampaignStatus s = campaigns::ReadStatus(frozen, plan);
    std::int64_t failed = 0;
    for (const auto& [k, n] : s.failed_without_file) failed += n;
    fmt::print("campaign   {} (hash {}, created {})\n", frozen.dir.string(),
               frozen.hash.substr(0, 12), frozen.created);
    fmt::print("runs       {} in {} cell{}\n", s.runs, s.cells, s.cells == 1 ? "" : "s");
    if (frozen.generation() > 0) fmt::print("generation {} ({})\n", frozen.generation(), GenerationText(frozen));
    fmt::print("done       {} ({})\n", s.done, Join(s.by_status));
    fmt::print("failed     {} without a file ({})\n", failed, Join(s.failed_without_file));
    fmt::print("pending    {}\n", s.pending);
    if (s.corrupt > 0) {
      fmt::print("corrupt    {} run file{} changed since written (SHA-256 in the journal); resume "
                 "redoes them\n", s.corrupt, s.corrupt == 1 ? "" : "s");
    }
    fmt::print("supervisor {}\n", s.supervisor_running
                                      ? "running" + (s.supervisor_pid.empty() ? "" : " (pid " + s.supervisor_pid + ")")
                                      : std::string("not running"));
    if (s.session_seconds > 0) {
      fmt::print("rate       {:.2f} runs/s ({} run{} ended in {:.1f} s, {} session){}\n", s.rate,
                 s.session_ended_runs, s.session_ended_runs == 1 ? "" : "s", s.session_seconds,
                 s.supervisor_running ? "this" : "the last",
                 s.supervisor_running ? "; ETA " + ClockText(s.eta_seconds) : std::string());
    }
    if (s.supervisor_running) fmt::print("running    {}\n", RunList(s.running));
    bool queued = false;
    if (const auto q = campaigns::QuerySlurmQueue(frozen.dir)) {
      std::string jobs;
      for (const auto& j : q->jobs) jobs += (jobs.empty() ? "" : ",") + j;
      if (!q->error.empty()) fmt::print("slurm      squeue failed: {}\n", q->error);
      else fmt::print("slurm      {} array task{} running, {} queued{}\n", q->running_tasks,
                      q->running_tasks == 1 ? "" : "s", q->pending_tasks,
                      jobs.empty() ? "" : " (jobs " + jobs + ")");
      queued = q->running_tasks + q->pending_tasks > 0;
    }
    if (!s.supervisor_running && !queued && s.pending + failed > 0)
      fmt::print("continue   rotorsweep resume {}\n", frozen.dir.string());
    return kExitOk;
  });
}

int Rerun(const CampaignOptions& options) {
  return Guarded("rerun", [&] {
    if (options.out.empty()) throw std::invalid_argument("--out FILE is required");
    CheckRerunOut(options.out, options.force);
    const campaigns::FrozenCampaign frozen = campaigns::OpenCampaignDirectory(options.dir);
    const campaigns::PlannedCampaign planned =
        campaigns::PlanFrozenCampaign(frozen);
    const dispersions::RunPlan& plan = planned.plan;
    const nlohmann::json scenario = campaigns::RunScenario(frozen, plan, options.run_id, options.sets);  // bad input: exit 2
    if (!options.sets.empty()) {
      // A --set the model refuses (a /logging/signals glob that names no signal, a value out of a
      // cross-field rule) is the user's to fix, exit 2; a run whose own model cannot be built is
      // that run's outcome, reported as the campaign reports it.
      try {
        (void)scenario::BuildSimulationModel(scenario);
      } catch (const std::exception&) {
        bool builds_without = true;
        try {
          (void)scenario::BuildSimulationModel(campaigns::RunScenario(frozen, plan, options.run_id, {}));
        } catch (const std::exception&) {
          builds_without = false;
        }
        if (builds_without) throw;
      }
    }
    campaigns::RunRequest request;
    request.run_id = options.run_id;
    request.sets = options.sets;
    request.out_file = options.out;
    // Other logging (a rate, all signals, a glob) changes what is logged, never the flight: keep the
    // time series even where the campaign's /outputs kept none.
    bool logging = options.timeseries;
    for (const auto& set : options.sets) logging = logging || set.rfind("/logging", 0) == 0;
    if (logging) request.timeseries = true;
    const campaigns::RunResult r = campaigns::ExecuteRun(frozen, planned.spec, plan, request);
    if (r.exit_code == campaigns::kWorkerResult || r.exit_code == campaigns::kWorkerNumerical) {
      fmt::print("run {}: {} — {}\noutput {}\n", options.run_id, r.status, r.reason, options.out);
      if (!options.sets.empty()) PrintFlightComparison(frozen, options.run_id, options.out);
    } else {
      campaigns::PrintStderr("rotorsweep rerun: run {}: {}: {}\n", options.run_id,
                 campaigns::FailureName(r.failure), r.reason);
    }
    return r.exit_code == campaigns::kWorkerResult ? kExitOk : kExitRunsFailed;
  });
}

int Worker(const CampaignOptions& options) {
  return campaigns::WorkerMain(options.dir, options.run_id, options.attempt);
}

int SlurmTask(const CampaignOptions& options) {
  return Guarded("slurm-task", [&] {
    campaigns::SlurmTaskOptions o;
    o.out_dir = options.dir;
    o.items = campaigns::ParseSlurmItems(options.slurm_items);
    o.fragment = options.slurm_fragment;
    o.host = options.slurm_host;
    o.task = options.slurm_task;
    o.timeout = options.slurm_timeout;
    return campaigns::SlurmTaskMain(o);
  });
}

}  // namespace rotorsweep::cli
