#include "core/config/units.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "core/config/text.h"
#include "core/math/constants.h"

namespace rotorsweep::config {
namespace {

using rotorsweep::math::kPi;

// How a unit may be combined: affine temperatures only stand alone.
enum class Affine { kNone, kCelsius, kFahrenheit };

struct UnitDef {
  std::string_view name;
  double factor;  // SI value of one unit
  Dimension dim;
  bool prefixable;
  Affine affine = Affine::kNone;
};

// Every unit name the parser knows. Exact names are matched before prefixes, so "min" is the
// minute, "mi" the mile and "nmi" the nautical mile, never milli-inch or nano-mile.
const std::vector<UnitDef>& Units() {
  static const std::vector<UnitDef> units = {
      // length
      {"m", 1.0, kLength, true},
      {"ft", 0.3048, kLength, false},
      {"in", 0.0254, kLength, false},
      {"yd", 0.9144, kLength, false},
      {"mi", 1609.344, kLength, false},
      {"nmi", 1852.0, kLength, false},
      {"au", 149597870700.0, kLength, false},
      // mass
      {"g", 1e-3, kMass, true},
      {"t", 1000.0, kMass, false},
      {"lb", 0.45359237, kMass, false},
      {"lbm", 0.45359237, kMass, false},
      // time
      {"s", 1.0, kTime, true},
      {"min", 60.0, kTime, false},
      {"h", 3600.0, kTime, false},
      {"hr", 3600.0, kTime, false},
      {"day", 86400.0, kTime, false},
      {"sol", 88775.244, kTime, false},  // Mars mean solar day
      // angle
      {"rad", 1.0, kAngle, true},
      {"deg", kPi / 180.0, kAngle, false},
      {"°", kPi / 180.0, kAngle, false},
      {"rev", 2.0 * kPi, kAngle, false},
      {"arcmin", kPi / 180.0 / 60.0, kAngle, false},
      {"arcsec", kPi / 180.0 / 3600.0, kAngle, false},
      // angular velocity, frequency
      {"rpm", 2.0 * kPi / 60.0, kAngularVelocity, false},
      {"Hz", 1.0, kFrequency, true},
      // velocity, acceleration
      {"kn", 1852.0 / 3600.0, kVelocity, false},
      {"kt", 1852.0 / 3600.0, kVelocity, false},
      {"mph", 1609.344 / 3600.0, kVelocity, false},
      {"g0", 9.80665, kAcceleration, false},
      // volume
      {"L", 1e-3, kVolume, true},
      // force
      {"N", 1.0, kForce, true},
      {"lbf", 4.4482216152605, kForce, false},
      // pressure
      {"Pa", 1.0, kPressure, true},
      {"bar", 1e5, kPressure, true},
      {"atm", 101325.0, kPressure, false},
      {"psi", 6894.757293168361, kPressure, false},
      {"Torr", 101325.0 / 760.0, kPressure, false},
      // power, energy
      {"W", 1.0, kPower, true},
      {"hp", 745.6998715822702, kPower, false},
      {"J", 1.0, kEnergy, true},
      {"Wh", 3600.0, kEnergy, true},
      // electrical
      {"V", 1.0, kVoltage, true},
      {"A", 1.0, kCurrent, true},
      {"ohm", 1.0, kResistance, true},
      {"Ω", 1.0, kResistance, true},
      {"H", 1.0, kInductance, true},
      // temperature
      {"K", 1.0, kTemperature, false},
      {"degC", 1.0, kTemperature, false, Affine::kCelsius},
      {"°C", 1.0, kTemperature, false, Affine::kCelsius},
      {"degF", 5.0 / 9.0, kTemperature, false, Affine::kFahrenheit},
      {"°F", 5.0 / 9.0, kTemperature, false, Affine::kFahrenheit},
      // dimensionless
      {"%", 0.01, kDimensionless, false},
      {"percent", 0.01, kDimensionless, false},
  };
  return units;
}

struct Prefix {
  std::string_view name;
  double factor;
};

// Longest first so "µ" (two bytes) and "da" are tried before one-letter prefixes.
constexpr std::array<Prefix, 11> kPrefixes = {{
    {"µ", 1e-6},  // micro sign U+00B5
    {"μ", 1e-6},  // Greek mu U+03BC
    {"n", 1e-9},
    {"u", 1e-6},
    {"m", 1e-3},
    {"c", 1e-2},
    {"h", 1e2},
    {"k", 1e3},
    {"M", 1e6},
    {"G", 1e9},
    {"p", 1e-12},
}};

struct Lookup {
  double factor;
  Dimension dim;
  Affine affine;
};

std::optional<Lookup> FindUnit(std::string_view name) {
  for (const UnitDef& u : Units()) {
    if (u.name == name) return Lookup{u.factor, u.dim, u.affine};
  }
  for (const Prefix& p : kPrefixes) {
    if (name.size() <= p.name.size() || name.substr(0, p.name.size()) != p.name) continue;
    const std::string_view rest = name.substr(p.name.size());
    for (const UnitDef& u : Units()) {
      if (u.prefixable && u.name == rest) return Lookup{p.factor * u.factor, u.dim, u.affine};
    }
  }
  return std::nullopt;
}

std::string UnknownUnitMessage(std::string_view name, std::string_view text) {
  std::vector<std::string> names;
  for (const UnitDef& u : Units()) names.emplace_back(u.name);
  for (const char* extra : {"km", "cm", "mm", "um", "kg", "mg", "ms", "us", "kHz", "kN", "kPa",
                            "hPa", "MPa", "mbar", "kW", "kJ", "kWh", "mV", "mA", "mH", "mrad"}) {
    names.emplace_back(extra);
  }
  std::string msg = fmt::format("unknown unit \"{}\" in \"{}\"", name, text);
  if (auto hint = ClosestMatch(name, names)) msg += fmt::format(" (did you mean \"{}\"?)", *hint);
  return msg;
}

// Recursive-descent parser over the unit part of a quantity.
class UnitParser {
 public:
  UnitParser(std::string_view unit, std::string_view whole) : s_(unit), whole_(whole) {}

