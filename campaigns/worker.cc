// One campaign run in its own process.
#include "campaigns/worker.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <fmt/core.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "campaigns/print_stderr.h"
#include "core/config/loader.h"
#include "core/config/schema.h"
#include "core/output/run_file.h"
#include "core/scenario/build.h"
#include "core/scenario/scenario_schema.h"
#include "core/sim/run_output.h"
#include "core/sim/simulator.h"

namespace rotorsweep::campaigns {
namespace {

// Whether `name` ends with `suffix`; if so, strips it.
bool StripSuffix(std::string& name, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  if (name.size() <= n || name.compare(name.size() - n, n, suffix) != 0) return false;
  name.resize(name.size() - n);
  return true;
}

// Whether ROTORSWEEP_FAULT_INJECT asks for `kind` on this run and attempt. `KIND_first` holds
// only for the first execution of the run in the campaign directory `out_dir`, whatever its
// attempt number: the marker OUT/logs/fault-KIND-NNNNNN, created O_EXCL, records that it happened
// (a requeued Slurm task executes the same attempt again; attempts continue across resumes).
bool FaultRequested(const char* kind, std::int64_t run_id, int attempt, const std::filesystem::path& out_dir) {
  const char* env = std::getenv("ROTORSWEEP_FAULT_INJECT");
  if (!env) return false;
  std::stringstream items(env);
  std::string item;
  while (std::getline(items, item, ',')) {
    const auto colon = item.find(':');
    if (colon == std::string::npos) continue;
    std::string name = item.substr(0, colon);
    const std::string id = item.substr(colon + 1);
    const bool once = StripSuffix(name, "_once");
    const bool first = !once && StripSuffix(name, "_first");
    if (name != kind || id != std::to_string(run_id) || (once && attempt != 1)) continue;
    if (!first) return true;
    const std::filesystem::path marker = out_dir / "logs" / fmt::format("fault-{}-{:06d}", name, run_id);
    const int fd = ::open(marker.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) return false;  // an earlier execution had it
    ::close(fd);
    return true;
  }
  return false;
}

bool IsDiskFull(int err, const std::string& message) {
  return err == ENOSPC || err == EDQUOT || message.find("No space left") != std::string::npos ||
         message.find("errno = 28") != std::string::npos;
}

const dispersions::PlanRow* FindRow(const dispersions::RunPlan& plan, std::int64_t run_id) {
  if (run_id >= 0 && run_id < static_cast<std::int64_t>(plan.rows.size()) &&
      plan.rows[static_cast<std::size_t>(run_id)].run_id == run_id) {
    return &plan.rows[static_cast<std::size_t>(run_id)];
  }
  for (const auto& row : plan.rows)
    if (row.run_id == run_id) return &row;
  return nullptr;
}

}  // namespace

const char* FailureName(FailureKind kind) {
  switch (kind) {
    case FailureKind::kNone: return "";
    case FailureKind::kPhysical: return "physical";
    case FailureKind::kNumerical: return "numerical";
    case FailureKind::kTimeout: return "timeout";
    case FailureKind::kCrash: return "crash";
    case FailureKind::kInfrastructure: return "infrastructure";
  }
  return "";
}

nlohmann::json RunScenario(const FrozenCampaign& frozen, const dispersions::RunPlan& plan,
                           std::int64_t run_id, const std::vector<std::string>& sets) {
  const dispersions::PlanRow* row = FindRow(plan, run_id);
  if (!row) {
    throw std::invalid_argument(fmt::format("run {} is not in the campaign's plan (runs 0..{})",
                                            run_id, plan.rows.size() - 1));
  }
  config::Document doc;
  doc.value = dispersions::ApplyRun(frozen.campaign.at("scenario"), plan, *row);
  const std::string origin = fmt::format("{} run {}", (frozen.dir / "campaign.json").string(), run_id);
  doc.origins.Set("", origin);
  for (const auto& set : sets) config::ApplySet(doc, set);
  return config::ValidateOrThrow(scenario::ScenarioSchema(), doc);
}

RunResult ExecuteRun(const FrozenCampaign& frozen, const CampaignSpec& spec,
                     const dispersions::RunPlan& plan, const RunRequest& request) {
  RunResult result;
  const bool inject = request.fault_injection;
  if (inject && FaultRequested("crash", request.run_id, request.attempt, frozen.dir)) {
    std::signal(SIGSEGV, SIG_DFL);
    std::raise(SIGSEGV);
  }
  if (inject && FaultRequested("hang", request.run_id, request.attempt, frozen.dir)) {
    for (;;) ::pause();
  }
  // The run's scenario and model: a failure here is deterministic (never retried).
  nlohmann::json scenario_json;
  sim::SimulationModel model;  // the simulator keeps a reference: it must outlive it
  std::unique_ptr<sim::Simulator> simulator;
  const dispersions::PlanRow* row = FindRow(plan, request.run_id);
  try {
    scenario_json = RunScenario(frozen, plan, request.run_id, request.sets);
    model = scenario::BuildSimulationModel(scenario_json);
    simulator = std::make_unique<sim::Simulator>(model);
  } catch (const std::exception& e) {
    result.exit_code = row ? kWorkerModelFailed : kWorkerBadCampaign;
    result.failure = row ? FailureKind::kNumerical : FailureKind::kInfrastructure;
    result.reason = fmt::format("the run's model could not be built: {}", e.what());
    return result;
  }
  // Run() ends every numerical failure itself (a diverged status, core/sim/numerical_error.h);
  // an exception out of it is a bug in the kernel, not a result: a crash (no file), which the
  // executors record and retry like a worker killed by a signal (kWorkerSoftwareError).
  sim::SimStatus status;
  try {
    if (inject && FaultRequested("throw", request.run_id, request.attempt, frozen.dir)) {
      throw std::logic_error("thrown on request (ROTORSWEEP_FAULT_INJECT)");
    }
    status = simulator->Run();
  } catch (const std::exception& e) {
    result.exit_code = kWorkerSoftwareError;
    result.failure = FailureKind::kCrash;
    result.reason = fmt::format("the simulation threw (a bug, not a numerical outcome): {}", e.what());
    return result;
  }
  if (inject && FaultRequested("diverge", request.run_id, request.attempt, frozen.dir)) {
    status.outcome = sim::SimOutcome::kDiverged;
    status.component = "fault_injection";
    status.message = "diverged on request (ROTORSWEEP_FAULT_INJECT)";
  }
  result.status = sim::OutcomeName(status.outcome);
  result.reason = status.message;
  result.sim_time = status.time;
  if (status.numerical_failure()) {
    result.failure = FailureKind::kNumerical;
    result.exit_code = kWorkerNumerical;
  } else if (status.outcome == sim::SimOutcome::kCrashed ||
             status.outcome == sim::SimOutcome::kEnvelopeExceeded) {
    result.failure = FailureKind::kPhysical;
  }

  // Inputs as they reached the model: read back from the validated scenario where scalar.
  sim::RunIdentity identity;
  identity.campaign_hash = request.sets.empty() ? frozen.hash : std::string();
  identity.run_id = request.run_id;
  identity.seed = row->seed;
  for (std::size_t k = 0; k < plan.inputs.size(); ++k) {
    const auto& in = plan.inputs[k];
    double value = k < row->values.size() ? row->values[k] : 0.0;
    const nlohmann::json::json_pointer ptr(in.pointer);
    if (scenario_json.contains(ptr) && scenario_json.at(ptr).is_number())
      value = scenario_json.at(ptr).get<double>();
    identity.inputs.push_back({in.name, value, in.unit, in.pointer});
  }
  output::RunFileContent content =
      sim::MakeRunFileContent(*simulator, status, scenario_json.dump(), identity);
  content.attributes.wall_time = 0.0;  // in the journal; keeps files reproducible bit for bit
  content.attributes.extra_doubles["trade_cell"] = row->cell;
  if (result.failure != FailureKind::kNone)
    content.attributes.extra_strings["failure"] = FailureName(result.failure);
  if (!request.sets.empty()) {
    std::string sets;
    for (const auto& s : request.sets) sets += (sets.empty() ? "" : "\n") + s;
    content.attributes.extra_strings["rerun_of"] = fmt::format("{}:{}", frozen.hash, request.run_id);
    content.attributes.extra_strings["rerun_sets"] = sets;
  }
  // Without the time series the file still has the events and warning counters.
  content.timeseries = request.timeseries.value_or(spec.outputs.KeepsTimeSeries(request.run_id, result.status));
  try {
    errno = 0;
    output::RunFileWriter().Write(request.out_file, content);
  } catch (const std::exception& e) {
    const int err = errno;
    result.failure = FailureKind::kInfrastructure;
    result.exit_code = IsDiskFull(err, e.what()) ? kWorkerDiskFull : kWorkerInfrastructure;
    result.reason = fmt::format("cannot write {}: {}", request.out_file.string(), e.what());
  }
  return result;
}

void WarmUpForkedRuns(const FrozenCampaign& frozen, const CampaignSpec& spec,
                      const dispersions::RunPlan& plan, const std::vector<std::int64_t>& run_ids) {
  if (run_ids.empty()) return;
  RunRequest request;
  request.run_id = run_ids.front();
  request.attempt = 0;
  request.sets = {"/simulation/final_time=0.001"};
  request.fault_injection = false;
  request.out_file = output::TemporaryRunFilePath(frozen.dir / "runs" / "warm_up.h5", ::getpid());
  (void)ExecuteRun(frozen, spec, plan, request);
  std::error_code ec;
  std::filesystem::remove(request.out_file, ec);
}

int WorkerMain(const std::filesystem::path& out_dir, std::int64_t run_id, int attempt) {
  // Die with the supervisor; if it is already gone, do nothing.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (const char* pid = std::getenv("ROTORSWEEP_SUPERVISOR_PID")) {
    if (std::to_string(::getppid()) != pid) return kWorkerOrphaned;
  }
  FrozenCampaign frozen;
  PlannedCampaign planned;
  try {
    frozen = OpenCampaignDirectory(out_dir);
    planned = PlanFrozenCampaign(frozen);
  } catch (const std::exception& e) {
    PrintStderr("worker: {}\n", e.what());
    return kWorkerBadCampaign;
  }
  return WorkerRun(frozen, planned.spec, planned.plan, run_id, attempt);
}

int WorkerRun(const FrozenCampaign& frozen, const CampaignSpec& spec,
              const dispersions::RunPlan& plan, std::int64_t run_id, int attempt) {
  RunRequest request;
  request.run_id = run_id;
  request.attempt = attempt;
  request.out_file = frozen.RunPath(run_id);
  const RunResult result = ExecuteRun(frozen, spec, plan, request);
  const nlohmann::json line = {{"status", result.status}, {"reason", result.reason},
                               {"failure", FailureName(result.failure)},
                               {"sim_time", result.sim_time}, {"exit", result.exit_code}};
  fmt::print("rotorsweep-result {}\n", line.dump());
  std::fflush(stdout);
  if (result.exit_code != kWorkerResult) {
    PrintStderr("worker: run {} attempt {}: {} ({}): {}\n", run_id, attempt,
               FailureName(result.failure), result.status.empty() ? "-" : result.status,
               result.reason);
  }
  return result.exit_code;
}

}  // namespace rotorsweep::campaigns
