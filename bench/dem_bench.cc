// DEM terrain cost (issue 13): what a GDAL-read digital elevation model costs a Flight-59 run
// against an analytic plane of the same mean slope, and what opening a 1 GB DEM costs a worker.
//
//   dem_bench flight        Flight-59 (blade-resolved) over the plane, the DEM bilinear and the DEM
//                           bicubic, 6 rounds in rotating order; thread CPU of Simulator::Run, and
//                           the ratios of each column's minimum.
//   dem_bench big [PATH]    writes a 1 GiB float32 GeoTIFF (16384 x 16384, 256 x 256 tiles) at PATH
//                           (default /tmp/rotorsweep_dem_1g.tif) unless it exists, then measures the
//                           open time, the resident memory before/after the open and after 10^5
//                           bicubic lookups along a random walk and 10^4 scattered over a 1 km
//                           square (nearly all tile misses), and the time per lookup.
// Figures: docs/performance.md, "DEM terrain".
#include <gdal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bench/bench_clock.h"
#include "core/environment/dem.h"
#include "core/environment/terrain.h"
#include "core/scenario/build.h"
#include "core/sim/simulator.h"

namespace {

using namespace rotorsweep;

const std::string kFlight59 = std::string(RS_SOURCE_DIR) + "/templates/scenarios/ingenuity_flight59.json";
const std::string kDem = std::string(RS_SOURCE_DIR) + "/templates/terrain/jezero_like_dem.tif";

using bench::Load1;
using bench::ThreadCpu;

double RssMiB() {
  std::ifstream f("/proc/self/status");
  std::string key;
  while (f >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      f >> kb;
      return kb / 1024.0;
    }
    f.ignore(1 << 12, '\n');
  }
  return std::nan("");
}

// Thread CPU of one flight [s]; `evaluations` gets its derivative evaluations (the integrator's
// and the ticks' own), so the cost per evaluation separates the terrain's price from its physics
// (rough ground near the landing makes rk4 take shorter contact steps: more evaluations).
double FlyCpu(const std::string& terrain, double* evaluations) {
  const scenario::LoadedScenario loaded = scenario::LoadScenario({kFlight59}, {"/environment/terrain=" + terrain});
  sim::Simulator s(loaded.model);
  const double c0 = ThreadCpu();
  const sim::SimStatus st = s.Run();
  const double cpu = ThreadCpu() - c0;
  if (st.outcome != sim::SimOutcome::kLanded) std::printf("  (outcome %s)\n", sim::OutcomeName(st.outcome));
  *evaluations = static_cast<double>(s.integrator_stats().rhs_evaluations);
  return cpu;
}

int Flight() {
  // The plane has the synthetic DEM's mean slope (1.5 deg towards 110 deg) at its floor height.
  const std::string plane =
      R"({"type":"plane","elevation":"-2600 m","slope":"1.5 deg","downhill_direction":"110 deg"})";
  const std::string bilinear = R"({"type":"dem","file":")" + kDem + R"(","interpolation":"bilinear"})";
  const std::string bicubic = R"({"type":"dem","file":")" + kDem + R"(","interpolation":"bicubic"})";
  std::printf("dem_bench flight: Flight-59 blade-resolved, thread CPU of Simulator::Run [s]; load %.2f\n", Load1());
  // This machine's CPU time per flight is bimodal (the same flight takes 0.53 or 0.82 s, whatever
  // its terrain): the order rotates each round and the minimum of each column is compared.
  std::printf("%6s %10s %10s %10s\n", "round", "plane", "bilinear", "bicubic");
  double best[3] = {INFINITY, INFINITY, INFINITY}, evals[3] = {0, 0, 0};
  const std::string* terrain[3] = {&plane, &bilinear, &bicubic};
  for (int r = 0; r < 6; ++r) {
    double t[3];
    for (int k = 0; k < 3; ++k) {
      const int which = (k + r) % 3;
      t[which] = FlyCpu(*terrain[which], &evals[which]);
      best[which] = std::min(best[which], t[which]);
    }
    std::printf("%6d %10.3f %10.3f %10.3f\n", r + 1, t[0], t[1], t[2]);
  }
  std::printf("minimum: plane %.3f, bilinear %.3f, bicubic %.3f s; ratio to the plane: bilinear %.3f, bicubic %.3f "
              "(target <= 1.10); load %.2f\n",
              best[0], best[1], best[2], best[1] / best[0], best[2] / best[0], Load1());
  // The same per derivative evaluation: the terrain's own price, the flights' differences aside.
  const double per[3] = {best[0] / evals[0], best[1] / evals[1], best[2] / evals[2]};
  std::printf("evaluations: plane %.0f, bilinear %.0f, bicubic %.0f; per evaluation: plane %.2f us, bilinear %.2f us "
              "(%.3f), bicubic %.2f us (%.3f)\n",
              evals[0], evals[1], evals[2], 1e6 * per[0], 1e6 * per[1], per[1] / per[0], 1e6 * per[2], per[2] / per[0]);
  return 0;
}

