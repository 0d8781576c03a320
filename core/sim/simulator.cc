#include "core/sim/simulator.h"

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/actuators/drivetrain.h"
#include "core/math/constants.h"
#include "core/math/rotation.h"
#include "core/sim/contact_step.h"
#include "core/sim/flight_observer.h"
#include "core/sim/linearize.h"
#include "core/sim/numerical_error.h"
#include "core/sim/run_data.h"
#include "core/sim/sim_signals.h"
#include "core/sim/stages.h"

namespace rotorsweep::sim {

const char* OutcomeName(SimOutcome outcome) {
  switch (outcome) {
    case SimOutcome::kLanded: return "landed";
    case SimOutcome::kFinalTime: return "final_time";
    case SimOutcome::kCrashed: return "crashed";
    case SimOutcome::kDiverged: return "diverged";
    case SimOutcome::kEnvelopeExceeded: return "envelope_exceeded";
  }
  return "unknown";
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// |q| - 1 after an advance beyond which the renormalisation is counted (warning
// quaternion_renormalised).
constexpr double kQuaternionDriftWarning = 1e-6;

// The model, refused before any workspace is built from it when a part the simulator needs is
// missing.
const SimulationModel& CompleteModel(const SimulationModel& m) {
  if (!m.multibody || !m.atmosphere || !m.terrain) {
    throw std::invalid_argument("Simulator: incomplete model (multibody, atmosphere, terrain)");
  }
  return m;
}

}  // namespace

struct Simulator::Impl {
  explicit Impl(const SimulationModel& m) : model(CompleteModel(m)), data(m) {}

  const SimulationModel& model;
  TrimResult trim;
  double trim_density = 0;  // kg/m^3 where the trim and the mixer were computed (the start)
  gnc::ControllerModel controller;
  gnc::MixerModel mixer;
  gnc::MixerData mixer_data;
  output::SignalTable signals;
  std::unique_ptr<output::Logger> logger;
  std::unique_ptr<Integrator> integrator;
  RunData data;
  std::vector<double> state;
  std::vector<double> projected;  // scratch for re-initialising an adaptive integrator
  double dt_tick = 0;
  double wall_time = 0;

  // Events and warnings of the logger (ids; the flight observer holds its own).
  int event_landed = -1, event_fault = -1, event_end = -1;
  std::vector<int> event_mode;
  int warn_trim = -1, warn_logger_full = -1, warn_quaternion = -1, warn_step_limited = -1;
  // Model-validity monitors: blade-element evaluations in flight, and the counts seen at the last
  // tick (the difference since then is credited to the flight when airborne).
  int warn_airfoil_alpha = -1, warn_airfoil_stall = -1;
  aero::AirfoilValidityCounts validity_flight, validity_seen;
  // rk4: the stability limit of the flying vehicle and the step bound used in flight.
  double free_step = kNaN;
  StepLimit step_limit;
  // Take-off, touchdown and the extremes of the run (core/sim/flight_observer.h).
  FlightObserver observer;
  // VRS monitor per rotor (UpdateVrsMonitor, at the tick).
  std::vector<int> event_vrs_enter, event_vrs_exit;
  std::vector<char> in_vrs;
  std::vector<double> time_in_vrs;
  std::vector<std::int64_t> vrs_entries;
  double settle_start = kNaN;
  Eigen::Vector3d landing_p = Eigen::Vector3d::Constant(kNaN);
  SimStatus status;

  void Derivatives(double t, const double* x, double* xdot) {
    EvaluateDerivatives(model, data, t, x, xdot);
  }
  // The discrete update at a tick, in this order (docs/dev/simulator.md).
  void Tick(std::int64_t tick, double t);
  void SampleTruth(const double* x);
  void StepSensors(std::int64_t tick, double t);
  void StepNavigation(std::int64_t tick);
  const gnc::Reference& StepGuidanceAndControl(std::int64_t tick, double t);
  void StepRotorCommands(const gnc::Reference& ref, const double* x);
  void StepTurbulence(std::int64_t tick);
  void UpdateGncSignals(const gnc::Reference& ref);
  void UpdateVrsMonitor(double t);
  void UpdateValidityMonitor(double t);
  // After the tick: the observer, then whether the run ends here (st says how).
  bool CheckEnd(double t, SimStatus& st);
  // One row of the time series: every signal refreshed by a derivative evaluation at this tick's
  // state and the commands it holds (the evaluation the next step's first stage repeats). The
  // airfoil-data monitor's sample is left to the integrator's evaluation, so logging takes
  // nothing from the flight.
  void RecordLogRow(double t, double* xdot);
  // After an advance: unit quaternion, servo states inside their stops; an adaptive integrator
  // restarts from the projected state.
  void ProjectState(double t);
};

void Simulator::Impl::Tick(std::int64_t tick, double t) {
  const double* x = integrator->state();
  UpdateVehicleSignals(model, data, x);
  SampleTruth(x);
  StepSensors(tick, t);
  StepNavigation(tick);
  const gnc::Reference& ref = StepGuidanceAndControl(tick, t);
  StepRotorCommands(ref, x);
  StepTurbulence(tick);
  UpdateGncSignals(ref);
  UpdateVrsMonitor(t);
  UpdateValidityMonitor(t);
}

// Truth for the navigation model.
void Simulator::Impl::SampleTruth(const double* x) {
  RunData& d = data;
  const Eigen::Vector4d quat(x[3], x[4], x[5], x[6]);
  d.truth.p_WB_W = Eigen::Vector3d(d.p_WB[0], d.p_WB[1], d.p_WB[2]);
  d.truth.v_WB_W = Eigen::Vector3d(d.v_WB_W[0], d.v_WB_W[1], d.v_WB_W[2]);
  d.truth.q_WB = Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]);
  d.truth.w_WB_B = Eigen::Vector3d(d.w_WB_B[0], d.w_WB_B[1], d.w_WB_B[2]);
  d.truth.height_agl = d.height_agl;
  d.truth.contact = false;  // no leg switch: touchdown is detected from the motion
  d.truth.energy_used = x[data.layout.energy];
}

