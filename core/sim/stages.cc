#include "core/sim/stages.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>

#include "core/aero/fuselage_drag.h"
#include "core/gnc/ekf.h"
#include "core/gnc/estimation_error.h"
#include "core/gnc/nav_error.h"
#include "core/math/rotation.h"
#include "core/sim/flap_hinge.h"

namespace rotorsweep::sim {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void EvaluateDerivatives(const SimulationModel& model, RunData& d, double t, const double* x,
                         double* xdot) {
  d.t = t;
  d.x = x;
  d.xdot = xdot;
  if (!LoadState(model, d)) return;
  CalcEnvironment(model, d);
  CalcKinematics(model, d);
  CalcActuators(model, d);
  if (!CalcAerodynamics(model, d)) return;
  CalcDriveTrain(model, d);
  CalcContact(model, d);
  CalcDynamics(model, d);
}

// 0. A non-finite state (an RK4 stage after a blow-up) never reaches the components: their table
// lookups index by the state (an int cast of NaN is undefined behaviour). The NaN derivative
// makes the step non-finite, and the end check reports the run as diverged.
bool LoadState(const SimulationModel& /*model*/, RunData& d) {
  const StateLayout& L = d.layout;
  const double* x = d.x;
  for (int i = 0; i < L.size; ++i) {
    if (!std::isfinite(x[i])) {
      std::fill(d.xdot, d.xdot + L.size, kNaN);
      return false;
    }
  }
  for (int i = 0; i < L.nq; ++i) d.q[i] = x[L.q + i];
  for (int i = 0; i < L.nv; ++i) d.v[i] = x[L.v + i];
  std::fill(d.xdot, d.xdot + L.size, 0.0);
  return true;
}

// 1. Environment at the fuselage.
void CalcEnvironment(const SimulationModel& model, RunData& d) {
  const Eigen::Vector3d p_WB(d.q[0], d.q[1], d.q[2]);
  d.atm = environment::CalcAtmosphere(*model.atmosphere, -p_WB.z());
  d.density = d.atm.density;
}

// 2. Kinematics; the external forces and joint torques start from zero.
void CalcKinematics(const SimulationModel& model, RunData& d) {
  multibody::CalcKinematics(*model.multibody, d.q, d.v, d.mb);
  multibody::ClearExternalForces(d.mb);
  d.tau.setZero();
}

// 3. Servo rates of every swashplate rotor towards its held delayed commands.
void CalcActuators(const SimulationModel& model, RunData& d) {
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    if (!model.rotors[i].swashplate) continue;
    const int s = d.layout.servo[i];
    for (int c = 0; c < 3; ++c) {
      const actuators::ServoRates rates = actuators::CalcServoRates(
          d.servo_models[3 * i + c], d.x[s + 2 * c], d.x[s + 2 * c + 1], d.servo_command[3 * i + c]);
      d.xdot[s + 2 * c] = rates.position_rate;
      d.xdot[s + 2 * c + 1] = rates.velocity_rate;
    }
  }
}

