#include "core/gnc/flight_plan.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace rotorsweep::gnc {
namespace {

// Time comparisons on integer ticks: elapsed >= duration within a small fraction of a tick.
bool Elapsed(std::int64_t tick, std::int64_t start_tick, double dt, double duration) {
  return static_cast<double>(tick - start_tick) * dt >= duration - 1e-9 * std::max(1.0, duration);
}

double SegmentVerticalRate(const FlightPlanModel& model, const Segment& s) {
  return s.vertical_rate > 0.0 ? s.vertical_rate : model.default_vertical_rate;
}

// Linear ramp from `start` towards `target` at `rate`; returns the value and writes the
// feed-forward rate (0 once arrived) and whether it has arrived.
double Ramp(double start, double target, double rate, double t, double* rate_ff, bool* arrived) {
  const double delta = target - start;
  const double travelled = rate * t;
  if (travelled >= std::abs(delta)) {
    *rate_ff = 0.0;
    *arrived = true;
    return target;
  }
  const double sign = delta >= 0.0 ? 1.0 : -1.0;
  *rate_ff = sign * rate;
  *arrived = false;
  return start + sign * travelled;
}

// Forward declaration: the vertical moves use the same speed profile as the goto line.
bool SpeedProfile(double L, double V, double A, double t, double* s, double* v, double* a);

// Vertical move from `start` to `target` at `rate` with peak acceleration `accel` (SpeedProfile);
// writes the feed-forward vertical speed and whether it has arrived.
double VerticalProfile(double start, double target, double rate, double accel, double t,
                       double* rate_ff, bool* arrived) {
  const double delta = target - start;
  const double sign = delta >= 0.0 ? 1.0 : -1.0;
  double s = 0.0, v = 0.0, a = 0.0;
  *arrived = SpeedProfile(std::abs(delta), rate, accel, t, &s, &v, &a);
  *rate_ff = sign * v;
  return start + sign * s;
}

// Open-ended descent at `rate`, reached by the same half-sine acceleration ramp of peak `accel`
// (duration T = π rate / (2 accel)): height and feed-forward speed.
double DescentProfile(double start, double rate, double accel, double t, double* rate_ff) {
  const double T = std::numbers::pi * rate / (2.0 * accel);
  if (t < T) {
    const double w = std::numbers::pi / T;
    *rate_ff = -0.5 * rate * (1.0 - std::cos(w * t));
    return start - 0.5 * rate * (t - std::sin(w * t) / w);
  }
  *rate_ff = -rate;
  return start - 0.5 * rate * T - rate * (t - T);
}

// Jerk-limited speed profile over a distance L with cruise speed V and peak acceleration A: the
// speed ramps as v = V_p (1 − cos(π t / T)) / 2 over T = π V_p / (2 A), so the acceleration rises
// and falls as a half sine (continuous, peak A, jerk ≤ π A / T) instead of stepping as in a
// trapezoid — an acceleration step is a step in the attitude command, which excites the
// vehicle's pitch. Cruise at V_p = V, then the mirror-image ramp down; when L is too short to
// reach V (L < V T), V_p = sqrt(2 A L / π) and there is no cruise. Total time L / V_p + T.
// Writes distance s, speed v and acceleration a at time t; true once finished.
bool SpeedProfile(double L, double V, double A, double t, double* s, double* v, double* a) {
  if (L <= 0.0) {
    *s = 0.0; *v = 0.0; *a = 0.0;
    return true;
  }
  double v_peak = V;
  double T = std::numbers::pi * V / (2.0 * A);
  double t_cruise = (L - V * T) / V;
  if (t_cruise < 0.0) {
    v_peak = std::sqrt(2.0 * A * L / std::numbers::pi);
    T = std::numbers::pi * v_peak / (2.0 * A);
    t_cruise = 0.0;
  }
  const double w = std::numbers::pi / T;
  const double t_total = 2.0 * T + t_cruise;
  if (t >= t_total) {
    *s = L; *v = 0.0; *a = 0.0;
    return true;
  }
  if (t < T) {
    *s = 0.5 * v_peak * (t - std::sin(w * t) / w);
    *v = 0.5 * v_peak * (1.0 - std::cos(w * t));
    *a = 0.5 * v_peak * w * std::sin(w * t);
  } else if (t < T + t_cruise) {
    *s = 0.5 * v_peak * T + v_peak * (t - T); *v = v_peak; *a = 0.0;
  } else {
    const double t_left = t_total - t;
    *s = L - 0.5 * v_peak * (t_left - std::sin(w * t_left) / w);
    *v = 0.5 * v_peak * (1.0 - std::cos(w * t_left));
    *a = -0.5 * v_peak * w * std::sin(w * t_left);
  }
  return false;
}

void SetMode(FlightPlanData& data, FlightMode mode, std::int64_t tick) {
  data.mode = mode;
  data.mode_start_tick = tick;
}

// Reference holding position, height and heading still, loops closed.
void HoldReference(FlightPlanData& data) {
  Reference& r = data.reference;
  r.v_NE.setZero();
  r.a_NE.setZero();
  r.vertical_speed_up = 0.0;
  r.yaw_rate = 0.0;
}

void EnterSegment(const FlightPlanModel& model, FlightPlanData& data, int index,
                  std::int64_t tick, double dt, const EstimatedState& est) {
  data.segment_index = index;
  data.segment_start_tick = tick;
  data.segment_start_time = static_cast<double>(tick) * dt;
  Reference& r = data.reference;
  HoldReference(data);
  data.start_p_NE = r.p_NE;
  data.start_height = r.height_agl;
  data.start_yaw = r.yaw;
  data.touchdown_candidate_tick = -1;
  if (index >= static_cast<int>(model.segments.size())) {
    // Plan exhausted: disarmed if on the ground, else hold the final reference.
    if (data.mode == FlightMode::kDisarmed || data.mode == FlightMode::kSpinDown ||
        data.mode == FlightMode::kPreflight) {
      SetMode(data, FlightMode::kDisarmed, tick);
      data.plan_complete = true;
    } else {
      SetMode(data, FlightMode::kHover, tick);
    }
    return;
  }
  const Segment& s = model.segments[static_cast<std::size_t>(index)];
  switch (s.type) {
    case SegmentType::kTakeoff:
      // Capture the ground position and heading from the estimate; loops open while spinning up.
      r.p_NE = est.p_WB_W.head<2>();
      r.yaw = YawOf(est.q_WB);
      r.height_agl = est.height_agl;
      data.start_p_NE = r.p_NE;
      data.start_yaw = r.yaw;
      SetMode(data, model.spin_up_time > 0.0 ? FlightMode::kSpinUp : FlightMode::kClimb, tick);
      data.start_height = est.height_agl;
      break;
    case SegmentType::kClimbTo: SetMode(data, FlightMode::kClimb, tick); break;
    case SegmentType::kHover: SetMode(data, FlightMode::kHover, tick); break;
    case SegmentType::kGoto: {
      const Eigen::Vector2d d = Eigen::Vector2d(s.north, s.east) - data.start_p_NE;
      data.goto_length = d.norm();
      data.goto_direction = data.goto_length > 0.0 ? Eigen::Vector2d(d / data.goto_length)
                                                   : Eigen::Vector2d::Zero();
      SetMode(data, FlightMode::kTranslate, tick);
      break;
    }
    case SegmentType::kYawTo: SetMode(data, FlightMode::kYaw, tick); break;
    case SegmentType::kDescend: SetMode(data, FlightMode::kDescend, tick); break;
    case SegmentType::kLand: SetMode(data, FlightMode::kLanding, tick); break;
  }
}

// Touchdown detection in the landing modes; true once declared.
bool CheckTouchdown(const FlightPlanModel& model, FlightPlanData& data, std::int64_t tick,
                    double dt, const EstimatedState& est) {
  const bool stopped = est.height_agl < model.touchdown_arm_height &&
                       std::abs(est.vertical_speed_up) < model.touchdown_speed_threshold;
  if (!(est.contact || stopped)) {
    data.touchdown_candidate_tick = -1;
    return false;
  }
  if (data.touchdown_candidate_tick < 0) data.touchdown_candidate_tick = tick;
  if (!Elapsed(tick, data.touchdown_candidate_tick, dt, model.touchdown_persistence)) return false;
  data.touchdown_detected = true;
  data.touchdown_tick = tick;
  data.touchdown_time = static_cast<double>(tick) * dt;
  return true;
}

bool Airborne(FlightMode mode) {
  return mode == FlightMode::kClimb || mode == FlightMode::kHover ||
         mode == FlightMode::kTranslate || mode == FlightMode::kYaw ||
         mode == FlightMode::kDescend;
}

// Fault protection; true when a fault has just been declared.
bool CheckFaults(const FlightPlanModel& model, FlightPlanData& data, std::int64_t tick, double dt,
                 const EstimatedState& est) {
  if (!model.fault_protection) return false;
  if (!Airborne(data.mode) && data.mode != FlightMode::kEmergencyLanding) return false;
  const std::array<double, kNumFaultReasons> value = {est.height_agl, TiltOf(est.q_WB),
                                                      est.energy_used};
  const std::array<double, kNumFaultReasons> limit = {model.max_height_agl, model.max_tilt,
                                                      model.energy_budget};
  bool declared = false;
  for (int i = 0; i < kNumFaultReasons; ++i) {
    auto& candidate = data.fault_candidate_tick[static_cast<std::size_t>(i)];
    if (data.fault_recorded[static_cast<std::size_t>(i)]) continue;
    if (!(value[i] > limit[i])) {
      candidate = -1;
      continue;
    }
    if (candidate < 0) candidate = tick;
    if (!Elapsed(tick, candidate, dt, model.fault_persistence)) continue;
    FaultRecord& rec = data.faults[static_cast<std::size_t>(data.num_faults++)];
    rec.reason = static_cast<FaultReason>(i);
    rec.tick = tick;
    rec.time = static_cast<double>(tick) * dt;
    rec.value = value[i];
    rec.limit = limit[i];
    data.fault_recorded[static_cast<std::size_t>(i)] = true;
    declared = true;
  }
  return declared && !data.land_now;
}

void StartLandNow(FlightPlanData& data, std::int64_t tick, const EstimatedState& est) {
  data.land_now = true;
  Reference& r = data.reference;
  HoldReference(data);
  r.p_NE = est.p_WB_W.head<2>();
  r.height_agl = est.height_agl;
  data.start_p_NE = r.p_NE;
  data.start_height = est.height_agl;
  data.start_yaw = r.yaw;
  data.touchdown_candidate_tick = -1;
  SetMode(data, FlightMode::kEmergencyLanding, tick);
}

// Reference of the current segment at this tick; true when the segment is complete.
bool UpdateSegment(const FlightPlanModel& model, FlightPlanData& data, std::int64_t tick,
                   double dt, const EstimatedState& est) {
  Reference& r = data.reference;
  const double t_mode = static_cast<double>(tick - data.mode_start_tick) * dt;
  const double t_seg = static_cast<double>(tick - data.segment_start_tick) * dt;
  if (data.segment_index >= static_cast<int>(model.segments.size())) {
    HoldReference(data);
    return false;
  }
  const Segment& s = model.segments[static_cast<std::size_t>(data.segment_index)];
  bool arrived = false;
  switch (s.type) {
    case SegmentType::kTakeoff: {
      if (data.mode == FlightMode::kSpinUp) {
        HoldReference(data);
        r.height_agl = est.height_agl;
        if (!Elapsed(tick, data.mode_start_tick, dt, model.spin_up_time)) return false;
        SetMode(data, FlightMode::kClimb, tick);
        data.start_height = est.height_agl;
      }
      const double t_climb = static_cast<double>(tick - data.mode_start_tick) * dt;
      r.height_agl = VerticalProfile(data.start_height, s.height_agl, SegmentVerticalRate(model, s),
                                     model.vertical_acceleration, t_climb, &r.vertical_speed_up,
                                     &arrived);
      return arrived && std::abs(est.height_agl - s.height_agl) < model.altitude_tolerance;
    }
    case SegmentType::kClimbTo:
      r.height_agl = VerticalProfile(data.start_height, s.height_agl, SegmentVerticalRate(model, s),
                                     model.vertical_acceleration, t_seg, &r.vertical_speed_up,
                                     &arrived);
      return arrived && std::abs(est.height_agl - s.height_agl) < model.altitude_tolerance;
    case SegmentType::kHover:
      HoldReference(data);
      return Elapsed(tick, data.segment_start_tick, dt, s.duration);
    case SegmentType::kGoto: {
      double dist = 0.0, speed = 0.0, accel = 0.0;
      const bool line_done = SpeedProfile(data.goto_length, s.ground_speed,
                                       model.horizontal_acceleration, t_seg, &dist, &speed, &accel);
      r.p_NE = data.start_p_NE + dist * data.goto_direction;
      r.v_NE = speed * data.goto_direction;
      r.a_NE = accel * data.goto_direction;
      r.height_agl = VerticalProfile(data.start_height, s.height_agl, SegmentVerticalRate(model, s),
                                     model.vertical_acceleration, t_seg, &r.vertical_speed_up,
                                     &arrived);
      const Eigen::Vector2d waypoint(s.north, s.east);
      return line_done && arrived &&
             (est.p_WB_W.head<2>() - waypoint).norm() < model.position_tolerance &&
             std::abs(est.height_agl - s.height_agl) < model.altitude_tolerance;
    }
    case SegmentType::kYawTo: {
      const double rate = s.yaw_rate > 0.0 ? s.yaw_rate : model.default_yaw_rate;
      const double delta = WrapAngle(s.heading - data.start_yaw);
      r.yaw = WrapAngle(Ramp(0.0, delta, rate, t_seg, &r.yaw_rate, &arrived) + data.start_yaw);
      return arrived && std::abs(WrapAngle(YawOf(est.q_WB) - s.heading)) < model.yaw_tolerance;
    }
    case SegmentType::kDescend: {
      r.height_agl = DescentProfile(data.start_height, SegmentVerticalRate(model, s),
                                    model.vertical_acceleration, t_seg, &r.vertical_speed_up);
      return Elapsed(tick, data.segment_start_tick, dt, s.duration);
    }
    case SegmentType::kLand: {
      if (data.mode == FlightMode::kLanding) {
        const double rate = s.vertical_rate > 0.0 ? s.vertical_rate : model.landing_rate;
        r.height_agl = DescentProfile(data.start_height, rate, model.vertical_acceleration, t_mode,
                                      &r.vertical_speed_up);
        if (CheckTouchdown(model, data, tick, dt, est)) {
          SetMode(data, FlightMode::kSpinDown, tick);
          HoldReference(data);
        }
        return false;
      }
      // kSpinDown
      HoldReference(data);
      return Elapsed(tick, data.mode_start_tick, dt, model.spin_down_time);
    }
  }
  return false;
}

// Land-now sequence after a fault.
void UpdateLandNow(const FlightPlanModel& model, FlightPlanData& data, std::int64_t tick,
                   double dt, const EstimatedState& est) {
  Reference& r = data.reference;
  const double t_mode = static_cast<double>(tick - data.mode_start_tick) * dt;
  if (data.mode == FlightMode::kEmergencyLanding) {
    r.height_agl = DescentProfile(data.start_height, model.landing_rate,
                                  model.vertical_acceleration, t_mode, &r.vertical_speed_up);
    if (CheckTouchdown(model, data, tick, dt, est)) {
      SetMode(data, FlightMode::kSpinDown, tick);
      HoldReference(data);
    }
  } else if (data.mode == FlightMode::kSpinDown) {
    HoldReference(data);
    if (Elapsed(tick, data.mode_start_tick, dt, model.spin_down_time)) {
      SetMode(data, FlightMode::kDisarmed, tick);
      data.plan_complete = true;
      data.segment_index = static_cast<int>(model.segments.size());
    }
  } else {
    HoldReference(data);
  }
}

void FillModeOutputs(const FlightPlanModel& model, FlightPlanData& data, std::int64_t tick,
                     double dt, const EstimatedState& est) {
  Reference& r = data.reference;
  r.mode = data.mode;
  const double t_mode = static_cast<double>(tick - data.mode_start_tick) * dt;
  switch (data.mode) {
    case FlightMode::kPreflight:
    case FlightMode::kDisarmed:
      r.rotor_speed_fraction = 0.0;
      r.control_active = false;
      break;
    case FlightMode::kSpinUp:
      r.rotor_speed_fraction = std::clamp(t_mode / model.spin_up_time, 0.0, 1.0);
      r.control_active = false;
      break;
    case FlightMode::kSpinDown:
      r.rotor_speed_fraction =
          model.spin_down_time > 0.0 ? std::clamp(1.0 - t_mode / model.spin_down_time, 0.0, 1.0)
                                     : 0.0;
      r.control_active = false;
      break;
    default:
      r.rotor_speed_fraction = 1.0;
      r.control_active = true;
      break;
  }
  r.integrators_enabled = r.control_active && est.height_agl > model.integrator_enable_height;
}

}  // namespace

