// Kernel benchmark: the figures of docs/performance.md "Kernel".
//   1. real-time factor of the Ingenuity Flight-59 template on one core (thread CPU time of
//      Simulator::Run), blade-resolved and azimuth-averaged at 500, 100 and 50 Hz controller rates,
//      with the landing point, touchdown speed and energy against the blade-resolved 500 Hz flight;
//   2. CPU time per simulated second against blades × elements (blade-resolved, a hover);
//   3. azimuth-step convergence of the blade-resolved RK4 (landing point, touchdown speed, energy);
//   4. peak resident memory of one `rotorsweep sim` child process (getrusage ru_maxrss);
//   5. heap allocations during Run() for a 10 s and a 20 s flight (tests/support/allocation_counter.h:
//      C++ and C allocations alike);
//   6. the integrators on the whole Flight-59 flight, azimuth-averaged: CPU, steps, evaluations
//      and the landing against rk4;
//   7. the sensors (core/sensors/): the Flight-59 flight with every sensor fitted at its default
//      rate against the same flight without, and StepSensors alone per controller tick;
//   8. the EKF (/navigation/model = "ekf", core/gnc/ekf.h): the blade-resolved Flight-59 flight
//      flown on the filter against today's template (knowledge-error model, no sensors) and
//      against the sensors only observed, and the filter's functions alone per tick.
// Usage: sim_bench [section...]   sections: rtf blades azimuth memory alloc integrators sensors ekf
//        (default: all)
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <new>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "bench/bench_clock.h"
#include "core/environment/terrain.h"
#include "core/gnc/ekf.h"
#include "core/scenario/build.h"
#include "core/sensors/sensor_suite.h"
#include "core/sim/simulator.h"
#include "tests/support/allocation_counter.h"

extern char** environ;

