#pragma once
// The closed-loop simulator: one function evaluates the state derivative in a fixed, documented
// stage order, and an integer-tick schedule runs the discrete components between integrations.
//
// Continuous state x: core/sim/state_layout.h. The derivative (CalcDerivatives) is the stage
// pipeline of core/sim/stages.h, in this order:
//   0. state guard   a non-finite state gives a NaN derivative and nothing else
//   1. environment   atmosphere at the vehicle's height
//   2. kinematics    body poses and velocities (articulated-body recursion's first pass)
//   3. actuators     servo rates towards the held delayed commands
//   4. aerodynamics  fuselage drag; per rotor: air-relative hub velocity in the shaft frame, rotor
//                    wind axes, ground effect, interference, blade elements (blade-resolved or
//                    azimuth-averaged; with flap hinges each blade's angle and rate from its
//                    hinge and its load on its blade body, core/sim/flap_hinge.h), inflow rates
//   5. drive train   battery bus voltage (sagging under the total load), motor controllers (duty
//                    limit, losses), motor currents and shaft torques from the held voltage
//                    commands (core/actuators/drivetrain.h); charge and energy drawn
//   6. contact       spring–damper normal force and regularised friction at each foot
//   7. dynamics      articulated-body forward dynamics, quaternion kinematics
// Discrete tick (base rate = controller rate): vehicle signals and truth, navigation error,
// flight plan, controller, mixer, servo command delay lines, governors, Dryden turbulence, the
// VRS and airfoil-data monitors; logging on integer multiples of the tick; then the flight
// observer (take-off, touchdown, extremes: core/sim/flight_observer.h) and the end check; then the
// rk4 step policy (core/sim/contact_step.h) and the advance. The discrete inputs are held between
// ticks (zero-order hold). Nothing in CalcDerivatives or the tick allocates.
// docs/dev/simulator.md walks through all of it and says where a new model goes.
#include <memory>
#include <string>
#include <vector>

#include "core/output/run_file.h"
#include "core/output/signals.h"
#include "core/sim/sim_status.h"
#include "core/sim/simulation_model.h"
#include "core/sim/state_layout.h"
#include "core/sim/trim.h"

namespace rotorsweep::sim {

class Simulator {
 public:
  // Builds the data workspace, trims the vehicle in hover and builds the mixer. Throws
  // std::invalid_argument if the model cannot be simulated (e.g. the hover trim fails).
  explicit Simulator(const SimulationModel& model);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Flies the scenario to its end. Never throws for a physical or numerical outcome; the status
  // says how it ended (a sim::NumericalError inside the run ends it as diverged,
  // core/sim/numerical_error.h). Any other exception is a bug and propagates to the caller.
  SimStatus Run();

  const SimulationModel& model() const;
  const StateLayout& layout() const;
  const TrimResult& trim() const;
  const output::SignalTable& signals() const;
  const output::Logger& logger() const;
  // Summary metrics of the finished run (landing point, touchdown speeds, tilt, energy, ...).
  std::vector<output::SummaryMetric> Summary() const;
  IntegratorStats integrator_stats() const;
  double wall_time() const;  // s spent in Run()

  // The derivative at (t, x); exposed for tests and linearisation.
  void CalcDerivatives(double t, const double* x, double* xdot);
  // The initial state vector.
  std::vector<double> InitialState() const;
  // Sets the discrete inputs held between ticks: the delayed servo commands (3 per rotor:
  // collective, cos and sin cyclic; ignored for fixed-pitch rotors) and the motor voltages (one per
  // rotor). For linearisation and tests; Run() overwrites them at every tick.
  void SetHeldInputs(const std::vector<double>& servo_commands, const std::vector<double>& voltages);
  const std::vector<double>& held_servo_commands() const;
  const std::vector<double>& held_voltages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rotorsweep::sim