// Every fitted sensor samples the truth on its own schedule (core/sensors/sensor_suite.h); the
// packets are logged and held for an estimator, and nothing here reaches the flight.
void Simulator::Impl::StepSensors(std::int64_t tick, double t) {
  if (!model.sensors.any()) return;
  const RunData& d = data;
  sensors::SensorTruth truth;
  truth.tick = tick;
  truth.t = t;
  truth.p_WB_W = d.truth.p_WB_W;
  truth.v_WB_W = d.truth.v_WB_W;
  truth.q_WB = d.truth.q_WB;
  truth.w_WB_B = d.truth.w_WB_B;
  truth.g_W = environment::CalcGravity_W(model.gravity);
  truth.airborne = observer.airborne;
  sensors::StepSensors(model.sensors, data.sensors, truth, *model.terrain);
}

// The knowledge-error model or the EKF, then the estimation error (core/sim/stages.h).
void Simulator::Impl::StepNavigation(std::int64_t tick) {
  sim::StepNavigation(model, data, tick, observer.touched_down);
}

// Flight plan, then the controller and mixer (or ground idle): the servo command delay lines and
// the rotor speed set points.
const gnc::Reference& Simulator::Impl::StepGuidanceAndControl(std::int64_t tick, double t) {
  RunData& d = data;
  if (tick == 0) gnc::ResetFlightPlan(model.flight_plan, d.plan, d.est);
  const gnc::FlightMode mode_before = d.plan.mode;
  const int faults_before = d.plan.num_faults;
  const gnc::Reference& ref = gnc::StepFlightPlan(model.flight_plan, d.plan, tick, dt_tick, d.est);
  if (d.plan.mode != mode_before && logger) {
    logger->AddEvent(t, event_mode[static_cast<int>(d.plan.mode)]);
  }
  if (d.plan.num_faults > faults_before && logger) logger->AddEvent(t, event_fault);

  // Controller and mixer, or ground idle.
  const std::size_t nr = model.rotors.size();
  if (ref.control_active) {
    const Eigen::Vector4d& u = gnc::CalcControl(controller, d.ctrl, d.est, ref, dt_tick);
    // Gain schedule with density: at fixed collective and inflow ratio the rotor loads scale with
    // rho, so u(c; rho) = (rho / rho_trim) u(c; rho_trim). The mixer, built at the trim's density,
    // allocates u rho_trim / rho, and its achieved virtual control is scaled back (exactly 1 in a
    // constant atmosphere).
    const double density_ratio =
        trim_density / environment::CalcAtmosphere(*model.atmosphere, -d.p_WB[2]).density;
    const Eigen::VectorXd& c = gnc::CalcMix(mixer, mixer_data, density_ratio * u);
    gnc::MarkAllocationSaturation(controller, d.ctrl, mixer_data.u_achieved / density_ratio);
    for (int k = 0; k < 4; ++k) d.u[k] = u[k];
    for (std::size_t k = 0; k < trim.channels.size(); ++k) {
      const ControlChannel& ch = trim.channels[k];
      switch (ch.kind) {
        case ChannelKind::kCollective: d.delays[3 * ch.rotor + 0].Push(c[k]); break;
        case ChannelKind::kCyclicCos: d.delays[3 * ch.rotor + 1].Push(c[k]); break;
        case ChannelKind::kCyclicSin: d.delays[3 * ch.rotor + 2].Push(c[k]); break;
        case ChannelKind::kSpeed: d.speed_ref[ch.rotor] = c[k]; break;
      }
    }
    for (std::size_t i = 0; i < nr; ++i) {
      if (model.rotors[i].swashplate) d.speed_ref[i] = model.rotors[i].nominal_speed;
    }
  } else {
    gnc::ResetController(controller, d.ctrl);
    for (int k = 0; k < 4; ++k) d.u[k] = 0;
    for (std::size_t i = 0; i < nr; ++i) {
      const RotorComponent& r = model.rotors[i];
      if (r.swashplate) {
        d.delays[3 * i + 0].Push(r.collective_min);
        d.delays[3 * i + 1].Push(0.0);
        d.delays[3 * i + 2].Push(0.0);
      }
      // Idle speed on the ground: trim speed (fixed pitch) or nominal, ramped by the plan.
      double trim_speed = r.nominal_speed;
      for (std::size_t k = 0; k < trim.channels.size(); ++k) {
        if (trim.channels[k].rotor == static_cast<int>(i) &&
            trim.channels[k].kind == ChannelKind::kSpeed) {
          trim_speed = r.swashplate ? r.nominal_speed : 0.5 * trim.c[k];
        }
      }
      d.speed_ref[i] = trim_speed * ref.rotor_speed_fraction;
    }
  }
  return ref;
}

