// The rotorsweep command line: CLI11 parsing and dispatch only; the work is in cli/commands.h.
#include "cli/cli.h"

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cstdio>
#include <exception>
#include <functional>
#include <string>

#include "campaigns/print_stderr.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/optimize_commands.h"
#include "core/version.h"

namespace rotorsweep::cli {
namespace {

std::string VersionText() {
  return fmt::format("rotorsweep {} (git {})", Version(), GitRevision());
}

// A whole number of at least `min`. CLI11's NonNegativeNumber / PositiveNumber name their range
// with the largest double written out in full (300 digits) when a value is refused.
CLI::Validator WholeNumberAtLeast(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        std::size_t used = 0;
        long long value = 0;
        try {
          value = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || value < min) {
          return fmt::format("must be a whole number >= {}, got {}", min,
                             text.size() > 40 ? text.substr(0, 40) + "..." : text);
        }
        return "";
      },
      fmt::format("INT>={}", min));
}

// reduce and report (docs/reduce.md).
void AddReduceCommands(CLI::App& app, ReduceCommandOptions& r, std::function<void()>& action, int& code) {
  auto add_common = [&r](CLI::App* sub) {
    sub->add_option("dir", r.dir, "Campaign directory (made by `rotorsweep run`)")->required();
    sub->add_flag("--check", r.check, "Exit 4 if a declared requirement fails");
    sub->add_flag("--strict", r.strict,
                  "With --check (implied): also exit 5 if a requirement is NOT DEMONSTRATED (for CI gates)");
    sub->add_option("-j,--threads", r.threads, "Reader threads (default: all cores)")
        ->check(WholeNumberAtLeast(0));
    sub->add_flag("-q,--quiet", r.quiet, "No terminal summary");
  };
  auto* reduce = app.add_subcommand(
      "reduce", "Summary table, landing ellipses, containment, requirements, statistics, clearance "
                "(exit 4 with --check if a requirement fails; 5 with --check --strict if one is not demonstrated)");
  add_common(reduce);
  reduce->callback([&] { action = [&] { code = Reduce(r); }; });
  auto* report = app.add_subcommand(
      "report", "Everything reduce does, plus OUT/report/index.html (self-contained, offline), "
                "report.json and per-run pose CSVs");
  add_common(report);
  report->callback([&] { action = [&] { code = Report(r); }; });
}

void AddConfigCommands(CLI::App& app, ConfigOptions& config, std::function<void()>& action,
                       int& code) {
  auto* cfg = app.add_subcommand("config", "Check, dump and explain configuration files");
  cfg->require_subcommand(1);
  auto add_kind = [&config](CLI::App* sub) {
    sub->add_option_function<std::string>(
           "--kind",
           [&config](const std::string& k) {
             config.kind = k == "scenario"   ? ConfigKind::kScenario
                           : k == "campaign" ? ConfigKind::kCampaign
                                             : ConfigKind::kAuto;
           },
           "Schema to read against: auto (default: a file with a top-level \"scenario\" or "
           "\"sampling\" is a campaign), scenario, campaign")
        ->check(CLI::IsMember({"auto", "scenario", "campaign"}));
  };
  auto add_files = [&config](CLI::App* sub) {
    sub->add_option("files", config.files, "JSON files, merged in order (later wins)")
        ->required();
    sub->add_option("--set", config.sets,
                    "Override a value: /json/pointer=value (JSON, or a string when not JSON)");
  };

  auto* check = cfg->add_subcommand("check", "Validate files; print every error (exit 2 if any)");
  add_files(check);
  add_kind(check);
  check->callback([&] { action = [&] { code = ConfigCheck(config); }; });

  auto* dump = cfg->add_subcommand(
      "dump", "Print the fully resolved configuration: defaults filled in, SI values");
  add_files(dump);
  add_kind(dump);
  dump->add_option("-o,--out", config.out, "Write to this file instead of standard output");
  dump->callback([&] { action = [&] { code = ConfigDump(config); }; });

  auto* explain = cfg->add_subcommand(
      "explain", "Every option under a JSON pointer: type, unit, default, range, meaning");
  explain->add_option("pointer", config.pointer, "JSON pointer, e.g. /vehicle/rotors");
  add_kind(explain);
  explain->add_flag("--markdown", config.markdown, "Markdown output (as in docs/)");
  explain->callback([&] { action = [&] { code = ConfigExplain(config); }; });
}

