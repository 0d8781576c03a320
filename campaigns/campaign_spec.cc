// The campaign's typed settings, read from the normalized campaign.
#include "campaigns/campaign_spec.h"

#include <algorithm>

#include "dispersions/schema.h"

namespace rotorsweep::campaigns {
namespace {

using nlohmann::json;

ExecutionOptions ReadExecution(const json& e) {
  ExecutionOptions o;
  o.workers = e.at("workers").get<int>();
  o.timeout = e.at("timeout").get<double>();
  o.retries = e.at("retries").get<int>();
  for (const json& kind : e.at("retry_on")) o.retry_on.insert(kind.get<std::string>());
  return o;
}

OutputOptions ReadOutputs(const json& j) {
  OutputOptions o;
  const std::string mode = j.at("timeseries").get<std::string>();
  o.timeseries = mode == "failed" ? OutputOptions::TimeSeries::kFailed
                 : mode == "none" ? OutputOptions::TimeSeries::kNone
                 : mode == "every" ? OutputOptions::TimeSeries::kEvery
                                   : OutputOptions::TimeSeries::kAll;
  o.every = j.at("every").get<std::int64_t>();
  return o;
}

}  // namespace

bool OutputOptions::KeepsTimeSeries(std::int64_t run_id, const std::string& status) const {
  switch (timeseries) {
    case TimeSeries::kNone: return false;
    case TimeSeries::kFailed: return status != "landed" && status != "final_time";
    // every >= 1 by the schema; an integer beyond 2^63 - 1 reads negative: then every run.
    case TimeSeries::kEvery: return run_id % std::max<std::int64_t>(1, every) == 0;
    case TimeSeries::kAll: return true;
  }
  return true;
}

CampaignSpec ReadCampaignSpec(const json& campaign) {
  CampaignSpec spec;
  spec.description = campaign.at("description").get<std::string>();
  spec.plan = dispersions::ReadPlanSpec(campaign);
  spec.execution = ReadExecution(campaign.at("execution"));
  spec.outputs = ReadOutputs(campaign.at("outputs"));
  return spec;
}

}  // namespace rotorsweep::campaigns
