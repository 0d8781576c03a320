#pragma once
// The validation of a campaign's /analysis section before anything runs (docs/campaigns.md,
// "What is checked before anything runs"): everything reduce would refuse later, reported with the
// campaign file, the JSON pointer and the rule, as config::ConfigError (the campaign loader's
// error type; cli prints them and exits 2).
//
//   /analysis/requirements/I/metric     a numeric summary metric of the scenario's runs
//                                       (SummaryMetricUnits, built by the caller from the
//                                       simulator's own summary table), or a metric reduce derives
//                                       (DerivedMetrics); landed_inside_airfield needs an airfield,
//                                       min_clearance (and min_clearance_time) a clearance model,
//                                       airfield_margin an airfield
//   /analysis/requirements/I/threshold  present unless the metric is boolean; a number (SI) or a
//                                       quantity string of the metric's dimension ("1 kg" on a
//                                       speed is refused: expected a velocity (m/s), like
//                                       touchdown_vertical_speed)
//   /analysis/requirements/I/probability  present for probability, percentile_max, percentile_min
//   /analysis/airfield/vertices         a simple polygon (no self-intersection, no zero area)
//   /analysis/clearance/envelope/I, /analysis/clearance/obstacles/I  each primitive well formed
//                                       (radii and extents > 0, non-zero axis, mesh readable, its
//                                       indices in range; meshes only among obstacles)
// and, once those pass, AnalysisOptions::FromJson itself (anything else it refuses: /analysis).
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config/error.h"

namespace rotorsweep::reduce {

/// Summary metric name -> the SI unit symbol its runs write ("m/s", "rad", "1"): the numeric
/// metrics of sim::Simulator::Summary() of the campaign's scenario.
using SummaryMetricUnits = std::map<std::string, std::string>;

/// A metric reduce computes itself (the derived columns of the summary table and the two
/// booleans): the one table of their names and units.
struct DerivedMetric {
  const char* name;
  const char* unit;    // SI symbol; "" for the booleans
  bool boolean;        // judged as pass/fail per run, takes no threshold
  const char* needs;   // "airfield", "clearance" or "" (the analysis field it needs)
};
const std::vector<DerivedMetric>& DerivedMetrics();

/// Every problem of `analysis` (the campaign's /analysis, normalized or as written; null = none),
/// each with `file`, a pointer under /analysis and the rule. `summary_metrics` null: the summary
/// metrics are not known (metric names and threshold units of summary metrics are then not
/// checked). Relative mesh files are resolved against `base_dir`. Never throws for bad input.
std::vector<config::ConfigError> CheckAnalysis(const nlohmann::json& analysis,
                                               const SummaryMetricUnits* summary_metrics,
                                               const std::filesystem::path& base_dir,
                                               const std::string& file);

}  // namespace rotorsweep::reduce
