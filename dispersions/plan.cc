#include "dispersions/plan.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "core/math/constants.h"
#include "core/config/display_unit.h"
#include "core/config/error.h"
#include "core/config/schema.h"
#include "core/config/text.h"
#include "core/config/units.h"
#include "core/random/random_stream.h"
#include "core/scenario/scenario_schema.h"
#include "dispersions/correlation.h"
#include "dispersions/distributions.h"
#include "dispersions/samplers.h"

namespace rotorsweep::dispersions {
namespace {

using config::ConfigError;
using config::Dimension;
using config::Kind;
using config::Schema;
using nlohmann::json;

using rotorsweep::math::kPi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Collects every error of a campaign with its pointer.
struct Errors {
  std::string file;
  std::vector<ConfigError> list;
  void Add(const std::string& pointer, const std::string& message) {
    list.push_back(ConfigError{file, pointer, message});
  }
};

std::string Token(std::string_view t) { return config::PointerToken(t); }

// The deepest existing prefix of `pointer` and the closest option name there: a did-you-mean.
std::string Suggest(const Schema& root, const std::string& pointer, const json& base) {
  std::vector<std::string> tokens;
  try {
    tokens = config::SplitPointer(pointer);
  } catch (const std::invalid_argument&) {
    return "";
  }
  std::string prefix;
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string next = prefix + Token(tokens[i]);
    if (config::Find(root, next, &base)) {
      prefix = next;
      continue;
    }
    const Schema* parent = config::Find(root, prefix, &base);
    std::vector<std::string> names;
    if (parent->kind() == Kind::kObject) {
      for (const auto& f : parent->fields()) names.push_back(f.first);
    } else if (parent->kind() == Kind::kVariant) {
      const Schema* alt = nullptr;
      try {
        const json& here = base.at(json::json_pointer(prefix));
        if (here.is_object() && here.contains(parent->discriminator()) &&
            here[parent->discriminator()].is_string()) {
          alt = parent->alternative(here[parent->discriminator()].get<std::string>());
        }
      } catch (const json::exception&) {
        // No such value in the scenario (an index past the end): hints from every alternative.
      }
      for (const auto& a : parent->fields()) {
        if (alt && &a.second != alt) continue;
        for (const auto& f : a.second.fields()) names.push_back(f.first);
      }
    }
    const auto hint = config::ClosestMatch(tokens[i], names);
    if (!hint) return "";
    std::string candidate = prefix + Token(*hint);
    std::string full = candidate;
    for (std::size_t j = i + 1; j < tokens.size(); ++j) full += Token(tokens[j]);
    return config::Find(root, full, &base) ? full : candidate;
  }
  return "";
}

// The schema node of a scenario option, or an error at `where` (the campaign pointer of the
// pointer string). Also requires the value's container to exist in the base scenario.
const Schema* ResolveTarget(const std::string& pointer, const json& base, const std::string& where,
                            Errors& errors) {
  if (pointer == "/seed" || pointer == "/run_id") {
    errors.Add(where, fmt::format("\"{}\" is set by the campaign for every run (sampling.seed and "
                                  "the run index); it cannot be dispersed or traded", pointer));
    return nullptr;
  }
  const Schema& root = scenario::ScenarioSchema();
  const Schema* s = pointer.empty() ? nullptr : config::Find(root, pointer, &base);
  if (!s) {
    std::string msg = fmt::format("\"{}\" names no scenario option", pointer);
    if (pointer.empty() || pointer[0] != '/') {
      msg += " (a pointer starts with \"/\", e.g. \"/environment/wind/speed\")";
    } else if (const std::string hint = Suggest(root, pointer, base); !hint.empty()) {
      msg += fmt::format(" (did you mean {}?)", hint);
    }
    errors.Add(where, msg);
    return nullptr;
  }
  // The container must exist (array elements are never created); the value itself may be an
  // absent optional field.
  // The deepest existing prefix says what is missing: an array element or an object.
  const json::json_pointer jp(pointer);
  json::json_pointer missing = jp;
  while (!missing.empty() && !base.contains(missing.parent_pointer())) missing = missing.parent_pointer();
  const json::json_pointer parent = missing.parent_pointer();
  if (missing != jp || (base.at(parent).is_array() && !base.contains(jp))) {
    const json& container = base.at(parent);
    if (container.is_array()) {
      errors.Add(where, fmt::format("\"{}\": {} has {} items in the scenario", pointer,
                                    parent.to_string(), container.size()));
    } else {
      errors.Add(where, fmt::format("\"{}\": the scenario has no {}", pointer, missing.to_string()));
    }
    return nullptr;
  }
  if (!(base.at(parent).is_object() || base.at(parent).is_array())) {
    errors.Add(where, fmt::format("\"{}\": {} is not an object in the scenario", pointer,
                                  parent.to_string()));
    return nullptr;
  }
  return s;
}

bool IsScalarTarget(const Schema& s) {
  return s.kind() == Kind::kNumber || s.kind() == Kind::kInteger;
}

// A quantity parameter in the target's dimension (a Json node of the schema: a number, a quantity
// string, or anything else, checked here); nullopt (and an error) when absent, null or bad.
std::optional<double> Param(const json& obj, const char* key, Dimension dim,
                            const std::string& where, Errors& errors,
                            std::optional<double> fallback = std::nullopt) {
  const std::string ptr = where + Token(key);
  if (!obj.contains(key) || obj[key].is_null()) {
    if (fallback) return fallback;
    errors.Add(ptr, "is required");
    return std::nullopt;
  }
  try {
    const double v = config::ToSi(obj[key], dim);
    if (!std::isfinite(v)) {
      errors.Add(ptr, "must be finite");
      return std::nullopt;
    }
    return v;
  } catch (const std::exception& e) {
    errors.Add(ptr, e.what());
    return std::nullopt;
  }
}

// A scalar distribution from its normalized campaign object `d` (at `where`) for a target of
// `dim`: the quantity parameters are converted and the distribution's own rules checked here;
// dimensionless parameters (sigma_log, alpha, beta, shape, weights) the schema checked.
std::optional<ScalarDistribution> ParseScalar(const json& d, Dimension dim, bool integer_target,
                                              const std::string& where, Errors& errors) {
  const std::string type = d.at("distribution").get<std::string>();
  const std::size_t before = errors.list.size();
  const auto P = [&](const char* key, std::optional<double> fallback = std::nullopt) {
    return Param(d, key, dim, where, errors, fallback);
  };
  std::optional<ScalarDistribution> out;
  // Each factory's rule failure is reported at the parameter it concerns.
  const auto make = [&](const char* blame, auto&& factory) {
    if (errors.list.size() != before) return;
    try {
      out = factory();
    } catch (const std::invalid_argument& e) {
      errors.Add(where + (blame[0] ? Token(blame) : ""), e.what());
    }
  };
  if (integer_target && type != "constant" && type != "choice" && type != "uniform_integer") {
    errors.Add(where + "/distribution",
               fmt::format("\"{}\" on an integer option: use uniform_integer, choice or constant",
                           type));
    return std::nullopt;
  }
  if (type == "constant") {
    const auto v = P("value");
    make("value", [&] { return ScalarDistribution::Constant(*v); });
  } else if (type == "uniform") {
    const auto a = P("min"), b = P("max");
    make("max", [&] { return ScalarDistribution::Uniform(*a, *b); });
  } else if (type == "normal") {
    const auto m = P("mean"), s = P("stddev");
    make("stddev", [&] { return ScalarDistribution::Normal(*m, *s); });
  } else if (type == "truncated_normal") {
    const auto m = P("mean"), s = P("stddev"), a = P("min", -kInf), b = P("max", kInf);
    if (errors.list.size() == before && s && !(*s > 0)) {
      errors.Add(where + "/stddev", fmt::format("must be > 0, got {}", *s));
    }
    make("", [&] { return ScalarDistribution::TruncatedNormal(*m, *s, *a, *b); });
  } else if (type == "lognormal") {
    const auto m = P("median");
    const double s = d.at("sigma_log").get<double>();
    make("median", [&] { return ScalarDistribution::Lognormal(*m, s); });
  } else if (type == "triangular") {
    const auto a = P("min"), c = P("mode"), b = P("max");
    make("", [&] { return ScalarDistribution::Triangular(*a, *c, *b); });
  } else if (type == "beta") {
    const double al = d.at("alpha").get<double>(), be = d.at("beta").get<double>();
    const auto a = P("min"), b = P("max");
    make("", [&] { return ScalarDistribution::Beta(al, be, *a, *b); });
  } else if (type == "weibull") {
    const double k = d.at("shape").get<double>();
    const auto l = P("scale"), x0 = P("location");
    make("", [&] { return ScalarDistribution::Weibull(k, *l, *x0); });
  } else if (type == "choice") {
    std::vector<double> values, weights;
    const json& listed = d.at("values");
    for (std::size_t i = 0; i < listed.size(); ++i) {
      const std::string p = where + "/values/" + std::to_string(i);
      try {
        const double v = config::ToSi(listed[i], dim);
        if (integer_target && v != std::floor(v)) {
          errors.Add(p, fmt::format("must be an integer for an integer option, got {}", v));
        }
        values.push_back(v);
      } catch (const std::exception& e) {
        errors.Add(p, e.what());
      }
    }
    if (d.contains("weights")) weights = d["weights"].get<std::vector<double>>();
    make("weights", [&] { return ScalarDistribution::Choice(values, weights); });
  } else {  // "uniform_integer", the schema's last scalar alternative
    make("max", [&] {
      return ScalarDistribution::UniformInteger(d.at("min").get<std::int64_t>(),
                                                d.at("max").get<std::int64_t>());
    });
  }
  return out;
}

// One output value of a dispersion: written at `pointer`, checked against `target`'s bounds.
struct Output {
  PlanInput input;
  const Schema* target = nullptr;
};

struct Dispersion {
  enum class Type { kScalar, kPercent, kWind, kCone, kRotation } type = Type::kScalar;
  std::string where;  // "/dispersions/3"
  std::string pointer;
  ScalarDistribution dist;       // scalar; percent: the relative deviation; wind: speed
  ScalarDistribution direction;  // wind
  bool wrap_direction = false;
  double nominal = 0.0;          // percent
  Eigen::Vector3d nominal_vec = Eigen::Vector3d::Zero();  // rotation
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        // cone
  double cos_half_angle = 1.0;
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();        // rotation
  bool rotate_direction = false;
  int first_dim = 0;
  int dims = 0;
  int first_output = 0;
  int outputs = 0;
};

std::optional<Eigen::Vector3d> Vec3(const json& v) {
  if (!v.is_array() || v.size() != 3) return std::nullopt;
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number()) return std::nullopt;
    out(i) = v[i].get<double>();
  }
  return out;
}

Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

