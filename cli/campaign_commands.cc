// `rotorsweep sample | run | resume | status | rerun | worker`: thin layers over campaigns/.
#include <fmt/core.h>

#include <cstdio>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "campaigns/campaign_schema.h"
#include "campaigns/executor.h"
#include "campaigns/mpi_launch.h"
#include "campaigns/print_stderr.h"
#include "campaigns/slurm_executor.h"
#include "campaigns/store.h"
#include "campaigns/supervisor.h"
#include "campaigns/worker.h"
#include "cli/analysis_validation.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "core/config/error.h"

namespace rotorsweep::cli {
namespace fs = std::filesystem;
namespace {

void PrintConfigErrors(const config::ConfigErrors& e) {
  for (const auto& error : e.errors()) campaigns::PrintStderr("{}\n", error.ToString());
  campaigns::PrintStderr("{} error{}; nothing written\n", e.errors().size(),
             e.errors().size() == 1 ? "" : "s");
}

// Runs `body`; turns the documented exceptions into messages and exit codes.
template <class F>
int Guarded(const char* command, F&& body) {
  try {
    return body();
  } catch (const config::ConfigErrors& e) {
    PrintConfigErrors(e);
    return kExitBadInput;
  } catch (const campaigns::StoreError& e) {
    campaigns::PrintStderr("rotorsweep {}: {}\n", command, e.what());
    return e.bad_input() ? kExitBadInput : kExitRunsFailed;
  } catch (const std::invalid_argument& e) {
    campaigns::PrintStderr("rotorsweep {}: {}\n", command, e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    campaigns::PrintStderr("rotorsweep {}: {}\n", command, e.what());
    return kExitRunsFailed;
  }
}

std::string Join(const std::map<std::string, std::int64_t>& counts) {
  std::string text;
  for (const auto& [name, n] : counts) text += fmt::format("{}{} {}", text.empty() ? "" : ", ", name, n);
  return text.empty() ? "none" : text;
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
              const dispersions::RunPlan& plan, const CampaignOptions& options, bool resumed) {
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
  so.launch = options.launch;
  so.progress = options.progress == "live" ? 1 : options.progress == "plain" ? 0 : -1;
  const campaigns::CampaignTotals t = campaigns::Supervise(frozen, spec, plan, so);
  const std::string dir = frozen.dir.string();
  fmt::print("campaign   {} (hash {})\n", dir, frozen.hash.substr(0, 12));
  fmt::print("runs       {} in {} cell{}: {} to do, {} done before\n", t.runs, plan.cells,
             plan.cells == 1 ? "" : "s", t.to_run, t.already_done);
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

}  // namespace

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
    CheckBackendOptions(options, options.dir, false);
    const campaigns::ClaimedCampaign claimed = campaigns::ClaimCampaignDirectory(options.dir, loaded);
    if (claimed.continued)
      campaigns::PrintStderr("rotorsweep run: {} holds this campaign; continuing it\n", options.dir);
    if (claimed.analysis_updated) {
      fmt::print("analysis   {} holds these runs with another analysis or description: the new ones "
                 "are recorded in campaign.json (journal: analysis_updated); every run is kept\n",
                 options.dir);
    }
    return Supervise(claimed, loaded.spec, loaded.plan, options, claimed.continued);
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
    const campaigns::PlannedCampaign planned = campaigns::PlanCampaign(
        claimed.frozen.campaign, (claimed.frozen.dir / "campaign.json").string());
    return Supervise(claimed, planned.spec, planned.plan, options, true);
  });
}

int Status(const CampaignOptions& options) {
  return Guarded("status", [&] {
    const campaigns::FrozenCampaign frozen = campaigns::OpenCampaignDirectory(options.dir);
    const dispersions::RunPlan plan =
        campaigns::PlanOf(frozen.campaign, (frozen.dir / "campaign.json").string());
    const campaigns::CampaignStatus s = campaigns::ReadStatus(frozen, plan);
    std::int64_t failed = 0;
    for (const auto& [k, n] : s.failed_without_file) failed += n;
    fmt::print("campaign   {} (hash {}, created {})\n", frozen.dir.string(),
               frozen.hash.substr(0, 12), frozen.created);
    fmt::print("runs       {} in {} cell{}\n", s.runs, s.cells, s.cells == 1 ? "" : "s");
    fmt::print("done       {} ({})\n", s.done, Join(s.by_status));
    fmt::print("failed     {} without a file ({})\n", failed, Join(s.failed_without_file));
    fmt::print("pending    {}\n", s.pending);
    if (s.corrupt > 0) {
      fmt::print("corrupt    {} run file{} changed since written (SHA-256 in the journal); resume "
                 "redoes them\n", s.corrupt, s.corrupt == 1 ? "" : "s");
    }
    fmt::print("supervisor {}\n", s.supervisor_running ? "running" : "not running");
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
        campaigns::PlanCampaign(frozen.campaign, (frozen.dir / "campaign.json").string());
    const dispersions::RunPlan& plan = planned.plan;
    (void)campaigns::RunScenario(frozen, plan, options.run_id, options.sets);  // bad input: exit 2
    campaigns::RunRequest request;
    request.run_id = options.run_id;
    request.sets = options.sets;
    request.out_file = options.out;
    const campaigns::RunResult r = campaigns::ExecuteRun(frozen, planned.spec, plan, request);
    if (r.exit_code == campaigns::kWorkerResult || r.exit_code == campaigns::kWorkerNumerical) {
      fmt::print("run {}: {} — {}\noutput {}\n", options.run_id, r.status, r.reason, options.out);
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
