#include "core/gnc/ekf.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace rotorsweep::gnc {
namespace {

// Error-state blocks.
constexpr int kP = 0, kV = 3, kTheta = 6, kBg = 9, kBa = 12;

Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

// Exp of a rotation vector as a unit quaternion.
Eigen::Quaterniond ExpQ(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) {
    Eigen::Quaterniond q(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

// Log of a unit quaternion as a rotation vector (the short way).
Eigen::Vector3d LogQ(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in;
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d u = q.vec();
  const double s = u.norm();
  if (s < 1e-12) return 2.0 * u;
  return 2.0 * std::atan2(s, q.w()) * u / s;
}

// Leveling angles of a specific force (core/sensors/inclinometer.h) and their Jacobian.
Eigen::Vector2d Leveling(const Eigen::Vector3d& f, Eigen::Matrix<double, 2, 3>* J) {
  const double ryz2 = f.y() * f.y() + f.z() * f.z();
  const double ryz = std::sqrt(ryz2);
  const double n2 = ryz2 + f.x() * f.x();
  if (J) {
    J->row(0) << 0, f.z() / ryz2, -f.y() / ryz2;
    J->row(1) << ryz / n2, -f.x() * f.y() / (ryz * n2), -f.x() * f.z() / (ryz * n2);
  }
  return {std::atan2(-f.y(), -f.z()), std::atan2(f.x(), ryz)};
}

// The Kalman update with measurement dimension M: Joseph form, injection and reset. Returns the
// NIS.
template <int M>
double Update(EkfData& d, const Eigen::Matrix<double, M, 1>& nu,
              const Eigen::Matrix<double, M, kEkfStates>& H, const Eigen::Matrix<double, M, M>& R) {
  const Eigen::Matrix<double, kEkfStates, M> PHt = d.P * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + R;
  // M ≤ 2 and S symmetric positive definite: Eigen's closed-form inverse of a fixed-size matrix.
  const Eigen::Matrix<double, M, M> S_inv = S.inverse();
  const Eigen::Matrix<double, kEkfStates, M> K = PHt * S_inv;
  const double nis = nu.dot(S_inv * nu);
  const EkfVector dx = K * nu;
  EkfMatrix IKH = EkfMatrix::Identity();
  IKH.noalias() -= K * H;
  const EkfMatrix P_tmp = IKH * d.P;
  EkfMatrix P_new = P_tmp * IKH.transpose();
  P_new.noalias() += K * R * K.transpose();
  // Injection (Solà eq. 282) and reset (eq. 287).
  InjectEkfError(d, dx);
  const Eigen::Vector3d dtheta = dx.segment<3>(kTheta);
  EkfMatrix G = EkfMatrix::Identity();
  G.block<3, 3>(kTheta, kTheta) -= Skew(0.5 * dtheta);
  const EkfMatrix GP = G * P_new;
  d.P.noalias() = GP * G.transpose();
  d.P = 0.5 * (d.P + d.P.transpose()).eval();
  return nis;
}

}  // namespace

void InjectEkfError(EkfData& d, const EkfVector& dx) {
  d.p += dx.segment<3>(kP);
  d.v += dx.segment<3>(kV);
  d.q = (d.q * ExpQ(dx.segment<3>(kTheta))).normalized();
  d.b_g += dx.segment<3>(kBg);
  d.b_a += dx.segment<3>(kBa);
}

std::vector<std::string> EkfModel::Validate() const {
  std::vector<std::string> e;
  auto nonneg = [&e](double x, const char* name) {
    if (!(x >= 0) || !std::isfinite(x)) e.push_back(std::string(name) + " must be finite and >= 0");
  };
  auto positive = [&e](double x, const char* name) {
    if (!(x > 0) || !std::isfinite(x)) e.push_back(std::string(name) + " must be finite and > 0");
  };
  nonneg(gyro.white_noise, "gyro.white_noise");
  nonneg(gyro.bias_random_walk, "gyro.bias_random_walk");
  nonneg(gyro.initial_bias_sigma, "gyro.initial_bias_sigma");
  nonneg(accel.white_noise, "accel.white_noise");
  nonneg(accel.bias_random_walk, "accel.bias_random_walk");
  nonneg(accel.initial_bias_sigma, "accel.initial_bias_sigma");
  positive(range_noise, "range_noise");
  nonneg(range_noise_fraction, "range_noise_fraction");
  if (!(min_boresight_cos > 0 && min_boresight_cos <= 1)) e.push_back("min_boresight_cos must be in (0, 1]");
  positive(camera_pixel_noise, "camera_pixel_noise");
  positive(camera_focal_length, "camera_focal_length");
  positive(inclinometer_noise, "inclinometer_noise");
  nonneg(inclinometer_resolution, "inclinometer_resolution");
  positive(initial_position_sigma, "initial_position_sigma");
  positive(initial_velocity_sigma, "initial_velocity_sigma");
  positive(initial_heading_sigma, "initial_heading_sigma");
  positive(initial_tilt_sigma, "initial_tilt_sigma");
  if (!(g_W.allFinite())) e.push_back("g_W must be finite");
  return e;
}

void EkfNis::Add(double nis) {
  last = nis;
  sum += nis;
  ++count;
}

void ResetEkf(const EkfModel& model, EkfData& d, double t, const EkfInitialState& init) {
  const std::vector<std::string> errors = model.Validate();
  if (!errors.empty()) {
    std::string msg = "EkfModel:";
    for (const std::string& s : errors) msg += " " + s + ";";
    throw std::invalid_argument(msg);
  }
  d = EkfData{};
  d.time = t;
  // Attitude: the inclinometer's case L leveled at yaw 0, B from it, then turned about W z to the
  // given heading (a turn about the vertical keeps the leveling angles).
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  if (init.has_leveling) {
    const Eigen::Matrix3d R_WL =
        (Eigen::AngleAxisd(init.roll_pitch_L[1], Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(init.roll_pitch_L[0], Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    R_WB = R_WL * model.inclinometer.R_BX.transpose();
  }
  const double yaw0 = std::atan2(R_WB(1, 0), R_WB(0, 0));
  R_WB = Eigen::AngleAxisd(init.heading - yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_WB;
  d.q = Eigen::Quaterniond(R_WB).normalized();
  d.p = init.p_WI_W;
  d.v.setZero();
  d.b_g = model.gyro.initial_bias;
  d.b_a = model.accel.initial_bias;
  const double tilt_var = init.has_leveling
                              ? model.inclinometer_noise * model.inclinometer_noise +
                                    model.inclinometer_resolution * model.inclinometer_resolution / 12
                              : model.initial_tilt_sigma * model.initial_tilt_sigma;
  d.P.setZero();
  d.P.block<3, 3>(kP, kP).diagonal().setConstant(model.initial_position_sigma * model.initial_position_sigma);
  d.P.block<3, 3>(kV, kV).diagonal().setConstant(model.initial_velocity_sigma * model.initial_velocity_sigma);
  d.P(kTheta, kTheta) = tilt_var;
  d.P(kTheta + 1, kTheta + 1) = tilt_var;
  d.P(kTheta + 2, kTheta + 2) = model.initial_heading_sigma * model.initial_heading_sigma;
  d.P.block<3, 3>(kBg, kBg).diagonal().setConstant(model.gyro.initial_bias_sigma * model.gyro.initial_bias_sigma);
  d.P.block<3, 3>(kBa, kBa).diagonal().setConstant(model.accel.initial_bias_sigma * model.accel.initial_bias_sigma);
  d.initialised = true;
}

void PropagateEkf(const EkfModel& model, EkfData& d, double t, const Eigen::Vector3d& gyro_I,
                  const Eigen::Vector3d& accel_I) {
  const Eigen::Matrix3d& R_BI = model.imu.R_BX;
  const Eigen::Vector3d w_B = R_BI * (gyro_I - d.b_g);
  d.w_B = w_B;
  const double T = t - d.time;
  if (!(T > 0)) return;
  const Eigen::Vector3d a_B = R_BI * (accel_I - d.b_a);
  const Eigen::Matrix3d R = d.q.toRotationMatrix();
  const Eigen::Quaterniond dq = ExpQ(w_B * T);
  const Eigen::Quaterniond q_mid = d.q * ExpQ(0.5 * w_B * T);
  const Eigen::Vector3d v_old = d.v;
  d.v += T * (q_mid.toRotationMatrix() * a_B + model.g_W);
  d.p += 0.5 * T * (v_old + d.v);
  d.q = (d.q * dq).normalized();
  d.time = t;

  // P ← F P Fᵀ + Q, F = I + sparse blocks (ekf.h), done block-wise on the nonzero columns.
  EkfMatrix F = EkfMatrix::Identity();
  F.block<3, 3>(kP, kV).diagonal().setConstant(T);
  F.block<3, 3>(kV, kTheta) = -T * R * Skew(a_B);
  F.block<3, 3>(kV, kBa) = -T * R * R_BI;
  F.block<3, 3>(kTheta, kTheta) = dq.toRotationMatrix().transpose();
  F.block<3, 3>(kTheta, kBg) = -T * R_BI;
  const EkfMatrix FP = F * d.P;
  d.P.noalias() = FP * F.transpose();
  const double qv = model.accel.white_noise * model.accel.white_noise * T;
  const double qt = model.gyro.white_noise * model.gyro.white_noise * T;
  const double qbg = model.gyro.bias_random_walk * model.gyro.bias_random_walk * T;
  const double qba = model.accel.bias_random_walk * model.accel.bias_random_walk * T;
  for (int i = 0; i < 3; ++i) {
    d.P(kV + i, kV + i) += qv;
    d.P(kTheta + i, kTheta + i) += qt;
    d.P(kBg + i, kBg + i) += qbg;
    d.P(kBa + i, kBa + i) += qba;
  }
  d.P = 0.5 * (d.P + d.P.transpose()).eval();
  ++d.propagations;
}

double PredictEkfRange(const EkfModel& model, const EkfData& d, EkfRow* H) {
  const Eigen::Matrix3d R = d.q.toRotationMatrix();
  const Eigen::Vector3d l = model.rangefinder.p_BX_B - model.imu.p_BX_B;
  const Eigen::Vector3d b = model.rangefinder.R_BX.col(2);  // boresight in B
  const double c = (R * b).z();
  if (c < model.min_boresight_cos) return std::numeric_limits<double>::quiet_NaN();
  const double h = -(d.p + R * l).z() - model.ground_height;
  if (H) {
    H->setZero();
    const Eigen::RowVector3d ez = Eigen::RowVector3d::UnitZ();
    H->block<1, 3>(0, kP) = -ez / c;
    H->block<1, 3>(0, kTheta) = (ez * R * Skew(l)) / c + h * (ez * R * Skew(b)) / (c * c);
  }
  return h / c;
}

Eigen::Vector2d PredictEkfCamera(const EkfModel& model, const EkfData& d, EkfRows2* H) {
  const Eigen::Matrix3d R = d.q.toRotationMatrix();
  const Eigen::Matrix3d R_KB = model.camera.R_BX.transpose();
  const Eigen::Vector3d l = model.camera.p_BX_B - model.imu.p_BX_B;
  const Eigen::Vector3d v_B = R.transpose() * d.v;
  if (H) {
    H->setZero();
    H->block<2, 3>(0, kV) = (R_KB * R.transpose()).topRows<2>();
    H->block<2, 3>(0, kTheta) = (R_KB * Skew(v_B)).topRows<2>();
    H->block<2, 3>(0, kBg) = (R_KB * Skew(l) * model.imu.R_BX).topRows<2>();
  }
  return (R_KB * (v_B + d.w_B.cross(l))).head<2>();
}

Eigen::Vector2d PredictEkfLeveling(const EkfModel& model, const EkfData& d, EkfRows2* H) {
  const Eigen::Matrix3d R = d.q.toRotationMatrix();
  const Eigen::Matrix3d R_LB = model.inclinometer.R_BX.transpose();
  const Eigen::Vector3d g_B = R.transpose() * model.g_W;
  const Eigen::Vector3d f_L = -R_LB * g_B;
  Eigen::Matrix<double, 2, 3> J;
  const Eigen::Vector2d z = Leveling(f_L, &J);
  if (H) {
    H->setZero();
    H->block<2, 3>(0, kTheta) = J * (-R_LB * Skew(g_B));
  }
  return z;
}

bool UpdateEkfRange(const EkfModel& model, EkfData& d, double range) {
  EkfRow H;
  const double r_hat = PredictEkfRange(model, d, &H);
  if (std::isnan(r_hat)) return false;
  Eigen::Matrix<double, 1, 1> nu, Rm;
  nu(0) = range - r_hat;
  Rm(0) = model.range_noise * model.range_noise + std::pow(model.range_noise_fraction * range, 2);
  d.range.innovation = Eigen::Vector2d(nu(0), 0);
  d.range.Add(Update<1>(d, nu, H, Rm));
  return true;
}

bool UpdateEkfCamera(const EkfModel& model, EkfData& d, const Eigen::Vector2d& velocity_K,
                     double depth, int features, double stamp_interval) {
  if (!(stamp_interval > 0) || features < 1 || !(depth > 0)) return false;
  EkfRows2 H;
  const Eigen::Vector2d y = PredictEkfCamera(model, d, &H);
  const double sigma = std::sqrt(2.0) * model.camera_pixel_noise * depth /
                       (model.camera_focal_length * std::sqrt(static_cast<double>(features))) /
                       stamp_interval;
  const Eigen::Vector2d nu = velocity_K - y;
  const Eigen::Matrix2d Rm = Eigen::Matrix2d::Identity() * sigma * sigma;
  d.camera.innovation = nu;
  d.camera.Add(Update<2>(d, nu, H, Rm));
  return true;
}

bool UpdateEkfLeveling(const EkfModel& model, EkfData& d, const Eigen::Vector2d& roll_pitch_L) {
  EkfRows2 H;
  const Eigen::Vector2d z_hat = PredictEkfLeveling(model, d, &H);
  Eigen::Vector2d nu = roll_pitch_L - z_hat;
  nu[0] = WrapAngle(nu[0]);
  const double var = model.inclinometer_noise * model.inclinometer_noise +
                     model.inclinometer_resolution * model.inclinometer_resolution / 12;
  const Eigen::Matrix2d Rm = Eigen::Matrix2d::Identity() * var;
  d.inclinometer.innovation = nu;
  d.inclinometer.Add(Update<2>(d, nu, H, Rm));
  return true;
}

void CalcEkfEstimate(const EkfModel& model, const EkfData& d, EstimatedState* est) {
  const Eigen::Matrix3d R = d.q.toRotationMatrix();
  const Eigen::Vector3d& l = model.imu.p_BX_B;
  est->p_WB_W = d.p - R * l;
  est->v_WB_W = d.v - R * d.w_B.cross(l);
  est->q_WB = d.q;
  est->w_WB_B = d.w_B;
  est->height_agl = -est->p_WB_W.z() - model.ground_height - model.gear_height;
  est->vertical_speed_up = -est->v_WB_W.z();
}

EkfVector CalcEkfErrorState(const EkfModel& model, const EkfData& d, const EkfTruth& truth) {
  const Eigen::Matrix3d R = truth.q_WB.toRotationMatrix();
  const Eigen::Vector3d& l = model.imu.p_BX_B;
  EkfVector e;
  e.segment<3>(kP) = truth.p_WB_W + R * l - d.p;
  e.segment<3>(kV) = truth.v_WB_W + R * truth.w_WB_B.cross(l) - d.v;
  e.segment<3>(kTheta) = LogQ(d.q.conjugate() * truth.q_WB);
  e.segment<3>(kBg) = truth.gyro_bias_I - d.b_g;
  e.segment<3>(kBa) = truth.accel_bias_I - d.b_a;
  return e;
}

double CalcNees(const EkfData& d, const EkfVector& error) {
  const Eigen::LDLT<EkfMatrix> ldlt(d.P);
  return error.dot(ldlt.solve(error));
}

}  // namespace rotorsweep::gnc
