// Quaternion and roll-pitch-yaw helpers (aerospace 3-2-1 sequence; e.g. Stevens, Lewis & Johnson,
// Aircraft Control and Simulation, 3rd ed., 2016, §1.3; quaternion kinematics ibid. §1.8).
#include <catch2/catch.hpp>

#include <cmath>

#include "core/math/constants.h"
#include "core/math/rotation.h"

namespace rm = rotorsweep::math;

namespace {
Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
}  // namespace

TEST_CASE("RPY: R_WB = Rz(yaw) Ry(pitch) Rx(roll) and the round trip through R and q", "[math]") {
  for (double roll = -3.0; roll <= 3.0; roll += 0.5) {
    for (double pitch = -1.5; pitch <= 1.5; pitch += 0.25) {
      for (double yaw = -3.0; yaw <= 3.0; yaw += 0.5) {
        const Eigen::Vector3d rpy(roll, pitch, yaw);
        const Eigen::Matrix3d R = rm::RotationFromRpy(rpy);
        REQUIRE((R - Rz(yaw) * Ry(pitch) * Rx(roll)).norm() < 1e-14);
        REQUIRE((rm::RpyFromRotation(R) - rpy).norm() < 1e-12);
        const Eigen::Vector4d q = rm::QuatFromRpy(rpy);
        REQUIRE(q.norm() == Approx(1.0).epsilon(1e-14));
        REQUIRE((rm::RotationFromQuat(q) - R).norm() < 1e-14);
        REQUIRE((rm::RpyFromQuat(q) - rpy).norm() < 1e-12);
        const Eigen::Vector4d q2 = rm::QuatFromRotation(R);
        REQUIRE(std::min((q2 - q).norm(), (q2 + q).norm()) < 1e-12);
      }
    }
  }
}

TEST_CASE("RPY sign conventions in NED: pitch up raises the nose, roll right lowers the right side", "[math]") {
  const Eigen::Matrix3d Rp = rm::RotationFromRpy(Eigen::Vector3d(0.0, 0.2, 0.0));
  REQUIRE((Rp * Eigen::Vector3d::UnitX()).z() < 0.0);  // nose up: negative z_W (up)
  const Eigen::Matrix3d Rr = rm::RotationFromRpy(Eigen::Vector3d(0.2, 0.0, 0.0));
  REQUIRE((Rr * Eigen::Vector3d::UnitY()).z() > 0.0);  // right side down
  const Eigen::Matrix3d Ry90 = rm::RotationFromRpy(Eigen::Vector3d(0.0, 0.0, rotorsweep::math::kPi / 2));
  REQUIRE((Ry90 * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm() < 1e-15);  // yaw 90: nose east
  // Gimbal lock returns a valid decomposition of the same rotation.
  const Eigen::Matrix3d Rg = rm::RotationFromRpy(Eigen::Vector3d(0.3, rotorsweep::math::kPi / 2, 0.1));
  REQUIRE((rm::RotationFromRpy(rm::RpyFromRotation(Rg)) - Rg).norm() < 1e-9);
}

TEST_CASE("Quaternion product and rotation agree with Eigen; q ⊗ q* = 1", "[math]") {
  const Eigen::Vector4d a = rm::QuatNormalized(Eigen::Vector4d(0.3, -0.2, 0.9, 0.1));
  const Eigen::Vector4d b = rm::QuatNormalized(Eigen::Vector4d(-0.5, 0.4, 0.1, 0.7));
  const Eigen::Quaterniond ea(a[0], a[1], a[2], a[3]), eb(b[0], b[1], b[2], b[3]);
  const Eigen::Quaterniond ec = ea * eb;
  const Eigen::Vector4d c = rm::QuatMultiply(a, b);
  REQUIRE((c - Eigen::Vector4d(ec.w(), ec.x(), ec.y(), ec.z())).norm() < 1e-15);
  REQUIRE((rm::RotationFromQuat(a) - ea.toRotationMatrix()).norm() < 1e-15);
  REQUIRE((rm::QuatMultiply(a, rm::QuatConjugate(a)) - Eigen::Vector4d(1, 0, 0, 0)).norm() < 1e-15);
  REQUIRE((rm::RotationFromQuat(2.5 * a) - rm::RotationFromQuat(a)).norm() < 1e-15);
  REQUIRE((rm::QuatNormalized(Eigen::Vector4d::Zero()) - Eigen::Vector4d(1, 0, 0, 0)).norm() == 0.0);
  REQUIRE((rm::AxisAngleRotation(Eigen::Vector3d(0, 0.6, 0.8), 0.7) -
           Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 0.6, 0.8)).toRotationMatrix()).norm() < 1e-15);
}

TEST_CASE("Quaternion rate ½ q ⊗ (0, w_B) matches central differences of the exact body-rate motion", "[math]") {
  const Eigen::Vector4d q0 = rm::QuatFromRpy(Eigen::Vector3d(0.4, -0.3, 1.2));
  const Eigen::Vector3d w_B(0.7, -1.1, 2.3);
  // Constant body rate: q(t) = q0 ⊗ exp(½ w t), exp of a pure quaternion.
  auto q_at = [&](double t) {
    const double ang = w_B.norm() * t;
    const Eigen::Vector3d ax = w_B.normalized();
    const Eigen::Vector4d dq(std::cos(0.5 * ang), ax.x() * std::sin(0.5 * ang), ax.y() * std::sin(0.5 * ang),
                             ax.z() * std::sin(0.5 * ang));
    return rm::QuatMultiply(q0, dq);
  };
  const double h = 1e-5;
  const Eigen::Vector4d fd = (q_at(h) - q_at(-h)) / (2 * h);
  REQUIRE((rm::QuatRate(q0, w_B) - fd).norm() < 1e-9);
  // Sign: the rate rotates the body about +w_B: R(h) ≈ R0 (1 + h [w_B]x).
  const Eigen::Matrix3d R0 = rm::RotationFromQuat(q0);
  const Eigen::Matrix3d Rh = rm::RotationFromQuat(q0 + h * rm::QuatRate(q0, w_B));
  const Eigen::Matrix3d W = R0.transpose() * (Rh - R0) / h;
  REQUIRE((W - (Eigen::Matrix3d() << 0, -w_B.z(), w_B.y(), w_B.z(), 0, -w_B.x(), -w_B.y(), w_B.x(), 0).finished())
              .norm() < 1e-4);
  // The rate is orthogonal to a unit q (norm preserving to first order).
  REQUIRE(std::abs(rm::QuatRate(q0, w_B).dot(q0)) < 1e-15);
}

TEST_CASE("Tilt angle is the angle of z_B from z_W and ignores yaw", "[math]") {
  for (double a = 0.0; a < 3.1; a += 0.3) {
    REQUIRE(rm::TiltAngle(rm::RotationFromRpy(Eigen::Vector3d(a, 0, 0))) == Approx(a).margin(1e-14));
    REQUIRE(rm::TiltAngle(rm::RotationFromRpy(Eigen::Vector3d(0, 0, a))) == Approx(0.0).margin(1e-14));
  }
  // Combined roll and pitch: cos(tilt) = cos(roll) cos(pitch).
  const double roll = 0.3, pitch = 0.4;
  REQUIRE(rm::TiltAngleFromQuat(rm::QuatFromRpy(Eigen::Vector3d(roll, pitch, 2.0))) ==
          Approx(std::acos(std::cos(roll) * std::cos(pitch))).epsilon(1e-13));
  REQUIRE(rm::TiltAngle(rm::RotationFromRpy(Eigen::Vector3d(0, 1e-9, 0))) == Approx(1e-9).epsilon(1e-6));
}
