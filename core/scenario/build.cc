#include "core/scenario/build.h"

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <variant>

#include "core/config/loader.h"
#include "core/config/schema.h"
#include "core/environment/atmosphere.h"
#include "core/environment/dem.h"
#include "core/environment/gravity.h"
#include "core/environment/terrain.h"
#include "core/environment/wind.h"
#include "core/multibody/dynamics.h"
#include "core/math/rotation.h"
#include "core/scenario/scenario_schema.h"
#include "core/sensors/sensor_suite.h"
#include "core/sim/contact_step.h"
#include "core/sim/run_data.h"
#include "core/sim/sim_signals.h"

namespace rotorsweep::scenario {
namespace {

using nlohmann::json;

Eigen::Vector3d Vec3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
Eigen::Vector2d Vec2(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }
double D(const json& j, const char* key) { return j.at(key).get<double>(); }

// Shaft frame S in B: z_S along the shaft axis (down), x_S the body x projected on the disk.
Eigen::Matrix3d ShaftFrame(Eigen::Vector3d z) {
  z.normalize();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z) * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(z) * z;
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

// Linear interpolation in a table column.
double Interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  std::size_t i = 1;
  while (x[i] < at) ++i;
  const double f = (at - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + f * (y[i] - y[i - 1]);
}

class AirfoilCache {
 public:
  std::shared_ptr<const aero::AirfoilTable> Get(const std::string& path) {
    auto it = tables_.find(path);
    if (it != tables_.end()) return it->second;
    auto table = std::make_shared<const aero::AirfoilTable>(aero::AirfoilTable::FromCsvFile(path));
    tables_.emplace(path, table);
    return table;
  }

