#pragma once
// The immutable model of one simulation: every component's Model, assembled once from a scenario
// (core/scenario/build.h) and never changed during a run (Model/Data split, STYLE.md item 1).
//
// Bodies of the multibody tree: 0 the fuselage (free joint), then one hub per rotor on a revolute
// spin joint whose axis is the rotor's spin direction (so the joint rate is the rotor speed
// Ω ≥ 0 and the joint angle the azimuth ψ of blade 0), each followed by its blades when the rotor
// has flap hinges (core/sim/flap_hinge.h: one body per blade on a revolute flap hinge, joint angle
// = flap angle β, up positive), then one body per hinged leg.
#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/actuators/battery.h"
#include "core/actuators/esc.h"
#include "core/actuators/governor.h"
#include "core/actuators/motor.h"
#include "core/actuators/servo.h"
#include "core/aero/blade_element.h"
#include "core/aero/fuselage_drag.h"
#include "core/aero/inflow.h"
#include "core/environment/atmosphere.h"
#include "core/environment/contact.h"
#include "core/environment/gravity.h"
#include "core/environment/terrain.h"
#include "core/environment/wind.h"
#include "core/gnc/controller.h"
#include "core/gnc/ekf.h"
#include "core/gnc/flight_plan.h"
#include "core/gnc/mixer.h"
#include "core/gnc/nav_error.h"
#include "core/multibody/multibody_model.h"
#include "core/sensors/sensor_suite.h"
#include "core/sim/flap_hinge.h"
#include "core/sim/integrator.h"

namespace rotorsweep::sim {

enum class RotorMode { kBladeResolved, kAzimuthAveraged };

// What the GNC flies on (/navigation/model): truth plus the knowledge-error model (nav_error.h,
// the default), or the error-state EKF on the sensors (ekf.h).
enum class NavigationModelKind { kKnowledgeError, kEkf };

// One rotor: aerodynamics, inflow, drive train and pitch control.
struct RotorComponent {
  std::string name;
  // s: the scenario's servo lag before rounding to whole ticks (NaN: not from a scenario)
  double servo_lag_requested = std::numeric_limits<double>::quiet_NaN();
  std::optional<aero::RotorAeroModel> aero;
  aero::InflowModel inflow;
  aero::GroundEffectModel ground_effect;
  int body = -1;                                    // hub body index
  int q_index = -1;                                 // spin joint coordinate (azimuth ψ)
  int v_index = -1;                                 // spin joint rate (Ω)
  // Flap hinges: the blade bodies in blade order and their joint coordinates (β, β̇); empty for
  // rigid blades (the rotor's loads then act on the hub body).
  std::vector<int> blade_bodies;
  std::vector<int> flap_q_index, flap_v_index;
  FlapHingeSpec flap;
  bool flap_hinged() const { return !blade_bodies.empty(); }
  Eigen::Vector3d p_BH = Eigen::Vector3d::Zero();   // hub centre in B
  Eigen::Matrix3d R_BS = Eigen::Matrix3d::Identity();  // shaft frame S in B (z_S down the shaft)
  int spin_sign = 1;                                // +1 ccw seen from above, −1 cw
  double nominal_speed = 0;                         // rad/s, governor set point in flight
  // Pitch control: with a swashplate three servo channels (collective, cos and sin cyclic);
  // otherwise fixed pitch and the rotor speed is the control channel.
  bool swashplate = true;
  double collective_initial = 0;  // rad: the trim guess (swashplate) or the fixed pitch
  double collective_min = 0, collective_max = 0, cyclic_max = 0;  // rad
  actuators::ServoModel servo;    // the same dynamics on all three channels
  actuators::DcMotorModel motor;
  actuators::EscModel esc;        // motor controller between the battery bus and the motor
  double friction_torque = 0;     // N m, bearing friction opposing rotation
  double max_current = 0;         // A, motor-controller current limit (infinity: none)
  actuators::GovernorModel governor;
  // Rotors whose wake this rotor sees.
  struct Interference {
    int source = -1;
    aero::InterferenceModel model;
  };
  std::vector<Interference> interference;
  // The wake boundary r_c on this rotor (largest over its downstream sources; 0: not in a wake) and
  // the momentum area fraction inside it: a rotor in a wake has a double-valued uniform inflow.
  double wake_radius = 0;          // m
  double wake_area_fraction = 0;   // a_in (aero::InnerRegionAreaFraction)
  bool two_region_inflow() const { return wake_radius > 0; }
};

// A foot: a point of a body that touches the terrain.
struct FootComponent {
  int body = 0;
  Eigen::Vector3d p_BF = Eigen::Vector3d::Zero();  // in the body's frame
};

struct SimulationSettings {
  double final_time = 300;       // s
  RotorMode rotor_mode = RotorMode::kBladeResolved;
  IntegratorOptions integrator;  // max_step for rk4 set by the builder from the rotor mode
  double azimuth_step = 0.26;    // rad: blade-resolved rk4 step as azimuth travel at nominal speed
  double controller_rate = 500;  // Hz: the base tick of every discrete component
  int log_every_ticks = 10;      // logging decimation of the base tick
  int turbulence_every_ticks = 5;
  int navigation_every_ticks = 10;  // navigation-error update (estimator output) decimation
  double navigation_period = 0.02;  // s: 1 / navigation rate (the random-walk step)
  // rk4: largest stable step while a foot is near the ground (contact_step.h); +inf: no bound.
  double contact_max_step = std::numeric_limits<double>::infinity();
  double contact_reference_load = 0;  // N per foot at which contact_max_step holds (static share)
  double settle_time = 1.0;      // s on the ground, disarmed, before the run ends as landed
  double max_tilt = 1.4;         // rad: crash
  double max_speed = 100;        // m/s: envelope
  double max_height = 1000;      // m above ground: envelope
  std::vector<std::string> log_signals{"*"};
};

struct SimulationModel {
  std::string description;
  std::uint64_t seed = 0;
  std::uint64_t run_id = 0;

