// The /optimize and /worst_case sections (spec.h).
#include "optimize/spec.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <variant>

#include "campaigns/layout/analysis_schema.h"
#include "core/config/loader.h"
#include "core/config/schema.h"
#include "core/config/text.h"
#include "core/config/trim.h"
#include "core/scenario/scenario_schema.h"
#include "core/scenario/summary_units.h"
#include "dispersions/plan.h"
#include "reduce/analysis_check.h"
#include "reduce/display.h"

namespace rotorsweep::optimize {
namespace {

using config::ConfigError;
using config::Schema;
using nlohmann::json;

const std::vector<std::string> kAlgorithms = {"cobyla", "bobyqa", "neldermead", "sbplx",
                                              "direct", "direct_l", "isres", "crs2"};
const std::vector<std::string> kGlobal = {"direct", "direct_l", "isres", "crs2"};

Schema AlgorithmFields(const char* what, const char* algorithm_default, int budget) {
  using namespace config;
  return Object(what, {
      {"name", Enum("NLopt derivative-free algorithm: cobyla (local, constraints), bobyqa, "
                    "neldermead, sbplx (local, bounds only), direct, direct_l, crs2 (global, "
                    "bounds only), isres (global, constraints)", kAlgorithms)
                   .Default(algorithm_default)},
      {"max_evaluations", Integer("Evaluation budget (each evaluation is a mini-campaign)")
                              .Default(budget).Min(1)},
      {"xtol_rel", Number(kDimensionless, "Stop when a step changes the design (scaled to [0, 1] "
                                          "per variable) by less than this").Default(1e-3).Min(0)},
      {"ftol_rel", Number(kDimensionless, "Stop when a step changes the objective by less than "
                                          "this fraction").Default(1e-4).Min(0)},
      {"ftol_abs", Number(kDimensionless, "Stop when a step changes the objective by less than "
                                          "this (SI)").Default(0).Min(0)},
      {"initial_step", Number(kDimensionless, "First step of a local algorithm, as a fraction of "
                                              "each variable's range").Default(0.25).Greater(0)
                           .Max(1)},
      {"seed", Integer("Seed of the stochastic algorithms (isres, crs2)").Default(1).Min(0)},
  });
}

Schema BuildOptimizeSchema() {
  using namespace config;
  const Schema* requirements = Find(campaigns::AnalysisSchema(), "/requirements");
  return Object(
      "Design optimisation under dispersions (rotorsweep optimize, docs/optimize.md)",
      {{"design",
        Array(Object("A design variable",
                     {{"pointer", String("Scenario JSON pointer of a number option")},
                      {"also", Array(String("Scenario JSON pointer"), "Further options set to the "
                                     "same value (e.g. the other rotor of a coaxial pair)")
                                   .Optional()},
                      {"lower", Json("Lower bound: SI number or a quantity of the option's "
                                     "dimension (its unit is the one reports use)")},
                      {"upper", Json("Upper bound, same dimension")},
                      {"start", Json("Start (absent: the base scenario's value, else the middle "
                                     "of the bounds)").Optional()}}),
              "Design variables").MinItems(1).MaxItems(16)},
       {"objective",
        Object("What is minimised (or maximised): a statistic of a metric over the N runs",
               {{"metric", String("Summary metric or derived column (energy, "
                                  "touchdown_vertical_speed, airfield_margin, ...); for "
                                  "ellipse_semi_major: landing").Default("landing")},
                {"statistic", Enum("Statistic over the done runs",
                                   {"mean", "std", "min", "max", "percentile",
                                    "ellipse_semi_major"}).Default("mean")},
                {"probability", Number(kDimensionless, "percentile: the quantile; "
                                       "ellipse_semi_major: the ellipse probability")
                                    .Greater(0).Less(1).Optional()},
                {"sense", Enum("minimize or maximize", {"minimize", "maximize"})
                              .Default("minimize")}})},
       {"constraints", requirements ? requirements->Default(json::array())
                                    : Array(Json("A requirement"), "Constraints")
                                          .Default(json::array())},
       {"algorithm", AlgorithmFields("The optimiser", "cobyla", 40)},
       {"batch", Integer("Designs flown at once at most, through one pool, when the algorithm "
                         "chooses them without each other's values (docs/optimize.md, "
                         "Parallelism); 1: one at a time").Default(64).Min(1).Max(1024)},
       {"verification",
        Object("The independent campaign flown at the optimum",
               {{"runs", Integer("Runs (fresh draws)").Default(200).Min(2)},
                {"seed", Integer("Sampling seed (absent: the campaign's seed + 1000003)")
                             .Min(0).Optional()}})}});
}

Schema BuildWorstCaseSchema() {
  using namespace config;
  return Object(
      "Worst-case search over the dispersed inputs (rotorsweep worst-case, docs/optimize.md)",
      {{"metric", String("The margin: a summary metric or derived column (min_clearance, "
                         "airfield_margin, ...)")},
       {"sense", Enum("minimize (the smallest margin) or maximize (the largest value, e.g. a "
                      "touchdown speed)", {"minimize", "maximize"}).Default("minimize")},
       {"probability_region",
        Number(kDimensionless, "Central probability of the interval searched for each input "
                               "whose distribution is unbounded (normal, lognormal, weibull)")
            .Default(0.9973).Greater(0).Less(1)},
       {"cell", Integer("Trade cell whose design is held").Default(0).Min(0)},
       {"inputs", Array(String("Pointer of a dispersed input"),
                        "Inputs searched (absent: every continuous scalar dispersion)")
                      .Optional()},
       {"screening_levels", Integer("Grid levels per input of the screening campaign (flown in "
                                    "parallel, one run per point)").Default(3).Min(2).Max(9)},
       {"global", Object("An NLopt global search after the screening (optional)",
                         {{"name", Enum("Global algorithm, or none",
                                        {"none", "direct", "direct_l", "isres", "crs2"})
                                       .Default("none")},
                          {"max_evaluations", Integer("Its budget").Default(30).Min(1)}})},
       {"local", AlgorithmFields("The local search from the worst point found", "bobyqa", 30)},
       {"batch", Integer("Designs flown at once at most, through one pool, when the algorithm "
                         "chooses them without each other's values (docs/optimize.md, "
                         "Parallelism); 1: one at a time").Default(64).Min(1).Max(1024)}});
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Checks that `metric` is a numeric metric the runs carry or reduce derives; returns its unit.
std::string CheckMetric(const std::string& metric, const std::optional<reduce::SummaryMetricUnits>& units,
                        const json& analysis, const std::string& file, const std::string& where,
                        std::vector<ConfigError>& errors) {
  for (const reduce::DerivedMetric& d : reduce::DerivedMetrics()) {
    if (metric != d.name) continue;
    if (d.boolean) {
      errors.push_back({file, where, fmt::format("{} is a pass/fail metric; use a numeric one "
                                                 "(e.g. airfield_margin)", metric)});
      return "";
    }
    const std::string needs = d.needs;
    if (!needs.empty() && (!analysis.contains(needs) || analysis[needs].is_null())) {
      errors.push_back({file, where, fmt::format("{} needs /analysis/{}", metric, needs)});
    }
    return d.unit;
  }
  if (!units) return "";  // the scenario cannot be built here; reduce checks the runs
  if (const auto it = units->find(metric); it != units->end()) return it->second;
  std::vector<std::string> names;
  for (const auto& [name, unit] : *units) names.push_back(name);
  for (const reduce::DerivedMetric& d : reduce::DerivedMetrics())
    if (!d.boolean) names.push_back(d.name);
  errors.push_back({file, where, fmt::format("unknown metric \"{}\"; one of: {}", metric, JoinNames(names))});
  return "";
}

AlgorithmSpec ReadAlgorithm(const json& a) {
  AlgorithmSpec s;
  s.name = a.at("name").get<std::string>();
  s.max_evaluations = a.at("max_evaluations").get<int>();
  s.xtol_rel = a.at("xtol_rel").get<double>();
  s.ftol_rel = a.at("ftol_rel").get<double>();
  s.ftol_abs = a.at("ftol_abs").get<double>();
  s.initial_step = a.at("initial_step").get<double>();
  s.seed = a.at("seed").get<std::uint64_t>();
  return s;
}

// The option's own range as a rule broken by `v`, or "".
std::string RangeRule(const Schema& s, double v) {
  if (s.min() && v < *s.min()) return fmt::format("must be >= {} (the option's range)", *s.min());
  if (s.max() && v > *s.max()) return fmt::format("must be <= {} (the option's range)", *s.max());
  if (s.greater() && !(v > *s.greater()))
    return fmt::format("must be > {} (the option's range)", *s.greater());
  if (s.less() && !(v < *s.less())) return fmt::format("must be < {} (the option's range)", *s.less());
  return "";
}

// The unit a bound was written in: ("rpm", SI value of 1 rpm); a bare number: the SI symbol.
std::pair<std::string, double> UnitOf(const json& value, config::Dimension dim) {
  if (value.is_string()) {
    const std::string raw = value.get<std::string>();
    const std::string text(config::Trim(raw));
    const std::size_t space = text.find_first_of(" \t");
    if (space != std::string::npos) {
      const std::string rest = text.substr(space + 1);
      const std::string unit(config::Trim(rest));
      try {
        const config::Quantity q = config::ParseQuantity("1 " + unit);
        if (q.dim == dim && q.value_si != 0) return {unit, q.value_si};
      } catch (const std::exception&) {
      }
    }
  }
  return {config::SiUnitSymbol(dim), 1.0};
}

OptimizeSpec ReadOptimize(const json& section, const campaigns::LoadedCampaign& loaded,
                          const std::optional<reduce::SummaryMetricUnits>& units,
                          const std::filesystem::path& base_dir, const config::Document& doc,
                          std::vector<ConfigError>& errors) {
  OptimizeSpec spec;
  spec.section = section;
  const json& scenario = loaded.campaign.at("scenario");
  const json& analysis = loaded.campaign.at("analysis");
  auto origin = [&](const std::string& p) { return doc.origins.Lookup(p); };
  std::set<std::string> dispersed;
  for (const dispersions::PlanInput& in : loaded.plan.inputs) dispersed.insert(in.pointer);
  if (loaded.plan.cells > 1) {
    errors.push_back({origin("/trade"), "/trade",
                      fmt::format("the campaign has {} trade cells; optimize flies one design per "
                                  "evaluation: remove /trade (its variables can be design "
                                  "variables)", loaded.plan.cells)});
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < section.at("design").size(); ++i) {
    const json& d = section["design"][i];
    const std::string where = fmt::format("/optimize/design/{}", i);
    DesignVariable v;
    v.pointer = d.at("pointer").get<std::string>();
    v.name = dispersions::InputName(v.pointer);
    const Schema* target = v.pointer.empty() || v.pointer.front() != '/'
                               ? nullptr
                               : config::Find(scenario::ScenarioSchema(), v.pointer, &scenario);
    if (!target) {
      errors.push_back({origin(where + "/pointer"), where + "/pointer",
                        fmt::format("{} names no scenario option (see `rotorsweep config explain "
                                    "--kind scenario`)", v.pointer)});
      continue;
    }
    if (target->kind() != config::Kind::kNumber) {
      errors.push_back({origin(where + "/pointer"), where + "/pointer",
                        fmt::format("{} is {}, not a number option: only numbers can be design "
                                    "variables", v.pointer, target->TypeName())});
      continue;
    }
    bool present = true;
    try {
      (void)scenario.at(json::json_pointer(v.pointer));
    } catch (const std::exception&) {
      present = false;
    }
    if (!present) {
      errors.push_back({origin(where + "/pointer"), where + "/pointer",
                        fmt::format("{} is not set in the campaign's scenario (an optional option "
                                    "left out); set it in /overrides first", v.pointer)});
      continue;
    }
    if (dispersed.count(v.pointer)) {
      errors.push_back({origin(where + "/pointer"), where + "/pointer",
                        fmt::format("{} is dispersed or a trade variable in this campaign; a "
                                    "design variable must be neither", v.pointer)});
      continue;
    }
    if (!seen.insert(v.pointer).second) {
      errors.push_back({origin(where + "/pointer"), where + "/pointer",
                        fmt::format("{} is a design variable twice", v.pointer)});
      continue;
    }
    v.dim = target->dimension();
    bool ok = true;
    if (d.contains("also")) {
      for (std::size_t k = 0; k < d["also"].size(); ++k) {
        const std::string p = d["also"][k].get<std::string>();
        const std::string at = fmt::format("{}/also/{}", where, k);
        const Schema* t = p.empty() || p.front() != '/' ? nullptr
                                                        : config::Find(scenario::ScenarioSchema(), p, &scenario);
        bool set = t != nullptr;
        if (set) {
          try {
            (void)scenario.at(json::json_pointer(p));
          } catch (const std::exception&) {
            set = false;
          }
        }
        if (!t || !set || t->kind() != config::Kind::kNumber || !(t->dimension() == v.dim)) {
          errors.push_back({origin(at), at, fmt::format("{} names no number option of the scenario "
                                                        "with the dimension of {}", p, v.pointer)});
          ok = false;
        } else if (dispersed.count(p) || !seen.insert(p).second) {
          errors.push_back({origin(at), at, fmt::format("{} is dispersed, traded or a design "
                                                        "variable already", p)});
          ok = false;
        } else {
          v.also.push_back(p);
        }
      }
    }
    auto bound = [&](const char* key, double& out) {
      const std::string p = where + "/" + key;
      try {
        out = config::ToSi(d.at(key), v.dim);
      } catch (const std::exception& e) {
        errors.push_back({origin(p), p, fmt::format("{} (the dimension of {})", e.what(), v.pointer)});
        ok = false;
        return;
      }
      if (const std::string rule = RangeRule(*target, out); !rule.empty()) {
        errors.push_back({origin(p), p, fmt::format("{} {}", config::FormatSi(out, v.dim), rule)});
        ok = false;
      }
    };
    bound("lower", v.lower);
    bound("upper", v.upper);
    if (!ok) continue;
    if (!(v.lower < v.upper)) {
      errors.push_back({origin(where + "/upper"), where + "/upper",
                        fmt::format("must be > lower ({}), got {}", config::FormatSi(v.lower, v.dim),
                                    config::FormatSi(v.upper, v.dim))});
      continue;
    }
    std::tie(v.unit, v.unit_si) = UnitOf(d.at("lower"), v.dim);
    if (d.contains("start")) {
      bound("start", v.start);
      if (!ok) continue;
      if (v.start < v.lower || v.start > v.upper) {
        errors.push_back({origin(where + "/start"), where + "/start",
                          "must lie within [lower, upper]"});
        continue;
      }
    } else {
      const json& base = scenario.at(json::json_pointer(v.pointer));
      const double b = base.is_number() ? base.get<double>() : NAN;
      v.start = std::isfinite(b) && b >= v.lower && b <= v.upper ? b : 0.5 * (v.lower + v.upper);
    }
    spec.design.push_back(v);
  }

  const json& o = section.at("objective");
  spec.objective.metric = o.at("metric").get<std::string>();
  const std::string stat = o.at("statistic").get<std::string>();
  const std::map<std::string, Statistic> stats = {
      {"mean", Statistic::kMean}, {"std", Statistic::kStd}, {"min", Statistic::kMin},
      {"max", Statistic::kMax}, {"percentile", Statistic::kPercentile},
      {"ellipse_semi_major", Statistic::kEllipseSemiMajor}};
  spec.objective.statistic = stats.at(stat);
  spec.objective.maximize = o.at("sense").get<std::string>() == "maximize";
  const bool needs_p = spec.objective.statistic == Statistic::kPercentile ||
                       spec.objective.statistic == Statistic::kEllipseSemiMajor;
  if (needs_p && !o.contains("probability")) {
    errors.push_back({origin("/optimize/objective"), "/optimize/objective/probability",
                      fmt::format("required for statistic {}", stat)});
  } else if (needs_p) {
    spec.objective.probability = o.at("probability").get<double>();
  } else {
    spec.objective.probability = std::numeric_limits<double>::quiet_NaN();  // takes none
  }
  if (spec.objective.statistic == Statistic::kEllipseSemiMajor) {
    spec.objective.unit = "m";
  } else {
    spec.objective.unit = CheckMetric(spec.objective.metric, units, analysis,
                                      origin("/optimize/objective/metric"),
                                      "/optimize/objective/metric", errors);
  }

  // Constraints: the requirement rules of /analysis, checked by reduce's own check.
  spec.constraints = section.at("constraints");
  if (!spec.constraints.empty()) {
    json as_analysis = analysis;
    as_analysis["requirements"] = spec.constraints;
    const std::string file = origin("/optimize/constraints");
    for (ConfigError e : reduce::CheckAnalysis(as_analysis, units ? &*units : nullptr, base_dir, file)) {
      const std::string prefix = "/analysis/requirements";
      if (e.pointer.rfind(prefix, 0) != 0) continue;  // /analysis itself: the campaign's check
      e.pointer = "/optimize/constraints" + e.pointer.substr(prefix.size());
      errors.push_back(std::move(e));
    }
    for (json& c : spec.constraints) {  // thresholds as SI numbers (checked just above)
      if (!c.contains("threshold") || c["threshold"].is_number()) continue;
      try {
        c["threshold"] = config::ParseQuantity(c["threshold"].get<std::string>()).value_si;
      } catch (const std::exception&) {
      }
    }
  }
  spec.algorithm = ReadAlgorithm(section.at("algorithm"));
  if (!spec.constraints.empty() && !TakesConstraints(spec.algorithm.name)) {
    errors.push_back({origin("/optimize/algorithm/name"), "/optimize/algorithm/name",
                      fmt::format("{} takes no constraints and this problem has {}; use cobyla "
                                  "(local) or isres (global)", spec.algorithm.name,
                                  spec.constraints.size())});
  }
  spec.verification_runs = section.at("verification").at("runs").get<std::int64_t>();
  spec.batch = section.at("batch").get<int>();
  spec.verification_seed = section["verification"].contains("seed")
                               ? section["verification"]["seed"].get<std::uint64_t>()
                               : loaded.spec.plan.sampling.seed + 1000003;
  return spec;
}

// Which scalar distributions have a bounded support (the search interval is then the support),
// and which are discrete (held at their median).
bool BoundedDistribution(const json& d) {
  const std::string name = d.value("distribution", "");
  if (name == "normal" || name == "lognormal" || name == "weibull") return false;
  if (name == "truncated_normal") return d.contains("min") && d.contains("max");
  if (name == "percent_of_nominal") return d.value("shape", "uniform") != "normal";
  return true;
}
bool DiscreteDistribution(const json& d) {
  const std::string name = d.value("distribution", "");
  return name == "choice" || name == "uniform_integer" || name == "constant";
}

// The search interval of every dispersed scalar input from two one-at-a-time plans: at quantiles
// 1e-12 and 1 - 1e-12 (the support of bounded distributions) and at the central probability
// region (unbounded ones). Values come from the plan's own quantile functions.
WorstCaseSpec ReadWorstCase(const json& section, const campaigns::LoadedCampaign& loaded,
                            const std::optional<reduce::SummaryMetricUnits>& units,
                            const config::Document& doc, std::vector<ConfigError>& errors) {
  WorstCaseSpec spec;
  spec.section = section;
  auto origin = [&](const std::string& p) { return doc.origins.Lookup(p); };
  spec.metric = section.at("metric").get<std::string>();
  spec.maximize = section.at("sense").get<std::string>() == "maximize";
  spec.unit = CheckMetric(spec.metric, units, loaded.campaign.at("analysis"),
                          origin("/worst_case/metric"), "/worst_case/metric", errors);
  spec.probability_region = section.at("probability_region").get<double>();
  spec.cell = section.at("cell").get<int>();
  if (spec.cell >= loaded.plan.cells) {
    errors.push_back({origin("/worst_case/cell"), "/worst_case/cell",
                      fmt::format("the campaign has {} trade cell{} (0..{}), got {}", loaded.plan.cells,
                                  loaded.plan.cells == 1 ? "" : "s", loaded.plan.cells - 1, spec.cell)});
  }
  spec.screening_levels = section.at("screening_levels").get<int>();
  spec.batch = section.at("batch").get<int>();
  const std::string global = section.at("global").at("name").get<std::string>();
  spec.global_algorithm = global == "none" ? "" : global;
  spec.global_evaluations = section["global"].at("max_evaluations").get<int>();
  spec.local = ReadAlgorithm(section.at("local"));
  if (IsGlobal(spec.local.name)) {
    errors.push_back({origin("/worst_case/local/name"), "/worst_case/local/name",
                      fmt::format("{} is a global algorithm; the local search takes cobyla, "
                                  "bobyqa, neldermead or sbplx (a global one goes in "
                                  "/worst_case/global/name)", spec.local.name)});
  }

  // Which dispersion items are searchable scalars.
  std::map<std::string, json> scalar_of;  // output pointer -> its scalar distribution
  for (const json& item : loaded.campaign.at("dispersions")) {
    const std::string kind = item.value("distribution", "");
    if (kind == "wind") {
      scalar_of[item.at("pointer").get<std::string>()] = item.at("speed");
      scalar_of[item.at("direction_pointer").get<std::string>()] =
          item.contains("direction") ? item["direction"] : json{{"distribution", "uniform"}};
    } else if (kind != "cone" && kind != "rotation") {
      scalar_of[item.at("pointer").get<std::string>()] = item;
    }
  }
  std::set<std::string> wanted;
  if (section.contains("inputs")) {
    for (std::size_t i = 0; i < section["inputs"].size(); ++i) {
      const std::string p = section["inputs"][i].get<std::string>();
      const std::string where = fmt::format("/worst_case/inputs/{}", i);
      const auto it = scalar_of.find(p);
      if (it == scalar_of.end()) {
        errors.push_back({origin(where), where, fmt::format("{} is not a dispersed scalar input "
                                                            "of this campaign", p)});
      } else if (DiscreteDistribution(it->second)) {
        errors.push_back({origin(where), where, fmt::format("{} has a discrete distribution; the "
                                                            "search takes continuous inputs", p)});
      } else {
        wanted.insert(p);
      }
    }
  }
  dispersions::PlanSpec oat = loaded.spec.plan;
  oat.trade.clear();
  oat.correlations.clear();
  oat.sampling.method = dispersions::SamplingMethod::kOneAtATime;
  oat.sampling.method_name = "one_at_a_time";
  auto extremes = [&](double low) {
    oat.sampling.low = low;
    oat.sampling.high = 1 - low;
    return dispersions::MakeRunPlan(oat, loaded.campaign.at("scenario"), "");
  };
  const dispersions::RunPlan support = extremes(1e-12);
  const dispersions::RunPlan region = extremes(0.5 * (1 - spec.probability_region));
  const std::map<std::string, std::string> user_units = reduce::UserUnitsByPointer(loaded.campaign);
  auto shown = [&](const dispersions::PlanInput& in) {
    const auto u = user_units.find(in.pointer);
    return reduce::ChooseDisplayUnit(in.unit, u == user_units.end() ? "" : u->second);
  };
  spec.shown = reduce::ChooseDisplayUnit(spec.unit, "");
  for (std::size_t j = 0; j < support.inputs.size(); ++j) {
    const dispersions::PlanInput& in = support.inputs[j];
    const auto it = scalar_of.find(in.pointer);
    const bool searchable = it != scalar_of.end() && !DiscreteDistribution(it->second);
    if (!searchable || (!wanted.empty() && !wanted.count(in.pointer))) {
      spec.held.emplace_back(in.pointer, support.rows.front().values[j]);
      spec.held_shown.push_back(shown(in));
      continue;
    }
    WorstCaseInput w;
    w.pointer = in.pointer;
    w.name = in.name;
    w.unit = in.unit;
    w.shown = shown(in);
    w.bounded = BoundedDistribution(it->second);
    const dispersions::RunPlan& plan = w.bounded ? support : region;
    w.lower = w.upper = plan.rows.front().values[j];
    w.nominal = plan.rows.front().values[j];
    for (const dispersions::PlanRow& row : plan.rows) {
      w.lower = std::min(w.lower, row.values[j]);
      w.upper = std::max(w.upper, row.values[j]);
    }
    if (w.upper > w.lower) spec.inputs.push_back(w);
    else {
      spec.held.emplace_back(in.pointer, w.nominal);
      spec.held_shown.push_back(w.shown);
    }
  }
  if (spec.inputs.size() > 10) {
    errors.push_back({origin("/worst_case"), "/worst_case/inputs",
                      fmt::format("{} inputs to search; list at most 10 in /worst_case/inputs (the "
                                  "screening grid has levels^inputs runs)", spec.inputs.size())});
  }
  if (spec.inputs.empty()) {
    errors.push_back({origin("/worst_case"), "/worst_case",
                      "no continuous dispersed input to search (the campaign's /dispersions)"});
  }
  return spec;
}

}  // namespace

const char* ToString(Statistic s) {
  switch (s) {
    case Statistic::kMean: return "mean";
    case Statistic::kStd: return "std";
    case Statistic::kMin: return "min";
    case Statistic::kMax: return "max";
    case Statistic::kPercentile: return "percentile";
    case Statistic::kEllipseSemiMajor: return "ellipse_semi_major";
  }
  return "?";
}

bool TakesConstraints(const std::string& a) { return a == "cobyla" || a == "isres"; }
bool IsGlobal(const std::string& a) {
  return std::find(kGlobal.begin(), kGlobal.end(), a) != kGlobal.end();
}

const config::Schema& OptimizeSchema() {
  static const config::Schema schema = BuildOptimizeSchema();
  return schema;
}
const config::Schema& WorstCaseSchema() {
  static const config::Schema schema = BuildWorstCaseSchema();
  return schema;
}

Problem LoadProblem(const std::vector<std::string>& files, const std::vector<std::string>& sets,
                    Section wanted) {
  config::Document doc = config::LoadFiles(files, sets);
  Problem problem;
  problem.file = files.empty() ? std::string() : files.front();
  problem.base_dir = std::filesystem::absolute(problem.file).parent_path();
  const char* key = wanted == Section::kOptimize ? "optimize" : "worst_case";
  // The two sections are validated on their own; the rest is a campaign.
  config::Document sections;
  std::vector<ConfigError> errors;
  for (const char* name : {"optimize", "worst_case"}) {
    if (!doc.value.contains(name)) continue;
    if (std::string(name) == key) {
      sections.value[name] = doc.value[name];
      sections.origins.CopySubtree(doc.origins, std::string("/") + name, std::string("/") + name);
    }
    doc.value.erase(name);
    doc.origins.EraseSubtree(std::string("/") + name);
  }
  if (!sections.value.contains(key)) {
    throw config::ConfigErrors({{problem.file, std::string("/") + key,
                                 fmt::format("required: this command reads the campaign's /{} "
                                             "section (docs/optimize.md)", key)}});
  }
  const config::Schema wrapper = config::Object(
      "", {{key, wanted == Section::kOptimize ? OptimizeSchema() : WorstCaseSchema()}});
  config::ValidationResult checked = config::Validate(wrapper, sections);
  problem.campaign = campaigns::LoadCampaignDocument(std::move(doc), problem.file);
  if (!checked.ok()) throw config::ConfigErrors(std::move(checked.errors));
  // The campaign's own analysis, as `run` checks it.
  const std::optional<reduce::SummaryMetricUnits> units =
      scenario::SummaryMetricUnitsOf(problem.campaign.campaign.at("scenario"));
  errors = reduce::CheckAnalysis(problem.campaign.campaign.at("analysis"), units ? &*units : nullptr,
                                 problem.base_dir, problem.file);
  if (!errors.empty()) throw config::ConfigErrors(std::move(errors));
  const json& section = checked.normalized.at(key);
  if (wanted == Section::kOptimize) {
    problem.optimize = ReadOptimize(section, problem.campaign, units, problem.base_dir, sections, errors);
  } else {
    problem.worst_case = ReadWorstCase(section, problem.campaign, units, sections, errors);
  }
  if (!errors.empty()) throw config::ConfigErrors(std::move(errors));
  return problem;
}

}  // namespace rotorsweep::optimize