 private:
  std::map<std::string, std::shared_ptr<const aero::AirfoilTable>> tables_;
};

aero::RotorAeroParams RotorAero(const json& r, const std::string& pointer, int azimuth_stations,
                                AirfoilCache& airfoils, std::vector<config::ConfigError>& errors) {
  aero::RotorAeroParams p;
  p.radius = D(r, "radius");
  p.n_blades = r.at("blades").get<int>();
  p.spin_sign = r.at("spin").get<std::string>() == "ccw" ? 1 : -1;
  p.root_cutout = D(r, "root_cutout") * p.radius;
  const std::string tip = r.at("tip_loss").get<std::string>();
  p.tip_loss = tip == "prandtl" ? aero::TipLossKind::kPrandtl
               : tip == "factor" ? aero::TipLossKind::kTipFactor
                                 : aero::TipLossKind::kNone;
  p.tip_factor = D(r, "tip_loss_factor");
  p.azimuth_stations = azimuth_stations;
  const json& hinge = r.at("flap_hinge");
  if (hinge.at("enabled").get<bool>()) p.hinge_offset = D(hinge, "offset");
  p.airfoils.push_back(airfoils.Get(r.at("airfoil").get<std::string>()));

  // Blade planform: a geometry table, or a constant chord with linear twist. Twist is re-zeroed
  // at 0.75 R so that the collective is the pitch at 0.75 R.
  aero::BladeGeometryTable g;
  if (r.contains("geometry")) {
    g = aero::LoadBladeGeometryCsv(r.at("geometry").get<std::string>());
  } else if (r.contains("chord")) {
    const double c = D(r, "chord") / p.radius;
    const double root = D(r, "root_cutout");
    const double twist = D(r, "twist");
    g.r_over_R = {root, 1.0};
    g.c_over_R = {c, c};
    g.twist = {0.0, twist};
  } else {
    errors.push_back({"", pointer, "needs either \"geometry\" (a blade table) or \"chord\""});
    g.r_over_R = {0.1, 1.0};
    g.c_over_R = {0.05, 0.05};
    g.twist = {0.0, 0.0};
  }
  const double twist75 = Interpolate(g.r_over_R, g.twist, 0.75);
  for (double& t : g.twist) t -= twist75;
  const double inner = std::max(p.root_cutout, g.r_over_R.front() * p.radius);
  p.root_cutout = inner;
  p.elements = aero::MakeBladeElements(g, p.radius, r.at("elements").get<int>(),
                                       aero::ElementSpacing::kEqualArea, inner);
  return p;
}

// Rotor inflow through descent (descent_model, Johnson's constants, VRS monitor); the constants'
// ordering is checked here (each also has its own range in the schema).
void ReadInflow(const json& j, const std::string& pointer, aero::InflowModel& m,
                std::vector<config::ConfigError>& errors) {
  aero::DescentModel& d = m.descent;
  d.kind = j.at("descent_model").get<std::string>() == "momentum" ? aero::DescentModelKind::kMomentum
                                                                  : aero::DescentModelKind::kJohnson2005;
  d.vrs_hysteresis = D(j, "vrs_hysteresis");
  const json& p = j.at("johnson");
  aero::JohnsonVrsParams& c = d.johnson;
  c.z_A = D(p, "z_A");
  c.z_B = D(p, "z_B");
  c.x_C = D(p, "x_C");
  c.z_D = D(p, "z_D");
  c.z_N = D(p, "z_N");
  c.zv_N = D(p, "zv_N");
  c.z_X = D(p, "z_X");
  c.zv_X = D(p, "zv_X");
  c.z_E = D(p, "z_E");
  c.x_M = D(p, "x_M");
  c.kappa = D(p, "kappa");
  c.f = D(p, "f");
  // "inflow.johnson.z_B = -1: must be < z_A = -1.5" -> .../inflow/johnson/z_B: must be < z_A = -1.5, got -1
  for (const std::string& msg : d.Validate()) {
    const std::size_t eq = msg.find(" = "), colon = msg.find(": ", eq);
    const std::size_t from = std::string("inflow.").size();
    std::string field = msg.substr(from, eq - from);
    for (char& ch : field) {
      if (ch == '.') ch = '/';
    }
    errors.push_back({"", pointer + "/" + field,
                      msg.substr(colon + 2) + ", got " + msg.substr(eq + 3, colon - eq - 3)});
  }
}

// Governor PI gains placing the speed loop's poles: J ω̇ = (K_t/R)(V − K_e ω) − Q gives
// ω_n² = K_t k_i / (R J) and 2 ζ ω_n = K_t (K_e + k_p) / (R J).
actuators::GovernorModel Governor(const json& g, const actuators::DcMotorModel& m, double J,
                                  double rate, double voltage_max) {
  const double wn = D(g, "bandwidth");
  const double zeta = D(g, "damping_ratio");
  actuators::GovernorModel gm;
  gm.ki = wn * wn * m.resistance * J / m.kt;
  gm.kp = std::max(0.0, 2 * zeta * wn * m.resistance * J / m.kt - m.ke);
  gm.rate = rate;
  gm.ke_feedforward = m.ke;
  gm.voltage_min = 0.0;
  gm.voltage_max = voltage_max;
  return gm;
}

environment::TerrainComponent TerrainComponentFrom(const json& t, const std::string& pointer) {
  const std::string type = t.at("type").get<std::string>();
  if (type == "dem") {
    environment::DemOptions o;
    o.path = t.at("file").get<std::string>();
    o.band = t.at("band").get<int>();
    if (t.contains("reference")) o.reference_xy = Vec2(t.at("reference"));
    o.interpolation = t.at("interpolation").get<std::string>() == "bicubic" ? environment::DemInterpolation::kBicubic
                                                                             : environment::DemInterpolation::kBilinear;
    o.height_offset = D(t, "height_offset");
    try {
      return environment::DemTerrain{std::make_shared<const environment::DemRaster>(o)};
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      const bool reference = what.find("reference point") != std::string::npos;
      throw config::ConfigErrors({{"", pointer + (reference ? "/reference" : "/file"), what}});
    }
  }
  if (type == "flat") return environment::FlatTerrain{D(t, "elevation")};
  if (type == "plane") {
    return environment::PlaneTerrain{D(t, "elevation"), D(t, "slope"), D(t, "downhill_direction")};
  }
  if (type == "sinusoid") {
    return environment::SinusoidTerrain{D(t, "amplitude"), D(t, "wavelength"), D(t, "direction"),
                                        D(t, "phase")};
  }
  return environment::LoadGridTerrain(t.at("file").get<std::string>());
}

gnc::LoopBandwidth Loop(const json& j) {
  return {D(j, "natural_frequency"), D(j, "damping"), D(j, "integral_ratio")};
}

gnc::Segment SegmentFrom(const json& s, double current_height) {
  gnc::Segment g;
  const std::string type = s.at("type").get<std::string>();
  if (type == "takeoff") {
    g.type = gnc::SegmentType::kTakeoff;
    g.height_agl = D(s, "altitude");
    g.vertical_rate = D(s, "rate");
  } else if (type == "climb") {
    g.type = gnc::SegmentType::kClimbTo;
    g.height_agl = D(s, "altitude");
    g.vertical_rate = D(s, "rate");
  } else if (type == "hover") {
    g.type = gnc::SegmentType::kHover;
    g.duration = D(s, "duration");
  } else if (type == "goto") {
    g.type = gnc::SegmentType::kGoto;
    g.north = D(s, "north");
    g.east = D(s, "east");
    g.height_agl = s.contains("altitude") ? D(s, "altitude") : current_height;
    g.ground_speed = D(s, "speed");
  } else if (type == "yaw") {
    g.type = gnc::SegmentType::kYawTo;
    g.heading = D(s, "heading");
    g.yaw_rate = D(s, "rate");
  } else {
    g.type = gnc::SegmentType::kLand;
    g.vertical_rate = D(s, "rate");
  }
  return g;
}

// Every /logging/signals pattern must name a signal of this vehicle: the signal table is the
// simulator's own (core/sim/sim_signals.h), declared over a workspace of the built model, so a
// misspelt name is refused at its pointer here instead of failing every run of a campaign.
void CheckLogSignals(const sim::SimulationModel& m) {
  sim::RunData data(m);
  output::SignalTable table;
  sim::DeclareSignals(m, data, table);
  std::vector<config::ConfigError> errors;
  const std::vector<std::string>& patterns = m.settings.log_signals;
  for (std::size_t k = 0; k < patterns.size(); ++k) {
    try {
      (void)table.Select({patterns[k]});
    } catch (const std::invalid_argument& e) {
      std::string why = e.what();
      const std::string prefix = "SignalTable::Select: ";
      if (why.rfind(prefix, 0) == 0) why.erase(0, prefix.size());
      errors.push_back({"", fmt::format("/logging/signals/{}", k),
                        why + "; `rotorsweep sim SCENARIO --list-signals` lists them"});
    }
  }
  if (!errors.empty()) throw config::ConfigErrors(std::move(errors));
}

// --- sensors (core/sensors/) ---

sensors::SensorMount MountFrom(const json& j) {
  sensors::SensorMount m;
  m.p_BC_B = Vec3(j.at("position"));
  m.R_BC = math::RotationFromRpy(Vec3(j.at("orientation")));
  return m;
}

// The rate and delay of a sensor at `ptr`, on the controller's ticks; a rate above the controller
// rate cannot be sampled and is refused.
sensors::SensorSchedule ScheduleFrom(const json& j, const std::string& ptr, double controller_rate,
                                     std::vector<config::ConfigError>& errors) {
  const double r = D(j, "rate");
  if (r > controller_rate * (1 + 1e-9)) {
    errors.push_back({"", ptr + "/rate",
                      fmt::format("{:g} Hz is above the controller rate {:g} Hz (/controller/rate): "
                                  "sensors sample on the controller's ticks",
                                  r, controller_rate)});
  }
  return sensors::MakeSchedule(controller_rate, r, D(j, "delay"));
}

sensors::ImuTriadModel TriadFrom(const json& j) {
  sensors::ImuTriadModel t;
  t.white_noise = D(j, "white_noise");
  t.bias_instability = D(j, "bias_instability");
  t.bias_correlation_time = D(j, "bias_correlation_time");
  t.turn_on_bias = Vec3(j.at("turn_on_bias"));
  t.turn_on_bias_sigma = D(j, "turn_on_bias_sigma");
  t.scale_factor = Vec3(j.at("scale_factor"));
  for (int i = 0; i < 6; ++i) t.misalignment[i] = j.at("misalignment").at(i).get<double>();
  t.quantisation = D(j, "quantisation");
  t.range = D(j, "range");
  return t;
}

// fit_all (the EKF's suite): every sensor is fitted whatever its enabled flag, with the defaults
// of the schema when the scenario has no /sensors.
sensors::SensorSuiteModel SensorsFrom(const json& sc, double controller_rate, bool fit_all) {
  sensors::SensorSuiteModel m;
  if (!sc.contains("sensors") && !fit_all) return m;
  std::vector<config::ConfigError> errors;
  json defaults;
  if (!sc.contains("sensors")) {
    config::Document empty;
    empty.value = json::object();
    defaults = config::ValidateOrThrow(*ScenarioSchema().field("sensors"), empty);
  }
  const json& s = sc.contains("sensors") ? sc.at("sensors") : defaults;
  auto fitted = [fit_all](const json& j) { return fit_all || j.at("enabled").get<bool>(); };
  if (const json& j = s.at("imu"); fitted(j)) {
    sensors::ImuModel& imu = m.imu.emplace();
    imu.mount = MountFrom(j.at("mount"));
    imu.schedule = ScheduleFrom(j, "/sensors/imu", controller_rate, errors);
    imu.gyro = TriadFrom(j.at("gyro"));
    imu.accel = TriadFrom(j.at("accelerometer"));
  }
  if (const json& j = s.at("rangefinder"); fitted(j)) {
    sensors::RangefinderModel& rf = m.rangefinder.emplace();
    rf.mount = MountFrom(j.at("mount"));
    rf.schedule = ScheduleFrom(j, "/sensors/rangefinder", controller_rate, errors);
    rf.noise = D(j, "noise");
    rf.noise_fraction = D(j, "noise_fraction");
    rf.min_range = D(j, "min_range");
    rf.max_range = D(j, "max_range");
    rf.max_incidence = D(j, "max_incidence");
    rf.dropout_probability = D(j, "dropout_probability");
    rf.ray_step = D(j, "ray_step");
    if (rf.max_range <= rf.min_range) {
      errors.push_back({"", "/sensors/rangefinder/max_range",
                        fmt::format("{:g} m must be > min_range {:g} m", rf.max_range, rf.min_range)});
    }
  }
  if (const json& j = s.at("inclinometer"); fitted(j)) {
    sensors::InclinometerModel& in = m.inclinometer.emplace();
    in.mount = MountFrom(j.at("mount"));
    in.schedule = ScheduleFrom(j, "/sensors/inclinometer", controller_rate, errors);
    in.noise = D(j, "noise");
    in.bias = Vec2(j.at("bias"));
    in.resolution = D(j, "resolution");
    in.preflight_only = j.at("preflight_only").get<bool>();
  }
  if (const json& j = s.at("camera"); fitted(j)) {
    sensors::CameraVelocimetryModel& c = m.camera.emplace();
    c.mount = MountFrom(j.at("mount"));
    c.schedule = ScheduleFrom(j, "/sensors/camera", controller_rate, errors);
    c.focal_length = D(j, "focal_length");
    c.field_of_view = D(j, "field_of_view");
    c.feature_count = j.at("feature_count").get<int>();
    c.min_features = j.at("min_features").get<int>();
    c.pixel_noise = D(j, "pixel_noise");
    c.frame_drop_probability = D(j, "frame_drop_probability");
    c.timestamp_jitter = D(j, "timestamp_jitter");
    c.max_range = D(j, "max_range");
    c.ray_step = D(j, "ray_step");
    const json& f = j.at("fault");
    c.fault.enabled = f.at("enabled").get<bool>();
    c.fault.time = D(f, "time");
    c.fault.shift_frames = f.at("shift_frames").get<int>();
    if (c.min_features > c.feature_count) {
      errors.push_back({"", "/sensors/camera/min_features",
                        fmt::format("{} must be <= feature_count {}", c.min_features, c.feature_count)});
    }
  }
  if (!errors.empty()) throw config::ConfigErrors(std::move(errors));
  return m;
}

gnc::EkfMount EkfMountOf(const sensors::SensorMount& m) {
  gnc::EkfMount e;
  e.R_BX = m.R_BC;
  e.p_BX_B = m.p_BC_B;
  return e;
}

gnc::EkfImuNoise EkfNoiseOf(const sensors::ImuTriadModel& t) {
  gnc::EkfImuNoise n;
  n.white_noise = t.white_noise;
  const double sigma_gm = t.GaussMarkovSigma();
  n.bias_random_walk = std::sqrt(2.0 * sigma_gm * sigma_gm / t.bias_correlation_time);
  n.initial_bias_sigma = std::hypot(t.turn_on_bias_sigma, sigma_gm);
  n.initial_bias = t.turn_on_bias;
  return n;
}

// The EKF of /navigation/model = "ekf" from the fitted sensors (SensorsFrom with fit_all): the
// filter assumes the sensors' own noise figures (core/gnc/ekf.h).
gnc::EkfModel EkfFrom(const sim::SimulationModel& m, const json& j) {
  const sensors::SensorSuiteModel& s = m.sensors;
  gnc::EkfModel e;
  e.imu = EkfMountOf(s.imu->mount);
  e.rangefinder = EkfMountOf(s.rangefinder->mount);
  e.camera = EkfMountOf(s.camera->mount);
  e.inclinometer = EkfMountOf(s.inclinometer->mount);
  e.gyro = EkfNoiseOf(s.imu->gyro);
  e.accel = EkfNoiseOf(s.imu->accel);
  e.g_W = environment::CalcGravity_W(m.gravity);
  e.ground_height = environment::CalcTerrainHeight(*m.terrain, m.initial_NE[0], m.initial_NE[1]);
  e.gear_height = m.gear_height;
  // A noiseless sensor is assumed to have a floor the filter can divide by.
  e.range_noise = std::max(s.rangefinder->noise, 1e-4);
  e.range_noise_fraction = s.rangefinder->noise_fraction;
  e.min_boresight_cos = std::cos(D(j, "max_range_tilt"));
  e.camera_pixel_noise = std::max(s.camera->pixel_noise, 1e-3);
  e.camera_focal_length = s.camera->focal_length;
  e.inclinometer_noise = std::max(s.inclinometer->noise, 1e-6);
  e.inclinometer_resolution = s.inclinometer->resolution;
  e.initial_position_sigma = D(j, "initial_position_sigma");
  e.initial_velocity_sigma = D(j, "initial_velocity_sigma");
  e.initial_heading_sigma = D(j, "initial_heading_sigma");
  e.initial_tilt_sigma = D(j, "initial_tilt_sigma");
  return e;
}

}  // namespace


environment::TerrainModel BuildTerrain(const json& terrain) {
  if (terrain.at("type").get<std::string>() != "sum") return environment::TerrainModel(TerrainComponentFrom(terrain, "/environment/terrain"));
  std::vector<environment::TerrainComponent> parts;
  for (std::size_t k = 0; k < terrain.at("components").size(); ++k)
    parts.push_back(TerrainComponentFrom(terrain.at("components")[k],
                                         "/environment/terrain/components/" + std::to_string(k)));
  return environment::TerrainModel(std::move(parts));
}

sim::SimulationModel BuildSimulationModel(const json& sc) {
  std::vector<config::ConfigError> errors;
  sim::SimulationModel m;
  m.description = sc.at("description").get<std::string>();
  m.seed = sc.at("seed").get<std::uint64_t>();
  m.run_id = sc.at("run_id").get<std::uint64_t>();

  const json& sim = sc.at("simulation");
  const json& ctrl = sc.at("controller");
  const double rate = D(ctrl, "rate");
  m.settings.controller_rate = rate;
  m.settings.final_time = D(sim, "final_time");
  m.settings.rotor_mode = sim.at("rotor_mode").get<std::string>() == "blade_resolved"
                              ? sim::RotorMode::kBladeResolved
                              : sim::RotorMode::kAzimuthAveraged;
  m.settings.integrator.kind = sim::ParseIntegratorKind(sim.at("integrator").get<std::string>());
  m.settings.integrator.rel_tol = D(sim, "rel_tol");
  m.settings.integrator.abs_tol = D(sim, "abs_tol");
  m.settings.azimuth_step = D(sim, "azimuth_step");
  m.settings.settle_time = D(sim, "settle_time");
  m.settings.max_tilt = D(sim, "max_tilt");
  m.settings.max_speed = D(sim, "max_speed");
  m.settings.max_height = D(sim, "max_height");
  const json& logging = sc.at("logging");
  m.settings.log_every_ticks =
      std::max(1, static_cast<int>(std::lround(rate / D(logging, "rate"))));
  m.settings.log_signals = logging.at("signals").get<std::vector<std::string>>();
  {
    // A flight the simulator cannot hold: refused here, at its pointer, not as a failed run
    // (1e30 s overflowed the log capacity and failed every run of a campaign).
    constexpr double kMaxTicks = 1e10, kMaxLogRows = 1e7;
    const double ticks = m.settings.final_time * rate;
    const double rows = ticks / m.settings.log_every_ticks;
    if (!(ticks <= kMaxTicks)) {
      errors.push_back({"", "/simulation/final_time",
                        fmt::format("{:g} s at the {:g} Hz controller is {:.3g} ticks: at most {:.0e}", m.settings.final_time,
                                    rate, ticks, kMaxTicks)});
    } else if (!(rows <= kMaxLogRows)) {
      errors.push_back({"", "/simulation/final_time",
                        fmt::format("{:g} s logged at {:g} Hz is {:.3g} rows: at most {:.0e} (lower /logging/rate "
                                    "or the final time)",
                                    m.settings.final_time, rate / m.settings.log_every_ticks, rows, kMaxLogRows)});
    }
  }

  // --- vehicle: bodies ---
  const json& veh = sc.at("vehicle");
  const json& fus = veh.at("fuselage");
  std::vector<multibody::BodySpec> bodies;
  {
    multibody::BodySpec b;
    b.name = "fuselage";
    b.parent = -1;
    b.joint = multibody::JointType::kFree;
    b.mass = D(fus, "mass");
    b.p_BBcm = Vec3(fus.at("center_of_mass"));
    const Eigen::Vector3d I = Vec3(fus.at("inertia"));
    const Eigen::Vector3d P = Vec3(fus.at("products_of_inertia"));  // Ixy, Ixz, Iyz = ∫xy dm ...
    b.I_Bcm_B << I.x(), -P.x(), -P.y(), -P.x(), I.y(), -P.z(), -P.y(), -P.z(), I.z();
    bodies.push_back(b);
  }
  m.fuselage_drag.cd_area = D(fus, "drag_area");

  // Battery (before the rotors: the governors' voltage limit is d_max times its full voltage).
  {
    const json& bat = veh.at("battery");
    actuators::BatteryModel& b = m.battery;
    b.cells_in_series = bat.at("cells_in_series").get<int>();
    b.cells_in_parallel = bat.at("cells_in_parallel").get<int>();
    b.cell_capacity = D(bat, "cell_capacity");
    b.cell_resistance = D(bat, "cell_resistance");
    const json& ocv = bat.at("open_circuit_voltage");
    b.soc_points = ocv.at("soc").get<std::vector<double>>();
    b.cell_voltage = ocv.at("voltage").get<std::vector<double>>();
    b.initial_soc = D(bat, "initial_soc");
    b.min_soc = D(bat, "min_soc");
    b.auxiliary_power = D(bat, "auxiliary_power");
    const std::string bp = "/vehicle/battery";
    bool table_ok = true;
    if (b.soc_points.size() != b.cell_voltage.size()) {
      errors.push_back({"", bp + "/open_circuit_voltage/voltage",
                        fmt::format("needs one voltage per state of charge ({}), got {}",
                                    b.soc_points.size(), b.cell_voltage.size())});
      table_ok = false;
    }
    if (b.soc_points.front() != 0.0 || b.soc_points.back() != 1.0) {
      errors.push_back({"", bp + "/open_circuit_voltage/soc",
                        fmt::format("must run from 0 to 1, got {} … {}", b.soc_points.front(),
                                    b.soc_points.back())});
      table_ok = false;
    }
    for (std::size_t k = 1; k < b.soc_points.size(); ++k) {
      if (!(b.soc_points[k] > b.soc_points[k - 1])) {
        errors.push_back({"", fmt::format("{}/open_circuit_voltage/soc/{}", bp, k),
                          fmt::format("must increase, got {} after {}", b.soc_points[k],
                                      b.soc_points[k - 1])});
        table_ok = false;
      }
    }
    if (!(b.min_soc < b.initial_soc)) {
      errors.push_back({"", bp + "/min_soc",
                        fmt::format("must be < initial_soc ({}), got {}", b.initial_soc, b.min_soc)});
      table_ok = false;
    }
    if (table_ok) {
      m.battery_energy = bat.contains("energy") ? D(bat, "energy") : actuators::CalcUsableEnergy(b);
      m.battery_max_voltage = actuators::CalcOpenCircuitVoltage(b, 1.0);
    } else {
      m.battery_energy = 1.0;  // never used: the collected errors are thrown at the end of the build
      m.battery_max_voltage = 1.0;
    }
  }

  AirfoilCache airfoils;
  const json& rotors = veh.at("rotors");
  const int azimuth_stations = sim.at("azimuth_stations").get<int>();
  double max_speed = 0;
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const json& r = rotors[i];
    const std::string pointer = fmt::format("/vehicle/rotors/{}", i);
    sim::RotorComponent rc;
    rc.name = r.at("name").get<std::string>();
    if (rc.name.empty()) rc.name = fmt::format("rotor{}", i);
    // The name becomes part of signal, event and metric names (and HDF5 paths): letters, digits,
    // '_' and '-' only, and unique among the rotors.
    if (rc.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
        std::string::npos) {
      errors.push_back({"", pointer + "/name",
                        fmt::format("\"{}\": only letters, digits, '_' and '-' (it names signals and metrics)", rc.name)});
    }
    for (std::size_t j = 0; j < m.rotors.size(); ++j) {
      if (m.rotors[j].name == rc.name) {
        errors.push_back({"", pointer + "/name",
                          fmt::format("\"{}\" is already the name of /vehicle/rotors/{}", rc.name, j)});
      }
    }
    rc.p_BH = Vec3(r.at("position"));
    const Eigen::Vector3d axis = Vec3(r.at("shaft_axis"));
    if (axis.norm() < 1e-9) errors.push_back({"", pointer + "/shaft_axis", "must not be zero"});
    rc.R_BS = ShaftFrame(axis.norm() < 1e-9 ? Eigen::Vector3d::UnitZ() : axis);
    rc.spin_sign = r.at("spin").get<std::string>() == "ccw" ? 1 : -1;
    rc.aero.emplace(RotorAero(r, pointer, azimuth_stations, airfoils, errors));
    ReadInflow(r.at("inflow"), pointer + "/inflow", rc.inflow, errors);
    rc.nominal_speed = D(r, "speed");
    max_speed = std::max(max_speed, rc.nominal_speed);
    const json& pitch = r.at("pitch");
    rc.swashplate = pitch.at("swashplate").get<bool>();
    rc.collective_initial = D(pitch, "collective");
    rc.collective_min = D(pitch, "collective_min");
    rc.collective_max = D(pitch, "collective_max");
    rc.cyclic_max = D(pitch, "cyclic_max");
    if (rc.collective_min >= rc.collective_max) {
      errors.push_back({"", pointer + "/pitch/collective_min", "must be < collective_max"});
    }
    const json& servo = r.at("servo");
    rc.servo.natural_frequency = D(servo, "natural_frequency");
    rc.servo.damping_ratio = D(servo, "damping_ratio");
    rc.servo.slew_rate = D(servo, "slew_rate");
    // The pure lag in whole controller ticks (the command is released at a tick); a lag that is
    // not a whole number of ticks is rounded to the nearest and the rounding is kept for the
    // simulator's servo_lag_rounded warning (e.g. 4 ms at a 100 Hz controller: 0 ticks).
    const double lag = D(servo, "lag");
    rc.servo.lag_ticks = static_cast<int>(std::lround(lag * rate));
    rc.servo_lag_requested = lag;
    const json& motor = r.at("motor");
    rc.motor.resistance = D(motor, "resistance");
    rc.motor.inductance = D(motor, "inductance");
    rc.motor.ke = D(motor, "back_emf_constant");
    rc.motor.kt = D(motor, "torque_constant");
    rc.motor.no_load_current = D(motor, "no_load_current");
    rc.motor.no_load_current_slope = D(motor, "no_load_current_slope");
    rc.friction_torque = D(motor, "friction_torque");
    rc.max_current = motor.contains("max_current") ? D(motor, "max_current")
                                                   : std::numeric_limits<double>::infinity();
    const json& esc = r.at("esc");
    rc.esc.max_duty = D(esc, "max_duty");
    rc.esc.resistance = D(esc, "resistance");
    rc.esc.switching_frequency = D(esc, "switching_frequency");
    rc.esc.switching_time = D(esc, "switching_time");
    rc.esc.quiescent_power = D(esc, "quiescent_power");
    rc.esc.regenerative = esc.at("regenerative").get<bool>();
    if (rc.esc.switching_frequency * rc.esc.switching_time > 1.0) {
      errors.push_back({"", pointer + "/esc/switching_time",
                        fmt::format("switching_frequency × switching_time must be <= 1, got {}",
                                    rc.esc.switching_frequency * rc.esc.switching_time)});
    }
    rc.governor = Governor(r.at("governor"), rc.motor, D(r, "spin_inertia"), rate,
                           rc.esc.max_duty * m.battery_max_voltage);

    multibody::BodySpec hub;
    hub.name = rc.name;
    hub.parent = 0;
    hub.joint = multibody::JointType::kRevolute;
    hub.p_PJ = rc.p_BH;
    hub.R_PJ = rc.R_BS;
    hub.axis_J = Eigen::Vector3d(0, 0, rc.spin_sign > 0 ? -1.0 : 1.0);  // spin direction in S
    hub.mass = D(r, "hub_mass");
    const double It = D(r, "transverse_inertia"), Is = D(r, "spin_inertia");
    hub.I_Bcm_B = Eigen::Vector3d(It, It, Is).asDiagonal();
    if (Is > 2 * It) {
      errors.push_back({"", pointer + "/spin_inertia",
                        fmt::format("must be <= 2 × transverse_inertia (triangle inequality), got "
                                    "{} kg m^2 > 2 × {} kg m^2",
                                    Is, It)});
      hub.I_Bcm_B(2, 2) = 2 * It;
    }
    rc.body = static_cast<int>(bodies.size());
    std::vector<multibody::BodySpec> blades;
    const json& hinge = r.at("flap_hinge");
    if (hinge.at("enabled").get<bool>()) {
      const std::string hp = pointer + "/flap_hinge";
      const double R = D(r, "radius");
      const double e = D(hinge, "offset");
      const double lifting_root = rc.aero->params().root_cutout;
      if (!hinge.contains("blade_mass")) {
        errors.push_back({"", hp + "/blade_mass", "is required when the flap hinge is enabled"});
      } else if (e > lifting_root + 1e-12) {
        errors.push_back({"", hp + "/offset",
                          fmt::format("{} m: must not exceed the inner end of the lifting blade "
                                      "({} m, root_cutout or the geometry table's first station): "
                                      "blade elements inboard of the hinge cannot flap with it",
                                      e, lifting_root)});
      } else {
        sim::FlapHingeSpec fs = sim::UniformBladeHinge(R, e, D(hinge, "blade_mass"));
        if (hinge.contains("blade_center_of_mass")) fs.blade_cm = D(hinge, "blade_center_of_mass");
        if (hinge.contains("blade_inertia")) fs.blade_inertia = D(hinge, "blade_inertia");
        fs.stiffness = D(hinge, "stiffness");
        fs.damping = D(hinge, "damping");
        fs.precone = D(hinge, "precone");
        try {
          blades = sim::MakeBladeBodies(rc.name, rc.body, rc.aero->n_blades(), rc.spin_sign, fs);
          rc.flap = fs;
        } catch (const std::invalid_argument& ex) {
          errors.push_back({"", hp, ex.what()});
        }
      }
      if (!blades.empty()) {
        // hub_mass, spin_inertia and transverse_inertia are the totals of hub and blades: the hub
        // body keeps what the blades (at their rest angle) do not carry. The axisymmetric mean of
        // the blades' in-plane moments is subtracted from the transverse inertia.
        const Eigen::Matrix3d J = sim::BladesInertiaAboutHub_H(blades);
        const double m_blades = static_cast<double>(blades.size()) * blades[0].mass;
        const double hub_m = hub.mass - m_blades;
        const double hub_It = It - 0.5 * (J(0, 0) + J(1, 1));
        const double hub_Is = Is - J(2, 2);
        if (!(hub_m > 0)) {
          errors.push_back({"", pointer + "/hub_mass",
                            fmt::format("{} kg (hub and blades) must exceed the blades' {} × {} kg = "
                                        "{} kg (flap_hinge/blade_mass)",
                                        hub.mass, blades.size(), blades[0].mass, m_blades)});
        } else if (!(hub_Is > 0) || !(hub_It > 0) || hub_Is > 2 * hub_It * (1 + 1e-9)) {
          // Smallest totals that leave the hub body a valid (triangle-inequality) inertia.
          const double It_min = 0.5 * (J(0, 0) + J(1, 1)) + 0.5 * std::max(hub_Is, 0.0);
          errors.push_back(
              {"", pointer + "/spin_inertia",
               fmt::format("spin_inertia {:.4g} kg m^2 and transverse_inertia {:.4g} kg m^2 (hub "
                           "and blades) leave the hub body {:.4g} and {:.4g} kg m^2 after the blades' "
                           "{:.4g} and {:.4g} kg m^2 (flap_hinge blade_mass, blade_inertia, offset, "
                           "precone): both must stay > 0 with spin <= 2 × transverse{}",
                           Is, It, hub_Is, hub_It, J(2, 2), 0.5 * (J(0, 0) + J(1, 1)),
                           hub_Is > 0 ? fmt::format(" (raise transverse_inertia to >= {:.4g} kg m^2)", It_min)
                                      : std::string(" (raise spin_inertia or lower the blades' share)"))});
        } else {
          hub.mass = hub_m;
          hub.I_Bcm_B = Eigen::Vector3d(hub_It, hub_It, hub_Is).asDiagonal();
        }
      }
    }
    bodies.push_back(hub);
    for (multibody::BodySpec& b : blades) {
      rc.blade_bodies.push_back(static_cast<int>(bodies.size()));
      bodies.push_back(b);
    }
    m.rotors.push_back(std::move(rc));
  }

