// The error-state EKF (core/gnc/ekf.h) on its own: the strapdown mechanisation against an analytic
// trajectory, the covariance growth of a static unit against the random-walk formulas, the
// measurement Jacobians against finite differences, the scalar Kalman update, signs, the initial
// leveling, NEES, validation and no allocation.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "core/gnc/ekf.h"
#include "tests/support/allocation_counter.h"

namespace rotorsweep::gnc {
namespace {

constexpr double kG = 3.711;

Eigen::Quaterniond Exp(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-15) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, phi / a));
}

Eigen::Matrix3d Rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

EkfModel MarsModel() {
  EkfModel m;
  m.g_W = Eigen::Vector3d(0, 0, kG);
  m.gyro.white_noise = 1.2217e-4;
  m.accel.white_noise = 1.7652e-3;
  return m;
}

TEST_CASE("ekf: the strapdown mechanisation reproduces a constant-rate, constant-acceleration "
          "trajectory from mean-increment IMU data (rotated, offset IMU; Groves 2013 §5.4)",
          "[gnc][ekf]") {
  EkfModel m = MarsModel();
  m.imu.R_BX = Rpy(0.1, -0.2, 0.3);
  m.imu.p_BX_B = Eigen::Vector3d(0.05, -0.02, 0.1);
  const Eigen::Vector3d w_B(0.3, -0.2, 0.5), a_W(0.4, -0.1, -0.2);
  const Eigen::Vector3d p0(1, 2, -3), v0(0.5, -0.3, 0.1);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  EkfData d;
  EkfInitialState init;
  init.p_WI_W = p0;
  ResetEkf(m, d, 0.0, init);
  d.q = q0;
  d.v = v0;
  const double T = 0.002;
  const int n = 2000;
  for (int k = 1; k <= n; ++k) {
    // The sensor's definition (core/sensors/sensor_common.h): mean rate and mean specific force
    // over the interval, the attitude at its middle.
    const Eigen::Quaterniond q_prev = q0 * Exp(w_B * (k - 1) * T);
    const Eigen::Matrix3d R_mid = (q_prev * Exp(0.5 * w_B * T)).toRotationMatrix();
    const Eigen::Vector3d f_B = R_mid.transpose() * (a_W - m.g_W);
    PropagateEkf(m, d, k * T, m.imu.R_BX.transpose() * w_B, m.imu.R_BX.transpose() * f_B);
  }
  const double t = n * T;
  const Eigen::Quaterniond q_true = q0 * Exp(w_B * t);
  CHECK((d.p - (p0 + v0 * t + 0.5 * a_W * t * t)).norm() < 1e-9);
  CHECK((d.v - (v0 + a_W * t)).norm() < 1e-9);
  CHECK(q_true.angularDistance(d.q) < 1e-9);
  CHECK(d.propagations == n);
  // The estimate is the fuselage point: the IMU's position minus the lever arm, and its velocity
  // minus ω × the lever arm.
  EstimatedState est;
  CalcEkfEstimate(m, d, &est);
  const Eigen::Matrix3d R = q_true.toRotationMatrix();
  CHECK((est.p_WB_W - (d.p - R * m.imu.p_BX_B)).norm() < 1e-9);
  CHECK((est.v_WB_W - (d.v - R * w_B.cross(m.imu.p_BX_B))).norm() < 1e-9);
  CHECK((est.w_WB_B - w_B).norm() < 1e-12);
}

