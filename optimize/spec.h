#pragma once
// The /optimize and /worst_case sections of a campaign file (docs/optimize.md), read once into
// typed specs, and the campaign they sit in (everything else of the file: a normal campaign).
//
//   /optimize    design variables (scenario JSON pointers with bounds and a start, quantities in
//                any unit of the pointed option's dimension), an objective (a statistic of a run
//                metric over the campaign's N dispersed runs), constraints (requirements, as
//                /analysis/requirements), the NLopt algorithm and its stopping rules, and the
//                verification campaign (fresh seed, more runs) flown at the optimum.
//   /worst_case  the margin metric to minimise (or maximise) over the dispersed inputs of one
//                trade cell, the probability region of unbounded distributions, the screening
//                grid and the NLopt algorithms of the search.
//
// Units: every value in the specs is SI; DesignVariable::unit/unit_si keep the unit the user
// wrote the bounds in, for reports ("2700 rpm").
//
// Errors: LoadProblem throws config::ConfigErrors naming the campaign file, the JSON pointer and
// the rule broken (cli turns them into exit 2, nothing written): a design pointer that names no
// scenario option or no number, bounds of the wrong dimension ("1 kg" on a rotor speed), bounds
// outside the option's own range, lower >= upper, an unknown algorithm, a constrained problem
// given to an algorithm that takes no constraints, an unknown metric, a worst-case input that is
// not dispersed.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "campaigns/campaign_schema.h"
#include "core/config/units.h"
#include "reduce/display.h"

namespace rotorsweep::optimize {

/// One design variable: a scenario option the optimiser sets.
struct DesignVariable {
  std::string pointer;          // scenario JSON pointer ("/vehicle/rotors/0/speed")
  std::vector<std::string> also;  // further pointers set to the same value (a coaxial pair's rotor)
  std::string name;             // dispersions::InputName(pointer)
  config::Dimension dim;        // of the option
  std::string unit;             // the unit the user wrote the bounds in ("rpm"; SI symbol if bare)
  double unit_si = 1;           // SI value of one `unit`
  double lower = 0, upper = 0;  // SI bounds, lower < upper
  double start = 0;             // SI start, within the bounds
};

enum class Statistic { kMean, kStd, kMin, kMax, kPercentile, kEllipseSemiMajor };
const char* ToString(Statistic s);

/// A statistic of one metric over the done runs of an evaluation.
struct StatisticSpec {
  std::string metric;           // summary metric or derived column ("energy", "airfield_margin")
  Statistic statistic = Statistic::kMean;
  double probability = 0;       // kPercentile: the quantile; kEllipseSemiMajor: the ellipse's
  bool maximize = false;        // objective sense
  std::string unit;             // SI symbol of the metric ("J")
};

/// The NLopt algorithm and its stopping rules (the design is scaled to [0, 1] per variable).
struct AlgorithmSpec {
  std::string name;             // cobyla, bobyqa, neldermead, sbplx, direct, direct_l, isres, crs2
  int max_evaluations = 0;      // budget (NLopt maxeval)
  double xtol_rel = 0;          // relative tolerance on the scaled design
  double ftol_rel = 0, ftol_abs = 0;
  double initial_step = 0;      // fraction of each variable's range (local algorithms)
  std::uint64_t seed = 0;       // of the stochastic ones (isres, crs2): nlopt_srand
};

/// True for the algorithms that accept inequality constraints (cobyla, isres).
bool TakesConstraints(const std::string& algorithm);
/// True for the global algorithms (direct, direct_l, isres, crs2).
bool IsGlobal(const std::string& algorithm);

struct OptimizeSpec {
  std::vector<DesignVariable> design;
  StatisticSpec objective;
  nlohmann::json constraints = nlohmann::json::array();  // requirement objects, thresholds SI
  AlgorithmSpec algorithm;
  std::int64_t verification_runs = 0;
  std::uint64_t verification_seed = 0;
  int batch = 0;                // designs flown at once at most (1: one at a time)
  nlohmann::json section;       // the normalized /optimize (part of the problem's identity)
};

/// One dispersed input searched by the worst case, with its search interval.
struct WorstCaseInput {
  std::string pointer, name, unit;  // unit: SI symbol
  double lower = 0, upper = 0;      // SI search interval
  double nominal = 0;               // the distribution's median
  bool bounded = false;             // the distribution's support (else the probability region)
  // How people read it: the unit the campaign wrote for this input's dispersion ("deg", "km/h"),
  // else degrees for an angle, else SI (reduce::ChooseDisplayUnit, as reduce's report and
  // summary.csv show inputs).
  reduce::DisplayUnit shown;
};

struct WorstCaseSpec {
  std::string metric;               // the margin ("min_clearance")
  std::string unit;
  bool maximize = false;            // true: find the largest value (e.g. a touchdown speed)
  double probability_region = 0;    // central probability of each unbounded input's interval
  int cell = 0;                     // the trade cell whose design is held
  int screening_levels = 0;         // grid levels per input of the parallel screening campaign
  std::string global_algorithm;     // "" or direct, direct_l, isres, crs2 (after the screening)
  int global_evaluations = 0;
  AlgorithmSpec local;              // polish from the best point found
  int batch = 0;                    // designs flown at once at most (1: one at a time)
  std::vector<WorstCaseInput> inputs;
  std::vector<std::pair<std::string, double>> held;  // dispersed inputs held at their median
                                                     // (discrete, vector, not listed): pointer, SI
  std::vector<reduce::DisplayUnit> held_shown;       // how people read each held value
  reduce::DisplayUnit shown;                         // how people read the metric (rad -> deg)
  nlohmann::json section;
};

/// A campaign file with its /optimize and /worst_case sections.
struct Problem {
  campaigns::LoadedCampaign campaign;   // the file without the two sections
  std::string file;                     // the campaign file as given
  std::filesystem::path base_dir;       // its folder (relative meshes of /analysis)
  std::optional<OptimizeSpec> optimize;
  std::optional<WorstCaseSpec> worst_case;
};

enum class Section { kOptimize, kWorstCase };

/// Loads `files` with `sets`, removes /optimize and /worst_case, loads the rest as a campaign
/// (campaigns::LoadCampaignDocument: every campaign rule applies, analysis included), then reads
/// and checks the section `wanted` (required) against that campaign. Throws config::ConfigErrors.
Problem LoadProblem(const std::vector<std::string>& files, const std::vector<std::string>& sets,
                    Section wanted);

/// The schema of /optimize and of /worst_case (defaults and rules; docs/optimize.md).
const config::Schema& OptimizeSchema();
const config::Schema& WorstCaseSchema();

}  // namespace rotorsweep::optimize