  // Interference pairs.
  const json& inter = veh.at("interference");
  for (std::size_t k = 0; k < inter.size(); ++k) {
    const json& p = inter[k];
    const std::string pointer = fmt::format("/vehicle/interference/{}", k);
    // 64-bit reads: a huge index must be refused, not narrowed to a negative int (fuzz test)
    const std::int64_t src = p.at("source").get<std::int64_t>(), tgt = p.at("target").get<std::int64_t>();
    const std::int64_t n = static_cast<std::int64_t>(m.rotors.size());
    if (src >= n) errors.push_back({"", pointer + "/source", fmt::format("must be < {} (the number of rotors), got {}", n, src)});
    if (tgt >= n) errors.push_back({"", pointer + "/target", fmt::format("must be < {} (the number of rotors), got {}", n, tgt)});
    if (src == tgt) errors.push_back({"", pointer + "/target", "must differ from source"});
    if (src >= n || tgt >= n || src == tgt) continue;
    sim::RotorComponent::Interference in;
    in.source = static_cast<int>(src);
    const sim::RotorComponent& s = m.rotors[static_cast<std::size_t>(src)];
    sim::RotorComponent& t = m.rotors[static_cast<std::size_t>(tgt)];
    // offset of the target along the source's wake (down the source's shaft, +z_S)
    const double offset = (t.p_BH - s.p_BH).dot(s.R_BS.col(2));
    const double contraction = p.contains("wake_contraction") ? D(p, "wake_contraction")
                                                               : std::numeric_limits<double>::quiet_NaN();
    if (p.contains("wake_contraction") && !(offset > 0)) {
      errors.push_back({"", pointer + "/wake_contraction",
                        fmt::format("applies to a target downstream of the source, but rotor {} sits "
                                    "{:.3g} m upstream of rotor {}", tgt, -offset, src)});
      continue;
    }
    in.model = aero::MakeInterferenceModel(D(p, "fraction"), offset, s.aero->radius(), contraction);
    if (in.model.delta > 0) {
      if (in.model.downstream()) {
        t.wake_radius = std::max(t.wake_radius, in.model.contraction * s.aero->radius());
      }
      t.interference.push_back(in);
    }
  }
  for (sim::RotorComponent& r : m.rotors) {
    if (r.wake_radius > 0) r.wake_area_fraction = aero::InnerRegionAreaFraction(*r.aero, r.wake_radius);
  }