const char* ToString(SegmentType type) {
  switch (type) {
    case SegmentType::kTakeoff: return "takeoff";
    case SegmentType::kClimbTo: return "climb_to";
    case SegmentType::kHover: return "hover";
    case SegmentType::kGoto: return "goto";
    case SegmentType::kYawTo: return "yaw_to";
    case SegmentType::kDescend: return "descend";
    case SegmentType::kLand: return "land";
  }
  return "unknown";
}

const char* ToString(FaultReason reason) {
  switch (reason) {
    case FaultReason::kHeightAboveAltimeterRange: return "height_above_altimeter_range";
    case FaultReason::kTiltExceeded: return "tilt_exceeded";
    case FaultReason::kEnergyBudgetExceeded: return "energy_budget_exceeded";
  }
  return "unknown";
}

std::vector<std::string> FlightPlanModel::Validate() const {
  std::vector<std::string> msgs;
  auto check = [&msgs](bool ok, const std::string& field, double value, const char* rule) {
    if (!ok) {
      std::ostringstream os;
      os << field << " = " << value << ": " << rule;
      msgs.push_back(os.str());
    }
  };
  check(spin_up_time >= 0.0, "flight_plan.spin_up_time", spin_up_time, "must be >= 0");
  check(spin_down_time >= 0.0, "flight_plan.spin_down_time", spin_down_time, "must be >= 0");
  check(default_vertical_rate > 0.0, "flight_plan.default_vertical_rate", default_vertical_rate,
        "must be > 0");
  check(landing_rate > 0.0, "flight_plan.landing_rate", landing_rate, "must be > 0");
  check(default_yaw_rate > 0.0, "flight_plan.default_yaw_rate", default_yaw_rate, "must be > 0");
  check(vertical_acceleration > 0.0, "flight_plan.vertical_acceleration", vertical_acceleration,
        "must be > 0");
  check(horizontal_acceleration > 0.0, "flight_plan.horizontal_acceleration",
        horizontal_acceleration, "must be > 0");
  check(altitude_tolerance > 0.0, "flight_plan.altitude_tolerance", altitude_tolerance,
        "must be > 0");
  check(position_tolerance > 0.0, "flight_plan.position_tolerance", position_tolerance,
        "must be > 0");
  check(yaw_tolerance > 0.0, "flight_plan.yaw_tolerance", yaw_tolerance, "must be > 0");
  check(touchdown_arm_height > 0.0, "flight_plan.touchdown_arm_height", touchdown_arm_height,
        "must be > 0");
  check(touchdown_speed_threshold > 0.0, "flight_plan.touchdown_speed_threshold",
        touchdown_speed_threshold, "must be > 0");
  check(touchdown_persistence >= 0.0, "flight_plan.touchdown_persistence", touchdown_persistence,
        "must be >= 0");
  check(max_height_agl > 0.0, "flight_plan.max_height_agl", max_height_agl, "must be > 0");
  check(max_tilt > 0.0, "flight_plan.max_tilt", max_tilt, "must be > 0");
  check(energy_budget > 0.0, "flight_plan.energy_budget", energy_budget, "must be > 0");
  check(fault_persistence >= 0.0, "flight_plan.fault_persistence", fault_persistence,
        "must be >= 0");
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    const std::string p = "flight_plan.segments[" + std::to_string(i) + "] (" +
                          ToString(s.type) + ")";
    check(s.vertical_rate >= 0.0, p + ".vertical_rate", s.vertical_rate, "must be >= 0");
    check(s.yaw_rate >= 0.0, p + ".yaw_rate", s.yaw_rate, "must be >= 0");
    check(std::isfinite(s.heading), p + ".heading", s.heading, "must be finite");
    if (s.type == SegmentType::kTakeoff || s.type == SegmentType::kClimbTo ||
        s.type == SegmentType::kGoto) {
      check(s.height_agl > 0.0, p + ".height_agl", s.height_agl, "must be > 0");
    }
    if (s.type == SegmentType::kHover || s.type == SegmentType::kDescend) {
      check(s.duration >= 0.0, p + ".duration", s.duration, "must be >= 0");
    }
    if (s.type == SegmentType::kGoto) {
      check(s.ground_speed > 0.0, p + ".ground_speed", s.ground_speed, "must be > 0");
      check(std::isfinite(s.north) && std::isfinite(s.east), p + ".north/east", s.north + s.east,
            "must be finite");
    }
  }
  return msgs;
}

