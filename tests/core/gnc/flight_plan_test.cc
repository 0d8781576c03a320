// Flight-plan executor tests against a kinematic "perfect follower" (the estimate equals the
// reference, a flat ground at height 0): mode logic, profiles, touchdown detection and fault
// protection timing, independent of any plant.
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "core/gnc/flight_plan.h"

namespace rotorsweep::gnc {
namespace {

constexpr double kDt = 0.002;  // 500 Hz

struct Follower {
  EstimatedState est;
  // Move the estimate onto the reference (never below the ground).
  void Follow(const Reference& r) {
    est.p_WB_W.head<2>() = r.p_NE;
    est.height_agl = std::max(0.0, r.height_agl);
    est.vertical_speed_up = r.height_agl > 0.0 ? r.vertical_speed_up : 0.0;
    est.v_WB_W.head<2>() = r.v_NE;
    est.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(r.yaw, Eigen::Vector3d::UnitZ()));
  }
};

Segment Make(SegmentType type, double h = 0.0, double rate = 0.0, double duration = 0.0) {
  Segment s;
  s.type = type;
  s.height_agl = h;
  s.vertical_rate = rate;
  s.duration = duration;
  return s;
}

TEST_CASE("gnc flight plan: take-off spins up with the loops open, then climbs with a "
          "rate- and acceleration-limited profile",
          "[gnc][flight_plan]") {
  FlightPlanModel m;
  m.segments = {Make(SegmentType::kTakeoff, 5.0, 1.0), Make(SegmentType::kHover, 0, 0, 2.0)};
  m.spin_up_time = 3.0;
  FlightPlanData d;
  Follower f;
  ResetFlightPlan(m, d, f.est);
  double max_rate = 0.0, max_accel = 0.0, prev_rate = 0.0;
  std::int64_t climb_tick = -1, hover_tick = -1;
  for (std::int64_t k = 0; k < 10000 && hover_tick < 0; ++k) {
    const Reference& r = StepFlightPlan(m, d, k, kDt, f.est);
    if (k < 1500) {
      REQUIRE(r.mode == FlightMode::kSpinUp);
      REQUIRE_FALSE(r.control_active);
      REQUIRE(r.rotor_speed_fraction == Approx(static_cast<double>(k) * kDt / 3.0));
    }
    if (r.mode == FlightMode::kClimb && climb_tick < 0) climb_tick = k;
    if (r.mode == FlightMode::kHover) hover_tick = k;
    if (r.mode == FlightMode::kClimb) {
      REQUIRE(r.control_active);
      max_rate = std::max(max_rate, r.vertical_speed_up);
      max_accel = std::max(max_accel, std::abs(r.vertical_speed_up - prev_rate) / kDt);
      prev_rate = r.vertical_speed_up;
    }
    f.Follow(r);
  }
  CHECK(climb_tick == 1500);
  CHECK(max_rate == Approx(1.0));
  CHECK(max_accel <= 0.5 + 1e-9);
  // 5 m at 1 m/s with half-sine ramps of peak 0.5 m/s^2 (T = π 1 / (2 0.5) = π s): 5 + π s of climb.
  CHECK(static_cast<double>(hover_tick - climb_tick) * kDt == Approx(5.0 + std::numbers::pi).margin(0.01));
  CHECK(d.reference.height_agl == 5.0);
  CHECK(d.reference.integrators_enabled);
}

TEST_CASE("gnc flight plan: touchdown needs the speed condition below the arm height for the "
          "persistence time, then spin-down and disarm (seed 4.2, Flight 59)",
          "[gnc][flight_plan][touchdown]") {
  FlightPlanModel m;
  m.segments = {Make(SegmentType::kLand, 0.0, 0.75)};
  m.touchdown_persistence = 0.5;
  m.spin_down_time = 2.0;
  FlightPlanData d;
  Follower f;
  f.est.height_agl = 3.0;  // airborne hover at 3 m: speed ~0 but above the arm height
  ResetFlightPlan(m, d, f.est);
  std::int64_t ground_tick = -1;
  for (std::int64_t k = 0; k < 20000 && !d.plan_complete; ++k) {
    const Reference& r = StepFlightPlan(m, d, k, kDt, f.est);
    if (k == 0) CHECK(r.mode == FlightMode::kLanding);
    if (k < 100) CHECK_FALSE(d.touchdown_detected);  // hovering start is not a touchdown
    f.Follow(r);
    if (ground_tick < 0 && f.est.height_agl == 0.0) ground_tick = k;
  }
  REQUIRE(d.touchdown_detected);
  // Stopped from the tick after reaching the ground; declared after 0.5 s.
  CHECK(static_cast<double>(d.touchdown_tick - ground_tick) * kDt == Approx(0.5).margin(0.005));
  CHECK(d.plan_complete);
  CHECK(d.reference.mode == FlightMode::kDisarmed);
  CHECK(d.reference.rotor_speed_fraction == 0.0);
  CHECK_FALSE(d.reference.control_active);
}

TEST_CASE("gnc flight plan: a contact flag declares touchdown at any height after the "
          "persistence time",
          "[gnc][flight_plan][touchdown]") {
  FlightPlanModel m;
  m.segments = {Make(SegmentType::kLand)};
  FlightPlanData d;
  Follower f;
  f.est.height_agl = 5.0;
  ResetFlightPlan(m, d, f.est);
  f.est.contact = true;
  for (std::int64_t k = 0; k < 300; ++k) StepFlightPlan(m, d, k, kDt, f.est);
  CHECK(d.touchdown_detected);
  CHECK(d.touchdown_tick == 250);  // 0.5 s default persistence
  CHECK(d.reference.mode == FlightMode::kSpinDown);
}

TEST_CASE("gnc flight plan: a tilt spike shorter than the persistence is ignored; a longer one "
          "lands now, holding the estimated position, with reason, time and value recorded "
          "(seed 4.2, Flight 56)",
          "[gnc][flight_plan][fault]") {
  FlightPlanModel m;
  m.segments = {Make(SegmentType::kHover, 0, 0, 100.0), Make(SegmentType::kLand)};
  m.max_tilt = 0.5;
  m.fault_persistence = 0.1;
  m.landing_rate = 1.0;
  FlightPlanData d;
  EstimatedState est;
  est.height_agl = 8.0;
  est.p_WB_W = Eigen::Vector3d(3.0, 4.0, -8.0);
  ResetFlightPlan(m, d, est);
  const Eigen::Quaterniond tilted(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()));
  std::int64_t k = 0;
  for (; k < 1000; ++k) StepFlightPlan(m, d, k, kDt, est);
  est.q_WB = tilted;  // 0.05 s spike
  for (; k < 1025; ++k) StepFlightPlan(m, d, k, kDt, est);
  est.q_WB = Eigen::Quaterniond::Identity();
  for (; k < 1500; ++k) StepFlightPlan(m, d, k, kDt, est);
  CHECK(d.num_faults == 0);
  CHECK(d.reference.mode == FlightMode::kHover);
  est.q_WB = tilted;
  est.p_WB_W.head<2>() = Eigen::Vector2d(3.5, 4.5);  // drifted
  for (; k < 1600; ++k) StepFlightPlan(m, d, k, kDt, est);
  REQUIRE(d.num_faults == 1);
  CHECK(d.faults[0].reason == FaultReason::kTiltExceeded);
  CHECK(d.faults[0].tick == 1500 + 50);
  CHECK(d.faults[0].time == Approx(3.1));
  CHECK(d.faults[0].value == Approx(0.6));
  CHECK(d.faults[0].limit == 0.5);
  CHECK(std::string(ToString(d.faults[0].reason)) == "tilt_exceeded");
  CHECK(d.land_now);
  CHECK(d.reference.mode == FlightMode::kEmergencyLanding);
  CHECK(d.reference.p_NE.isApprox(Eigen::Vector2d(3.5, 4.5)));
  CHECK(d.reference.vertical_speed_up < 0.0);
  CHECK(d.reference.height_agl < 8.0);
}