  // Legs and feet.
  const json& legs = veh.at("legs");
  double gear = 0;
  for (std::size_t k = 0; k < legs.size(); ++k) {
    const json& l = legs[k];
    const Eigen::Vector3d foot = Vec3(l.at("foot"));
    gear = std::max(gear, foot.z());
    if (l.at("hinged").get<bool>()) {
      const Eigen::Vector3d hinge = Vec3(l.at("hinge_position"));
      Eigen::Vector3d axis = Vec3(l.at("hinge_axis"));
      if (axis.norm() < 1e-9) {
        errors.push_back({"", fmt::format("/vehicle/legs/{}/hinge_axis", k), "must not be zero"});
        axis = Eigen::Vector3d::UnitX();
      }
      multibody::BodySpec b;
      b.name = fmt::format("leg{}", k);
      b.parent = 0;
      b.joint = multibody::JointType::kRevolute;
      b.p_PJ = hinge;
      b.axis_J = axis.normalized();
      b.mass = D(l, "mass");
      const Eigen::Vector3d rod = foot - hinge;
      b.p_BBcm = 0.5 * rod;
      // Slender rod about its centre, plus a small polar term so the tensor is positive definite.
      const double L2 = rod.squaredNorm();
      const Eigen::Vector3d e = rod.norm() > 1e-9 ? Eigen::Vector3d(rod.normalized()) : Eigen::Vector3d::UnitZ();
      b.I_Bcm_B = b.mass * L2 / 12.0 * (Eigen::Matrix3d::Identity() - e * e.transpose()) +
                  b.mass * 1e-4 * Eigen::Matrix3d::Identity();
      b.spring_k = D(l, "stiffness");
      b.damping_c = D(l, "damping");
      m.feet.push_back({static_cast<int>(bodies.size()), rod});
      bodies.push_back(b);
    } else {
      m.feet.push_back({0, foot});
    }
  }
  m.gear_height = gear;

