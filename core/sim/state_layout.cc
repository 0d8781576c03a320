#include "core/sim/state_layout.h"

namespace rotorsweep::sim {

StateLayout MakeStateLayout(const SimulationModel& model) {
  const auto& mb = *model.multibody;
  StateLayout layout;
  layout.q = 0;
  layout.nq = mb.nq();
  layout.v = mb.nq();
  layout.nv = mb.nv();
  int next = layout.nq + layout.nv;
  for (const RotorComponent& r : model.rotors) {
    layout.inflow.push_back(next);
    next += 3;
    if (r.two_region_inflow()) {
      layout.inflow_inner.push_back(next);
      next += 1;
    } else {
      layout.inflow_inner.push_back(-1);
    }
    if (r.swashplate) {
      layout.servo.push_back(next);
      next += 6;
    } else {
      layout.servo.push_back(-1);
    }
    if (r.motor.has_inductance()) {
      layout.motor_current.push_back(next);
      next += 1;
    } else {
      layout.motor_current.push_back(-1);
    }
  }
  layout.energy = next++;
  layout.battery_charge = next++;
  layout.size = next;
  return layout;
}

}  // namespace rotorsweep::sim
