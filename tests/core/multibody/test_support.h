#pragma once
// Shared fixtures for the multibody tests: a deterministic number sequence, random-but-seeded
// trees, a rotorcraft-like tree, and a fixed-step RK4 integrator of (q, v).
#include <cstdint>
#include <functional>
#include <vector>

#include "core/math/constants.h"
#include "core/math/rotation.h"
#include "core/multibody/dynamics.h"
#include "core/multibody/multibody_model.h"

namespace rotorsweep::multibody::test {

// 64-bit LCG (Knuth MMIX constants); Next() is uniform in [-1, 1).
struct Lcg {
  std::uint64_t s;
  double Next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * 0.5 * (Next() + 1.0); }
  Eigen::Vector3d V3(double scale = 1.0) { return scale * Eigen::Vector3d(Next(), Next(), Next()); }
  Eigen::Vector3d Unit() { return V3().normalized(); }
  Eigen::Matrix3d Rot() {
    return math::RotationFromQuat(Eigen::Vector4d(Next(), Next(), Next(), Next()));
  }
  // Inertia of a random mass distribution: principal second moments s > 0 give moments
  // (s_y + s_z, s_x + s_z, s_x + s_y), which always satisfy the triangle inequality.
  Eigen::Matrix3d Inertia() {
    const Eigen::Vector3d s(Uniform(0.01, 0.1), Uniform(0.01, 0.1), Uniform(0.01, 0.1));
    const Eigen::Matrix3d R = Rot();
    return R * Eigen::Vector3d(s[1] + s[2], s[0] + s[2], s[0] + s[1]).asDiagonal() * R.transpose();
  }
};

// A random tree of n bodies: free root, then revolute, prismatic and fixed joints with random
// parents, frames, axes, inertias and spring-dampers.
inline std::vector<BodySpec> RandomTree(int n, std::uint64_t seed, bool springs = true) {
  Lcg r{seed};
  std::vector<BodySpec> b(n);
  for (int i = 0; i < n; ++i) {
    BodySpec& s = b[i];
    s.name = "body" + std::to_string(i);
    s.mass = r.Uniform(0.2, 2.0);
    s.p_BBcm = r.V3(0.3);
    s.I_Bcm_B = r.Inertia();
    if (i == 0) {
      s.joint = JointType::kFree;
      continue;
    }
    s.parent = static_cast<int>(r.Uniform(0.0, static_cast<double>(i) - 1e-9));
    const double pick = r.Uniform(0.0, 1.0);
    s.joint = pick < 0.6 ? JointType::kRevolute : (pick < 0.85 ? JointType::kPrismatic : JointType::kFixed);
    s.p_PJ = r.V3(0.5);
    s.R_PJ = r.Rot();
    s.axis_J = r.Unit();
    if (springs && s.joint != JointType::kFixed) {
      s.spring_k = r.Uniform(0.5, 5.0);
      s.damping_c = r.Uniform(0.0, 0.2);
      s.q_rest = r.Next() * 0.3;
    }
  }
  return b;
}

// Random state: q with a unit root quaternion, v, both from the sequence.
inline void RandomState(const MultibodyModel& m, Lcg& r, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  q.resize(m.nq());
  v.resize(m.nv());
  for (int i = 0; i < m.nq(); ++i) q[i] = r.Next();
  q.segment<4>(3) = math::QuatNormalized(q.segment<4>(3));
  for (int i = 0; i < m.nv(); ++i) v[i] = 2.0 * r.Next();
}