  const json& contact = veh.at("contact");
  m.contact.k = D(contact, "stiffness");
  m.contact.c = D(contact, "damping");
  m.contact.mu = D(contact, "friction");
  m.contact.v_reg = D(contact, "slip_velocity");

  if (m.settings.rotor_mode == sim::RotorMode::kAzimuthAveraged) {
    for (std::size_t i = 0; i < m.rotors.size(); ++i) {
      if (rotors[i].at("flap_hinge").at("enabled").get<bool>()) {
        errors.push_back({"", "/simulation/rotor_mode",
                          fmt::format("azimuth_averaged cannot fly {} with flap hinges (/vehicle/rotors/{}"
                                      "/flap_hinge): flapping blades respond to the once-per-revolution "
                                      "loads the averaged mode removes; use blade_resolved",
                                      m.rotors[i].name, i)});
        break;
      }
    }
  }
  if (!errors.empty()) throw config::ConfigErrors(errors);

  m.multibody.emplace(bodies);
  for (sim::RotorComponent& rc : m.rotors) {
    rc.q_index = m.multibody->q_start(rc.body);
    rc.v_index = m.multibody->v_start(rc.body);
    for (int b : rc.blade_bodies) {
      rc.flap_q_index.push_back(m.multibody->q_start(b));
      rc.flap_v_index.push_back(m.multibody->v_start(b));
    }
  }

