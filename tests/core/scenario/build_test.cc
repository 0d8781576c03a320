// The scenario layer: every shipped template loads, validates and builds a model of the right
// shape; the generated option reference in docs/scenario.md matches the schema (so it cannot drift).
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "core/config/error.h"
#include "core/config/schema.h"
#include "core/math/constants.h"
#include "core/scenario/build.h"
#include "core/scenario/scenario_schema.h"

namespace rotorsweep::scenario {
namespace {

std::string Template(const std::string& name) {
  return std::string(RS_SOURCE_DIR) + "/templates/scenarios/" + name + ".json";
}

TEST_CASE("every scenario template loads, validates and builds") {
  for (const char* t : {"ingenuity_flight59", "ingenuity_traverse", "quadcopter_flight59",
                        "quadcopter_traverse"}) {
    INFO(t);
    const LoadedScenario s = LoadScenario({Template(t)});
    CHECK(s.model.multibody.has_value());
    CHECK(s.model.atmosphere.has_value());
    CHECK(s.model.terrain.has_value());
    CHECK(s.model.total_mass > 0);
    CHECK(s.model.feet.size() >= 3);
    CHECK_FALSE(s.model.flight_plan.segments.empty());
    // The resolved scenario loads again to the same resolved scenario (config dump round trip).
    const config::Document again = config::LoadString(s.resolved.dump(), "resolved.json");
    CHECK(config::ValidateOrThrow(ScenarioSchema(), again) == s.resolved);
  }
}

TEST_CASE("the coaxial template: two counter-rotating swashplate rotors on one axis, the lower "
          "in the upper's wake; the quadcopter: four fixed-pitch rotors, two of each spin") {
  const LoadedScenario h = LoadScenario({Template("ingenuity_flight59")});
  REQUIRE(h.model.rotors.size() == 2);
  CHECK(h.model.rotors[0].spin_sign == -h.model.rotors[1].spin_sign);
  CHECK(h.model.rotors[0].swashplate);
  CHECK(h.model.rotors[0].p_BH.head<2>().isApprox(h.model.rotors[1].p_BH.head<2>()));
  int pairs = 0;
  for (const auto& r : h.model.rotors) pairs += static_cast<int>(r.interference.size());
  CHECK(pairs >= 1);
  CHECK(h.model.total_mass == Approx(1.8).epsilon(1e-9));
  CHECK(h.model.gravity.g == Approx(3.711));

  const LoadedScenario q = LoadScenario({Template("quadcopter_flight59")});
  REQUIRE(q.model.rotors.size() == 4);
  int ccw = 0;
  for (const auto& r : q.model.rotors) {
    CHECK_FALSE(r.swashplate);
    ccw += r.spin_sign > 0 ? 1 : 0;
  }
  CHECK(ccw == 2);
}

TEST_CASE("the settings reach the model: rotor mode, step from the azimuth step, log decimation") {
  const LoadedScenario s = LoadScenario(
      {Template("ingenuity_flight59")},
      {"/simulation/azimuth_step=\"30 deg\"", "/logging/rate=\"25 Hz\"", "/controller/rate=\"500 Hz\""});
  CHECK(s.model.settings.rotor_mode == sim::RotorMode::kBladeResolved);
  const double omega = s.model.rotors[0].nominal_speed;
  CHECK(s.model.settings.integrator.max_step == Approx((30 * rotorsweep::math::kPi / 180) / omega));
  CHECK(s.model.settings.log_every_ticks == 20);
  const LoadedScenario a = LoadScenario({Template("ingenuity_flight59")},
                                        {"/simulation/rotor_mode=azimuth_averaged", "/simulation/step=0.004"});
  CHECK(a.model.settings.rotor_mode == sim::RotorMode::kAzimuthAveraged);
  CHECK(a.model.settings.integrator.max_step == 0.004);
}

TEST_CASE("the coaxial pair's geometry: the lower rotor in the upper's slipstream (two-region inflow), the upper "
          "upstream of the lower; a huge rotor index is refused at its pointer") {
  const LoadedScenario h = LoadScenario({Template("ingenuity_flight59")});
  const auto& lower = h.model.rotors[0];
  const auto& upper = h.model.rotors[1];
  REQUIRE(lower.interference.size() == 1);
  REQUIRE(upper.interference.size() == 1);
  CHECK(lower.interference[0].model.downstream());
  CHECK(lower.interference[0].model.offset == Approx(0.099).epsilon(1e-9));
  CHECK_FALSE(upper.interference[0].model.downstream());
  CHECK(lower.two_region_inflow());
  CHECK_FALSE(upper.two_region_inflow());
  CHECK(lower.wake_radius == Approx(0.605 * lower.interference[0].model.contraction));
  CHECK(lower.wake_area_fraction > 0.7);
  CHECK(lower.wake_area_fraction < 0.95);
  try {
    LoadScenario({Template("ingenuity_flight59")}, {"/vehicle/interference/0/target=9223372036854775807"});
    FAIL("no error");
  } catch (const config::ConfigErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].ToString().find("/vehicle/interference/0/target: must be < 2") != std::string::npos);
  }
  try {
    LoadScenario({Template("ingenuity_flight59")}, {"/vehicle/interference/0/wake_contraction=0.8",
                                                    "/vehicle/interference/0/source=0",
                                                    "/vehicle/interference/0/target=1"});
    FAIL("no error");
  } catch (const config::ConfigErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].ToString().find("/vehicle/interference/0/wake_contraction: applies to a target downstream") !=
          std::string::npos);
  }
}