  Quantity ParseAll() {
    SkipSpace();
    Quantity q{1.0, kDimensionless};
    if (pos_ == s_.size()) return q;
    // A lone affine temperature is the only place degC/degF are legal.
    const std::string_view trimmed = Trim(s_);
    if (auto u = FindUnit(trimmed); u && u->affine != Affine::kNone) {
      affine_alone_ = u->affine;
      return {1.0, kTemperature};
    }
    q = ParseExpr();
    SkipSpace();
    if (pos_ != s_.size()) {
      if (s_[pos_] == ')') Fail("unbalanced \")\"");
      Fail(fmt::format("unexpected \"{}\"", s_.substr(pos_)));
    }
    return q;
  }

  Affine affine_alone() const { return affine_alone_; }

 private:
  [[noreturn]] void Fail(const std::string& why) const {
    throw UnitError(fmt::format("bad quantity \"{}\": {}", whole_, why));
  }

  void SkipSpace() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
  }

  Quantity ParseExpr() {
    SkipSpace();
    Quantity acc{1.0, kDimensionless};
    bool divide = false;
    if (pos_ < s_.size() && s_[pos_] == '/') {
      divide = true;
      ++pos_;
    }
    while (true) {
      const Quantity f = ParseFactor();
      if (divide) {
        acc.value_si /= f.value_si;
        acc.dim = acc.dim / f.dim;
      } else {
        acc.value_si *= f.value_si;
        acc.dim = acc.dim * f.dim;
      }
      // Operator: '*', '/', or whitespace followed by another factor (implicit product).
      const std::size_t before = pos_;
      SkipSpace();
      if (pos_ == s_.size() || s_[pos_] == ')') return acc;
      if (s_[pos_] == '*') {
        divide = false;
        ++pos_;
      } else if (At(kMiddleDot)) {
        divide = false;
        pos_ += kMiddleDot.size();
      } else if (s_[pos_] == '/') {
        divide = true;
        ++pos_;
      } else if (pos_ > before) {
        divide = false;
      } else {
        Fail(fmt::format("unexpected \"{}\"", s_.substr(pos_)));
      }
      SkipSpace();
    }
  }

  Quantity ParseFactor() {
    Quantity base = ParsePrimary();
    const std::size_t after_primary = pos_;
    SkipSpace();
    if (pos_ >= s_.size() || s_[pos_] != '^') {
      pos_ = after_primary;  // the blank, if any, is an implicit product
    } else {
      ++pos_;
      SkipSpace();
      int sign = 1;
      if (pos_ < s_.size() && (s_[pos_] == '-' || s_[pos_] == '+')) {
        sign = s_[pos_] == '-' ? -1 : 1;
        ++pos_;
      }
      const std::size_t start = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
      if (pos_ == start) Fail("exponent after \"^\" must be an integer");
      if (pos_ < s_.size() && s_[pos_] == '.') Fail("exponent after \"^\" must be an integer");
      int n = 0;
      std::from_chars(s_.data() + start, s_.data() + pos_, n);
      n *= sign;
      base.value_si = std::pow(base.value_si, n);
      base.dim = base.dim.Pow(n);
    }
    return base;
  }