// Maps the dispersion's slice of one U row to its output values.
void Evaluate(const Dispersion& d, const double* u, double* out) {
  switch (d.type) {
    case Dispersion::Type::kScalar:
      out[0] = d.dist.Quantile(d.dims ? u[0] : 0.5);
      break;
    case Dispersion::Type::kPercent:
      out[0] = d.nominal * (1.0 + d.dist.Quantile(u[0]));
      break;
    case Dispersion::Type::kWind: {
      int k = 0;
      out[0] = d.dist.Quantile(d.dist.dimensions() ? u[k++] : 0.5);
      double dir = d.direction.Quantile(d.direction.dimensions() ? u[k] : 0.5);
      if (d.wrap_direction) {
        dir = std::fmod(dir, 2 * kPi);
        if (dir < 0) dir += 2 * kPi;
      }
      out[1] = dir;
      break;
    }
    case Dispersion::Type::kCone: {
      // Uniform on the cap: cos(theta) uniform in [cos(half_angle), 1], azimuth uniform.
      const double c = 1.0 - u[0] * (1.0 - d.cos_half_angle);
      const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
      const double psi = 2 * kPi * u[1];
      const Eigen::Vector3d a = d.axis;
      const Eigen::Vector3d helper =
          std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d e1 = a.cross(helper).normalized();
      const Eigen::Vector3d e2 = a.cross(e1);
      const Eigen::Vector3d v = c * a + s * (std::cos(psi) * e1 + std::sin(psi) * e2);
      for (int i = 0; i < 3; ++i) out[i] = v(i);
      break;
    }
    case Dispersion::Type::kRotation: {
      Eigen::Vector3d phi;
      for (int i = 0; i < 3; ++i) phi(i) = d.sigma(i) * random::InverseNormalCdf(u[i]);
      const Eigen::Vector3d v =
          d.rotate_direction ? Eigen::Vector3d(RotationFromVector(phi) * d.nominal_vec)
                             : Eigen::Vector3d(d.nominal_vec + phi);
      for (int i = 0; i < 3; ++i) out[i] = v(i);
      break;
    }
  }
}

