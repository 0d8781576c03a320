#pragma once
// The layout of the continuous state vector x, fixed when the simulator is built.
//
//   multibody q (root position, quaternion, rotor azimuths, blade flap hinges, leg hinges) and v;
//   per rotor: Peters–HaQuang inflow (λ0, λs, λc) in the shaft azimuth, λ0 inside another rotor's
//   wake (two-region rotors), per swashplate rotor three servos (position, rate), the motor
//   current (motors with inductance); then the battery energy drawn from the cells (J) and the
//   charge drawn (C).
#include <vector>

#include "core/sim/simulation_model.h"

namespace rotorsweep::sim {

struct StateLayout {
  int q = 0, nq = 0;  // multibody positions
  int v = 0, nv = 0;  // multibody velocities
  std::vector<int> inflow;         // per rotor: first of 3 (λ0, λs, λc)
  std::vector<int> inflow_inner;   // per rotor: λ0 inside another rotor's wake (two-region inflow) or −1
  std::vector<int> servo;          // per rotor: first of 6 (x, ẋ for 3 channels) or −1
  std::vector<int> motor_current;  // per rotor or −1
  int energy = 0;                  // battery energy drawn from the cells, J
  int battery_charge = 0;          // battery charge drawn, C
  int size = 0;
};

// The layout of `model` (model.multibody must be set).
StateLayout MakeStateLayout(const SimulationModel& model);

}  // namespace rotorsweep::sim
