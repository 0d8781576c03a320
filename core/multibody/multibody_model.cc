#include "core/multibody/multibody_model.h"

#include "core/math/constants.h"
#include "core/math/rotation.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace rotorsweep::multibody {
namespace {

[[noreturn]] void Fail(int i, const BodySpec& b, const std::string& why) {
  throw std::invalid_argument("MultibodyModel: body " + std::to_string(i) + " '" + b.name + "': " + why);
}

bool AllFinite(const BodySpec& b) {
  return b.p_PJ.allFinite() && b.R_PJ.allFinite() && b.axis_J.allFinite() && std::isfinite(b.mass) &&
         b.p_BBcm.allFinite() && b.I_Bcm_B.allFinite() && std::isfinite(b.spring_k) &&
         std::isfinite(b.damping_c) && std::isfinite(b.q_rest);
}

void Validate(int i, const BodySpec& b, const std::vector<BodySpec>& all) {
  if (b.name.empty()) Fail(i, b, "name is empty");
  for (int j = 0; j < i; ++j) {
    if (all[j].name == b.name) Fail(i, b, "name already used by body " + std::to_string(j));
  }
  if (!AllFinite(b)) Fail(i, b, "non-finite value in the spec");
  if (i == 0) {
    if (b.joint != JointType::kFree) Fail(i, b, "the root (index 0) must have a kFree joint");
    if (b.parent != -1) Fail(i, b, "the root must have parent = -1, got " + std::to_string(b.parent));
  } else {
    if (b.joint == JointType::kFree) Fail(i, b, "only the root (index 0) may have a kFree joint");
    if (b.parent < 0 || b.parent >= i) {
      Fail(i, b, "parent must be the index of an earlier body (0.." + std::to_string(i - 1) + "), got " +
                     std::to_string(b.parent));
    }
    const double det = b.R_PJ.determinant();
    const double orth = (b.R_PJ.transpose() * b.R_PJ - Eigen::Matrix3d::Identity()).norm();
    if (orth > 1e-9 || det < 0.0) Fail(i, b, "R_PJ is not a proper rotation (R^T R != 1 or det < 0)");
  }
  if (b.joint == JointType::kRevolute || b.joint == JointType::kPrismatic) {
    if (std::abs(b.axis_J.norm() - 1.0) > 1e-9) {
      Fail(i, b, "axis_J must be a unit vector, |axis_J| = " + std::to_string(b.axis_J.norm()));
    }
  }
  if (!(b.mass > 0.0)) Fail(i, b, "mass must be > 0, got " + std::to_string(b.mass));
  const Eigen::Matrix3d& I = b.I_Bcm_B;
  const double scale = std::max(I.norm(), 1e-300);
  if ((I - I.transpose()).norm() > 1e-12 * scale) Fail(i, b, "I_Bcm_B is not symmetric");
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(ev[0] > 0.0)) Fail(i, b, "I_Bcm_B is not positive definite (smallest principal moment " +
                                     std::to_string(ev[0]) + ")");
  // Sorted ascending: the triangle inequality reduces to ev0 + ev1 >= ev2.
  if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-9)) {
    Fail(i, b, "I_Bcm_B principal moments violate the triangle inequality (" + std::to_string(ev[0]) + " + " +
                   std::to_string(ev[1]) + " < " + std::to_string(ev[2]) + ")");
  }
  if (b.spring_k < 0.0) Fail(i, b, "spring_k must be >= 0, got " + std::to_string(b.spring_k));
  if (b.damping_c < 0.0) Fail(i, b, "damping_c must be >= 0, got " + std::to_string(b.damping_c));
  if ((b.joint == JointType::kFree || b.joint == JointType::kFixed) &&
      (b.spring_k != 0.0 || b.damping_c != 0.0)) {
    Fail(i, b, "spring_k / damping_c are only allowed on revolute or prismatic joints");
  }
}

// X_PB at joint coordinate x (the same map as the kinematics, evaluated once at build time).
RigidTransform PoseAt(const MultibodyModel::BodyInfo& bi, double x) {
  switch (bi.type) {
    case JointType::kRevolute:
      return RigidTransform{bi.X_PJ.R * math::AxisAngleRotation(bi.axis, x), bi.X_PJ.p};
    case JointType::kPrismatic:
      return RigidTransform{bi.X_PJ.R, bi.X_PJ.p + bi.R_PJ_axis * x};
    default:
      return bi.X_PJ;
  }
}

