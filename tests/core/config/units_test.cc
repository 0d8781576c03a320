// Unit parsing: every supported unit, compound units, prefixes, bad input, dimension checks and
// the affine temperature rules. Conversion factors from NIST SP 811 (2008), Appendix B.
#include "core/config/units.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "core/math/constants.h"

using namespace rotorsweep::config;
using Catch::Matchers::Contains;

namespace Catch {
template <>
struct StringMaker<Dimension> {
  static std::string convert(const Dimension& d) {
    return SiUnitSymbol(d).empty() ? std::string("(dimensionless)") : SiUnitSymbol(d);
  }
};
}  // namespace Catch

namespace {

using rotorsweep::math::kPi;

struct Case {
  const char* text;
  double si;
  Dimension dim;
};

void CheckCases(const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    INFO("quantity: " << c.text);
    const Quantity q = ParseQuantity(c.text);
    CHECK(q.value_si == Approx(c.si).epsilon(1e-12));
    CHECK(q.dim == c.dim);
  }
}

std::string UnitErrorText(const std::string& text) {
  try {
    ParseQuantity(text);
  } catch (const UnitError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("lengths convert to metres (NIST SP 811 factors)", "[units]") {
  CheckCases({{"1 m", 1.0, kLength},
              {"2 km", 2000.0, kLength},
              {"3 cm", 0.03, kLength},
              {"4 mm", 0.004, kLength},
              {"5 um", 5e-6, kLength},
              {"5 µm", 5e-6, kLength},
              {"20 ft", 6.096, kLength},
              {"10 in", 0.254, kLength},
              {"1 yd", 0.9144, kLength},
              {"1 mi", 1609.344, kLength},
              {"1 nmi", 1852.0, kLength},
              {"3 μm", 3e-6, kLength}});
}

TEST_CASE("masses convert to kilograms", "[units]") {
  CheckCases({{"1.8 kg", 1.8, kMass},
              {"250 g", 0.25, kMass},
              {"3 mg", 3e-6, kMass},
              {"2 lb", 0.90718474, kMass},
              {"1 lbm", 0.45359237, kMass},
              {"1 t", 1000.0, kMass}});
}

TEST_CASE("times convert to seconds, including the Mars sol", "[units]") {
  CheckCases({{"2 s", 2.0, kTime},
              {"5 ms", 0.005, kTime},
              {"7 us", 7e-6, kTime},
              {"10 min", 600.0, kTime},
              {"1.5 h", 5400.0, kTime},
              {"1 hr", 3600.0, kTime},
              {"1 day", 86400.0, kTime},
              {"1 sol", 88775.244, kTime}});
}

TEST_CASE("angles are their own dimension and convert to radians", "[units]") {
  CheckCases({{"1 rad", 1.0, kAngle},
              {"5 mrad", 0.005, kAngle},
              {"180 deg", kPi, kAngle},
              {"90 °", kPi / 2.0, kAngle},
              {"1 rev", 2.0 * kPi, kAngle},
              {"60 arcmin", kPi / 180.0, kAngle},
              {"3600 arcsec", kPi / 180.0, kAngle}});
}

TEST_CASE("rpm and rev/s are angular velocities; Hz is a frequency", "[units]") {
  CheckCases({{"2700 rpm", 2700.0 * 2.0 * kPi / 60.0, kAngularVelocity},
              {"45 rev/s", 90.0 * kPi, kAngularVelocity},
              {"10 deg/s", 10.0 * kPi / 180.0, kAngularVelocity},
              {"3 rad/s", 3.0, kAngularVelocity},
              {"50 Hz", 50.0, kFrequency},
              {"2 kHz", 2000.0, kFrequency},
              {"1/s", 1.0, kFrequency},
              {"4 1/s", 4.0, kFrequency},
              {"5 deg/s^2", 5.0 * kPi / 180.0, kAngularAcceleration}});
  CHECK_FALSE(ParseQuantity("50 Hz").dim == kAngularVelocity);
}

TEST_CASE("forces, pressures, powers and energies convert to SI", "[units]") {
  CheckCases({{"3 N", 3.0, kForce},
              {"2 kN", 2000.0, kForce},
              {"1 lbf", 4.4482216152605, kForce},
              {"600 Pa", 600.0, kPressure},
              {"1 kPa", 1000.0, kPressure},
              {"6.1 hPa", 610.0, kPressure},
              {"2 MPa", 2e6, kPressure},
              {"1 bar", 1e5, kPressure},
              {"6 mbar", 600.0, kPressure},
              {"1 atm", 101325.0, kPressure},
              {"1 psi", 6894.757293168361, kPressure},
              {"350 W", 350.0, kPower},
              {"2 kW", 2000.0, kPower},
              {"1 hp", 745.6998715822702, kPower},
              {"5 J", 5.0, kEnergy},
              {"3 kJ", 3000.0, kEnergy},
              {"10 Wh", 36000.0, kEnergy},
              {"0.5 kWh", 1.8e6, kEnergy}});
}

TEST_CASE("electrical units convert to SI", "[units]") {
  CheckCases({{"11.1 V", 11.1, kVoltage},
              {"250 mV", 0.25, kVoltage},
              {"30 A", 30.0, kCurrent},
              {"40 mA", 0.04, kCurrent},
              {"0.1 ohm", 0.1, kResistance},
              {"2 Ω", 2.0, kResistance},
              {"3 kohm", 3000.0, kResistance},
              {"1 H", 1.0, kInductance},
              {"0.2 mH", 2e-4, kInductance}});
}

TEST_CASE("temperatures: K linear, degC and degF affine when alone", "[units]") {
  CheckCases({{"210 K", 210.0, kTemperature},
              {"20 degC", 293.15, kTemperature},
              {"-40 degF", 233.15, kTemperature},
              {"212 degF", 373.15, kTemperature},
              {"0 °C", 273.15, kTemperature},
              {"32 °F", 273.15, kTemperature}});
}

TEST_CASE("affine temperatures inside a compound unit are an error", "[units]") {
  for (const char* bad : {"1 J/(kg degC)", "2 degC/s", "3 degF^2", "4 m degC", "5 degC degC"}) {
    INFO(bad);
    const std::string msg = UnitErrorText(bad);
    CHECK_THAT(msg, Contains("affine temperature unit"));
    CHECK_THAT(msg, Contains("use K"));
  }
  CHECK(ParseQuantity("287 J/(kg K)").dim == kSpecificGasConstant);
}

TEST_CASE("percent and g0 are accepted", "[units]") {
  CheckCases({{"5 %", 0.05, kDimensionless},
              {"12.5%", 0.125, kDimensionless},
              {"3 percent", 0.03, kDimensionless},
              {"2 g0", 2.0 * 9.80665, kAcceleration},
              {"0.7", 0.7, kDimensionless},
              {"10 kt", 18520.0 / 3600.0, kVelocity},
              {"2 L", 2e-3, kVolume},
              {"760 Torr", 101325.0, kPressure}});
}

TEST_CASE("compound units with * / ^ spaces and parentheses", "[units]") {
  CheckCases({{"0.014 kg/m^3", 0.014, kDensity},
              {"N*m", 1.0, kTorque},
              {"N m", 1.0, kTorque},
              {"kg m^2", 1.0, kInertia},
              {"0.02 kg*m^2", 0.02, kInertia},
              {"V s/rad", 1.0, kMotorConstant},
              {"m/s^2", 1.0, kAcceleration},
              {"3.71 m s^-2", 3.71, kAcceleration},
              {"11.2 m/s", 11.2, kVelocity},
              {"36 km/h", 10.0, kVelocity},
              {"500 N/m", 500.0, kStiffness},
              {"20 N s/m", 20.0, kDamping},
              {"2 N m/rad", 2.0, kRotationalStiffness},
              {"0.3 N m s/rad", 0.3, kRotationalDamping},
              {"1.5e-5 Pa s", 1.5e-5, kViscosity},
              {"188.9 J/(kg K)", 188.9, kSpecificGasConstant},
              {"0.05 m^2", 0.05, kAreaDrag},
              {"2 (m/s)^2", 2.0, Dimension{0, 2, -2, 0, 0, 0}},
              {"1 ft^3", 0.3048 * 0.3048 * 0.3048, kVolume},
              {"1 lbf*ft", 4.4482216152605 * 0.3048, kTorque},
              {"5m", 5.0, kLength},
              {"  -2.5e3  mm  ", -2.5, kLength},
              {"+4 s", 4.0, kTime},
              {"2 N·m", 2.0, kTorque},
              {"0.015 kg/m³", 0.015, kDensity},
              {"0.2 kg·m²", 0.2, kInertia},
              {"3 cm²", 3e-4, kArea},
              {"1 m²/s", 1.0, Dimension{0, 2, -1, 0, 0, 0}}});
}

TEST_CASE("bad quantities throw UnitError with the input and the reason", "[units]") {
  CHECK(UnitErrorText("5 mx") == "unknown unit \"mx\" in \"5 mx\" (did you mean \"m\"?)");
  CHECK(UnitErrorText("3 metre") == "unknown unit \"metre\" in \"3 metre\"");
  CHECK(UnitErrorText("2700 rmp") == "unknown unit \"rmp\" in \"2700 rmp\" (did you mean \"rpm\"?)");
  CHECK(UnitErrorText("1 m^") == "bad quantity \"1 m^\": exponent after \"^\" must be an integer");
  CHECK(UnitErrorText("1 m^1.5") ==
        "bad quantity \"1 m^1.5\": exponent after \"^\" must be an integer");
  CHECK(UnitErrorText("1 (m/s") == "bad quantity \"1 (m/s\": missing \")\"");
  CHECK(UnitErrorText("1 m/s)") == "bad quantity \"1 m/s)\": unbalanced \")\"");
  CHECK(UnitErrorText("1 m/") == "bad quantity \"1 m/\": unit expected after operator");
  CHECK(UnitErrorText("") == "bad quantity \"\": empty string");
  CHECK(UnitErrorText("- 3 m") == "bad quantity \"- 3 m\": a number must follow the sign");
  CHECK(UnitErrorText("inf m") == "unknown unit \"inf\" in \"inf m\" (did you mean \"in\"?)");
  CHECK(UnitErrorText("1 m & s") == "bad quantity \"1 m & s\": unexpected \"& s\"");
  // Prefixes apply only where sensible: no kilo-feet, no milli-inch.
  CHECK_THAT(UnitErrorText("1 kft"), Contains("unknown unit \"kft\""));
  CHECK_THAT(UnitErrorText("1 kdeg"), Contains("unknown unit \"kdeg\""));
  CHECK(ParseQuantity("1 min").value_si == 60.0);
}

TEST_CASE("ToSi: numbers are SI, strings must have the expected dimension", "[units]") {
  CHECK(ToSi(nlohmann::json(0.6), kLength) == 0.6);
  CHECK(ToSi(nlohmann::json(3), kAngularVelocity) == 3.0);
  CHECK(ToSi(nlohmann::json("20 ft"), kLength) == Approx(6.096));
  CHECK(ToSi(nlohmann::json("5 %"), kDimensionless) == Approx(0.05));
  CHECK(ToSi(nlohmann::json("0.25"), kDimensionless) == 0.25);
  const auto message = [](const nlohmann::json& v, Dimension d, std::string_view ctx = {}) {
    try {
      ToSi(v, d, ctx);
    } catch (const UnitError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK(message("2 kg", kLength) == "expected a length (m), got kg");
  CHECK(message("50 Hz", kAngularVelocity) == "expected an angular velocity (rad/s), got Hz");
  CHECK(message("5 m/s", kAcceleration) == "expected an acceleration (m/s^2), got m/s");
  CHECK(message("1 kg m^5", kLength) == "expected a length (m), got kg m^5");
  CHECK(message("5 %", kLength) == "expected a length (m), got a dimensionless number");
  CHECK(message("0.3", kLength) ==
        "expected a length (m), got a number without unit: write \"0.3 m\" or the bare number 0.3");
  CHECK(message(true, kMass) == "expected a mass (kg), got true");
  CHECK(message("3 m", kDimensionless, "/gain") == "/gain: expected a dimensionless number, got m");
  CHECK(message("5 mx", kLength) == "unknown unit \"mx\" in \"5 mx\" (did you mean \"m\"?)");
}

TEST_CASE("SiUnitSymbol names derived units and falls back to base units", "[units]") {
  CHECK(SiUnitSymbol(kVelocity) == "m/s");
  CHECK(SiUnitSymbol(kDensity) == "kg/m^3");
  CHECK(SiUnitSymbol(kAngularVelocity) == "rad/s");
  CHECK(SiUnitSymbol(kDimensionless) == "");
  CHECK(SiUnitSymbol(kSpecificGasConstant) == "J/(kg K)");
  CHECK(SiUnitSymbol(kMotorConstant) == "V s/rad");
  CHECK(SiUnitSymbol(kInertia) == "kg m^2");
  CHECK(SiUnitSymbol(Dimension{1, 2, -3, 1, 0, -1}) == "kg m^2 rad/(s^3 A)");
  CHECK(SiUnitSymbol(Dimension{0, 0, 0, 0, -1, 0}) == "1/K");
  CHECK(DescribeDimension(kAngle) == "an angle (rad)");
  CHECK(DescribeDimension(kTorque) == "a torque or energy (N m)");
  CHECK(FormatSi(-0.6, kLength) == "-0.6 m");
  CHECK(FormatSi(2.0, kDimensionless) == "2");
}

TEST_CASE("every named dimension's symbol parses back to the same dimension", "[units]") {
  for (Dimension d : {kLength, kMass, kTime, kAngle, kVelocity, kAngularVelocity, kFrequency,
                      kAcceleration, kAngularAcceleration, kArea, kVolume, kDensity, kForce,
                      kTorque, kPressure, kPower, kEnergy, kVoltage, kCurrent, kResistance,
                      kInductance, kTemperature, kInertia, kStiffness, kDamping,
                      kRotationalStiffness, kRotationalDamping, kMotorConstant, kViscosity,
                      kSpecificGasConstant, Dimension{1, 2, -3, 1, 0, -1}}) {
    INFO(SiUnitSymbol(d));
    const Quantity q = ParseQuantity("1 " + SiUnitSymbol(d));
    CHECK(q.dim == d);
    CHECK(q.value_si == 1.0);
  }
}

TEST_CASE("the table of units in docs/configuration.md matches the parser", "[units][docs]") {
  std::ifstream in(std::string(RS_SOURCE_DIR) + "/docs/configuration.md");
  REQUIRE(in);
  std::string line;
  bool in_table = false;
  int rows = 0, affine = 0;
  while (std::getline(in, line)) {
    if (line.rfind("### Table of units", 0) == 0) in_table = true;
    else if (in_table && line.rfind("##", 0) == 0) break;
    if (!in_table || line.rfind("| `", 0) != 0) continue;
    // | `unit` | dimension | value [si-unit] [(note)] |
    const auto tick = line.find('`', 3);
    const std::string unit = line.substr(3, tick - 3);
    const auto value_start = line.find('|', line.find('|', tick) + 1) + 2;
    std::string value = line.substr(value_start, line.rfind('|') - value_start);
    if (auto paren = value.find(" ("); paren != std::string::npos) value = value.substr(0, paren);
    INFO("docs row: " << line);
    if (value.rfind("T ", 0) == 0 || value.rfind("(T", 0) == 0) {
      ++affine;
      CHECK(ParseQuantity("0 " + unit).dim == kTemperature);
      continue;
    }
    const Quantity documented = ParseQuantity(value);
    const Quantity parsed = ParseQuantity("1 " + unit);
    CHECK(parsed.value_si == Approx(documented.value_si).epsilon(1e-14));
    CHECK(parsed.dim == documented.dim);
    ++rows;
  }
  CHECK(rows >= 60);
  CHECK(affine == 2);
}
