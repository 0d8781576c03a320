// Evaluations as mini-campaigns (evaluate.h).
#include "optimize/evaluate.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "campaigns/layout/campaign_hash.h"
#include "campaigns/store.h"
#include "dispersions/plan.h"

namespace rotorsweep::optimize {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kViolation = 1e6;  // g of a constraint no run can satisfy (NLopt needs finite g)

}  // namespace

campaigns::LoadedCampaign DeriveCampaign(const campaigns::LoadedCampaign& base, const CampaignEdit& edit) {
  campaigns::LoadedCampaign d;
  d.file = base.file;
  d.campaign = base.campaign;
  json& c = d.campaign;
  for (const auto& [pointer, value] : edit.values) {
    c["scenario"][json::json_pointer(pointer)] = value;
    c["overrides"][pointer] = value;
  }
  if (edit.runs) c["sampling"]["runs"] = *edit.runs;
  if (edit.seed) c["sampling"]["seed"] = *edit.seed;
  if (edit.method) c["sampling"]["method"] = *edit.method;
  if (edit.drop_dispersions) {
    c["dispersions"] = json::array();
    c["correlations"] = json::array();
  }
  if (edit.trade) c["trade"] = *edit.trade;
  if (edit.timeseries) c["outputs"]["timeseries"] = *edit.timeseries;
  if (edit.signals) c["scenario"]["logging"]["signals"] = *edit.signals;
  if (edit.requirements) c["analysis"]["requirements"] = *edit.requirements;
  for (double p : edit.ellipse_probabilities) {
    json& list = c["analysis"]["ellipse_probabilities"];
    bool present = false;
    for (const json& q : list) present = present || q.get<double>() == p;
    if (!present) list.push_back(p);
  }
  d.spec = campaigns::ReadCampaignSpec(c);
  d.plan = dispersions::MakeRunPlan(d.spec.plan, c.at("scenario"), d.file);
  d.hash = campaigns::CampaignHash(c);
  return d;
}

Flown FlyCampaign(const campaigns::LoadedCampaign& campaign, const std::filesystem::path& dir,
                  const ExecutionOptions& execution, bool keep_tracks) {
  return FlyCampaigns({Flight{&campaign, dir, keep_tracks}}, execution).front();
}

