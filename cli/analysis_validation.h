#pragma once
// The campaign's /analysis section checked before anything runs (`run`, `resume`, `config check`
// of a campaign): reduce::CheckAnalysis with the summary metrics of the campaign's own scenario.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace rotorsweep::cli {

/// Checks /analysis of the normalized campaign `campaign` against the summary metrics its runs
/// will write: those of sim::Simulator::Summary() for the campaign's base scenario (rotor names
/// included), the one table of them. Throws config::ConfigErrors (naming `file`, the pointer under
/// /analysis and the rule) for every problem; nothing is written. `base_dir` resolves relative
/// mesh files.
void ValidateCampaignAnalysis(const nlohmann::json& campaign, const std::string& file,
                              const std::filesystem::path& base_dir);

}  // namespace rotorsweep::cli
