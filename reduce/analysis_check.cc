// CheckAnalysis: the /analysis section checked before anything runs (analysis_check.h).
#include "reduce/analysis_check.h"

#include <fmt/core.h>

#include <optional>

#include "core/config/text.h"
#include "core/config/units.h"
#include "reduce/clearance.h"
#include "reduce/geometry.h"
#include "reduce/reduce.h"

namespace rotorsweep::reduce {
namespace {

using Json = nlohmann::json;

// The dimension a unit symbol written by a run or by reduce stands for ("1" and "" dimensionless).
std::optional<config::Dimension> DimensionOfUnit(const std::string& unit) {
  if (unit.empty() || unit == "1") return config::kDimensionless;
  try {
    return config::ParseQuantity(unit).dim;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

const DerivedMetric* FindDerived(const std::string& name) {
  for (const DerivedMetric& d : DerivedMetrics())
    if (name == d.name) return &d;
  return nullptr;
}

bool Present(const Json& object, const char* key) {
  return object.is_object() && object.contains(key) && !object[key].is_null();
}

}  // namespace

const std::vector<DerivedMetric>& DerivedMetrics() {
  static const std::vector<DerivedMetric> table = {
      {"landed", "", true, ""},
      {"landed_inside_airfield", "", true, "airfield"},
      {kDerivedNorth, "m", false, ""},
      {kDerivedEast, "m", false, ""},
      {kDerivedMargin, "m", false, "airfield"},
      {kDerivedClearance, "m", false, "clearance"},
      {kDerivedClearanceTime, "s", false, "clearance"},
  };
  return table;
}

std::vector<config::ConfigError> CheckAnalysis(const Json& analysis, const SummaryMetricUnits* summary,
                                               const std::filesystem::path& base_dir, const std::string& file) {
  std::vector<config::ConfigError> errors;
  auto error = [&](std::string pointer, std::string message) {
    errors.push_back({file, std::move(pointer), std::move(message)});
  };
  if (analysis.is_null()) return errors;
  if (!analysis.is_object()) {
    error("/analysis", "expected an object");
    return errors;
  }
  const bool has_airfield = Present(analysis, "airfield");
  const bool has_clearance = Present(analysis, "clearance");

  // The airfield polygon: simple and of non-zero area.
  if (has_airfield) {
    const Json& f = analysis["airfield"];
    if (!Present(f, "vertices") || !f["vertices"].is_array()) {
      error("/analysis/airfield/vertices", "expected [[North, East], ...]");
    } else {
      std::vector<Eigen::Vector2d> v;
      bool readable = true;
      for (std::size_t i = 0; i < f["vertices"].size(); ++i) {
        const Json& p = f["vertices"][i];
        const std::string where = fmt::format("/analysis/airfield/vertices/{}", i);
        try {
          if (!p.is_array() || p.size() != 2) throw std::invalid_argument("expected [North, East]");
          v.emplace_back(config::ToSi(p[0], config::kLength), config::ToSi(p[1], config::kLength));
        } catch (const std::exception& e) {
          error(where, e.what());
          readable = false;
        }
      }
      if (readable) {
        try {
          (void)Polygon(std::move(v));
        } catch (const std::exception& e) {
          error("/analysis/airfield/vertices", fmt::format("must be a simple polygon of non-zero area: {}", e.what()));
        }
      }
    }
  }

  // Clearance primitives, one by one.
  if (has_clearance) {
    const Json& c = analysis["clearance"];
    for (const auto& [key, allow_mesh] : {std::pair{"envelope", false}, std::pair{"obstacles", true}}) {
      if (!Present(c, key) || !c[key].is_array() || c[key].empty()) {
        error(fmt::format("/analysis/clearance/{}", key), "expected a non-empty array of primitives");
        continue;
      }
      for (std::size_t i = 0; i < c[key].size(); ++i) {
        try {
          (void)ParsePrimitive(c[key][i], allow_mesh, fmt::format("{}[{}]", key, i), base_dir);
        } catch (const std::exception& e) {
          error(fmt::format("/analysis/clearance/{}/{}", key, i), e.what());
        }
      }
    }
  }

  // Requirements: a known metric, a threshold of its dimension, a probability where judged by one.
  if (Present(analysis, "requirements") && analysis["requirements"].is_array()) {
    std::vector<std::string> candidates;
    if (summary)
      for (const auto& [name, unit] : *summary) candidates.push_back(name);
    for (const DerivedMetric& d : DerivedMetrics()) candidates.push_back(d.name);
    const Json& requirements = analysis["requirements"];
    for (std::size_t i = 0; i < requirements.size(); ++i) {
      const Json& r = requirements[i];
      const std::string at = fmt::format("/analysis/requirements/{}", i);
      if (!r.is_object()) {
        error(at, "expected an object");
        continue;
      }
      if (!Present(r, "metric") || !r["metric"].is_string()) {
        error(at + "/metric", "missing: name the metric the requirement judges");
        continue;
      }
      const std::string metric = r["metric"].get<std::string>();
      const DerivedMetric* derived = FindDerived(metric);
      std::optional<std::string> unit;  // the metric's SI unit, when known
      bool known = derived != nullptr;
      if (derived) {
        unit = derived->unit;
        const std::string needs = derived->needs;
        if ((needs == "airfield" && !has_airfield) || (needs == "clearance" && !has_clearance))
          error(at + "/metric", fmt::format("metric {} needs analysis.{}", metric, needs));
      } else if (summary) {
        if (const auto it = summary->find(metric); it != summary->end()) {
          known = true;
          unit = it->second;
        } else {
          const auto hint = config::ClosestMatch(metric, candidates);
          error(at + "/metric",
                fmt::format("\"{}\" is no summary metric of this scenario's runs nor one reduce derives{}",
                            metric, hint ? fmt::format(" (did you mean \"{}\"?)", *hint)
                                         : " (`rotorsweep sim` prints the summary metrics; derived: "
                                           "landed, landed_inside_airfield, min_clearance, ...)"));
        }
      }
      const bool boolean = derived != nullptr && derived->boolean;
      const std::string kind = r.value("kind", "");
      if (!Present(r, "probability") && (kind == "probability" || kind.rfind("percentile", 0) == 0))
        error(at + "/probability", fmt::format("missing: kind {} needs a probability in (0, 1)", kind));
      if (boolean) continue;  // judged pass/fail per run: a threshold, if any, is not used
      if (!Present(r, "threshold")) {
        if (known || summary == nullptr)  // an unknown metric is reported at /metric already
          error(at + "/threshold", fmt::format("missing: metric {} needs a threshold{}", metric,
                                               unit && !unit->empty() && *unit != "1" ? " in " + *unit : ""));
        continue;
      }
      const Json& t = r["threshold"];
      if (t.is_number()) continue;  // SI, whatever the metric's unit
      if (!t.is_string()) {
        error(at + "/threshold", fmt::format("expected an SI number or a quantity string, got {}",
                                             config::DescribeJsonValue(t)));
        continue;
      }
      config::Quantity q;
      try {
        q = config::ParseQuantity(t.get<std::string>());
      } catch (const std::exception& e) {
        error(at + "/threshold", e.what());
        continue;
      }
      if (!unit) continue;
      const std::optional<config::Dimension> expected = DimensionOfUnit(*unit);
      if (expected && q.dim != *expected) {
        error(at + "/threshold",
              fmt::format("\"{}\" is {}, but metric {} is {}: write the threshold in {}", t.get<std::string>(),
                          config::DescribeDimension(q.dim), metric, config::DescribeDimension(*expected),
                          expected == config::kDimensionless ? std::string("a bare number")
                                                             : config::SiUnitSymbol(*expected)));
      }
    }
  }

  // Whatever else reduce's reader refuses (the fields above passed).
  if (errors.empty()) {
    try {
      (void)AnalysisOptions::FromJson(analysis, base_dir);
    } catch (const std::exception& e) {
      error("/analysis", e.what());
    }
  }
  return errors;
}

}  // namespace rotorsweep::reduce
