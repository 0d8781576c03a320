#pragma once
// The campaign's settings, typed: read once from the campaign as CampaignSchema normalised it
// (campaign_schema.h), so every default and every rule the schema declares lives in the schema
// only (`rotorsweep config explain --kind campaign` lists them) and everything downstream —
// supervisor, worker, executors, plan, command line — reads fields, never JSON keys.
//
//   description                 CampaignSpec::description
//   dispersions, correlations,  CampaignSpec::plan (dispersions::PlanSpec, read by
//   correlation_method,         dispersions::ReadPlanSpec next to the schema fragments that
//   sampling, trade             declare them)
//   execution                   CampaignSpec::execution (ExecutionOptions)
//   outputs                     CampaignSpec::outputs (OutputOptions)
//   analysis                    read by reduce (reduce/analysis.h)
#include <nlohmann/json.hpp>

#include <cstdint>
#include <set>
#include <string>

#include "dispersions/plan.h"

namespace rotorsweep::campaigns {

/// /execution: how runs are executed.
struct ExecutionOptions {
  int workers = 0;                   // worker processes at once; 0 = every core
  double timeout = 0;                // s, wall-clock limit of one attempt
  int retries = 0;                   // further attempts of a run that failed for a retry_on reason
  std::set<std::string> retry_on;    // failure kinds retried (FailureName: crash, timeout, ...)
};

/// /outputs: what each run file keeps (the summary is always kept).
struct OutputOptions {
  enum class TimeSeries { kAll, kFailed, kNone, kEvery };
  TimeSeries timeseries = TimeSeries::kAll;
  std::int64_t every = 0;  // kEvery: runs with run_id % every == 0

  /// Whether the file of run `run_id` that ended with `status` keeps its time series ("failed":
  /// any outcome but landed or final_time).
  bool KeepsTimeSeries(std::int64_t run_id, const std::string& status) const;
};

struct CampaignSpec {
  std::string description;
  dispersions::PlanSpec plan;  // what the run plan is made of (dispersions::MakeRunPlan)
  ExecutionOptions execution;
  OutputOptions outputs;
};

/// The typed settings of a normalized campaign (LoadCampaign's, or a frozen campaign.json's).
/// Throws nlohmann::json::exception when it is not in the normalized form (PlanCampaign,
/// campaign_schema.h, turns that into a refusal naming the file).
CampaignSpec ReadCampaignSpec(const nlohmann::json& normalized_campaign);

}  // namespace rotorsweep::campaigns
