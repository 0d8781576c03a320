#pragma once
// From configuration to models: loads scenario files through the configuration system, validates
// them against the scenario schema and builds every component's Model once.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/sim/simulation_model.h"

namespace rotorsweep::scenario {

struct LoadedScenario {
  nlohmann::json resolved;       // normalized: defaults filled in, SI values, absolute paths
  sim::SimulationModel model;
};

// Loads files (merged in order) with --set overrides, validates and builds. Throws
// config::ConfigErrors (file, JSON pointer, rule) for any invalid input, and std::runtime_error
// naming the file and line for a bad data file (airfoil table, blade geometry, terrain grid).
LoadedScenario LoadScenario(const std::vector<std::string>& files,
                            const std::vector<std::string>& sets = {});

// Builds the models from an already normalized scenario (e.g. the scenario frozen in a campaign).
// Throws config::ConfigErrors for cross-field rules (interference indices, geometry).
sim::SimulationModel BuildSimulationModel(const nlohmann::json& resolved);

// The terrain of an already normalized /environment/terrain block (what BuildSimulationModel
// builds; reduce draws it under the landings). Throws config::ConfigErrors for a DEM that GDAL
// cannot open (pointer /environment/terrain/file) and std::runtime_error for a bad grid file.
environment::TerrainModel BuildTerrain(const nlohmann::json& terrain);

}  // namespace rotorsweep::scenario