std::string BoundRule(const Schema& s, double v) {
  if (s.min() && v < *s.min()) return fmt::format(">= {}", config::FormatSi(*s.min(), s.dimension()));
  if (s.max() && v > *s.max()) return fmt::format("<= {}", config::FormatSi(*s.max(), s.dimension()));
  if (s.greater() && !(v > *s.greater())) return fmt::format("> {}", config::FormatSi(*s.greater(), s.dimension()));
  if (s.less() && !(v < *s.less())) return fmt::format("< {}", config::FormatSi(*s.less(), s.dimension()));
  return "";
}

std::string Unit(const Schema& s) { return config::SiUnitSymbol(s.dimension()); }

}  // namespace

std::string InputName(std::string_view pointer) {
  std::string name(pointer.size() && pointer[0] == '/' ? pointer.substr(1) : pointer);
  std::replace(name.begin(), name.end(), '/', '.');
  return name;
}

namespace {

// Scenario pointer -> the campaign pointer that writes it: a pointer is dispersed or traded once.
struct Claims {
  std::map<std::string, std::string> by_pointer;
  bool Claim(const std::string& pointer, const std::string& where, Errors& errors) {
    const auto [it, fresh] = by_pointer.emplace(pointer, where);
    if (!fresh) {
      errors.Add(where, fmt::format("\"{}\" is already dispersed by {}", pointer, it->second));
    }
    return fresh;
  }
};

// The dispersions section, resolved against the scenario: what each dispersion writes (outputs)
// and draws (uniform dimensions, each on its pointer's stream).
struct DispersionTable {
  std::vector<Dispersion> disps;
  std::vector<Output> outputs;
  std::vector<UniformDimension> dims;
  std::map<std::string, int> corr_dim;  // correlatable pointer -> dimension