// The delayed servo commands held until the next tick, and each rotor's governor: the motor
// voltage held until the next tick.
void Simulator::Impl::StepRotorCommands(const gnc::Reference& ref, const double* x) {
  RunData& d = data;
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      d.servo_command[3 * i + c] = d.delays[3 * i + c].Output();
      d.rotor[i].command[c] = d.servo_command[3 * i + c];
    }
    const double omega = x[data.layout.v + model.rotors[i].v_index];
    // The governor's upper limit follows the bus: d_max times the battery voltage of the last
    // derivative evaluation (the sagging terminal voltage the controller meets).
    const double v_limit = model.rotors[i].esc.max_duty * d.battery_voltage;
    d.voltage[i] = ref.rotor_speed_fraction > 0 || d.speed_ref[i] > 0
                       ? actuators::StepGovernor(model.rotors[i].governor, d.governor[i],
                                                 d.speed_ref[i], omega, v_limit)
                       : 0.0;
    if (d.speed_ref[i] <= 0) {
      d.governor[i] = actuators::GovernorData{};
      d.voltage[i] = 0.0;
    }
    // Motor-controller current limit: |V − K_e ω| ≤ R i_max.
    const RotorComponent& rot = model.rotors[i];
    if (std::isfinite(rot.max_current)) {
      const double emf = rot.motor.ke * omega, band = rot.motor.resistance * rot.max_current;
      d.voltage[i] = std::clamp(d.voltage[i], emf - band, emf + band);
    }
  }
}

// Turbulence on its own integer schedule.
void Simulator::Impl::StepTurbulence(std::int64_t tick) {
  RunData& d = data;
  if (model.wind.turbulence.enabled && tick % model.settings.turbulence_every_ticks == 0) {
    const double airspeed = Eigen::Vector3d(d.v_WB_W[0] - d.wind_W[0], d.v_WB_W[1] - d.wind_W[1],
                                            d.v_WB_W[2] - d.wind_W[2]).norm();
    environment::StepTurbulence(model.wind, d.wind, airspeed, std::max(d.height_agl, 0.0));
  }
}

// Signals of the navigation and guidance.
void Simulator::Impl::UpdateGncSignals(const gnc::Reference& ref) {
  RunData& d = data;
  d.mode = static_cast<double>(d.plan.mode);
  d.ref_p_NE[0] = ref.p_NE[0];
  d.ref_p_NE[1] = ref.p_NE[1];
  d.ref_height = ref.height_agl;
  d.ref_yaw = ref.yaw;
  d.nav_position_error[0] = d.nav.position_error_NE[0];
  d.nav_position_error[1] = d.nav.position_error_NE[1];
  d.nav_yaw_error = d.nav.yaw_error;
  d.est_p_NE[0] = d.est.p_WB_W[0];
  d.est_p_NE[1] = d.est.p_WB_W[1];
  d.est_height = d.est.height_agl;
}

// Airfoil-data monitors, once per tick: the element evaluations sampled since the last tick (the
// first derivative evaluation after each tick) are credited to the flight while airborne; a tick
// in which any element left the measured alpha range or passed stall counts a warning.
void Simulator::Impl::UpdateValidityMonitor(double t) {
  aero::AirfoilValidityCounts now;
  for (const aero::RotorAeroData& a : data.aero) now += a.validity;
  aero::AirfoilValidityCounts delta = now;
  delta -= validity_seen;
  validity_seen = now;
  data.monitor_validity = true;  // sample the next derivative evaluation
  if (!observer.airborne) return;
  validity_flight += delta;
  if (logger && delta.alpha_outside > 0) logger->CountWarning(t, warn_airfoil_alpha);
  if (logger && delta.stall > 0) logger->CountWarning(t, warn_airfoil_stall);
}

// The VRS monitor, once per tick: where each rotor is against Johnson's stability boundary, with
// v_h = sqrt(T/(2 rho A)) of its thrust (lambda_h = sqrt(C_T/2)) and mu, mu_z as the inflow model
// saw them (interference included), from the tick's own derivative evaluation on logged ticks and
// otherwise from the integrator's last one (for rk4 the last stage, which ends at the tick). In
// flight only, and only with positive thrust.
void Simulator::Impl::UpdateVrsMonitor(double t) {
  RunData& d = data;
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    const RotorComponent& rot = model.rotors[i];
    RotorSignals& sig = d.rotor[i];
    const aero::InflowInputs& in = d.inflow_in[i];
    const double lambda_h = in.C_T > 0 ? std::sqrt(in.C_T / 2) : 0.0;
    const double vt = d.omega_ref[i] * rot.aero->radius();
    const bool valid = lambda_h > 0 && std::isfinite(lambda_h);
    sig.v_h = valid ? lambda_h * vt : 0.0;
    sig.descent_ratio = valid ? in.mu_z / lambda_h : 0.0;
    sig.edgewise_ratio = valid ? in.mu / lambda_h : 0.0;
    const aero::JohnsonVrsParams& jp = rot.inflow.descent.johnson;
    const double h = in_vrs[i] ? rot.inflow.descent.vrs_hysteresis : 0.0;
    const double xr = sig.edgewise_ratio, zr = sig.descent_ratio;
    const aero::VrsBoundary b = aero::CalcVrsBoundary(jp, std::min(xr, jp.x_M * (1 - 1e-12)));
    const bool inside = observer.airborne && valid && xr < jp.x_M + h && zr <= b.z_N + h && zr >= b.z_X - h;
    if (inside && !in_vrs[i]) {
      ++vrs_entries[i];
      if (logger) logger->AddEvent(t, event_vrs_enter[i]);
    } else if (!inside && in_vrs[i]) {
      if (logger) logger->AddEvent(t, event_vrs_exit[i]);
    }
    in_vrs[i] = inside ? 1 : 0;
    if (inside) time_in_vrs[i] += dt_tick;
    sig.vrs = inside ? 1.0 : 0.0;
  }
}