TEST_CASE("inputs that would fail every run are refused at their pointer: a rotor name that cannot name "
          "a signal, a duplicate name, a final time the log cannot hold, a signal that does not exist "
          "(issue 15 item 6)") {
  auto errors_of = [](const std::vector<std::string>& sets) {
    try {
      LoadScenario({Template("ingenuity_flight59")}, sets);
    } catch (const config::ConfigErrors& e) {
      std::string all;
      for (const auto& x : e.errors()) all += x.ToString() + "\n";
      return all;
    }
    return std::string("no error");
  };
  CHECK_THAT(errors_of({"/vehicle/rotors/0/name=lower rotor"}),
             Catch::Contains("/vehicle/rotors/0/name: \"lower rotor\": only letters, digits"));
  CHECK_THAT(errors_of({"/vehicle/rotors/1/name=a/b"}), Catch::Contains("/vehicle/rotors/1/name: \"a/b\""));
  CHECK_THAT(errors_of({"/vehicle/rotors/1/name=lower"}),
             Catch::Contains("/vehicle/rotors/1/name: \"lower\" is already the name of /vehicle/rotors/0"));
  CHECK_THAT(errors_of({"/simulation/final_time=1e30"}), Catch::Contains("/simulation/final_time: 1e+30 s"));
  CHECK_THAT(errors_of({"/simulation/final_time=1e6"}), Catch::Contains("rows: at most 1e+07"));
  CHECK(errors_of({"/simulation/final_time=2000"}) == "no error");
  // /logging/signals: every pattern must name a signal of this vehicle (rotor signals carry the
  // rotor's name), with the closest names; a glob that matches is fine.
  const std::string bad = errors_of({R"(/logging/signals=["body.p_WB","lower.C_TT","upper.*"])"});
  CHECK_THAT(bad, Catch::Contains("/logging/signals/1: pattern 'lower.C_TT' matches no signal (closest: lower.C_T"));
  CHECK(bad.find("/logging/signals/0") == std::string::npos);
  CHECK(bad.find("/logging/signals/2") == std::string::npos);
  CHECK_THAT(errors_of({"/vehicle/rotors/0/name=bottom", R"(/logging/signals=["lower.C_T"])"}),
             Catch::Contains("/logging/signals/0: pattern 'lower.C_T' matches no signal (closest: upper.C_T, bottom.C_T"));
  CHECK(errors_of({R"(/logging/signals=["body.*","lower.C_T"])"}) == "no error");
}

TEST_CASE("an invalid scenario is refused with file, pointer and rule, all errors at once") {
  try {
    LoadScenario({Template("ingenuity_flight59")},
                 {"/vehicle/rotors/0/radius=-0.6", "/simulation/final_time=0"});
    FAIL("no error");
  } catch (const config::ConfigErrors& e) {
    REQUIRE(e.errors().size() == 2);
    CHECK(e.errors()[0].ToString() == "--set: /vehicle/rotors/0/radius: must be > 0, got -0.6 m");
    CHECK(e.errors()[1].ToString() == "--set: /simulation/final_time: must be > 0, got 0 s");
  }
}

