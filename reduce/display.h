#pragma once
// How reduce shows a quantity to a person (terminal, summary.csv, the report page), while every
// stored number stays SI (summary.h5, report.json values, docs/reduce.md "Units").
//
//   value_shown = value_SI / scale,  written with `symbol`
//
// The unit a person reads is the one they wrote in the campaign for that input ("2400 rpm",
// "0.012 kg/m^3": the first quantity string found under the input's trade variable or dispersion),
// else degrees for an angle (rad -> deg, rad/s -> deg/s), else the SI unit itself. Affine units
// (degC, degF) are never chosen: they are no scale.
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config/display_unit.h"
#include "reduce/results.h"

namespace rotorsweep::reduce {

struct ReduceResult;  // reduce/reduce.h

// ChooseDisplayUnit (the shown unit of a column) and UserUnitsByPointer (the unit the campaign wrote
// for each input): core/config/display_unit.h, one copy with plan.csv's units.
using config::ChooseDisplayUnit;
using config::UserUnitsByPointer;

// "2400", "0.012", "-1.5e-05": six significant digits, no trailing zeros.
std::string FormatShown(double value_shown);
// FormatShown(value_si / unit.scale) + " " + unit.symbol (no space when the symbol is empty).
std::string FormatWithUnit(double value_si, const DisplayUnit& unit);
// "kg/m^3" -> "kg/m³", "m^2" -> "m²" (for people; files keep the ASCII symbol).
std::string PrettyUnit(const std::string& symbol);

// Fills what reduce shows beside its SI numbers, after Analyse: each column's display unit, each
// trade cell's design in the user's units with its label ("2400 rpm, 0.012 kg/m³") and level on
// every trade axis, the trade axes themselves, and the provenance's sampling and dispersions.
void DescribeForPeople(ReduceResult& result);

}  // namespace rotorsweep::reduce