  void AddOutput(const std::string& pointer, const std::string& name, const Schema* target) {
    outputs.push_back({{name, pointer, Unit(*target), "dispersion", "", 1.0}, target});
  }
  void AddDim(const std::string& pointer, std::uint64_t index) {
    dims.push_back({"dispersion:" + pointer, index});
  }
};

// --- sampling: the rules the schema cannot see ---
void CheckSampling(const SamplingSpec& s, Errors& errors) {
  // The schema bounds seed, runs and levels from below; an integer beyond 2^63 - 1 passes it and
  // reads back out of range (seed) or negative (runs, levels).
  if (s.seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    errors.Add("/sampling/seed", "must be an integer >= 0");
  }
  if (s.runs < 1) errors.Add("/sampling/runs", fmt::format("must be >= 1, got {}", s.runs));
  if (s.levels < 1) errors.Add("/sampling/levels", fmt::format("must be >= 1, got {}", s.levels));
  if (s.method == SamplingMethod::kOneAtATime && !(s.low < s.high)) {
    errors.Add("/sampling/low", fmt::format("need 0 < low < high < 1, got {} and {}", s.low, s.high));
  }
}

// --- dispersions, one kind each; false: refused (errors added) ---

// cone or rotation on a 3-vector option.
bool ReadVectorDispersion(const json& item, const std::string& type, const Schema& target,
                          const json& base, Dispersion& d, Errors& errors) {
  const std::string& where = d.where;
  const bool vec3 = target.kind() == Kind::kVector && target.vector_size() == 3;
  const bool angle = vec3 && target.dimension() == config::kAngle;
  const bool direction = vec3 && target.dimension() == config::kDimensionless;
  if (!(direction || (type == "rotation" && angle))) {
    errors.Add(where + "/pointer",
               fmt::format("\"{}\" is a {} option; {} needs a dimensionless 3-vector{}", d.pointer,
                           target.TypeName(), type,
                           type == "rotation" ? " or a 3-vector of angles" : ""));
    return false;
  }
  const std::size_t before = errors.list.size();
  const json& nominal =
      base.contains(json::json_pointer(d.pointer)) ? base.at(json::json_pointer(d.pointer)) : json();
  const auto nominal_vec = Vec3(nominal);
  if (type == "cone") {
    d.type = Dispersion::Type::kCone;
    std::optional<Eigen::Vector3d> axis = item.contains("axis") ? Vec3(item["axis"]) : nominal_vec;
    if (!axis || !(axis->norm() > 0)) {
      errors.Add(where + (item.contains("axis") ? "/axis" : "/pointer"),
                 "the cone axis must be a non-zero 3-vector (the nominal value when \"axis\" is "
                 "absent)");
    } else {
      d.axis = axis->normalized();
    }
    d.cos_half_angle = std::cos(item.at("half_angle").get<double>());
    d.dims = 2;
  } else {
    d.type = Dispersion::Type::kRotation;
    d.rotate_direction = direction;
    if (!nominal_vec) {
      errors.Add(where + "/pointer",
                 fmt::format("\"{}\" has no 3-vector value in the scenario", d.pointer));
    } else {
      d.nominal_vec = *nominal_vec;
    }
    const json& sd = item.at("stddev");
    const std::string sp = where + "/stddev";
    const auto one = [&](const json& v, const std::string& at) -> std::optional<double> {
      try {
        const double x = config::ToSi(v, config::kAngle);
        if (!(x >= 0) || !std::isfinite(x)) {
          errors.Add(at, "must be >= 0");
          return std::nullopt;
        }
        return x;
      } catch (const std::exception& e) {
        errors.Add(at, e.what());
        return std::nullopt;
      }
    };
    if (sd.is_array() && sd.size() == 3) {
      for (int k = 0; k < 3; ++k) {
        if (const auto x = one(sd[k], sp + "/" + std::to_string(k))) d.sigma(k) = *x;
      }
    } else if (sd.is_number() || sd.is_string()) {
      if (const auto x = one(sd, sp)) d.sigma.setConstant(*x);
    } else {
      errors.Add(sp, "must be one angle (\"0.5 deg\") or an array of three");
    }
    if (errors.list.size() == before && !(d.sigma.maxCoeff() > 0)) {
      errors.Add(sp, "at least one σ must be > 0");
    }
    d.dims = 3;
  }
  return errors.list.size() == before;
}

// wind: speed on d.pointer, direction on direction_pointer (uniform over 360° when absent).
bool ReadWindDispersion(const json& item, const Schema& target, const json& base, Dispersion& d,
                        DispersionTable& table, Claims& claims, Errors& errors) {
  const std::string& where = d.where;
  d.type = Dispersion::Type::kWind;
  const std::string dir_pointer = item.at("direction_pointer").get<std::string>();
  const Schema* dir_target = ResolveTarget(dir_pointer, base, where + "/direction_pointer", errors);
  if (!dir_target) return false;
  if (!IsScalarTarget(*dir_target) || dir_target->kind() == Kind::kInteger) {
    errors.Add(where + "/direction_pointer",
               fmt::format("\"{}\" is {} option; wind needs a number option", dir_pointer,
                           dir_target->TypeName()));
    return false;
  }
  const std::size_t before = errors.list.size();
  const auto speed = ParseScalar(item.at("speed"), target.dimension(), false, where + "/speed", errors);
  std::optional<ScalarDistribution> dir;
  if (item.contains("direction")) {
    dir = ParseScalar(item["direction"], dir_target->dimension(), false, where + "/direction",
                      errors);
  } else if (dir_target->dimension() == config::kAngle) {
    dir = ScalarDistribution::Uniform(0.0, 2 * kPi);
  } else {
    errors.Add(where + "/direction", "is required when the direction option is not an angle");
  }
  if (!speed || !dir || errors.list.size() != before) return false;
  if (!claims.Claim(d.pointer, where, errors) || !claims.Claim(dir_pointer, where, errors)) return false;
  d.dist = *speed;
  d.direction = *dir;
  d.wrap_direction = dir_target->dimension() == config::kAngle;
  table.AddOutput(d.pointer, InputName(d.pointer), &target);
  table.AddOutput(dir_pointer, InputName(dir_pointer), dir_target);
  d.outputs = 2;
  if (speed->dimensions()) {
    table.corr_dim[d.pointer] = static_cast<int>(table.dims.size());
    table.AddDim(d.pointer, 0);
  }
  if (dir->dimensions()) {
    table.corr_dim[dir_pointer] = static_cast<int>(table.dims.size());
    table.AddDim(dir_pointer, 0);
  }
  d.dims = speed->dimensions() + dir->dimensions();
  return true;
}

// percent_of_nominal: the relative deviation from the scenario's value at d.pointer.
bool ReadPercentDispersion(const json& item, bool integer_target, const json& base, Dispersion& d,
                           Errors& errors) {
  const std::string& where = d.where;
  d.type = Dispersion::Type::kPercent;
  const json::json_pointer jp(d.pointer);
  if (!base.contains(jp) || !base.at(jp).is_number()) {
    errors.Add(where + "/pointer",
               fmt::format("\"{}\" has no nominal number in the scenario", d.pointer));
    return false;
  }
  if (integer_target) {
    errors.Add(where + "/distribution", "percent_of_nominal on an integer option");
    return false;
  }
  d.nominal = base.at(jp).get<double>();
  if (d.nominal == 0.0) {
    errors.Add(where + "/pointer",
               fmt::format("\"{}\" is 0 in the scenario: a percentage of it is 0", d.pointer));
    return false;
  }
  const double f = item.at("percent").get<double>() / 100.0;
  const std::string shape = item.at("shape").get<std::string>();
  if (shape == "uniform") {
    d.dist = ScalarDistribution::Uniform(-f, f);
  } else if (shape == "normal") {
    d.dist = ScalarDistribution::Normal(0.0, f);
  } else {  // "triangular", the schema's last shape
    d.dist = ScalarDistribution::Triangular(-f, 0.0, f);
  }
  return true;
}

DispersionTable ReadDispersions(const json& list, const json& base, Claims& claims,
                                Errors& errors) {
  DispersionTable table;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& item = list[i];
    const std::string where = "/dispersions/" + std::to_string(i);
    const std::string type = item.at("distribution").get<std::string>();
    const std::string pointer = item.at("pointer").get<std::string>();
    const Schema* target = ResolveTarget(pointer, base, where + "/pointer", errors);
    if (!target) continue;
    Dispersion d;
    d.where = where;
    d.pointer = pointer;
    d.first_dim = static_cast<int>(table.dims.size());
    d.first_output = static_cast<int>(table.outputs.size());

    if (type == "cone" || type == "rotation") {
      if (!ReadVectorDispersion(item, type, *target, base, d, errors)) continue;
      if (!claims.Claim(d.pointer, where, errors)) continue;
      const Schema* element = target->element();
      for (int k = 0; k < 3; ++k) {
        table.AddOutput(d.pointer + "/" + std::to_string(k),
                        InputName(d.pointer) + "." + std::string(1, static_cast<char>('x' + k)),
                        element);
      }
      for (int k = 0; k < d.dims; ++k) table.AddDim(d.pointer, static_cast<std::uint64_t>(k));
      d.outputs = 3;
      table.disps.push_back(d);
      continue;
    }

    if (!IsScalarTarget(*target)) {
      errors.Add(where + "/pointer", fmt::format("\"{}\" is {} option; {} needs a number option",
                                                 d.pointer, target->TypeName(), type));
      continue;
    }
    const bool integer_target = target->kind() == Kind::kInteger;

    if (type == "wind") {
      if (ReadWindDispersion(item, *target, base, d, table, claims, errors)) table.disps.push_back(d);
      continue;
    }
    if (type == "percent_of_nominal") {
      if (!ReadPercentDispersion(item, integer_target, base, d, errors)) continue;
    } else {
      const auto dist = ParseScalar(item, target->dimension(), integer_target, where, errors);
      if (!dist) continue;
      d.type = Dispersion::Type::kScalar;
      d.dist = *dist;
    }
    if (!claims.Claim(d.pointer, where, errors)) continue;
    table.AddOutput(d.pointer, InputName(d.pointer), target);
    d.outputs = 1;
    d.dims = d.dist.dimensions();
    if (d.dims) {
      table.corr_dim[d.pointer] = static_cast<int>(table.dims.size());
      table.AddDim(d.pointer, 0);
    }
    table.disps.push_back(d);
  }
  return table;
}

