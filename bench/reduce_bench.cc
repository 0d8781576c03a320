// Reduce benchmark: synthetic campaigns of 1,000 / 3,000 / 10,000 runs (summary metrics plus a
// 1,000-sample body.p_WB/body.rpy trajectory each), reduced with clearance (2 capsules against a
// box, refinement threshold 0.1 m) on 1 and 2 threads. Campaigns are generated once under --dir.
//   reduce_bench [--dir /tmp/rs_reduce_bench] [--runs 10000] [--samples 1000]
#include <fmt/core.h>

#include <chrono>
#include <ctime>
#include <sys/resource.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "reduce/reduce.h"
#include "reduce/synthetic.h"

using namespace rotorsweep::reduce;
namespace fs = std::filesystem;

namespace {

double Seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

fs::path Campaign(const fs::path& root, int runs, int samples) {
  const fs::path dir = root / fmt::format("runs{}_samples{}", runs, samples);
  if (fs::exists(dir / "complete")) return dir;
  fs::remove_all(dir);
  SyntheticCampaignSpec spec;
  spec.runs = runs;
  spec.seed = 42;
  spec.trajectory_samples = samples;
  spec.mean_NE = {6.0, 0.0};
  spec.cov_NE << 4.0, 0.5, 0.5, 1.0;
  spec.analysis = nlohmann::json::parse(R"({
    "airfield": {"vertices": [[-5, -8], [15, -8], [15, 8], [-5, 8]], "footprint_radius": "0.3 m"},
    "requirements": [{"name": "inside", "metric": "landed_inside_airfield", "kind": "probability", "probability": 0.99}],
    "clearance": {"envelope": [{"type": "capsule", "p0": [-0.6, 0, -0.3], "p1": [0.6, 0, -0.3], "radius": 0.25},
                               {"type": "capsule", "p0": [0, -0.6, 0], "p1": [0, 0.6, 0], "radius": 0.1}],
                  "obstacles": [{"type": "box", "center": [0.5, -2.0, -0.8], "half_extents": [1.0, 0.6, 0.8]}],
                  "threshold": "0.1 m"}})");
  const auto t0 = std::chrono::steady_clock::now();
  WriteSyntheticCampaign(dir, spec);
  std::ofstream(dir / "complete") << "ok\n";
  fmt::print("generated {} runs x {} samples in {:.1f} s\n", runs, samples, Seconds(t0));
  return dir;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path root = "/tmp/rs_reduce_bench";
  int max_runs = 10000, samples = 1000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--dir")) root = argv[i + 1];
    else if (!std::strcmp(argv[i], "--runs")) max_runs = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--samples")) samples = std::atoi(argv[i + 1]);
  }
  std::vector<int> sizes;
  for (int n : {1000, 3000, 10000})
    if (n < max_runs) sizes.push_back(n);
  sizes.push_back(max_runs);
  fmt::print("{:>7} {:>18} {:>10} {:>10} {:>10} {:>10} {:>12} {:>9}\n", "runs", "readers", "read [s]", "stats [s]",
             "total [s]", "CPU [s]", "runs/s", "evals/run");
  for (int n : sizes) {
    const fs::path dir = Campaign(root, n, samples);
    struct Mode { const char* name; int threads, processes; };
    for (const Mode m : {Mode{"1 thread", 1, 1}, Mode{"2 threads", 2, 1}, Mode{"2 processes", 2, 2}}) {
      ReduceOptions o;
      o.threads = m.threads;
      o.processes = m.processes;
      const auto t0 = std::chrono::steady_clock::now();
      auto cpu_now = [] {  // this process and its finished children (the reader processes)
        rusage s{}, c{};
        getrusage(RUSAGE_SELF, &s);
        getrusage(RUSAGE_CHILDREN, &c);
        auto sec = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
        return sec(s.ru_utime) + sec(s.ru_stime) + sec(c.ru_utime) + sec(c.ru_stime);
      };
      const double c0 = cpu_now();
      const ReduceResult r = Reduce(dir, o);
      WriteSummary(r);
      const double total = Seconds(t0);
      const double cpu = cpu_now() - c0;
      double evals = 0;
      std::size_t swept = 0;
      if (r.stats.clearance_runs)
        for (const auto& c : *r.stats.clearance_runs) evals += static_cast<double>(c.evaluations), ++swept;
      fmt::print("{:>7} {:>18} {:>10.2f} {:>10.2f} {:>10.2f} {:>10.2f} {:>12.0f} {:>9.0f}\n", n, m.name, r.read_seconds,
                 r.analysis_seconds, total, cpu, n / total, evals / std::max<std::size_t>(1, swept));
    }
  }
  return 0;
}