TEST_CASE("ekf: covariance of a static level IMU grows as the random-walk formulas: "
          "P_vz = σ_v0² + N_a² t, P_pz ≈ σ_p0² + σ_v0² t² + N_a² t³/3, P_vx ≈ σ_v0² + N_a² t + "
          "g² (σ_θ0² t² + N_g² t³/3) (Groves 2013 §14.2.4, tilt-driven velocity error)",
          "[gnc][ekf]") {
  EkfModel m = MarsModel();
  m.initial_position_sigma = 0.01;
  m.initial_velocity_sigma = 0.001;
  m.inclinometer_noise = 1e-3;
  EkfData d;
  EkfInitialState init;
  init.has_leveling = true;
  ResetEkf(m, d, 0.0, init);
  const double T = 0.002, t = 10.0;
  const int n = static_cast<int>(std::lround(t / T));
  for (int k = 1; k <= n; ++k) {
    PropagateEkf(m, d, k * T, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -kG));
  }
  const double Na = m.accel.white_noise, Ng = m.gyro.white_noise;
  const double sv0 = m.initial_velocity_sigma, sp0 = m.initial_position_sigma, st0 = 1e-3;
  CHECK(d.P(5, 5) == Approx(sv0 * sv0 + Na * Na * t).epsilon(1e-9));
  CHECK(d.P(2, 2) == Approx(sp0 * sp0 + sv0 * sv0 * t * t + Na * Na * t * t * t / 3).epsilon(0.01));
  CHECK(d.P(3, 3) ==
        Approx(sv0 * sv0 + Na * Na * t + kG * kG * (st0 * st0 * t * t + Ng * Ng * t * t * t / 3))
            .epsilon(0.01));
  // Heading is not coupled to anything at rest: its variance grows by N_g² t only.
  CHECK(d.P(8, 8) == Approx(m.initial_heading_sigma * m.initial_heading_sigma + Ng * Ng * t).epsilon(1e-9));
  CHECK(d.P.isApprox(d.P.transpose(), 1e-14));
}

TEST_CASE("ekf: the Jacobians of the range, camera and leveling predictions match central "
          "differences of the nominal state in every error-state direction",
          "[gnc][ekf]") {
  EkfModel m = MarsModel();
  m.imu.R_BX = Rpy(0.05, 0.02, -0.1);
  m.imu.p_BX_B = Eigen::Vector3d(0.02, 0.01, -0.03);
  m.rangefinder.R_BX = Rpy(0.1, -0.15, 0.2);
  m.rangefinder.p_BX_B = Eigen::Vector3d(0.1, -0.05, 0.08);
  m.camera.R_BX = Rpy(-0.05, 0.1, 1.2);
  m.camera.p_BX_B = Eigen::Vector3d(-0.07, 0.04, 0.09);
  m.inclinometer.R_BX = Rpy(0.03, -0.04, 0.5);
  m.ground_height = 1.5;
  EkfData d;
  ResetEkf(m, d, 0.0, EkfInitialState{});
  d.p = Eigen::Vector3d(3, -2, -8);
  d.v = Eigen::Vector3d(1.2, -0.7, 0.4);
  d.q = Eigen::Quaterniond(Rpy(0.12, -0.08, 0.9));
  d.w_B = Eigen::Vector3d(0.2, -0.3, 0.4);
  d.b_g = Eigen::Vector3d(0.01, -0.02, 0.005);
  EkfRow Hr;
  EkfRows2 Hc, Hl;
  const double r0 = PredictEkfRange(m, d, &Hr);
  REQUIRE(std::isfinite(r0));
  PredictEkfCamera(m, d, &Hc);
  PredictEkfLeveling(m, d, &Hl);
  const double eps = 1e-6;
  for (int i = 0; i < kEkfStates; ++i) {
    INFO("error-state component " << i);
    EkfVector dx = EkfVector::Zero();
    dx[i] = eps;
    EkfData plus = d, minus = d;
    InjectEkfError(plus, dx);
    InjectEkfError(minus, -dx);
    // w_B follows the gyro bias as the filter computes it: ω_B = R_BI (ω_m − b_g).
    plus.w_B = d.w_B - m.imu.R_BX * dx.segment<3>(9);
    minus.w_B = d.w_B + m.imu.R_BX * dx.segment<3>(9);
    const double dr = (PredictEkfRange(m, plus, nullptr) - PredictEkfRange(m, minus, nullptr)) / (2 * eps);
    const Eigen::Vector2d dc = (PredictEkfCamera(m, plus, nullptr) - PredictEkfCamera(m, minus, nullptr)) / (2 * eps);
    const Eigen::Vector2d dl =
        (PredictEkfLeveling(m, plus, nullptr) - PredictEkfLeveling(m, minus, nullptr)) / (2 * eps);
    CHECK(Hr(0, i) == Approx(dr).margin(1e-7));
    CHECK(Hc(0, i) == Approx(dc[0]).margin(1e-7));
    CHECK(Hc(1, i) == Approx(dc[1]).margin(1e-7));
    CHECK(Hl(0, i) == Approx(dl[0]).margin(1e-7));
    CHECK(Hl(1, i) == Approx(dl[1]).margin(1e-7));
  }
  // Beyond the tilt gate no range is predicted.
  m.min_boresight_cos = 0.999;
  CHECK(std::isnan(PredictEkfRange(m, d, &Hr)));
  CHECK_FALSE(UpdateEkfRange(m, d, 10.0));
}

