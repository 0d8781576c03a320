#include "dispersions/schema.h"

#include <nlohmann/json.hpp>

#include "core/math/constants.h"

namespace rotorsweep::dispersions {
namespace {

using namespace rotorsweep::config;
using nlohmann::json;

using rotorsweep::math::kPi;

Schema Quantity(const char* what) {
  return Json(std::string(what) + " (in the unit of the target field: SI number or quantity "
                                  "string such as \"2 m/s\")");
}

// Scalar alternatives; `pointer` adds the target field (the nested speed/direction of wind
// dispersions have none: their pointers are the wind's).
Fields ScalarAlternatives(bool pointer) {
  const auto with = [&](Fields f) {
    if (pointer) {
      f.insert(f.begin(), {"pointer", String("JSON pointer of the scenario option dispersed, "
                                             "e.g. \"/environment/atmosphere/density\"")});
    }
    return f;
  };
  return {
      {"constant", Object("A fixed value", with({{"value", Quantity("The value")}}))},
      {"uniform", Object("Uniform on [min, max]",
                         with({{"min", Quantity("Lower bound")}, {"max", Quantity("Upper bound")}}))},
      {"normal", Object("Normal (Gaussian)", with({{"mean", Quantity("Mean μ")},
                                                   {"stddev", Quantity("Standard deviation σ > 0")}}))},
      {"truncated_normal",
       Object("Normal truncated to [min, max] by the inverse CDF (never clamped)",
              with({{"mean", Quantity("Mean μ of the parent normal")},
                    {"stddev", Quantity("Standard deviation σ > 0 of the parent normal")},
                    {"min", Quantity("Lower truncation bound (absent: none)").Optional()},
                    {"max", Quantity("Upper truncation bound (absent: none)").Optional()}}))},
      {"lognormal",
       Object("Lognormal: x = median · exp(σ_log z), z standard normal",
              with({{"median", Quantity("Median (> 0)")},
                    {"sigma_log", Number(kDimensionless, "σ of ln x").Greater(0)}}))},
      {"triangular", Object("Triangular on [min, max] with its peak at mode",
                            with({{"min", Quantity("Lower bound")},
                                  {"mode", Quantity("Most likely value")},
                                  {"max", Quantity("Upper bound")}}))},
      {"beta", Object("Beta(α, β) scaled to [min, max]",
                      with({{"alpha", Number(kDimensionless, "Shape α").Greater(0)},
                            {"beta", Number(kDimensionless, "Shape β").Greater(0)},
                            {"min", Quantity("Lower bound").Default(0)},
                            {"max", Quantity("Upper bound").Default(1)}}))},
      {"weibull", Object("Weibull: x = location + scale (−ln(1−u))^(1/shape)",
                         with({{"shape", Number(kDimensionless, "Shape k").Greater(0)},
                               {"scale", Quantity("Scale λ (> 0)")},
                               {"location", Quantity("Location (shift)").Default(0)}}))},
      {"choice", Object("One of listed values, with weights",
                        with({{"values", Array(Quantity("A value"), "The values").MinItems(1)},
                              {"weights", Array(Number(kDimensionless, "Weight").Min(0),
                                                "Probabilities, one per value, summing to 1 "
                                                "(absent: equal)").Optional()}}))},
      {"uniform_integer", Object("Integer uniform on {min, ..., max}",
                                 with({{"min", Integer("Smallest value")},
                                       {"max", Integer("Largest value")}}))},
  };
}

}  // namespace

Schema DispersionsSchema() {
  Fields alternatives = ScalarAlternatives(true);
  const Schema nested = Variant("A scalar distribution", "distribution", ScalarAlternatives(false));
  alternatives.push_back(
      {"percent_of_nominal",
       Object("Relative to the scenario's nominal value v0 at the pointer: uniform v0(1 ± p/100), "
              "normal with σ = v0 p/100, or symmetric triangular on v0(1 ± p/100)",
              {{"pointer", String("JSON pointer of the scenario option dispersed")},
               {"percent", Number(kDimensionless, "p: half-width (uniform, triangular) or σ "
                                                  "(normal), percent of nominal").Greater(0)},
               {"shape", Enum("Shape", {"uniform", "normal", "triangular"}).Default("uniform")}})});
  alternatives.push_back(
      {"wind",
       Object("Horizontal wind as speed and direction, each with its own distribution",
              {{"pointer", String("Speed option").Default("/environment/wind/speed")},
               {"direction_pointer",
                String("Direction option").Default("/environment/wind/direction")},
               {"speed", nested},
               {"direction", Variant("Direction distribution (absent: uniform over 360°)",
                                     "distribution", ScalarAlternatives(false))
                                 .Optional()}})});
  alternatives.push_back(
      {"cone",
       Object("A unit vector uniformly distributed over the spherical cap within half_angle of "
              "the axis (a 3-vector option such as a shaft axis)",
              {{"pointer", String("JSON pointer of a dimensionless 3-vector option")},
               {"half_angle", Number(kAngle, "Cone half-angle").Greater(0).Max(kPi)},
               {"axis", Vector(3, kDimensionless, "Cone axis (absent: the nominal vector)")
                            .Optional()}})});
  alternatives.push_back(
      {"rotation",
       Object("A small random rotation by three normal angles (x, y, z rotation vector): "
              "added to an angle 3-vector option, or rotating a direction 3-vector option",
              {{"pointer", String("JSON pointer of a 3-vector option")},
               {"stddev", Json("σ per axis: one angle (\"0.5 deg\") or three")}})});
  return Array(Variant("One dispersed input", "distribution", std::move(alternatives)),
               "Dispersed scenario options")
      .Default(json::array());
}

Schema CorrelationsSchema() {
  return Array(Object("A rank (Spearman) correlation between two dispersed scalar inputs",
                      {{"between", Array(String("Pointer of a dispersed input"),
                                         "The two dispersion pointers")
                                       .MinItems(2)
                                       .MaxItems(2)},
                       {"rank", Number(kDimensionless, "Spearman rank correlation").Greater(-1)
                                    .Less(1)}}),
               "Rank correlations between dispersed inputs")
      .Default(json::array());
}

Schema CorrelationMethodSchema() {
  return Enum("How correlations are imposed: gaussian_copula (row-wise, extension-stable) or "
              "iman_conover (reorders the whole sample, marginals exact, not extension-stable)",
              {"gaussian_copula", "iman_conover"})
      .Default("gaussian_copula");
}

Schema SamplingSchema() {
  return Object(
      "How the dispersed inputs are sampled",
      {{"method", Enum("Design", {"monte_carlo", "latin_hypercube", "sobol", "grid",
                                  "one_at_a_time"})
                      .Default("monte_carlo")},
       {"runs", Integer("Runs per trade cell (monte_carlo, latin_hypercube, sobol; grid and "
                        "one_at_a_time set their own count)").Default(100).Min(1)},
       {"seed", Integer("Campaign seed of every random stream").Default(1).Min(0)},
       {"scramble", Bool("Scramble the Sobol' points (linear matrix scramble + digital shift)")
                        .Default(true)},
       {"levels", Integer("Grid: quantile levels per continuous input (discrete inputs use all "
                          "their values)").Default(3).Min(1)},
       {"low", Number(kDimensionless, "one_at_a_time: low quantile").Default(0.05).Greater(0)
                   .Less(1)},
       {"high", Number(kDimensionless, "one_at_a_time: high quantile").Default(0.95).Greater(0)
                    .Less(1)}});
}

Schema TradeSchema() {
  return Object(
      "Design variables: a full-factorial grid of cells, dispersions sampled inside each cell with "
      "the same random streams (common random numbers)",
      {{"variables",
        Array(Object("A design variable",
                     {{"pointer", String("JSON pointer of the scenario option")},
                      {"values", Array(Json("A value in the unit of the option (number in SI or "
                                            "quantity string)"),
                                       "Values, one cell each").MinItems(1)}}),
              "Design variables; the last varies fastest across cells")
            .Default(json::array())}});
}

PlanSpec ReadPlanSpec(const json& campaign) {
  PlanSpec spec;
  spec.dispersions = campaign.at("dispersions");
  for (const json& c : campaign.at("correlations")) {
    const json& between = c.at("between");
    spec.correlations.push_back({{between.at(0).get<std::string>(), between.at(1).get<std::string>()},
                                 c.at("rank").get<double>()});
  }
  spec.correlation_method = campaign.at("correlation_method").get<std::string>() == "iman_conover"
                                ? CorrelationMethod::kImanConover
                                : CorrelationMethod::kGaussianCopula;
  const json& s = campaign.at("sampling");
  SamplingSpec& sampling = spec.sampling;
  sampling.method_name = s.at("method").get<std::string>();
  const std::string& m = sampling.method_name;
  sampling.method = m == "monte_carlo"       ? SamplingMethod::kMonteCarlo
                    : m == "latin_hypercube" ? SamplingMethod::kLatinHypercube
                    : m == "sobol"           ? SamplingMethod::kSobol
                    : m == "grid"            ? SamplingMethod::kGrid
                                             : SamplingMethod::kOneAtATime;
  sampling.runs = s.at("runs").get<std::int64_t>();
  sampling.seed = s.at("seed").get<std::uint64_t>();
  sampling.scramble = s.at("scramble").get<bool>();
  sampling.levels = s.at("levels").get<std::int64_t>();
  sampling.low = s.at("low").get<double>();
  sampling.high = s.at("high").get<double>();
  for (const json& v : campaign.at("trade").at("variables")) {
    spec.trade.push_back({v.at("pointer").get<std::string>(), v.at("values").get<std::vector<json>>()});
  }
  return spec;
}

}  // namespace rotorsweep::dispersions
