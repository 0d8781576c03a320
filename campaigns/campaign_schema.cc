// The campaign schema and loader.
#include "campaigns/campaign_schema.h"

#include <fmt/core.h>

#include <cstdint>
#include <new>

#include "campaigns/layout/analysis_schema.h"
#include "core/scenario/build.h"
#include "core/scenario/scenario_schema.h"
#include "dispersions/schema.h"

namespace rotorsweep::campaigns {
namespace {

using namespace rotorsweep::config;

// Most runs per trade cell a campaign may declare (the run table lives in memory; the same limit
// as the grid sampler and the trade product, dispersions/).
constexpr std::int64_t kMaxRuns = 100'000'000;

Schema ExecutionSchema() {
  return Object(
      "How runs are executed",
      {
          {"workers", Integer("Worker processes at once (0 = all cores)").Default(0).Min(0)},
          {"timeout", Number(kTime, "Wall-clock limit of one run; the run's process group is "
                                    "killed and the run counted as timeout").Default(600.0)
                          .Greater(0)},
          {"retries", Integer("Further attempts of a run that failed for a reason in retry_on")
                          .Default(2).Min(0)},
          {"retry_on", Array(Enum("Failure kind (physical outcomes and numerical failures are "
                                  "deterministic and never retried)",
                                  {"crash", "timeout", "infrastructure"}),
                             "Failure kinds that are retried")
                           .Default(nlohmann::json::array({"crash", "timeout", "infrastructure"}))},
      });
}

Schema OutputsSchema() {
  return Object(
      "What each run file keeps (the summary is always kept)",
      {
          {"timeseries", Enum("Time series kept: all runs, failed runs only (any outcome but "
                              "landed or final_time), none, or every k-th run id",
                              {"all", "failed", "none", "every"}).Default("all")},
          {"every", Integer("k for timeseries = every (runs with run_id % k == 0)").Default(10)
                        .Min(1)},
      });
}

Schema BuildCampaignSchema() {
  return Object(
      "A Monte Carlo or trade-study campaign",
      {
          {"description", String("What question the campaign answers").Default("")},
          {"scenario", scenario::ScenarioSchema()},
          {"overrides", Map(Json("Value, written as in a scenario file"),
                            "JSON pointer into the scenario -> value, applied before dispersions")
                            .Default(nlohmann::json::object())},
          {"dispersions", dispersions::DispersionsSchema()},
          {"correlations", dispersions::CorrelationsSchema()},
          {"correlation_method", dispersions::CorrelationMethodSchema()},
          {"sampling", dispersions::SamplingSchema()},
          {"trade", dispersions::TradeSchema()},
          {"execution", ExecutionSchema()},
          {"outputs", OutputsSchema()},
          {"analysis", AnalysisSchema()},
      });
}

std::string EscapePointerToken(const std::string& token) {
  std::string out;
  for (char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

}  // namespace

const config::Schema& CampaignSchema() {
  static const config::Schema schema = BuildCampaignSchema();
  return schema;
}

PlannedCampaign PlanCampaign(const nlohmann::json& normalized_campaign, const std::string& file,
                             const std::vector<std::int64_t>& generation_runs) {
  // Where a frozen campaign's JSON becomes fields: a document not in the form the schema
  // normalises is refused with the file's name, as a bad campaign file is.
  try {
    PlannedCampaign planned;
    planned.spec = ReadCampaignSpec(normalized_campaign);
    planned.spec.plan.sampling.generation_runs = generation_runs;
    planned.plan = dispersions::MakeRunPlan(planned.spec.plan, normalized_campaign.at("scenario"), file);
    return planned;
  } catch (const nlohmann::json::exception& e) {
    throw config::ConfigErrors({config::ConfigError{
        file, "", fmt::format("malformed campaign sections (validate the campaign with the campaign "
                              "schema first): {}", e.what())}});
  }
}

dispersions::RunPlan PlanOf(const nlohmann::json& normalized_campaign, const std::string& file,
                            const std::vector<std::int64_t>& generation_runs) {
  return PlanCampaign(normalized_campaign, file, generation_runs).plan;
}

LoadedCampaign LoadCampaign(const std::vector<std::string>& files,
                            const std::vector<std::string>& sets) {
  return LoadCampaignDocument(config::LoadFiles(files, sets),
                              files.empty() ? std::string() : files.front());
}

LoadedCampaign LoadCampaignDocument(config::Document doc, const std::string& file) {
  std::vector<config::ConfigError> errors;

  // Overrides first: each pointer must name a scenario field; then it is applied as a --set is.
  if (doc.value.contains("overrides") && doc.value["overrides"].is_object()) {
    if (!doc.value.contains("scenario")) doc.value["scenario"] = nlohmann::json::object();
    const nlohmann::json raw_scenario = doc.value["scenario"];
    for (const auto& [pointer, value] : doc.value["overrides"].items()) {
      const std::string where = "/overrides/" + EscapePointerToken(pointer);
      const std::string origin = doc.origins.Lookup(where);
      if (pointer.empty() || pointer.front() != '/') {
        errors.push_back({origin, where, "an override key must be a JSON pointer starting with '/'"});
        continue;
      }
      if (!config::Find(scenario::ScenarioSchema(), pointer, &raw_scenario)) {
        errors.push_back({origin, where,
                          fmt::format("{} names no scenario field (see `rotorsweep config explain "
                                      "--kind scenario`)", pointer)});
        continue;
      }
      try {
        config::ApplyOverride(doc, "/scenario" + pointer, value, origin);
      } catch (const config::ConfigErrors& e) {
        errors.insert(errors.end(), e.errors().begin(), e.errors().end());
      }
    }
  }
  config::ValidationResult result = config::Validate(CampaignSchema(), doc);
  errors.insert(errors.end(), result.errors.begin(), result.errors.end());
  if (!errors.empty()) throw config::ConfigErrors(std::move(errors));

  LoadedCampaign loaded;
  loaded.campaign = std::move(result.normalized);
  // Overrides as the SI values that reached the scenario, so the hash depends on meaning only.
  for (auto& [pointer, value] : loaded.campaign["overrides"].items()) {
    value = loaded.campaign["scenario"].at(nlohmann::json::json_pointer(pointer));
  }
  loaded.file = file;
  // Cross-field scenario rules (interference indices, geometry) and data files, checked once.
  try {
    (void)scenario::BuildSimulationModel(loaded.campaign.at("scenario"));
  } catch (const config::ConfigErrors& e) {
    std::vector<config::ConfigError> scoped;
    for (config::ConfigError error : e.errors()) {
      if (error.file.empty()) error.file = file;
      if (!error.pointer.empty() && error.pointer.rfind("/scenario", 0) != 0)
        error.pointer = "/scenario" + error.pointer;
      scoped.push_back(std::move(error));
    }
    throw config::ConfigErrors(std::move(scoped));
  } catch (const std::exception& e) {
    throw config::ConfigErrors({{file, "/scenario", e.what()}});
  }
  loaded.spec = ReadCampaignSpec(loaded.campaign);
  // The run table is built in memory: refuse a count that cannot be (the trade and grid limit).
  const dispersions::SamplingSpec& sampling = loaded.spec.plan.sampling;
  const bool counted = sampling.method == dispersions::SamplingMethod::kMonteCarlo ||
                       sampling.method == dispersions::SamplingMethod::kLatinHypercube ||
                       sampling.method == dispersions::SamplingMethod::kSobol;
  if (counted && sampling.runs > kMaxRuns) {
    throw config::ConfigErrors({{doc.origins.Lookup("/sampling/runs"), "/sampling/runs",
                                 fmt::format("must be <= {} (1e8 runs), got {}", kMaxRuns,
                                             sampling.runs)}});
  }
  try {
    loaded.plan = dispersions::MakeRunPlan(loaded.spec.plan, loaded.campaign.at("scenario"), file);
  } catch (const std::bad_alloc&) {
    throw config::ConfigErrors({{doc.origins.Lookup("/sampling/runs"), "/sampling/runs",
                                 fmt::format("not enough memory for the run table of {} runs",
                                             sampling.runs)}});
  }
  loaded.hash = CampaignHash(loaded.campaign);
  return loaded;
}

}  // namespace rotorsweep::campaigns