// Precomputed inward step of a leaf body (see BodyInfo).
void PrecomputeLeaf(MultibodyModel::BodyInfo& bi) {
  bi.leaf = true;
  bi.Ia_leaf = bi.I;
  if (bi.nv == 1) {
    bi.U_leaf = bi.I * bi.S;
    bi.D_inv_leaf = 1.0 / bi.S.dot(bi.U_leaf);
    bi.Ia_leaf = bi.I - bi.D_inv_leaf * bi.U_leaf * bi.U_leaf.transpose();
  }
  for (auto& k : bi.K) k.setZero();
  if (bi.type == JointType::kRevolute) {
    // R(q) M R(q)^T is a trigonometric polynomial of degree 2 in q: 5 equally spaced samples give
    // its Fourier coefficients exactly.
    constexpr int kN = 5;
    for (int j = 0; j < kN; ++j) {
      const double x = 2.0 * rotorsweep::math::kPi * j / kN;
      const Matrix6d Kx = math::InertiaToParent(PoseAt(bi, x), bi.Ia_leaf);
      bi.K[0] += Kx / kN;
      bi.K[1] += (2.0 / kN) * std::cos(x) * Kx;
      bi.K[2] += (2.0 / kN) * std::sin(x) * Kx;
      bi.K[3] += (2.0 / kN) * std::cos(2 * x) * Kx;
      bi.K[4] += (2.0 / kN) * std::sin(2 * x) * Kx;
    }
    bi.n_terms = 5;
  } else if (bi.type == JointType::kPrismatic) {
    // Shifting the reference point by x along the axis is quadratic in x.
    const Matrix6d Km = math::InertiaToParent(PoseAt(bi, -1.0), bi.Ia_leaf);
    const Matrix6d K0 = math::InertiaToParent(PoseAt(bi, 0.0), bi.Ia_leaf);
    const Matrix6d Kp = math::InertiaToParent(PoseAt(bi, 1.0), bi.Ia_leaf);
    bi.K[0] = K0;
    bi.K[1] = 0.5 * (Kp - Km);
    bi.K[2] = 0.5 * (Kp + Km) - K0;
    bi.n_terms = 3;
  } else {
    bi.K[0] = math::InertiaToParent(bi.X_PJ, bi.Ia_leaf);
    bi.n_terms = 1;
  }
  // Drop trailing terms that vanish (a leaf symmetric about its axis needs only K[0]).
  const double tiny = 1e-14 * bi.K[0].norm();
  while (bi.n_terms > 1 && bi.K[bi.n_terms - 1].norm() <= tiny) --bi.n_terms;
  // The dynamics evaluate revolute series with 1, 3 or 5 terms.
  if (bi.type == JointType::kRevolute && bi.n_terms == 2) bi.n_terms = 3;
  if (bi.type == JointType::kRevolute && bi.n_terms == 4) bi.n_terms = 5;
}

}  // namespace

MultibodyModel::MultibodyModel(std::vector<BodySpec> bodies) : specs_(std::move(bodies)) {
  if (specs_.empty()) throw std::invalid_argument("MultibodyModel: no bodies (need at least the free root)");
  const int n = static_cast<int>(specs_.size());
  info_.resize(n);
  for (int i = 0; i < n; ++i) {
    const BodySpec& b = specs_[i];
    Validate(i, b, specs_);
    BodyInfo& bi = info_[i];
    bi.parent = b.parent;
    bi.type = b.joint;
    bi.q_start = nq_;
    bi.v_start = nv_;
    switch (b.joint) {
      case JointType::kFree: bi.nq = 7; bi.nv = 6; break;
      case JointType::kRevolute:
      case JointType::kPrismatic: bi.nq = 1; bi.nv = 1; break;
      case JointType::kFixed: bi.nq = 0; bi.nv = 0; break;
    }
    nq_ += bi.nq;
    nv_ += bi.nv;
    if (i > 0) bi.X_PJ = RigidTransform{b.R_PJ, b.p_PJ};
    bi.axis = b.axis_J.normalized();
    bi.R_PJ_axis_skew = b.R_PJ * math::Skew(bi.axis);
    bi.R_PJ_axis_outer = b.R_PJ * bi.axis * bi.axis.transpose();
    bi.R_PJ_axis = b.R_PJ * bi.axis;
    bi.S.setZero();
    if (b.joint == JointType::kRevolute) bi.S.head<3>() = bi.axis;
    if (b.joint == JointType::kPrismatic) bi.S.tail<3>() = bi.axis;
    bi.mass = b.mass;
    bi.com = b.p_BBcm;
    bi.I_cm = 0.5 * (b.I_Bcm_B + b.I_Bcm_B.transpose());
    bi.I = math::SpatialInertia(b.mass, b.p_BBcm, bi.I_cm);
    bi.k = b.spring_k;
    bi.c = b.damping_c;
    bi.q_rest = b.q_rest;
    total_mass_ += b.mass;
  }
  std::vector<int> children(n, 0);
  for (int i = 1; i < n; ++i) ++children[specs_[i].parent];
  for (int i = 1; i < n; ++i) {
    if (children[i] == 0) PrecomputeLeaf(info_[i]);
  }
}

int MultibodyModel::FindBody(std::string_view name) const {
  for (int i = 0; i < num_bodies(); ++i) {
    if (specs_[i].name == name) return i;
  }
  throw std::invalid_argument("MultibodyModel::FindBody: no body named '" + std::string(name) + "'");
}

Eigen::VectorXd MultibodyModel::NeutralQ() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq_);
  q[3] = 1.0;
  return q;
}

MultibodyData::MultibodyData(const MultibodyModel& model) {
  const int n = model.num_bodies();
  X_PB.assign(n, RigidTransform::Identity());
  X_WB.assign(n, RigidTransform::Identity());
  V_WB_B.assign(n, Vector6d::Zero());
  A_WB_B.assign(n, Vector6d::Zero());
  F_ext_B.assign(n, Vector6d::Zero());
  c.assign(n, Vector6d::Zero());
  pA.assign(n, Vector6d::Zero());
  IA.assign(n, Matrix6d::Zero());
  U.assign(n, Vector6d::Zero());
  D_inv.assign(n, 0.0);
  u.assign(n, 0.0);
  cos_q.assign(n, 1.0);
  sin_q.assign(n, 0.0);
}

}  // namespace rotorsweep::multibody
