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

}  // namespace rotorsweep::sim
