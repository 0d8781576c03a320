#pragma once
// `rotorsweep optimize` and `rotorsweep worst-case` (docs/optimize.md): NLopt's derivative-free
// algorithms over evaluations that are mini-campaigns (optimize/evaluate.h).
//
// The optimisation directory OUT/:
//   problem.json        what is solved: kind, hash (SHA-256 of the campaign hash and the section),
//                       the section; a directory that holds another problem is refused
//   journal.jsonl       one line per flown design: index (its flight number), the scaled design
//                       z, the design x (SI), the minimised value f, the constraint values g, the
//                       statistics, its batch
//   evals/NNNNNN/       flight NNNNNN: an ordinary campaign directory
//   screening/          worst-case: the parallel screening grid (one run per grid point)
//   verification/       optimize: the independent campaign at the optimum (fresh draws, more runs)
//   worst/              worst-case: the worst case flown again with every signal logged
//   result.json, report/index.html   the outcome (report.h)
//   .lock               flock'ed while a process works here
//
// Resume (run the same command again, e.g. after kill -9): NLopt's algorithms are deterministic
// (the stochastic ones seeded), so the optimiser asks for the same designs in the same order; a
// design the journal holds (its scaled design, bitwise) is answered from the journal, never flown
// again; a batch killed while flying is asked for again, the same designs under the same flight
// numbers, and continues its campaign directories (finished runs kept). So a resumed
// optimisation gives the same result as an uninterrupted one. Flight numbers continue after the
// journal's, so a journal of another build of NLopt (other designs) costs flights, never a clash.
//
// Parallelism: the N runs of an evaluation go to the supervisor's W workers (pool, Slurm, MPI);
// NLopt calls the objective one design at a time, but designs whose choice does not depend on
// the values still unknown (a DIRECT iteration, an ISRES generation, CRS2's initial population,
// BOBYQA's initial points) are found by replaying the deterministic algorithm with two probes and
// flown together through one pool (search.cc, Evaluator; docs/optimize.md "Parallelism"), with
// the same result bit for bit as one at a time. The worst-case screening grid is one campaign.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "optimize/evaluate.h"
#include "optimize/spec.h"

namespace rotorsweep::optimize {

struct Evaluation {
  int index = 0;                      // in a result: the order asked; journaled: the flight number
  std::string phase;                  // optimize | global | local | screening
  std::vector<double> z, x;           // scaled [0, 1] and SI
  double f = NAN;                     // minimised by NLopt (objective or -objective)
  double objective = NAN;             // in the user's sense; NaN when no run had a value
  std::vector<ConstraintValue> constraints;
  bool feasible = true;               // every g <= 0
  std::size_t n = 0, n_without_value = 0;
  int runs = 0, done = 0, failed = 0;
  double wall = 0, fly_wall = 0;      // s (0 when answered from the journal this session)
  bool from_journal = false;
  std::string dir;                    // relative to OUT
  int batch = 0;                      // flight number of the first evaluation flown with it
  int batch_size = 1;                 // evaluations flown together (one pool, no barrier between)
};

struct Bound {                        // a confidence interval (NaN ends: none)
  double lower = NAN, upper = NAN;
  std::string method;
};

struct Verification {
  std::string dir;
  std::int64_t runs = 0;
  std::uint64_t seed = 0;
  StatisticValue objective;
  Bound objective_bound;
  double confidence = NAN;
  std::vector<ConstraintValue> constraints;   // point estimates on the fresh sample
  nlohmann::json verdicts = nlohmann::json::array();  // reduce's requirement verdicts
  int done = 0, failed = 0;
};

struct OptimizeResult {
  std::vector<Evaluation> evaluations;
  int best = -1;                      // index into evaluations: best feasible (else least violating)
  std::string nlopt_result;           // NLopt's return code name, or the exception's
  int speculated_unused = 0;          // designs flown in a batch that the sequence did not ask for
  Verification verification;
  double wall = 0, fly_wall = 0;      // s, this session
  bool interrupted = false;
  int exit_code = 0;                  // 0, 3 (no feasible design / failed runs), 130
};

struct WorstInput {
  WorstCaseInput input;
  double value = NAN;                 // SI, at the worst case
};

struct WorstCaseResult {
  std::vector<Evaluation> evaluations;   // screening points first, then global, local
  int worst = -1;
  std::vector<WorstInput> inputs;
  double value = NAN;                 // the metric at the worst case (search)
  double replay_value = NAN;          // the metric of the replay (worst/), every signal logged
  std::string replay_dir, replay_outcome;
  reduce::Track track;                // the replay's trajectory (downsampled)
  std::string nlopt_result;
  int speculated_unused = 0;          // as OptimizeResult's
  double wall = 0, fly_wall = 0;
  bool interrupted = false;
  int exit_code = 0;
};

struct SearchOptions {
  std::filesystem::path out;
  ExecutionOptions execution;
  bool quiet = false;                 // no per-evaluation line on stdout
};

/// Runs (or resumes) the optimisation of `problem` (problem.optimize set) in options.out, then the
/// verification campaign, and writes result.json and report/index.html. Throws
/// campaigns::StoreError (bad_input: OUT holds another problem or is locked) and what the
/// evaluations throw.
OptimizeResult RunOptimize(const Problem& problem, const SearchOptions& options);

/// The worst-case search of `problem` (problem.worst_case set): screening grid, optional global
/// search, local search, replay. Throws as RunOptimize.
WorstCaseResult RunWorstCase(const Problem& problem, const SearchOptions& options);

}  // namespace rotorsweep::optimize
