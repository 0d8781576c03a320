// The units people read (core/config/display_unit.h).
#include "core/config/display_unit.h"

#include <fmt/core.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <numbers>
#include <optional>

#include "core/config/units.h"

namespace rotorsweep::config {
namespace {

using Json = nlohmann::json;

// The unit symbol of a quantity string ("2400 rpm" -> "rpm", "3m/s" -> "m/s"); "" for a bare number.
std::string UnitOfQuantityString(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.' || s[i] == '-' ||
                          s[i] == '+' || s[i] == 'e' || s[i] == 'E' || s[i] == ' '))
    ++i;
  // An exponent letter followed by a unit letter was the unit's first letter ("2 eV" is no case of ours).
  while (i > 0 && (s[i - 1] == 'e' || s[i - 1] == 'E')) --i;
  std::string u = s.substr(i);
  while (!u.empty() && u.front() == ' ') u.erase(u.begin());
  while (!u.empty() && u.back() == ' ') u.pop_back();
  return u;
}

// The first quantity string with a unit anywhere under `j` (objects in key order, arrays in order).
std::string FirstUnit(const Json& j) {
  if (j.is_string()) {
    try {
      const std::string u = UnitOfQuantityString(j.get<std::string>());
      if (!u.empty()) (void)ParseQuantity("1 " + u);
      return u;
    } catch (const std::exception&) {
      return "";
    }
  }
  if (j.is_object() || j.is_array())
    for (const auto& v : j) {
      if (v.is_string() || v.is_object() || v.is_array()) {
        const std::string u = FirstUnit(v);
        if (!u.empty()) return u;
      }
    }
  return "";
}

std::optional<Quantity> Parse(const std::string& text) {
  try {
    return ParseQuantity(text);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

DisplayUnit ChooseDisplayUnit(const std::string& si_unit, const std::string& user_unit) {
  const auto si = si_unit.empty() ? std::optional<Quantity>(Quantity{1.0, {}}) : Parse("1 " + si_unit);
  if (!user_unit.empty() && si) {
    const auto one = Parse("1 " + user_unit), zero = Parse("0 " + user_unit);
    if (one && zero && one->dim == si->dim && zero->value_si == 0.0 && one->value_si > 0)
      return {user_unit, one->value_si / si->value_si};
  }
  if (si && si->dim == kAngle) return {"deg", std::numbers::pi / 180.0 / si->value_si};
  if (si && si->dim == kAngularVelocity) return {"deg/s", std::numbers::pi / 180.0 / si->value_si};
  return {si_unit, 1.0};
}

std::map<std::string, std::string> UserUnitsByPointer(const Json& campaign) {
  std::map<std::string, std::string> units;
  if (!campaign.is_object()) return units;
  if (campaign.contains("trade") && campaign["trade"].contains("variables"))
    for (const auto& v : campaign["trade"]["variables"])
      if (v.contains("pointer") && v.contains("values")) {
        const std::string u = FirstUnit(v["values"]);
        if (!u.empty()) units.emplace(v["pointer"].get<std::string>(), u);
      }
  if (campaign.contains("dispersions"))
    for (const auto& d : campaign["dispersions"]) {
      if (!d.is_object() || !d.contains("pointer") || !d["pointer"].is_string()) continue;
      Json params = d;
      params.erase("pointer");
      params.erase("distribution");
      params.erase("direction_pointer");
      const std::string u = FirstUnit(params);
      if (!u.empty()) units.emplace(d["pointer"].get<std::string>(), u);
    }
  return units;
}

std::string FormatExactInUnit(double value_si, const DisplayUnit& unit) {
  if (std::isnan(value_si)) return "nan";
  if (std::isinf(value_si)) return value_si > 0 ? "inf" : "-inf";
  const double shown = value_si / unit.scale;
  // The shortest precision whose decimal reads back to value_si; then that decimal's own shortest
  // form ("2400", not "2.4e+03").
  for (int digits = 1; digits <= 17; ++digits) {
    const std::string text = fmt::format("{:.{}g}", shown, digits);
    const double back = std::strtod(text.c_str(), nullptr);
    if (back * unit.scale == value_si) return fmt::format("{}", back);
  }
  // Neighbours of the quotient, in case round-off of the division put it one or two steps off.
  double down = shown, up = shown;
  for (int step = 0; step < 2; ++step) {
    down = std::nextafter(down, -INFINITY);
    up = std::nextafter(up, INFINITY);
    if (down * unit.scale == value_si) return fmt::format("{}", down);
    if (up * unit.scale == value_si) return fmt::format("{}", up);
  }
  return fmt::format("{}", shown);
}

}  // namespace rotorsweep::config