std::vector<Flown> FlyCampaigns(const std::vector<Flight>& flights, const ExecutionOptions& execution) {
  std::vector<Flown> flown(flights.size());
  const double t0 = campaigns::MonotonicSeconds();
  bool interrupted = false;
  double fly_wall = 0;
  {
    std::vector<campaigns::ClaimedCampaign> claimed;
    for (const Flight& f : flights) {
      std::error_code ec;
      std::filesystem::create_directories(f.dir.parent_path(), ec);  // OUT/evals/
      claimed.push_back(campaigns::ClaimCampaignDirectory(f.dir, *f.campaign));
    }
    campaigns::SuperviseOptions so;
    so.workers = execution.workers;
    so.backend = execution.backend;
    so.make_executor = execution.make_executor;
    so.launch = execution.launch;
    so.progress = execution.progress;
    so.plain_interval = 30;
    const double t1 = campaigns::MonotonicSeconds();
    if (execution.backend == "slurm") {
      // The Slurm executor is made per campaign: it keys the queue check and its jobs on the hash.
      for (std::size_t i = 0; i < flights.size() && !interrupted; ++i) {
        const campaigns::FrozenCampaign& frozen = claimed[i].frozen;
        const campaigns::SlurmOptions slurm =
            campaigns::StoredSlurmOptions(frozen.dir).value_or(execution.slurm);
        campaigns::CheckSlurmQueueIdle(frozen.dir, frozen.hash);
        campaigns::SuperviseOptions one = so;
        one.lock = claimed[i].lock.get();
        one.resumed = claimed[i].continued;
        if (claimed[i].analysis_updated) one.events_before_start.push_back(*claimed[i].analysis_updated);
        one.make_executor = [slurm, hash = frozen.hash](const campaigns::LocalExecutorOptions& local) {
          campaigns::SlurmExecutorOptions s;
          s.command = local.command;
          s.slurm = slurm;
          s.timeout = local.timeout;
          s.campaign_hash = hash;
          return campaigns::MakeSlurmExecutor(s);
        };
        flown[i].totals = campaigns::Supervise(frozen, flights[i].campaign->spec, flights[i].campaign->plan, one);
        interrupted = flown[i].totals.interrupted;
      }
    } else {
      std::vector<campaigns::SuperviseJob> jobs;
      for (std::size_t i = 0; i < flights.size(); ++i) {
        campaigns::SuperviseJob job;
        job.frozen = &claimed[i].frozen;
        job.spec = &flights[i].campaign->spec;
        job.plan = &flights[i].campaign->plan;
        job.lock = claimed[i].lock.get();
        job.resumed = claimed[i].continued;
        if (claimed[i].analysis_updated) job.events_before_start.push_back(*claimed[i].analysis_updated);
        jobs.push_back(std::move(job));
      }
      const std::vector<campaigns::CampaignTotals> totals = campaigns::SuperviseBatch(jobs, so);
      for (std::size_t i = 0; i < totals.size(); ++i) {
        flown[i].totals = totals[i];
        interrupted = interrupted || totals[i].interrupted;
      }
      interrupted = interrupted || totals.size() < flights.size();
    }
    fly_wall = campaigns::MonotonicSeconds() - t1;
  }
  for (Flown& f : flown) {
    f.fly_wall = fly_wall;
    f.batch_size = static_cast<int>(flights.size());
    f.totals.interrupted = f.totals.interrupted || interrupted;
  }
  if (!interrupted) {
    for (std::size_t i = 0; i < flights.size(); ++i) {
      reduce::ReduceOptions ro;
      ro.keep_tracks = flights[i].keep_tracks;
      ro.processes = 1;  // a mini-campaign is small: threads, no reader processes
      flown[i].reduced = reduce::Reduce(flights[i].dir, ro);
    }
  }
  const double wall = campaigns::MonotonicSeconds() - t0;
  for (Flown& f : flown) f.wall = wall;
  return flown;
}

std::vector<double> MetricValues(const reduce::ReduceResult& r, const std::string& metric, int cell) {
  const int m = r.table.MetricIndex(metric);
  const int d = m < 0 ? r.table.DerivedIndex(metric) : -1;
  if (m < 0 && d < 0) {
    throw std::invalid_argument(fmt::format("the runs of {} carry no metric {}", r.info.dir.string(), metric));
  }
  std::vector<double> values;
  for (const reduce::RunRow& row : r.table.rows) {
    if (row.cell != cell) continue;
    if (row.state != reduce::RunState::kDone && row.state != reduce::RunState::kFailed) continue;
    double v = NAN;
    if (row.state == reduce::RunState::kDone) {
      const std::vector<double>& source = m >= 0 ? row.metrics : row.derived;
      const std::size_t k = static_cast<std::size_t>(m >= 0 ? m : d);
      if (k < source.size()) v = source[k];
    }
    values.push_back(v);
  }
  return values;
}

double Quantile(const std::vector<double>& sorted, double P) {
  if (sorted.empty()) return NAN;
  const double h = (static_cast<double>(sorted.size()) - 1) * std::clamp(P, 0.0, 1.0);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const double frac = h - static_cast<double>(lo);
  if (frac == 0 || lo + 1 >= sorted.size()) return sorted[lo];
  const double a = sorted[lo], b = sorted[lo + 1];
  if (std::isinf(a) || std::isinf(b)) return std::isinf(a) && a < 0 ? a : (std::isinf(b) && b > 0 ? b : a);
  return a + frac * (b - a);
}

