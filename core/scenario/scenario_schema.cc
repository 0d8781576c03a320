// The scenario schema. Defaults describe an Ingenuity-class coaxial helicopter on Mars only where
// a value is a property of physics (gravity, gas constants); vehicle values come from templates/.
#include "core/scenario/scenario_schema.h"

#include <cmath>

#include "core/math/constants.h"

namespace rotorsweep::scenario {
namespace {

using namespace rotorsweep::config;

using rotorsweep::math::kPi;
constexpr double kDeg = kPi / 180.0;

Schema Xyz(Dimension dim, const char* what, double x = 0, double y = 0, double z = 0) {
  return Vector(3, dim, what).Default(nlohmann::json::array({x, y, z}));
}

Schema FuselageSchema() {
  return Object(
      "Fuselage: the root body on a free joint. Its frame B is x forward, y right, z down; the "
      "origin is the fuselage reference point (docs/notation.md).",
      {
          {"mass", Number(kMass, "Mass of the fuselage body (avionics, battery, legs unless "
                                 "modelled as bodies)").Greater(0)},
          {"center_of_mass", Xyz(kLength, "Centre of mass in B, p_BBcm_B")},
          {"inertia", Vector(3, kInertia, "Principal moments (Ixx, Iyy, Izz) about the centre "
                                          "of mass, body axes")},
          {"products_of_inertia",
           Xyz(kInertia, "Products of inertia (Ixy, Ixz, Iyz) about the centre of mass")},
          {"drag_area", Number(kArea, "Blunt-body drag C_D·A (direction independent): "
                                      "D = ½ ρ C_D A |V| V").Default(0.03).Min(0)},
      });
}

Schema ServoSchema() {
  return Object(
      "Swashplate servo (seed eq. (1)–(2)): second-order response with slew-rate bound and pure "
      "time lag, one per pitch channel",
      {
          {"natural_frequency", Number(kAngularVelocity, "Natural frequency ω of the servo loop")
                                    .Default(80.0).Greater(0)},
          {"damping_ratio", Number(kDimensionless, "Damping ratio ζ").Default(0.7).Greater(0)},
          {"slew_rate", Number(kAngularVelocity, "Bound L on the blade-pitch rate").Default(
                            100 * kDeg).Greater(0)},
          {"lag", Number(kTime, "Pure time lag of the command (rounded to controller ticks)")
                      .Default(0.004).Min(0)},
      });
}

Schema MotorSchema() {
  return Object(
      "DC motor with back-EMF driving the rotor (docs/physics/actuators.md §2): L di/dt = V − R i "
      "− K_e ω; Q = K_t i − K_t i_0(ω) sgn ω with i_0(ω) = i_00 + i_01 |ω| (core loss)",
      {
          {"resistance", Number(kResistance, "Winding resistance R (copper loss R i²)").Greater(0)},
          {"inductance", Number(kInductance, "Winding inductance L (0: current is algebraic)")
                             .Default(0).Min(0)},
          {"back_emf_constant", Number(kMotorConstant, "Back-EMF constant K_e").Greater(0)},
          {"torque_constant",
           Number(Dimension{1, 2, -2, 0, 0, -1}, "Torque constant K_t (N m/A)").Greater(0)},
          {"no_load_current", Number(kCurrent, "No-load current i_00 extrapolated to zero speed "
                                               "(hysteresis loss, ∝ ω)").Default(0).Min(0)},
          {"no_load_current_slope",
           Number(kCurrent * kTime / kAngle, "Growth i_01 of the no-load current with speed "
                                             "(eddy-current loss, ∝ ω²)").Default(0).Min(0)},
          {"friction_torque", Number(kTorque, "Constant bearing friction torque").Default(0)
                                  .Min(0)},
          {"max_current", Number(kCurrent, "Current limit of the motor controller (ESC): the "
                                           "voltage is held within K_e ω ± R i_max; absent: none")
                              .Optional().Greater(0)},
      });
}

Schema EscSchema() {
  return Object(
      "Motor controller (ESC) between the battery bus and the motor (docs/physics/actuators.md "
      "§3): V_m = clamp(V_cmd, ±d_max V_bus); it draws V_m i + R_on i² + ½ V_bus |i| f_s t_c + P_q. "
      "The defaults are an ideal controller.",
      {
          {"max_duty", Number(kDimensionless, "Largest duty cycle d_max").Default(1.0).Greater(0)
                           .Max(1)},
          {"resistance", Number(kResistance, "Conduction resistance R_on in the motor current's "
                                             "path (2 R_DS(on) of a three-phase bridge plus wiring)")
                             .Default(0).Min(0)},
          {"switching_frequency", Number(kFrequency, "PWM switching frequency f_s").Default(0)
                                      .Min(0)},
          {"switching_time", Number(kTime, "Switching transition time per cycle t_c = t_on + "
                                           "t_off").Default(0).Min(0)},
          {"quiescent_power", Number(kPower, "Quiescent power P_q (gate drive, logic, sensing)")
                                  .Default(0).Min(0)},
          {"regenerative", Bool("Braking power returns to the battery (otherwise it is "
                                "dissipated in the bridge)").Default(false)},
      });
}

Schema GovernorSchema() {
  return Object("Rotor-speed governor: discrete PI on rotor speed with back-EMF feed-forward",
                {
                    {"bandwidth", Number(kAngularVelocity, "Closed-loop speed bandwidth")
                                      .Default(30.0).Greater(0)},
                    {"damping_ratio", Number(kDimensionless, "Damping ratio of the speed loop")
                                          .Default(1.0).Greater(0)},
                });
}

Schema PitchSchema() {
  return Object(
      "Blade pitch control. With a swashplate the controller commands collective and both "
      "cyclics; a fixed-pitch rotor (multirotor) is controlled by its speed only.",
      {
          {"swashplate", Bool("Collective and cyclic pitch are controlled").Default(true)},
          {"collective", Number(kAngle, "Collective at start (swashplate) or the fixed pitch, "
                                        "at 0.75 R including twist offsets")
                             .Default(8 * kDeg)},
          {"collective_min", Number(kAngle, "Lower collective stop").Default(-5 * kDeg)},
          {"collective_max", Number(kAngle, "Upper collective stop").Default(25 * kDeg)},
          {"cyclic_max", Number(kAngle, "Cyclic stop (each axis)").Default(10 * kDeg).Min(0)},
      });
}

Schema FlapHingeSchema() {
  return Object(
      "Optional blade flap hinges (docs/physics/multibody.md §Flap hinges): each blade becomes a "
      "body on a revolute hinge at radius `offset` on its span, the hinge axis tangential so that "
      "a positive flap angle lifts the blade, with a spring–damper about the precone angle. "
      "hub_mass, spin_inertia and transverse_inertia stay the totals of hub and blades: the "
      "blades' share is subtracted for the hub body. Needs rotor_mode blade_resolved.",
      {
          {"enabled", Bool("Model the blades as hinged bodies").Default(false)},
          {"offset", Number(kLength, "Hinge radius e from the shaft (0: central hinge)")
                         .Default(0).Min(0)},
          {"stiffness", Number(kRotationalStiffness, "Hinge spring K_β (0: articulated)")
                            .Default(0).Min(0)},
          {"damping", Number(kRotationalDamping, "Hinge damper C_β").Default(0).Min(0)},
          {"blade_mass", Number(kMass, "Mass of one blade outboard of the hinge (required when "
                                       "enabled)").Optional().Greater(0)},
          {"blade_center_of_mass",
           Number(kLength, "Blade centre of mass from the hinge along the span (absent: (R − e)/2, "
                           "a uniform blade)").Optional().Greater(0)},
          {"blade_inertia",
           Number(kInertia, "Flap inertia I_β of one blade about its hinge (absent: m_b (R − e)²/3, "
                            "a uniform blade from hinge to tip)").Optional().Greater(0)},
          {"precone", Number(kAngle, "Precone β_p: the spring's rest flap angle and the initial "
                                     "one").Default(0).Greater(-45 * kDeg).Less(45 * kDeg)},
      });
}

Schema JohnsonVrsSchema() {
  return Object(
      "Johnson's vortex-ring-state model (NASA/TP-2005-213477, Tables 3 and 4; "
      "docs/physics/aerodynamics.md \"Descent and vortex-ring state\"). Velocities are divided by "
      "v_h = sqrt(T/(2 rho A)) at the current thrust; axial ones are climb positive.",
      {
          {"z_A", Number(kDimensionless, "Baseline: V_z/v_h where momentum theory's normal branch "
                                         "hands over to the splice cubic").Default(-1.5).Less(0)},
          {"z_B", Number(kDimensionless, "Baseline: V_z/v_h where the splice cubic meets the "
                                         "windmill-brake branch").Default(-2.1).Less(0)},
          {"x_C", Number(kDimensionless, "Baseline: V_x/v_h from which momentum theory is used "
                                         "throughout").Default(0.75).Greater(0)},
          {"z_D", Number(kDimensionless, "VRS: V_z/v_h where the increment starts").Default(-0.2)
                      .Less(0)},
          {"z_N", Number(kDimensionless, "VRS: upper stability boundary V_z/v_h in axial flow")
                      .Default(-0.45).Less(0)},
          {"zv_N", Number(kDimensionless, "VRS: (V_z + v)/v_h at N").Default(0.85).Greater(0)},
          {"z_X", Number(kDimensionless, "VRS: lower stability boundary V_z/v_h in axial flow")
                      .Default(-1.5).Less(0)},
          {"zv_X", Number(kDimensionless, "VRS: (V_z + v)/v_h at X").Default(1.25).Greater(0)},
          {"z_E", Number(kDimensionless, "VRS: V_z/v_h where the increment ends").Default(-2.0)
                      .Less(0)},
          {"x_M", Number(kDimensionless, "VRS: V_x/v_h from which there is no vortex-ring state")
                      .Default(0.95).Greater(0)},
          {"kappa", Number(kDimensionless, "Factor kappa on the induced velocity (1: ideal; the "
                                           "blade elements already carry the tip loss)")
                        .Default(1.0).Min(1).Max(2)},
          {"f", Number(kDimensionless, "Scale f of the VRS increment: 0 the baseline (no "
                                       "instability), 1 the full model").Default(1.0).Min(0)
                    .Max(1)},
      });
}

Schema InflowSchema() {
  return Object(
      "Rotor inflow through descent (Pitt-Peters mean mass-flow parameter, core/aero/descent.h)",
      {
          {"descent_model",
           Enum("Induced velocity in descent: johnson2005 (vortex ring, turbulent wake and "
                "windmill brake states, NASA/TP-2005-213477) or momentum (the former guard: the "
                "mass flow held at its hover value, i.e. the hover induced velocity through "
                "descent; kept to compare)",
                {"johnson2005", "momentum"})
               .Default("johnson2005")},
          {"johnson", JohnsonVrsSchema()},
          {"vrs_hysteresis",
           Number(kDimensionless, "VRS monitor (events vrs_enter/vrs_exit, metric time_in_vrs): "
                                  "the boundary z_X' <= V_z/v_h <= z_N', V_x/v_h < x_M is widened by "
                                  "this much before a rotor counts as out again (a monitor "
                                  "setting, not from the report)")
               .Default(0.05).Min(0).Less(0.5)},
      });
}

Schema RotorSchema() {
  return Object(
      "A rotor: hub on a revolute (spin) joint at the end of a shaft fixed to the fuselage, "
      "blades with blade-element aerodynamics",
      {
          {"name", String("Name used in signal names (rotor<i> when empty)").Default("")},
          {"position", Vector(3, kLength, "Hub centre in B, p_BH_B")},
          {"shaft_axis",
           Xyz(kDimensionless, "Direction of z_H (down the shaft, opposite to thrust) in B", 0,
               0, 1)},
          {"spin", Enum("Spin direction seen from above the disk", {"ccw", "cw"})},
          {"radius", Number(kLength, "Rotor radius R").Greater(0)},
          {"blades", Integer("Number of blades N_b").Default(2).Min(1).Max(12)},
          {"elements", Integer("Blade elements per blade").Default(12).Min(2).Max(200)},
          {"geometry", Path("Blade geometry table: CSV with r_over_R, c_over_R, twist_deg "
                            "(twist relative to the tip); when absent, chord and twist below")
                           .Optional()},
          {"chord", Number(kLength, "Constant chord (when no geometry table)").Optional()
                        .Greater(0)},
          {"twist", Number(kAngle, "Linear twist, tip minus root (when no geometry table)")
                        .Default(0)},
          {"root_cutout", Number(kDimensionless, "Inner end of the lifting blade, r/R")
                              .Default(0.1).Min(0).Less(1)},
          {"airfoil", Path("Airfoil table: CSV of Mach × angle of attack (docs/physics/"
                           "aerodynamics.md)")},
          {"tip_loss", Enum("Tip-loss model", {"prandtl", "factor", "none"}).Default("prandtl")},
          {"tip_loss_factor", Number(kDimensionless, "B for the tip-loss factor model: lift "
                                                     "only out to B·R").Default(0.97)
                                  .Greater(0).Max(1)},
          {"hub_mass", Number(kMass, "Mass of hub and blades (the spinning body; with flap hinges "
                                     "the total of hub and blades)").Greater(0)},
          {"spin_inertia", Number(kInertia, "Polar inertia of hub and blades about the shaft")
                               .Greater(0)},
          {"transverse_inertia",
           Number(kInertia, "Inertia of hub and blades about a diameter (a two-bladed rotor's "
                            "is periodic; the mean is used)")
               .Greater(0)},
          {"speed", Number(kAngularVelocity, "Nominal rotor speed (governor set point)")
                        .Greater(0)},
          {"flap_hinge", FlapHingeSchema()},
          {"inflow", InflowSchema()},
          {"pitch", PitchSchema()},
          {"servo", ServoSchema()},
          {"motor", MotorSchema()},
          {"esc", EscSchema()},
          {"governor", GovernorSchema()},
      });
}

Schema InterferenceSchema() {
  return Object(
      "Rotor-on-rotor interference (docs/physics/aerodynamics.md §5). Placed by the target's axial "
      "offset along the source's wake: downstream, the target's blades inside the source's "
      "slipstream radius see its velocity (actuator-disk development with distance, contraction by "
      "continuity) and the target's inflow is double-valued (inside and outside the wake); "
      "upstream, the target sees the flux-mean velocity the source induces ahead of it. Fades as "
      "the source's wake skews away",
      {
          {"source", Integer("Index of the rotor whose wake interferes").Min(0)},
          {"target", Integer("Index of the rotor that sees it").Min(0)},
          {"fraction", Number(kDimensionless, "Fraction δ of the physical interference applied "
                                              "(1: the actuator-disk value; 0: none)")
                           .Default(1.0).Min(0).Max(2)},
          {"wake_contraction",
           Number(kDimensionless, "Override of the slipstream radius / R_source at a downstream "
                                  "target (absent: by continuity from the offset, "
                                  "1/√(1 + z/√(1+z²)), z = offset / R_source)")
               .Optional().Greater(0).Max(1)},
      });
}

Schema LegSchema() {
  return Object(
      "A landing leg: a foot point that touches the terrain; optionally a hinged body with a "
      "spring–damper (flexure)",
      {
          {"foot", Vector(3, kLength, "Foot contact point in B at rest, p_BF_B")},
          {"hinged", Bool("Model the leg as a body on a hinge with a spring–damper")
                         .Default(false)},
          {"hinge_position", Xyz(kLength, "Hinge point in B (hinged legs)")},
          {"hinge_axis", Xyz(kDimensionless, "Hinge axis in B (hinged legs)", 1, 0, 0)},
          {"mass", Number(kMass, "Leg mass (hinged legs)").Default(0.02).Greater(0)},
          {"stiffness", Number(kRotationalStiffness, "Hinge spring (hinged legs)").Default(20.0)
                            .Min(0)},
          {"damping", Number(kRotationalDamping, "Hinge damper (hinged legs)").Default(0.2)
                          .Min(0)},
      });
}

Schema ContactSchema() {
  return Object(
      "Foot–terrain contact: F_n = max(0, k δ + c δ̇) while penetrating; regularised Coulomb "
      "friction |F_t| ≤ μ F_n",
      {
          {"stiffness", Number(kStiffness, "Normal stiffness k per foot").Default(2000.0)
                            .Greater(0)},
          {"damping", Number(kDamping, "Normal damping c per foot").Default(40.0).Min(0)},
          {"friction", Number(kDimensionless, "Coulomb friction coefficient μ").Default(0.6)
                           .Min(0)},
          {"slip_velocity", Number(kVelocity, "Regularisation speed: friction reaches 76 % of "
                                              "μ F_n at this slip speed").Default(0.01)
                                .Greater(0)},
      });
}

Schema BatterySchema() {
  return Object(
      "Battery (docs/physics/actuators.md §4): N_s × N_p cells, each an open-circuit voltage "
      "U_oc(SOC) behind an internal resistance; V = N_s U_oc(SOC) − (N_s/N_p) R_cell I, SOC by "
      "Coulomb counting. It feeds every motor controller and the auxiliary load.",
      {
          {"cells_in_series", Integer("Cells in series N_s").Min(1)},
          {"cells_in_parallel", Integer("Cells in parallel N_p").Default(1).Min(1)},
          {"cell_capacity", Number(kCurrent * kTime, "Capacity Q_cell of one cell (e.g. "
                                                     "\"2.1 A h\")").Greater(0)},
          {"cell_resistance", Number(kResistance, "Internal (DC) resistance R_cell of one cell at "
                                                  "the flight temperature").Default(0).Min(0)},
          {"open_circuit_voltage",
           Object("Cell open-circuit voltage U_oc against state of charge, linear between points",
                  {{"soc", Array(Number(kDimensionless, "State of charge").Min(0).Max(1),
                                 "States of charge, increasing from 0 to 1").MinItems(2)},
                   {"voltage", Array(Number(kVoltage, "Cell open-circuit voltage").Greater(0),
                                     "U_oc at each state of charge").MinItems(2)}})},
          {"initial_soc", Number(kDimensionless, "State of charge at the start").Default(1.0)
                              .Greater(0).Max(1)},
          {"min_soc", Number(kDimensionless, "Lowest state of charge the flight may use: the "
                                             "usable energy is the open-circuit energy between "
                                             "initial_soc and min_soc").Default(0).Min(0).Less(1)},
          {"auxiliary_power", Number(kPower, "Constant load on the battery besides the motor "
                                             "controllers (avionics, sensors, servos, radio)")
                                  .Default(0).Min(0)},
          {"energy", Number(kEnergy, "Usable energy at start, for the energy fraction and the "
                                     "energy-reserve fault (absent: from the cell model)")
                         .Optional().Greater(0)},
      });
}

Schema VehicleSchema() {
  return Object(
      "The vehicle: a fuselage with rotors, legs and a battery",
      {
          {"name", String("Vehicle name").Default("vehicle")},
          {"description", String("What this vehicle is and where its numbers come from")
                              .Default("")},
          {"fuselage", FuselageSchema()},
          {"rotors", Array(RotorSchema(), "The rotors, in any number and placement").MinItems(1)},
          {"interference",
           Array(InterferenceSchema(), "Rotor-on-rotor interference pairs").Default(
               nlohmann::json::array())},
          {"legs", Array(LegSchema(), "Landing legs").MinItems(3)},
          {"contact", ContactSchema()},
          {"battery", BatterySchema()},
      });
}

Schema AtmosphereSchema() {
  const Schema gas =
      Number(kSpecificGasConstant, "Specific gas constant R of the gas").Default(188.92)
          .Greater(0);
  const Schema gamma = Number(kDimensionless, "Ratio of specific heats γ").Default(1.29)
                           .Greater(1);
  return Variant(
      "Atmosphere: density, temperature, speed of sound, viscosity at the vehicle's height",
      "type",
      {
          {"constant",
           Object("Same everywhere",
                  {{"density", Number(kDensity, "Density ρ").Greater(0)},
                   {"temperature", Number(kTemperature, "Temperature T").Default(223.0)
                                       .Greater(0)},
                   {"gas_constant", gas},
                   {"gamma", gamma}})},
          {"exponential",
           Object("ρ = ρ0 exp(−h / H), isothermal",
                  {{"density", Number(kDensity, "Density ρ0 at the datum").Greater(0)},
                   {"scale_height", Number(kLength, "Scale height H").Default(11100.0)
                                        .Greater(0)},
                   {"temperature", Number(kTemperature, "Temperature T").Default(223.0)
                                       .Greater(0)},
                   {"gas_constant", gas},
                   {"gamma", gamma}})},
          {"table",
           Object("Tabulated profile vs height above the datum from a CSV file "
                  "(docs/physics/environment.md §3): T and wind linear, ln ρ and ln p linear in "
                  "height between rows, clamped to the end rows outside",
                  {{"file", Path("CSV with columns height_m, density_kg_m3, temperature_K and "
                                 "optionally pressure_Pa (absent: p = ρ R T) and wind_north_m_s, "
                                 "wind_east_m_s (added to the wind)")},
                   {"gas_constant", gas},
                   {"gamma", gamma}})},
          {"mars_glenn",
           Object("NASA Glenn's simple Mars fit (h < 7 km) of the height above the datum",
                  {{"gas_constant", gas}, {"gamma", gamma}})},
      });
}

Schema WindSchema() {
  return Object(
      "Wind: steady vector, optional log-law boundary layer, discrete gusts, Dryden turbulence",
      {
          {"speed", Number(kVelocity, "Steady horizontal wind speed (at reference_height when "
                                      "the boundary layer is on)").Default(0).Min(0)},
          {"direction", Number(kAngle, "Direction the wind blows FROM, clockwise from North")
                            .Default(0)},
          {"vertical", Number(kVelocity, "Steady vertical wind, positive down").Default(0)},
          {"boundary_layer",
           Object("Neutral log-law profile u(z) ∝ ln(z/z0), scaled so u(reference_height) = "
                  "speed",
                  {{"enabled", Bool("Apply the profile").Default(false)},
                   {"roughness_length", Number(kLength, "Roughness length z0").Default(0.005)
                                            .Greater(0)},
                   {"reference_height", Number(kLength, "Height at which speed is given")
                                            .Default(10.0).Greater(0)}})},
          {"gusts",
           Array(Object("Discrete 1−cos gust",
                        {{"start", Number(kTime, "Start time").Min(0)},
                         {"duration", Number(kTime, "Duration").Greater(0)},
                         {"amplitude", Vector(3, kVelocity, "Peak gust velocity, N E D")}}),
                 "Discrete gusts")
               .Default(nlohmann::json::array())},
          {"turbulence",
           Object("Dryden turbulence (MIL-F-8785C low-altitude forms), own random stream "
                  "\"turbulence\"",
                  {{"enabled", Bool("Generate turbulence").Default(false)},
                   {"sigma_w", Number(kVelocity, "Vertical intensity σ_w").Default(0.5)
                                   .Min(0)},
                   {"sigma_u", Number(kVelocity, "Longitudinal intensity σ_u at every height "
                                                 "(absent: σ_w / (0.177 + 0.000823 h)^0.4, h in "
                                                 "ft)").Optional().Min(0)},
                   {"sigma_v", Number(kVelocity, "Lateral intensity σ_v at every height (absent: "
                                                 "as σ_u)").Optional().Min(0)},
                   {"length_u", Number(kLength, "Longitudinal scale length L_u at every height "
                                                "(absent: h / (0.177 + 0.000823 h)^1.2, h in ft)")
                                    .Optional().Greater(0)},
                   {"length_v", Number(kLength, "Lateral scale length L_v at every height "
                                                "(absent: as L_u)").Optional().Greater(0)},
                   {"length_w", Number(kLength, "Vertical scale length L_w at every height "
                                                "(absent: L_w = h)").Optional().Greater(0)},
                   {"min_airspeed", Number(kVelocity, "Floor on the airspeed V in T = L/V "
                                                      "(frozen turbulence is undefined at hover)")
                                        .Default(1.0).Greater(0)},
                   {"min_height", Number(kLength, "Floor on the height above ground in the "
                                                  "MIL-F-8785C formulas").Default("10 ft")
                                      .Greater(0).Max(1000 * 0.3048)},
                   {"rate", Number(kFrequency, "Update rate of the discrete filters")
                                .Default(100.0).Greater(0)}})},
      });
}

Schema TerrainSchema() {
  std::vector<std::pair<std::string, Schema>> analytic = {
      {"flat", Object("Flat ground", {{"elevation", Number(kLength, "Elevation (up)")
                                                       .Default(0)}})},
      {"plane",
       Object("A plane slope through the origin",
              {{"elevation", Number(kLength, "Elevation at the origin").Default(0)},
               {"slope", Number(kAngle, "Slope angle").Min(0).Less(80 * kDeg)},
               {"downhill_direction",
                Number(kAngle, "Azimuth of steepest descent, clockwise from North")
                    .Default(0)}})},
      {"sinusoid",
       Object("Sinusoidal undulation h = A sin(2π s/λ + φ) along a direction",
              {{"amplitude", Number(kLength, "Amplitude A").Min(0)},
               {"wavelength", Number(kLength, "Wavelength λ").Greater(0)},
               {"direction", Number(kAngle, "Azimuth of the wave vector").Default(0)},
               {"phase", Number(kAngle, "Phase φ").Default(0)}})},
  };
  auto components = analytic;
  components.push_back(
      {"grid", Object("Height grid from a file (docs/physics/environment.md)",
                      {{"file", Path("Height-grid file")}})});
  components.push_back(
      {"dem",
       Object("Digital elevation model read through GDAL (GeoTIFF, PDS, ...), in a projected CRS in "
              "metres (docs/physics/environment.md)",
              {{"file", Path("Raster file GDAL can read")},
               {"band", Integer("Band holding the heights (1-based)").Default(1).Min(1)},
               {"reference", Vector(2, kLength, "Map coordinates [easting x, northing y] of the local "
                                                "origin N = E = 0 (absent: the raster's centre)")
                                 .Optional()},
               {"interpolation", Enum("Height and normal between pixel centres: bilinear (C0) or "
                                      "bicubic (Keys cubic convolution, C1)",
                                      {"bilinear", "bicubic"})
                                     .Default("bilinear")},
               {"height_offset", Number(kLength, "Added to every height of the raster").Default(0)}})});
  components.push_back(
      {"sum", Object("Sum of analytic terrains",
                     {{"components", Array(Variant("A component", "type", analytic),
                                           "Terrains added together")
                                         .MinItems(1)}})});
  return Variant("Terrain elevation and normal under the vehicle", "type", components)
      .Default("flat");
}

Schema SegmentSchema() {
  return Variant(
      "A flight-plan segment", "type",
      {
          {"takeoff",
           Object("Spin up on the ground, then climb to an above-ground altitude",
                  {{"altitude", Number(kLength, "Above-ground altitude to reach").Greater(0)},
                   {"rate", Number(kVelocity, "Climb rate").Default(1.0).Greater(0)}})},
          {"climb",
           Object("Climb or descend to an above-ground altitude at a rate",
                  {{"altitude", Number(kLength, "Above-ground altitude").Greater(0)},
                   {"rate", Number(kVelocity, "Vertical speed").Default(1.0).Greater(0)}})},
          {"hover", Object("Hold position", {{"duration", Number(kTime, "Duration")
                                                              .Greater(0)}})},
          {"goto",
           Object("Fly a straight line to a waypoint",
                  {{"north", Number(kLength, "Waypoint North")},
                   {"east", Number(kLength, "Waypoint East")},
                   {"altitude", Number(kLength, "Above-ground altitude (keep the current one "
                                                "when absent)").Optional().Greater(0)},
                   {"speed", Number(kVelocity, "Ground speed").Default(2.0).Greater(0)}})},
          {"yaw",
           Object("Turn to a heading",
                  {{"heading", Number(kAngle, "Heading, clockwise from North")},
                   {"rate", Number(kAngularVelocity, "Yaw rate").Default(30 * kDeg)
                                .Greater(0)}})},
          {"land",
           Object("Descend at the landing rate until touchdown, then spin down",
                  {{"rate", Number(kVelocity, "Descent rate").Default(1.0).Greater(0)}})},
      });
}

Schema FlightPlanSchema() {
  return Object(
      "The flight plan flown by the built-in controller",
      {
          {"target", Vector(2, kLength, "Landing target (North, East) for summary metrics")
                         .Optional()},
          {"segments", Array(SegmentSchema(), "Segments flown in order").MinItems(1)},
      });
}

Schema LoopSchema(const char* what, double w, double zeta, double integral) {
  return Object(
      std::string("Closed-loop dynamics of the ") + what +
          " loop: the gains follow from the vehicle's mass and inertia (docs/physics/gnc.md)",
      {
          {"natural_frequency", Number(kAngularVelocity, "Natural frequency of the dominant pole "
                                                         "pair").Default(w).Greater(0)},
          {"damping", Number(kDimensionless, "Damping ratio of the dominant pair").Default(zeta)
                          .Greater(0)},
          {"integral_ratio", Number(kDimensionless, "Integrator pole at −ratio·ω (0: no "
                                                    "integrator)").Default(integral).Min(0)},
      });
}

Schema ControllerSchema() {
  return Object(
      "The built-in cascaded controller (position → velocity → attitude → rate), generic over "
      "vehicles through the control-effectiveness mixer",
      {
          {"rate", Number(kFrequency, "Controller rate: the base tick of every discrete "
                                      "component").Default(500.0).Greater(0)},
          {"horizontal", LoopSchema("horizontal position", 1.2, 0.8, 0.3)},
          {"vertical", LoopSchema("height", 2.0, 0.8, 0.3)},
          {"attitude", LoopSchema("roll and pitch", 10.0, 0.7, 0.2)},
          {"yaw", LoopSchema("yaw", 4.0, 0.8, 0.2)},
          {"max_tilt", Number(kAngle, "Tilt command limit").Default(20 * kDeg).Greater(0)},
          {"max_horizontal_speed", Number(kVelocity, "Horizontal velocity command limit")
                                       .Default(10.0).Greater(0)},
          {"max_climb_rate", Number(kVelocity, "Climb rate limit").Default(3.0).Greater(0)},
          {"max_descent_rate", Number(kVelocity, "Descent rate limit").Default(2.0).Greater(0)},
          {"min_thrust_ratio", Number(kDimensionless, "Lowest thrust command / hover thrust")
                                   .Default(0.2).Greater(0)},
          {"max_thrust_ratio", Number(kDimensionless, "Highest thrust command / hover thrust")
                                   .Default(1.5).Greater(1)},
          {"max_body_rate", Number(kAngularVelocity, "Roll/pitch rate command limit")
                                .Default(2.0).Greater(0)},
          {"max_yaw_rate", Number(kAngularVelocity, "Yaw rate command limit").Default(1.0)
                               .Greater(0)},
          {"max_angular_acceleration",
           Number(kAngularAcceleration, "Roll/pitch moment limit divided by inertia")
               .Default(40.0).Greater(0)},
          {"max_yaw_acceleration", Number(kAngularAcceleration, "Yaw moment limit divided by "
                                                                "inertia").Default(10.0)
                                       .Greater(0)},
      });
}

Schema NavigationSchema() {
  return Object(
      "Navigation: what the controller flies on (docs/physics/gnc.md). The knowledge_error model "
      "(the default): truth plus seeded random walks — a reduced-order stand-in for a "
      "visual-inertial estimator; random-walk coefficients have half-power units and are given as "
      "bare SI numbers. The ekf model: an error-state Kalman filter on the sensors of /sensors.",
      {
          {"enabled", Bool("Apply the knowledge-error model").Default(true)},
          {"rate", Number(kFrequency, "Update rate of the estimate (the estimator's output "
                                      "rate): one random-walk step and one altimeter and "
                                      "vertical-speed sample per update, held in between; "
                                      "rounded to a whole number of controller ticks. When it "
                                      "divides the controller rate, controllers at different "
                                      "rates fly the same error realisation").Default(50.0)
                       .Greater(0)},
          {"position_random_walk", Number(kDimensionless, "Horizontal position random walk σ, "
                                                          "m/√s").Default(0.0).Min(0)},
          {"velocity_random_walk", Number(kDimensionless, "Horizontal velocity random walk σ, "
                                                          "m/s/√s").Default(0.002).Min(0)},
          {"velocity_correlation_time",
           Number(kTime, "Velocity error correlation time (0: pure random walk)").Default(0)
               .Min(0)},
          {"yaw_random_walk", Number(kDimensionless, "Heading random walk σ, rad/√s")
                                  .Default(0.0005).Min(0)},
          {"initial_position_error", Vector(2, kLength, "Initial position error North, East")
                                         .Default(nlohmann::json::array({0, 0}))},
          {"initial_velocity_error", Vector(2, kVelocity, "Initial velocity error North, East")
                                         .Default(nlohmann::json::array({0, 0}))},
          {"initial_yaw_error", Number(kAngle, "Initial heading error").Default(0)},
          {"altimeter_noise", Number(kLength, "Altimeter white noise σ per sample").Default(0.01)
                                  .Min(0)},
          {"vertical_speed_noise", Number(kVelocity, "Vertical-speed estimate white noise σ")
                                       .Default(0.01).Min(0)},
          {"model", Enum("What the GNC flies on: knowledge_error, truth plus the seeded errors "
                         "above (fast: large campaigns); ekf, the error-state Kalman filter on the "
                         "IMU, rangefinder, camera velocimetry and inclinometer of /sensors, which "
                         "it fits whatever their enabled flags (the rate and error options above "
                         "are then unused)",
                         {"knowledge_error", "ekf"}).Default("knowledge_error")},
          {"ekf",
           Object("The error-state EKF of the ekf model (core/gnc/ekf.h, "
                  "docs/physics/gnc.md): its initial uncertainty P_0, from which the initial "
                  "estimate is drawn (truth plus a draw), and its rangefinder geometry gate. The "
                  "process and measurement noise are the fitted sensors' own figures",
                  {
                      {"initial_position_sigma",
                       Number(kLength, "Initial position σ per axis").Default(0.05).Greater(0)},
                      {"initial_velocity_sigma",
                       Number(kVelocity, "Initial velocity σ per axis").Default(0.01).Greater(0)},
                      {"initial_heading_sigma",
                       Number(kAngle, "Initial heading σ").Default(1 * kDeg).Greater(0)},
                      {"initial_tilt_sigma",
                       Number(kAngle, "Initial roll and pitch σ when the inclinometer has no "
                                      "reading at the start (its delay is not zero)")
                           .Default(5 * kDeg).Greater(0)},
                      {"max_range_tilt",
                       Number(kAngle, "Largest tilt of the rangefinder's boresight from the "
                                      "vertical at which its range is fused")
                           .Default(60 * kDeg).Greater(0).Less(kPi / 2)},
                  })},
      });
}

// --- sensors (core/sensors/, docs/physics/sensors.md) ---

Schema MountSchema() {
  return Object(
      "Mounting pose of the sensor's case frame C on the fuselage B; a boresight sensor looks "
      "along +z_C, which is +z_B (down) at zero orientation",
      {
          {"position", Xyz(kLength, "Case origin in B, p_BC_B (the lever arm from the fuselage "
                                    "reference point)")},
          {"orientation", Xyz(kAngle, "Roll, pitch, yaw (3-2-1 Euler angles) of C in B")},
      });
}

Schema SensorTimingFields(double rate, const char* what, Fields fields) {
  fields.insert(fields.begin(),
                {{"enabled", Bool(std::string("Fit the ") + what).Default(false)},
                 {"rate", Number(kFrequency, "Sample rate, rounded to a whole number of "
                                             "controller ticks (at most the controller rate)")
                              .Default(rate).Greater(0)},
                 {"delay", Number(kTime, "Latency from sample to delivery, rounded to controller "
                                         "ticks").Default(0.0).Min(0)},
                 {"mount", MountSchema()}});
  return Object(std::string("The ") + what + " (docs/physics/sensors.md)", std::move(fields));
}

Schema TriadSchema(bool gyro) {
  const Dimension unit = gyro ? kAngularVelocity : kAcceleration;
  const char* noise = gyro ? "Angle random walk N (white rate noise density), rad/s/√Hz = rad/√s"
                           : "Velocity random walk N (white specific-force noise density), "
                             "m/s²/√Hz = m/s^1.5";
  // Defaults of a consumer MEMS unit of the BMI160 class (Bosch BMI160 data sheet, rev. 1.0:
  // 0.007 °/s/√Hz, 180 µg/√Hz, ±2000 °/s, ±16 g), bias instability typical of the class.
  return Object(
      gyro ? "Gyro triad error model" : "Accelerometer triad error model",
      {
          {"white_noise", Number(kDimensionless, noise).Default(gyro ? 1.2217e-4 : 1.7652e-3)
                              .Min(0)},
          {"bias_instability",
           Number(unit, "Bias instability B (IEEE Std 952): the Allan-deviation floor is 0.664 B, "
                        "reproduced by a Gauss-Markov bias").Default(gyro ? 3e-5 : 4e-4).Min(0)},
          {"bias_correlation_time", Number(kTime, "Correlation time of the Gauss-Markov bias")
                                        .Default(100.0).Greater(0)},
          {"turn_on_bias", Xyz(unit, "Turn-on bias, fixed part (x, y, z of C)")},
          {"turn_on_bias_sigma", Number(unit, "Turn-on bias, random part: σ per axis, drawn once "
                                              "per run from the sensor's stream").Default(0).Min(0)},
          {"scale_factor", Xyz(kDimensionless, "Scale-factor errors (x, y, z)")},
          {"misalignment", Vector(6, kAngle, "Axis misalignments m_xy, m_xz, m_yx, m_yz, m_zx, "
                                             "m_zy: y_x += m_xy u_y + m_xz u_z, ...")
                               .Default(nlohmann::json::array({0, 0, 0, 0, 0, 0}))},
          {"quantisation", Number(unit, "Output resolution (LSB); 0: none").Default(0).Min(0)},
          {"range", Number(unit, "Saturation: outputs clamped to ±range")
                        .Default(gyro ? 2000 * kDeg : 16 * 9.80665).Greater(0)},
      });
}

Schema ImuSchema() {
  return SensorTimingFields(500.0, "inertial measurement unit",
                            {{"gyro", TriadSchema(true)}, {"accelerometer", TriadSchema(false)}});
}

Schema RangefinderSchema() {
  // Defaults of a Garmin LIDAR-Lite v3 class unit (Ingenuity's altimeter): ±2.5 cm, 40 m.
  return SensorTimingFields(
      50.0, "laser rangefinder",
      {
          {"noise", Number(kLength, "Range noise σ").Default(0.025).Min(0)},
          {"noise_fraction", Number(kDimensionless, "Range noise σ proportional to the range")
                                 .Default(0.0).Min(0)},
          {"min_range", Number(kLength, "Shortest valid range").Default(0.05).Min(0)},
          {"max_range", Number(kLength, "Longest valid range (the ray cast stops there)")
                            .Default(40.0).Greater(0)},
          {"max_incidence", Number(kAngle, "Incidence angle on the terrain beyond which there is "
                                           "no return (dropout)").Default(60 * kDeg).Greater(0)},
          {"dropout_probability", Number(kDimensionless, "Probability of a random dropout per "
                                                         "sample").Default(0.0).Min(0).Max(1)},
          {"ray_step", Number(kLength, "March step of the ray cast against the terrain")
                           .Default(0.1).Greater(0)},
      });
}

Schema InclinometerSchema() {
  return SensorTimingFields(
      10.0, "inclinometer",
      {
          {"noise", Number(kAngle, "Angle noise σ per axis").Default(0.01 * kDeg).Min(0)},
          {"bias", Vector(2, kAngle, "Roll and pitch bias").Default(nlohmann::json::array({0, 0}))},
          {"resolution", Number(kAngle, "Output resolution (LSB); 0: none").Default(0.0).Min(0)},
          {"preflight_only", Bool("Valid only before take-off (a leveling sensor)").Default(true)},
      });
}

Schema CameraSchema() {
  return SensorTimingFields(
      30.0, "downward camera velocimetry",
      {
          {"focal_length", Number(kDimensionless, "Focal length in pixels").Default(320.0)
                               .Greater(0)},
          {"field_of_view", Number(kAngle, "Full field of view of the (square) image")
                                .Default(90 * kDeg).Greater(0).Less(kPi)},
          {"feature_count", Integer("Features tracked per image pair").Default(60).Min(1)},
          {"min_features", Integer("Fewest features that give a velocity").Default(10).Min(1)},
          {"pixel_noise", Number(kDimensionless, "Feature position noise σ, pixels").Default(0.5)
                              .Min(0)},
          {"frame_drop_probability", Number(kDimensionless, "Probability that a frame is lost")
                                         .Default(0.0).Min(0).Less(1)},
          {"timestamp_jitter", Number(kTime, "Time-stamp noise σ").Default(0.0).Min(0)},
          {"max_range", Number(kLength, "Farthest ground the features are tracked on")
                            .Default(100.0).Greater(0)},
          {"ray_step", Number(kLength, "March step of the ray casts").Default(0.1).Greater(0)},
          {"fault",
           Object("The Flight-6 fault: one image lost, every later image stamped with the time of "
                  "the one shift_frames before it",
                  {{"enabled", Bool("Inject the fault").Default(false)},
                   {"time", Number(kTime, "The first frame at or after this time is lost")
                                .Default(0.0).Min(0)},
                   {"shift_frames", Integer("Frames the time stamps lag after the loss")
                                        .Default(1).Min(1)}})},
      });
}

Schema SensorsSchema() {
  return Object(
      "Sensors on the fuselage, each at its own rate with its own random stream. Optional: absent, "
      "no sensor is fitted; sensors are observed and logged, the controller flies on /navigation",
      {
          {"imu", ImuSchema()},
          {"rangefinder", RangefinderSchema()},
          {"inclinometer", InclinometerSchema()},
          {"camera", CameraSchema()},
      })
      .Optional();
}

Schema FaultSchema() {
  return Object(
      "Fault protection: conditions that make the controller land now (Flight 56)",
      {
          {"enabled", Bool("Fault protection is armed").Default(true)},
          {"max_height_above_ground", Number(kLength, "Altimeter valid range").Default(30.0)
                                          .Greater(0)},
          {"max_tilt", Number(kAngle, "Tilt beyond which to land now").Default(35 * kDeg)
                           .Greater(0)},
          {"energy_reserve", Number(kDimensionless, "Fraction of battery energy left that "
                                                    "triggers a landing").Default(0.1).Min(0)
                                 .Less(1)},
          {"persistence", Number(kTime, "A fault condition must hold this long").Default(0.1)
                              .Min(0)},
      });
}

Schema GuidanceSchema() {
  return Object(
      "Flight-plan executor settings",
      {
          {"spin_up_time", Number(kTime, "Rotor spin-up on the ground before take-off")
                               .Default(3.0).Greater(0)},
          {"spin_down_time", Number(kTime, "Rotor spin-down after touchdown").Default(3.0)
                                 .Greater(0)},
          {"landing_rate", Number(kVelocity, "Descent rate of land-now").Default(1.0).Greater(0)},
          {"horizontal_acceleration", Number(kAcceleration, "Waypoint speed-profile "
                                                            "acceleration").Default(0.5)
                                          .Greater(0)},
          {"vertical_acceleration", Number(kAcceleration, "Vertical speed-profile acceleration")
                                        .Default(0.5).Greater(0)},
          {"position_tolerance", Number(kLength, "Waypoint reached radius").Default(0.5)
                                     .Greater(0)},
          {"altitude_tolerance", Number(kLength, "Altitude reached band").Default(0.2)
                                     .Greater(0)},
          {"touchdown_speed", Number(kVelocity, "Vertical speed counted as stopped for "
                                                "touchdown detection").Default(0.15)
                                  .Greater(0)},
          {"touchdown_persistence", Number(kTime, "Touchdown condition must hold this long")
                                        .Default(0.5).Greater(0)},
      });
}

Schema SimulationSchema() {
  return Object(
      "Simulation settings",
      {
          {"final_time", Number(kTime, "Stop at this time at the latest").Default(300.0)
                             .Greater(0)},
          {"rotor_mode", Enum("Blade-resolved (blades rotate, loads per blade per step) or "
                              "azimuth-averaged (loads integrated over azimuth: its step is not "
                              "bound to the blade passage, so it pays off with a longer step and "
                              "a slower controller, e.g. 100 Hz and 10 ms; at a 2 ms step it "
                              "costs more than blade-resolved, docs/performance.md)",
                              {"blade_resolved", "azimuth_averaged"})
                             .Default("blade_resolved")},
          {"azimuth_stations", Integer("Azimuth stations per rotor for the averaged mode")
                                   .Default(4).Min(1).Max(72)},
          {"integrator", Enum("Integrator of the continuous state",
                              {"rk4", "cvode_bdf", "cvode_adams", "arkode_erk"})
                             .Default("rk4")},
          {"step", Number(kTime, "Fixed step for rk4 in the azimuth-averaged mode; maximum step "
                                 "for the adaptive integrators").Default(0.002).Greater(0)},
          {"azimuth_step", Number(kAngle, "Blade-resolved rk4: largest rotor azimuth travel per step at "
                                          "the highest nominal rotor speed (each controller tick is "
                                          "cut into equal steps no longer than this)")
                               .Default(45 * kDeg).Greater(0)},
          {"rel_tol", Number(kDimensionless, "Relative tolerance (adaptive integrators)")
                          .Default(1e-5).Greater(0)},
          {"abs_tol", Number(kDimensionless, "Absolute tolerance (adaptive integrators)")
                          .Default(1e-7).Greater(0)},
          {"settle_time", Number(kTime, "Time on the ground after spin-down before the run "
                                        "ends as landed").Default(1.0).Min(0)},
          {"max_tilt", Number(kAngle, "Tilt beyond which the run ends as crashed").Default(
                           80 * kDeg).Greater(0)},
          {"max_speed", Number(kVelocity, "Speed beyond which the run ends as envelope "
                                          "exceeded").Default(100.0).Greater(0)},
          {"max_height", Number(kLength, "Height above ground beyond which the run ends as "
                                         "envelope exceeded").Default(1000.0).Greater(0)},
      });
}

Schema LoggingSchema() {
  return Object(
      "What to log: signal names or globs (see `rotorsweep sim --list-signals`), at a rate",
      {
          {"rate", Number(kFrequency, "Logging rate").Default(50.0).Greater(0)},
          {"signals", Array(String("Signal name or glob"), "Signals to log")
                          .Default(nlohmann::json::array({"*"}))},
      });
}

Schema InitialSchema() {
  return Object("Initial state: at rest on the ground",
                {{"north", Number(kLength, "Start North").Default(0)},
                 {"east", Number(kLength, "Start East").Default(0)},
                 {"heading", Number(kAngle, "Heading, clockwise from North").Default(0)}});
}

Schema BuildScenarioSchema() {
  return Object(
      "A simulation scenario",
      {
          {"description", String("What this scenario is for").Default("")},
          {"seed", Integer("Seed of the scenario's random streams (a campaign sets it)")
                       .Default(0).Min(0)},
          {"run_id", Integer("Run id keying the random streams (a campaign sets it)").Default(0)
                         .Min(0)},
          {"vehicle", VehicleSchema()},
          {"environment",
           Object("Gravity, atmosphere, wind, terrain",
                  {{"gravity", Number(kAcceleration, "Gravitational acceleration").Default(3.711)
                                   .Greater(0)},
                   {"atmosphere", AtmosphereSchema()},
                   {"wind", WindSchema()},
                   {"terrain", TerrainSchema()}})},
          {"initial", InitialSchema()},
          {"flight_plan", FlightPlanSchema()},
          {"controller", ControllerSchema()},
          {"guidance", GuidanceSchema()},
          {"navigation", NavigationSchema()},
          {"sensors", SensorsSchema()},
          {"fault_protection", FaultSchema()},
          {"simulation", SimulationSchema()},
          {"logging", LoggingSchema()},
      });
}

}  // namespace

const config::Schema& ScenarioSchema() {
  static const config::Schema schema = BuildScenarioSchema();
  return schema;
}

}  // namespace rotorsweep::scenario
