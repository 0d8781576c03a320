// The EKF in the loop (core/gnc/ekf.h through core/sim/stages.cc), checked as estimation people
// do (Bar-Shalom, Li & Kirubarajan, "Estimation with Applications to Tracking and Navigation",
// 2001, §5.4): over a Monte Carlo of N runs of a hover (the Ingenuity template, blade-resolved,
// one run id per run: independent sensor streams and initial-error draws),
//   ensemble NEES   (1/N) Σ_runs δxᵀ P⁻¹ δx        at fixed times: N·NEES ~ χ²(15 N)
//   time-average NIS (1/K) Σ_updates νᵀ S⁻¹ ν       over all K updates of all runs: K·NIS ~ χ²(m K)
// must sit inside the two-sided 99 % χ² intervals (boost::math quantiles). A filter that is
// over-confident (P too small) fails the upper bound, an over-cautious one the lower. Also: the
// Flight-59 template flies and lands on the estimate.
#include <catch2/catch.hpp>

#include <boost/math/distributions/chi_squared.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "core/config/error.h"
#include "tests/core/sim/sim_test_support.h"
#include "tests/support/allocation_counter.h"

namespace rotorsweep::sim::test {
namespace {

struct Interval {
  double lo, hi;
};

// Two-sided (1 − alpha) interval of a mean of χ²(dof) variables: χ²(dof·n) / n.
Interval MeanChiSquareInterval(double dof_each, double n, double alpha) {
  const boost::math::chi_squared chi(dof_each * n);
  return {boost::math::quantile(chi, alpha / 2) / n, boost::math::quantile(chi, 1 - alpha / 2) / n};
}

TEST_CASE("ekf consistency: over 24 hover runs the ensemble NEES at 2, 4, ..., 10 s and the "
          "time-averaged range, camera and leveling NIS sit inside their 99 % chi-square "
          "intervals (Bar-Shalom et al. 2001 §5.4)",
          "[gnc][ekf][consistency]") {
  const int runs = 24;
  const std::vector<double> check_times = {2, 4, 6, 8, 10};
  std::vector<double> nees_sum(check_times.size(), 0.0);
  double range_nis = 0, camera_nis = 0, level_nis = 0;
  double range_n = 0, camera_n = 0, level_n = 0;
  for (int k = 0; k < runs; ++k) {
    const auto f = Fly("ingenuity_flight59",
                       {"/navigation/model=ekf", ShortPlan(2.0, 30.0), "/simulation/final_time=10.5",
                        "/run_id=" + std::to_string(k + 1), "/logging/signals=[\"ekf.*\",\"body.*\"]"});
    INFO("run " << k + 1 << ": " << f->status.message);
    REQUIRE((f->status.outcome == SimOutcome::kFinalTime));
    const std::vector<double> t = f->Time();
    const std::vector<double> nees = f->Series("ekf.nees");
    for (std::size_t j = 0; j < check_times.size(); ++j) {
      std::size_t i = 0;
      while (i + 1 < t.size() && t[i] < check_times[j] - 1e-9) ++i;
      REQUIRE(t[i] == Approx(check_times[j]).margin(1e-9));
      nees_sum[j] += nees[i];
    }
    CHECK(f->Metric("max_height_agl") > 1.5);  // it really flew
    range_n += f->Metric("ekf_range_updates");
    range_nis += f->Metric("ekf_range_updates") * f->Metric("ekf_range_nis_mean");
    camera_n += f->Metric("ekf_camera_updates");
    camera_nis += f->Metric("ekf_camera_updates") * f->Metric("ekf_camera_nis_mean");
    level_n += f->Metric("ekf_leveling_updates");
    level_nis += f->Metric("ekf_leveling_updates") * f->Metric("ekf_leveling_nis_mean");
  }
  const double alpha = 0.01;
  const Interval nees_bounds = MeanChiSquareInterval(15, runs, alpha);
  for (std::size_t j = 0; j < check_times.size(); ++j) {
    const double mean = nees_sum[j] / runs;
    INFO("t = " << check_times[j] << " s: mean NEES " << mean << " in [" << nees_bounds.lo << ", "
                << nees_bounds.hi << "]");
    CHECK(mean > nees_bounds.lo);
    CHECK(mean < nees_bounds.hi);
  }
  REQUIRE(range_n > 100 * runs);
  REQUIRE(camera_n > 100 * runs);
  REQUIRE(level_n > 10 * runs);
  const Interval r = MeanChiSquareInterval(1, range_n, alpha);
  const Interval c = MeanChiSquareInterval(2, camera_n, alpha);
  const Interval l = MeanChiSquareInterval(2, level_n, alpha);
  INFO("range NIS " << range_nis / range_n << " in [" << r.lo << ", " << r.hi << "] over " << range_n);
  INFO("camera NIS " << camera_nis / camera_n << " in [" << c.lo << ", " << c.hi << "] over " << camera_n);
  INFO("leveling NIS " << level_nis / level_n << " in [" << l.lo << ", " << l.hi << "] over " << level_n);
  CHECK(range_nis / range_n > r.lo);
  CHECK(range_nis / range_n < r.hi);
  CHECK(camera_nis / camera_n > c.lo);
  CHECK(camera_nis / camera_n < c.hi);
  CHECK(level_nis / level_n > l.lo);
  CHECK(level_nis / level_n < l.hi);
}

TEST_CASE("ekf in the loop: the Flight-59 template flies on the estimate and lands; the run has "
          "the truth, the estimate and the filter's errors, and its touchdown errors are small",
          "[gnc][ekf]") {
  const auto f = Fly("ingenuity_flight59", {"/navigation/model=ekf"});
  INFO(f->status.message);
  REQUIRE((f->status.outcome == SimOutcome::kLanded));
  for (const char* name : {"body.p_WB", "est.p_WB", "est.v_WB_W", "est.rpy", "ekf.position_error",
                           "ekf.position_sigma", "ekf.nees", "imu.gyro", "rangefinder.range",
                           "camera.velocity", "inclinometer.roll_pitch"}) {
    INFO(name);
    CHECK(f->Logged(name));
  }
  // 20 m pop-up: the height comes from the rangefinder, the horizontal position drifts with the
  // integrated camera velocity (decimetres over the 100 s flight).
  CHECK(f->Metric("max_height_agl") > 19.0);
  CHECK(f->Metric("nav_position_error_touchdown") < 0.5);
  CHECK(f->Metric("nav_velocity_error_touchdown") < 0.1);
  CHECK(f->Metric("nav_attitude_error_touchdown") < 0.02);
  CHECK(f->Metric("nav_position_error_max") >= f->Metric("nav_position_error_touchdown"));
  CHECK(f->Metric("touchdown_vertical_speed") < 1.1);
  // The estimate is not the truth (the knowledge-error model's noise is not applied either).
  const auto h = f->Series("body.p_WB", 2), he = f->Series("est.p_WB", 2);
  double diff = 0;
  for (std::size_t i = 0; i < h.size(); ++i) diff = std::max(diff, std::abs(h[i] - he[i]));
  CHECK(diff > 1e-4);
}

TEST_CASE("ekf scenario rules: /navigation/enabled = false with the ekf model is refused at its "
          "pointer (exit 2 in the CLI)",
          "[gnc][ekf]") {
  try {
    (void)scenario::LoadScenario({Template("ingenuity_flight59")},
                                 {"/navigation/model=ekf", "/navigation/enabled=false"});
    FAIL("accepted");
  } catch (const rotorsweep::config::ConfigErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].pointer == "/navigation/enabled");
    CHECK(e.errors()[0].file == "--set");
  }
}

TEST_CASE("ekf in the loop allocates nothing per step: a 6 s and a 12 s flight on the filter "
          "allocate the same during Run()",
          "[gnc][ekf][allocation]") {
  long n[2];
  for (int k = 0; k < 2; ++k) {
    const scenario::LoadedScenario loaded = scenario::LoadScenario(
        {Template("ingenuity_flight59")},
        {"/navigation/model=ekf", ShortPlan(2.0, 30.0), "/simulation/rotor_mode=azimuth_averaged",
         "/simulation/final_time=" + std::to_string(k == 0 ? 6 : 12)});
    Simulator s(loaded.model);
    const rotorsweep::test::AllocationScope allocations;
    const SimStatus st = s.Run();
    n[k] = allocations.Count();
    INFO(st.message);
    CHECK(st.time > 5.9);
  }
  CHECK(n[0] == n[1]);
}

}  // namespace
}  // namespace rotorsweep::sim::test
