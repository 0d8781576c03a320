#include "core/sim/integrator.h"

#include "core/sim/numerical_error.h"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

namespace rotorsweep::sim {

IntegratorKind ParseIntegratorKind(const std::string& name) {
  if (name == "rk4") return IntegratorKind::kRk4;
  if (name == "cvode_bdf") return IntegratorKind::kCvodeBdf;
  if (name == "cvode_adams") return IntegratorKind::kCvodeAdams;
  if (name == "arkode_erk") return IntegratorKind::kArkodeErk;
  throw std::invalid_argument("unknown integrator \"" + name +
                              "\": expected rk4, cvode_bdf, cvode_adams or arkode_erk");
}

const char* IntegratorName(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kRk4: return "rk4";
    case IntegratorKind::kCvodeBdf: return "cvode_bdf";
    case IntegratorKind::kCvodeAdams: return "cvode_adams";
    case IntegratorKind::kArkodeErk: return "arkode_erk";
  }
  return "unknown";
}

namespace {

// Classical RK4 with equal sub-steps per advance.
class Rk4Integrator final : public Integrator {
 public:
  Rk4Integrator(const IntegratorOptions& options, int n, DerivativeFunction f)
      : max_step_(options.max_step), n_(n), f_(std::move(f)),
        x_(n), k1_(n), k2_(n), k3_(n), k4_(n), tmp_(n) {}

  void Initialize(double t0, const double* x0) override {
    t_ = t0;
    std::copy(x0, x0 + n_, x_.begin());
  }

  AdvanceResult AdvanceTo(double t_end) override {
    const double span = t_end - t_;
    if (span <= 0) return {};
    const long steps = std::max(1L, static_cast<long>(std::ceil(span / max_step_ - 1e-9)));
    const double h = span / static_cast<double>(steps);
    const double t_start = t_;
    for (long s = 0; s < steps; ++s) {
      const double t = t_start + h * static_cast<double>(s);
      Step(t, h);
    }
    t_ = t_end;
    return {};
  }

  void Reset(const double* x) override { std::copy(x, x + n_, x_.begin()); }
  const double* state() const override { return x_.data(); }
  double time() const override { return t_; }
  IntegratorStats stats() const override { return stats_; }
  // A bound that is not positive (a NaN, or a contact bound driven to zero by an infinite foot
  // load) would leave no step to take: the step size has collapsed.
  void SetMaxStep(double max_step) override {
    if (!(max_step > 0)) {
      throw NumericalError("integrator", t_,
                           "rk4 step bound collapsed to " + std::to_string(max_step) + " s at t = " +
                               std::to_string(t_) + " s");
    }
    max_step_ = max_step;
  }

 private:
  void Step(double t, double h) {
    double* x = x_.data();
    f_(t, x, k1_.data());
    for (int i = 0; i < n_; ++i) tmp_[i] = x[i] + 0.5 * h * k1_[i];
    f_(t + 0.5 * h, tmp_.data(), k2_.data());
    for (int i = 0; i < n_; ++i) tmp_[i] = x[i] + 0.5 * h * k2_[i];
    f_(t + 0.5 * h, tmp_.data(), k3_.data());
    for (int i = 0; i < n_; ++i) tmp_[i] = x[i] + h * k3_[i];
    f_(t + h, tmp_.data(), k4_.data());
    for (int i = 0; i < n_; ++i) x[i] += h / 6.0 * (k1_[i] + 2.0 * (k2_[i] + k3_[i]) + k4_[i]);
    stats_.steps += 1;
    stats_.rhs_evaluations += 4;
  }

