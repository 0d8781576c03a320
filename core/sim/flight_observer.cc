#include "core/sim/flight_observer.h"

#include <algorithm>
#include <cmath>

namespace rotorsweep::sim {

void ObserveFlight(const SimulationModel& model, const RunData& d, double t, double dt_tick,
                   FlightObserver& o, output::Logger* logger) {
  // Take-off, touchdown (bracketed between ticks by the lowest foot height), maxima.
  double min_foot = std::numeric_limits<double>::infinity();
  for (const FootComponent& foot : model.feet) {
    const Eigen::Vector3d p_WF = multibody::CalcPointPosition_W(d.mb, foot.body, foot.p_BF);
    min_foot = std::min(min_foot, HeightAboveTerrain(model, p_WF));
  }
  if (!o.airborne && min_foot > 0.02 && d.plan.mode != gnc::FlightMode::kPreflight) {
    o.airborne = true;
    if (!o.took_off) {
      o.took_off = true;
      o.takeoff_time = t;
      if (logger) logger->AddEvent(t, o.event_takeoff);
    }
  }
  if (o.airborne && min_foot <= 0.0) {
    o.airborne = false;
    if (!o.touched_down) {
      o.touched_down = true;
      const double frac = o.prev_min_foot_height / std::max(o.prev_min_foot_height - min_foot, 1e-12);
      o.touchdown_time = t - dt_tick + std::clamp(frac, 0.0, 1.0) * dt_tick;
      o.touchdown_vz = o.prev_vz;
      o.touchdown_vh = o.prev_vh;
      o.touchdown_tilt = o.prev_tilt;
      if (logger) logger->AddEvent(o.touchdown_time, o.event_touchdown);
    }
  }
  o.prev_min_foot_height = min_foot;
  o.prev_vz = d.v_WB_W[2];
  o.prev_vh = std::hypot(d.v_WB_W[0], d.v_WB_W[1]);
  o.prev_tilt = d.tilt;
  if (o.airborne) {
    o.max_tilt_airborne = std::max(o.max_tilt_airborne, d.tilt);
    o.max_height_agl = std::max(o.max_height_agl, d.height_agl);
  }
  o.max_speed = std::max(o.max_speed, std::hypot(d.speed, d.v_WB_W[2]));
  if (o.prev_hover) {
    o.hover_energy += d.energy - o.prev_energy;
    o.hover_time += dt_tick;
  }
  o.prev_hover = o.airborne && d.plan.mode == gnc::FlightMode::kHover;
  o.prev_energy = d.energy;
  o.peak_power = std::max(o.peak_power, d.power);
  o.min_battery_voltage = std::min(o.min_battery_voltage, d.battery_voltage);
  if (d.battery_power_limited && logger) logger->CountWarning(t, o.warn_battery_limit);
  if (!o.battery_low && d.battery_soc < model.battery.min_soc) {
    o.battery_low = true;
    if (logger) logger->CountWarning(t, o.warn_battery_low);
  }
}

}  // namespace rotorsweep::sim