void WriteBig(const std::string& path) {
  constexpr int n = 16384, tile = 256;
  GDALAllRegister();
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  const char* opts[] = {"TILED=YES", "BLOCKXSIZE=256", "BLOCKYSIZE=256", "BIGTIFF=YES", nullptr};
  GDALDatasetH ds = GDALCreate(drv, path.c_str(), n, n, 1, GDT_Float32, const_cast<char**>(opts));
  double gt[6] = {0.0, 0.25, 0.0, 4096.0, 0.0, -0.25};  // 0.25 m posts: a 4 km square
  GDALSetGeoTransform(ds, gt);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  std::vector<float> rows(static_cast<std::size_t>(n) * tile);
  for (int y0 = 0; y0 < n; y0 += tile) {
    for (int l = 0; l < tile; ++l)
      for (int p = 0; p < n; ++p)
        rows[static_cast<std::size_t>(l) * n + p] =
            static_cast<float>(-2600.0 + 2.0 * std::sin(0.003 * p) * std::cos(0.002 * (y0 + l)));
    if (GDALRasterIO(band, GF_Write, 0, y0, n, tile, rows.data(), n, tile, GDT_Float32, 0, 0) != CE_None) {
      std::fprintf(stderr, "dem_bench: cannot write %s\n", path.c_str());
      std::exit(1);
    }
  }
  GDALClose(ds);
}

int Big(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    std::printf("writing %s ...\n", path.c_str());
    const auto t0 = std::chrono::steady_clock::now();
    WriteBig(path);
    std::printf("  written in %.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("dem_bench big: %s, %.0f MiB on disk; load %.2f\n", path.c_str(),
              static_cast<double>(std::filesystem::file_size(path)) / (1 << 20), Load1());
  const double rss0 = RssMiB();
  const auto t0 = std::chrono::steady_clock::now();
  environment::DemOptions o;
  o.path = path;
  o.interpolation = environment::DemInterpolation::kBicubic;
  const environment::TerrainModel t(environment::DemTerrain{std::make_shared<const environment::DemRaster>(o)});
  const double open_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rss1 = RssMiB();
  // 10^5 lookups along a 1 km random walk (a flight's access pattern), then 10^5 scattered ones.
  double sum = 0, n = 0, e = 0;
  unsigned state = 12345;
  auto uniform = [&state] { return (state = state * 1664525u + 1013904223u) / 4294967296.0; };
  const double c0 = ThreadCpu();
  for (int i = 0; i < 100000; ++i) {
    n = std::clamp(n + 0.02 * (uniform() - 0.5), -500.0, 500.0);
    e = std::clamp(e + 0.02 * (uniform() - 0.5), -500.0, 500.0);
    sum += environment::CalcTerrain(t, n, e).height;
  }
  const double walk_us = (ThreadCpu() - c0) * 10.0;
  const double c1 = ThreadCpu();
  for (int i = 0; i < 10000; ++i) sum += environment::CalcTerrain(t, 1000.0 * (uniform() - 0.5), 1000.0 * (uniform() - 0.5)).height;
  const double scatter_us = (ThreadCpu() - c1) * 100.0;
  const double rss2 = RssMiB();
  std::printf("open %.4f s (target < 1 s); resident memory %.1f MiB before, %.1f after the open, %.1f after the "
              "lookups: +%.1f MiB (target < 100)\n",
              open_s, rss0, rss1, rss2, rss2 - rss0);
  std::printf("lookup (bicubic height + normal): %.3f us along a walk, %.2f us scattered over 1 km "
              "(tile misses); checksum %.6g\n",
              walk_us, scatter_us, sum);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "flight") return Flight();
  if (mode == "big") return Big(argc > 2 ? argv[2] : "/tmp/rotorsweep_dem_1g.tif");
  std::fprintf(stderr, "usage: dem_bench flight | big [PATH]\n");
  return 2;
}