// --- trade variables ---
struct TradeVar {
  PlanInput input;
  const Schema* target;
  std::vector<double> values;
};

std::vector<TradeVar> ReadTrade(const std::vector<TradeVariableSpec>& variables, const json& base,
                                Claims& claims, Errors& errors) {
  std::vector<TradeVar> trade;
  for (std::size_t t = 0; t < variables.size(); ++t) {
    const std::string where = "/trade/variables/" + std::to_string(t);
    const TradeVariableSpec& v = variables[t];
    const Schema* target = ResolveTarget(v.pointer, base, where + "/pointer", errors);
    if (!target) continue;
    if (!IsScalarTarget(*target)) {
      errors.Add(where + "/pointer",
                 fmt::format("\"{}\" is {} option; a trade variable needs a number option",
                             v.pointer, target->TypeName()));
      continue;
    }
    TradeVar tv{{InputName(v.pointer), v.pointer, Unit(*target), "trade", "", 1.0}, target, {}};
    bool ok = true;
    for (std::size_t k = 0; k < v.values.size(); ++k) {
      const std::string at = where + "/values/" + std::to_string(k);
      try {
        const double x = config::ToSi(v.values[k], target->dimension());
        if (target->kind() == Kind::kInteger && x != std::floor(x)) {
          errors.Add(at, fmt::format("must be an integer, got {}", x));
          ok = false;
        } else if (const std::string rule = BoundRule(*target, x); !rule.empty()) {
          errors.Add(at, fmt::format("{} must be {}", config::FormatSi(x, target->dimension()), rule));
          ok = false;
        }
        tv.values.push_back(x);
      } catch (const std::exception& e) {
        errors.Add(at, e.what());
        ok = false;
      }
    }
    if (!ok || !claims.Claim(v.pointer, where + "/pointer", errors)) continue;
    trade.push_back(std::move(tv));
  }
  return trade;
}

// --- correlations: the target rank correlation of the dimensions involved ---
struct Correlation {
  std::vector<int> cols;  // dimensions involved, in dimension order
  Eigen::MatrixXd target;  // rank correlation between them
};