TEST_CASE("gnc flight plan: energy used beyond the budget lands now; faults are not checked "
          "on the ground",
          "[gnc][flight_plan][fault]") {
  FlightPlanModel m;
  m.segments = {Make(SegmentType::kTakeoff, 5.0), Make(SegmentType::kHover, 0, 0, 100.0)};
  m.energy_budget = 10000.0;
  m.spin_up_time = 1.0;
  FlightPlanData d;
  Follower f;
  ResetFlightPlan(m, d, f.est);
  f.est.energy_used = 2e4;  // over budget while spinning up: not airborne, not a fault
  for (std::int64_t k = 0; k < 400; ++k) StepFlightPlan(m, d, k, kDt, f.est);
  CHECK(d.num_faults == 0);
  for (std::int64_t k = 400; k < 1000; ++k) f.Follow(StepFlightPlan(m, d, k, kDt, f.est));
  REQUIRE(d.num_faults == 1);
  CHECK(d.faults[0].reason == FaultReason::kEnergyBudgetExceeded);
  // The climb is entered during tick 500 (after that tick's fault check): first airborne check at
  // tick 501, declared 0.1 s (50 ticks) later.
  CHECK(d.faults[0].tick == 501 + 50);
  CHECK(d.land_now);
  // Barely off the ground: land-now touches down at once and spins down.
  CHECK(d.touchdown_detected);
  CHECK(d.reference.mode == FlightMode::kSpinDown);
}