  double max_step_;
  int n_;
  DerivativeFunction f_;
  std::vector<double> x_, k1_, k2_, k3_, k4_, tmp_;
  double t_ = 0;
  IntegratorStats stats_;
};

// State shared by the SUNDIALS callbacks: the derivative and the first exception it threw.
struct Callback {
  DerivativeFunction f;
  std::exception_ptr error;
  long evaluations = 0;
  void* mem = nullptr;  // the CVODE memory (for the error weights of the Jacobian increments)
};

int SundialsRhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* cb = static_cast<Callback*>(user);
  try {
    cb->f(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    ++cb->evaluations;
    const double* d = N_VGetArrayPointer(ydot);
    const sunindextype n = N_VGetLength(ydot);
    for (sunindextype i = 0; i < n; ++i) {
      if (!std::isfinite(d[i])) return 1;  // recoverable: the solver retries with a smaller step
    }
    return 0;
  } catch (...) {
    if (!cb->error) cb->error = std::current_exception();
    return -1;  // unrecoverable
  }
}

// Dense difference-quotient Jacobian for CVODE's Newton iteration, column by column with the
// increments of SUNDIALS' own cvLsDenseDQJac (sigma_j = max(sqrt(uround) |y_j|, min_inc / w_j),
// min_inc from the norm of f), evaluated in CVODE's work vectors: nothing allocated.
int DenseDifferenceJacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user,
                            N_Vector tmp1, N_Vector tmp2, N_Vector /*tmp3*/) {
  auto* cb = static_cast<Callback*>(user);
  const sunindextype n = N_VGetLength(y);
  double* yd = N_VGetArrayPointer(y);
  const double* f0 = N_VGetArrayPointer(fy);
  double* f1 = N_VGetArrayPointer(tmp1);
  if (CVodeGetErrWeights(cb->mem, tmp2) != CV_SUCCESS) return -1;
  const double* w = N_VGetArrayPointer(tmp2);
  double h = 0;
  CVodeGetCurrentStep(cb->mem, &h);
  const double uround = std::numeric_limits<double>::epsilon();
  const double srur = std::sqrt(uround);
  double fnorm = 0;
  for (sunindextype i = 0; i < n; ++i) fnorm += (f0[i] * w[i]) * (f0[i] * w[i]);
  fnorm = std::sqrt(fnorm / static_cast<double>(n));
  const double min_inc = fnorm != 0.0 ? 1000.0 * std::abs(h) * uround * static_cast<double>(n) * fnorm : 1.0;
  for (sunindextype j = 0; j < n; ++j) {
    const double save = yd[j];
    const double inc = std::max(srur * std::abs(save), min_inc / w[j]);
    yd[j] = save + inc;
    const int r = SundialsRhs(t, y, tmp1, user);
    yd[j] = save;
    if (r != 0) return r;
    double* col = SUNDenseMatrix_Column(J, j);
    const double inv = 1.0 / inc;
    for (sunindextype i = 0; i < n; ++i) col[i] = (f1[i] - f0[i]) * inv;
  }
  return 0;
}

// RAII owner of a SUNContext (SUNDIALS 6: one per simulation).
class Context {
 public:
  Context() {
    if (SUNContext_Create(nullptr, &ctx_) != 0) throw std::runtime_error("SUNContext_Create failed");
  }
  ~Context() { SUNContext_Free(&ctx_); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  SUNContext get() const { return ctx_; }

 private:
  SUNContext ctx_ = nullptr;
};

void Check(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string(call) + " failed with flag " + std::to_string(flag));
}

// One SUNDIALS advance to exactly t_end: set the stop time, evolve, rethrow an exception the
// derivative threw inside the callback, and turn a negative flag into a failed result naming it.
template <class SetStop, class Evolve, class FlagName>
AdvanceResult AdvanceSundials(const char* solver, Callback& cb, double& t, double t_end,
                              SetStop set_stop, Evolve evolve, FlagName flag_name) {
  if (t_end <= t) return {};
  set_stop(t_end);
  double t_reached = t;
  const int flag = evolve(t_end, &t_reached);
  if (cb.error) {
    auto e = cb.error;
    cb.error = nullptr;
    std::rethrow_exception(e);
  }
  if (flag < 0) {
    char* name = flag_name(flag);
    AdvanceResult r{false, std::string(solver) + " failed at t = " + std::to_string(t_reached) +
                               " s: " + (name ? name : "unknown")};
    free(name);
    t = t_reached;
    return r;
  }
  t = t_end;
  return {};
}