namespace {

// 4a. Fuselage drag at the body's centre of mass, and the wind signal.
void CalcFuselageAerodynamics(const SimulationModel& model, RunData& d) {
  const auto& mb = *model.multibody;
  const Eigen::Vector3d p_WB(d.q[0], d.q[1], d.q[2]);
  const double hag_B = HeightAboveTerrain(model, p_WB);
  const Eigen::Vector3d v_WA_W = environment::CalcWind_W(model.wind, d.wind, d.t, p_WB, hag_B);
  for (int k = 0; k < 3; ++k) d.wind_W[k] = v_WA_W[k];
  const Eigen::Vector3d p_cm = mb.body(0).p_BBcm;
  const Eigen::Vector3d v_cm = multibody::CalcPointVelocity_W(mb, d.mb, 0, p_cm);
  const Eigen::Vector3d drag = aero::CalcFuselageDrag(model.fuselage_drag, v_cm - v_WA_W, d.atm.density);
  multibody::AddForceAtBodyPoint(d.mb, 0, drag, p_cm, d.mb.F_ext_B);
}

// 4b. The wind axes of every rotor first (interference needs the sources' skew).
void CalcRotorWindAxes(const SimulationModel& model, RunData& d) {
  const auto& mb = *model.multibody;
  const Eigen::Matrix3d& R_WB = d.mb.X_WB[0].R;
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    const RotorComponent& rot = model.rotors[i];
    const double omega = d.v[rot.v_index];
    const Eigen::Vector3d& p_WH = d.mb.X_WB[rot.body].p;
    const Eigen::Vector3d v_WH = multibody::CalcPointVelocity_W(mb, d.mb, 0, rot.p_BH);
    d.hub_height[i] = HeightAboveTerrain(model, p_WH);
    const Eigen::Vector3d wind_H = environment::CalcWind_W(model.wind, d.wind, d.t, p_WH, d.hub_height[i]);
    d.R_WS[i] = R_WB * rot.R_BS;
    d.v_AS_S[i] = d.R_WS[i].transpose() * (v_WH - wind_H);
    d.axes[i] = aero::CalcRotorWindAxes(d.v_AS_S[i], omega, rot.aero->radius(), rot.spin_sign,
                                        rot.inflow.omega_floor);
    d.omega_ref[i] = std::max(omega, rot.inflow.omega_floor);
    const int lin = d.layout.inflow_inner[i];
    const double a_in = rot.wake_area_fraction;
    d.own_lambda[i] = lin < 0 ? d.x[d.layout.inflow[i]] : a_in * d.x[lin] + (1 - a_in) * d.x[d.layout.inflow[i]];
    const double lambda_total = d.axes[i].mu_z + d.own_lambda[i];
    d.chi[i] = std::atan2(d.axes[i].mu, std::max(lambda_total, 1e-6));
  }
}

