// Analytic check cases: gyroscopic precession, Euler's torque-free equations (intermediate-axis
// instability), compound pendulum period, damped spring joint frequency.
// References: Goldstein, Poole & Safko, Classical Mechanics, 3rd ed. (2002), §5.6 (Euler's equations,
// stability of rotation about principal axes) and §5.7 (fast top: precession rate Ω_p = M/(I_s ω_s));
// Meriam & Kraige, Engineering Mechanics: Dynamics (compound pendulum, damped oscillator).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "core/math/constants.h"
#include "tests/core/multibody/test_support.h"

using namespace rotorsweep::multibody;
using rotorsweep::math::Vector6d;
namespace rm = rotorsweep::math;

namespace {

BodySpec Body(const std::string& name, int parent, JointType j, double m, const Eigen::Vector3d& I_diag) {
  BodySpec b;
  b.name = name;
  b.parent = parent;
  b.joint = j;
  b.mass = m;
  b.I_Bcm_B = I_diag.asDiagonal();
  return b;
}

// Times at which x(t) crosses zero upwards, by linear interpolation.
struct Crossings {
  std::vector<double> t;
  double prev_t = 0.0, prev_x = 0.0;
  bool first = true;
  void Add(double time, double x) {
    if (!first && prev_x < 0.0 && x >= 0.0) t.push_back(prev_t + (time - prev_t) * (-prev_x) / (x - prev_x));
    prev_t = time;
    prev_x = x;
    first = false;
  }
  double MeanPeriod() const { return (t.back() - t.front()) / static_cast<double>(t.size() - 1); }
};

}  // namespace

TEST_CASE("Spinning rotor on a free fuselage precesses at M/(I_spin w_spin) about the right axis (Goldstein 5.7)",
          "[multibody]") {
  std::vector<BodySpec> b;
  b.push_back(Body("fuselage", -1, JointType::kFree, 1.0, {0.05, 0.05, 0.03}));
  b.push_back(Body("hub", 0, JointType::kRevolute, 0.1, {0.005, 0.005, 0.01}));
  b[1].axis_J = Eigen::Vector3d::UnitZ();
  const MultibodyModel model(b);
  test::Rk4 rk(model);
  const Eigen::Vector3d M_W(0.02, 0.0, 0.0);  // constant world moment about +x_W (N m)
  rk.forces = [&](const Eigen::VectorXd& q, const Eigen::VectorXd&, test::Rk4& self) {
    self.F[0].head<3>() = rm::RotationFromQuat(q.segment<4>(3)).transpose() * M_W;
  };
  const double w_spin = 200.0, I_spin = 0.01;
  Eigen::VectorXd q = model.NeutralQ(), v = Eigen::VectorXd::Zero(model.nv());
  v[model.v_start(1)] = w_spin;
  const double Omega_expected = M_W.norm() / (I_spin * w_spin);  // 0.01 rad/s

  // Least-squares slope of the precession angle of the spin axis about y_W.
  const double h = 2e-4, T = 3.0;
  double St = 0, Sa = 0, Stt = 0, Sta = 0, Sw = 0;
  int N = 0;
  for (int step = 1; step * h <= T + 1e-12; ++step) {
    rk.Step(q, v, h);
    const Eigen::Matrix3d R = rm::RotationFromQuat(q.segment<4>(3));
    const Eigen::Vector3d axis_W = R.col(2);
    const double ang = std::atan2(axis_W.x(), axis_W.z());
    const double t = step * h;
    St += t; Sa += ang; Stt += t * t; Sta += t * ang; ++N;
    Sw += (R * v.head<3>()).y();
  }
  const double Omega = (N * Sta - St * Sa) / (N * Stt - St * St);
  const double mean_wy = Sw / N;
  std::printf("gyroscopic precession: measured %.6f rad/s (mean w_y %.6f), expected M/(I w) = %.6f rad/s\n", Omega,
              mean_wy, Omega_expected);
  // Direction: a moment about +x_W tips the +z spin axis towards +x_W, i.e. precession about +y_W.
  REQUIRE(Omega > 0.0);
  REQUIRE(Omega == Approx(Omega_expected).epsilon(0.01));
  REQUIRE(mean_wy == Approx(Omega_expected).epsilon(0.02));
  // Reversing the spin reverses the precession.
  Eigen::VectorXd q2 = model.NeutralQ(), v2 = Eigen::VectorXd::Zero(model.nv());
  v2[model.v_start(1)] = -w_spin;
  for (int step = 0; step < 5000; ++step) rk.Step(q2, v2, h);
  REQUIRE(rm::RotationFromQuat(q2.segment<4>(3)).col(2).x() < 0.0);
}