TEST_CASE("rotor inflow: the descent model per rotor, Johnson's constants from NASA/TP-2005-213477 "
          "Table 4 by default, range- and order-checked with pointers") {
  const LoadedScenario a = LoadScenario({Template("ingenuity_flight59")},
                                        {"/vehicle/rotors/1/inflow/descent_model=momentum",
                                         "/vehicle/rotors/0/inflow/johnson/f=0.5"});
  const aero::DescentModel& lower = a.model.rotors[0].inflow.descent;
  CHECK(lower.kind == aero::DescentModelKind::kJohnson2005);
  CHECK(a.model.rotors[1].inflow.descent.kind == aero::DescentModelKind::kMomentum);
  CHECK(lower.johnson.f == 0.5);
  const aero::JohnsonVrsParams tm;  // the in-class defaults are Table 4; the schema's must agree
  CHECK(lower.johnson.z_N == tm.z_N);
  CHECK(lower.johnson.zv_X == tm.zv_X);
  CHECK(lower.johnson.x_M == tm.x_M);
  CHECK(lower.vrs_hysteresis == 0.05);
  try {
    LoadScenario({Template("ingenuity_flight59")}, {"/vehicle/rotors/0/inflow/johnson/f=1.5"});
    FAIL("no error");
  } catch (const config::ConfigErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].pointer == "/vehicle/rotors/0/inflow/johnson/f");
  }
  try {
    LoadScenario({Template("ingenuity_flight59")}, {"/vehicle/rotors/1/inflow/johnson/z_X=-0.3"});
    FAIL("no error");
  } catch (const config::ConfigErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].pointer == "/vehicle/rotors/1/inflow/johnson/z_X");
    CHECK(e.errors()[0].message == "must be < z_N = -0.45, got -0.3");
  }
}

TEST_CASE("docs/scenario.md carries the generated option reference verbatim "
          "(rotorsweep config explain --markdown)") {
  std::ifstream in(std::string(RS_SOURCE_DIR) + "/docs/scenario.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  std::string generated = config::ToMarkdown(ScenarioSchema(), "Scenario options");
  REQUIRE(generated.rfind("# ", 0) == 0);
  generated = "##" + generated;  // the page demotes the title to ### (sed '1s/^# /### /')
  INFO("regenerate: see docs/scenario.md 'Option reference'");
  CHECK(doc.find(generated) != std::string::npos);
}


TEST_CASE("the drive train reaches the model: battery cells, open-circuit table, motor controllers; "
          "bad battery and controller input is refused with its pointer") {
  const LoadedScenario s = LoadScenario({Template("ingenuity_flight59")});
  const actuators::BatteryModel& b = s.model.battery;
  CHECK(b.cells_in_series == 6);
  CHECK(b.cell_capacity == Approx(2.08 * 3600.0));
  CHECK(b.pack_resistance() == Approx(0.18));
  CHECK(s.model.battery_max_voltage == Approx(6 * 4.103));
  CHECK(s.model.battery_energy / 3600.0 == Approx(38.1).margin(0.3));  // from the cells
  CHECK(s.model.rotors[0].esc.max_duty == 0.95);
  CHECK(s.model.rotors[0].governor.voltage_max == Approx(0.95 * 6 * 4.103));
  CHECK(s.model.rotors[0].motor.no_load_current_slope == Approx(0.0012));
  // An explicit usable energy overrides the cells' (the energy-reserve fault uses it).
  const LoadedScenario e = LoadScenario({Template("ingenuity_flight59")},
                                        {"/vehicle/battery/energy=\"30 Wh\""});
  CHECK(e.model.battery_energy == Approx(30 * 3600.0));

  auto error_of = [](const std::vector<std::string>& sets) -> std::string {
    try {
      LoadScenario({Template("ingenuity_flight59")}, sets);
    } catch (const config::ConfigErrors& ex) {
      REQUIRE(ex.errors().size() == 1);
      return ex.errors()[0].ToString();
    }
    return "no error";
  };
  CHECK(error_of({"/vehicle/battery/cell_resistance=-0.01"}) ==
        "--set: /vehicle/battery/cell_resistance: must be >= 0, got -0.01 ohm");
  CHECK(error_of({"/vehicle/rotors/1/esc/max_duty=1.2"}) ==
        "--set: /vehicle/rotors/1/esc/max_duty: must be <= 1, got 1.2");
  CHECK_THAT(error_of({"/vehicle/battery/open_circuit_voltage/soc/3=0.01"}),
             Catch::Contains("/vehicle/battery/open_circuit_voltage/soc/3: must increase"));
  // A cross-field rule of the builder names the file that wrote the value too.
  CHECK(error_of({"/vehicle/battery/min_soc=0.96"}) ==
        "--set: /vehicle/battery/min_soc: must be < initial_soc (0.95), got 0.96");
  CHECK_THAT(error_of({"/vehicle/battery/open_circuit_voltage/voltage=[\"3.7 V\", \"4.1 V\"]"}),
             Catch::Contains("/vehicle/battery/open_circuit_voltage/voltage: needs one voltage per state of charge"));
}

}  // namespace
}  // namespace rotorsweep::scenario