// sample, run, resume, status, rerun and the hidden worker (docs/campaigns.md).
void AddCampaignCommands(CLI::App& app, CampaignOptions& c, std::function<void()>& action,
                         int& code) {
  auto add_execution = [&c](CLI::App* sub) {
    sub->add_option("-w,--workers", c.workers,
                    "Worker processes at once (default: the campaign's execution.workers; 0 there: "
                    "every core)")->check(WholeNumberAtLeast(0));
    sub->add_option("--backend", c.backend,
                    "Executor: local, slurm (job arrays), mpi (under mpirun): docs/cluster.md")
        ->check(CLI::IsMember({"local", "slurm", "mpi"}))
        ->each([&c](const std::string&) { c.backend_given = true; });
    sub->add_option("--slurm-partition", c.slurm_partition, "Slurm partition (default: the site's)");
    sub->add_option("--slurm-account", c.slurm_account, "Slurm account");
    sub->add_option("--slurm-time", c.slurm_time, "Time limit of one array task (Slurm syntax: "
                                                  "minutes, H:MM:SS, D-HH)");
    sub->add_option("--slurm-mem", c.slurm_mem, "Memory of one array task (Slurm syntax: 2G)");
    sub->add_option("--runs-per-task", c.runs_per_task,
                    "Runs one Slurm array task works in turn (default 10; size it so a task "
                    "lasts minutes: docs/cluster.md)")->check(WholeNumberAtLeast(1));
    sub->add_option("--slurm-max-running", c.slurm_max_running,
                    "Array tasks running at once (%M throttle; 0 = no throttle)")
        ->check(WholeNumberAtLeast(0));
    sub->add_option("--slurm-extra", c.slurm_extra,
                    "More sbatch arguments, blank-separated (e.g. \"--qos=long --constraint=avx2\")");
    sub->add_option("--progress", c.progress, "Progress display: auto (live line on a terminal), "
                                              "live, plain")
        ->check(CLI::IsMember({"auto", "live", "plain"}));
    sub->add_option("--launch", c.launch,
                    "Local backend: pool (default: W worker processes forked from the supervisor, "
                    "each doing runs in turn; a crash or timeout ends only its run), fork (a process "
                    "forked per run), spawn (a fresh `rotorsweep worker` process per run); "
                    "identical files")
        ->check(CLI::IsMember({"fork", "pool", "spawn"}));
  };
  auto* sample = app.add_subcommand("sample", "Print or write a campaign's run table; runs nothing");
  sample->add_option("campaign", c.files, "Campaign JSON files, merged in order")->required();
  sample->add_option("--set", c.sets, "Override a campaign value: /json/pointer=value");
  sample->add_option("-o,--out", c.out, "Write plan.csv and plan.json into this directory");
  sample->callback([&] { action = [&] { code = Sample(c); }; });

  auto* run = app.add_subcommand(
      "run", "Run a campaign into a directory (exit 0 all runs have results, 3 some failed, 130 "
             "interrupted)");
  run->add_option("campaign", c.files, "Campaign JSON files, merged in order")->required();
  run->add_option("-o,--out", c.dir, "Campaign directory")->required();
  run->add_option("--set", c.sets, "Override a campaign value: /json/pointer=value");
  add_execution(run);
  run->add_flag("--until-decided", c.until_decided,
                "Add runs in planned looks until every requirement is PASS or FAIL at its confidence "
                "(Bonferroni over the looks on exact bounds: docs/reduce.md), or --max-runs");
  run->add_option("--max-runs", c.max_runs, "--until-decided: the cap, the last look (default 8 x the "
                                            "campaign's runs)")->check(WholeNumberAtLeast(2));
  run->add_option("--looks", c.looks, "--until-decided: planned looks, the first at the campaign's runs "
                                      "(default 5)")->check(CLI::Range(2, 50));
  run->callback([&] { action = [&] { code = RunCampaign(c); }; });

  auto* extend = app.add_subcommand(
      "extend", "Grow a campaign (monte_carlo, sobol; latin_hypercube by an integer factor) to more runs; its runs "
                "stay and are not recomputed");
  extend->add_option("dir", c.dir, "Campaign directory")->required();
  extend->add_option("--runs", c.runs, "Runs per cell after the extension (a latin_hypercube: k × its runs)")->required()->check(WholeNumberAtLeast(2));
  add_execution(extend);
  extend->callback([&] { action = [&] { code = Extend(c); }; });

  auto* resume = app.add_subcommand("resume", "Run only the missing runs of a campaign directory");
  resume->add_option("dir", c.dir, "Campaign directory")->required();
  add_execution(resume);
  resume->callback([&] { action = [&] { code = Resume(c); }; });

  auto* status = app.add_subcommand("status", "Progress of a campaign directory");
  status->add_option("dir", c.dir, "Campaign directory")->required();
  status->callback([&] { action = [&] { code = Status(c); }; });

  auto* rerun = app.add_subcommand(
      "rerun", "Re-run one run of a campaign (bit-identical to its file without --set)");
  rerun->add_option("dir", c.dir, "Campaign directory")->required();
  rerun->add_option("run_id", c.run_id, "Run id")->required()->check(WholeNumberAtLeast(0));
  rerun->add_option("-o,--out", c.out, "Run file to write (not inside a campaign directory)")
      ->required();
  rerun->add_flag("--force", c.force, "Replace --out if it exists");
  rerun->add_option("--set", c.sets, "Override a value of the run's scenario: /json/pointer=value "
                                     "(/logging/... changes what is logged, not the flight)");
  rerun->add_flag("--timeseries", c.timeseries,
                  "Keep the time series even if the campaign's /outputs kept none for this run "
                  "(implied by a --set under /logging)");
  rerun->callback([&] { action = [&] { code = Rerun(c); }; });

  auto* worker = app.add_subcommand("worker", "");  // hidden: one run, started by an executor
  worker->group("");
  worker->add_option("dir", c.dir)->required();
  worker->add_option("run_id", c.run_id)->required();
  worker->add_option("--attempt", c.attempt);
  worker->callback([&] { action = [&] { code = Worker(c); }; });
  auto* task = app.add_subcommand("slurm-task", "");  // hidden: one Slurm array task's runs
  task->group("");
  task->add_option("dir", c.dir)->required();
  task->add_option("--items", c.slurm_items)->required();
  task->add_option("--fragment", c.slurm_fragment)->required();
  task->add_option("--host", c.slurm_host);
  task->add_option("--task", c.slurm_task);
  task->add_option("--timeout", c.slurm_timeout);
  task->callback([&] { action = [&] { code = SlurmTask(c); }; });
}

}  // namespace