TEST_CASE("ekf: a range update on a level vehicle is the scalar Kalman update: posterior σ² = "
          "σ_p² σ_r² / (σ_p² + σ_r²), a longer range raises the height by K ν (Joseph form)",
          "[gnc][ekf]") {
  EkfModel m = MarsModel();
  m.initial_position_sigma = 0.05;
  m.range_noise = 0.025;
  m.ground_height = 2.0;
  m.gear_height = 0.18;
  EkfData d;
  EkfInitialState init;
  init.p_WI_W = Eigen::Vector3d(0, 0, -2.0 - 4.0);  // 4 m above the ground plane
  init.has_leveling = true;
  ResetEkf(m, d, 0.0, init);
  const double sp2 = 0.05 * 0.05, sr2 = 0.025 * 0.025;
  REQUIRE(UpdateEkfRange(m, d, 4.03));
  CHECK(d.P(2, 2) == Approx(sp2 * sr2 / (sp2 + sr2)).epsilon(1e-12));
  const double K = sp2 / (sp2 + sr2);
  CHECK(-d.p.z() - 2.0 == Approx(4.0 + K * 0.03).epsilon(1e-12));
  CHECK(d.range.count == 1);
  CHECK(d.range.last == Approx(0.03 * 0.03 / (sp2 + sr2)).epsilon(1e-12));
  EstimatedState est;
  CalcEkfEstimate(m, d, &est);
  CHECK(est.height_agl == Approx(4.0 + K * 0.03 - 0.18).epsilon(1e-12));
}

TEST_CASE("ekf: signs — a camera reading forward motion while heading East raises the East "
          "velocity; a leveling reading of +roll rolls the estimate right",
          "[gnc][ekf]") {
  EkfModel m = MarsModel();
  m.initial_velocity_sigma = 0.5;
  EkfData d;
  EkfInitialState init;
  init.heading = 0.5 * 3.14159265358979323846;
  init.has_leveling = true;
  ResetEkf(m, d, 0.0, init);
  REQUIRE(UpdateEkfCamera(m, d, Eigen::Vector2d(0.1, 0.0), 3.0, 60, 1.0 / 30));
  CHECK(d.v.y() > 0.05);
  CHECK(std::abs(d.v.x()) < 1e-3);
  CHECK(YawOf(d.q) == Approx(init.heading).margin(1e-6));
  // Leveling, from a fresh level start with a large tilt uncertainty.
  EkfData e;
  EkfInitialState level;
  ResetEkf(m, e, 0.0, level);  // no reading: initial_tilt_sigma
  REQUIRE(UpdateEkfLeveling(m, e, Eigen::Vector2d(0.02, -0.01)));
  const Eigen::Matrix3d R = e.q.toRotationMatrix();
  CHECK(std::atan2(R(2, 1), R(2, 2)) == Approx(0.02).margin(5e-4));
  CHECK(-std::asin(R(2, 0)) == Approx(-0.01).margin(5e-4));
}