Correlation ReadCorrelations(const PlanSpec& spec, const DispersionTable& table,
                             const Claims& claims, Errors& errors) {
  Correlation out;
  const std::vector<CorrelationSpec>& corr = spec.correlations;
  const SamplingMethod method = spec.sampling.method;
  std::map<std::pair<int, int>, double> pairs;
  if (!corr.empty() && (method == SamplingMethod::kGrid || method == SamplingMethod::kOneAtATime)) {
    errors.Add("/correlations", fmt::format("correlations cannot be imposed on a {} design",
                                            spec.sampling.method_name));
  } else {
    std::vector<std::string> known;
    for (const auto& [p, unused] : table.corr_dim) known.push_back(p);
    for (std::size_t c = 0; c < corr.size(); ++c) {
      const std::string where = "/correlations/" + std::to_string(c);
      int ij[2] = {-1, -1};
      for (int k = 0; k < 2; ++k) {
        const std::string at = where + "/between/" + std::to_string(k);
        const std::string& p = corr[c].between[k];
        const auto it = table.corr_dim.find(p);
        if (it != table.corr_dim.end()) {
          ij[k] = it->second;
          continue;
        }
        std::string msg = fmt::format("\"{}\" is not a dispersed scalar input", p);
        if (claims.by_pointer.count(p)) {
          msg = fmt::format("\"{}\" is dispersed by a constant, cone or rotation, which cannot be "
                            "correlated", p);
        } else if (const auto hint = config::ClosestMatch(p, known)) {
          msg += fmt::format(" (did you mean {}?)", *hint);
        }
        errors.Add(at, msg);
      }
      if (ij[0] < 0 || ij[1] < 0) continue;
      if (ij[0] == ij[1]) {
        errors.Add(where + "/between", "names the same input twice");
        continue;
      }
      const auto key = std::minmax(ij[0], ij[1]);
      if (!pairs.emplace(key, corr[c].rank).second) {
        errors.Add(where, "this pair is already correlated");
        continue;
      }
    }
    std::set<int> cols;
    for (const auto& [key, rho] : pairs) {
      cols.insert(key.first);
      cols.insert(key.second);
    }
    out.cols.assign(cols.begin(), cols.end());
  }
  const auto n = static_cast<Eigen::Index>(out.cols.size());
  out.target = Eigen::MatrixXd::Identity(n, n);
  if (out.cols.empty()) return out;
  std::vector<std::string> names;
  std::map<int, Eigen::Index> pos;
  for (std::size_t k = 0; k < out.cols.size(); ++k) {
    pos[out.cols[k]] = static_cast<Eigen::Index>(k);
    names.push_back(table.dims[static_cast<std::size_t>(out.cols[k])].stream.substr(11));
  }
  for (const auto& [key, rho] : pairs) {
    out.target(pos[key.first], pos[key.second]) = rho;
    out.target(pos[key.second], pos[key.first]) = rho;
  }
  Eigen::MatrixXd pearson = out.target;
  for (Eigen::Index a = 0; a < pearson.rows(); ++a) {
    for (Eigen::Index b = 0; b < pearson.cols(); ++b) {
      if (a != b) pearson(a, b) = SpearmanToPearson(out.target(a, b));
    }
  }
  auto msg = CheckPositiveDefinite(out.target, names);
  if (!msg) msg = CheckPositiveDefinite(pearson, names);
  if (msg) errors.Add("/correlations", *msg);
  return out;
}

// --- the design in uniform space U (one row per run of a cell), correlations imposed ---
Eigen::MatrixXd SampleUniform(const PlanSpec& spec, const DispersionTable& table,
                              const Correlation& corr, const std::string& file) {
  const SamplingSpec& s = spec.sampling;
  Eigen::MatrixXd u;
  try {
    switch (s.method) {
      case SamplingMethod::kMonteCarlo: u = MonteCarloSample(s.seed, s.runs, table.dims); break;
      case SamplingMethod::kLatinHypercube:
        if (s.generation_runs.size() > 1) {
          if (s.generation_runs.back() != s.runs)
            throw std::invalid_argument(fmt::format("latin_hypercube: the generations end at {} runs, not {}",
                                                    s.generation_runs.back(), s.runs));
          u = ExtendedLatinHypercubeSample(s.seed, s.generation_runs, table.dims);
        } else {
          u = LatinHypercubeSample(s.seed, s.runs, table.dims);
        }
        break;
      case SamplingMethod::kSobol: u = SobolSample(s.seed, s.runs, table.dims, s.scramble); break;
      case SamplingMethod::kGrid: {
        std::vector<std::vector<double>> lv;
        for (const Dispersion& d : table.disps) {
          for (int k = 0; k < d.dims; ++k) {
            const ScalarDistribution* dist = nullptr;
            if (d.type == Dispersion::Type::kScalar) dist = &d.dist;
            if (d.type == Dispersion::Type::kWind) {
              dist = k == 0 && d.dist.dimensions() ? &d.dist : &d.direction;
            }
            std::vector<double> mids;
            if (dist && dist->discrete() && dist->categories() <= 1000) mids = dist->CategoryMidpoints();
            if (mids.empty() || mids.size() > 1000) {
              mids.clear();
              for (std::int64_t l = 0; l < s.levels; ++l) {
                mids.push_back((static_cast<double>(l) + 0.5) / static_cast<double>(s.levels));
              }
            }
            lv.push_back(std::move(mids));
          }
        }
        u = GridSample(lv);
        break;
      }
      case SamplingMethod::kOneAtATime:
        u = OneAtATimeSample(static_cast<int>(table.dims.size()), s.low, s.high);
        break;
    }
    if (!corr.cols.empty()) {
      // Iman-Conover reorders the rows it is given: a grown hypercube's generations one by one, so
      // the runs of earlier generations keep their order (Sallaberry, Helton & Hora 2008). The
      // copula works row by row, so blocks change nothing for it.
      std::vector<std::int64_t> ends = {u.rows()};
      if (s.method == SamplingMethod::kLatinHypercube && s.generation_runs.size() > 1) ends = s.generation_runs;
      std::int64_t begin = 0;
      for (const std::int64_t end : ends) {
        const Eigen::Index rows = end - begin;
        Eigen::MatrixXd sub(rows, static_cast<Eigen::Index>(corr.cols.size()));
        for (std::size_t k = 0; k < corr.cols.size(); ++k)
          sub.col(static_cast<Eigen::Index>(k)) = u.col(corr.cols[k]).segment(begin, rows);
        sub = spec.correlation_method == CorrelationMethod::kImanConover ? ImanConover(sub, corr.target)
                                                                        : GaussianCopula(sub, corr.target);
        for (std::size_t k = 0; k < corr.cols.size(); ++k)
          u.col(corr.cols[k]).segment(begin, rows) = sub.col(static_cast<Eigen::Index>(k));
        begin = end;
      }
    }
  } catch (const std::invalid_argument& e) {
    throw config::ConfigErrors({ConfigError{file, "/sampling", e.what()}});
  }
  return u;
}

