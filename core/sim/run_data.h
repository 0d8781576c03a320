#pragma once
// RunData: everything that changes during one simulation — the Data of every component, the
// intermediate results the derivative stages hand each other, and the storage the signal table
// points into (core/sim/sim_signals.h). Allocated once, when the simulator is built; nothing in
// the derivative stages (core/sim/stages.h) or the tick resizes it (Model/Data split, STYLE.md
// item 1). Internal to the simulator: core/sim/simulator.h is the public interface.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/actuators/drivetrain.h"
#include "core/actuators/governor.h"
#include "core/actuators/servo.h"
#include "core/aero/blade_element.h"
#include "core/aero/inflow.h"
#include "core/environment/atmosphere.h"
#include "core/environment/wind.h"
#include "core/gnc/controller.h"
#include "core/gnc/ekf.h"
#include "core/gnc/estimation_error.h"
#include "core/gnc/flight_plan.h"
#include "core/gnc/gnc_types.h"
#include "core/gnc/nav_error.h"
#include "core/multibody/dynamics.h"
#include "core/random/random_stream.h"
#include "core/sensors/sensor_suite.h"
#include "core/sim/simulation_model.h"
#include "core/sim/state_layout.h"

namespace rotorsweep::sim {

// Normal draws for the navigation-error model from a counter-based stream.
class StreamNormalSource final : public gnc::NormalSource {
 public:
  StreamNormalSource(std::uint64_t seed, std::uint64_t run_id)
      : stream_(seed, run_id, "navigation") {}
  double Next() override { return stream_.NextNormal(); }

 private:
  random::RandomStream stream_;
};

// Signals of one rotor, refreshed by the derivative evaluation.
struct RotorSignals {
  double speed = 0, azimuth = 0, thrust = 0, torque = 0, power_shaft = 0, power_electrical = 0;
  double voltage = 0, current = 0, motor_torque = 0;
  double power_motor = 0, loss_copper = 0, loss_core = 0, loss_esc = 0, duty = 0;
  double pitch[3] = {0, 0, 0};  // collective, cos cyclic, sin cyclic (actual servo positions)
  double command[3] = {0, 0, 0};
  double lambda[3] = {0, 0, 0};
  double lambda_inner = 0;  // two-region rotors: λ0 inside the wake
  double C_T = 0, ground_effect = 1, interference_velocity = 0, height_agl = 0;
  double speed_ref = 0;
  // VRS monitor, at the controller tick: v_h of the thrust, V_z/v_h, V_x/v_h and inside (1) or
  // outside (0) Johnson's stability boundary.
  double v_h = 0, descent_ratio = 0, edgewise_ratio = 0, vrs = 0;
};

struct RunData {
  // Allocates every workspace of `model` (model.multibody must be set).
  explicit RunData(const SimulationModel& model);

  const StateLayout layout;

  // The evaluation in progress (EvaluateDerivatives): time, state and derivative. Valid only
  // during one evaluation; the stages read x and write xdot through them.
  double t = 0;
  const double* x = nullptr;
  double* xdot = nullptr;
  environment::AtmosphereState atm;  // at the fuselage (stage 1, environment)