bool Simulator::Impl::CheckEnd(double t, SimStatus& st) {
  RunData& d = data;
  const double* x = integrator->state();
  for (int i = 0; i < d.layout.size; ++i) {
    if (!std::isfinite(x[i])) {
      st = {SimOutcome::kDiverged, t, "integrator",
            fmt::format("non-finite state (index {}) at t = {:.3f} s", i, t)};
      return true;
    }
  }
  ObserveFlight(model, d, t, dt_tick, observer, logger.get());

  if (d.tilt > model.settings.max_tilt) {
    st = {SimOutcome::kCrashed, t, "attitude",
          fmt::format("tilt {:.1f} deg > {:.1f} deg at t = {:.3f} s", d.tilt * 180 / math::kPi,
                      model.settings.max_tilt * 180 / math::kPi, t)};
    return true;
  }
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    const double h = d.rotor[i].height_agl;
    if (h < 0.02 && t > 0) {
      st = {SimOutcome::kCrashed, t, "rotor",
            fmt::format("{} hub struck the ground at t = {:.3f} s", model.rotors[i].name, t)};
      return true;
    }
  }
  const double speed = std::hypot(d.speed, d.v_WB_W[2]);
  if (speed > model.settings.max_speed || d.height_agl > model.settings.max_height) {
    st = {SimOutcome::kEnvelopeExceeded, t, "envelope",
          fmt::format("speed {:.1f} m/s, height {:.1f} m outside the envelope at t = {:.3f} s",
                      speed, d.height_agl, t)};
    return true;
  }
  // Landed: the plan is complete (disarmed) and the vehicle rests on the ground.
  if (d.plan.plan_complete && !observer.airborne && observer.took_off) {
    if (std::isnan(settle_start)) settle_start = t;
    if (t - settle_start >= model.settings.settle_time) {
      landing_p = Eigen::Vector3d(d.p_WB[0], d.p_WB[1], d.p_WB[2]);
      st = {SimOutcome::kLanded, t, "flight_plan",
            fmt::format("landed and settled at t = {:.3f} s", t)};
      if (logger) logger->AddEvent(t, event_landed);
      return true;
    }
  }
  if (t >= model.settings.final_time - 1e-9) {
    st = {SimOutcome::kFinalTime, t, "simulator",
          fmt::format("reached the final time {:.1f} s ({})", t,
                      observer.took_off ? "still flying" : "never took off")};
    return true;
  }
  return false;
}

void Simulator::Impl::RecordLogRow(double t, double* xdot) {
  const bool sample = data.monitor_validity;
  data.monitor_validity = false;
  Derivatives(t, integrator->state(), xdot);
  data.monitor_validity = sample;
  logger->Record(t);
  if (logger->dropped_rows() == 1) logger->CountWarning(t, warn_logger_full);
}

void Simulator::Impl::ProjectState(double t) {
  double* x = const_cast<double*>(integrator->state());
  bool changed = false;
  const double qn = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]);
  if (std::abs(qn - 1.0) > 1e-9) {
    for (int k = 3; k < 7; ++k) x[k] /= qn;
    changed = true;
    // Renormalising a drift of 1e-9 is the routine projection of every tick; a drift beyond
    // kQuaternionDriftWarning means the integrator's error is large: counted.
    if (std::abs(qn - 1.0) > kQuaternionDriftWarning && logger) logger->CountWarning(t, warn_quaternion);
  }
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    const int sv = data.layout.servo[i];
    if (sv < 0) continue;
    for (int c = 0; c < 3; ++c) {
      actuators::ServoState st{x[sv + 2 * c], x[sv + 2 * c + 1]};
      const actuators::ServoState before = st;
      actuators::ClampServoState(data.servo_models[3 * i + c], st);
      if (st.position != before.position || st.velocity != before.velocity) {
        x[sv + 2 * c] = st.position;
        x[sv + 2 * c + 1] = st.velocity;
        changed = true;
      }
    }
  }
  if (changed && model.settings.integrator.kind != IntegratorKind::kRk4) {
    projected.assign(x, x + data.layout.size);  // capacity reserved: no allocation
    integrator->Reset(projected.data());
  }
}