  Quantity ParsePrimary() {
    SkipSpace();
    if (pos_ == s_.size()) Fail("unit expected after operator");
    const char c = s_[pos_];
    if (c == '(') {
      ++pos_;
      Quantity q = ParseExpr();
      SkipSpace();
      if (pos_ == s_.size() || s_[pos_] != ')') Fail("missing \")\"");
      ++pos_;
      return q;
    }
    if (c == '1') {
      ++pos_;
      return {1.0, kDimensionless};
    }
    const std::size_t start = pos_;
    while (pos_ < s_.size() && !At(kMiddleDot) && !At(kSquared) && !At(kCubed) &&
           IsNameChar(s_[pos_], pos_ == start)) {
      ++pos_;
    }
    if (pos_ == start) Fail(fmt::format("unexpected \"{}\"", s_.substr(pos_)));
    const std::string_view name = s_.substr(start, pos_ - start);
    auto u = FindUnit(name);
    if (!u) throw UnitError(UnknownUnitMessage(name, whole_));
    // Superscript powers as pasted from documents: m², m³.
    for (const auto& [sup, n] : {std::pair{kSquared, 2}, std::pair{kCubed, 3}}) {
      if (At(sup) && u->affine == Affine::kNone) {
        pos_ += sup.size();
        u->factor = std::pow(u->factor, n);
        u->dim = u->dim.Pow(n);
        break;
      }
    }
    if (u->affine != Affine::kNone) {
      Fail(fmt::format(
          "\"{}\" is an affine temperature unit and may only be the whole unit of a temperature "
          "value (e.g. \"20 {}\"); for a temperature difference inside a compound unit use K "
          "(1 K = 1 degC = 1.8 degF)",
          name, name));
    }
    return {u->factor, u->dim};
  }

  static constexpr std::string_view kMiddleDot = "\u00B7";  // N·m
  static constexpr std::string_view kSquared = "\u00B2";
  static constexpr std::string_view kCubed = "\u00B3";

  bool At(std::string_view token) const { return s_.substr(pos_, token.size()) == token; }