TEST_CASE("ekf: the initial attitude takes roll and pitch from the inclinometer's case (mounted "
          "rotated) and the given heading",
          "[gnc][ekf]") {
  EkfModel m = MarsModel();
  m.inclinometer.R_BX = Rpy(0.0, 0.0, 0.7);  // case yawed 40° in B
  // The truth: B at roll 0.05, pitch -0.03, heading 1.1; what the inclinometer reads of its case.
  const Eigen::Matrix3d R_WB = Rpy(0.05, -0.03, 1.1);
  const Eigen::Vector3d f_L = -(R_WB * m.inclinometer.R_BX).transpose() * m.g_W;
  EkfInitialState init;
  init.has_leveling = true;
  init.roll_pitch_L = Eigen::Vector2d(std::atan2(-f_L.y(), -f_L.z()),
                                      std::atan2(f_L.x(), std::hypot(f_L.y(), f_L.z())));
  init.heading = 1.1;
  EkfData d;
  ResetEkf(m, d, 0.0, init);
  CHECK(Eigen::Quaterniond(R_WB).angularDistance(d.q) < 1e-12);
  // The leveling reading of the estimate is the reading itself: zero innovation.
  CHECK((PredictEkfLeveling(m, d, nullptr) - init.roll_pitch_L).norm() < 1e-12);
}

TEST_CASE("ekf: NEES is δxᵀ P⁻¹ δx (15 for a one-σ error in every state); the error state of a "
          "perfect estimate is zero",
          "[gnc][ekf]") {
  EkfModel m = MarsModel();
  EkfData d;
  ResetEkf(m, d, 0.0, EkfInitialState{});
  d.P = EkfMatrix::Zero();
  EkfVector e;
  for (int i = 0; i < kEkfStates; ++i) {
    d.P(i, i) = std::pow(0.1 * (i + 1), 2);
    e[i] = 0.1 * (i + 1) * (i % 2 == 0 ? 1 : -1);
  }
  CHECK(CalcNees(d, e) == Approx(15.0).epsilon(1e-12));
  EkfTruth truth;
  truth.q_WB = d.q;
  truth.p_WB_W = d.p;  // IMU at B
  CHECK(CalcEkfErrorState(m, d, truth).norm() < 1e-15);
}

TEST_CASE("ekf: ResetEkf refuses an invalid model and names the field", "[gnc][ekf]") {
  EkfModel m = MarsModel();
  m.range_noise = -1;
  EkfData d;
  CHECK_THROWS_WITH(ResetEkf(m, d, 0.0, EkfInitialState{}), Catch::Contains("range_noise"));
}

TEST_CASE("ekf: propagation, the three updates and the estimate allocate nothing", "[gnc][ekf][allocation]") {
  EkfModel m = MarsModel();
  EkfData d;
  EkfInitialState init;
  init.p_WI_W = Eigen::Vector3d(0, 0, -3);
  init.has_leveling = true;
  ResetEkf(m, d, 0.0, init);
  EstimatedState est;
  double sink = 0;
  const rotorsweep::test::AllocationScope allocations;
  for (int k = 1; k <= 5000; ++k) {
    PropagateEkf(m, d, k * 0.002, Eigen::Vector3d(1e-4, 0, 0), Eigen::Vector3d(0, 0, -kG));
    if (k % 10 == 0) UpdateEkfRange(m, d, 3.0);
    if (k % 17 == 0) UpdateEkfCamera(m, d, Eigen::Vector2d(0.0, 0.0), 3.0, 60, 17 * 0.002);
    if (k % 50 == 0) UpdateEkfLeveling(m, d, Eigen::Vector2d(0.0, 0.0));
    CalcEkfEstimate(m, d, &est);
    sink += CalcNees(d, EkfVector::Zero());
  }
  CHECK(allocations.Count() == 0);
  CHECK(sink == 0.0);
  CHECK(d.range.count == 500);
}

}  // namespace
}  // namespace rotorsweep::gnc
