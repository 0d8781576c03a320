#pragma once
// The flight observer: take-off, touchdown and the run's extremes, watched once per controller
// tick after the discrete update (Simulator::Run). It reads RunData and never changes the
// simulation; the summary metrics (Simulator::Summary) and the end check (landed needs a take-off
// and the vehicle on the ground) read what it recorded.
//
//   take-off   the lowest foot more than 2 cm above the terrain, the plan out of pre-flight;
//   touchdown  the lowest foot at or below the terrain after a take-off; its time interpolated
//              linearly between the two ticks that bracket it (the lowest foot height at each);
//              the speeds and tilt taken at the tick before (the last one before the feet met
//              the ground: by the first tick in contact up to one tick of the stiff contact has
//              already decelerated the vehicle, 0.70 → 0.60 m/s depending on where in the tick the
//              contact began);
//   maxima     tilt and height above ground in flight, speed, electrical power, the lowest
//              battery voltage; the battery warnings (power limited, below its minimum SOC);
//   hover      the energy drawn from the cells over the tick intervals that began airborne in
//              the plan's hover mode, and their time: hover power = energy / time (the exact
//              integral of the cell power, the `energy` state's increments).
// Allocates nothing; does not throw.
#include <limits>

#include "core/output/signals.h"
#include "core/sim/run_data.h"
#include "core/sim/simulation_model.h"

namespace rotorsweep::sim {

struct FlightObserver {
  // Logger ids, set once by the simulator (−1: not logged).
  int event_takeoff = -1, event_touchdown = -1;
  int warn_battery_limit = -1, warn_battery_low = -1;

  bool airborne = false, took_off = false, touched_down = false, battery_low = false;
  double takeoff_time = std::numeric_limits<double>::quiet_NaN();
  double touchdown_time = std::numeric_limits<double>::quiet_NaN();
  double touchdown_vz = std::numeric_limits<double>::quiet_NaN();  // m/s, positive down
  double touchdown_vh = std::numeric_limits<double>::quiet_NaN();  // m/s
  double touchdown_tilt = std::numeric_limits<double>::quiet_NaN();  // rad
  double max_tilt_airborne = 0, max_height_agl = 0, max_speed = 0, peak_power = 0;
  double min_battery_voltage = std::numeric_limits<double>::infinity();
  double hover_energy = 0, hover_time = 0;  // J, s
  // At the previous tick: the lowest foot height above the terrain and the vehicle state.
  double prev_min_foot_height = 0;
  double prev_vz = std::numeric_limits<double>::quiet_NaN();
  double prev_vh = std::numeric_limits<double>::quiet_NaN();
  double prev_tilt = std::numeric_limits<double>::quiet_NaN();
  double prev_energy = 0;
  bool prev_hover = false;
};

// One tick at time t (dt_tick: the tick length, s), events and warnings into `logger` if set.
void ObserveFlight(const SimulationModel& model, const RunData& d, double t, double dt_tick,
                   FlightObserver& obs, output::Logger* logger);

}  // namespace rotorsweep::sim
