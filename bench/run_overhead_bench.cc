// What one campaign run costs besides its flight (docs/performance.md, "Campaign runner"):
//   1. the phases of a run inside a warm process (what a pool worker pays per run): the run's
//      scenario (plan row applied, validated), model build, simulator set-up (hover trim), the
//      flight, the run file's content and its atomic write (with and without fsync);
//   2. what a fresh process pays on top on this machine: the cost of a page fault, copy-on-write
//      after fork and zero-fill, and the page faults of one run in a forked child.
// Usage: run_overhead_bench CAMPAIGN_DIR [REPEATS]   (a directory made by `rotorsweep run`;
// bench/runner_bench.sh passes its near-zero campaign)
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "campaigns/store.h"
#include "campaigns/worker.h"
#include "core/output/run_file.h"
#include "core/scenario/build.h"
#include "core/sim/run_output.h"
#include "core/sim/simulator.h"

namespace {

using namespace rotorsweep;
using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

long MinorFaults() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_minflt;
}

constexpr int kPhases = 7;
const char* const kPhaseNames[kPhases] = {"scenario (plan row, validate)", "model build",
                                          "simulator set-up (hover trim)", "flight",
                                          "run-file content", "write + fsync", "write, no fsync"};

// One run's phases in this process, ms; `faults` gets the minor page faults of the run.
std::vector<double> RunPhases(const campaigns::FrozenCampaign& frozen, const dispersions::RunPlan& plan,
                              std::int64_t id, const std::filesystem::path& scratch, long* faults) {
  const long f0 = MinorFaults();
  const auto t0 = Clock::now();
  const nlohmann::json scenario = campaigns::RunScenario(frozen, plan, id);
  const auto t1 = Clock::now();
  const sim::SimulationModel model = scenario::BuildSimulationModel(scenario);
  const auto t2 = Clock::now();
  sim::Simulator simulator(model);
  const auto t3 = Clock::now();
  const sim::SimStatus status = simulator.Run();
  const auto t4 = Clock::now();
  sim::RunIdentity identity;
  identity.campaign_hash = frozen.hash;
  identity.run_id = id;
  output::RunFileContent content = sim::MakeRunFileContent(simulator, status, scenario.dump(), identity);
  content.timeseries = false;  // the near-zero campaign keeps no time series
  const auto t5 = Clock::now();
  output::RunFileWriter().Write(scratch / "fsync.h5", content);
  const auto t6 = Clock::now();
  if (faults) *faults = MinorFaults() - f0;
  output::RunFileWriterOptions no_fsync;
  no_fsync.fsync = false;
  output::RunFileWriter(no_fsync).Write(scratch / "plain.h5", content);
  const auto t7 = Clock::now();
  return {Ms(t0, t1), Ms(t1, t2), Ms(t2, t3), Ms(t3, t4), Ms(t4, t5), Ms(t5, t6), Ms(t6, t7)};
}

// Microseconds per page fault: a child writing `pages` pages it shares with its parent (COW), and
// `pages` pages of fresh anonymous memory (zero-fill).
void FaultCost(int pages) {
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  std::vector<char> shared(page * static_cast<std::size_t>(pages), 1);
  int fd[2];
  if (pipe(fd) != 0) return;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    const auto a = Clock::now();
    for (int i = 0; i < pages; ++i) shared[static_cast<std::size_t>(i) * page] = 2;
    const auto b = Clock::now();
    char* fresh = static_cast<char*>(mmap(nullptr, page * static_cast<std::size_t>(pages),
                                          PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
    const auto c = Clock::now();
    for (int i = 0; i < pages; ++i) fresh[static_cast<std::size_t>(i) * page] = 1;
    const auto d = Clock::now();
    const double us[2] = {1e3 * Ms(a, b) / pages, 1e3 * Ms(c, d) / pages};
    (void)!write(fd[1], us, sizeof us);
    _exit(0);
  }
  double us[2] = {0, 0};
  (void)!read(fd[0], us, sizeof us);
  waitpid(pid, nullptr, 0);
  close(fd[0]);
  close(fd[1]);
  std::printf("  page fault in a forked child: copy-on-write %.1f us, zero-fill %.1f us (%d pages)\n",
              us[0], us[1], pages);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: run_overhead_bench CAMPAIGN_DIR [REPEATS]\n");
    return 2;
  }
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 20;
  const auto t0 = Clock::now();
  const campaigns::FrozenCampaign frozen = campaigns::OpenCampaignDirectory(argv[1]);
  const dispersions::RunPlan plan = campaigns::PlanOf(frozen.campaign, (frozen.dir / "campaign.json").string());
  const auto t1 = Clock::now();
  const std::filesystem::path scratch = frozen.dir / "bench_scratch";
  std::filesystem::create_directories(scratch);
  std::printf("1. Phases of one run in a warm process (median of %d runs), campaign %s\n", repeats,
              frozen.dir.c_str());
  std::printf("  campaign.json + plan, once per process: %.2f ms\n", Ms(t0, t1));
  long first_faults = 0;
  const std::vector<double> first = RunPhases(frozen, plan, 0, scratch, &first_faults);
  std::vector<std::vector<double>> phases(kPhases);
  const std::int64_t runs = static_cast<std::int64_t>(plan.rows.size());
  for (int r = 0; r < repeats; ++r) {
    const std::vector<double> p = RunPhases(frozen, plan, (r + 1) % runs, scratch, nullptr);
    for (int k = 0; k < kPhases; ++k) phases[static_cast<std::size_t>(k)].push_back(p[static_cast<std::size_t>(k)]);
  }
  double total = 0, first_total = 0;
  std::printf("  %-32s %10s %12s\n", "phase", "warm [ms]", "first [ms]");
  for (int k = 0; k < kPhases; ++k) {
    const double m = Median(phases[static_cast<std::size_t>(k)]);
    std::printf("  %-32s %10.2f %12.2f\n", kPhaseNames[k], m, first[static_cast<std::size_t>(k)]);
    if (k < kPhases - 1) {  // the run as a worker does it: fsync'ed write
      total += m;
      first_total += first[static_cast<std::size_t>(k)];
    }
  }
  std::printf("  %-32s %10.2f %12.2f\n", "run (all but 'no fsync')", total, first_total);

  std::printf("2. A fresh process on this machine\n");
  FaultCost(600);
  // The page faults of one run in a forked child of this (warm) process.
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    long faults = 0;
    const auto a = Clock::now();
    RunPhases(frozen, plan, 1, scratch, &faults);
    std::printf("  one run in a forked child: %.2f ms, %ld minor page faults\n", Ms(a, Clock::now()), faults);
    std::fflush(stdout);
    _exit(0);
  }
  waitpid(pid, nullptr, 0);
  std::printf("  the first run of this process: %ld minor page faults\n", first_faults);
  std::filesystem::remove_all(scratch);
  return 0;
}
