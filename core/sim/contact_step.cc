#include "core/sim/contact_step.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace rotorsweep::sim {

namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

}  // namespace

bool InRk4StabilityRegion(std::complex<double> z) {
  const std::complex<double> r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
  return std::abs(r) <= 1.0 + 1e-12;
}

Eigen::VectorXcd ContactModeEigenvalues(const ContactStepInputs& in) {
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  Mat6 K = Mat6::Zero(), D = Mat6::Zero(), M = Mat6::Zero();
  const double n_feet = static_cast<double>(in.feet.size());
  const double c_t = in.slip_velocity > 0 && n_feet > 0
                         ? in.friction * in.mass * in.gravity / n_feet / in.slip_velocity
                         : 0.0;
  for (const Eigen::Vector3d& r : in.feet) {
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = Eigen::Matrix3d::Identity();
    J.rightCols<3>() = -Skew(r);  // velocity of the foot: v + w x r = v - [r x] w
    const Eigen::Vector3d ks(0, 0, in.stiffness), cs(c_t, c_t, in.damping);
    K += J.transpose() * ks.asDiagonal() * J;
    D += J.transpose() * cs.asDiagonal() * J;
  }
  M.topLeftCorner<3, 3>() = in.mass * Eigen::Matrix3d::Identity();
  M.bottomRightCorner<3, 3>() = in.inertia;
  const Mat6 Minv = M.inverse();
  Eigen::Matrix<double, 12, 12> A = Eigen::Matrix<double, 12, 12>::Zero();
  A.topRightCorner<6, 6>() = Mat6::Identity();
  A.bottomLeftCorner<6, 6>() = -Minv * K;
  A.bottomRightCorner<6, 6>() = -Minv * D;
  Eigen::EigenSolver<Eigen::Matrix<double, 12, 12>> es(A, false);
  return es.eigenvalues();
}

double StableRk4ContactStep(const ContactStepInputs& in) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (in.feet.empty() || !(in.mass > 0)) return kInf;
  const Eigen::VectorXcd lambda = ContactModeEigenvalues(in);
  double h_max = kInf;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    if (std::abs(lambda[i]) < 1e-9) continue;  // rigid-body modes (free yaw, horizontal position)
    h_max = std::min(h_max, Rk4StableStepAlong(lambda[i]));
  }
  return in.safety * h_max;
}

double Rk4StableStepAlong(std::complex<double> l) {
  // Along the ray h * lambda the region is left at the first h where |R| > 1: scan, then bisect.
  // A mode in the right half-plane is unstable at every h (h = 0).
  const double h0 = 4.0 / std::abs(l);  // |z| = 4 lies outside the region in every direction
  double lo = 0, hi = h0;
  const int n_scan = 400;
  for (int k = 1; k <= n_scan; ++k) {
    const double h = h0 * k / n_scan;
    if (!InRk4StabilityRegion(h * l)) {
      hi = h;
      lo = h0 * (k - 1) / n_scan;
      break;
    }
  }
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (InRk4StabilityRegion(mid * l) ? lo : hi) = mid;
  }
  return lo;
}

double ChooseRk4Step(const Rk4StepPolicy& policy, const Rk4StepInputs& in) {
  const double band = 0.01 + 2.0 * std::hypot(in.ground_speed, in.vertical_velocity) * in.dt_tick;
  const bool near_ground = in.feet_in_contact > 0 || in.min_foot_height < band;
  double load = 0;
  for (const double f : in.foot_force) load = std::max(load, f);
  const double load_ratio = load > policy.reference_load ? policy.reference_load / load : 1.0;
  return near_ground ? std::min(policy.free_step, policy.contact_step * load_ratio) : policy.free_step;
}

}  // namespace rotorsweep::sim
