#pragma once
// Integrators of the continuous state between discrete ticks.
//
// The simulator advances the continuous state x(t) from one discrete tick to the next with the
// discrete inputs (controller commands, motor voltages, turbulence) held constant. Four methods:
//   rk4         classical fixed-step Runge–Kutta; each tick interval is cut into
//               ceil(dt_tick / max_step) equal steps, so tick times are hit exactly;
//   cvode_bdf   SUNDIALS CVODE, variable-order BDF with a dense Newton solver (stiff);
//   cvode_adams SUNDIALS CVODE, Adams–Moulton with fixed-point iteration (non-stiff);
//   arkode_erk  SUNDIALS ARKODE ERKStep, adaptive explicit Runge–Kutta (ARKODE's default
//               fourth-order embedded table).
// SUNDIALS 6 needs a SUNContext per simulation: each integrator owns one.
// Exceptions thrown by the derivative function are caught in the SUNDIALS callback, stored, and
// rethrown with their type after the solver returns (STYLE.md item 10): a sim::NumericalError
// stays one. A solver failure returns a status with the solver's message instead of throwing. The
// rk4 integrator throws sim::NumericalError when its step bound collapses (SetMaxStep with a bound
// that is not positive).
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace rotorsweep::sim {

// The right-hand side x' = f(t, x). Must not allocate; may throw.
using DerivativeFunction = std::function<void(double t, const double* x, double* xdot)>;

enum class IntegratorKind { kRk4, kCvodeBdf, kCvodeAdams, kArkodeErk };

IntegratorKind ParseIntegratorKind(const std::string& name);  // throws std::invalid_argument
const char* IntegratorName(IntegratorKind kind);

struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::kRk4;
  double max_step = 1e-3;  // s: the rk4 step bound; the adaptive methods' maximum step
  double rel_tol = 1e-5;   // adaptive methods only
  double abs_tol = 1e-7;   // adaptive methods only
  long max_steps_per_tick = 100000;  // adaptive methods: CVodeSetMaxNumSteps per advance
};

struct AdvanceResult {
  bool ok = true;
  std::string message;  // solver message when !ok
};

struct IntegratorStats {
  long steps = 0;
  long rhs_evaluations = 0;
  long failures = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Start from x0 at t0.
  virtual void Initialize(double t0, const double* x0) = 0;
  // Advance to exactly t_end; state() then holds x(t_end).
  virtual AdvanceResult AdvanceTo(double t_end) = 0;
  // Replace the state at the current time (after a discrete change such as renormalisation).
  virtual void Reset(const double* x) = 0;
  virtual const double* state() const = 0;
  virtual double time() const = 0;
  virtual IntegratorStats stats() const = 0;
  // Bound on the step from now on (rk4: the sub-step length; adaptive: the largest step).
  virtual void SetMaxStep(double max_step) = 0;
};

// Builds the integrator for n states. The derivative function is called with the integrator's own
// buffers; any post-step projection (e.g. quaternion normalisation) is the caller's, via Reset.
std::unique_ptr<Integrator> MakeIntegrator(const IntegratorOptions& options, int n,
                                           DerivativeFunction f);

}  // namespace rotorsweep::sim