int Main(int argc, char** argv, const campaigns::ExecutorFactory& mpi_executor) {
  CLI::App app{
      "rotorsweep: Monte Carlo and trade studies for rotorcraft.\n"
      "Exit codes: 0 ok, 2 bad input, 3 runs failed or simulation diverged, 4 requirement "
      "failed, 130 interrupted.",
      "rotorsweep"};
  app.set_version_flag("--version", VersionText());
  app.require_subcommand(1);

  std::function<void()> action;
  int code = kExitOk;
  ConfigOptions config;

  AnalysisOptions analysis;
  auto* trim = app.add_subcommand(
      "trim", "Hover trim of a scenario's vehicle: channels, rotor loads, control effectiveness");
  trim->add_option("files", analysis.files, "Scenario JSON files, merged in order")->required();
  trim->add_option("--set", analysis.sets, "Override: /json/pointer=value");
  trim->callback([&] { action = [&] { code = Trim(analysis); }; });
  auto* lin = app.add_subcommand(
      "linearize", "Bare-airframe state-space model about hover (resolved blades: f averaged over a blade passage)");
  lin->add_option("files", analysis.files, "Scenario JSON files, merged in order")->required();
  lin->add_option("--set", analysis.sets, "Override: /json/pointer=value");
  lin->add_option("--height", analysis.height, "Hover height above ground, m (default 10)");
  lin->add_option("-o,--out", analysis.out, "Write A, B, names and eigenvalues as JSON");
  lin->callback([&] { action = [&] { code = Linearize(analysis); }; });
  CampaignOptions campaign;
  campaign.mpi_executor = mpi_executor;
  AddCampaignCommands(app, campaign, action, code);
  ReduceCommandOptions reduce;
  AddReduceCommands(app, reduce, action, code);
  // optimize and worst-case (docs/optimize.md).
  OptimizeCommandOptions opt;
  opt.mpi_executor = mpi_executor;
  for (const bool worst : {false, true}) {
    auto* sub = app.add_subcommand(
        worst ? "worst-case" : "optimize",
        worst ? "Search the dispersed inputs for the worst margin (/worst_case): screening, NLopt, "
                "replay (exit 0 found, 2 bad input, 130 interrupted: run it again to resume)"
              : "Optimise design variables under dispersions (/optimize), then verify the optimum "
                "(exit 0 feasible, 2 bad input, 3 none feasible, 130 interrupted: run it again)");
    sub->add_option("campaign", opt.files, "Campaign JSON files, merged in order")->required();
    sub->add_option("-o,--out", opt.out, "Optimisation directory (the same one resumes)")->required();
    sub->add_option("--set", opt.sets, "Override a campaign value: /json/pointer=value");
    sub->add_option("-w,--workers", opt.workers, "Worker processes at once (default: the "
                    "campaign's execution.workers; 0 there: every core)")->check(WholeNumberAtLeast(0));
    sub->add_option("--backend", opt.backend, "Executor of every evaluation: local, slurm (a job "
                    "array per evaluation), mpi (under mpirun): docs/optimize.md")
        ->check(CLI::IsMember({"local", "slurm", "mpi"}));
    sub->add_option("--slurm-partition", opt.slurm_partition, "Slurm partition (default: the site's)");
    sub->add_option("--slurm-account", opt.slurm_account, "Slurm account");
    sub->add_option("--slurm-time", opt.slurm_time, "Time limit of one array task (Slurm syntax)");
    sub->add_option("--slurm-mem", opt.slurm_mem, "Memory of one array task (Slurm syntax: 2G)");
    sub->add_option("--runs-per-task", opt.runs_per_task, "Runs one Slurm array task works in turn "
                    "(default 10)")->check(WholeNumberAtLeast(1));
    sub->add_option("--slurm-max-running", opt.slurm_max_running,
                    "Array tasks running at once (%M throttle; 0 = no throttle)")->check(WholeNumberAtLeast(0));
    sub->add_option("--slurm-extra", opt.slurm_extra, "More sbatch arguments, blank-separated");
    sub->add_option("--launch", opt.launch, "Local backend: pool, fork, spawn (as run)")
        ->check(CLI::IsMember({"fork", "pool", "spawn"}));
    sub->add_flag("-q,--quiet", opt.quiet, "No line per evaluation");
    sub->callback([&, worst] { action = [&, worst] { code = worst ? WorstCase(opt) : Optimize(opt); }; });
  }
  AddConfigCommands(app, config, action, code);
  SimOptions sim;
  auto* sim_cmd = app.add_subcommand(
      "sim", "Fly one scenario: a one-screen summary and one HDF5 file (exit 3 if it diverged)");
  sim_cmd->add_option("files", sim.files, "Scenario JSON files, merged in order")->required();
  sim_cmd->add_option("--set", sim.sets, "Override: /json/pointer=value");
  sim_cmd->add_option("-o,--out", sim.out, "Write the run file (HDF5) here");
  sim_cmd->add_flag("--list-signals", sim.list_signals, "List the signals that can be logged");
  sim_cmd->add_flag("-q,--quiet", sim.quiet, "No summary");
  sim_cmd->callback([&] { action = [&] { code = Sim(sim); }; });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version/usage errors
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (action) action();
  } catch (const std::exception& e) {
    campaigns::PrintStderr("rotorsweep: {}\n", e.what());
    return kExitBadInput;
  }
  return code;
}

}  // namespace rotorsweep::cli