void FlightPlanModel::ValidateOrThrow() const {
  const std::vector<std::string> msgs = Validate();
  if (msgs.empty()) return;
  std::string all = "invalid flight plan:";
  for (const std::string& m : msgs) all += "\n  " + m;
  throw std::invalid_argument(all);
}

void ResetFlightPlan(const FlightPlanModel& model, FlightPlanData& data,
                     const EstimatedState& initial) {
  model.ValidateOrThrow();
  data = FlightPlanData{};
  data.fault_candidate_tick.fill(-1);
  Reference& r = data.reference;
  r.p_NE = initial.p_WB_W.head<2>();
  r.height_agl = initial.height_agl;
  r.yaw = YawOf(initial.q_WB);
  r.mode = FlightMode::kPreflight;
}

const Reference& StepFlightPlan(const FlightPlanModel& model, FlightPlanData& data,
                                std::int64_t tick, double dt, const EstimatedState& est) {
  if (data.segment_index < 0) EnterSegment(model, data, 0, tick, dt, est);
  if (CheckFaults(model, data, tick, dt, est)) StartLandNow(data, tick, est);
  if (data.land_now) {
    UpdateLandNow(model, data, tick, dt, est);
  } else if (!data.plan_complete &&
             UpdateSegment(model, data, tick, dt, est)) {
    // Segment complete: enter the next one and give its reference for this same tick.
    EnterSegment(model, data, data.segment_index + 1, tick, dt, est);
    if (!data.plan_complete) UpdateSegment(model, data, tick, dt, est);
  }
  FillModeOutputs(model, data, tick, dt, est);
  return data.reference;
}

}  // namespace rotorsweep::gnc