namespace {

using namespace rotorsweep;

const std::string kFlight59 = std::string(RS_SOURCE_DIR) + "/templates/scenarios/ingenuity_flight59.json";

using bench::Load1;
using bench::ThreadCpu;

double Metric(const std::vector<output::SummaryMetric>& m, const char* name) {
  for (const auto& x : m) {
    if (x.name != name) continue;
    if (const double* d = std::get_if<double>(&x.value)) return *d;
    if (const std::int64_t* i = std::get_if<std::int64_t>(&x.value)) return static_cast<double>(*i);
  }
  return std::nan("");
}

struct Timed {
  sim::SimStatus status;
  double cpu = 0;  // s of thread CPU time in Run()
  long allocations = 0;
  std::vector<output::SummaryMetric> summary;
};

Timed Fly(const std::vector<std::string>& sets) {
  const scenario::LoadedScenario loaded = scenario::LoadScenario({kFlight59}, sets);
  sim::Simulator s(loaded.model);
  Timed t;
  const long a0 = test::HeapAllocations();
  const double c0 = ThreadCpu();
  t.status = s.Run();
  t.cpu = ThreadCpu() - c0;
  t.allocations = test::HeapAllocations() - a0;
  t.summary = s.Summary();
  return t;
}

std::string Hover(double seconds) {
  return "/flight_plan/segments=[{\"type\":\"takeoff\",\"altitude\":3},{\"type\":\"hover\","
         "\"duration\":" + std::to_string(seconds) + "},{\"type\":\"land\"}]";
}

// One configuration of the rtf table: rotor mode, controller rate, averaged-mode rk4 step, stations.
struct RtfCase {
  const char* mode;
  const char* rate;
  const char* step;
  int stations;
};

std::vector<std::string> RtfSets(const RtfCase& c, bool navigation) {
  std::vector<std::string> sets = {std::string("/simulation/rotor_mode=") + c.mode,
                                   std::string("/controller/rate=\"") + c.rate + "\"",
                                   std::string("/simulation/step=\"") + c.step + "\"",
                                   "/simulation/azimuth_stations=" + std::to_string(c.stations)};
  if (!navigation) sets.push_back("/navigation/enabled=false");
  return sets;
}

void RealTimeFactor() {
  // Reference: the template as it is (blade-resolved, 500 Hz controller, rk4 one step per tick).
  // Differences are taken against the reference flown with the same navigation setting. The
  // navigation error is drawn per navigation update (50 Hz), not per controller tick, so every
  // controller rate flies the same realisation and the differences are the dynamics'.
  const RtfCase cases[] = {
      {"blade_resolved", "500 Hz", "2 ms", 4},    {"azimuth_averaged", "500 Hz", "2 ms", 4},
      {"azimuth_averaged", "500 Hz", "2 ms", 3},  {"azimuth_averaged", "100 Hz", "10 ms", 4},
      {"azimuth_averaged", "100 Hz", "10 ms", 3}, {"azimuth_averaged", "50 Hz", "10 ms", 3},
      {"azimuth_averaged", "50 Hz", "20 ms", 3}};
  for (bool navigation : {true, false}) {
    std::printf("\n1%s. Real-time factor, Flight-59 template, one core (thread CPU time of Run, best of 3)%s\n",
                navigation ? "a" : "b", navigation ? "" : ", navigation error off");
    std::printf("%-16s %7s %6s %2s %7s %8s %7s %8s %9s %9s %8s %9s %5s\n", "mode", "ctrl", "step", "M",
                "sim[s]", "cpu[s]", "RTF", "us/eval", "dN[m]", "dE[m]", "td[m/s]", "dE_bat[J]", "load");
    Timed ref;
    for (std::size_t k = 0; k < std::size(cases); ++k) {
      const RtfCase& c = cases[k];
      double best = 1e30;
      Timed t;
      for (int rep = 0; rep < 3; ++rep) {  // best of three: the machine is shared
        t = Fly(RtfSets(c, navigation));
        best = std::min(best, t.cpu);
      }
      if (k == 0) ref = t;
      const double evals = Metric(t.summary, "rhs_evaluations");
      std::printf("%-16s %7s %6s %2d %7.1f %8.3f %7.0f %8.2f %9.4f %9.4f %8.4f %9.1f %5.2f   (%s)\n",
                  c.mode, c.rate, c.step, c.stations, t.status.time, best, t.status.time / best,
                  1e6 * best / evals,
                  Metric(t.summary, "landing_north") - Metric(ref.summary, "landing_north"),
                  Metric(t.summary, "landing_east") - Metric(ref.summary, "landing_east"),
                  Metric(t.summary, "touchdown_vertical_speed"),
                  Metric(t.summary, "energy") - Metric(ref.summary, "energy"), Load1(),
                  sim::OutcomeName(t.status.outcome));
    }
  }
  std::printf("(us/eval: CPU time of Run per integrator derivative evaluation, ticks and logging included;\n"
              " dN, dE, dE_bat: landing point and battery energy minus the first row's)\n");
}

void Integrators() {
  std::printf("\n6. Integrators, Flight-59 template azimuth-averaged (500 Hz, 2 ms maximum step), one run each\n");
  std::printf("%-12s %8s %9s %10s %9s %9s %8s %5s\n", "integrator", "cpu[s]", "steps", "evals",
              "dN[m]", "dE[m]", "td[m/s]", "load");
  Timed ref;
  bool first = true;
  for (const char* name : {"rk4", "cvode_adams", "cvode_bdf", "arkode_erk"}) {
    std::vector<std::string> sets = {"/simulation/rotor_mode=azimuth_averaged",
                                     std::string("/simulation/integrator=") + name};
    const Timed t = Fly(sets);
    if (first) ref = t;
    first = false;
    std::printf("%-12s %8.3f %9.0f %10.0f %9.4f %9.4f %8.4f %5.2f   (%s)\n", name, t.cpu,
                Metric(t.summary, "integrator_steps"), Metric(t.summary, "rhs_evaluations"),
                Metric(t.summary, "landing_north") - Metric(ref.summary, "landing_north"),
                Metric(t.summary, "landing_east") - Metric(ref.summary, "landing_east"),
                Metric(t.summary, "touchdown_vertical_speed"), Load1(),
                sim::OutcomeName(t.status.outcome));
  }
}

void BladesElements() {
  std::printf("\n2. Blade-resolved CPU time per simulated second, 12 s hover run, blades x elements\n");
  std::printf("%8s %10s %14s %14s %6s\n", "blades", "elements", "cpu/sim-s [ms]", "per elem [ns]", "load");
  for (int blades : {2, 3, 4}) {
    for (int elements : {6, 12, 24}) {
      std::vector<std::string> sets = {Hover(30), "/simulation/final_time=\"12 s\""};
      for (int r = 0; r < 2; ++r) {
        sets.push_back("/vehicle/rotors/" + std::to_string(r) + "/blades=" + std::to_string(blades));
        sets.push_back("/vehicle/rotors/" + std::to_string(r) + "/elements=" + std::to_string(elements));
      }
      const Timed t = Fly(sets);
      const double per_s = t.cpu / t.status.time;
      const double evals = Metric(t.summary, "rhs_evaluations");
      // element evaluations: evaluations × 2 rotors × blades × elements
      const double ns_elem = 1e9 * t.cpu / (evals * 2 * blades * elements);
      std::printf("%8d %10d %14.2f %14.1f %6.2f   (%s)\n", blades, elements, 1e3 * per_s, ns_elem,
                  Load1(), sim::OutcomeName(t.status.outcome));
    }
  }
}

void AzimuthStep() {
  std::printf("\n3. Blade-resolved RK4 azimuth-step convergence, Flight-59 template\n");
  std::printf("%10s %12s %12s %14s %12s %10s\n", "step [deg]", "north [m]", "east [m]",
              "td speed [m/s]", "energy [J]", "cpu [s]");
  for (double step : {10.0, 15.0, 30.0, 45.0}) {
    const Timed t = Fly({"/simulation/azimuth_step=\"" + std::to_string(step) + " deg\""});
    std::printf("%10.0f %12.4f %12.4f %14.4f %12.1f %10.3f   (%s)\n", step,
                Metric(t.summary, "landing_north"), Metric(t.summary, "landing_east"),
                Metric(t.summary, "touchdown_vertical_speed"), Metric(t.summary, "energy"), t.cpu,
                sim::OutcomeName(t.status.outcome));
  }
}

void PeakMemory() {
  std::printf("\n4. Peak resident memory of one `rotorsweep sim` (child ru_maxrss)\n");
  const std::string exe = std::string(RS_BINARY_DIR) + "/cli/rotorsweep";
  for (const char* mode : {"blade_resolved", "azimuth_averaged"}) {
    const std::string set = std::string("/simulation/rotor_mode=") + mode;
    const std::string out = "/tmp/rotorsweep_sim_bench_" + std::to_string(getpid()) + ".h5";
    std::vector<std::string> args = {exe, "sim", kFlight59, "-q", "--set", set, "--out", out};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
      std::printf("cannot spawn %s\n", exe.c_str());
      return;
    }
    int status = 0;
    rusage ru{};
    wait4(pid, &status, 0, &ru);
    std::printf("%-18s exit %d, ru_maxrss %.1f MiB, user %.2f s   (target <= 64 MiB)\n", mode,
                WIFEXITED(status) ? WEXITSTATUS(status) : -1, ru.ru_maxrss / 1024.0,
                static_cast<double>(ru.ru_utime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_utime.tv_usec));
    std::remove(out.c_str());
  }
}