  std::optional<multibody::MultibodyModel> multibody;
  std::vector<RotorComponent> rotors;
  std::vector<FootComponent> feet;
  double gear_height = 0;        // m: height of the B origin above the ground plane of the feet
  aero::FuselageDragModel fuselage_drag;
  actuators::BatteryModel battery;  // feeds every rotor's ESC and the auxiliary load
  double battery_energy = 0;     // J usable (energy fraction, energy-reserve fault)
  double battery_max_voltage = 0;  // V: open-circuit voltage at full charge

  environment::GravityModel gravity;
  std::optional<environment::AtmosphereModel> atmosphere;
  environment::WindModel wind;
  std::optional<environment::TerrainModel> terrain;
  environment::ContactModel contact;

  gnc::FlightPlanModel flight_plan;
  gnc::ControllerOptions controller;  // mass, inertia and gravity filled by the builder
  bool navigation_enabled = true;
  gnc::NavErrorModel navigation;
  NavigationModelKind navigation_model = NavigationModelKind::kKnowledgeError;
  // kEkf: the filter (its mounts and noise from the fitted IMU, rangefinder, camera and
  // inclinometer, which the scenario builder fits for it).
  gnc::EkfModel ekf;
  Eigen::Vector2d target_NE = Eigen::Vector2d::Zero();
  Eigen::Vector2d initial_NE = Eigen::Vector2d::Zero();
  double initial_heading = 0;
  // Sensors fitted to the fuselage (core/sensors/sensor_suite.h; none by default): observed and
  // logged, not fed to the flight.
  sensors::SensorSuiteModel sensors;

  SimulationSettings settings;

  // Totals at the neutral configuration (for the controller and the trim).
  double total_mass = 0;
  Eigen::Vector3d p_BBcm_total = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_total_B = Eigen::Matrix3d::Zero();  // about the system centre of mass
};

}  // namespace rotorsweep::sim
