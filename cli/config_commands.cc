// `rotorsweep config check | dump | explain`.
#include <fmt/core.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "campaigns/campaign_schema.h"
#include "campaigns/print_stderr.h"
#include "cli/analysis_validation.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "core/config/loader.h"
#include "core/config/schema.h"
#include "core/scenario/build.h"
#include "core/scenario/scenario_schema.h"

namespace rotorsweep::cli {
namespace {

// A campaign is recognised by its top-level keys; everything else is a scenario.
bool LooksLikeCampaign(const nlohmann::json& doc) {
  return doc.is_object() && (doc.contains("scenario") || doc.contains("sampling") ||
                             doc.contains("dispersions"));
}

// The schema for `kind`.
const config::Schema* SchemaFor(ConfigKind kind) {
  if (kind == ConfigKind::kCampaign) return &campaigns::CampaignSchema();
  return &scenario::ScenarioSchema();
}

void PrintErrors(const config::ConfigErrors& e) {
  for (const auto& error : e.errors()) campaigns::PrintStderr("{}\n", error.ToString());
  campaigns::PrintStderr("{} error{}\n", e.errors().size(), e.errors().size() == 1 ? "" : "s");
}

// Loads and validates; on failure prints every error and returns false.
bool LoadAndValidate(const ConfigOptions& options, nlohmann::json& normalized) {
  try {
    const config::Document doc = config::LoadFiles(options.files, options.sets);
    ConfigKind kind = options.kind;
    if (kind == ConfigKind::kAuto)
      kind = LooksLikeCampaign(doc.value) ? ConfigKind::kCampaign : ConfigKind::kScenario;
    if (kind == ConfigKind::kCampaign) {
      // Overrides applied to the scenario, dispersions resolved: the same checks as `run`.
      const campaigns::LoadedCampaign loaded = campaigns::LoadCampaign(options.files, options.sets);
      ValidateCampaignAnalysis(loaded.campaign, loaded.file, std::filesystem::absolute(loaded.file).parent_path());
      normalized = loaded.campaign;
      return true;
    }
    normalized = config::ValidateOrThrow(*SchemaFor(kind), doc);
    return true;
  } catch (const config::ConfigErrors& e) {
    PrintErrors(e);
    return false;
  }
}

}  // namespace

int ConfigCheck(const ConfigOptions& options) {
  nlohmann::json normalized;
  if (!LoadAndValidate(options, normalized)) return kExitBadInput;
  // A scenario is also built, as `sim` and `run` build it: the cross-field rules (rotor names,
  // interference pairs, the final time the log can hold) and the data files (airfoil, blade,
  // terrain and atmosphere tables) are checked too, not only the schema.
  const bool campaign = options.kind == ConfigKind::kCampaign ||
                        (options.kind == ConfigKind::kAuto && LooksLikeCampaign(normalized));
  if (!campaign) {
    try {
      (void)scenario::LoadScenario(options.files, options.sets);
    } catch (const config::ConfigErrors& e) {
      PrintErrors(e);
      return kExitBadInput;
    } catch (const std::runtime_error& e) {
      campaigns::PrintStderr("{}\n1 error\n", e.what());
      return kExitBadInput;
    }
  }
  std::string names;
  for (const auto& f : options.files) names += (names.empty() ? "" : ", ") + f;
  fmt::print("{}: ok\n", names);
  return kExitOk;
}

int ConfigDump(const ConfigOptions& options) {
  nlohmann::json normalized;
  if (!LoadAndValidate(options, normalized)) return kExitBadInput;
  const std::string text = normalized.dump(2) + "\n";
  if (options.out.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return kExitOk;
  }
  std::ofstream out(options.out, std::ios::binary | std::ios::trunc);
  if (!(out << text)) {
    campaigns::PrintStderr("rotorsweep config dump: cannot write {}\n", options.out);
    return kExitBadInput;
  }
  return kExitOk;
}

int ConfigExplain(const ConfigOptions& options) {
  const config::Schema* schema = SchemaFor(
      options.kind == ConfigKind::kAuto ? ConfigKind::kScenario : options.kind);
  if (!schema) return kExitBadInput;
  std::string text;
  try {
    text = options.markdown ? config::ToMarkdown(*schema, "Scenario options")
                            : config::Explain(*schema, options.pointer);
  } catch (const std::invalid_argument& e) {  // names the pointer, with a did-you-mean hint
    campaigns::PrintStderr("rotorsweep config explain: {}\n", e.what());
    return kExitBadInput;
  }
  std::fwrite(text.data(), 1, text.size(), stdout);
  return kExitOk;
}

}  // namespace rotorsweep::cli
