// Integrators against closed-form solutions: the undamped harmonic oscillator and a stiff decay.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/sim/integrator.h"
#include "core/sim/numerical_error.h"

using namespace rotorsweep::sim;

namespace {

// x'' = -ω² x, x(0) = 1, x'(0) = 0  →  x = cos ωt.
double OscillatorError(IntegratorKind kind, double max_step) {
  const double w = 2.0;
  IntegratorOptions o;
  o.kind = kind;
  o.max_step = max_step;
  o.rel_tol = 1e-9;
  o.abs_tol = 1e-11;
  auto integ = MakeIntegrator(o, 2, [w](double, const double* x, double* d) {
    d[0] = x[1];
    d[1] = -w * w * x[0];
  });
  const double x0[2] = {1.0, 0.0};
  integ->Initialize(0.0, x0);
  // Advance in "ticks" of 0.01 s, as the simulator does.
  for (int k = 1; k <= 500; ++k) REQUIRE(integ->AdvanceTo(0.01 * k).ok);
  const double t = integ->time();
  return std::abs(integ->state()[0] - std::cos(w * t)) + std::abs(integ->state()[1] + w * std::sin(w * t));
}

}  // namespace

TEST_CASE("every integrator follows the harmonic oscillator x = cos(ωt) over 5 s",
          "[sim][integrator]") {
  CHECK(OscillatorError(IntegratorKind::kRk4, 1e-3) < 1e-9);
  CHECK(OscillatorError(IntegratorKind::kCvodeBdf, 0.01) < 1e-6);
  CHECK(OscillatorError(IntegratorKind::kCvodeAdams, 0.01) < 1e-6);
  CHECK(OscillatorError(IntegratorKind::kArkodeErk, 0.01) < 1e-6);
}

TEST_CASE("rk4 error falls as h^4 (fourth order)", "[sim][integrator]") {
  const double e1 = OscillatorError(IntegratorKind::kRk4, 0.01);
  const double e2 = OscillatorError(IntegratorKind::kRk4, 0.005);
  CHECK(e1 / e2 == Approx(16.0).epsilon(0.1));
}

TEST_CASE("cvode_bdf integrates a stiff decay that explicit rk4 at the same step cannot",
          "[sim][integrator]") {
  // x' = -k (x - cos t), k = 1e4: explicit stability needs h < 2.8e-4.
  const double k = 1e4;
  auto f = [k](double t, const double* x, double* d) { d[0] = -k * (x[0] - std::cos(t)); };
  IntegratorOptions o;
  o.kind = IntegratorKind::kCvodeBdf;
  o.max_step = 0.01;
  auto bdf = MakeIntegrator(o, 1, f);
  const double x0[1] = {1.0};
  bdf->Initialize(0.0, x0);
  for (int i = 1; i <= 100; ++i) REQUIRE(bdf->AdvanceTo(0.01 * i).ok);
  CHECK(bdf->state()[0] == Approx(std::cos(1.0)).margin(1e-3));

  o.kind = IntegratorKind::kRk4;
  auto rk4 = MakeIntegrator(o, 1, f);
  rk4->Initialize(0.0, x0);
  for (int i = 1; i <= 100; ++i) rk4->AdvanceTo(0.01 * i);
  CHECK_FALSE(std::abs(rk4->state()[0] - std::cos(1.0)) < 1e-3);
}

TEST_CASE("an exception in the derivative propagates out of the SUNDIALS callback",
          "[sim][integrator]") {
  IntegratorOptions o;
  o.kind = IntegratorKind::kCvodeAdams;
  auto integ = MakeIntegrator(o, 1, [](double t, const double*, double* d) {
    if (t > 0.5) throw std::runtime_error("boom");
    d[0] = 1.0;
  });
  const double x0[1] = {0.0};
  integ->Initialize(0.0, x0);
  CHECK_THROWS_WITH(integ->AdvanceTo(1.0), "boom");
}

TEST_CASE("a derivative that turns NaN makes the adaptive solver fail with a message",
          "[sim][integrator]") {
  IntegratorOptions o;
  o.kind = IntegratorKind::kArkodeErk;
  auto integ = MakeIntegrator(o, 1, [](double t, const double*, double* d) {
    d[0] = t > 0.3 ? std::nan("") : 1.0;
  });
  const double x0[1] = {0.0};
  integ->Initialize(0.0, x0);
  const AdvanceResult r = integ->AdvanceTo(1.0);
  CHECK_FALSE(r.ok);
  CHECK(r.message.find("ARKODE failed") != std::string::npos);
}

