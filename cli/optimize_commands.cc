// `rotorsweep optimize` and `rotorsweep worst-case` (optimize_commands.h).
#include "cli/optimize_commands.h"

#include <fmt/core.h>

#include <cmath>
#include <cstdio>
#include <exception>

#include "campaigns/mpi_launch.h"
#include "campaigns/print_stderr.h"
#include "campaigns/slurm_executor.h"
#include "campaigns/store.h"
#include "cli/exit_codes.h"
#include "cli/guarded.h"
#include "core/config/error.h"
#include "optimize/search.h"
#include "optimize/spec.h"
#include "reduce/display.h"

namespace rotorsweep::cli {
namespace {

optimize::SearchOptions SearchOptionsOf(const OptimizeCommandOptions& o) {
  if (o.out.empty()) throw std::invalid_argument("--out DIR is required");
  if (o.backend == "mpi" && !o.mpi_executor) campaigns::ExecMpiLauncher();
  if (o.backend != "local" && o.backend != "mpi" && o.backend != "slurm") {
    throw std::invalid_argument(fmt::format("--backend {}: optimize and worst-case run on local, "
                                            "slurm or mpi", o.backend));
  }
  optimize::SearchOptions s;
  if (o.backend == "slurm") {
    // Each evaluation's first submission takes these; a continued evaluation keeps its own.
    campaigns::SlurmOptions& slurm = s.execution.slurm;
    if (!o.slurm_partition.empty()) slurm.partition = o.slurm_partition;
    if (!o.slurm_account.empty()) slurm.account = o.slurm_account;
    if (!o.slurm_time.empty()) slurm.time = o.slurm_time;
    if (!o.slurm_mem.empty()) slurm.mem = o.slurm_mem;
    if (!o.slurm_extra.empty()) slurm.extra = campaigns::SplitSlurmExtra(o.slurm_extra);
    if (o.runs_per_task > 0) slurm.runs_per_task = o.runs_per_task;
    if (o.slurm_max_running >= 0) slurm.max_running = o.slurm_max_running;
    std::string text;
    for (const std::string& e : slurm.Validate()) text += (text.empty() ? "" : "; ") + e;
    if (!text.empty()) throw std::invalid_argument("--backend slurm: " + text);
  }
  s.out = o.out;
  s.quiet = o.quiet;
  s.execution.workers = o.workers;
  s.execution.launch = o.launch;
  s.execution.backend = o.backend;
  if (o.backend == "mpi") s.execution.make_executor = o.mpi_executor;
  return s;
}

std::string G(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "no value"; }

}  // namespace

int Optimize(const OptimizeCommandOptions& options) {
  return Guarded("optimize", [&] {
    const optimize::SearchOptions search = SearchOptionsOf(options);
    const optimize::Problem problem =
        optimize::LoadProblem(options.files, options.sets, optimize::Section::kOptimize);
    const optimize::OptimizeResult r = optimize::RunOptimize(problem, search);
    const optimize::OptimizeSpec& s = *problem.optimize;
    if (r.interrupted) {
      fmt::print("stopped    interrupted after {} evaluations; run the same command to resume\n",
                 r.evaluations.size());
      return r.exit_code;
    }
    if (r.best < 0) {
      fmt::print("no evaluation finished\n");
      return r.exit_code;
    }
    const optimize::Evaluation& b = r.evaluations[static_cast<std::size_t>(r.best)];
    fmt::print("optimum    evaluation {} of {} ({}; NLopt {}){}\n", b.index, r.evaluations.size(),
               s.algorithm.name, r.nlopt_result, b.feasible ? "" : " — NO FEASIBLE DESIGN, the least violating");
    for (std::size_t i = 0; i < s.design.size(); ++i)
      fmt::print("           {} = {:.6g} {}\n", s.design[i].pointer, b.x[i] / s.design[i].unit_si,
                 s.design[i].unit);
    fmt::print("objective  {} {} = {} {} on the optimiser's {} runs\n", optimize::ToString(s.objective.statistic),
               s.objective.metric, G(b.objective), s.objective.unit, b.n + b.n_without_value);
    const optimize::Verification& v = r.verification;
    fmt::print("verified   {} runs (seed {}): {} {} [{}, {}] ({})\n", v.runs, v.seed, G(v.objective.value),
               s.objective.unit, G(v.objective_bound.lower), G(v.objective_bound.upper), v.objective_bound.method);
    for (const auto& q : v.verdicts)
      fmt::print("           {}: {}\n", q.at("name").get<std::string>(), q.at("verdict").get<std::string>());
    fmt::print("wall       {:.1f} s ({:.1f} s flying)\nreport     {}/report/index.html, {}/result.json\n",
               r.wall, r.fly_wall, options.out, options.out);
    return r.exit_code;
  });
}

int WorstCase(const OptimizeCommandOptions& options) {
  return Guarded("worst-case", [&] {
    const optimize::SearchOptions search = SearchOptionsOf(options);
    const optimize::Problem problem =
        optimize::LoadProblem(options.files, options.sets, optimize::Section::kWorstCase);
    const optimize::WorstCaseResult r = optimize::RunWorstCase(problem, search);
    const optimize::WorstCaseSpec& w = *problem.worst_case;
    if (r.interrupted) {
      fmt::print("stopped    interrupted; run the same command to resume\n");
      return r.exit_code;
    }
    // In the user's units: the ones the campaign wrote for each input, degrees for angles.
    auto shown = [](double si, const reduce::DisplayUnit& u) {
      return std::isfinite(si) ? reduce::FormatWithUnit(si, u) : std::string("no value");
    };
    fmt::print("worst case {} = {} ({} evaluations; NLopt {})\n", w.metric, shown(r.value, w.shown),
               r.evaluations.size(), r.nlopt_result);
    for (const optimize::WorstInput& in : r.inputs) {
      const reduce::DisplayUnit& u = in.input.shown;
      fmt::print("           {} = {}  (searched {} .. {}, nominal {})\n", in.input.pointer, shown(in.value, u),
                 shown(in.input.lower, u), shown(in.input.upper, u), shown(in.input.nominal, u));
    }
    fmt::print("replay     {}/{}: {} ({}); rotorsweep rerun {}/{} 0 --out worst.h5\n", options.out,
               r.replay_dir, shown(r.replay_value, w.shown), r.replay_outcome, options.out, r.replay_dir);
    fmt::print("note       a worst case found by search, not a proof that none is worse\n");
    fmt::print("wall       {:.1f} s ({:.1f} s flying)\nreport     {}/report/index.html, {}/result.json\n",
               r.wall, r.fly_wall, options.out, options.out);
    return r.exit_code;
  });
}

}  // namespace rotorsweep::cli
