#include "core/sim/flap_hinge.h"

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "core/math/constants.h"

namespace rotorsweep::sim {
namespace {
using rotorsweep::math::kPi;
constexpr double kFeatherFraction = 0.01;  // feathering inertia / flap inertia about the CoM
}  // namespace

FlapHingeSpec UniformBladeHinge(double radius, double offset, double blade_mass) {
  FlapHingeSpec s;
  s.offset = offset;
  s.blade_mass = blade_mass;
  const double L = radius - offset;
  s.blade_cm = 0.5 * L;
  s.blade_inertia = blade_mass * L * L / 3.0;
  return s;
}

double FlapFrequencyRatioSquared(const FlapHingeSpec& s, double omega) {
  return 1.0 + s.offset * s.blade_mass * s.blade_cm / s.blade_inertia +
         s.stiffness / (s.blade_inertia * omega * omega);
}

std::vector<multibody::BodySpec> MakeBladeBodies(const std::string& rotor_name, int hub_body,
                                                 int n_blades, int spin_sign, const FlapHingeSpec& s) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument(fmt::format("rotor {}: flap hinge: {}", rotor_name, what));
  };
  if (n_blades < 1) fail(fmt::format("needs at least one blade, got {}", n_blades));
  if (!(s.offset >= 0)) fail(fmt::format("offset = {} m: must be >= 0", s.offset));
  if (!(s.blade_mass > 0)) fail(fmt::format("blade_mass = {} kg: must be > 0", s.blade_mass));
  if (!(s.blade_cm > 0)) fail(fmt::format("blade centre of mass = {} m from the hinge: must be > 0", s.blade_cm));
  const double I_cm = s.blade_inertia - s.blade_mass * s.blade_cm * s.blade_cm;
  if (!(I_cm > 0)) {
    fail(fmt::format("blade_inertia = {} kg m^2 about the hinge: must exceed m_b x_cg^2 = {} kg m^2 "
                     "(a positive flap inertia about the blade's centre of mass)",
                     s.blade_inertia, s.blade_mass * s.blade_cm * s.blade_cm));
  }
  if (!(s.stiffness >= 0) || !(s.damping >= 0)) fail("stiffness and damping must be >= 0");
  if (!(std::abs(s.precone) < 0.5 * kPi)) fail(fmt::format("precone = {} rad: must be within ±90°", s.precone));
  const double I_feather = kFeatherFraction * I_cm;
  std::vector<multibody::BodySpec> out;
  for (int k = 0; k < n_blades; ++k) {
    const double phi = 2 * kPi * k / n_blades;
    const Eigen::Vector3d e_r(std::cos(phi), -spin_sign * std::sin(phi), 0.0);
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    multibody::BodySpec b;
    b.name = fmt::format("{}.blade{}", rotor_name, k);
    b.parent = hub_body;
    b.joint = multibody::JointType::kRevolute;
    b.p_PJ = s.offset * e_r;
    b.R_PJ.col(0) = e_r;
    b.R_PJ.col(1) = z.cross(e_r);
    b.R_PJ.col(2) = z;
    b.axis_J = Eigen::Vector3d::UnitY();  // +y_K: positive angle lifts the blade (towards −z_H)
    b.mass = s.blade_mass;
    b.p_BBcm = Eigen::Vector3d(s.blade_cm, 0, 0);
    b.I_Bcm_B = Eigen::Vector3d(I_feather, I_cm, I_cm + I_feather).asDiagonal();
    b.spring_k = s.stiffness;
    b.damping_c = s.damping;
    b.q_rest = s.precone;
    out.push_back(b);
  }
  return out;
}

namespace {
// Blade attitude in H at its rest angle: R_HK = R_HJ Rot(y, β_p).
Eigen::Matrix3d RestAttitude(const multibody::BodySpec& b) {
  return b.R_PJ * Eigen::AngleAxisd(b.q_rest, b.axis_J).toRotationMatrix();
}
}  // namespace

Eigen::Matrix3d BladesInertiaAboutHub_H(std::span<const multibody::BodySpec> blades) {
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (const multibody::BodySpec& b : blades) {
    const Eigen::Matrix3d R = RestAttitude(b);
    const Eigen::Vector3d r = b.p_PJ + R * b.p_BBcm;
    I += R * b.I_Bcm_B * R.transpose() +
         b.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  return I;
}

Eigen::Vector3d BladesFirstMoment_H(std::span<const multibody::BodySpec> blades) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const multibody::BodySpec& b : blades) m += b.mass * (b.p_PJ + RestAttitude(b) * b.p_BBcm);
  return m;
}

math::Vector6d BladeSpatialForce_K(const Eigen::Matrix3d& R_SK, const Eigen::Vector3d& p_HO_S,
                                   const Eigen::Vector3d& f_S, const Eigen::Vector3d& m_S) {
  math::Vector6d F;
  F.head<3>() = R_SK.transpose() * (m_S - p_HO_S.cross(f_S));
  F.tail<3>() = R_SK.transpose() * f_S;
  return F;
}

void AddBladeLoads(const multibody::MultibodyData& mb, int hub_body, std::span<const int> blade_bodies,
                   const Eigen::Matrix3d& R_WS, const aero::RotorAeroData& ad,
                   std::span<math::Vector6d> F_ext_B) {
  const Eigen::Vector3d& p_WH = mb.X_WB[hub_body].p;
  for (std::size_t k = 0; k < blade_bodies.size(); ++k) {
    const math::RigidTransform& X_WK = mb.X_WB[blade_bodies[k]];
    const Eigen::Matrix3d R_SK = R_WS.transpose() * X_WK.R;
    const Eigen::Vector3d p_HO_S = R_WS.transpose() * (X_WK.p - p_WH);
    F_ext_B[blade_bodies[k]] += BladeSpatialForce_K(R_SK, p_HO_S, ad.blade_force_S[k], ad.blade_moment_S[k]);
  }
}

}  // namespace rotorsweep::sim
