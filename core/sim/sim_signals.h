#pragma once
// The simulator's signal table: every signal it can log, declared once with name, unit, frame,
// size and description (STYLE.md item 12), each pointing at the RunData field the stages and the
// tick refresh. `rotorsweep sim --list-signals`, the HDF5 writer and the scenario's log selection
// all read this table. Also the names of the logger's event and warning kinds.
//
// A new signal: a field in RunData (core/sim/run_data.h), its line here, and the stage or tick
// step that refreshes it (docs/dev/simulator.md).
#include <string>
#include <vector>

#include "core/output/signals.h"
#include "core/sim/run_data.h"
#include "core/sim/simulation_model.h"

namespace rotorsweep::sim {

// Adds every signal of `model` to `table`, pointing into `d` (which must outlive the table's use).
void DeclareSignals(const SimulationModel& model, RunData& d, output::SignalTable& table);

// Event kinds, in logger order: "mode:<flight mode>" for every mode, takeoff, touchdown, landed,
// fault, end, then vrs_enter:<rotor> and vrs_exit:<rotor> per rotor.
std::vector<std::string> EventKinds(const SimulationModel& model);

// Warning kinds, in logger order (counted with first and last time in the run file).
std::vector<std::string> WarningKinds();

}  // namespace rotorsweep::sim