TEST_CASE("gnc flight plan: yaw turns the shortest way across +-pi at the rate limit",
          "[gnc][flight_plan]") {
  FlightPlanModel m;
  Segment yaw = Make(SegmentType::kYawTo);
  yaw.heading = -170.0 * std::numbers::pi / 180.0;
  yaw.yaw_rate = 0.2;
  m.segments = {yaw, Make(SegmentType::kHover, 0, 0, 1.0)};
  FlightPlanData d;
  Follower f;
  f.est.height_agl = 5.0;
  f.est.q_WB = Eigen::Quaterniond(
      Eigen::AngleAxisd(170.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()));
  ResetFlightPlan(m, d, f.est);
  std::int64_t done = -1;
  for (std::int64_t k = 0; k < 5000 && done < 0; ++k) {
    const Reference& r = StepFlightPlan(m, d, k, kDt, f.est);
    if (r.mode == FlightMode::kYaw) {
      CHECK(r.yaw_rate >= 0.0);  // +20 deg the short way, never -340
      CHECK(std::abs(r.yaw_rate) <= 0.2);
    }
    if (r.mode == FlightMode::kHover) done = k;
    f.Follow(r);
  }
  REQUIRE(done > 0);
  CHECK(static_cast<double>(done) * kDt == Approx((20.0 * std::numbers::pi / 180.0) / 0.2)
                                               .margin(0.01));
  CHECK(WrapAngle(d.reference.yaw - yaw.heading) == Approx(0.0).margin(1e-12));
}

