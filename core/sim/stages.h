#pragma once
// The derivative x' = f(t, x) of the simulator as a sequence of named stages over
// (const SimulationModel&, RunData&), in the order the physics needs (MuJoCo's mj_forward reads
// the same way). Each stage reads what the earlier ones left in RunData and the evaluation's
// state d.x, and writes its part of d.xdot and of RunData; docs/dev/simulator.md lists what each
// reads and writes.
//
//   0. LoadState            the state guard; q, v from x; xdot cleared
//   1. CalcEnvironment      atmosphere at the fuselage
//   2. CalcKinematics       body poses and velocities (the articulated-body first pass); the
//                           external forces and joint torques cleared
//   3. CalcActuators        servo rates (second-order servos towards the held delayed commands)
//   4. CalcAerodynamics     fuselage drag (wind at the fuselage); per rotor: air-relative hub
//                           velocity in the shaft frame and rotor wind axes (all rotors first:
//                           interference needs the sources' wake skew), ground effect,
//                           interference, blade elements (blade-resolved or azimuth-averaged;
//                           flap-hinged blades from their hinges, core/sim/flap_hinge.h), inflow
//                           rates, loads on the hub or blade bodies
//   5. CalcDriveTrain       battery bus under every motor controller's load, motor currents and
//                           shaft torques from the held voltage commands, charge and energy drawn
//                           (core/actuators/drivetrain.h)
//   6. CalcContact          spring–damper normal force and regularised friction at each foot
//   7. CalcDynamics         articulated-body forward dynamics and quaternion kinematics
//
// The drive train needs nothing from the aerodynamics (its load on the rotor is the shaft torque
// it applies; the aerodynamic torque acts through the hub body); it runs after them so that an
// evaluation stopped by non-finite rotor inputs (stage 4) leaves the bus signals of the last
// complete evaluation, as the log has always shown. A stage that returns false has filled xdot
// with NaN: the evaluation ends there and the integrator (or the end check) treats the run as
// diverged. Nothing here allocates or throws.
#include <cstdint>
#include <vector>

#include "core/gnc/ekf.h"
#include "core/output/run_file.h"

#include "core/sim/run_data.h"
#include "core/sim/simulation_model.h"

namespace rotorsweep::sim {

// The whole pipeline: stages 0 to 7 at (t, x), the derivative into xdot.
void EvaluateDerivatives(const SimulationModel& model, RunData& d, double t, const double* x,
                         double* xdot);

bool LoadState(const SimulationModel& model, RunData& d);
void CalcEnvironment(const SimulationModel& model, RunData& d);
void CalcKinematics(const SimulationModel& model, RunData& d);
void CalcActuators(const SimulationModel& model, RunData& d);
bool CalcAerodynamics(const SimulationModel& model, RunData& d);
void CalcDriveTrain(const SimulationModel& model, RunData& d);
void CalcContact(const SimulationModel& model, RunData& d);
void CalcDynamics(const SimulationModel& model, RunData& d);

// Between logged ticks: body poses and rotor hub heights at x, for the end checks (no
// derivative).
void RefreshPositionKinematics(const SimulationModel& model, RunData& d, const double* x);

// At a tick: the vehicle-level signals (pose, velocity, height, tilt, energy) at x.
void UpdateVehicleSignals(const SimulationModel& model, RunData& d, const double* x);

// At a tick, after the truth is sampled and the sensors stepped: the navigation into d.est.
//   knowledge error (default): the error states on their own schedule (every
//     navigation_every_ticks, held in between), then truth plus error (core/gnc/nav_error.h);
//   EKF: at tick 0 the filter starts from the truth plus a draw of its P_0 (position, heading,
//     velocity: 7 draws of the navigation stream) with the inclinometer's leveling (the range
//     and camera packets delivered at tick 0 are left out: the filter starts there); then each new
//     IMU packet propagates it, and each new valid rangefinder and camera packet (and inclinometer
//     packet while the plan is in pre-flight or spin-up) updates it (core/gnc/ekf.h); the
//     estimate, its errors against the truth (at the IMU, with the IMU's true biases), σ, NEES and
//     NIS go to the ekf.* and est.* signals, and d.nav's position and heading errors are set to
//     the filter's (nav.position_error, nav.yaw_error, nav_error_final mean the same for both).
// Then, for both, the estimation error of d.est (core/gnc/estimation_error.h); `touched_down` is
// the flight observer's flag from the previous tick. Allocates nothing.
void StepNavigation(const SimulationModel& model, RunData& d, std::int64_t tick, bool touched_down);

// The EKF's consistency figures as summary metrics (EKF runs only): per fused sensor the number of
// updates and their mean NIS (χ² with 1 dof for the range, 2 for the camera and the leveling).
void AddEkfSummary(const gnc::EkfData& ekf, std::vector<output::SummaryMetric>& metrics);

}  // namespace rotorsweep::sim
