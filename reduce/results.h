#pragma once
// The typed results of reduce (docs/reduce.md): what Analyse computes from the summary table, per
// trade cell and over the campaign. report.json and the report page are made from these by one
// writer, StatisticsJson (reduce/results_json.cc); the terminal summary reads them directly.
//
// Units: SI (m, s, m^2); angles in degrees where the name says _deg. A double that does not apply
// is NaN (written as JSON null); a block that does not apply is an empty std::optional (absent
// from the JSON). Intervals are two-sided at the analysis confidence unless named otherwise.
#include <Eigen/Dense>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config/display_unit.h"
#include "reduce/stats.h"

namespace rotorsweep::reduce {

// Distribution of one metric's finite values with order-statistic bounds of its percentiles at
// confidence `confidence` (statistics.md: the r-th order statistic bounds the P-quantile).
struct PercentileBound {
  double p = 0;                       // the quantile's probability
  double value = NAN;                 // sample quantile
  std::optional<int> upper_rank, lower_rank;  // 1-based ranks, when n suffices
  double upper_bound = NAN, lower_bound = NAN;  // the values at those ranks
};
struct Distribution {
  std::size_t n = 0;                  // values (NaN dropped)
  std::size_t n_without_value = 0;    // NaN values
  double mean = NAN, std = NAN;       // std: sample standard deviation (n > 1)
  double min = NAN, max = NAN;
  std::vector<PercentileBound> percentiles;  // 1, 5, 50, 95, 99 %
  double confidence = NAN;
};

// The low tail of a metric (reduce/tail_bounds.h): what a requirement on a lower limit reads.
struct LowTail {
  int n = 0;
  double p = 0.01;                    // the low quantile's probability
  double confidence = NAN;
  double min = NAN;
  double min_confidence = NAN;        // P(min <= p-quantile) = 1 - (1-p)^n
  double value = NAN;                 // sample p-quantile
  std::optional<int> lower_rank, upper_rank;  // 1-based, when n suffices
  double lower_bound = NAN, upper_bound = NAN;  // x_(lower_rank) <= x_p <= x_(upper_rank), each at `confidence`
  int runs_for_lower_bound = 0;       // n from which the minimum bounds the p-quantile at `confidence`
};

// A binomial proportion k/n with its intervals.
struct Proportion {
  int k = 0, n = 0;
  double p = NAN;                     // k / n
  Interval wilson, clopper_pearson;
  double lower_one_sided = NAN;       // Clopper-Pearson lower bound at the confidence
};

// One landing ellipse (local North/East about the mean): scale k, axes, orientation, and the
// empirical count of landings inside it out of the attempted runs.
struct EllipseResult {
  double k = NAN;
  double semi_major = NAN, semi_minor = NAN;  // [m]
  double azimuth_deg = NAN;                   // of the major axis from North towards East
  double area = NAN;                          // [m^2]
  int inside = 0, of = 0;
  std::optional<double> fraction_inside;      // inside / of (of > 0)
  std::optional<Interval> fraction_inside_cp;
  std::vector<Eigen::Vector2d> outline;       // local North/East [m]
};
struct EmpiricalEllipse {
  bool resolvable = false;
  std::string note;                           // why not, when not resolvable
  EllipseResult ellipse;                      // when resolvable
};
// The ellipses of one probability: Gaussian (chi-square scale), prediction (Hotelling), empirical.
struct EllipseSet {
  double p = NAN;
  EllipseResult chi2, hotelling;
  EmpiricalEllipse empirical;
};

struct LandingStats {
  int n_landed = 0, n_attempted = 0;
  Eigen::Vector2d target_W = Eigen::Vector2d::Zero();  // North/East [m]
  std::optional<Eigen::Vector2d> mean_local;           // landing mean - target (>= 1 landing)
  double offset_from_target = NAN, offset_azimuth_deg = NAN;
  std::optional<Eigen::Matrix2d> covariance;           // sample covariance (>= 3 landings) [m^2]
  double std_north = NAN, std_east = NAN;
  bool positive_definite = false;                      // and well conditioned (see kLandingConditionLimit)
  std::string degenerate_note;                         // why not, when a covariance exists but is degenerate
  std::vector<EllipseSet> ellipses;                    // one per ellipse probability (when positive definite)
};

// Airfield containment: runs whose footprint landed inside the polygon, of the attempted runs.
struct Containment {
  int inside = 0, of = 0;
  std::optional<double> fraction;                      // inside / of (of > 0), then:
  Interval clopper_pearson;
  double lower_one_sided = NAN;
  std::optional<double> gaussian_model_given_landing;  // fitted normal integrated over the polygon
  std::optional<double> gaussian_model;                // times the landed fraction (a model, not a verification)
  double gaussian_model_error_bound = 0.0;             // quadrature bound of the model (0: exact; non-convex fields)
  Distribution margin;                                 // signed distance - footprint [m]; -inf off the field
};

struct ClearanceStats {
  int n = 0, contact = 0, below_threshold = 0;         // runs with a clearance; <= 0; < threshold
  double threshold = NAN;                              // [m]
  double p_contact = NAN, p_contact_upper_one_sided = NAN, p_below_threshold = NAN;  // n > 0
  Interval p_contact_cp, p_below_threshold_cp;
  Distribution distribution;                           // min clearance [m]
};

struct CellCounts {
  std::size_t planned = 0;
  int done = 0, failed = 0, missing = 0, skipped = 0, attempted = 0, landed = 0;
};

// How a person reads a quantity: shown = SI / scale, with `symbol` (core/config/display_unit.h,
// one copy with plan.csv's units).
using DisplayUnit = config::DisplayUnit;

// One trade variable of a cell, as the user wrote its unit.
struct DesignValue {
  std::string name, pointer;
  double value_si = NAN;
  double value = NAN;          // in `unit`
  std::string unit;            // the user's symbol ("rpm")
  int level = -1;              // index on the trade axis of this variable (TradeAxis::values)
};

// The design of a trade cell: plan.json's cell_values[k] and the trade inputs of its first run.
struct CellDesign {
  std::optional<nlohmann::json> plan_values;                 // when plan.json has them
  std::vector<std::pair<std::string, double>> trade_inputs;  // name, SI value
  std::vector<DesignValue> shown;                            // the trade inputs in the user's units
  std::string label;                                         // "2400 rpm, 0.012 kg/m³"; "" without a trade
};

// One axis of the trade: a trade variable and its levels in the user's unit, in the order the
// campaign lists them.
struct TradeAxis {
  std::string name, pointer, unit;
  std::vector<double> values;   // in `unit`
};

// One dispersion as the campaign declares it: the distribution and its parameters as the user
// wrote them (quantity strings keep their units), plus a one-line description for people.
struct DispersionProvenance {
  std::string pointer, distribution, text;
  nlohmann::json parameters;
};

enum class Verdict { kPass, kFail, kNotDemonstrable };
const char* ToString(Verdict v);  // "pass", "fail", "not_demonstrated" (the one name: terminal NOT DEMONSTRATED)

struct RequirementCell {
  int cell = 0;
  Verdict verdict = Verdict::kPass;
  std::string text;                  // one sentence for people
  int n = 0, failures = 0;
  int needed_runs = 0;               // 0: none stated
  double bound = NAN;                // the order statistic, min or max judged
  double demonstrated_reliability = NAN;
};

struct CellResult {
  int cell = 0;
  CellDesign design;
  CellCounts counts;
  std::optional<Proportion> success;       // landed of attempted (attempted > 0)
  LandingStats landing;
  std::optional<Containment> containment;  // with an airfield
  std::optional<ClearanceStats> clearance; // with a clearance model
  std::map<std::string, Distribution> metrics;  // done runs, by metric or derived column name
  std::map<std::string, LowTail> low_tails;     // P1 of min_clearance / airfield_margin (reduce/tail_bounds.h)
};

struct RequirementResult {
  std::string name, metric, kind;
  double threshold = 0;
  std::optional<double> probability;
  double confidence = 0;
  std::vector<RequirementCell> cells;
  Verdict verdict = Verdict::kPass;        // the worst over the cells
};

struct MetricSummary {                     // over all done runs
  std::string name, unit, kind;
  Distribution stats;
};

struct FailureGroup {                      // attempted runs that did not land, by outcome and reason
  std::string outcome, failure, reason;
  std::vector<std::int64_t> runs;
};

struct SensitivityEntry {                  // Spearman of one metric with one dispersed input
  std::string metric, input;
  double r = NAN, t = NAN, p = NAN, p_bonferroni = NAN;
  int n = 0;
  bool significant = false;                // p_bonferroni < alpha
};
struct Sensitivity {
  double alpha = 0.05;
  std::vector<std::string> inputs;
  std::vector<SensitivityEntry> entries;
};

struct CellComparison {                    // paired (McNemar) comparison of landing outcomes
  int cell_a = 0, cell_b = 0;
  McNemarResult test;
  bool significant = false;
};

struct ClearanceRun {                      // the closest approach of one run
  std::int64_t run = -1;
  double min_distance = NAN, time = NAN;
  std::string envelope_part, obstacle;
  Eigen::Vector3d witness_envelope_W = Eigen::Vector3d::Constant(NAN), witness_obstacle_W = Eigen::Vector3d::Constant(NAN);
  int refined_intervals = 0;
  long evaluations = 0;
};

struct Provenance {
  std::string campaign_dir, campaign_hash, campaign_tool_version, campaign_git_revision, campaign_created,
      description, reduced_at, reduce_tool_version, reduce_git_revision;
  std::vector<std::string> warnings;
  std::string sampling_method = "";        // monte_carlo | latin_hypercube | sobol | grid | ...
  std::optional<std::uint64_t> seed = std::nullopt;  // the campaign seed
  int runs_per_cell = 0;                   // the sampling's run count (per trade cell)
  nlohmann::json sampling = nlohmann::json::object();  // the campaign's /sampling as written
  std::vector<DispersionProvenance> dispersions = {};
};

struct CampaignCounts {
  std::size_t planned = 0;
  int done = 0, failed = 0, missing = 0, corrupt = 0, foreign = 0, landed = 0, cells = 1;
};

// Everything reduce computes: report.json without the per-run rows and tracks.
struct Statistics {
  Provenance provenance;
  CampaignCounts counts;
  std::vector<CellResult> cells;
  std::vector<RequirementResult> requirements;
  std::vector<MetricSummary> metrics;
  std::vector<FailureGroup> failures;      // most frequent first
  Sensitivity sensitivity;
  std::vector<CellComparison> comparisons; // every pair of cells, for 2..24 cells
  std::vector<TradeAxis> trade_axes;       // empty without a trade
  std::optional<std::vector<ClearanceRun>> clearance_runs;  // with a clearance model
  bool requirement_failed = false;         // some requirement judged "fail" in some cell
};

struct AnalysisOptions;  // reduce/reduce.h

// The one writer of the statistics as JSON (report.json and the page's data, docs/reduce.md).
nlohmann::json StatisticsJson(const Statistics& statistics, const AnalysisOptions& analysis);

}  // namespace rotorsweep::reduce
