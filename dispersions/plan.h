#pragma once
// The run plan: from the typed sections of a normalized campaign (PlanSpec: dispersions,
// correlations, correlation_method, sampling, trade; docs/dispersions.md; read once by ReadPlanSpec,
// dispersions/schema.h) and the normalized base scenario to one row of SI input values per run,
// and from a row to the run's scenario.
//
// Randomness (ARCHITECTURE.md §5): uniform dimension d of a dispersion on pointer p is draw index
// d of RandomStream(campaign seed, run index within the trade cell, "dispersion:" + p) (wind: the
// speed and the direction each on their own pointer's stream). So a run's inputs do not depend on
// the number of workers, on other dispersions (added, removed, reordered) or on N (runs 0..N-1 of
// an N-run campaign are those of a 2N-run one) for monte_carlo, sobol (index-based; see
// samplers.h for the Sobol' dimension caveat) and the Gaussian copula. latin_hypercube and
// iman_conover need the whole sample: a plain hypercube of 2N runs is another design than one of
// N. A latin_hypercube grown by `rotorsweep extend` (SamplingSpec::generation_runs, each count an
// integer multiple of the one before) keeps its first runs: ExtendedLatinHypercubeSample
// (samplers.h) fills the empty fine strata, and iman_conover is then applied to each generation's
// new rows on their own (Sallaberry, Helton & Hora 2008), never to the runs before them. Trade cell k, run j uses the
// draws of cell 0, run j (common random numbers); global run id = k * runs_per_cell + j.
//
// Input names: the pointer without its leading "/" and with "/" replaced by "."
// ("environment.wind.speed"); a cone or rotation dispersion on p gives three inputs p/0, p/1, p/2
// named "<name>.x", ".y", ".z". Values are SI, units are SI symbols ("" when dimensionless).
//
// The schema fragments (dispersions/schema.h) check every rule that needs no scenario: types,
// enums, required fields, |ρ| < 1, σ_log > 0, runs >= 1, ... MakeRunPlan checks what only the
// scenario or the whole plan can tell, and throws config::ConfigErrors naming campaign_file_name
// and the campaign pointer of every bad input at once: a pointer that names no scenario option
// (with a did-you-mean hint), an option that cannot be dispersed (not a number / the wrong vector),
// a parameter of the wrong dimension, a broken parameter rule (σ > 0, min < max, non-empty
// truncation, weights summing to 1, positive definite correlations, low < high), a draw outside
// the target field's bounds (name the first run: truncate the distribution), or a pointer
// dispersed twice.
// ApplyRun throws std::invalid_argument when the row does not belong to the plan.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rotorsweep::dispersions {

// --- the campaign sections the plan is made from, typed (ReadPlanSpec fills them) ---

enum class SamplingMethod { kMonteCarlo, kLatinHypercube, kSobol, kGrid, kOneAtATime };
enum class CorrelationMethod { kGaussianCopula, kImanConover };

/// /sampling (fields, defaults and rules: SamplingSchema).
struct SamplingSpec {
  SamplingMethod method{};
  std::string method_name;  // as in the campaign ("grid"), for messages
  std::int64_t runs = 0;    // runs per trade cell (monte_carlo, latin_hypercube, sobol)
  std::uint64_t seed = 0;   // campaign seed of every random stream
  bool scramble = false;    // sobol: scrambled points
  std::int64_t levels = 0;  // grid: quantile levels per continuous input
  double low = 0, high = 0; // one_at_a_time: low and high quantiles
  // latin_hypercube grown by `rotorsweep extend`: the runs per cell of each generation, first the
  // frozen /sampling/runs, last == runs, each an integer multiple of the one before. Not a field
  // of the campaign file: set from campaign.json's "generations" (campaigns/store.h). Empty: one
  // generation of `runs`.
  std::vector<std::int64_t> generation_runs;
};

/// One /correlations item (CorrelationsSchema).
struct CorrelationSpec {
  std::string between[2];  // the two dispersion pointers
  double rank = 0;         // Spearman rank correlation, |rank| < 1
};

/// One /trade/variables item (TradeSchema).
struct TradeVariableSpec {
  std::string pointer;
  std::vector<nlohmann::json> values;  // SI numbers or quantity strings of the option's unit
};

struct PlanSpec {
  // The normalized /dispersions items as they are: their parameters are quantities in the unit of
  // the target option, known only once MakeRunPlan resolves each pointer in the scenario.
  nlohmann::json dispersions = nlohmann::json::array();
  std::vector<CorrelationSpec> correlations;
  CorrelationMethod correlation_method{};
  SamplingSpec sampling;
  std::vector<TradeVariableSpec> trade;
};

struct PlanInput {
  std::string name;     // "environment.wind.speed"
  std::string pointer;  // scenario JSON pointer the value is written to
  std::string unit;     // SI symbol of the value ("m/s"; "" dimensionless)
  std::string kind;     // "dispersion" | "trade"
  // How people read it (plan.csv, `rotorsweep sample`): the unit the campaign wrote for this input,
  // else degrees for an angle, else `unit` (config::ChooseDisplayUnit); shown = SI / shown_scale.
  std::string shown_unit;
  double shown_scale = 1.0;
};

struct PlanRow {
  std::int64_t run_id = 0;    // global: cell * runs_per_cell + run index within the cell
  int cell = 0;               // trade cell (0 without trade)
  std::uint64_t seed = 0;     // the campaign seed
  std::vector<double> values; // SI, one per input, in the order of RunPlan::inputs
};

struct RunPlan {
  std::vector<PlanInput> inputs;   // dispersion inputs first, then trade variables
  std::vector<PlanRow> rows;       // cells * runs_per_cell rows, ordered by run_id
  int cells = 1;
  std::int64_t runs_per_cell = 0;
  std::vector<std::vector<double>> cell_values;  // per cell, the trade variables' SI values
};

/// The input name of a pointer: "/environment/wind/speed" -> "environment.wind.speed".
std::string InputName(std::string_view pointer);

/// Builds the plan (see above) of `spec` (ReadPlanSpec of the normalized campaign) on
/// `base_scenario`, the normalized scenario after the campaign's overrides.
RunPlan MakeRunPlan(const PlanSpec& spec, const nlohmann::json& base_scenario,
                    const std::string& campaign_file_name);

/// The scenario of one run: base with each input written at its pointer as an SI number (an
/// integer for integer options), "/seed" = the campaign seed and "/run_id" = the run index within
/// the trade cell, so the scenario's own streams (turbulence, navigation) are common across cells.
nlohmann::json ApplyRun(const nlohmann::json& base_scenario, const RunPlan& plan,
                        const PlanRow& row);

/// plan.csv: header "run_id,cell,seed,<input name> [<shown unit>]..." (no brackets for a number),
/// one row per run, each value in the input's shown unit (PlanInput::shown_unit: the campaign's,
/// "2400" rpm) as the shortest decimal that reads back to the SI value bit for bit when multiplied
/// by the unit's SI value (config::FormatExactInUnit; ReadPlanCsvHeader undoes the header). Throws
/// std::runtime_error naming the path when it cannot be written.
void WritePlanCsv(const std::string& path, const RunPlan& plan);

/// plan.json: {"runs", "runs_per_cell", "cells", "seed", "inputs": [{name, pointer, unit, kind}],
/// "cell_values"}. Throws std::runtime_error naming the path when it cannot be written.
void WritePlanJson(const std::string& path, const RunPlan& plan);

/// The plan.json document written by WritePlanJson.
nlohmann::json PlanToJson(const RunPlan& plan);

}  // namespace rotorsweep::dispersions