  // Totals at the neutral configuration: mass, centre of mass and inertia about it, in B.
  {
    multibody::MultibodyData d(*m.multibody);
    const Eigen::VectorXd q = m.multibody->NeutralQ();
    multibody::CalcPositionKinematics(*m.multibody, q, d);
    m.total_mass = m.multibody->total_mass();
    m.p_BBcm_total = multibody::CalcCenterOfMass_W(*m.multibody, d);
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (int b = 0; b < m.multibody->num_bodies(); ++b) {
      const auto& spec = m.multibody->body(b);
      const Eigen::Matrix3d& R = d.X_WB[b].R;
      const Eigen::Vector3d r = d.X_WB[b] * spec.p_BBcm - m.p_BBcm_total;
      I += R * spec.I_Bcm_B * R.transpose() +
           spec.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    }
    m.inertia_total_B = I;

    // The largest stable rk4 step while standing on the feet (the contact's fast modes).
    sim::ContactStepInputs cs;
    cs.mass = m.total_mass;
    cs.inertia = I;
    for (const sim::FootComponent& f : m.feet) cs.feet.push_back(d.X_WB[f.body] * f.p_BF - m.p_BBcm_total);
    cs.stiffness = m.contact.k;
    cs.damping = m.contact.c;
    cs.friction = m.contact.mu;
    cs.slip_velocity = m.contact.v_reg;
    cs.gravity = D(sc.at("environment"), "gravity");
    m.settings.contact_max_step = sim::StableRk4ContactStep(cs);
    m.settings.contact_reference_load =
        cs.feet.empty() ? 0.0 : cs.mass * cs.gravity / static_cast<double>(cs.feet.size());
  }