// 4c. One rotor: blade elements, inflow rates, loads on its bodies. False (xdot all NaN) when
// its inputs are not finite.
bool CalcRotorAerodynamics(const SimulationModel& model, RunData& d, std::size_t i) {
  const StateLayout& L = d.layout;
  const double* x = d.x;
  double* xdot = d.xdot;
  const RotorComponent& rot = model.rotors[i];
  RotorSignals& sig = d.rotor[i];
  const double R = rot.aero->radius();
  const double omega = d.v[rot.v_index];
  const double psi = d.q[rot.q_index];
  const Eigen::Matrix3d& R_WS = d.R_WS[i];
  const Eigen::Vector3d w_WB_B = d.mb.V_WB_B[0].head<3>();

  aero::RotorAeroInputs in;
  in.v_AS_S = d.v_AS_S[i];
  in.w_WS_S = rot.R_BS.transpose() * w_WB_B;
  in.omega = omega;
  in.psi = psi;
  if (rot.swashplate) {
    const int s = L.servo[i];
    in.theta0 = x[s + 0];
    in.theta1c = x[s + 2];
    in.theta1s = x[s + 4];
    for (int c = 0; c < 3; ++c) sig.pitch[c] = x[s + 2 * c];
  } else {
    in.theta0 = d.fixed_collective[i];
    sig.pitch[0] = in.theta0;
  }
  const int li = L.inflow[i];
  // The harmonic inflow states are carried in the shaft azimuth (the non-rotating hub frame),
  // where the induced-velocity field lives; the Peters-HaQuang equations are written in wind
  // axes, whose azimuth psi_d is undefined at mu = 0 and turns with the in-plane wind. States in
  // wind axes would jump with psi_d (a hovering or landed rotor rocking at micrometres per
  // second flips it from one evaluation to the next) and the adaptive integrators would chase
  // that discontinuity with 1e-7 s steps.
  const double lambda0 = x[li], lambda_s = x[li + 1], lambda_c = x[li + 2];
  in.lambda0 = lambda0;
  in.lambda_s = lambda_s;
  in.lambda_c = lambda_c;

  // Ground effect from this rotor's own height above the terrain.
  const double hub_height = d.hub_height[i];
  in.ground_effect_factor = aero::CalcGroundEffectFactor(rot.ground_effect, hub_height, R,
                                                         d.axes[i].mu, lambda0 + d.axes[i].mu_z);
  // Interference from other rotors: the wakes of rotors upstream (inside the wake radius, with
  // this rotor's own inner-region inflow there) and the upstream influence of rotors below.
  const int lin = L.inflow_inner[i];
  if (lin >= 0) in.lambda0_inner = x[lin];
  in.interference_radius = rot.wake_radius;
  for (const auto& src : rot.interference) {
    const RotorComponent& s = model.rotors[src.source];
    const double v_src = std::max(0.0, d.own_lambda[src.source]) * d.omega_ref[src.source] * s.aero->radius();
    const aero::InterferenceResult ir =
        aero::CalcInterference(src.model, v_src, s.aero->radius(), d.chi[src.source]);
    in.interference_velocity += ir.velocity;
    in.uniform_interference_velocity += ir.uniform_velocity;
  }
  in.density = d.atm.density;
  in.speed_of_sound = d.atm.speed_of_sound;
  in.viscosity = d.atm.viscosity;
  in.monitor_validity = d.monitor_validity;
  // Flap hinges: each blade's flap angle and rate are its hinge coordinates.
  if (rot.flap_hinged()) {
    const std::size_t nb = rot.blade_bodies.size();
    double* beta = d.flap_angle.data() + d.flap_offset[i];
    double* beta_dot = d.flap_rate.data() + d.flap_offset[i];
    for (std::size_t k = 0; k < nb; ++k) {
      beta[k] = d.q[rot.flap_q_index[k]];
      beta_dot[k] = d.v[rot.flap_v_index[k]];
    }
    in.flap_angle = std::span<const double>(beta, nb);
    in.flap_rate = std::span<const double>(beta_dot, nb);
  }

  // Non-finite inputs from a finite state (an infinite wind or gust) never reach the blade
  // elements either (same reason as the state guard, LoadState).
  const double input_sum = in.omega + in.psi + in.theta0 + in.theta1c + in.theta1s + in.lambda0 +
                           in.lambda_s + in.lambda_c + in.ground_effect_factor +
                           in.interference_velocity + in.interference_radius + in.density +
                           in.speed_of_sound + in.uniform_interference_velocity +
                           (lin >= 0 ? in.lambda0_inner : 0.0);
  if (!std::isfinite(input_sum) || !in.v_AS_S.allFinite() || !in.w_WS_S.allFinite()) {
    std::fill(xdot, xdot + L.size, kNaN);
    return false;
  }
  aero::RotorAeroData& ad = d.aero[i];
  if (model.settings.rotor_mode == RotorMode::kBladeResolved) {
    aero::CalcBladeResolved(*rot.aero, ad, in);
  } else {
    aero::CalcAzimuthAveraged(*rot.aero, ad, in);
  }

  // Inflow dynamics: Peters-HaQuang in wind axes, rates turned back to the shaft azimuth.
  aero::InflowInputs fin;
  fin.mu = d.axes[i].mu;
  // The upstream influence is uniform over the disk: axial inflow of the whole disk. A wake
  // covers only the inner region: the two-region inflow (inflow.h) carries it there alone.
  fin.mu_z = d.axes[i].mu_z + in.uniform_interference_velocity / (d.omega_ref[i] * R);
  fin.C_T = ad.loads.C_T;
  aero::WindHarmonicsFromShaft(d.axes[i], ad.loads.C_L_S, ad.loads.C_M_S, fin.C_L, fin.C_M);
  fin.omega = omega;
  fin.radius = R;
  double lambda_s_w = 0, lambda_c_w = 0;
  aero::WindHarmonicsFromShaft(d.axes[i], lambda_s, lambda_c, lambda_s_w, lambda_c_w);
  Eigen::Vector3d lambda_rate_w;
  if (lin >= 0) {
    aero::TwoRegionInflowInputs two;
    two.disk = fin;
    two.C_T_inner = ad.loads.C_T_inner;
    two.inner_area = rot.wake_area_fraction;
    two.wake_inflow = in.interference_velocity / (d.omega_ref[i] * R);
    const Eigen::Vector4d rates = aero::CalcTwoRegionInflowRates(
        rot.inflow, Eigen::Vector4d(lambda0, lambda_s_w, lambda_c_w, x[lin]), two);
    lambda_rate_w = rates.head<3>();
    xdot[lin] = rates[3];
    sig.lambda_inner = x[lin];
    // the VRS monitor sees the disk's mean axial flow, the wake over the inner region included
    d.inflow_in[i] = fin;
    d.inflow_in[i].mu_z += two.inner_area * two.wake_inflow;
  } else {
    lambda_rate_w = aero::CalcInflowRates(rot.inflow, Eigen::Vector3d(lambda0, lambda_s_w, lambda_c_w), fin);
    d.inflow_in[i] = fin;
  }
  xdot[li] = lambda_rate_w[0];
  aero::ShaftHarmonicsFromWind(d.axes[i], lambda_rate_w[1], lambda_rate_w[2], xdot[li + 1],
                               xdot[li + 2]);

  // Loads on the hub body (its frame H turns with the azimuth about the shaft), or with flap
  // hinges each blade's load on its blade body (moved from the hub centre to its hinge).
  if (rot.flap_hinged()) {
    AddBladeLoads(d.mb, rot.body, rot.blade_bodies, R_WS, ad, d.mb.F_ext_B);
  } else {
    const Eigen::Matrix3d& R_WH = d.mb.X_WB[rot.body].R;
    const Eigen::Matrix3d R_HS = R_WH.transpose() * R_WS;
    d.mb.F_ext_B[rot.body].head<3>() += R_HS * ad.loads.moment_S;
    d.mb.F_ext_B[rot.body].tail<3>() += R_HS * ad.loads.force_S;
  }

  sig.speed = omega;
  sig.azimuth = psi;
  sig.thrust = ad.loads.thrust;
  sig.torque = ad.loads.torque;
  sig.power_shaft = ad.loads.power_shaft;
  sig.lambda[0] = lambda0;
  sig.lambda[1] = lambda_s;
  sig.lambda[2] = lambda_c;
  sig.C_T = ad.loads.C_T;
  sig.ground_effect = in.ground_effect_factor;
  sig.interference_velocity = in.interference_velocity;
  sig.height_agl = hub_height;
  sig.speed_ref = d.speed_ref[i];
  return true;
}

}  // namespace