// Fuselage + two coaxial rotor hubs (revolute about the body z axis) + a flap hinge on each hub
// + four landing legs on spring-loaded revolute hinges: 9 bodies, Ingenuity-like proportions.
inline std::vector<BodySpec> RotorcraftTree(bool with_legs_and_flap) {
  std::vector<BodySpec> b;
  BodySpec f;
  f.name = "fuselage";
  f.joint = JointType::kFree;
  f.mass = 1.2;
  f.p_BBcm = Eigen::Vector3d(0.0, 0.0, 0.02);
  f.I_Bcm_B = Eigen::Vector3d(0.02, 0.022, 0.015).asDiagonal();
  b.push_back(f);
  for (int k = 0; k < 2; ++k) {
    BodySpec h;
    h.name = k == 0 ? "hub_upper" : "hub_lower";
    h.parent = 0;
    h.joint = JointType::kRevolute;
    h.p_PJ = Eigen::Vector3d(0.0, 0.0, k == 0 ? -0.25 : -0.15);
    h.axis_J = k == 0 ? Eigen::Vector3d(0, 0, -1) : Eigen::Vector3d(0, 0, 1);
    h.mass = 0.1;
    h.I_Bcm_B = Eigen::Vector3d(0.002, 0.002, 0.004).asDiagonal();
    b.push_back(h);
  }
  if (with_legs_and_flap) {
    for (int k = 0; k < 2; ++k) {
      BodySpec fl;
      fl.name = k == 0 ? "blade_upper" : "blade_lower";
      fl.parent = 1 + k;
      fl.joint = JointType::kRevolute;
      fl.p_PJ = Eigen::Vector3d(0.05, 0.0, 0.0);
      fl.axis_J = Eigen::Vector3d(0, 1, 0);
      fl.mass = 0.035;
      fl.p_BBcm = Eigen::Vector3d(0.25, 0.0, 0.0);
      fl.I_Bcm_B = Eigen::Vector3d(1e-5, 7e-4, 7e-4).asDiagonal();
      fl.spring_k = 5.0;
      fl.damping_c = 0.001;
      b.push_back(fl);
    }
    for (int k = 0; k < 4; ++k) {
      const double a = rotorsweep::math::kPi / 4 + k * rotorsweep::math::kPi / 2;
      BodySpec l;
      l.name = "leg" + std::to_string(k);
      l.parent = 0;
      l.joint = JointType::kRevolute;
      l.p_PJ = Eigen::Vector3d(0.1 * std::cos(a), 0.1 * std::sin(a), 0.05);
      l.R_PJ = math::AxisAngleRotation(Eigen::Vector3d::UnitZ(), a);
      l.axis_J = Eigen::Vector3d(0, 1, 0);
      l.mass = 0.05;
      l.p_BBcm = Eigen::Vector3d(0.1, 0.0, 0.15);
      l.I_Bcm_B = Eigen::Vector3d(4e-4, 4e-4, 1e-5).asDiagonal();
      l.spring_k = 20.0;
      l.damping_c = 0.05;
      b.push_back(l);
    }
  }
  return b;
}

// Fixed-step classical RK4 on x = [q; v] with the root quaternion renormalised after each step.
struct Rk4 {
  const MultibodyModel& model;
  MultibodyData data;
  Eigen::VectorXd tau;
  std::vector<math::Vector6d> F;
  Eigen::Vector3d g_W = Eigen::Vector3d::Zero();
  // Optional hook to set tau and F from the current state before each derivative evaluation.
  std::function<void(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Rk4& self)> forces;

  explicit Rk4(const MultibodyModel& m)
      : model(m), data(m), tau(Eigen::VectorXd::Zero(m.nv())), F(m.num_bodies(), math::Vector6d::Zero()) {}

  void Deriv(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& qd, Eigen::VectorXd& vd) {
    if (forces) forces(q, v, *this);
    qd.resize(model.nq());
    vd.resize(model.nv());
    CalcQDot(model, q, v, qd);
    CalcForwardDynamics(model, q, v, tau, F, g_W, data, vd);
  }

  void Step(Eigen::VectorXd& q, Eigen::VectorXd& v, double h) {
    Eigen::VectorXd q1, v1, q2, v2, q3, v3, q4, v4;
    Deriv(q, v, q1, v1);
    Deriv(q + 0.5 * h * q1, v + 0.5 * h * v1, q2, v2);
    Deriv(q + 0.5 * h * q2, v + 0.5 * h * v2, q3, v3);
    Deriv(q + h * q3, v + h * v3, q4, v4);
    q += h / 6.0 * (q1 + 2 * q2 + 2 * q3 + q4);
    v += h / 6.0 * (v1 + 2 * v2 + 2 * v3 + v4);
    NormalizeQ(model, q);
  }
};

}  // namespace rotorsweep::multibody::test