TEST_CASE("unknown integrator names are refused with the list of valid ones", "[sim]") {
  CHECK_THROWS_WITH(ParseIntegratorKind("euler"),
                    Catch::Contains("rk4, cvode_bdf, cvode_adams or arkode_erk"));
}

TEST_CASE("integrator statistics count the whole run across resets (a projected state "
          "re-initialises CVODE, whose own counters restart at zero)",
          "[sim][integrator]") {
  for (IntegratorKind kind : {IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                              IntegratorKind::kArkodeErk, IntegratorKind::kRk4}) {
    INFO(IntegratorName(kind));
    IntegratorOptions o;
    o.kind = kind;
    o.max_step = 0.01;
    auto integ = MakeIntegrator(o, 1, [](double, const double* x, double* d) { d[0] = -x[0]; });
    const double x0[1] = {1.0};
    integ->Initialize(0.0, x0);
    long last_steps = 0, last_evals = 0;
    for (int k = 1; k <= 50; ++k) {
      REQUIRE(integ->AdvanceTo(0.01 * k).ok);
      const double x[1] = {integ->state()[0]};
      integ->Reset(x);
      const IntegratorStats s = integ->stats();
      CHECK(s.steps > last_steps);  // at least one step per tick, never fewer than before
      CHECK(s.rhs_evaluations > last_evals);
      last_steps = s.steps;
      last_evals = s.rhs_evaluations;
    }
    CHECK(last_steps >= 50);
    CHECK(integ->state()[0] == Approx(std::exp(-0.5)).epsilon(1e-3));  // order 1 after each reset
  }
}

TEST_CASE("a collapsed rk4 step bound is a NumericalError naming the integrator and the time",
          "[sim][integrator]") {
  IntegratorOptions o;
  o.kind = IntegratorKind::kRk4;
  o.max_step = 0.01;
  auto integ = MakeIntegrator(o, 1, [](double, const double* x, double* d) { d[0] = -x[0]; });
  const double x0[1] = {1.0};
  integ->Initialize(0.0, x0);
  REQUIRE(integ->AdvanceTo(0.5).ok);
  try {
    integ->SetMaxStep(0.0);
    FAIL("SetMaxStep(0) did not throw");
  } catch (const NumericalError& e) {
    CHECK(e.component() == "integrator");
    CHECK(e.time() == 0.5);
    CHECK(std::string(e.what()).find("rk4 step bound collapsed") != std::string::npos);
  }
  CHECK_THROWS_AS(integ->SetMaxStep(std::numeric_limits<double>::quiet_NaN()), NumericalError);
  // an infinite bound is one step per advance, not a collapse
  CHECK_NOTHROW(integ->SetMaxStep(std::numeric_limits<double>::infinity()));
  CHECK(integ->AdvanceTo(0.6).ok);
}

TEST_CASE("exceptions from the derivative keep their type through the SUNDIALS callbacks: a "
          "NumericalError stays numerical, any other stays a bug",
          "[sim][integrator]") {
  for (const IntegratorKind kind : {IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                                    IntegratorKind::kArkodeErk, IntegratorKind::kRk4}) {
    INFO(IntegratorName(kind));
    IntegratorOptions o;
    o.kind = kind;
    o.max_step = 0.01;
    const double x0[1] = {0.0};
    auto numerical = MakeIntegrator(o, 1, [](double t, const double*, double* d) {
      if (t > 0.3) throw NumericalError("inflow", t, "steady inflow did not converge");
      d[0] = 1.0;
    });
    numerical->Initialize(0.0, x0);
    CHECK_THROWS_AS(numerical->AdvanceTo(1.0), NumericalError);
    auto bug = MakeIntegrator(o, 1, [](double t, const double*, double* d) {
      if (t > 0.3) throw std::logic_error("index out of range");
      d[0] = 1.0;
    });
    bug->Initialize(0.0, x0);
    CHECK_THROWS_AS(bug->AdvanceTo(1.0), std::logic_error);
  }
}
