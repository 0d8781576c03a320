// The units people read (core/config/display_unit.h): the campaign's own unit chosen for a column,
// degrees for angles, and the decimal written in that unit reading back to the SI value exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <string>

#include "core/config/display_unit.h"
#include "core/config/units.h"
#include "core/random/random_stream.h"

namespace rotorsweep::config {
namespace {

double Si(const std::string& quantity) { return ParseQuantity(quantity).value_si; }

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

TEST_CASE("ChooseDisplayUnit: the campaign's unit, else degrees for angles, else SI") {
  CHECK(ChooseDisplayUnit("rad/s", "rpm").symbol == "rpm");
  CHECK(ChooseDisplayUnit("rad/s", "rpm").scale == Approx(2 * std::numbers::pi / 60).epsilon(1e-15));
  CHECK(ChooseDisplayUnit("rad/s", "").symbol == "deg/s");
  CHECK(ChooseDisplayUnit("rad", "").symbol == "deg");
  CHECK(ChooseDisplayUnit("kg/m^3", "").symbol == "kg/m^3");
  CHECK(ChooseDisplayUnit("kg/m^3", "").scale == 1.0);
  CHECK(ChooseDisplayUnit("m/s", "kg").symbol == "m/s");   // another dimension: ignored
  CHECK(ChooseDisplayUnit("K", "degC").symbol == "K");     // affine: no scale
  CHECK(ChooseDisplayUnit("", "").symbol.empty());
}

TEST_CASE("UserUnitsByPointer: the first quantity string under each trade variable and dispersion") {
  const auto units = UserUnitsByPointer(nlohmann::json::parse(R"({
    "trade": {"variables": [{"pointer": "/vehicle/rotors/0/speed", "values": ["2400 rpm", "2550 rpm"]}]},
    "dispersions": [{"pointer": "/environment/wind/speed", "distribution": "wind",
                     "speed": {"distribution": "uniform", "min": "0 m/s", "max": "4 m/s"}},
                    {"pointer": "/vehicle/fuselage/mass", "distribution": "percent_of_nominal", "percent": 2}]})"));
  CHECK(units.at("/vehicle/rotors/0/speed") == "rpm");
  CHECK(units.at("/environment/wind/speed") == "m/s");
  CHECK(units.count("/vehicle/fuselage/mass") == 0);
}

TEST_CASE("FormatExactInUnit: the shortest decimal in the shown unit whose product with the unit's SI value is the "
          "SI value bit for bit") {
  const DisplayUnit rpm{"rpm", Si("1 rpm")}, deg{"deg", Si("1 deg")}, si{"kg/m^3", 1.0}, wh{"Wh", Si("1 Wh")};
  CHECK(FormatExactInUnit(Si("2400 rpm"), rpm) == "2400");
  CHECK(FormatExactInUnit(Si("2550 rpm"), rpm) == "2550");
  CHECK(FormatExactInUnit(Si("30 deg"), deg) == "30");  // 0.5235987755982988 / (pi/180) is 29.999999999999996
  CHECK(FormatExactInUnit(Si("0.012 kg/m^3"), si) == "0.012");
  CHECK(FormatExactInUnit(Si("40 Wh"), wh) == "40");
  CHECK(FormatExactInUnit(NAN, rpm) == "nan");
  // Sampled values (no short decimal): still read back exactly, and close to value / scale.
  const random::RandomStream stream(5, 0, "display_unit_test");
  int exact = 0;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    for (const DisplayUnit& unit : {rpm, deg, si, wh}) {
      const double value = (0.5 + stream.UniformAt(k)) * 300 * unit.scale;
      const std::string text = FormatExactInUnit(value, unit);
      const double back = std::stod(text);
      CHECK(back == Approx(value / unit.scale).epsilon(1e-15));
      exact += SameBits(back * unit.scale, value);
    }
  }
  CHECK(exact == 8000);
}

}  // namespace
}  // namespace rotorsweep::config