  multibody::MultibodyData mb;
  environment::WindData wind;
  StreamNormalSource normal;
  std::vector<aero::RotorAeroData> aero;
  std::vector<actuators::ServoModel> servo_models;  // 3 per rotor (collective, cos, sin)
  std::vector<actuators::ServoCommandDelay> delays;  // 3 per rotor
  std::vector<double> servo_command;                 // delayed command x_d held, 3 per rotor
  std::vector<actuators::GovernorData> governor;
  std::vector<double> voltage;                       // held per rotor
  std::vector<double> speed_ref;                     // per rotor
  std::vector<double> fixed_collective;              // fixed-pitch rotors: pitch
  std::vector<RotorSignals> rotor;
  // Per-rotor quantities of the current derivative evaluation.
  std::vector<aero::RotorWindAxes> axes;
  std::vector<aero::InflowInputs> inflow_in;  // what the inflow model saw (the VRS monitor reads it)
  std::vector<double> omega_ref;
  std::vector<double> own_lambda;  // mean own uniform inflow (area-weighted over both regions)
  std::vector<double> chi;
  std::vector<Eigen::Vector3d> v_AS_S;      // hub velocity relative to the air, shaft frame
  std::vector<Eigen::Matrix3d> R_WS;        // shaft frame in W
  std::vector<double> hub_height;           // hub height above the terrain
  // Flap hinges: angle and rate of every blade (rotor after rotor, flap_offset[i] the first of
  // rotor i's; rigid rotors own none). Filled from q, v per evaluation; the rotorN.flap signal.
  std::vector<int> flap_offset;
  std::vector<double> flap_angle, flap_rate;

  Eigen::VectorXd q, v, vdot, qdot, tau;

  gnc::NavErrorData nav;
  // /navigation/model = "ekf": the filter, the sequences of the last packets it consumed and its
  // signal mirrors (ekf.* and est.*, frames in core/sim/sim_signals.cc).
  gnc::EkfData ekf;
  std::uint64_t ekf_imu_seq = 0, ekf_range_seq = 0, ekf_camera_seq = 0, ekf_leveling_seq = 0;
  double est_p_WB[3] = {0, 0, 0}, est_v_WB_W[3] = {0, 0, 0}, est_rpy[3] = {0, 0, 0};
  double ekf_gyro_bias[3] = {0, 0, 0}, ekf_accel_bias[3] = {0, 0, 0};
  double ekf_error[15] = {}, ekf_sigma[15] = {};
  double ekf_nees = 0, ekf_range_nis = 0, ekf_range_innovation = 0, ekf_camera_nis = 0;
  double ekf_camera_innovation[2] = {0, 0}, ekf_leveling_nis = 0;
  // Estimation error of d.est against d.truth, every model (summary metrics).
  gnc::EstimationErrorData est_error;
  gnc::FlightPlanData plan;
  gnc::ControllerData ctrl;
  gnc::TruthState truth;
  gnc::EstimatedState est;
  // Sensors: streams, delay lines, delivered packets and their signal mirrors.
  sensors::SensorSuiteData sensors;

  // Signals at the B origin / vehicle level.
  double p_WB[3] = {0, 0, 0}, v_WB_W[3] = {0, 0, 0}, rpy[3] = {0, 0, 0}, w_WB_B[3] = {0, 0, 0};
  double height_agl = 0, tilt = 0, speed = 0;
  double wind_W[3] = {0, 0, 0};
  double density = 0;
  // The airfoil-data monitors sample one derivative evaluation per controller tick (the first
  // after it): the fraction of elements outside the data is the same, at a quarter of the cost.
  bool monitor_validity = false;
  double energy = 0, power = 0;
  // Drive train: inputs and outputs of the bus solve (one per rotor) and the battery signals.
  std::vector<actuators::DriveUnitInput> drive_in;
  std::vector<actuators::DriveUnitOutput> drive_out;
  double battery_voltage = 0, battery_current = 0, battery_soc = 0, battery_ocv = 0,
         battery_loss = 0, battery_charge = 0;
  bool battery_power_limited = false;
  double u[4] = {0, 0, 0, 0};
  double mode = 0;
  double ref_p_NE[2] = {0, 0}, ref_height = 0, ref_yaw = 0;
  double nav_position_error[2] = {0, 0}, nav_yaw_error = 0;
  double est_p_NE[2] = {0, 0}, est_height = 0;
  std::vector<double> foot_force;  // normal force per foot
  int feet_in_contact = 0;
};

// Height of the point p_W above the terrain below it, m.
double HeightAboveTerrain(const SimulationModel& model, const Eigen::Vector3d& p_W);

}  // namespace rotorsweep::sim
