#pragma once
// The one exception type of a numerical failure inside a run (STYLE.md item 10).
//
// A component throws sim::NumericalError where its numerics fail and nothing it could do would
// make the run continue meaningfully (e.g. the rk4 step collapsing to zero or a non-finite
// length). Simulator::Run catches exactly this type and ends the run as SimOutcome::kDiverged
// with the error's component, time and message: a numerical result, recorded and never retried.
// Every other exception out of Run is a bug and reaches the caller unchanged; the campaign worker
// (campaigns/worker.cc) records it as a crash, which the supervisor retries.
//
// Two numerical failures end a run as diverged without an exception, because they are detected
// where a status is the natural answer: a non-finite state at a tick (the end check) and a
// SUNDIALS solver that gives up (Integrator::AdvanceTo returns a failed AdvanceResult). An
// exception thrown by the derivative inside a SUNDIALS callback is stored and rethrown with its
// type after the solver returns (core/sim/integrator.h), so a NumericalError stays one.
#include <stdexcept>
#include <string>
#include <utility>

namespace rotorsweep::sim {

class NumericalError : public std::runtime_error {
 public:
  // `component`: which part failed ("integrator", "inflow", ...); `time`: simulated time, s.
  NumericalError(std::string component, double time, const std::string& message)
      : std::runtime_error(message), component_(std::move(component)), time_(time) {}
  const std::string& component() const noexcept { return component_; }
  double time() const noexcept { return time_; }

 private:
  std::string component_;
  double time_ = 0;
};

}  // namespace rotorsweep::sim