// --- the dispersions' values per run of a cell, checked against the target options' bounds ---
std::vector<std::vector<double>> DispersionValues(const DispersionTable& table,
                                                  const Eigen::MatrixXd& u, Errors& errors) {
  const std::int64_t n = u.rows();
  const std::size_t n_out = table.outputs.size();
  std::vector<std::vector<double>> values(static_cast<std::size_t>(n), std::vector<double>(n_out));
  std::vector<double> urow(static_cast<std::size_t>(std::max<Eigen::Index>(u.cols(), 1)));
  for (std::int64_t i = 0; i < n; ++i) {
    for (Eigen::Index d = 0; d < u.cols(); ++d) urow[static_cast<std::size_t>(d)] = u(i, d);
    for (const Dispersion& d : table.disps) {
      Evaluate(d, urow.data() + d.first_dim, values[static_cast<std::size_t>(i)].data() + d.first_output);
    }
  }
  for (const Dispersion& d : table.disps) {
    for (int k = 0; k < d.outputs; ++k) {
      const Output& o = table.outputs[static_cast<std::size_t>(d.first_output + k)];
      for (std::int64_t i = 0; i < n; ++i) {
        const double x = values[static_cast<std::size_t>(i)][static_cast<std::size_t>(d.first_output + k)];
        const std::string rule = BoundRule(*o.target, x);
        if (rule.empty()) continue;
        errors.Add(d.where, fmt::format("run {} draws {} for {}, which must be {}: truncate the "
                                        "distribution to the option's range",
                                        i, config::FormatSi(x, o.target->dimension()),
                                        o.input.pointer, rule));
        break;
      }
    }
  }
  return values;
}

// --- trade cells (last variable fastest) and rows: cell k, run j is run id k * n + j ---
RunPlan AssemblePlan(const DispersionTable& table, const std::vector<TradeVar>& trade,
                     const std::vector<std::vector<double>>& values, std::uint64_t seed,
                     const std::string& file) {
  const auto n = static_cast<std::int64_t>(values.size());
  std::int64_t cells = 1;
  for (const TradeVar& t : trade) cells *= static_cast<std::int64_t>(t.values.size());
  if (cells * n > 100'000'000) {
    throw config::ConfigErrors({ConfigError{file, "/trade", fmt::format(
        "{} cells x {} runs is more than 1e8 runs", cells, n)}});
  }
  RunPlan plan;
  for (const Output& o : table.outputs) plan.inputs.push_back(o.input);
  for (const TradeVar& t : trade) plan.inputs.push_back(t.input);
  plan.cells = static_cast<int>(cells);
  plan.runs_per_cell = n;
  plan.cell_values.resize(static_cast<std::size_t>(cells));
  for (std::int64_t k = 0; k < cells; ++k) {
    std::int64_t rest = k;
    std::vector<double> cv(trade.size());
    for (std::size_t t = trade.size(); t-- > 0;) {
      const auto m = static_cast<std::int64_t>(trade[t].values.size());
      cv[t] = trade[t].values[static_cast<std::size_t>(rest % m)];
      rest /= m;
    }
    plan.cell_values[static_cast<std::size_t>(k)] = std::move(cv);
  }
  plan.rows.reserve(static_cast<std::size_t>(cells * n));
  for (std::int64_t k = 0; k < cells; ++k) {
    for (std::int64_t j = 0; j < n; ++j) {
      PlanRow row;
      row.run_id = k * n + j;
      row.cell = static_cast<int>(k);
      row.seed = seed;
      row.values = values[static_cast<std::size_t>(j)];
      const auto& cv = plan.cell_values[static_cast<std::size_t>(k)];
      row.values.insert(row.values.end(), cv.begin(), cv.end());
      plan.rows.push_back(std::move(row));
    }
  }
  return plan;
}

}  // namespace

