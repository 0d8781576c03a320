#pragma once
// How a quantity is shown to a person (plan.csv, summary.csv, the terminal, the report page) while
// every stored number stays SI:
//
//   value_shown = value_SI / scale,  written with `symbol`
//
// The unit a person reads is the one they wrote in the campaign for that input ("2400 rpm",
// "0.012 kg/m^3": the first quantity string found under the input's trade variable or dispersion),
// else degrees for an angle (rad -> deg, rad/s -> deg/s), else the SI unit itself. Affine units
// (degC, degF) are never chosen: they are no scale. One copy, used by dispersions (plan.csv) and
// reduce (summary.csv, report).
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace rotorsweep::config {

// How a person reads a quantity: shown = SI / scale, with `symbol`.
struct DisplayUnit {
  std::string symbol;  // ASCII as the user wrote it ("rpm", "kg/m^3", "deg"); "" for a number
  double scale = 1.0;  // SI value of one `symbol`
};

// The shown unit of a column whose SI unit is `si_unit` ("rad", "m/s", "" for a number), given the
// unit the user wrote for it ("" when none). A user unit of another dimension than si_unit, or one
// that does not parse, is ignored.
DisplayUnit ChooseDisplayUnit(const std::string& si_unit, const std::string& user_unit);

// The unit symbol of the first quantity string ("2400 rpm" -> "rpm") under each input pointer of
// the normalised campaign: trade variables' values, then each dispersion's parameters (nested
// objects such as a wind's "speed" included; a wind's direction pointer gets no unit: it is drawn
// in radians). Pointer -> symbol.
std::map<std::string, std::string> UserUnitsByPointer(const nlohmann::json& campaign);

// `value_si` in `unit` as the shortest decimal d (at most 17 significant digits) whose double
// times unit.scale is value_si bit for bit, so a reader that multiplies by the unit's SI value
// gets the SI number back exactly ("2400" for 251.32741228718345 rad/s in rpm, "30" for 30 deg).
// When no such decimal exists (a unit larger than SI can skip doubles), the shortest round-trip
// form of value_si / scale. Not finite: "nan", "inf", "-inf".
std::string FormatExactInUnit(double value_si, const DisplayUnit& unit);

}  // namespace rotorsweep::config
