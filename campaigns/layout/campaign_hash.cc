// The campaign hash: what defines the runs, what only reduces them (campaign_hash.h).
#include "campaigns/layout/campaign_hash.h"

#include <fmt/core.h>

#include "campaigns/layout/sha256.h"

namespace rotorsweep::campaigns {

nlohmann::json RunDefiningPart(const nlohmann::json& campaign) {
  nlohmann::json part = campaign;
  if (part.is_object())
    for (const char* key : kReductionKeys) part.erase(key);
  return part;
}

nlohmann::json ReductionPart(const nlohmann::json& campaign) {
  nlohmann::json part = nlohmann::json::object();
  if (campaign.is_object())
    for (const char* key : kReductionKeys)
      if (const auto it = campaign.find(key); it != campaign.end()) part[key] = *it;
  return part;
}

std::string CampaignHash(const nlohmann::json& campaign) {
  return Sha256Hex(RunDefiningPart(campaign).dump());
}

std::string AnalysisHash(const nlohmann::json& campaign) {
  return Sha256Hex(ReductionPart(campaign).dump());
}

std::string LegacyCampaignHash(const nlohmann::json& campaign) { return Sha256Hex(campaign.dump()); }

HashKind IdentifyCampaignHash(const std::string& stored, const nlohmann::json& campaign) {
  if (stored == CampaignHash(campaign)) return HashKind::kCurrent;
  if (stored == LegacyCampaignHash(campaign)) return HashKind::kLegacy;
  return HashKind::kMismatch;
}

std::string CampaignHashProblem(const std::string& stored, const nlohmann::json& campaign,
                                const std::string& path) {
  if (IdentifyCampaignHash(stored, campaign) != HashKind::kMismatch) return {};
  return fmt::format("{}: the campaign was changed after it was frozen (stored hash {}, content {}); "
                     "only analysis and description may change in a campaign directory; a campaign "
                     "whose runs change needs a new output directory: `rotorsweep run CAMPAIGN --out NEW`",
                     path, stored.substr(0, 12), CampaignHash(campaign).substr(0, 12));
}

}  // namespace rotorsweep::campaigns
