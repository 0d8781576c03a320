// ValidateCampaignAnalysis (analysis_validation.h).
#include "cli/analysis_validation.h"

#include <optional>
#include <variant>

#include "core/config/error.h"
#include "core/scenario/build.h"
#include "core/sim/simulator.h"
#include "reduce/analysis_check.h"

namespace rotorsweep::cli {
namespace {

// The numeric summary metrics a run of `scenario` writes, with their units: a simulator is built
// (not run) and asked for its summary, so names and units come from the table the runs use. A base
// scenario that cannot be built or trimmed (its runs may still fly once dispersed) gives nullopt:
// then metric names are not checked here, and reduce checks them against the runs.
std::optional<reduce::SummaryMetricUnits> SummaryMetricUnitsOf(const nlohmann::json& scenario) {
  try {
    const sim::SimulationModel model = scenario::BuildSimulationModel(scenario);
    const sim::Simulator simulator(model);
    reduce::SummaryMetricUnits units;
    for (const output::SummaryMetric& m : simulator.Summary())
      if (!std::holds_alternative<std::string>(m.value)) units.emplace(m.name, m.unit);
    return units;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

void ValidateCampaignAnalysis(const nlohmann::json& campaign, const std::string& file,
                              const std::filesystem::path& base_dir) {
  const nlohmann::json analysis = campaign.contains("analysis") ? campaign["analysis"] : nlohmann::json();
  std::optional<reduce::SummaryMetricUnits> units;
  if (campaign.contains("scenario")) units = SummaryMetricUnitsOf(campaign["scenario"]);
  std::vector<config::ConfigError> errors =
      reduce::CheckAnalysis(analysis, units ? &*units : nullptr, base_dir, file);
  if (!errors.empty()) throw config::ConfigErrors(std::move(errors));
}

}  // namespace rotorsweep::cli
