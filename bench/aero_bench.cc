// Aerodynamics micro-benchmark: ns per blade-element evaluation (blade-resolved and
// azimuth-averaged), per rotor evaluation, and per airfoil lookup, for an Ingenuity-class rotor
// (R = 0.605 m, 2 blades, 12 elements, CLF5605 table, 2537 rpm, forward flight with cyclic).
// Usage: aero_bench [path/to/clf5605.csv]   (default: the repository template)
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "core/aero/airfoil_table.h"
#include "core/aero/blade_element.h"
#include "core/aero/inflow.h"
#include "core/math/constants.h"

namespace {

using namespace rotorsweep::aero;
using rotorsweep::math::kPi;

volatile double g_sink = 0;  // keeps the optimiser from removing the work

RotorAeroModel MakeRotor(const std::string& table_path, TipLossKind tip, int stations) {
  RotorAeroParams p;
  p.radius = 0.605;
  p.n_blades = 2;
  p.root_cutout = 0.055;
  p.tip_loss = tip;
  p.azimuth_stations = stations;
  p.airfoils = {std::make_shared<const AirfoilTable>(AirfoilTable::FromCsvFile(table_path))};
  // a tapered, twisted planform close to Ingenuity's (per-element cost does not depend on it)
  BladeGeometryTable g{{0.09, 0.3, 0.75, 1.0}, {0.05, 0.197, 0.122, 0.02},
                       {16.3 * kPi / 180, 15.9 * kPi / 180, 4.13 * kPi / 180, 0.0}};
  p.elements = MakeBladeElements(g, p.radius, 12, ElementSpacing::kEqualArea, p.root_cutout);
  return RotorAeroModel(p);
}

RotorAeroInputs MakeInputs() {
  RotorAeroInputs in;
  in.omega = 2537 * 2 * kPi / 60;
  in.density = 0.015;
  in.speed_of_sound = 233.1;
  in.theta0 = 5.3 * kPi / 180;
  in.theta1c = -1.5 * kPi / 180;
  in.theta1s = 0.8 * kPi / 180;
  in.lambda0 = 0.06;
  in.lambda_c = 0.01;
  in.lambda_s = -0.003;
  in.v_AS_S = Eigen::Vector3d(5.0, 1.0, -0.3);
  in.w_WS_S = Eigen::Vector3d(0.1, -0.2, 0.05);
  return in;
}

double ThreadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

// Best of 5 repetitions of n calls, in thread CPU time (the machine may be shared).
template <class F>
double TimeNs(int n, F&& f) {
  for (int i = 0; i < n / 10; ++i) f(i);  // warm-up
  double best = 1e300;
  for (int rep = 0; rep < 5; ++rep) {
    const double t0 = ThreadCpuNs();
    for (int i = 0; i < n; ++i) f(i);
    best = std::min(best, (ThreadCpuNs() - t0) / n);
  }
  return best;
}

int Run(const std::string& table_path) {
  const int n = 100000;
  std::printf("rotorsweep aero_bench: Ingenuity-class rotor, 2 blades x 12 elements, CLF5605 table\n");
  {
    const AirfoilTable t = AirfoilTable::FromCsvFile(table_path);
    const double ns = TimeNs(4 * n, [&](int i) {
      const AirfoilCoefficients c = t.Lookup(0.3 + 1e-7 * i, -0.2 + 1e-7 * i);
      g_sink = g_sink + c.cl;
    });
    std::printf("  airfoil lookup (bilinear, Mach x alpha)        %7.1f ns\n", ns);
  }
  for (TipLossKind tip : {TipLossKind::kNone, TipLossKind::kTipFactor, TipLossKind::kPrandtl}) {
    const char* name = tip == TipLossKind::kNone ? "none" : tip == TipLossKind::kTipFactor ? "tip factor" : "Prandtl";
    const RotorAeroModel model = MakeRotor(table_path, tip, RotorAeroParams{}.azimuth_stations);
    RotorAeroData data(model);
    RotorAeroInputs in = MakeInputs();
    const int elems = model.n_blades() * model.n_elements();
    const double ns_res = TimeNs(n, [&](int i) {
      in.psi = 1e-3 * i;
      CalcBladeResolved(model, data, in);
      g_sink = g_sink + data.loads.thrust;
    });
    const int st = model.params().azimuth_stations;
    const double ns_avg = TimeNs(n / 4, [&](int i) {
      in.lambda0 = 0.06 + 1e-9 * i;
      CalcAzimuthAveraged(model, data, in);
      g_sink = g_sink + data.loads.thrust;
    });
    std::printf("  tip loss %-10s blade-resolved: %7.1f ns/rotor eval, %5.1f ns/element\n", name, ns_res,
                ns_res / elems);
    std::printf("  tip loss %-10s averaged (M=%d):  %7.1f ns/rotor eval, %5.1f ns/element\n", name, st, ns_avg,
                ns_avg / (st * model.n_elements()));
  }
  {
    const InflowModel im;
    InflowInputs ii;
    ii.C_T = 0.0075;
    ii.mu = 0.05;
    ii.omega = 265.7;
    ii.radius = 0.605;
    const double ns = TimeNs(4 * n, [&](int i) {
      const Eigen::Vector3d r = CalcInflowRates(im, Eigen::Vector3d(0.06 + 1e-9 * i, 0.001, 0.002), ii);
      g_sink = g_sink + r[0];
    });
    std::printf("  Pitt-Peters inflow rates                        %7.1f ns\n", ns);
  }
  std::printf("(budget: 100x real time blade-resolved ~ 6,500 rotor evaluations per simulated second -> "
              "< 1.5 us per rotor evaluation for everything)\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(RS_SOURCE_DIR) + "/templates/airfoils/clf5605.csv";
  try {
    return Run(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aero_bench: %s\n", e.what());
    return 2;
  }
}