TEST_CASE("Torque-free asymmetric body: intermediate axis unstable, major and minor stable (Euler's equations)",
          "[multibody]") {
  const Eigen::Vector3d I(1.0, 2.0, 3.0);
  std::vector<BodySpec> b{Body("brick", -1, JointType::kFree, 1.0, I)};
  const MultibodyModel model(b);
  const double w0 = 2.0, eps = 1e-4, h = 1e-3;
  // Euler's equations integrated separately (independent implementation): I ẇ = -w x I w.
  auto euler = [&](const Eigen::Vector3d& w) -> Eigen::Vector3d {
    return (-w.cross(I.cwiseProduct(w))).cwiseQuotient(I);
  };
  for (int axis = 0; axis < 3; ++axis) {
    test::Rk4 rk(model);
    Eigen::VectorXd q = model.NeutralQ(), v = Eigen::VectorXd::Zero(6);
    Eigen::Vector3d w = Eigen::Vector3d::Constant(eps);
    w[axis] = w0;
    v.head<3>() = w;
    double max_off = 0.0, growth_ln1 = 0.0, growth_ln2 = 0.0;
    for (int step = 1; step <= 12000; ++step) {
      rk.Step(q, v, h);
      const Eigen::Vector3d k1 = euler(w), k2 = euler(w + 0.5 * h * k1), k3 = euler(w + 0.5 * h * k2),
                            k4 = euler(w + h * k3);
      w += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      if (step == 5000) REQUIRE((v.head<3>() - w).norm() < 1e-9);
      Eigen::Vector3d off = v.head<3>();
      off[axis] = 0.0;
      max_off = std::max(max_off, off.norm());
      if (step == 2000) growth_ln1 = std::log(off.norm());
      if (step == 4000) growth_ln2 = std::log(off.norm());
    }
    if (axis == 1) {
      // Linearised growth rate lambda = w0 sqrt((I2 - I1)(I3 - I2) / (I1 I3)).
      const double lambda = w0 * std::sqrt((I[1] - I[0]) * (I[2] - I[1]) / (I[0] * I[2]));
      const double measured = (growth_ln2 - growth_ln1) / 2.0;
      std::printf("intermediate axis: growth rate %.5f 1/s, expected %.5f 1/s; max off-axis rate %.3f rad/s\n",
                  measured, lambda, max_off);
      REQUIRE(measured == Approx(lambda).epsilon(0.02));
      REQUIRE(max_off > 0.5 * w0);  // the body flips (Dzhanibekov effect)
    } else {
      REQUIRE(max_off < 20 * eps);  // stays close to the spin axis
    }
  }
}

