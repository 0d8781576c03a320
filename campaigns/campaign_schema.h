#pragma once
// The campaign file (docs/campaigns.md; the contract in docs/dev/campaign-contract.md): its schema
// and its loading into a normalized, hashed campaign.
//
//   description, scenario (the scenario schema as a subtree, so errors point into /scenario/...),
//   overrides (JSON pointer into the scenario -> value, applied to the scenario before it is
//   validated), dispersions / correlations / correlation_method / sampling / trade (schema
//   fragments of dispersions/), execution, outputs, analysis (read by reduce).
//
// The campaign hash is the SHA-256 of the canonical dump of the normalized campaign's run-defining
// part (everything but analysis and description; campaigns/layout/campaign_hash.h), so it is the
// same for every file layout that means the same runs and changes with any value that reaches them.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "campaigns/campaign_spec.h"
#include "campaigns/layout/campaign_hash.h"
#include "core/config/schema.h"
#include "dispersions/plan.h"

namespace rotorsweep::campaigns {

/// The whole campaign file.
const config::Schema& CampaignSchema();

struct LoadedCampaign {
  nlohmann::json campaign;   // normalized; /scenario is the resolved scenario, overrides applied
  std::string hash;          // CampaignHash(campaign): the run-defining part
  CampaignSpec spec;         // ReadCampaignSpec(campaign)
  dispersions::RunPlan plan; // the run table (MakeRunPlan): validates every dispersion
  std::string file;          // the campaign file's name as given (first of `files`)
};

/// A normalized campaign's typed settings and the run plan made from them.
struct PlannedCampaign {
  CampaignSpec spec;
  dispersions::RunPlan plan;
};

/// Loads `files` (merged in order, includes resolved) with `sets` ("/pointer=value" on the
/// campaign document), applies /overrides to /scenario, validates against CampaignSchema, builds
/// the simulation model once (cross-field scenario rules) and the run plan. Throws
/// config::ConfigErrors naming file, JSON pointer and rule for every problem found: an override
/// pointer naming no scenario field is reported at /overrides/<escaped pointer>.
LoadedCampaign LoadCampaign(const std::vector<std::string>& files,
                            const std::vector<std::string>& sets = {});

/// LoadCampaign of a document already loaded (config::LoadFiles: includes resolved, --set applied,
/// origins recorded), named `file` in errors: for commands that read sections of their own from
/// the campaign file (optimize/, which removes /optimize and /worst_case first). Throws as
/// LoadCampaign.
LoadedCampaign LoadCampaignDocument(config::Document doc, const std::string& file);

/// The settings and plan of an already normalized campaign (a frozen campaign.json, named `file`
/// in errors). Throws config::ConfigErrors as MakeRunPlan does, and naming `file` when the
/// campaign is not in the normalized form (a campaign.json edited with its hash recomputed).
/// `generation_runs`: the run count of each generation of a campaign grown by `rotorsweep extend`
/// (dispersions::SamplingSpec::generation_runs; a latin_hypercube's plan depends on them), empty
/// for one generation; a frozen campaign directory's plan is made by PlanCampaign(FrozenCampaign)
/// (campaigns/store.h), which passes them.
PlannedCampaign PlanCampaign(const nlohmann::json& normalized_campaign, const std::string& file,
                             const std::vector<std::int64_t>& generation_runs = {});

/// PlanCampaign(...).plan.
dispersions::RunPlan PlanOf(const nlohmann::json& normalized_campaign, const std::string& file,
                            const std::vector<std::int64_t>& generation_runs = {});

}  // namespace rotorsweep::campaigns