  static bool IsNameChar(char ch, bool first) {
    const auto u = static_cast<unsigned char>(ch);
    if (u >= 0x80) return true;  // UTF-8: Ω, µ, °
    if ((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_' || ch == '%') return true;
    return !first && ch >= '0' && ch <= '9';
  }

  std::string_view s_;
  std::string_view whole_;
  std::size_t pos_ = 0;
  Affine affine_alone_ = Affine::kNone;
};

struct NamedDimension {
  Dimension dim;
  std::string_view name;
  std::string_view symbol;
};

// First match wins for the name; torque and energy share a dimension.
constexpr std::array<NamedDimension, 30> kNamed = {{
    {kLength, "length", "m"},
    {kMass, "mass", "kg"},
    {kTime, "time", "s"},
    {kAngle, "angle", "rad"},
    {kTemperature, "temperature", "K"},
    {kCurrent, "current", "A"},
    {kVelocity, "velocity", "m/s"},
    {kAngularVelocity, "angular velocity", "rad/s"},
    {kFrequency, "frequency", "Hz"},
    {kAcceleration, "acceleration", "m/s^2"},
    {kAngularAcceleration, "angular acceleration", "rad/s^2"},
    {kArea, "area", "m^2"},
    {kVolume, "volume", "m^3"},
    {kDensity, "density", "kg/m^3"},
    {kForce, "force", "N"},
    {kTorque, "torque or energy", "N m"},
    {kPressure, "pressure", "Pa"},
    {kPower, "power", "W"},
    {kVoltage, "voltage", "V"},
    {kResistance, "resistance", "ohm"},
    {kInductance, "inductance", "H"},
    {kInertia, "moment of inertia", "kg m^2"},
    {kStiffness, "stiffness", "N/m"},
    {kDamping, "damping coefficient", "N s/m"},
    {kRotationalStiffness, "rotational stiffness", "N m/rad"},
    {kRotationalDamping, "rotational damping coefficient", "N m s/rad"},
    {kMotorConstant, "motor constant", "V s/rad"},
    {kViscosity, "dynamic viscosity", "Pa s"},
    {kSpecificGasConstant, "specific gas constant", "J/(kg K)"},
    {Dimension{0, 2, -2, 0, 0, 0}, "specific energy", "J/kg"},
}};

std::string BaseSymbol(Dimension d) {
  struct Base {
    int exp;
    std::string_view sym;
  };
  const std::array<Base, 6> bases = {{{d.mass, "kg"},
                                      {d.length, "m"},
                                      {d.angle, "rad"},
                                      {d.time, "s"},
                                      {d.temperature, "K"},
                                      {d.current, "A"}}};
  std::vector<std::string> num, den;
  for (const Base& b : bases) {
    const int e = std::abs(b.exp);
    if (b.exp == 0) continue;
    std::string term(b.sym);
    if (e != 1) term += fmt::format("^{}", e);
    (b.exp > 0 ? num : den).push_back(term);
  }
  std::string out = num.empty() ? std::string("1") : Join(num, " ");
  if (den.size() == 1) out += "/" + den[0];
  if (den.size() > 1) out += "/(" + Join(den, " ") + ")";
  return out;
}

}  // namespace

std::string SiUnitSymbol(Dimension dim) {
  if (dim == kDimensionless) return "";
  for (const NamedDimension& n : kNamed) {
    if (n.dim == dim) return std::string(n.symbol);
  }
  return BaseSymbol(dim);
}

std::string DescribeDimension(Dimension dim) {
  if (dim == kDimensionless) return "a dimensionless number";
  for (const NamedDimension& n : kNamed) {
    if (n.dim == dim) {
      const char first = n.name.front();
      const bool vowel = first == 'a' || first == 'e' || first == 'i' || first == 'o' || first == 'u';
      return fmt::format("{} {} ({})", vowel ? "an" : "a", n.name, n.symbol);
    }
  }
  return fmt::format("a quantity in {}", BaseSymbol(dim));
}

Quantity ParseQuantity(std::string_view text) {
  const std::string whole(Trim(text));
  std::string_view s = whole;
  if (s.empty()) throw UnitError("bad quantity \"\": empty string");
  // Number: optional sign, then digits or '.', parsed by from_chars (so "inf" and "nan" are not
  // numbers here and "in" stays the inch).
  double value = 1.0;
  std::size_t pos = 0;
  bool negative = false;
  if (s[0] == '+' || s[0] == '-') {
    negative = s[0] == '-';
    pos = 1;
  }
  const bool has_number =
      pos < s.size() && ((s[pos] >= '0' && s[pos] <= '9') || s[pos] == '.');
  if (pos == 1 && !has_number) {
    throw UnitError(fmt::format("bad quantity \"{}\": a number must follow the sign", whole));
  }
  if (has_number) {
    const char* begin = s.data() + pos;
    const auto [ptr, ec] = std::from_chars(begin, s.data() + s.size(), value);
    if (ec != std::errc()) {
      throw UnitError(fmt::format("bad quantity \"{}\": cannot read the number", whole));
    }
    pos = static_cast<std::size_t>(ptr - s.data());
    if (negative) value = -value;
  }
  if (!std::isfinite(value)) {
    throw UnitError(fmt::format("bad quantity \"{}\": the number is not finite", whole));
  }
  UnitParser parser(s.substr(pos), whole);
  Quantity unit = parser.ParseAll();
  switch (parser.affine_alone()) {
    case Affine::kCelsius:
      return {value + 273.15, kTemperature};
    case Affine::kFahrenheit:
      return {(value - 32.0) * 5.0 / 9.0 + 273.15, kTemperature};
    case Affine::kNone:
      break;
  }
  return {value * unit.value_si, unit.dim};
}

double ToSi(const nlohmann::json& value, Dimension expected, std::string_view context) {
  const std::string prefix = context.empty() ? std::string() : fmt::format("{}: ", context);
  if (value.is_number()) return value.get<double>();
  if (!value.is_string()) {
    throw UnitError(fmt::format("{}expected {}, got {}", prefix, DescribeDimension(expected),
                                DescribeJsonValue(value)));
  }
  Quantity q;
  try {
    q = ParseQuantity(value.get_ref<const std::string&>());
  } catch (const UnitError& e) {
    throw UnitError(prefix + e.what());
  }
  if (q.dim == expected) return q.value_si;
  const std::string& text = value.get_ref<const std::string&>();
  if (q.dim == kDimensionless) {
    // A string with a number but no unit: ambiguous, so ask for either form explicitly.
    const bool unitless_number = !Trim(text).empty() && text.find_first_of(
        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ%()") == std::string::npos;
    if (unitless_number) {
      throw UnitError(fmt::format(
          "{}expected {}, got a number without unit: write \"{} {}\" or the bare number {}",
          prefix, DescribeDimension(expected), Trim(text), SiUnitSymbol(expected), Trim(text)));
    }
    throw UnitError(fmt::format("{}expected {}, got a dimensionless number", prefix,
                                DescribeDimension(expected)));
  }
  throw UnitError(
      fmt::format("{}expected {}, got {}", prefix, DescribeDimension(expected), SiUnitSymbol(q.dim)));
}

std::string FormatSi(double value_si, Dimension dim, bool short_form) {
  std::string number = short_form ? fmt::format("{:.6g}", value_si) : fmt::format("{}", value_si);
  const std::string sym = SiUnitSymbol(dim);
  return sym.empty() ? number : number + " " + sym;
}

}  // namespace rotorsweep::config