// 4. Aerodynamics: the fuselage, then the rotors.
bool CalcAerodynamics(const SimulationModel& model, RunData& d) {
  CalcFuselageAerodynamics(model, d);
  CalcRotorWindAxes(model, d);
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    if (!CalcRotorAerodynamics(model, d, i)) return false;
  }
  d.monitor_validity = false;  // sampled: the next tick asks again
  return true;
}

// 5. Drive train: the battery bus under every motor controller's load, then each motor's
// current and torque on its spin joint (core/actuators/drivetrain.h).
void CalcDriveTrain(const SimulationModel& model, RunData& d) {
  const StateLayout& L = d.layout;
  const std::size_t nr = model.rotors.size();
  for (std::size_t i = 0; i < nr; ++i) {
    const int mi = L.motor_current[i];
    actuators::DriveUnitInput& du = d.drive_in[i];
    du.voltage_command = d.voltage[i];
    du.omega = d.v[model.rotors[i].v_index];
    du.current_state = mi >= 0 ? d.x[mi] : 0.0;
  }
  const double soc = actuators::CalcStateOfCharge(model.battery, d.x[L.battery_charge]);
  const actuators::DriveTrainResult bus =
      actuators::SolveDriveTrain(model.battery, soc, d.drive_in, d.drive_out);
  for (std::size_t i = 0; i < nr; ++i) {
    const RotorComponent& rot = model.rotors[i];
    const actuators::DriveUnitOutput& du = d.drive_out[i];
    const actuators::MotorOutput& mo = du.motor;
    const double omega = d.drive_in[i].omega;
    const int mi = L.motor_current[i];
    if (mi >= 0) d.xdot[mi] = mo.current_rate;
    const double friction = rot.friction_torque * std::tanh(omega / actuators::kLossSignSpeed);
    d.tau[rot.v_index] += mo.torque - friction;
    RotorSignals& sig = d.rotor[i];
    sig.power_electrical = du.esc.power_in;
    sig.power_motor = mo.power;
    sig.loss_copper = mo.power_copper;
    sig.loss_core = mo.power_core;
    sig.loss_esc = du.esc.power_loss;
    sig.duty = bus.battery.voltage > 0 ? mo.voltage / bus.battery.voltage : 0.0;
    sig.voltage = mo.voltage;
    sig.current = mo.current;
    sig.motor_torque = mo.torque;
  }
  d.power = bus.battery.power;
  d.battery_voltage = bus.battery.voltage;
  d.battery_ocv = bus.battery.open_circuit_voltage;
  d.battery_current = bus.battery.current;
  d.battery_soc = soc;
  d.battery_loss = bus.battery.power_loss;
  d.battery_power_limited = bus.power_limited;
  d.xdot[L.battery_charge] = bus.battery.current;
  d.xdot[L.energy] = bus.battery.power_chemical;
}