Simulator::Simulator(const SimulationModel& model) : impl_(std::make_unique<Impl>(model)) {
  Impl& s = *impl_;
  s.dt_tick = 1.0 / model.settings.controller_rate;
  if (model.settings.navigation_every_ticks < 1 || model.settings.log_every_ticks < 1 ||
      model.settings.turbulence_every_ticks < 1) {
    throw std::invalid_argument("Simulator: navigation, logging and turbulence schedules must be "
                                "at least one tick");
  }

  // Hover trim and mixer at the start: the density where the vehicle stands (terrain height plus
  // the gear), not at the atmosphere's datum (terrain at -2600 m in the Glenn atmosphere: 0.0188
  // kg/m^3 there against 0.0150 at the datum).
  const double start_height =
      environment::CalcTerrain(*model.terrain, model.initial_NE[0], model.initial_NE[1]).height +
      model.gear_height;
  const environment::AtmosphereState atm = environment::CalcAtmosphere(*model.atmosphere, start_height);
  s.trim = CalcHoverTrim(model, atm.density, atm.speed_of_sound);
  s.trim_density = atm.density;
  if (!s.trim.converged && s.trim.residual > 0.02 * model.total_mass * model.gravity.g) {
    throw std::invalid_argument("cannot trim the vehicle in hover: " + s.trim.message);
  }
  gnc::MixerOptions mo;
  const int n = static_cast<int>(s.trim.channels.size());
  mo.B = s.trim.B;
  mo.u0 = s.trim.u;
  mo.c0 = s.trim.c;
  mo.weights.resize(n);
  mo.c_min.resize(n);
  mo.c_max.resize(n);
  for (int k = 0; k < n; ++k) {
    mo.weights[k] = s.trim.channels[k].weight;
    mo.c_min[k] = s.trim.channels[k].min;
    mo.c_max[k] = s.trim.channels[k].max;
    // Never past the thrust peak (trim.h): beyond it more collective loses thrust and cyclic
    // authority, so the allocation gives up thrust there, not attitude.
    if (s.trim.channels[k].kind == ChannelKind::kCollective && s.trim.c_peak.size() == n) {
      mo.c_max[k] = std::min(mo.c_max[k], std::max(s.trim.c_peak[k], s.trim.c[k]));
    }
  }
  s.mixer = gnc::BuildMixerModel(mo);
  s.mixer_data = gnc::MakeMixerData(s.mixer);
  gnc::ControllerOptions co = model.controller;
  co.hover_thrust = model.total_mass * model.gravity.g;
  // The thrust command never asks for more than the rotors give at the trim's thrust peak
  // (trim.h): beyond it the linear mixer drives the collectives into blade stall (in a descent
  // arrest the inflow is smaller and the blades stall at a lower collective) and the cyclic
  // authority goes with it.
  if (s.trim.max_thrust_to_weight > 1.0) {
    co.max_thrust_ratio = std::min(co.max_thrust_ratio, s.trim.max_thrust_to_weight);
  }
  s.controller = gnc::BuildControllerModel(co);
  gnc::ResetController(s.controller, s.data.ctrl);
  gnc::ResetNavError(model.navigation, s.data.nav);
  sensors::ResetSensors(model.sensors, s.data.sensors);
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    if (!model.rotors[i].swashplate) {
      for (int k = 0; k < n; ++k) {
        if (s.trim.channels[k].rotor == static_cast<int>(i)) s.data.speed_ref[i] = 0;
      }
    }
  }

  DeclareSignals(model, s.data, s.signals);
  const std::vector<int> selected = s.signals.Select(model.settings.log_signals);
  output::LoggerOptions lo;
  const double log_rate = model.settings.controller_rate / model.settings.log_every_ticks;
  lo.capacity_rows = static_cast<std::int64_t>(model.settings.final_time * log_rate) + 4;
  lo.event_capacity = 512;
  s.logger = std::make_unique<output::Logger>(s.signals, selected, lo, EventKinds(model),
                                              WarningKinds());
  for (int m = 0; m <= static_cast<int>(gnc::FlightMode::kDisarmed); ++m) {
    s.event_mode.push_back(m);
  }
  s.observer.event_takeoff = s.logger->EventKindId("takeoff");
  s.observer.event_touchdown = s.logger->EventKindId("touchdown");
  s.event_landed = s.logger->EventKindId("landed");
  s.event_fault = s.logger->EventKindId("fault");
  s.event_end = s.logger->EventKindId("end");
  for (const RotorComponent& r : model.rotors) {
    s.event_vrs_enter.push_back(s.logger->EventKindId("vrs_enter:" + r.name));
    s.event_vrs_exit.push_back(s.logger->EventKindId("vrs_exit:" + r.name));
  }
  s.in_vrs.assign(model.rotors.size(), 0);
  s.time_in_vrs.assign(model.rotors.size(), 0.0);
  s.vrs_entries.assign(model.rotors.size(), 0);
  s.warn_trim = s.logger->WarningId("trim_not_converged");
  s.warn_logger_full = s.logger->WarningId("log_capacity");
  s.warn_quaternion = s.logger->WarningId("quaternion_renormalised");
  s.warn_step_limited = s.logger->WarningId("rk4_step_limited");
  s.observer.warn_battery_limit = s.logger->WarningId("battery_power_limited");
  s.observer.warn_battery_low = s.logger->WarningId("battery_below_min_soc");
  s.warn_airfoil_alpha = s.logger->WarningId("airfoil_alpha_outside_data");
  s.warn_airfoil_stall = s.logger->WarningId("airfoil_past_stall");
  for (const RotorComponent& r : model.rotors) {
    // A servo lag that is not a whole number of controller ticks was rounded (build.cc): counted
    // once per rotor.
    const double ticks = r.servo_lag_requested * model.settings.controller_rate;
    if (r.swashplate && std::isfinite(ticks) && std::abs(ticks - r.servo.lag_ticks) > 1e-6) {
      s.logger->CountWarning(0.0, s.logger->WarningId("servo_lag_rounded"));
    }
  }
  if (!s.trim.converged) s.logger->CountWarning(0.0, s.warn_trim);
  // Thrust margin at trim (trim.h): below 1 + a_v/g the vehicle cannot fly the plan's own
  // vertical speed profile (peak acceleration a_v) even with level attitude; said here, with the
  // figure in the trim message, rather than discovered as a crash mid-flight.
  if (s.trim.max_thrust_to_weight <
      1.0 + model.flight_plan.vertical_acceleration / model.gravity.g) {
    s.logger->CountWarning(0.0, s.logger->WarningId("thrust_margin_low"));
  }

  IntegratorOptions io = model.settings.integrator;
  if (io.kind == IntegratorKind::kRk4) {
    // The fixed step must keep every fast mode of the flying vehicle inside RK4's stability
    // region (servos, inflow, motor currents, flap hinges): a longer step is shortened to the
    // limit and counted as a warning rather than left to blow up (linearize.h).
    double v_max = 0;
    for (const gnc::Segment& seg : model.flight_plan.segments) v_max = std::max(v_max, seg.ground_speed);
    s.step_limit = CalcRk4StepLimit(*this, 5.0, v_max);
    if (s.step_limit.step < io.max_step) {
      io.max_step = s.step_limit.step;
      s.logger->CountWarning(0.0, s.warn_step_limited);
    }
    s.free_step = io.max_step;
  }
  s.integrator = MakeIntegrator(io, s.data.layout.size, [this](double t, const double* x, double* xd) {
    impl_->Derivatives(t, x, xd);
  });
  s.state = InitialState();
  s.projected.reserve(static_cast<std::size_t>(s.data.layout.size));
}

