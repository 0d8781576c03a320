#pragma once
// The schema of a campaign's /analysis section (docs/campaigns.md, docs/reduce.md): the one
// declaration of its fields, ranges and defaults. The campaign schema (campaigns/campaign_schema.h)
// embeds it, so a frozen campaign.json carries every default; reduce reads the defaults of fields a
// hand-made analysis object leaves out from here (config::Find(AnalysisSchema(), "/confidence")).
#include <nlohmann/json.hpp>

#include <string_view>

#include "core/config/schema.h"

namespace rotorsweep::campaigns {

/// /analysis: target, ellipse_probabilities, confidence, airfield, requirements, clearance.
const config::Schema& AnalysisSchema();

/// The default AnalysisSchema() declares for the field at `pointer` inside /analysis
/// ("/confidence", "/clearance/threshold"; a Number's in SI). Throws std::logic_error when the
/// pointer names no field with a default.
const nlohmann::json& AnalysisDefault(std::string_view pointer);

}  // namespace rotorsweep::campaigns