// 6. Contact at each foot.
void CalcContact(const SimulationModel& model, RunData& d) {
  const auto& mb = *model.multibody;
  d.feet_in_contact = 0;
  const std::size_t nf = model.feet.size();
  if (nf == 0) return;
  // In flight the gear is far above the ground: one bound of the terrain under all feet (a disk
  // about their centre through the farthest) decides that none touches, without a lookup per foot.
  // A foot above the bound has penetration < 0 in CalcFootContact, so the result is the same.
  double cn = 0, ce = 0, lowest = INFINITY;
  for (std::size_t f = 0; f < nf; ++f) {
    const Eigen::Vector3d p_WF = multibody::CalcPointPosition_W(d.mb, model.feet[f].body, model.feet[f].p_BF);
    cn += p_WF.x();
    ce += p_WF.y();
    lowest = std::min(lowest, -p_WF.z());
  }
  cn /= static_cast<double>(nf);
  ce /= static_cast<double>(nf);
  double radius = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const Eigen::Vector3d p_WF = multibody::CalcPointPosition_W(d.mb, model.feet[f].body, model.feet[f].p_BF);
    radius = std::max(radius, std::hypot(p_WF.x() - cn, p_WF.y() - ce));
  }
  if (lowest > environment::CalcTerrainUpperBound(*model.terrain, cn, ce, radius)) {
    for (std::size_t f = 0; f < nf; ++f) d.foot_force[f] = 0.0;
    return;
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const FootComponent& foot = model.feet[f];
    const Eigen::Vector3d p_WF = multibody::CalcPointPosition_W(d.mb, foot.body, foot.p_BF);
    const Eigen::Vector3d v_WF = multibody::CalcPointVelocity_W(mb, d.mb, foot.body, foot.p_BF);
    const environment::ContactResult c =
        environment::CalcFootContact(model.contact, *model.terrain, p_WF, v_WF);
    d.foot_force[f] = c.normal_force;
    if (c.in_contact) {
      ++d.feet_in_contact;
      multibody::AddForceAtBodyPoint(d.mb, foot.body, c.force_W, foot.p_BF, d.mb.F_ext_B);
    }
  }
}

// 7. Dynamics: articulated-body forward dynamics, quaternion kinematics.
void CalcDynamics(const SimulationModel& model, RunData& d) {
  const auto& mb = *model.multibody;
  const StateLayout& L = d.layout;
  multibody::CalcForwardDynamicsAfterKinematics(mb, d.q, d.v, d.tau, d.mb.F_ext_B,
                                                environment::CalcGravity_W(model.gravity), d.mb,
                                                d.vdot);
  multibody::CalcQDot(mb, d.q, d.v, d.qdot);
  for (int i = 0; i < L.nq; ++i) d.xdot[L.q + i] = d.qdot[i];
  for (int i = 0; i < L.nv; ++i) d.xdot[L.v + i] = d.vdot[i];
}

void RefreshPositionKinematics(const SimulationModel& model, RunData& d, const double* x) {
  const StateLayout& L = d.layout;
  for (int i = 0; i < L.nq; ++i) d.q[i] = x[L.q + i];
  multibody::CalcPositionKinematics(*model.multibody, d.q, d.mb);
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    d.hub_height[i] = HeightAboveTerrain(model, d.mb.X_WB[model.rotors[i].body].p);
    d.rotor[i].height_agl = d.hub_height[i];
  }
}

