#pragma once
// One evaluation of the optimiser or of the worst-case search: a mini-campaign derived from the
// problem's campaign (design values or inputs written as overrides), claimed, flown by the
// campaign supervisor (the same runner, pool and executors as `rotorsweep run`, so local, Slurm and
// MPI alike), and reduced by reduce::Reduce. A mini-campaign is an ordinary campaign directory:
// `status`, `resume`, `reduce`, `report` and `rerun` work on it, a killed one continues where it
// stopped (ClaimCampaignDirectory of the same hash), and its runs never fly twice.
//
// Common random numbers: a derived campaign keeps the campaign's sampling (method, runs, seed) and
// its dispersions, so every design flies the same N draws (dispersions/plan.h: the draws depend on
// the seed, the run index and the pointer only); a verification campaign changes the seed and the
// number of runs (fresh, independent draws).
//
// Statistics (SI): a metric's values are those of the attempted runs of one trade cell; a run
// without a value (crashed, failed, not landed for landing metrics) is left out of an objective's
// statistic and counted (n_without_value), and counts as violating a constraint.
//
// Constraint values g <= 0 mean satisfied; from a requirement (reduce's kinds) at level
// P (probability, or 1 for min/max) on a metric with an upper limit: g = Q_P(x) - threshold; with a
// lower limit (percentile_min, min, min_clearance): g = threshold - Q_{1-P}(x); Q the sample
// quantile with linear interpolation (numpy's default); landed_inside_airfield is judged on
// airfield_margin (lower limit 0), landed as g = P - (landed / attempted). These are point
// estimates on the optimiser's fixed sample; the verification campaign judges the requirements
// with confidence (reduce's verdicts).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "campaigns/campaign_schema.h"
#include "campaigns/executor_factory.h"
#include "campaigns/slurm_executor.h"
#include "campaigns/supervisor.h"
#include "optimize/spec.h"
#include "reduce/reduce.h"

namespace rotorsweep::optimize {

/// How evaluations are executed (as `rotorsweep run`'s flags).
struct ExecutionOptions {
  int workers = 0;                    // 0: the campaign's execution.workers; 0 there: every core
  std::string backend = "local";      // local, or one make_executor builds (slurm, mpi)
  campaigns::ExecutorFactory make_executor;
  std::string launch = "pool";        // local: pool | fork | spawn
  int progress = 0;                   // as SuperviseOptions::progress
  // backend slurm: the submission options of an evaluation's first submission (a continued
  // evaluation keeps the ones it was first submitted with, OUT/evals/N/slurm/options.json).
  campaigns::SlurmOptions slurm;
};

/// What a derived campaign changes in the problem's campaign.
struct CampaignEdit {
  std::vector<std::pair<std::string, double>> values;  // scenario pointer -> SI value (overrides)
  std::optional<std::int64_t> runs;                    // /sampling/runs
  std::optional<std::uint64_t> seed;                   // /sampling/seed
  std::optional<std::string> method;                   // /sampling/method
  bool drop_dispersions = false;                       // no dispersions, no correlations
  std::optional<nlohmann::json> trade;                 // replaces /trade ({"variables": [...]})
  std::optional<std::string> timeseries;               // /outputs/timeseries
  std::optional<std::vector<std::string>> signals;     // /scenario/logging/signals
  std::optional<nlohmann::json> requirements;          // /analysis/requirements
  std::vector<double> ellipse_probabilities;           // added to /analysis/ellipse_probabilities
};

/// The campaign `base` with `edit` applied: normalized, hashed, planned (campaigns::LoadedCampaign
/// as LoadCampaign makes it). Throws config::ConfigErrors when the derived plan is refused (a
/// value outside an option's range).
campaigns::LoadedCampaign DeriveCampaign(const campaigns::LoadedCampaign& base, const CampaignEdit& edit);

struct Flown {
  campaigns::CampaignTotals totals;
  reduce::ReduceResult reduced;
  double wall = 0;          // s: claim, supervise and reduce (of the whole batch: FlyCampaigns)
  double fly_wall = 0;      // s: supervise only (of the whole batch)
  int batch_size = 1;       // campaigns flown together with this one
};

/// One campaign to fly: the derived campaign, its directory, whether reduce keeps its tracks.
struct Flight {
  const campaigns::LoadedCampaign* campaign = nullptr;
  std::filesystem::path dir;
  bool keep_tracks = false;
};

/// Claims `dir` for `campaign` (continuing it when it holds the same campaign), flies its missing
/// runs through campaigns::Supervise and reduces it. Throws campaigns::StoreError (another
/// campaign in `dir`, ...) and what Reduce throws.
Flown FlyCampaign(const campaigns::LoadedCampaign& campaign, const std::filesystem::path& dir,
                  const ExecutionOptions& execution, bool keep_tracks);

/// FlyCampaign of several campaigns at once: every directory claimed, then all their runs through
/// one pool (campaigns::SuperviseBatch: a worker that finishes the last run of one campaign takes
/// a run of the next, no barrier between them), then each reduced. Slurm and MPI: one campaign
/// after another (their executors serve one campaign per submission). Returns one Flown per
/// flight, in order; when interrupted, every Flown says so (totals.interrupted) and none is
/// reduced. Throws as FlyCampaign.
std::vector<Flown> FlyCampaigns(const std::vector<Flight>& flights, const ExecutionOptions& execution);

/// The values of `metric` (summary metric or derived column) of the attempted runs of `cell`
/// (done and failed), NaN for a run without one. Throws std::invalid_argument when the runs carry
/// no such metric.
std::vector<double> MetricValues(const reduce::ReduceResult& r, const std::string& metric, int cell);

/// The sample quantile (linear interpolation) of `values` sorted ascending, P in [0, 1];
/// infinities allowed (the quantile is infinite when an interpolation end is).
double Quantile(const std::vector<double>& sorted, double P);

struct StatisticValue {
  double value = NAN;          // SI; NaN when no run has a value
  std::size_t n = 0;           // runs with a value
  std::size_t n_without_value = 0;
};

/// `s` over the attempted runs of `cell`.
StatisticValue EvaluateStatistic(const reduce::ReduceResult& r, const StatisticSpec& s, int cell);

struct ConstraintValue {
  std::string name, metric, kind;
  double level = NAN;          // the quantile level P' judged (P or 1 - P)
  double value = NAN;          // Q_P'(x) (landed: the landed fraction)
  double threshold = NAN;      // SI (landed: the probability)
  bool lower_limit = false;    // the value must be >= threshold
  double g = NAN;              // <= 0 satisfied (finite: violations without value are +1e6)
};

/// The constraint values of `requirements` (normalized requirement objects, thresholds SI) on
/// `cell`.
std::vector<ConstraintValue> EvaluateConstraints(const reduce::ReduceResult& r,
                                                 const nlohmann::json& requirements, int cell);

}  // namespace rotorsweep::optimize
