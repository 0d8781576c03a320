// System-level checks of the closed-loop simulator on the shipped templates (issue #3, "Physics
// checks": closed loop, RK4 against CVODE, blade-resolved against azimuth-averaged, divergence,
// determinism, signal selection). Each flies a whole scenario through scenario::LoadScenario and
// sim::Simulator and reads the logged signals back from the Simulator's logger.
// Kept fast: shortened plans (--set overrides) and azimuth-averaged rotors where the check allows.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "tests/core/sim/sim_test_support.h"

namespace rotorsweep::sim::test {
namespace {

using gnc::FlightMode;

double Rms(const std::vector<double>& a, const std::vector<double>& b, std::size_t i0,
           std::size_t i1) {
  double s = 0;
  for (std::size_t i = i0; i < i1; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(i1 - i0));
}

double Mean(const std::vector<double>& a, std::size_t i0, std::size_t i1) {
  return std::accumulate(a.begin() + static_cast<long>(i0), a.begin() + static_cast<long>(i1), 0.0) /
         static_cast<double>(i1 - i0);
}

// Mean descent speed (positive down) over the rows of `mode` whose height lies in [lo, hi].
double MeanDescentRate(const Flight& f, FlightMode mode, double lo, double hi, int* count,
                       std::size_t first_row = 0) {
  const auto m = f.Series("controller.mode");
  const auto h = f.Series("body.height_agl");
  const auto vd = f.Series("body.v_WB_W", 2);
  double s = 0;
  int n = 0;
  for (std::size_t i = first_row; i < m.size(); ++i) {
    if (m[i] == Mode(mode) && h[i] >= lo && h[i] <= hi) {
      s += vd[i];
      ++n;
    }
  }
  *count = n;
  return n > 0 ? s / n : std::nan("");
}

// Hover segments: each holds its altitude within 0.2 m RMS (issue #3 closed-loop criterion).
void CheckHoverHold(const Flight& f, const std::vector<double>& altitudes) {
  const auto mode = f.Series("controller.mode");
  const auto h = f.Series("body.height_agl");
  const auto ref = f.Series("reference.height_agl");
  const auto hovers = Segments(mode, FlightMode::kHover);
  REQUIRE(hovers.size() == altitudes.size());
  for (std::size_t k = 0; k < hovers.size(); ++k) {
    const auto [i0, i1] = hovers[k];
    INFO("hover " << k << " at " << altitudes[k] << " m, rows " << i0 << ".." << i1);
    REQUIRE(i1 - i0 > 20);
    CHECK(ref[i0] == Approx(altitudes[k]).margin(1e-9));
    CHECK(Rms(h, ref, i0, i1) < 0.2);
  }
}

void CheckLandedUpright(const Flight& f) {
  INFO(f.status.message);
  REQUIRE(f.status.outcome == SimOutcome::kLanded);
  CHECK(f.Metric("touchdown_tilt") < 3 * kDeg);
  CHECK(f.Metric("max_tilt") < 15 * kDeg);
  // Touchdown detection at 0.75 m/s (Flight 59): the vehicle arrives at about the landing rate.
  CHECK(f.Metric("touchdown_vertical_speed") > 0.3);
  CHECK(f.Metric("touchdown_vertical_speed") < 1.1);
}

TEST_CASE("Flight-59 template (blade-resolved, calm air): holds 5/10/15/20 m within 0.2 m RMS, "
          "descends at its commanded rates, lands upright (issue #3 closed-loop criteria)") {
  const auto f = Fly("ingenuity_flight59");
  CheckHoverHold(*f, {5, 10, 15, 20});
  // The 20 m -> 3 m descent at 1.5 m/s and the landing at 0.75 m/s, away from the speed ramps.
  int n = 0;
  const std::size_t after_hovers =
      Segments(f->Series("controller.mode"), FlightMode::kHover).back().second;
  CHECK(MeanDescentRate(*f, FlightMode::kClimb, 5.0, 15.0, &n, after_hovers) ==
        Approx(1.5).margin(0.05));
  CHECK(n > 100);
  CHECK(MeanDescentRate(*f, FlightMode::kLanding, 0.4, 2.0, &n) == Approx(0.75).margin(0.05));
  CHECK(n > 50);
  CheckLandedUpright(*f);
  CHECK(f->Metric("max_height_agl") == Approx(20).margin(0.3));
  // Pop-up: no horizontal motion commanded; the controller holds the *estimated* position, so
  // the true landing point is off the target by the navigation knowledge error (plus control error).
  CHECK(f->Metric("landing_distance") < f->Metric("nav_error_final") + 0.1);
}

TEST_CASE("Traverse template: passes its waypoints and lands within tolerance of the target "
          "once the navigation knowledge error is accounted for (issue #3, Flight-56-like)") {
  const auto f = Fly("ingenuity_traverse",
                     {"/simulation/rotor_mode=azimuth_averaged",
                      "/navigation/position_random_walk=0.01"});  // a visible knowledge error
  INFO(f->status.message);
  REQUIRE(f->status.outcome == SimOutcome::kLanded);
  const auto en = f->Series("nav.p_NE", 0), ee = f->Series("nav.p_NE", 1);
  const double waypoints[3][2] = {{30, 0}, {45, 15}, {60, 20}};
  const double tol = f->loaded.model.flight_plan.position_tolerance;
  for (const auto& w : waypoints) {
    double closest = 1e9;
    for (std::size_t i = 0; i < en.size(); ++i) {
      closest = std::min(closest, std::hypot(en[i] - w[0], ee[i] - w[1]));
    }
    INFO("waypoint " << w[0] << ", " << w[1]);
    CHECK(closest < tol + 0.1);  // the controller flies its estimate through each waypoint
  }
  // estimate = truth + error, so the true landing point is the target minus the error.
  const double err_n = f->Series("nav.position_error", 0).back();
  const double err_e = f->Series("nav.position_error", 1).back();
  const double err = std::hypot(err_n, err_e);
  CHECK(err > 0.02);  // the error model is on and moved the landing point
  const double n_land = f->Metric("landing_north"), e_land = f->Metric("landing_east");
  CHECK(std::hypot(n_land + err_n - 60, e_land + err_e - 20) < 0.3);
  CHECK(f->Metric("landing_distance") < err + 0.3);
  CHECK(f->Metric("touchdown_tilt") < 5 * kDeg);  // on a 6 deg slope the gear meets it tilted
}

TEST_CASE("Turbulence (Dryden) and a 1-cos gust do not destabilise the helicopter: it lands, "
          "tilt stays bounded (issue #3; MIL-F-8785C forms in docs/physics/environment.md)") {
  const auto f = Fly("ingenuity_flight59",
                     {ShortPlan(5, 12), "/environment/wind/turbulence/enabled=true",
                      "/environment/wind/turbulence/sigma_w=\"0.5 m/s\"",
                      "/environment/wind/gusts=[{\"start\":\"12 s\",\"duration\":\"2 s\","
                      "\"amplitude\":[\"4 m/s\",\"2 m/s\",\"0.5 m/s\"]}]"});
  CheckLandedUpright(*f);
  // The disturbance acted: the wind at the fuselage moved, the vehicle was pushed off station.
  const auto wn = f->Series("env.wind_W", 0), we = f->Series("env.wind_W", 1);
  double peak = 0;
  for (std::size_t i = 0; i < wn.size(); ++i) peak = std::max(peak, std::hypot(wn[i], we[i]));
  CHECK(peak > 3.0);  // gust peak 4.5 m/s horizontal plus turbulence
  CHECK(f->Metric("max_tilt") > 0.5 * kDeg);
  CHECK(f->Metric("landing_distance") < 1.0);
}

TEST_CASE("RK4 against CVODE (Adams) on a whole short flight: landing point, touchdown speed and "
          "energy agree (issue #3: two integrators of the same equations)") {
  const std::vector<std::string> common = {ShortPlan(2.5, 2), "/simulation/rotor_mode=azimuth_averaged",
                                           "/navigation/enabled=false"};
  auto rk_sets = common;
  rk_sets.push_back("/simulation/integrator=rk4");
  auto cv_sets = common;
  cv_sets.push_back("/simulation/integrator=cvode_adams");
  cv_sets.push_back("/simulation/rel_tol=1e-6");
  const auto rk = Fly("ingenuity_flight59", rk_sets);
  const auto cv = Fly("ingenuity_flight59", cv_sets);
  REQUIRE(rk->status.outcome == SimOutcome::kLanded);
  REQUIRE(cv->status.outcome == SimOutcome::kLanded);
  CHECK(cv->Text("integrator") == "cvode_adams");
  // Landing point to 1 cm, touchdown speed to 0.03 m/s (touchdown is bracketed between 2 ms ticks,
  // so a 1 ms shift at 1 m/s² deceleration is 0.001 m/s; the rest is the integrators), energy to
  // 0.2 %, touchdown time to one tick.
  CHECK(std::hypot(rk->Metric("landing_north") - cv->Metric("landing_north"),
                   rk->Metric("landing_east") - cv->Metric("landing_east")) < 0.01);
  CHECK(rk->Metric("touchdown_vertical_speed") ==
        Approx(cv->Metric("touchdown_vertical_speed")).margin(0.03));
  CHECK(rk->Metric("energy") == Approx(cv->Metric("energy")).epsilon(0.002));
  CHECK(rk->Metric("touchdown_time") == Approx(cv->Metric("touchdown_time")).margin(0.01));
}

TEST_CASE("With the navigation error on (the templates' default), cvode_adams, cvode_bdf and "
          "arkode_erk fly the same hop as rk4, and stay cheap on the ground") {
  // The harmonic inflow states used to live in wind axes, whose azimuth flips when the in-plane
  // velocity of a landed, rocking rotor changes sign: the right-hand side jumped and CVODE took
  // 1e-7 s steps (3.9 M evaluations for this hop with Adams; BDF did not finish in 120 s). In the
  // shaft azimuth the right-hand side is continuous.
  const std::vector<std::string> common = {ShortPlan(2.5, 2), "/simulation/rotor_mode=azimuth_averaged"};
  auto with = [&](const char* integrator) {
    auto sets = common;
    sets.push_back(std::string("/simulation/integrator=") + integrator);
    return Fly("ingenuity_flight59", sets);
  };
  const auto rk = with("rk4");
  REQUIRE(rk->status.outcome == SimOutcome::kLanded);
  REQUIRE(rk->Metric("nav_error_final") > 0.0);  // the error model is really on
  // arkode_erk with its default tolerances: it used to fail at the take-off command (a reused
  // end-of-step derivative from before the held inputs changed).
  for (const char* name : {"cvode_adams", "cvode_bdf", "arkode_erk"}) {
    INFO(name);
    const auto cv = with(name);
    REQUIRE(cv->status.outcome == SimOutcome::kLanded);
    CHECK(std::hypot(rk->Metric("landing_north") - cv->Metric("landing_north"),
                     rk->Metric("landing_east") - cv->Metric("landing_east")) < 0.01);
    CHECK(rk->Metric("touchdown_vertical_speed") ==
          Approx(cv->Metric("touchdown_vertical_speed")).margin(0.03));
    CHECK(rk->Metric("energy") == Approx(cv->Metric("energy")).epsilon(0.002));
    CHECK(cv->Metric("rhs_evaluations") < 400000);
  }
}

TEST_CASE("Blade-resolved against azimuth-averaged: mean hover thrust and electrical power over a "
          "hover segment agree within 2 % (issue #3; Johnson, Rotorcraft Aeromechanics ch. 5)") {
  // Final time inside the hover: the run ends as final_time; the hover rows are all we need.
  auto run = [](const char* mode) {
    return Fly("ingenuity_flight59", {ShortPlan(4, 30), std::string("/simulation/rotor_mode=") + mode,
                                      "/simulation/final_time=\"16 s\"",
                                      "/navigation/enabled=false"});
  };
  const auto br = run("blade_resolved");
  const auto aa = run("azimuth_averaged");
  for (const Flight* f : {br.get(), aa.get()}) REQUIRE(f->status.outcome == SimOutcome::kFinalTime);
  auto hover_means = [](const Flight& f, double* T_lower, double* T_upper, double* P) {
    const auto mode = f.Series("controller.mode");
    const auto t = f.Time();
    const auto hov = Segments(mode, FlightMode::kHover);
    REQUIRE(hov.size() == 1);
    // From 2 s into the hover (climb transient gone) to the end of the run.
    std::size_t i0 = hov[0].first;
    while (i0 < hov[0].second && t[i0] < t[hov[0].first] + 2.0) ++i0;
    const std::size_t i1 = hov[0].second;
    REQUIRE(i1 - i0 > 100);
    *T_lower = Mean(f.Series("lower.thrust"), i0, i1);
    *T_upper = Mean(f.Series("upper.thrust"), i0, i1);
    *P = Mean(f.Series("power.electrical"), i0, i1);
  };
  double tl_b, tu_b, p_b, tl_a, tu_a, p_a;
  hover_means(*br, &tl_b, &tu_b, &p_b);
  hover_means(*aa, &tl_a, &tu_a, &p_a);
  CHECK(tl_b == Approx(tl_a).epsilon(0.02));
  CHECK(tu_b == Approx(tu_a).epsilon(0.02));
  CHECK(tl_b + tu_b == Approx(tl_a + tu_a).epsilon(0.02));
  CHECK(p_b == Approx(p_a).epsilon(0.02));
  // Sanity: in hover the two rotors carry the weight (m g = 1.8 kg × 3.711 m/s²).
  CHECK(tl_b + tu_b == Approx(1.8 * 3.711).epsilon(0.03));
}

TEST_CASE("Quadcopter template flies the same plans (generic over rotor count, spin direction "
          "and fixed-pitch speed control)") {
  SECTION("Flight-59 pop-up") {
    const auto f = Fly("quadcopter_flight59", {"/simulation/rotor_mode=azimuth_averaged"});
    CHECK(f->loaded.model.rotors.size() == 4);
    CheckHoverHold(*f, {5, 10, 15, 20});
    int n = 0;
    CHECK(MeanDescentRate(*f, FlightMode::kLanding, 0.4, 2.0, &n) == Approx(0.75).margin(0.05));
    CheckLandedUpright(*f);
  }
  SECTION("traverse") {
    const auto f = Fly("quadcopter_traverse", {"/simulation/rotor_mode=azimuth_averaged"});
    INFO(f->status.message);
    REQUIRE(f->status.outcome == SimOutcome::kLanded);
    const double err = f->Metric("nav_error_final");
    CHECK(f->Metric("landing_distance") < err + 0.3);
  }
}

TEST_CASE("A scenario that blows up through a parameter that passes validation ends as diverged, "
          "never with an uncaught exception (issue #3 'Bad input')") {
  SECTION("drag area 1e308: the first drag force is infinite") {
    const auto f = Fly("ingenuity_flight59", {"/vehicle/fuselage/drag_area=1e308"});
    CHECK(f->status.outcome == SimOutcome::kDiverged);
    CHECK(f->status.numerical_failure());
    CHECK(f->Text("outcome") == "diverged");
    CHECK_FALSE(f->status.message.empty());
  }
  SECTION("a gust of 1e308 m/s: infinite wind at a finite state") {
    const auto f = Fly("ingenuity_flight59",
                       {ShortPlan(1, 0.5), "/environment/wind/gusts=[{\"start\":4,\"duration\":1,"
                                           "\"amplitude\":[1e308,0,0]}]"});
    CHECK(f->status.outcome == SimOutcome::kDiverged);
    CHECK(f->status.time > 4.0);
  }
}

TEST_CASE("rk4 keeps to the stability limit of the flying vehicle: a step beyond it is shortened "
          "and counted as a warning, a step within it is kept") {
  auto warnings = [](const Flight& f) {
    const auto& lg = f.log();
    return lg.warning_count(lg.WarningId("rk4_step_limited"));
  };
  SECTION("the template's 2 ms step is within the limit") {
    const auto f = Fly("ingenuity_flight59", {ShortPlan(1, 0.5), "/simulation/rotor_mode=azimuth_averaged"});
    REQUIRE(f->status.outcome == SimOutcome::kLanded);
    CHECK(f->Metric("rk4_step") == 0.002);
    CHECK(f->Metric("rk4_stability_step") > 0.004);  // the inflow harmonics: ~11.6 ms
    CHECK(f->Metric("rk4_stability_step") < 0.02);
    CHECK(warnings(*f) == 0);
  }
  SECTION("the template's 4 ms servo lag is 2 ticks at 500 Hz; at 100 Hz it rounds to 0 ticks and "
          "says so") {
    const auto a = Fly("ingenuity_flight59", {ShortPlan(1, 0.5), "/simulation/rotor_mode=azimuth_averaged",
                                              "/simulation/final_time=\"1 s\""});
    const auto b = Fly("ingenuity_flight59", {ShortPlan(1, 0.5), "/simulation/rotor_mode=azimuth_averaged",
                                              "/controller/rate=\"100 Hz\"", "/simulation/step=\"10 ms\"",
                                              "/simulation/final_time=\"1 s\""});
    const auto lag_warnings = [](const Flight& f) {
      return f.log().warning_count(f.log().WarningId("servo_lag_rounded"));
    };
    CHECK(a->loaded.model.rotors[0].servo.lag_ticks == 2);
    CHECK(lag_warnings(*a) == 0);
    CHECK(b->loaded.model.rotors[0].servo.lag_ticks == 0);
    CHECK(lag_warnings(*b) == 2);  // one per swashplate rotor
  }
  SECTION("a 50 Hz controller with a 20 ms step: limited by a fast mode (the lower rotor's speed "
          "with the drive train's motor constants), and it lands (it used to crash just after take-off)") {
    const auto f = Fly("ingenuity_flight59", {ShortPlan(1, 0.5), "/simulation/rotor_mode=azimuth_averaged",
                                              "/controller/rate=\"50 Hz\"", "/simulation/step=\"20 ms\""});
    INFO(f->status.message);
    CHECK(f->status.outcome == SimOutcome::kLanded);
    CHECK(f->Metric("rk4_stability_step") < 0.02);
    // the 20 ms tick in the fewest whole steps under the limit (three, at the 9.7 ms limit)
    const double limit = f->Metric("rk4_stability_step");
    CHECK(f->Metric("rk4_step") == Approx(0.02 / std::ceil(0.02 / limit)));
    CHECK_FALSE(f->Text("rk4_stability_mode").empty());
    CHECK(warnings(*f) == 1);
  }
  SECTION("a 1 uH motor inductance (L/R = 10 us): the step follows the current") {
    const auto f = Fly("ingenuity_flight59", {ShortPlan(1, 0.5), "/vehicle/rotors/0/motor/inductance=1e-6",
                                              "/simulation/rotor_mode=azimuth_averaged",
                                              "/simulation/final_time=\"0.5 s\""});
    INFO(f->status.message);
    CHECK(f->status.outcome == SimOutcome::kFinalTime);
    CHECK(f->Metric("rk4_step") <= f->Metric("rk4_stability_step"));
    CHECK(f->Metric("rk4_stability_step") < 2.8e-5);  // |h λ| < 2.79 with λ = -R/L = -1e5 1/s
    CHECK(f->Metric("rk4_stability_step") > 1e-5);
    CHECK(f->Text("rk4_stability_mode") == "lower.current [A]");
    CHECK(warnings(*f) == 1);
  }
}

TEST_CASE("A contact 1000 times stiffer than the template's: rk4 shortens its step on the ground "
          "to the contact's stable step (contact_step.h) and the vehicle lands; it used to blow up") {
  const auto soft = Fly("ingenuity_flight59", {ShortPlan(1, 0.5), "/simulation/rotor_mode=azimuth_averaged"});
  const auto stiff = Fly("ingenuity_flight59", {ShortPlan(1, 0.5), "/vehicle/contact/stiffness=2e6",
                                                "/simulation/rotor_mode=azimuth_averaged"});
  INFO(stiff->status.message);
  REQUIRE(soft->status.outcome == SimOutcome::kLanded);
  REQUIRE(stiff->status.outcome == SimOutcome::kLanded);
  CHECK(stiff->loaded.model.settings.contact_max_step < 0.001);
  CHECK(stiff->Metric("integrator_steps") > 1.5 * soft->Metric("integrator_steps"));
  CHECK(stiff->Metric("touchdown_vertical_speed") ==
        Approx(soft->Metric("touchdown_vertical_speed")).margin(0.05));
  // The stiff gear bounces the vehicle for about a second after touchdown (hops at up to 0.6 m/s
  // with the rotors spinning down), and where it comes to rest depends on the rotors' inflow in
  // those small climbs and descents: 2-4 cm from the soft landing with the former descent guard
  // (hover inflow held in any descent), 2-13 cm over stiffness 1e5-4e6 N/m with momentum theory
  // there (descent_model johnson2005, issue #11). The bound is the bouncing, not the step.
  CHECK(std::hypot(stiff->Metric("landing_north") - soft->Metric("landing_north"),
                   stiff->Metric("landing_east") - soft->Metric("landing_east")) < 0.15);
}

TEST_CASE("Determinism: the same seed gives bit-identical logged datasets; another seed changes "
          "the turbulence and the navigation error (counter-based streams, issue #3 item 9)") {
  auto run = [](int seed) {
    return Fly("ingenuity_flight59",
               {"/flight_plan/segments=[{\"type\":\"takeoff\",\"altitude\":3},"
                "{\"type\":\"goto\",\"north\":4,\"east\":2,\"speed\":2},{\"type\":\"land\"}]",
                "/environment/wind/turbulence/enabled=true", "/seed=" + std::to_string(seed),
                "/navigation/position_random_walk=0.01", "/simulation/final_time=\"12 s\""});
  };
  const auto a = run(7), b = run(7), c = run(8);
  REQUIRE(a->rows() == b->rows());
  REQUIRE(a->rows() > 100);
  const auto& la = a->log();
  const auto& lb = b->log();
  REQUIRE(la.selected() == lb.selected());
  const auto& specs = la.table().Describe();
  for (std::size_t k = 0; k < la.selected().size(); ++k) {
    const std::size_t n =
        static_cast<std::size_t>(la.rows()) * static_cast<std::size_t>(specs[la.selected()[k]].size);
    INFO(specs[la.selected()[k]].name);
    CHECK(std::memcmp(la.series(k), lb.series(k), n * sizeof(double)) == 0);
  }
  CHECK(std::memcmp(la.time(), lb.time(), static_cast<std::size_t>(la.rows()) * sizeof(double)) == 0);
  REQUIRE(c->rows() > 100);
  const std::size_t rows = static_cast<std::size_t>(std::min(a->rows(), c->rows()));
  auto differs = [&](const std::string& name, int comp) {
    const auto x = a->Series(name, comp), y = c->Series(name, comp);
    for (std::size_t i = 0; i < rows; ++i) {
      if (x[i] != y[i]) return true;
    }
    return false;
  };
  CHECK(differs("env.wind_W", 2));
  CHECK(differs("nav.position_error", 0));
}

TEST_CASE("The navigation error is updated at its own rate: a 100 Hz and a 500 Hz controller fly "
          "the same error realisation; at a controller rate it does not divide it is rounded to "
          "whole ticks") {
  auto run = [](const char* rate) {
    return Fly("ingenuity_flight59",
               {"/flight_plan/segments=[{\"type\":\"takeoff\",\"altitude\":3},"
                "{\"type\":\"goto\",\"north\":3,\"east\":0,\"speed\":1},{\"type\":\"land\"}]",
                "/simulation/rotor_mode=azimuth_averaged", std::string("/controller/rate=\"") + rate + "\"",
                "/navigation/yaw_random_walk=0", "/navigation/position_random_walk=0.01",
                "/simulation/final_time=\"8 s\""});
  };
  const auto a = run("500 Hz"), b = run("100 Hz");
  const std::size_t rows = static_cast<std::size_t>(std::min(a->rows(), b->rows()));
  REQUIRE(rows > 300);
  const auto ta = a->Time(), tb = b->Time();
  // Without heading error the knowledge error does not depend on the flown trajectory: both
  // controllers see the same random walks at the same update times (50 Hz, the logging rate).
  for (int c = 0; c < 2; ++c) {
    const auto ea = a->Series("nav.position_error", c), eb = b->Series("nav.position_error", c);
    std::size_t same = 0;
    for (std::size_t i = 0; i < rows; ++i) {
      CHECK(ta[i] == Approx(tb[i]).margin(1e-9));
      same += ea[i] == eb[i] ? 1 : 0;
    }
    CHECK(same == rows);
  }
  CHECK(a->Series("nav.position_error", 0)[rows - 1] != 0.0);
  for (const char* r : {"120 Hz", "30 Hz"}) {
    INFO(r);
    const auto l = scenario::LoadScenario({Template("ingenuity_flight59")},
                                          {std::string("/controller/rate=\"") + r + "\""});
    const double dt = 1.0 / l.model.settings.controller_rate;
    CHECK(l.model.settings.navigation_every_ticks == (std::string(r) == "120 Hz" ? 2 : 1));
    CHECK(l.model.settings.navigation_period == Approx(l.model.settings.navigation_every_ticks * dt));
  }
}

TEST_CASE("Signal selection: /logging/signals globs pick exactly the matching signals; a pattern "
          "that matches nothing is refused before simulating") {
  const auto f = Fly("ingenuity_flight59", {ShortPlan(1, 0.5), "/simulation/final_time=\"2 s\"",
                                            "/logging/signals=[\"body.*\",\"*.thrust\"]"});
  const auto& specs = f->log().table().Describe();
  std::vector<std::string> expected;
  for (const auto& s : specs) {
    if (s.name.rfind("body.", 0) == 0 ||
        (s.name.size() > 7 && s.name.compare(s.name.size() - 7, 7, ".thrust") == 0)) {
      expected.push_back(s.name);
    }
  }
  std::vector<std::string> got;
  for (int id : f->log().selected()) got.push_back(specs[static_cast<std::size_t>(id)].name);
  CHECK(got == expected);
  CHECK(f->Logged("body.height_agl"));
  CHECK(f->Logged("upper.thrust"));
  CHECK(f->Logged("lower.thrust"));
  CHECK_FALSE(f->Logged("power.energy"));
  CHECK_FALSE(f->Logged("upper.torque"));
  // Logging rate: 50 Hz over 2 s plus the row at t = 0.
  CHECK(f->rows() == 101);

  CHECK_THROWS_AS(Fly("ingenuity_flight59", {"/logging/signals=[\"bdy.*\"]"}), std::invalid_argument);
}

TEST_CASE("Logging leaves the flight untouched: other rates and other signal sets fly the same "
          "summary, events and warnings bit for bit, and rows logged at the same time are equal "
          "(rk4 blade-resolved, cvode_bdf azimuth-averaged; issue #14 rerun)") {
  struct Case {
    std::string name;
    std::vector<std::string> sets;
  };
  const std::vector<Case> cases = {
      {"rk4 blade-resolved", {}},
      {"cvode_bdf azimuth-averaged",
       {"/simulation/integrator=\"cvode_bdf\"", "/simulation/rotor_mode=\"azimuth_averaged\""}},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    auto fly = [&](const std::string& rate, const std::string& signals) {
      std::vector<std::string> sets = c.sets;
      sets.push_back(ShortPlan(2.0, 1.0));
      sets.push_back("/environment/wind/turbulence/enabled=true");
      sets.push_back("/logging/rate=\"" + rate + "\"");
      sets.push_back("/logging/signals=" + signals);
      return Fly("ingenuity_flight59", sets);
    };
    const auto slow = fly("10 Hz", "[\"*\"]");
    const auto fast = fly("50 Hz", "[\"*\"]");
    const auto few = fly("25 Hz", "[\"body.*\"]");
    REQUIRE(slow->status.outcome == SimOutcome::kLanded);
    for (const Flight* other : {fast.get(), few.get()}) {
      REQUIRE(other->status.outcome == slow->status.outcome);
      CHECK(other->status.time == slow->status.time);
      REQUIRE(other->summary.size() == slow->summary.size());
      for (std::size_t i = 0; i < slow->summary.size(); ++i) {
        INFO(slow->summary[i].name);
        CHECK(other->summary[i].name == slow->summary[i].name);
        const auto* a = std::get_if<double>(&slow->summary[i].value);
        const auto* b = std::get_if<double>(&other->summary[i].value);
        if (a && b) {
          CHECK((std::memcmp(a, b, sizeof(double)) == 0));
        } else {
          CHECK(slow->summary[i].value == other->summary[i].value);
        }
      }
      const output::Logger& la = slow->log();
      const output::Logger& lb = other->log();
      REQUIRE(la.events() == lb.events());
      for (std::int64_t e = 0; e < la.events(); ++e) {
        CHECK(la.event_time(e) == lb.event_time(e));
        CHECK(la.event_kind(e) == lb.event_kind(e));
      }
      REQUIRE(la.warning_kinds() == lb.warning_kinds());
      for (int w = 0; w < static_cast<int>(la.warning_kinds().size()); ++w) {
        INFO(la.warning_kinds()[static_cast<std::size_t>(w)]);
        CHECK(la.warning_count(w) == lb.warning_count(w));
      }
    }
    // Every 10 Hz row is a 50 Hz row: the same state and held commands, so the same values.
    const auto t10 = slow->Time(), t50 = fast->Time();
    REQUIRE(t10.size() > 20);
    for (const char* name : {"body.p_WB", "lower.thrust", "battery.voltage", "controller.mode"}) {
      INFO(name);
      const auto a = slow->Series(name), b = fast->Series(name);
      std::size_t j = 0, matched = 0;
      for (std::size_t i = 0; i < t10.size(); ++i) {
        while (j < t50.size() && t50[j] < t10[i]) ++j;
        if (j < t50.size() && t50[j] == t10[i]) {
          CHECK(a[i] == b[j]);
          ++matched;
        }
      }
      CHECK(matched + 1 >= t10.size());  // all but possibly the run's last (off-grid) row
    }
  }
}

}  // namespace
}  // namespace rotorsweep::sim::test