Simulator::~Simulator() = default;

std::vector<double> Simulator::InitialState() const {
  const Impl& s = *impl_;
  const SimulationModel& m = s.model;
  const StateLayout& layout = s.data.layout;
  std::vector<double> x(layout.size, 0.0);
  // At rest on the terrain, body z along the inward terrain normal, heading as given.
  const environment::TerrainPoint tp =
      environment::CalcTerrain(*m.terrain, m.initial_NE[0], m.initial_NE[1]);
  const Eigen::Vector3d z_B = -tp.normal_W;
  const Eigen::Vector3d heading(std::cos(m.initial_heading), std::sin(m.initial_heading), 0);
  Eigen::Vector3d x_B = heading - heading.dot(z_B) * z_B;
  x_B.normalize();
  const Eigen::Vector3d y_B = z_B.cross(x_B);
  Eigen::Matrix3d R_WB;
  R_WB.col(0) = x_B;
  R_WB.col(1) = y_B;
  R_WB.col(2) = z_B;
  const Eigen::Vector3d ground(m.initial_NE[0], m.initial_NE[1], -tp.height);
  const Eigen::Vector3d p_WB = ground + tp.normal_W * m.gear_height;
  const Eigen::Vector4d q_WB = math::QuatFromRotation(R_WB);
  for (int k = 0; k < 3; ++k) x[layout.q + k] = p_WB[k];
  for (int k = 0; k < 4; ++k) x[layout.q + 3 + k] = q_WB[k];
  // Rotor azimuths staggered so blades of stacked rotors do not start aligned.
  for (std::size_t i = 0; i < m.rotors.size(); ++i) {
    x[layout.q + m.rotors[i].q_index] = 0.5 * math::kPi * static_cast<double>(i % 2);
    for (int qi : m.rotors[i].flap_q_index) x[layout.q + qi] = m.rotors[i].flap.precone;
    if (m.rotors[i].swashplate) x[layout.servo[i]] = m.rotors[i].collective_min;
  }
  return x;
}

void Simulator::SetHeldInputs(const std::vector<double>& servo_commands,
                              const std::vector<double>& voltages) {
  RunData& d = impl_->data;
  if (servo_commands.size() != d.servo_command.size() || voltages.size() != d.voltage.size()) {
    throw std::invalid_argument(fmt::format(
        "SetHeldInputs: expected {} servo commands and {} voltages, got {} and {}",
        d.servo_command.size(), d.voltage.size(), servo_commands.size(), voltages.size()));
  }
  d.servo_command = servo_commands;
  d.voltage = voltages;
  for (std::size_t i = 0; i < impl_->model.rotors.size(); ++i) {
    if (!impl_->model.rotors[i].swashplate) d.fixed_collective[i] = impl_->model.rotors[i].collective_initial;
  }
}

const std::vector<double>& Simulator::held_servo_commands() const { return impl_->data.servo_command; }
const std::vector<double>& Simulator::held_voltages() const { return impl_->data.voltage; }

void Simulator::CalcDerivatives(double t, const double* x, double* xdot) {
  impl_->Derivatives(t, x, xdot);
}

SimStatus Simulator::Run() {
  Impl& s = *impl_;
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> xdot(s.data.layout.size);
  for (aero::RotorAeroData& a : s.data.aero) a.validity.Reset();  // trim and step-limit evaluations
  s.validity_flight.Reset();
  s.validity_seen.Reset();
  s.integrator->Initialize(0.0, s.state.data());
  const std::int64_t last_tick =
      static_cast<std::int64_t>(std::ceil(s.model.settings.final_time / s.dt_tick - 1e-9));
  SimStatus status;
  const bool rk4 = s.model.settings.integrator.kind == IntegratorKind::kRk4;
  Rk4StepPolicy step_policy;
  step_policy.free_step = rk4 ? s.free_step : s.model.settings.integrator.max_step;
  step_policy.contact_step = s.model.settings.contact_max_step;
  step_policy.reference_load = s.model.settings.contact_reference_load;
  double current_step = step_policy.free_step;
  // Numerical failures end the run as diverged (core/sim/numerical_error.h); any other exception
  // is a bug and leaves Run() to its caller.
  try {
    for (std::int64_t tick = 0;; ++tick) {
      const double t = static_cast<double>(tick) * s.dt_tick;
      // What the tick reads of the loads (battery voltage, inflow, contact forces) comes from the
      // integrator's last evaluation; the first tick has none yet, so it evaluates here. Otherwise
      // only the kinematics the end checks need are refreshed.
      if (tick == 0) {
        s.Derivatives(t, s.integrator->state(), xdot.data());
      } else {
        RefreshPositionKinematics(s.model, s.data, s.integrator->state());
      }
      s.Tick(tick, t);
      const bool log_tick = tick % s.model.settings.log_every_ticks == 0;
      if (s.CheckEnd(t, status) || tick >= last_tick) {
        if (tick >= last_tick && status.message.empty()) {
          status = {SimOutcome::kFinalTime, t, "simulator",
                    fmt::format("reached the final time {:.1f} s", t)};
        }
        s.RecordLogRow(t, xdot.data());
        s.logger->AddEvent(t, s.event_end);
        break;
      }
      if (rk4) {
        // The step bound of this tick (contact_step.h: near the ground the contact's modes).
        Rk4StepInputs in;
        in.ground_speed = s.data.speed;
        in.vertical_velocity = s.data.v_WB_W[2];
        in.dt_tick = s.dt_tick;
        in.feet_in_contact = s.data.feet_in_contact;
        in.min_foot_height = s.observer.prev_min_foot_height;
        in.foot_force = s.data.foot_force;
        const double h = ChooseRk4Step(step_policy, in);
        if (h != current_step) {
          s.integrator->SetMaxStep(h);
          current_step = h;
        }
      }
      // Logged last, once nothing of this tick reads the loads any more: the flight never sees
      // the logging's evaluation, so any rate or signal set flies the same (bit for bit).
      if (log_tick) s.RecordLogRow(t, xdot.data());
      const AdvanceResult r = s.integrator->AdvanceTo(static_cast<double>(tick + 1) * s.dt_tick);
      if (!r.ok) {
        status = {SimOutcome::kDiverged, s.integrator->time(), "integrator", r.message};
        break;
      }
      s.ProjectState(s.integrator->time());
    }
  } catch (const NumericalError& e) {
    status = {SimOutcome::kDiverged, e.time(), e.component(), e.what()};
  }
  s.status = status;
  s.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return status;
}