StatisticValue EvaluateStatistic(const reduce::ReduceResult& r, const StatisticSpec& s, int cell) {
  StatisticValue out;
  if (s.statistic == Statistic::kEllipseSemiMajor) {
    for (const reduce::CellResult& c : r.stats.cells) {
      if (c.cell != cell) continue;
      out.n = static_cast<std::size_t>(c.landing.n_landed);
      out.n_without_value = static_cast<std::size_t>(c.landing.n_attempted - c.landing.n_landed);
      for (const reduce::EllipseSet& e : c.landing.ellipses)
        if (std::abs(e.p - s.probability) < 1e-12) out.value = e.chi2.semi_major;
    }
    return out;
  }
  std::vector<double> v;
  for (double x : MetricValues(r, s.metric, cell)) {
    if (std::isfinite(x)) v.push_back(x);
    else ++out.n_without_value;
  }
  out.n = v.size();
  if (v.empty()) return out;
  std::sort(v.begin(), v.end());
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  switch (s.statistic) {
    case Statistic::kMean: out.value = mean; break;
    case Statistic::kStd: {
      if (v.size() < 2) break;
      double ss = 0;
      for (double x : v) ss += (x - mean) * (x - mean);
      out.value = std::sqrt(ss / static_cast<double>(v.size() - 1));
      break;
    }
    case Statistic::kMin: out.value = v.front(); break;
    case Statistic::kMax: out.value = v.back(); break;
    case Statistic::kPercentile: out.value = Quantile(v, s.probability); break;
    case Statistic::kEllipseSemiMajor: break;
  }
  return out;
}

std::vector<ConstraintValue> EvaluateConstraints(const reduce::ReduceResult& r,
                                                 const json& requirements, int cell) {
  std::vector<ConstraintValue> out;
  for (const json& q : requirements) {
    ConstraintValue c;
    c.name = q.value("name", "");
    c.metric = q.at("metric").get<std::string>();
    c.kind = q.at("kind").get<std::string>();
    const double P = q.contains("probability") && q["probability"].is_number()
                         ? q["probability"].get<double>() : 1.0;
    if (c.metric == "landed") {
      // The landed fraction of the attempted runs against the probability.
      int landed = 0, attempted = 0;
      for (const reduce::RunRow& row : r.table.rows) {
        if (row.cell != cell) continue;
        if (row.state != reduce::RunState::kDone && row.state != reduce::RunState::kFailed) continue;
        ++attempted;
        landed += row.landed ? 1 : 0;
      }
      c.level = P;
      c.threshold = P;
      c.lower_limit = true;
      c.value = attempted > 0 ? static_cast<double>(landed) / attempted : NAN;
      c.g = std::isfinite(c.value) ? P - c.value : kViolation;
      out.push_back(c);
      continue;
    }
    std::string column = c.metric;
    double threshold = q.contains("threshold") && q["threshold"].is_number() ? q["threshold"].get<double>() : 0.0;
    c.lower_limit = c.kind == "percentile_min" || c.kind == "min" || c.metric == "min_clearance";
    if (c.metric == "landed_inside_airfield") {
      column = reduce::kDerivedMargin;  // inside <=> margin >= 0
      threshold = 0;
      c.lower_limit = true;
    }
    c.threshold = threshold;
    c.level = c.lower_limit ? 1 - P : P;
    std::vector<double> v = MetricValues(r, column, cell);
    for (double& x : v) {
      if (std::isnan(x)) x = c.lower_limit ? -kInf : kInf;  // a run without a value violates
    }
    std::sort(v.begin(), v.end());
    c.value = Quantile(v, c.level);
    const double g = c.lower_limit ? threshold - c.value : c.value - threshold;
    c.g = std::isfinite(g) ? std::clamp(g, -kViolation, kViolation) : kViolation;
    out.push_back(c);
  }
  return out;
}

}  // namespace rotorsweep::optimize