  // Step sizes: blade-resolved rk4 steps by azimuth travel at the highest rotor speed and, with
  // flap hinges, no longer than 0.5 / ω_β (ω_β = ν_β Ω the rotating flap frequency: RK4 then
  // loses < 2e-4 of the flap amplitude per step).
  const bool rk4_blades = m.settings.rotor_mode == sim::RotorMode::kBladeResolved &&
                          m.settings.integrator.kind == sim::IntegratorKind::kRk4;
  m.settings.integrator.max_step =
      rk4_blades ? m.settings.azimuth_step / std::max(max_speed, 1.0) : D(sim, "step");
  for (const sim::RotorComponent& rc : m.rotors) {
    if (!rc.flap_hinged()) continue;
    const double w_beta = rc.nominal_speed * std::sqrt(sim::FlapFrequencyRatioSquared(rc.flap, rc.nominal_speed));
    if (rk4_blades) m.settings.integrator.max_step = std::min(m.settings.integrator.max_step, 0.5 / w_beta);
  }

  // --- environment ---
  const json& env = sc.at("environment");
  m.gravity.g = D(env, "gravity");
  const json& atm = env.at("atmosphere");
  environment::GasProperties gas;
  gas.gamma = D(atm, "gamma");
  gas.gas_constant = D(atm, "gas_constant");
  const std::string atype = atm.at("type").get<std::string>();
  if (atype == "constant") {
    m.atmosphere.emplace(environment::ConstantAtmosphere{D(atm, "density"), D(atm, "temperature")}, gas);
  } else if (atype == "exponential") {
    m.atmosphere.emplace(environment::ExponentialAtmosphere{D(atm, "density"), D(atm, "scale_height"),
                                                            D(atm, "temperature")},
                         gas);
  } else if (atype == "table") {
    const std::string file = atm.at("file").get<std::string>();
    const environment::AtmosphereTableFile t = environment::LoadAtmosphereTableCsv(file);
    m.atmosphere.emplace(environment::TableAtmosphere{t.height, t.density, t.temperature, t.pressure},
                         gas);
    if (!t.wind_north.empty()) m.wind.profile = {t.height, t.wind_north, t.wind_east};
  } else {
    m.atmosphere.emplace(environment::GlennMarsAtmosphere{}, gas);
  }
  const json& wind = env.at("wind");
  const json& bl = wind.at("boundary_layer");
  const double wind_speed = D(wind, "speed");
  const double wind_dir = D(wind, "direction");
  if (bl.at("enabled").get<bool>()) {
    m.wind.boundary_layer.enabled = true;
    m.wind.boundary_layer.roughness_length = D(bl, "roughness_length");
    m.wind.boundary_layer.friction_velocity =
        environment::CalcFrictionVelocity(wind_speed, D(bl, "reference_height"), D(bl, "roughness_length"));
    m.wind.boundary_layer.direction_from = wind_dir;
  } else {
    m.wind.steady_W = environment::MakeSteadyWind_W(wind_speed, wind_dir);
  }
  m.wind.steady_W.z() += D(wind, "vertical");
  for (const json& g : wind.at("gusts")) {
    m.wind.gusts.push_back({D(g, "start"), D(g, "duration"), Vec3(g.at("amplitude"))});
  }
  const json& turb = wind.at("turbulence");
  m.wind.turbulence.enabled = turb.at("enabled").get<bool>();
  m.wind.turbulence.sigma_w = D(turb, "sigma_w");
  if (turb.contains("sigma_u")) m.wind.turbulence.sigma_u = D(turb, "sigma_u");
  if (turb.contains("sigma_v")) m.wind.turbulence.sigma_v = D(turb, "sigma_v");
  if (turb.contains("length_u")) m.wind.turbulence.length_u = D(turb, "length_u");
  if (turb.contains("length_v")) m.wind.turbulence.length_v = D(turb, "length_v");
  if (turb.contains("length_w")) m.wind.turbulence.length_w = D(turb, "length_w");
  m.wind.turbulence.min_airspeed = D(turb, "min_airspeed");
  m.wind.turbulence.min_height = D(turb, "min_height");
  m.wind.turbulence.rate = D(turb, "rate");
  m.settings.turbulence_every_ticks =
      std::max(1, static_cast<int>(std::lround(rate / m.wind.turbulence.rate)));
  m.wind.turbulence.rate = rate / m.settings.turbulence_every_ticks;
  m.wind.Validate();