TEST_CASE("Revolute pendulum on a heavy supported root: small-oscillation period 2 pi sqrt(I_O/(m g l))",
          "[multibody]") {
  const double M = 1e8, m = 1.0, l = 0.5, Iyy = 0.01, g = 3.71;
  std::vector<BodySpec> b;
  b.push_back(Body("base", -1, JointType::kFree, M, Eigen::Vector3d::Constant(M)));
  b.push_back(Body("bob", 0, JointType::kRevolute, m, {Iyy, Iyy, 0.002}));
  b[1].axis_J = Eigen::Vector3d::UnitY();
  b[1].p_BBcm = Eigen::Vector3d(0, 0, l);  // below the pivot (z down)
  const MultibodyModel model(b);
  test::Rk4 rk(model);
  rk.g_W = Eigen::Vector3d(0, 0, g);
  // Support the whole weight at the base origin.
  rk.forces = [&](const Eigen::VectorXd& q, const Eigen::VectorXd&, test::Rk4& self) {
    self.F[0].setZero();
    self.F[0].tail<3>() = -(M + m) * (rm::RotationFromQuat(q.segment<4>(3)).transpose() * self.g_W);
  };
  Eigen::VectorXd q = model.NeutralQ(), v = Eigen::VectorXd::Zero(model.nv());
  const double theta0 = 0.01;
  q[model.q_start(1)] = theta0;
  // Sign: a positive swing is restored (negative joint acceleration).
  Eigen::VectorXd vd(model.nv());
  rk.forces(q, v, rk);
  CalcForwardDynamics(model, q, v, rk.tau, rk.F, rk.g_W, rk.data, vd);
  REQUIRE(vd[model.v_start(1)] < 0.0);

  const double T_expected = 2 * rotorsweep::math::kPi * std::sqrt((Iyy + m * l * l) / (m * g * l)) * (1 + theta0 * theta0 / 16);
  Crossings c;
  const double h = 1e-3;
  for (int step = 1; step * h < 6 * T_expected; ++step) {
    rk.Step(q, v, h);
    c.Add(step * h, q[model.q_start(1)]);
  }
  REQUIRE(c.t.size() >= 4);
  std::printf("pendulum period: measured %.7f s, expected %.7f s\n", c.MeanPeriod(), T_expected);
  REQUIRE(c.MeanPeriod() == Approx(T_expected).epsilon(1e-5));
}

TEST_CASE("Spring-damper revolute joint: damped frequency sqrt(k/I) sqrt(1 - zeta^2) and log decrement",
          "[multibody]") {
  const double k = 8.0, I = 0.02, c = 0.016, q_rest = 0.05;
  std::vector<BodySpec> b;
  b.push_back(Body("base", -1, JointType::kFree, 1e8, Eigen::Vector3d::Constant(1e8)));
  b.push_back(Body("hub", 0, JointType::kRevolute, 0.3, {0.01, 0.01, I}));
  b[1].axis_J = Eigen::Vector3d::UnitZ();
  b[1].p_PJ = Eigen::Vector3d(0.1, 0.2, -0.3);
  b[1].spring_k = k;
  b[1].damping_c = c;
  b[1].q_rest = q_rest;
  const MultibodyModel model(b);
  test::Rk4 rk(model);
  Eigen::VectorXd q = model.NeutralQ(), v = Eigen::VectorXd::Zero(model.nv());
  q[model.q_start(1)] = q_rest + 0.1;
  const double wn = std::sqrt(k / I), zeta = c / (2 * std::sqrt(k * I));
  const double T_expected = 2 * rotorsweep::math::kPi / (wn * std::sqrt(1 - zeta * zeta));
  Crossings cr;
  std::vector<double> peaks;
  double x_prev2 = 0, x_prev = 0;
  const double h = 1e-4;
  for (int step = 1; step * h < 8 * T_expected; ++step) {
    rk.Step(q, v, h);
    const double x = q[model.q_start(1)] - q_rest;
    cr.Add(step * h, x);
    if (step > 2 && x_prev > x_prev2 && x_prev >= x && x_prev > 0) peaks.push_back(x_prev);
    x_prev2 = x_prev;
    x_prev = x;
  }
  REQUIRE(peaks.size() >= 4);
  const double delta = std::log(peaks.front() / peaks.back()) / static_cast<double>(peaks.size() - 1);
  const double delta_expected = 2 * rotorsweep::math::kPi * zeta / std::sqrt(1 - zeta * zeta);
  std::printf("spring joint: period %.7f s (expected %.7f), log decrement %.6f (expected %.6f)\n", cr.MeanPeriod(),
              T_expected, delta, delta_expected);
  REQUIRE(cr.MeanPeriod() == Approx(T_expected).epsilon(1e-5));
  REQUIRE(delta == Approx(delta_expected).epsilon(1e-3));
}