void Allocations() {
  std::printf("\n5. Heap allocations (malloc-family calls, C++ and C) during Run(): 10 s vs 20 s flights\n");
  for (const char* mode : {"blade_resolved", "azimuth_averaged"}) {
    for (const char* integ : {"rk4", "cvode_adams"}) {
      long counts[2] = {0, 0};
      for (int k = 0; k < 2; ++k) {
        const double T = k == 0 ? 10.0 : 20.0;
        // A translation with turbulence: the attitude moves, so projections happen.
        const Timed t = Fly({"/flight_plan/segments=[{\"type\":\"takeoff\",\"altitude\":2},"
                             "{\"type\":\"goto\",\"north\":3,\"east\":1,\"speed\":1},"
                             "{\"type\":\"hover\",\"duration\":60},{\"type\":\"land\"}]",
                             "/environment/wind/turbulence/enabled=true",
                             "/simulation/final_time=" + std::to_string(T),
                             std::string("/simulation/rotor_mode=") + mode,
                             std::string("/simulation/integrator=") + integ});
        counts[k] = t.allocations;
      }
      std::printf("%-18s %-12s 10 s: %ld, 20 s: %ld  -> %s\n", mode, integ, counts[0], counts[1],
                  counts[0] == counts[1] ? "none per step" : "ALLOCATES PER STEP");
    }
  }
}