const SimulationModel& Simulator::model() const { return impl_->model; }
const StateLayout& Simulator::layout() const { return impl_->data.layout; }
const TrimResult& Simulator::trim() const { return impl_->trim; }
const output::SignalTable& Simulator::signals() const { return impl_->signals; }
const output::Logger& Simulator::logger() const { return *impl_->logger; }
IntegratorStats Simulator::integrator_stats() const { return impl_->integrator->stats(); }
double Simulator::wall_time() const { return impl_->wall_time; }

std::vector<output::SummaryMetric> Simulator::Summary() const {
  const Impl& s = *impl_;
  const RunData& d = s.data;
  std::vector<output::SummaryMetric> m;
  auto add = [&m](std::string name, double value, std::string unit, std::string description) {
    m.push_back({std::move(name), value, std::move(unit), std::move(description)});
  };
  m.push_back({"outcome", std::string(OutcomeName(s.status.outcome)), "",
               "How the run ended: landed, final_time, crashed, diverged, envelope_exceeded"});
  m.push_back({"reason", s.status.message, "", "Why the run ended"});
  const bool landed = s.status.outcome == SimOutcome::kLanded;
  const Eigen::Vector3d p = landed ? s.landing_p : Eigen::Vector3d(d.p_WB[0], d.p_WB[1], d.p_WB[2]);
  add("landing_north", landed ? p.x() : kNaN, "m", "Landing point North (NaN unless landed)");
  add("landing_east", landed ? p.y() : kNaN, "m", "Landing point East (NaN unless landed)");
  add("landing_down", landed ? p.z() : kNaN, "m", "Landing point Down (NaN unless landed)");
  add("landing_distance",
      landed ? std::hypot(p.x() - s.model.target_NE[0], p.y() - s.model.target_NE[1]) : kNaN, "m",
      "Horizontal distance of the landing point from the target");
  add("target_north", s.model.target_NE[0], "m", "Landing target North");
  add("target_east", s.model.target_NE[1], "m", "Landing target East");
  add("final_north", d.p_WB[0], "m", "Position North at the end of the run");
  add("final_east", d.p_WB[1], "m", "Position East at the end of the run");
  add("touchdown_time", s.observer.touchdown_time, "s", "First ground contact after take-off");
  add("touchdown_vertical_speed", s.observer.touchdown_vz, "m/s", "Descent speed at the last tick before ground contact (positive down)");
  add("touchdown_horizontal_speed", s.observer.touchdown_vh, "m/s", "Ground speed at the last tick before ground contact");
  add("touchdown_tilt", s.observer.touchdown_tilt, "rad", "Tilt at the last tick before ground contact");
  {
    // The landing site: the ground under a disk through the feet (environment::CalcTerrainSite).
    double radius = 0;
    for (const FootComponent& f : s.model.feet) radius = std::max(radius, std::hypot(f.p_BF.x(), f.p_BF.y()));
    const environment::TerrainSite site = landed && s.model.terrain
                                              ? environment::CalcTerrainSite(*s.model.terrain, p.x(), p.y(), radius)
                                              : environment::TerrainSite{kNaN, kNaN};
    add("landing_slope", site.slope, "rad",
        "Slope of the ground's best-fit plane under the footprint (a disk through the feet) at the landing point");
    add("landing_roughness", site.roughness, "m",
        "Peak-to-valley departure of the ground from that plane under the footprint: rocks and holes under the feet");
  }
  add("takeoff_time", s.observer.takeoff_time, "s", "Time the feet left the ground");
  add("flight_time",
      std::isnan(s.observer.touchdown_time) || std::isnan(s.observer.takeoff_time) ? kNaN
                                                                 : s.observer.touchdown_time - s.observer.takeoff_time,
      "s", "Take-off to touchdown");
  add("max_tilt", s.observer.max_tilt_airborne, "rad", "Largest tilt in flight");
  add("max_height_agl", s.observer.max_height_agl, "m", "Largest height above ground");
  add("max_speed", s.observer.max_speed, "m/s", "Largest speed");
  add("energy", d.energy, "J", "Energy drawn from the battery cells (terminal energy plus internal loss)");
  add("energy_fraction", s.model.battery_energy > 0 ? d.energy / s.model.battery_energy : kNaN, "1",
      "Fraction of the usable battery energy drawn");
  add("peak_power", s.observer.peak_power, "W", "Largest electrical power at the battery terminals");
  add("hover_power", s.observer.hover_time > 0 ? s.observer.hover_energy / s.observer.hover_time : kNaN, "W",
      "Mean power drawn from the battery cells while hovering (the plan's hover segments, airborne): "
      "energy drawn in them over their time, internal loss included");
  add("final_soc", d.battery_soc, "1", "Battery state of charge at the end");
  add("min_battery_voltage", std::isfinite(s.observer.min_battery_voltage) ? s.observer.min_battery_voltage : kNaN,
      "V", "Lowest battery terminal voltage (sampled at the controller ticks)");
  {
    const aero::AirfoilValidityCounts& v = s.validity_flight;
    const double n = static_cast<double>(v.evaluations);
    auto fraction = [&](std::int64_t k) { return n > 0 ? static_cast<double>(k) / n : 0.0; };
    add("airfoil_alpha_outside_fraction", fraction(v.alpha_outside), "1",
        "Fraction of the blade-element evaluations in flight with an angle of attack outside the airfoil "
        "table's measured range");
    add("airfoil_stall_fraction", fraction(v.stall), "1",
        "Fraction of the blade-element evaluations in flight past the table's stall angles (post-stall extension)");
    add("airfoil_mach_outside_fraction", fraction(v.mach_outside), "1",
        "Fraction of the blade-element evaluations in flight outside the table's measured Mach range");
    add("airfoil_reynolds_outside_fraction", fraction(v.reynolds_outside), "1",
        "Fraction of the blade-element evaluations in flight outside the table's Reynolds range");
  }
  for (std::size_t i = 0; i < s.model.rotors.size(); ++i) {
    const std::string& name = s.model.rotors[i].name;
    add("time_in_vrs_" + name, s.time_in_vrs[i], "s",
        "Flight time of rotor " + name + " inside Johnson's vortex-ring-state boundary (NASA/TP-2005-213477)");
    m.push_back({"vrs_entries_" + name, s.vrs_entries[i], "1",
                 "Times rotor " + name + " entered the vortex-ring-state boundary"});
  }
  add("nav_error_final",
      std::hypot(d.nav.position_error_NE[0], d.nav.position_error_NE[1]), "m",
      "Horizontal navigation knowledge error at the end");
  {
    // Estimation error of what the GNC flew on (core/gnc/estimation_error.h), either model.
    const gnc::EstimationErrorData& e = d.est_error;
    add("nav_position_error_touchdown", e.touchdown.position, "m", "Estimation error |p_est - p| at touchdown (NaN without one)");
    add("nav_velocity_error_touchdown", e.touchdown.velocity, "m/s", "Estimation error |v_est - v| at touchdown (NaN without one)");
    add("nav_attitude_error_touchdown", e.touchdown.attitude, "rad", "Attitude estimation error (rotation angle) at touchdown (NaN without one)");
    add("nav_position_error_max", e.max.position, "m", "Largest estimation error |p_est - p| up to touchdown");
    add("nav_velocity_error_max", e.max.velocity, "m/s", "Largest estimation error |v_est - v| up to touchdown");
    add("nav_attitude_error_max", e.max.attitude, "rad", "Largest attitude estimation error up to touchdown");
  }
  if (s.model.navigation_model == NavigationModelKind::kEkf) AddEkfSummary(d.ekf, m);
  m.push_back({"fault", d.plan.num_faults > 0 ? std::string(gnc::ToString(d.plan.faults[0].reason))
                                              : std::string("none"),
               "", "First fault that made the controller land now"});
  add("fault_time", d.plan.num_faults > 0 ? d.plan.faults[0].time : kNaN, "s",
      "Time of the first fault");
  add("sim_time", s.status.time, "s", "Simulated time at the end");
  add("trim_residual", s.trim.residual, "N", "Hover-trim residual");
  add("trim_max_thrust_to_weight", s.trim.max_thrust_to_weight, "1",
      "Thrust / weight at most, collectives swept from the trim to their stops (hover, out of "
      "ground effect)");
  m.push_back({"integrator", std::string(IntegratorName(s.model.settings.integrator.kind)), "",
               "Integrator used"});
  const IntegratorStats st = s.integrator->stats();
  m.push_back({"integrator_steps", static_cast<std::int64_t>(st.steps), "1", "Integrator steps"});
  const double rk4_step = std::isnan(s.free_step)
                              ? kNaN
                              : s.dt_tick / std::ceil(s.dt_tick / s.free_step - 1e-9);
  add("rk4_step", rk4_step, "s", "rk4 step in flight: the tick cut into equal steps no longer than the scenario's step or the stability limit (NaN for adaptive integrators)");
  add("rk4_stability_step", std::isnan(s.free_step) ? kNaN : s.step_limit.step, "s", "Largest stable rk4 step of the flying vehicle (linearised at 5 m, hover and the plan's fastest speed; NaN for adaptive integrators)");
  m.push_back({"rk4_stability_mode", s.step_limit.state, "", "State that dominates the mode setting rk4_stability_step"});
  m.push_back({"rhs_evaluations", static_cast<std::int64_t>(st.rhs_evaluations), "1",
               "Derivative evaluations by the integrator"});
  return m;
}

}  // namespace rotorsweep::sim