  m.terrain.emplace(BuildTerrain(env.at("terrain")));
  // A table is clamped outside its heights: refuse one that does not contain the start point's
  // ground, so a flight never starts on the clamped values unnoticed.
  if (const auto* table = std::get_if<environment::TableAtmosphere>(&m.atmosphere->profile())) {
    const json& init0 = sc.at("initial");
    const double ground = environment::CalcTerrainHeight(*m.terrain, D(init0, "north"), D(init0, "east"));
    if (ground < table->height.front() || ground > table->height.back()) {
      throw config::ConfigErrors({{"", "/environment/atmosphere/file",
                                   fmt::format("{} covers heights {:g} m to {:g} m above the datum; "
                                               "the ground under the start point is at {:g} m "
                                               "(values are clamped outside the table: extend it)",
                                               atm.at("file").get<std::string>(), table->height.front(),
                                               table->height.back(), ground)}});
    }
  }

  // --- initial state, flight plan, controller, navigation ---
  const json& init = sc.at("initial");
  m.initial_NE = Eigen::Vector2d(D(init, "north"), D(init, "east"));
  m.initial_heading = D(init, "heading");
  const json& plan = sc.at("flight_plan");
  m.target_NE = plan.contains("target") ? Vec2(plan.at("target")) : m.initial_NE;
  double height = 0;
  for (const json& s : plan.at("segments")) {
    gnc::Segment g = SegmentFrom(s, height);
    if (g.type == gnc::SegmentType::kTakeoff || g.type == gnc::SegmentType::kClimbTo ||
        g.type == gnc::SegmentType::kGoto) {
      height = g.height_agl;
    }
    m.flight_plan.segments.push_back(g);
  }
  const json& guid = sc.at("guidance");
  m.flight_plan.spin_up_time = D(guid, "spin_up_time");
  m.flight_plan.spin_down_time = D(guid, "spin_down_time");
  m.flight_plan.landing_rate = D(guid, "landing_rate");
  m.flight_plan.horizontal_acceleration = D(guid, "horizontal_acceleration");
  m.flight_plan.vertical_acceleration = D(guid, "vertical_acceleration");
  m.flight_plan.position_tolerance = D(guid, "position_tolerance");
  m.flight_plan.altitude_tolerance = D(guid, "altitude_tolerance");
  m.flight_plan.touchdown_speed_threshold = D(guid, "touchdown_speed");
  m.flight_plan.touchdown_persistence = D(guid, "touchdown_persistence");
  const json& fault = sc.at("fault_protection");
  m.flight_plan.fault_protection = fault.at("enabled").get<bool>();
  m.flight_plan.max_height_agl = D(fault, "max_height_above_ground");
  m.flight_plan.max_tilt = D(fault, "max_tilt");
  m.flight_plan.energy_budget = (1.0 - D(fault, "energy_reserve")) * m.battery_energy;
  m.flight_plan.fault_persistence = D(fault, "persistence");
  m.flight_plan.ValidateOrThrow();

  gnc::ControllerOptions& co = m.controller;
  co.mass = m.total_mass;
  co.inertia_diag = m.inertia_total_B.diagonal();
  co.gravity = m.gravity.g;
  co.horizontal = Loop(ctrl.at("horizontal"));
  co.vertical = Loop(ctrl.at("vertical"));
  co.attitude = Loop(ctrl.at("attitude"));
  co.yaw = Loop(ctrl.at("yaw"));
  co.max_tilt = D(ctrl, "max_tilt");
  co.max_horizontal_speed = D(ctrl, "max_horizontal_speed");
  co.max_climb_rate = D(ctrl, "max_climb_rate");
  co.max_descent_rate = D(ctrl, "max_descent_rate");
  co.min_thrust_ratio = D(ctrl, "min_thrust_ratio");
  co.max_thrust_ratio = D(ctrl, "max_thrust_ratio");
  co.max_body_rate = D(ctrl, "max_body_rate");
  co.max_yaw_rate = D(ctrl, "max_yaw_rate");
  co.max_angular_accel = D(ctrl, "max_angular_acceleration");
  co.max_yaw_accel = D(ctrl, "max_yaw_acceleration");

  const json& nav = sc.at("navigation");
  m.navigation_enabled = nav.at("enabled").get<bool>();
  gnc::NavErrorModel& nm = m.navigation;
  {
    // Like the logging and turbulence schedules: the nearest whole number of ticks. When the
    // navigation rate divides the controller rate (50 Hz into 500, 100 or 50 Hz), controllers at
    // different rates see the same updates, hence the same error realisation.
    const double nav_rate = D(nav, "rate");
    const int n = std::max(1, static_cast<int>(std::lround(rate / nav_rate)));
    m.settings.navigation_every_ticks = n;
    m.settings.navigation_period = static_cast<double>(n) / rate;
  }
  if (m.navigation_enabled) {
    nm.position_random_walk = D(nav, "position_random_walk");
    nm.velocity_random_walk = D(nav, "velocity_random_walk");
    nm.velocity_correlation_time = D(nav, "velocity_correlation_time");
    nm.yaw_random_walk = D(nav, "yaw_random_walk");
    nm.initial_position_error_NE = Vec2(nav.at("initial_position_error"));
    nm.initial_velocity_error_NE = Vec2(nav.at("initial_velocity_error"));
    nm.initial_yaw_error = D(nav, "initial_yaw_error");
    nm.altimeter_noise = D(nav, "altimeter_noise");
    nm.vertical_speed_noise = D(nav, "vertical_speed_noise");
  }
  const bool ekf = nav.at("model").get<std::string>() == "ekf";
  m.sensors = SensorsFrom(sc, rate, ekf);
  if (ekf) {
    if (!m.navigation_enabled) {
      throw config::ConfigErrors({{"", "/navigation/enabled",
                                   "must be true with /navigation/model = \"ekf\": a filter's "
                                   "errors cannot be switched off (false means perfect knowledge, "
                                   "the knowledge_error model's)"}});
    }
    m.navigation_model = sim::NavigationModelKind::kEkf;
    m.ekf = EkfFrom(m, nav.at("ekf"));
  }
  CheckLogSignals(m);
  return m;
}

LoadedScenario LoadScenario(const std::vector<std::string>& files,
                            const std::vector<std::string>& sets) {
  const config::Document doc = config::LoadFiles(files, sets);
  LoadedScenario out;
  out.resolved = config::ValidateOrThrow(ScenarioSchema(), doc);
  try {
    out.model = BuildSimulationModel(out.resolved);
  } catch (const config::ConfigErrors& e) {
    // The builder's cross-field checks know the pointer, not the file: name the file that wrote it.
    std::vector<config::ConfigError> errors = e.errors();
    for (config::ConfigError& err : errors) {
      if (err.file.empty() && !err.pointer.empty()) err.file = doc.origins.Lookup(err.pointer);
    }
    throw config::ConfigErrors(std::move(errors));
  }
  return out;
}

}  // namespace rotorsweep::scenario