RunPlan MakeRunPlan(const PlanSpec& spec, const json& base, const std::string& file) {
  // Every refusal of the campaign's sections is collected before anything is sampled.
  Errors errors{file, {}};
  CheckSampling(spec.sampling, errors);
  Claims claims;
  const DispersionTable table = ReadDispersions(spec.dispersions, base, claims, errors);
  const std::vector<TradeVar> trade = ReadTrade(spec.trade, base, claims, errors);
  const Correlation corr = ReadCorrelations(spec, table, claims, errors);
  if (!errors.list.empty()) throw config::ConfigErrors(std::move(errors.list));

  const Eigen::MatrixXd u = SampleUniform(spec, table, corr, file);
  const std::vector<std::vector<double>> values = DispersionValues(table, u, errors);
  if (!errors.list.empty()) throw config::ConfigErrors(std::move(errors.list));
  RunPlan plan = AssemblePlan(table, trade, values, spec.sampling.seed, file);
  // The units the campaign wrote, for people (plan.csv); plan.json and every run stay SI.
  json written = {{"dispersions", spec.dispersions}, {"trade", {{"variables", json::array()}}}};
  for (const TradeVariableSpec& t : spec.trade)
    written["trade"]["variables"].push_back({{"pointer", t.pointer}, {"values", t.values}});
  const std::map<std::string, std::string> user_units = config::UserUnitsByPointer(written);
  for (PlanInput& in : plan.inputs) {
    // A cone's or rotation's component ".../0" takes the unit written for its vector.
    std::string pointer = in.pointer;
    auto it = user_units.find(pointer);
    if (it == user_units.end() && pointer.size() > 2 && pointer[pointer.size() - 2] == '/')
      it = user_units.find(pointer.substr(0, pointer.size() - 2));
    const config::DisplayUnit shown = config::ChooseDisplayUnit(in.unit, it == user_units.end() ? "" : it->second);
    in.shown_unit = shown.symbol;
    // The SI value of one shown unit as a reader of plan.csv computes it from the header.
    in.shown_scale = shown.symbol.empty() ? 1.0 : config::ParseQuantity("1 " + shown.symbol).value_si;
  }
  return plan;
}

json ApplyRun(const json& base, const RunPlan& plan, const PlanRow& row) {
  if (row.values.size() != plan.inputs.size()) {
    throw std::invalid_argument(fmt::format("ApplyRun: run {} has {} values for {} inputs",
                                            row.run_id, row.values.size(), plan.inputs.size()));
  }
  if (plan.runs_per_cell < 1 || row.run_id < 0 ||
      row.run_id / plan.runs_per_cell != static_cast<std::int64_t>(row.cell)) {
    throw std::invalid_argument(fmt::format("ApplyRun: run {} (cell {}) does not belong to a plan "
                                            "of {} runs per cell", row.run_id, row.cell,
                                            plan.runs_per_cell));
  }
  json out = base;
  const Schema& schema = scenario::ScenarioSchema();
  for (std::size_t i = 0; i < plan.inputs.size(); ++i) {
    const std::string& pointer = plan.inputs[i].pointer;
    const Schema* s = config::Find(schema, pointer, &base);
    const double v = row.values[i];
    const json::json_pointer jp(pointer);
    if (s && s->kind() == Kind::kInteger) {
      out[jp] = static_cast<std::int64_t>(std::llround(v));
    } else {
      out[jp] = v;
    }
  }
  out["seed"] = row.seed;
  out["run_id"] = row.run_id - static_cast<std::int64_t>(row.cell) * plan.runs_per_cell;
  return out;
}

void WritePlanCsv(const std::string& path, const RunPlan& plan) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error(fmt::format("WritePlanCsv: cannot open \"{}\" for writing", path));
  std::string line = "run_id,cell,seed";
  std::vector<config::DisplayUnit> shown;
  for (const PlanInput& in : plan.inputs) {
    line += in.shown_unit.empty() ? fmt::format(",{}", in.name) : fmt::format(",{} [{}]", in.name, in.shown_unit);
    shown.push_back({in.shown_unit, in.shown_scale});
  }
  f << line << '\n';
  for (const PlanRow& r : plan.rows) {
    line = fmt::format("{},{},{}", r.run_id, r.cell, r.seed);
    for (std::size_t i = 0; i < r.values.size(); ++i)
      line += fmt::format(",{}", config::FormatExactInUnit(r.values[i], i < shown.size() ? shown[i] : config::DisplayUnit{"", 1.0}));
    f << line << '\n';
  }
  f.flush();
  if (!f) throw std::runtime_error(fmt::format("WritePlanCsv: writing \"{}\" failed", path));
}

json PlanToJson(const RunPlan& plan) {
  json inputs = json::array();
  for (const PlanInput& in : plan.inputs) {
    inputs.push_back({{"name", in.name}, {"pointer", in.pointer}, {"unit", in.unit},
                      {"kind", in.kind}});
  }
  return {{"runs", plan.rows.size()},
          {"runs_per_cell", plan.runs_per_cell},
          {"cells", plan.cells},
          {"seed", plan.rows.empty() ? json(nullptr) : json(plan.rows.front().seed)},
          {"inputs", inputs},
          {"cell_values", plan.cell_values}};
}

void WritePlanJson(const std::string& path, const RunPlan& plan) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error(fmt::format("WritePlanJson: cannot open \"{}\" for writing", path));
  f << PlanToJson(plan).dump(2) << '\n';
  f.flush();
  if (!f) throw std::runtime_error(fmt::format("WritePlanJson: writing \"{}\" failed", path));
}

}  // namespace rotorsweep::dispersions