class CvodeIntegrator final : public Integrator {
 public:
  // Weighted size of the derivative jump at a tick, times the last step, beyond which the
  // multistep history is discarded (AdvanceTo). 100: only jumps the error control cannot absorb
  // (1 and 10 reset on ordinary ticks too and cost 35-85 % more evaluations on a hop).
  static constexpr double kJumpReset = 100;
  CvodeIntegrator(const IntegratorOptions& options, int n, DerivativeFunction f)
      : options_(options), n_(n) {
    cb_.f = std::move(f);
    y_ = N_VNew_Serial(n, ctx_.get());
    f_new_ = N_VNew_Serial(n, ctx_.get());
    dky_ = N_VNew_Serial(n, ctx_.get());
    ewt_ = N_VNew_Serial(n, ctx_.get());
    const bool bdf = options.kind == IntegratorKind::kCvodeBdf;
    mem_ = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx_.get());
    if (!mem_ || !y_) throw std::runtime_error("CVodeCreate failed");
    cb_.mem = mem_;
    N_VConst(0.0, y_);
    Check(CVodeInit(mem_, SundialsRhs, 0.0, y_), "CVodeInit");
    Check(CVodeSetUserData(mem_, &cb_), "CVodeSetUserData");
    Check(CVodeSStolerances(mem_, options.rel_tol, options.abs_tol), "CVodeSStolerances");
    Check(CVodeSetMaxStep(mem_, options.max_step), "CVodeSetMaxStep");
    Check(CVodeSetMaxNumSteps(mem_, options.max_steps_per_tick), "CVodeSetMaxNumSteps");
    if (bdf) {
      A_ = SUNDenseMatrix(n, n, ctx_.get());
      ls_ = SUNLinSol_Dense(y_, A_, ctx_.get());
      Check(CVodeSetLinearSolver(mem_, ls_, A_), "CVodeSetLinearSolver");
      // Our own difference-quotient Jacobian: SUNDIALS' cvLsDenseDQJac clones an N_Vector (two
      // mallocs) at every Jacobian update (every ~20 steps and after convergence failures, so
      // throughout the run). Same increments, nothing allocated.
      Check(CVodeSetJacFn(mem_, DenseDifferenceJacobian), "CVodeSetJacFn");
    } else {
      nls_ = SUNNonlinSol_FixedPoint(y_, 0, ctx_.get());
      Check(CVodeSetNonlinearSolver(mem_, nls_), "CVodeSetNonlinearSolver");
    }
  }
  ~CvodeIntegrator() override {
    CVodeFree(&mem_);
    if (ls_) SUNLinSolFree(ls_);
    if (nls_) SUNNonlinSolFree(nls_);
    if (A_) SUNMatDestroy(A_);
    N_VDestroy(ewt_);
    N_VDestroy(dky_);
    N_VDestroy(f_new_);
    N_VDestroy(y_);
  }

  void Initialize(double t0, const double* x0) override {
    std::copy(x0, x0 + n_, N_VGetArrayPointer(y_));
    t_ = t0;
    Check(CVodeReInit(mem_, t0, y_), "CVodeReInit");
    steps_before_ = failures_before_ = 0;
  }

  AdvanceResult AdvanceTo(double t_end) override {
    // The held inputs change at the ticks. Where they make f jump by far more than the history
    // can absorb (a step of the last size would carry kJumpReset times the tolerance: the
    // take-off command reaching the servos, 1550 rad/s^2 of servo acceleration), the multistep
    // history is discarded and CVODE restarts at order 1, instead of driving its step to hmin
    // (CV_ERR_FAILURE at t = 3.004 s with cvode_bdf, blades resolved, turbulence on). Costs one
    // derivative evaluation per tick.
    long steps = 0;
    CVodeGetNumSteps(mem_, &steps);
    double h_last = 0;
    // (A derivative that fails here fails CVODE's own first evaluation too: left to it.)
    if (t_end > t_ && steps > 0 && CVodeGetLastStep(mem_, &h_last) == CV_SUCCESS &&
        CVodeGetDky(mem_, t_, 1, dky_) == CV_SUCCESS &&
        CVodeGetErrWeights(mem_, ewt_) == CV_SUCCESS && SundialsRhs(t_, y_, f_new_, &cb_) == 0) {
      const double* fn = N_VGetArrayPointer(f_new_);
      const double* fh = N_VGetArrayPointer(dky_);
      const double* w = N_VGetArrayPointer(ewt_);
      double sum = 0;
      for (int i = 0; i < n_; ++i) {
        const double e = (fn[i] - fh[i]) * w[i] * h_last;
        sum += e * e;
      }
      if (!(std::sqrt(sum / n_) <= kJumpReset)) ReInitKeepingCounts();
    }
    return AdvanceSundials(
        "CVODE", cb_, t_, t_end, [this](double stop) { CVodeSetStopTime(mem_, stop); },
        [this](double tout, double* reached) { return CVode(mem_, tout, y_, reached, CV_NORMAL); },
        CVodeGetReturnFlagName);
  }

  void Reset(const double* x) override {
    std::copy(x, x + n_, N_VGetArrayPointer(y_));
    ReInitKeepingCounts();
  }
  const double* state() const override { return N_VGetArrayPointer(y_); }
  double time() const override { return t_; }
  void SetMaxStep(double max_step) override { Check(CVodeSetMaxStep(mem_, max_step), "CVodeSetMaxStep"); }
  IntegratorStats stats() const override {
    IntegratorStats s;
    long v = 0;
    CVodeGetNumSteps(mem_, &v);
    s.steps = steps_before_ + v;
    CVodeGetNumErrTestFails(mem_, &v);
    s.failures = failures_before_ + v;
    s.rhs_evaluations = cb_.evaluations;
    return s;
  }

 private:
  IntegratorOptions options_;
  int n_;
  Context ctx_;
  Callback cb_;
  N_Vector y_ = nullptr;
  void* mem_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;
  // Re-initialise at (t_, y_). CVodeReInit zeroes CVODE's counters: keep what they counted.
  void ReInitKeepingCounts() {
    long v = 0;
    CVodeGetNumSteps(mem_, &v);
    steps_before_ += v;
    CVodeGetNumErrTestFails(mem_, &v);
    failures_before_ += v;
    Check(CVodeReInit(mem_, t_, y_), "CVodeReInit");
  }

  N_Vector f_new_ = nullptr, dky_ = nullptr, ewt_ = nullptr;  // the jump test's work vectors
  double t_ = 0;
  long steps_before_ = 0, failures_before_ = 0;  // counted before the last CVodeReInit
};