// Section 7: what the sensors cost. The whole flight (blade-resolved and azimuth-averaged, 500 Hz
// controller) with every sensor at its default rate against the same flight without (best of 3),
// then StepSensors alone on a synthetic hover 10 m over flat and sinusoidal ground.
void Sensors() {
  const std::vector<std::string> all = {"/sensors/imu/enabled=true", "/sensors/rangefinder/enabled=true",
                                        "/sensors/inclinometer/enabled=true", "/sensors/camera/enabled=true"};
  std::printf("\n7a. Sensors in the Flight-59 flight (IMU 500 Hz, rangefinder 50 Hz, inclinometer 10 Hz, "
              "camera 29.4 Hz), thread CPU time of Run, best of 3\n");
  std::printf("%-16s %9s %9s %7s %11s %5s\n", "mode", "cpu_off[s]", "cpu_on[s]", "ratio", "us/tick", "load");
  for (const char* mode : {"blade_resolved", "azimuth_averaged"}) {
    double best[2] = {1e30, 1e30};
    double sim_time = 0;
    for (int rep = 0; rep < 3; ++rep) {
      for (int on = 0; on < 2; ++on) {
        std::vector<std::string> sets = {std::string("/simulation/rotor_mode=") + mode};
        if (on) sets.insert(sets.end(), all.begin(), all.end());
        const Timed t = Fly(sets);
        best[on] = std::min(best[on], t.cpu);
        sim_time = t.status.time;
      }
    }
    const double ticks = sim_time * 500;
    std::printf("%-16s %9.3f %9.3f %7.3f %11.2f %5.2f\n", mode, best[0], best[1], best[1] / best[0],
                1e6 * (best[1] - best[0]) / ticks, Load1());
  }

  std::printf("\n7b. StepSensors alone per 500 Hz controller tick (hover 10 m, 0.5 m/s North), mean of 200 000 ticks\n");
  std::printf("%-34s %10s\n", "sensors / terrain", "us/tick");
  const scenario::LoadedScenario loaded = scenario::LoadScenario({kFlight59}, all);
  const sensors::SensorSuiteModel& full = loaded.model.sensors;
  environment::SinusoidTerrain wave;
  wave.amplitude = 0.5;
  wave.wavelength = 7;
  const environment::TerrainModel flat(environment::FlatTerrain{}), rough(wave);
  struct Case {
    const char* name;
    bool imu, rangefinder, inclinometer, camera;
    const environment::TerrainModel* terrain;
  };
  const Case cases[] = {{"imu", true, false, false, false, &flat},
                        {"rangefinder / flat", false, true, false, false, &flat},
                        {"inclinometer", false, false, true, false, &flat},
                        {"camera / flat", false, false, false, true, &flat},
                        {"all / flat", true, true, true, true, &flat},
                        {"all / sinusoid", true, true, true, true, &rough}};
  for (const Case& c : cases) {
    sensors::SensorSuiteModel m;
    if (c.imu) m.imu = full.imu;
    if (c.rangefinder) m.rangefinder = full.rangefinder;
    if (c.inclinometer) m.inclinometer = full.inclinometer;
    if (c.camera) m.camera = full.camera;
    sensors::SensorSuiteData d(m, 1, 2);
    sensors::ResetSensors(m, d);
    sensors::SensorTruth truth;
    truth.g_W = Eigen::Vector3d(0, 0, 3.711);
    truth.airborne = true;
    const int n = 200000;
    double checksum = 0;
    const double c0 = ThreadCpu();
    for (int k = 0; k < n; ++k) {
      truth.tick = k;
      truth.t = k / 500.0;
      truth.p_WB_W = Eigen::Vector3d(0.5 * truth.t, 0, -10);
      truth.v_WB_W = Eigen::Vector3d(0.5, 0, 0);
      truth.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * std::sin(truth.t), Eigen::Vector3d::UnitX()));
      sensors::StepSensors(m, d, truth, *c.terrain);
      checksum += d.imu_accel[2] + d.rf_range + d.cam_velocity[0] + d.incl_roll_pitch[0];
    }
    const double cpu = ThreadCpu() - c0;
    std::printf("%-34s %10.3f   (checksum %.3g)\n", c.name, 1e6 * cpu / n, checksum);
  }
}