void UpdateVehicleSignals(const SimulationModel& model, RunData& d, const double* x) {
  const StateLayout& L = d.layout;
  const Eigen::Map<const Eigen::Vector3d> p(x + L.q);
  const Eigen::Vector4d quat(x[L.q + 3], x[L.q + 4], x[L.q + 5], x[L.q + 6]);
  const Eigen::Matrix3d R_WB = math::RotationFromQuat(quat);
  const Eigen::Map<const Eigen::Vector3d> w_B(x + L.v);
  const Eigen::Map<const Eigen::Vector3d> v_B(x + L.v + 3);
  const Eigen::Vector3d v_W = R_WB * v_B;
  const Eigen::Vector3d rpy = math::RpyFromRotation(R_WB);
  for (int k = 0; k < 3; ++k) {
    d.p_WB[k] = p[k];
    d.v_WB_W[k] = v_W[k];
    d.rpy[k] = rpy[k];
    d.w_WB_B[k] = w_B[k];
  }
  d.height_agl = HeightAboveTerrain(model, p) - model.gear_height;
  d.tilt = math::TiltAngle(R_WB);
  d.speed = v_W.head<2>().norm();
  d.energy = x[L.energy];
  d.battery_charge = x[L.battery_charge];
}

namespace {

void Copy3(const Eigen::Vector3d& v, double* out) {
  for (int k = 0; k < 3; ++k) out[k] = v[k];
}

Eigen::Vector3d Draw3(gnc::NormalSource& normal) {
  const double a = normal.Next(), b = normal.Next(), c = normal.Next();
  return {a, b, c};
}

// The EKF's tick (StepNavigation in stages.h).
void StepEkf(const SimulationModel& model, RunData& d, std::int64_t tick) {
  const gnc::EkfModel& em = model.ekf;
  gnc::EkfData& f = d.ekf;
  const sensors::SensorSuiteData& s = d.sensors;
  if (tick == 0 || !f.initialised) {
    const Eigen::Matrix3d R = d.truth.q_WB.toRotationMatrix();
    gnc::EkfInitialState init;
    init.p_WI_W = d.truth.p_WB_W + R * em.imu.p_BX_B + em.initial_position_sigma * Draw3(d.normal);
    init.heading = gnc::YawOf(d.truth.q_WB) + em.initial_heading_sigma * d.normal.Next();
    const sensors::InclinometerPacket& incl = s.latest_inclinometer;
    if (incl.sequence > 0 && incl.valid) {
      init.has_leveling = true;
      init.roll_pitch_L = incl.roll_pitch;
    }
    d.ekf_leveling_seq = incl.sequence;
    gnc::ResetEkf(em, f, static_cast<double>(tick) / model.settings.controller_rate, init);
    f.v = em.initial_velocity_sigma * Draw3(d.normal);
    d.ekf_range_seq = s.latest_rangefinder.sequence;
    d.ekf_camera_seq = s.latest_camera.sequence;
  }
  const sensors::ImuPacket& imu = s.latest_imu;
  if (imu.sequence != d.ekf_imu_seq) {
    d.ekf_imu_seq = imu.sequence;
    gnc::PropagateEkf(em, f, imu.time, imu.gyro_C, imu.accel_C);
  }
  if (const sensors::RangefinderPacket& p = s.latest_rangefinder; p.sequence != d.ekf_range_seq) {
    d.ekf_range_seq = p.sequence;
    if (p.valid) gnc::UpdateEkfRange(em, f, p.range);
  }
  if (const sensors::CameraPacket& p = s.latest_camera; p.sequence != d.ekf_camera_seq) {
    d.ekf_camera_seq = p.sequence;
    if (p.valid) gnc::UpdateEkfCamera(em, f, p.velocity_C, p.depth, p.features, p.time - p.base_time);
  }
  if (const sensors::InclinometerPacket& p = s.latest_inclinometer; p.sequence != d.ekf_leveling_seq) {
    d.ekf_leveling_seq = p.sequence;
    const bool on_ground =
        d.plan.mode == gnc::FlightMode::kPreflight || d.plan.mode == gnc::FlightMode::kSpinUp;
    if (p.valid && on_ground) gnc::UpdateEkfLeveling(em, f, p.roll_pitch);
  }
  gnc::CalcEkfEstimate(em, f, &d.est);
  d.est.contact = d.truth.contact;
  d.est.energy_used = d.truth.energy_used;

  // Signals and the errors against the truth.
  Copy3(d.est.p_WB_W, d.est_p_WB);
  Copy3(d.est.v_WB_W, d.est_v_WB_W);
  Copy3(math::RpyFromRotation(d.est.q_WB.toRotationMatrix()), d.est_rpy);
  Copy3(f.b_g, d.ekf_gyro_bias);
  Copy3(f.b_a, d.ekf_accel_bias);
  gnc::EkfTruth truth;
  truth.p_WB_W = d.truth.p_WB_W;
  truth.v_WB_W = d.truth.v_WB_W;
  truth.q_WB = d.truth.q_WB;
  truth.w_WB_B = d.truth.w_WB_B;
  truth.gyro_bias_I = s.imu.gyro_bias;
  truth.accel_bias_I = s.imu.accel_bias;
  const gnc::EkfVector e = gnc::CalcEkfErrorState(em, f, truth);
  for (int k = 0; k < gnc::kEkfStates; ++k) {
    d.ekf_error[k] = e[k];
    d.ekf_sigma[k] = std::sqrt(std::max(f.P(k, k), 0.0));
  }
  d.ekf_nees = gnc::CalcNees(f, e);
  d.ekf_range_nis = f.range.last;
  d.ekf_range_innovation = f.range.innovation[0];
  d.ekf_camera_nis = f.camera.last;
  d.ekf_camera_innovation[0] = f.camera.innovation[0];
  d.ekf_camera_innovation[1] = f.camera.innovation[1];
  d.ekf_leveling_nis = f.inclinometer.last;
  d.nav.position_error_NE = (d.est.p_WB_W - d.truth.p_WB_W).head<2>();
  d.nav.yaw_error = gnc::WrapAngle(gnc::YawOf(d.est.q_WB) - gnc::YawOf(d.truth.q_WB));
}

}  // namespace