TEST_CASE("gnc flight plan: goto follows a jerk-limited speed profile to the waypoint and waits "
          "for the estimate to be within tolerance",
          "[gnc][flight_plan]") {
  FlightPlanModel m;
  Segment g = Make(SegmentType::kGoto, 5.0);
  g.north = 30.0;
  g.east = 40.0;
  g.ground_speed = 5.0;
  m.segments = {g, Make(SegmentType::kHover, 0, 0, 1.0)};
  m.horizontal_acceleration = 1.0;
  FlightPlanData d;
  Follower f;
  f.est.height_agl = 5.0;
  ResetFlightPlan(m, d, f.est);
  double max_speed = 0.0, max_accel = 0.0, max_accel_step = 0.0;
  Eigen::Vector2d previous_accel = Eigen::Vector2d::Zero();
  std::int64_t k = 0;
  // Hold the estimate 1 m short of the waypoint: the segment must not complete.
  for (; k < 10000; ++k) {
    const Reference& r = StepFlightPlan(m, d, k, kDt, f.est);
    max_speed = std::max(max_speed, r.v_NE.norm());
    max_accel = std::max(max_accel, r.a_NE.norm());
    max_accel_step = std::max(max_accel_step, (r.a_NE - previous_accel).norm());
    previous_accel = r.a_NE;
    CHECK(std::abs(r.v_NE.x() * 4.0 - r.v_NE.y() * 3.0) < 1e-9);  // along the line
    f.Follow(r);
    f.est.p_WB_W.head<2>() -= 1.0 * Eigen::Vector2d(0.6, 0.8);
  }
  CHECK(d.reference.mode == FlightMode::kTranslate);
  CHECK(d.reference.p_NE.isApprox(Eigen::Vector2d(30.0, 40.0)));
  CHECK(max_speed == Approx(5.0));
  // Peak acceleration A, reached smoothly: a step per tick of at most the jerk bound π A / T
  // (T = π V / (2 A) = 7.85 s) times the tick — a trapezoid would step by A = 1 m/s^2 at once.
  CHECK(max_accel == Approx(1.0).epsilon(1e-4));
  CHECK(max_accel_step <= std::numbers::pi * 1.0 / (std::numbers::pi * 5.0 / 2.0) * kDt * 1.0001);
  f.Follow(d.reference);
  StepFlightPlan(m, d, k, kDt, f.est);
  CHECK(d.reference.mode == FlightMode::kHover);
  // 50 m at 5 m/s with half-sine ramps of peak 1 m/s^2 (T = π 5 / 2 s each): L / V + T of motion.
  FlightPlanData d2;
  Follower f2;
  f2.est.height_agl = 5.0;
  ResetFlightPlan(m, d2, f2.est);
  std::int64_t arrive = -1;
  for (std::int64_t j = 0; j < 10000 && arrive < 0; ++j) {
    const Reference& r = StepFlightPlan(m, d2, j, kDt, f2.est);
    if (r.mode == FlightMode::kHover) arrive = j;
    f2.Follow(r);
  }
  CHECK(static_cast<double>(arrive) * kDt == Approx(10.0 + std::numbers::pi * 5.0 / 2.0).margin(0.005));
}

TEST_CASE("gnc flight plan: land then take off again (two hops); a plan without landing keeps "
          "hovering; an empty plan is disarmed",
          "[gnc][flight_plan]") {
  FlightPlanModel m;
  m.segments = {Make(SegmentType::kTakeoff, 2.0), Make(SegmentType::kLand),
                Make(SegmentType::kTakeoff, 3.0)};
  m.spin_up_time = 1.0;
  m.spin_down_time = 1.0;
  FlightPlanData d;
  Follower f;
  ResetFlightPlan(m, d, f.est);
  int spin_ups = 0;
  FlightMode prev = FlightMode::kPreflight;
  for (std::int64_t k = 0; k < 20000; ++k) {
    const Reference& r = StepFlightPlan(m, d, k, kDt, f.est);
    if (r.mode == FlightMode::kSpinUp && prev != FlightMode::kSpinUp) ++spin_ups;
    prev = r.mode;
    f.Follow(r);
  }
  CHECK(spin_ups == 2);
  CHECK(d.reference.mode == FlightMode::kHover);  // after the last take-off: holds 3 m
  CHECK(d.reference.height_agl == 3.0);
  CHECK_FALSE(d.plan_complete);

  FlightPlanModel empty;
  FlightPlanData e;
  ResetFlightPlan(empty, e, EstimatedState{});
  CHECK(StepFlightPlan(empty, e, 0, kDt, EstimatedState{}).mode == FlightMode::kDisarmed);
  CHECK(e.plan_complete);
}

TEST_CASE("gnc flight plan: validation names the segment, field and rule", "[gnc][flight_plan]") {
  FlightPlanModel m;
  Segment g = Make(SegmentType::kGoto, 5.0);
  g.ground_speed = -1.0;
  m.segments = {Make(SegmentType::kTakeoff, 5.0), g};
  m.landing_rate = 0.0;
  const auto msgs = m.Validate();
  REQUIRE(msgs.size() == 2);
  CHECK_THROWS_WITH(m.ValidateOrThrow(), Catch::Contains("flight_plan.landing_rate = 0") &&
                                             Catch::Contains("segments[1] (goto).ground_speed"));
  FlightPlanData d;
  CHECK_THROWS_AS(ResetFlightPlan(m, d, EstimatedState{}), std::invalid_argument);
}

}  // namespace
}  // namespace rotorsweep::gnc
