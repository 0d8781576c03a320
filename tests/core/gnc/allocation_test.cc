// The per-tick GNC functions allocate nothing (STYLE.md, Model/Data): every heap allocation of this
// test executable is counted (tests/support/allocation_counter.h) while the tick functions run.
#include <cstdint>

#include <catch2/catch.hpp>

#include "core/gnc/mixer.h"
#include "tests/core/gnc/test_support.h"
#include "tests/support/allocation_counter.h"

namespace rotorsweep::gnc {
namespace {

TEST_CASE("gnc: StepNavError, SampleNavNoise, CalcEstimatedState, StepFlightPlan, CalcControl and CalcMix "
          "allocate nothing per tick",
          "[gnc][allocation]") {
  FlightPlanModel plan;
  Segment s;
  s.type = SegmentType::kTakeoff;
  s.height_agl = 5.0;
  Segment g;
  g.type = SegmentType::kGoto;
  g.north = 5.0;
  g.height_agl = 5.0;
  g.ground_speed = 2.0;
  Segment l;
  l.type = SegmentType::kLand;
  plan.segments = {s, g, l};
  plan.max_height_agl = 3.0;  // exercise the fault path too
  const ControllerModel ctrl_model = BuildControllerModel(ControllerOptions{});
  NavErrorModel nav_model;
  nav_model.position_random_walk = 0.01;
  nav_model.altimeter_noise = 0.01;
  MixerOptions mo;
  mo.B = Eigen::MatrixXd::Identity(4, 6);
  mo.B(0, 4) = 0.5;
  mo.B(3, 5) = 0.5;
  mo.c0 = Eigen::VectorXd::Zero(6);
  mo.c_min = Eigen::VectorXd::Constant(6, -1.0);
  mo.c_max = Eigen::VectorXd::Constant(6, 1.0);
  const MixerModel mixer = BuildMixerModel(mo);

  test::TestNormalSource normal(5);
  NavErrorData nav;
  ResetNavError(nav_model, nav);
  ControllerData ctrl;
  ResetController(ctrl_model, ctrl);
  MixerData mix = MakeMixerData(mixer);
  FlightPlanData fp;
  TruthState truth;
  EstimatedState est;
  SampleNavNoise(nav_model, nav, normal);
  CalcEstimatedState(nav_model, nav, truth, &est);
  ResetFlightPlan(plan, fp, est);

  int saturated_calls = 0;
  const rotorsweep::test::AllocationScope allocations;
  for (std::int64_t k = 0; k < 20000; ++k) {
    const double dt = 0.002;
    // A crude kinematic truth that climbs: enough to pass through every mode.
    truth.height_agl = std::min(6.0, 0.001 * static_cast<double>(k));
    truth.p_WB_W.z() = -truth.height_agl;
    StepNavError(nav_model, nav, dt, truth.v_WB_W.head<2>(), normal);
    SampleNavNoise(nav_model, nav, normal);
    CalcEstimatedState(nav_model, nav, truth, &est);
    const Reference& ref = StepFlightPlan(plan, fp, k, dt, est);
    const Eigen::Vector4d& u = CalcControl(ctrl_model, ctrl, est, ref, dt);
    CalcMix(mixer, mix, u - ctrl_model.u_trim);
    MarkAllocationSaturation(ctrl_model, ctrl, mix.u_achieved);
    // The priority stages of a saturated allocation (mixer.h) allocate nothing either.
    CalcMix(mixer, mix, Eigen::Vector4d(5.0, 0.5 + 1e-4 * static_cast<double>(k % 7), -2.0, 3.0));
    saturated_calls += mix.saturated ? 1 : 0;
  }
  const long n = allocations.Count();
  CHECK(n == 0);
  CHECK(saturated_calls == 20000);
  CHECK(fp.num_faults == 1);  // the loop really went through the fault path
}

}  // namespace
}  // namespace rotorsweep::gnc