void StepNavigation(const SimulationModel& model, RunData& d, std::int64_t tick, bool touched_down) {
  if (model.navigation_model == NavigationModelKind::kEkf) {
    StepEkf(model, d, tick);
  } else {
    // The knowledge error is updated on its own schedule (the estimator's output rate) and held
    // between updates, so controllers at different rates fly the same realisation.
    const int nav_every = model.settings.navigation_every_ticks;
    if (model.navigation_enabled && tick % nav_every == 0) {
      if (tick > 0) {
        gnc::StepNavError(model.navigation, d.nav, model.settings.navigation_period,
                          d.truth.v_WB_W.head<2>(), d.normal);
      }
      gnc::SampleNavNoise(model.navigation, d.nav, d.normal);
    }
    gnc::CalcEstimatedState(model.navigation, d.nav, d.truth, &d.est);
  }
  gnc::StepEstimationError(d.est_error, d.est, d.truth, touched_down);
}

void AddEkfSummary(const gnc::EkfData& ekf, std::vector<output::SummaryMetric>& metrics) {
  auto add = [&metrics](const char* name, const gnc::EkfNis& n, const char* what, int dof) {
    metrics.push_back({std::string("ekf_") + name + "_updates", n.count, "1",
                       std::string("EKF updates fused from the ") + what});
    metrics.push_back({std::string("ekf_") + name + "_nis_mean",
                       n.count > 0 ? n.sum / static_cast<double>(n.count) : kNaN, "1",
                       std::string("Mean normalised innovation squared of the ") + what +
                           " updates (" + std::to_string(dof) + " for a consistent filter)"});
  };
  add("range", ekf.range, "rangefinder", 1);
  add("camera", ekf.camera, "camera velocimetry", 2);
  add("leveling", ekf.inclinometer, "inclinometer", 2);
}

}  // namespace rotorsweep::sim
