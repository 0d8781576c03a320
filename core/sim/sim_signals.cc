#include "core/sim/sim_signals.h"

#include <string>

#include "core/gnc/gnc_types.h"

namespace rotorsweep::sim {

void DeclareSignals(const SimulationModel& model, RunData& d, output::SignalTable& s) {
  s.Add({"body.p_WB", "m", "W", 3, "Position of the fuselage reference point, North-East-Down"},
        d.p_WB);
  s.Add({"body.v_WB_W", "m/s", "W", 3, "Velocity of the fuselage reference point"}, d.v_WB_W);
  s.Add({"body.rpy", "rad", "W", 3, "Roll, pitch, yaw (3-2-1 Euler angles of R_WB)"}, d.rpy);
  s.Add({"body.w_WB_B", "rad/s", "B", 3, "Body angular velocity"}, d.w_WB_B);
  s.Add({"body.height_agl", "m", "", 1, "Height of the landing gear above the terrain"},
        &d.height_agl);
  s.Add({"body.tilt", "rad", "", 1, "Angle between body z and world z"}, &d.tilt);
  s.Add({"body.speed", "m/s", "W", 1, "Ground speed magnitude"}, &d.speed);
  s.Add({"env.wind_W", "m/s", "W", 3, "Wind velocity at the fuselage"}, d.wind_W);
  s.Add({"env.density", "kg/m^3", "", 1, "Air density at the fuselage"}, &d.density);
  s.Add({"power.electrical", "W", "", 1,
         "Electrical power at the battery terminals: all motor controllers plus the auxiliary load"},
        &d.power);
  s.Add({"power.energy", "J", "", 1,
         "Energy drawn from the cells since power-on (∫ V_oc I dt: terminal energy plus internal loss)"},
        &d.energy);
  s.Add({"battery.voltage", "V", "", 1, "Battery terminal (bus) voltage V_oc − R I"},
        &d.battery_voltage);
  s.Add({"battery.open_circuit_voltage", "V", "", 1, "Battery open-circuit voltage V_oc(SOC)"},
        &d.battery_ocv);
  s.Add({"battery.current", "A", "", 1, "Battery current (positive discharging)"},
        &d.battery_current);
  s.Add({"battery.soc", "1", "", 1, "Battery state of charge"}, &d.battery_soc);
  s.Add({"battery.charge", "C", "", 1, "Charge drawn since power-on"}, &d.battery_charge);
  s.Add({"battery.loss", "W", "", 1, "Internal resistive loss R I²"}, &d.battery_loss);
  s.Add({"controller.u", "N, N m", "B", 4,
         "Virtual controls: thrust along -z_B, roll, pitch, yaw moments about the CoM"},
        d.u);
  s.Add({"controller.mode", "1", "", 1, "Flight mode (core/gnc/gnc_types.h FlightMode)"},
        &d.mode);
  s.Add({"reference.p_NE", "m", "W", 2, "Reference position North, East"}, d.ref_p_NE);
  s.Add({"reference.height_agl", "m", "", 1, "Reference height above ground"}, &d.ref_height);
  s.Add({"reference.yaw", "rad", "W", 1, "Reference heading"}, &d.ref_yaw);
  s.Add({"nav.position_error", "m", "W", 2, "Navigation knowledge error, North, East"},
        d.nav_position_error);
  s.Add({"nav.yaw_error", "rad", "", 1, "Navigation heading error"}, &d.nav_yaw_error);
  s.Add({"nav.p_NE", "m", "W", 2, "Estimated position North, East"}, d.est_p_NE);
  s.Add({"nav.height_agl", "m", "", 1, "Altimeter height above ground"}, &d.est_height);
  if (model.navigation_model == NavigationModelKind::kEkf) {
    // The EKF (core/gnc/ekf.h): the estimate the GNC flies on (compare body.*, the truth), and the
    // filter's errors against the truth with its σ. I is the IMU's case frame.
    s.Add({"est.p_WB", "m", "W", 3, "Estimated position of the fuselage reference point, North-East-Down"},
          d.est_p_WB);
    s.Add({"est.v_WB_W", "m/s", "W", 3, "Estimated velocity of the fuselage reference point"}, d.est_v_WB_W);
    s.Add({"est.rpy", "rad", "W", 3, "Estimated roll, pitch, yaw (3-2-1 Euler angles of R_WB)"}, d.est_rpy);
    s.Add({"ekf.gyro_bias", "rad/s", "I", 3, "Estimated gyro bias"}, d.ekf_gyro_bias);
    s.Add({"ekf.accel_bias", "m/s^2", "I", 3, "Estimated accelerometer bias"}, d.ekf_accel_bias);
    const char* what[5] = {"position", "velocity", "attitude", "gyro_bias", "accel_bias"};
    const char* unit[5] = {"m", "m/s", "rad", "rad/s", "m/s^2"};
    const char* frame[5] = {"W", "W", "B", "I", "I"};
    const char* err[5] = {"True minus estimated position of the IMU", "True minus estimated velocity of the IMU",
                          "Attitude error Log(q_est^-1 q_true), rotation vector",
                          "True minus estimated gyro bias", "True minus estimated accelerometer bias"};
    for (int b = 0; b < 5; ++b) {
      s.Add({std::string("ekf.") + what[b] + "_error", unit[b], frame[b], 3, err[b]}, d.ekf_error + 3 * b);
      s.Add({std::string("ekf.") + what[b] + "_sigma", unit[b], frame[b], 3,
             std::string("Filter standard deviation of the ") + what[b] + " error (sqrt of P's diagonal)"},
            d.ekf_sigma + 3 * b);
    }
    s.Add({"ekf.nees", "1", "", 1, "Normalised estimation error squared of the 15 error states (chi-square, 15 dof)"},
          &d.ekf_nees);
    s.Add({"ekf.range_innovation", "m", "", 1, "Innovation of the last fused range"}, &d.ekf_range_innovation);
    s.Add({"ekf.range_nis", "1", "", 1, "Normalised innovation squared of the last fused range (1 dof)"},
          &d.ekf_range_nis);
    s.Add({"ekf.camera_innovation", "m/s", "C", 2, "Innovation of the last fused camera velocity (x_C, y_C)"},
          d.ekf_camera_innovation);
    s.Add({"ekf.camera_nis", "1", "", 1, "Normalised innovation squared of the last fused camera velocity (2 dof)"},
          &d.ekf_camera_nis);
    s.Add({"ekf.leveling_nis", "1", "", 1, "Normalised innovation squared of the last fused inclinometer reading (2 dof)"},
          &d.ekf_leveling_nis);
  }
  // Sensors (core/sensors/): the newest delivered packet (held until the next), its time stamp,
  // and the truth it sampled. C is each sensor's case frame (its mount under /sensors).
  sensors::SensorSuiteData& sd = d.sensors;
  if (model.sensors.imu) {
    s.Add({"imu.time", "s", "", 1, "Sample time of the delivered IMU packet"}, &sd.imu_time);
    s.Add({"imu.gyro", "rad/s", "C", 3, "Gyro output: angular rate of the IMU case"}, sd.imu_gyro);
    s.Add({"imu.accel", "m/s^2", "C", 3, "Accelerometer output: specific force at the IMU case"},
          sd.imu_accel);
    s.Add({"imu.gyro_true", "rad/s", "C", 3, "Error-free angular rate of the newest sample"},
          sd.imu_gyro_true);
    s.Add({"imu.accel_true", "m/s^2", "C", 3,
           "Error-free specific force at the mount (lever arm included) of the newest sample"},
          sd.imu_accel_true);
    s.Add({"imu.gyro_bias", "rad/s", "C", 3, "Gyro bias of the newest sample: turn-on plus Gauss-Markov"},
          sd.imu_gyro_bias);
    s.Add({"imu.accel_bias", "m/s^2", "C", 3,
           "Accelerometer bias of the newest sample: turn-on plus Gauss-Markov"},
          sd.imu_accel_bias);
  }
  if (model.sensors.rangefinder) {
    s.Add({"rangefinder.time", "s", "", 1, "Sample time of the delivered rangefinder packet"},
          &sd.rf_time);
    s.Add({"rangefinder.valid", "1", "", 1, "1: a return; 0: dropout (no hit, too close, grazing, random)"},
          &sd.rf_valid);
    s.Add({"rangefinder.range", "m", "C", 1, "Measured slant range along the boresight +z_C (0 when invalid)"},
          &sd.rf_range);
    s.Add({"rangefinder.incidence", "rad", "", 1, "Incidence angle of the boresight on the terrain"},
          &sd.rf_incidence);
    s.Add({"rangefinder.height_flat", "m", "W", 1,
           "Height under the level-ground assumption: range times the boresight's vertical component"},
          &sd.rf_height_flat);
    s.Add({"rangefinder.height_true", "m", "", 1,
           "True height of the rangefinder above the terrain directly below (newest sample)"},
          &sd.rf_height_true);
    s.Add({"rangefinder.range_true", "m", "C", 1, "Noiseless slant range of the newest sample (0: no hit)"},
          &sd.rf_range_true);
  }
  if (model.sensors.inclinometer) {
    s.Add({"inclinometer.time", "s", "", 1, "Sample time of the delivered inclinometer packet"},
          &sd.incl_time);
    s.Add({"inclinometer.valid", "1", "", 1, "1: a pre-flight reading; 0: airborne (preflight_only)"},
          &sd.incl_valid);
    s.Add({"inclinometer.roll_pitch", "rad", "C", 2, "Measured roll and pitch of the case from the gravity vector"},
          sd.incl_roll_pitch);
    s.Add({"inclinometer.roll_pitch_true", "rad", "C", 2,
           "Leveling angles of the true specific force of the newest sample"},
          sd.incl_true);
  }
  if (model.sensors.camera) {
    s.Add({"camera.time", "s", "", 1, "Time stamp of the current image of the delivered packet"},
          &sd.cam_time);
    s.Add({"camera.base_time", "s", "", 1, "Time stamp of its base image"}, &sd.cam_base_time);
    s.Add({"camera.valid", "1", "", 1, "1: a velocity; 0: no base image, too few features or no ground"},
          &sd.cam_valid);
    s.Add({"camera.velocity", "m/s", "C", 2, "Measured velocity over the image pair, x_C and y_C"},
          sd.cam_velocity);
    s.Add({"camera.velocity_true", "m/s", "C", 2, "True mean velocity over the newest image pair"},
          sd.cam_velocity_true);
    s.Add({"camera.depth", "m", "C", 1, "Range along the optical axis (ground-plane scale)"},
          &sd.cam_depth);
    s.Add({"camera.features", "1", "", 1, "Features tracked"}, &sd.cam_features);
    s.Add({"camera.terrain_scale", "1", "", 1,
           "Ground-plane scale s of the newest frame (1 over level flat ground)"},
          &sd.cam_scale);
    s.Add({"camera.frames_lost", "1", "", 1, "Frames lost so far (random drops and the timestamp fault)"},
          &sd.cam_frames_lost);
  }
  if (!model.feet.empty()) {
    s.Add({"contact.normal_force", "N", "", static_cast<int>(model.feet.size()),
           "Normal contact force at each foot"},
          d.foot_force.data());
  }
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    RotorSignals& r = d.rotor[i];
    const std::string p = model.rotors[i].name + ".";
    s.Add({p + "speed", "rad/s", "", 1, "Rotor speed"}, &r.speed);
    s.Add({p + "speed_ref", "rad/s", "", 1, "Governor set point"}, &r.speed_ref);
    s.Add({p + "thrust", "N", "S", 1, "Thrust along -z_S"}, &r.thrust);
    s.Add({p + "torque", "N m", "S", 1, "Aerodynamic shaft torque (opposing rotation)"},
          &r.torque);
    s.Add({p + "power_shaft", "W", "", 1, "Aerodynamic shaft power"}, &r.power_shaft);
    s.Add({p + "power_electrical", "W", "", 1,
           "Power the rotor's motor controller draws from the battery bus"},
          &r.power_electrical);
    s.Add({p + "power_motor", "W", "", 1, "Motor electrical input V_m i"}, &r.power_motor);
    s.Add({p + "loss_copper", "W", "", 1, "Motor winding loss R i²"}, &r.loss_copper);
    s.Add({p + "loss_core", "W", "", 1, "Motor no-load (core) loss K_t i_0(ω) ω"}, &r.loss_core);
    s.Add({p + "loss_esc", "W", "", 1, "Motor-controller loss (conduction, switching, quiescent, braking)"},
          &r.loss_esc);
    s.Add({p + "duty", "1", "", 1, "Motor-controller duty cycle V_m / V_bus"}, &r.duty);
    s.Add({p + "voltage", "V", "", 1, "Motor terminal voltage"}, &r.voltage);
    s.Add({p + "current", "A", "", 1, "Motor current"}, &r.current);
    s.Add({p + "pitch", "rad", "S", 3, "Servo positions: collective, cos and sin cyclic"},
          r.pitch);
    s.Add({p + "pitch_command", "rad", "S", 3, "Delayed servo commands"}, r.command);
    s.Add({p + "lambda", "1", "", 3, "Inflow states (λ0, λs, λc), harmonics in the shaft azimuth"}, r.lambda);
    if (model.rotors[i].two_region_inflow()) {
      s.Add({p + "lambda_inner", "1", "", 1,
             "Own uniform inflow inside the other rotor's wake (λ0 is the one outside)"},
            &r.lambda_inner);
    }
    s.Add({p + "C_T", "1", "", 1, "Thrust coefficient"}, &r.C_T);
    s.Add({p + "ground_effect", "1", "", 1, "Ground-effect factor on the induced inflow"},
          &r.ground_effect);
    s.Add({p + "interference_velocity", "m/s", "S", 1,
           "Induced velocity received from other rotors"},
          &r.interference_velocity);
    s.Add({p + "v_h", "m/s", "", 1,
           "Hover induced velocity sqrt(T/(2 rho A)) of the rotor's thrust (VRS monitor, at the tick)"},
          &r.v_h);
    s.Add({p + "descent_ratio", "1", "S", 1, "V_z/v_h: axial speed through the disk, climb positive (VRS monitor)"},
          &r.descent_ratio);
    s.Add({p + "edgewise_ratio", "1", "S", 1, "V_x/v_h: in-plane speed relative to the air (VRS monitor)"},
          &r.edgewise_ratio);
    s.Add({p + "vrs", "1", "", 1,
           "1 inside Johnson's vortex-ring-state boundary (NASA/TP-2005-213477), 0 outside"},
          &r.vrs);
    if (model.rotors[i].flap_hinged()) {
      s.Add({p + "flap", "rad", "", static_cast<int>(model.rotors[i].blade_bodies.size()),
             "Flap angle of each blade from the hub plane, up positive (blade k at azimuth ψ + 2πk/N_b)"},
            d.flap_angle.data() + d.flap_offset[i]);
    }
  }
}

std::vector<std::string> EventKinds(const SimulationModel& model) {
  std::vector<std::string> events;
  for (int m = 0; m <= static_cast<int>(gnc::FlightMode::kDisarmed); ++m) {
    events.push_back(std::string("mode:") + gnc::ToString(static_cast<gnc::FlightMode>(m)));
  }
  events.insert(events.end(), {"takeoff", "touchdown", "landed", "fault", "end"});
  for (const RotorComponent& r : model.rotors) {
    events.push_back("vrs_enter:" + r.name);
    events.push_back("vrs_exit:" + r.name);
  }
  return events;
}

std::vector<std::string> WarningKinds() {
  return {"trim_not_converged",
          "log_capacity",
          "quaternion_renormalised",
          "rk4_step_limited",
          "servo_lag_rounded",
          "battery_power_limited",
          "battery_below_min_soc",
          "airfoil_alpha_outside_data",
          "airfoil_past_stall",
          "thrust_margin_low"};
}

}  // namespace rotorsweep::sim
