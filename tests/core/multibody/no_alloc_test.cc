// Guards the per-step contract of dynamics.h: no heap allocation in kinematics, forward and inverse
// dynamics, mass matrix, q̇ and the energy/momentum helpers. Every heap allocation of this test
// executable is counted (tests/support/allocation_counter.h).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "tests/core/multibody/test_support.h"
#include "tests/support/allocation_counter.h"

using namespace rotorsweep::multibody;

TEST_CASE("Per-step multibody functions allocate nothing", "[multibody]") {
  const MultibodyModel model(test::RotorcraftTree(true));
  MultibodyData data(model);
  Eigen::VectorXd q = model.NeutralQ(), v = Eigen::VectorXd::Constant(model.nv(), 0.3);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv()), vd(model.nv()), qd(model.nq()), C(model.nv());
  Eigen::VectorXd x(model.nq() + model.nv());  // a simulator-like state vector: segments must not copy
  x << q, v;
  Eigen::MatrixXd M(model.nv(), model.nv());
  const Eigen::Vector3d g(0, 0, 3.71);
  const rotorsweep::test::AllocationScope allocations;
  CalcKinematics(model, x.head(model.nq()), x.tail(model.nv()), data);
  ClearExternalForces(data);
  AddForceAtPoint_W(data, 3, g, g, data.F_ext_B);
  AddForceAtBodyPoint(data, 1, g, g, data.F_ext_B);
  AddMoment_W(data, 0, g, data.F_ext_B);
  CalcForwardDynamicsAfterKinematics(model, x.head(model.nq()), x.tail(model.nv()), tau, data.F_ext_B, g, data, vd);
  CalcForwardDynamics(model, q, v, tau, data.F_ext_B, g, data, vd);
  CalcQDot(model, q, v, qd);
  NormalizeQ(model, q);
  CalcMassMatrix(model, q, data, M);
  CalcBiasForces(model, q, v, data.F_ext_B, g, data, C);
  CalcInverseDynamics(model, q, v, vd, data.F_ext_B, g, data, tau);
  CalcSpringDamperForces(model, q, v, C);
  double sink = CalcKineticEnergy(model, data) + CalcPotentialEnergy(model, data, g) + CalcSpringEnergy(model, q);
  sink += CalcMomentum_W(model, data).norm() + CalcCenterOfMass_W(model, data).norm();
  sink += CalcCenterOfMassVelocity_W(model, data).norm() + CalcPointVelocity_W(model, data, 2, g).norm();
  const long n = allocations.Count();
  REQUIRE(std::isfinite(sink));
  REQUIRE(n == 0);
  // The counter works: a vector growth is seen.
  const rotorsweep::test::AllocationScope growth;
  std::vector<double> grow(100, 1.0);
  REQUIRE(growth.Count() >= 1);
}