// Section 8: what the EKF costs. The blade-resolved Flight-59 template as it is, with the four
// sensors observed, and flown on the EKF (which fits them), best of 3 each; then the filter alone:
// one propagation per 500 Hz tick, a range update every 10 ticks, a camera update every 17.
void Ekf() {
  const std::vector<std::string> sensors_on = {"/sensors/imu/enabled=true", "/sensors/rangefinder/enabled=true",
                                               "/sensors/inclinometer/enabled=true",
                                               "/sensors/camera/enabled=true"};
  std::printf("\n8a. The EKF in the Flight-59 flight (blade-resolved, 500 Hz), thread CPU time of Run, best of 3\n");
  std::printf("%-40s %9s %7s %9s %9s %8s %5s\n", "navigation", "cpu[s]", "ratio", "us/tick", "outcome",
              "td_err[m]", "load");
  struct Case {
    const char* name;
    std::vector<std::string> sets;
  };
  std::vector<Case> cases = {{"knowledge_error, no sensors (template)", {}},
                             {"knowledge_error, 4 sensors observed", sensors_on},
                             {"ekf (fits the 4 sensors)", {"/navigation/model=ekf"}}};
  double ref = 0;
  for (const Case& c : cases) {
    double best = 1e30;
    Timed t;
    for (int rep = 0; rep < 3; ++rep) {
      t = Fly(c.sets);
      best = std::min(best, t.cpu);
    }
    if (ref == 0) ref = best;
    const double ticks = t.status.time * 500;
    std::printf("%-40s %9.3f %7.3f %9.2f %9s %8.3f %5.2f\n", c.name, best, best / ref,
                1e6 * (best - ref) / ticks, sim::OutcomeName(t.status.outcome),
                Metric(t.summary, "nav_position_error_touchdown"), Load1());
  }

  std::printf("\n8b. The filter alone on a 500 Hz hover, 200 000 ticks per loop; each loop adds one function to the "
              "one before, and the differences give its cost\n");
  const scenario::LoadedScenario loaded = scenario::LoadScenario({kFlight59}, {"/navigation/model=ekf"});
  const gnc::EkfModel& m = loaded.model.ekf;
  const int n = 200000;
  double cpu[4] = {0, 0, 0, 0};
  double checksum = 0;
  for (int level = 0; level < 4; ++level) {
    gnc::EkfData d;
    gnc::EkfInitialState init;
    init.p_WI_W = Eigen::Vector3d(0, 0, -10);
    init.has_leveling = true;
    gnc::ResetEkf(m, d, 0.0, init);
    gnc::EstimatedState est;
    const double c0 = ThreadCpu();
    for (int k = 1; k <= n; ++k) {
      const double t = k / 500.0;
      gnc::PropagateEkf(m, d, t, Eigen::Vector3d(1e-3 * std::sin(t), 0, 0), Eigen::Vector3d(0, 0, -3.711));
      if (level >= 1 && k % 10 == 0) gnc::UpdateEkfRange(m, d, 10.0 + 0.01 * std::sin(3 * t));
      if (level >= 2 && k % 17 == 0) {
        gnc::UpdateEkfCamera(m, d, Eigen::Vector2d(0.01 * std::cos(t), 0), 10.0, 60, 17 / 500.0);
      }
      if (level >= 3) gnc::CalcEkfEstimate(m, d, &est);
    }
    cpu[level] = ThreadCpu() - c0;
    checksum += d.p.z() + est.height_agl;
  }
  std::printf("%-40s %10s %12s\n", "function", "us/tick", "us/call");
  std::printf("%-40s %10.3f %12.3f\n", "PropagateEkf (every tick)", 1e6 * cpu[0] / n, 1e6 * cpu[0] / n);
  std::printf("%-40s %10.3f %12.3f\n", "UpdateEkfRange (1 tick in 10)", 1e6 * (cpu[1] - cpu[0]) / n,
              1e6 * (cpu[1] - cpu[0]) / (n / 10));
  std::printf("%-40s %10.3f %12.3f\n", "UpdateEkfCamera (1 tick in 17)", 1e6 * (cpu[2] - cpu[1]) / n,
              1e6 * (cpu[2] - cpu[1]) / (n / 17));
  std::printf("%-40s %10.3f %12.3f\n", "CalcEkfEstimate (every tick)", 1e6 * (cpu[3] - cpu[2]) / n,
              1e6 * (cpu[3] - cpu[2]) / n);
  std::printf("%-40s %10.3f   (checksum %.6g, load %.2f)\n", "all", 1e6 * cpu[3] / n, checksum, Load1());
}

}  // namespace

int main(int argc, char** argv) {
  std::set<std::string> want;
  for (int i = 1; i < argc; ++i) want.insert(argv[i]);
  auto on = [&](const char* s) { return want.empty() || want.count(s) > 0; };
  std::printf("sim_bench: load average at start %.2f\n", Load1());
  if (on("rtf")) RealTimeFactor();
  if (on("blades")) BladesElements();
  if (on("azimuth")) AzimuthStep();
  if (on("memory")) PeakMemory();
  if (on("alloc")) Allocations();
  if (on("integrators")) Integrators();
  if (on("sensors")) Sensors();
  if (on("ekf")) Ekf();
  return 0;
}