class ArkodeErkIntegrator final : public Integrator {
 public:
  ArkodeErkIntegrator(const IntegratorOptions& options, int n, DerivativeFunction f) : n_(n) {
    cb_.f = std::move(f);
    y_ = N_VNew_Serial(n, ctx_.get());
    N_VConst(0.0, y_);
    mem_ = ERKStepCreate(SundialsRhs, 0.0, y_, ctx_.get());
    if (!mem_) throw std::runtime_error("ERKStepCreate failed");
    Check(ERKStepSetUserData(mem_, &cb_), "ERKStepSetUserData");
    Check(ERKStepSStolerances(mem_, options.rel_tol, options.abs_tol), "ERKStepSStolerances");
    Check(ERKStepSetMaxStep(mem_, options.max_step), "ERKStepSetMaxStep");
    Check(ERKStepSetMaxNumSteps(mem_, options.max_steps_per_tick), "ERKStepSetMaxNumSteps");
  }
  ~ArkodeErkIntegrator() override {
    ERKStepFree(&mem_);
    N_VDestroy(y_);
  }

  void Initialize(double t0, const double* x0) override {
    std::copy(x0, x0 + n_, N_VGetArrayPointer(y_));
    t_ = t0;
    Check(ERKStepReInit(mem_, SundialsRhs, t0, y_), "ERKStepReInit");
  }

  AdvanceResult AdvanceTo(double t_end) override {
    // The held inputs change at every tick, so f(t, y) at the start differs from the value ERKStep
    // evaluated at the end of its last step (kept for interpolation and reused as the first
    // stage). Reusing it makes the embedded error estimate inconsistent: it stays ~ h * jump, and
    // the step is driven to hmin (ARK_ERR_FAILURE at the take-off command). Reset each advance.
    if (t_end > t_) Check(ERKStepReset(mem_, t_, y_), "ERKStepReset");
    return AdvanceSundials(
        "ARKODE", cb_, t_, t_end, [this](double stop) { ERKStepSetStopTime(mem_, stop); },
        [this](double tout, double* reached) {
          return ERKStepEvolve(mem_, tout, y_, reached, ARK_NORMAL);
        },
        ERKStepGetReturnFlagName);
  }

  void Reset(const double* x) override {
    std::copy(x, x + n_, N_VGetArrayPointer(y_));
    Check(ERKStepReset(mem_, t_, y_), "ERKStepReset");
  }
  const double* state() const override { return N_VGetArrayPointer(y_); }
  double time() const override { return t_; }
  void SetMaxStep(double max_step) override { Check(ERKStepSetMaxStep(mem_, max_step), "ERKStepSetMaxStep"); }
  IntegratorStats stats() const override {
    IntegratorStats s;
    long v = 0;
    ERKStepGetNumSteps(mem_, &v);
    s.steps = v;
    ERKStepGetNumErrTestFails(mem_, &v);
    s.failures = v;
    s.rhs_evaluations = cb_.evaluations;
    return s;
  }

 private:
  int n_;
  Context ctx_;
  Callback cb_;
  N_Vector y_ = nullptr;
  void* mem_ = nullptr;
  double t_ = 0;
};

}  // namespace

std::unique_ptr<Integrator> MakeIntegrator(const IntegratorOptions& options, int n,
                                           DerivativeFunction f) {
  if (n <= 0) throw std::invalid_argument("MakeIntegrator: state size must be > 0");
  if (!(options.max_step > 0)) throw std::invalid_argument("integrator max_step must be > 0");
  switch (options.kind) {
    case IntegratorKind::kRk4: return std::make_unique<Rk4Integrator>(options, n, std::move(f));
    case IntegratorKind::kCvodeBdf:
    case IntegratorKind::kCvodeAdams:
      return std::make_unique<CvodeIntegrator>(options, n, std::move(f));
    case IntegratorKind::kArkodeErk:
      return std::make_unique<ArkodeErkIntegrator>(options, n, std::move(f));
  }
  throw std::invalid_argument("MakeIntegrator: unknown kind");
}

}  // namespace rotorsweep::sim
