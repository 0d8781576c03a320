#pragma once
// The campaign's identity (docs/campaigns.md, "What defines the runs"): one definition, linked by
// campaigns (which stamps it into campaign.json and every run file) and by reduce (which checks
// campaign.json against it before reducing).
//
// A normalized campaign has two parts:
//   run-defining  every section except those of kReductionKeys: scenario, overrides, dispersions,
//                 correlations, correlation_method, sampling, trade, execution, outputs. A change
//                 here changes what a run computes or writes: another campaign (a new --out).
//   reduction     `analysis` (what reduce computes from the runs) and `description` (the report's
//                 free-text title; no run reads it). A change here keeps every run: `run` records
//                 it in campaign.json and the journal; readers validate it before use.
//
//   hash   SHA-256 hex of RunDefiningPart(campaign).dump(): campaign.json's "hash", every run
//          file's campaign_hash. dump(): keys sorted, no whitespace, shortest round-trip doubles,
//          so it depends on meaning only.
//
// Directories made before the split carry the legacy hash, LegacyCampaignHash: the SHA-256 of the
// whole campaign, analysis and description included. They are still read, resumed and reduced —
// their run files carry that hash, which stays their identity — but a change of their analysis
// cannot be recorded (it would change the hash their run files carry): IdentifyCampaignHash.
#include <nlohmann/json.hpp>

#include <array>
#include <string>

namespace rotorsweep::campaigns {

/// The top-level sections of a campaign that do not define its runs.
inline constexpr std::array<const char*, 2> kReductionKeys = {"analysis", "description"};

/// The campaign without the kReductionKeys sections.
nlohmann::json RunDefiningPart(const nlohmann::json& normalized_campaign);

/// Only the kReductionKeys sections the campaign has.
nlohmann::json ReductionPart(const nlohmann::json& normalized_campaign);

/// SHA-256 hex of RunDefiningPart(...).dump(): the campaign hash.
std::string CampaignHash(const nlohmann::json& normalized_campaign);

/// SHA-256 hex of ReductionPart(...).dump() (named in the analysis_updated journal event).
std::string AnalysisHash(const nlohmann::json& normalized_campaign);

/// SHA-256 hex of the whole campaign's dump(): the hash of directories made before the split.
std::string LegacyCampaignHash(const nlohmann::json& normalized_campaign);

/// Which definition a stored hash is of its campaign.
enum class HashKind {
  kCurrent,   // == CampaignHash(campaign)
  kLegacy,    // == LegacyCampaignHash(campaign): made before the split
  kMismatch,  // neither: the run-defining part was edited after the campaign was frozen
};
HashKind IdentifyCampaignHash(const std::string& stored_hash, const nlohmann::json& normalized_campaign);

/// "" when `stored_hash` is a hash of `campaign` (either kind); otherwise the refusal, naming
/// `path`: "PATH: the campaign was changed after it was frozen (stored hash ..., content ...); ...".
std::string CampaignHashProblem(const std::string& stored_hash, const nlohmann::json& normalized_campaign,
                                const std::string& path);

}  // namespace rotorsweep::campaigns
