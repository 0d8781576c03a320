#pragma once
// Error-state (multiplicative) extended Kalman filter on the vehicle's sensors: strapdown IMU
// propagation at the IMU rate, rangefinder and camera-velocimetry updates under the ground-plane
// assumption, the inclinometer's leveling before take-off. References: J. Solà, "Quaternion
// kinematics for the error-state Kalman filter", arXiv:1711.02508 (2017), §5 (ESKF with a local,
// body-frame attitude error) and §7 (Joseph form, reset); P. D. Groves, "Principles of GNSS,
// Inertial, and Multisensor Integrated Navigation Systems", 2nd ed. (2013), §5.4 (strapdown in a
// local-level frame), §14.2 (error-state propagation), §3.4 (Joseph form).
//
// Frames (docs/notation.md): W North-East-Down (local level, flat Mars/Earth, constant gravity g_W);
// B the fuselage body; I the IMU case, R (rangefinder), K (camera), L (inclinometer) the other
// sensor cases, each fixed to B by its mount (R_BX, p_BX_B). The filter's point is the IMU case
// origin I: the IMU measures the specific force at I, so no lever-arm compensation is needed in
// the mechanisation; the other sensors' lever arms are taken from I.
//
// Nominal state (SI): p = p_WI_W [m], v = v_WI_W [m/s], q = q_WB (unit, Hamilton), b_g, b_a the
// gyro and accelerometer biases in I [rad/s, m/s²].
// Error state (15, this order): δx = [δp, δv, δθ, δb_g, δb_a] with the true state
//   p = p̂ + δp,  v = v̂ + δv,  q = q̂ ⊗ Exp(δθ) (δθ in B, local),  b = b̂ + δb.
//
// Propagation with one IMU packet (mean rate ω_m and mean specific force f_m over the interval
// T = t_k − t_{k−1}, what an increment-output IMU gives: core/sensors/sensor_common.h):
//   ω_B = R_BI (ω_m − b_g),  a_B = R_BI (f_m − b_a)
//   q ← q ⊗ Exp(ω_B T)
//   v ← v + T (R(q ⊗ Exp(ω_B T / 2)) a_B + g_W)           (attitude at mid-interval)
//   p ← p + T (v_old + v_new) / 2
// (exact for the simulated IMU without noise except the trapezoidal position.) Error state:
//   δx ← F δx + w,   F = I except the blocks  F_pv = I T,  F_vθ = −R [a_B]× T,
//                    F_v,ba = −R R_BI T,  F_θθ = Exp(ω_B T)ᵀ,  F_θ,bg = −R_BI T   (R at the start)
//   Q = diag(0, N_a² T I, N_g² T I, q_g T I, q_a T I)
// with N the white-noise densities (angle / velocity random walk) and the biases modelled as
// random walks with the driving density of the IMU's Gauss–Markov bias, q = 2 σ_gm² / T_c
// (σ_gm from the bias instability, core/sensors/imu.h); the initial bias covariance is
// σ_on² + σ_gm² and the estimate starts at the known fixed turn-on bias.
//   P ← F P Fᵀ + Q
//
// Updates, each z = h(x̂) + ν with H = ∂h/∂δx, S = H P Hᵀ + R, K = P Hᵀ S⁻¹, then
//   δx̂ = K ν,   P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ   (Joseph form),
// injection of δx̂ into the nominal state and the reset P ← G P Gᵀ, G_θθ = I − [δθ̂ / 2]×:
//   rangefinder (slant range r along the boresight u_W = R R_BR e_z, ground plane at height
//     h_g0 above the datum, positive up: the terrain under the start): height of the
//     rangefinder h_R = −(p + R l_R)_z − h_g0, l_R = p_BR − p_BI;  r = h_R / c,  c = (u_W)_z the
//     cosine of the boresight's tilt (i.e. height = r cos(tilt)); fused when c ≥ min_cos;
//     R = σ_r² (σ_r² = noise² + (noise_fraction r)²);
//   camera velocimetry (velocity of the camera over the ground, in K, x and y):
//     z = [R_BKᵀ (Rᵀ v + ω_B × l_K)]_xy,  l_K = p_BK − p_BI,  σ = √2 σ_px Z_0 / (f √N) / Δτ per
//     axis (Z_0 the packet's depth, N its features, Δτ its time-stamp difference);
//   inclinometer (roll and pitch of L from the specific force at rest, f_L = −R_BLᵀ Rᵀ g_W;
//     leveling angles of core/sensors/inclinometer.h), only while the caller says the vehicle
//     stands on the ground; R = (σ² + lsb²/12) I.
// Jacobians (R = R̂ (I + [δθ]×)):  ∂(R l)/∂δθ = −R̂ [l]×,  ∂(Rᵀ v)/∂δθ = [R̂ᵀ v]×.
//
// Initialisation (ResetEkf; the simulator calls it at tick 0, core/sim/stages.h): roll and pitch
// from the inclinometer's reading (level with initial_tilt_sigma when none is given), the heading
// and position given by the caller (the truth plus a draw of P_0 in the simulator, which also
// draws v̂_0: x̂_0 ~ N(x_0, P_0)), v = 0, biases at the known fixed turn-on biases.
// P_0 = diag(σ_p0² I, σ_v0² I, (σ_tilt², σ_tilt², σ_ψ0²), σ_bg0² I, σ_ba0² I).
//
// Estimate (CalcEkfEstimate): the fuselage reference point p_WB = p − R p_BI,
// v_WB = v − R (ω_B × p_BI), ω_B, height above the ground plane −(p_WB)_z − h_g0 − gear_height (the
// landing gear's height, as body.height_agl), vertical speed −(v_WB)_z.
// Consistency figures: NEES = δxᵀ P⁻¹ δx for a given true error (CalcEkfErrorState), and for
// every update NIS = νᵀ S⁻¹ ν, kept per sensor with its count (χ² with 15, 1, 2 and 2 degrees of
// freedom for a consistent filter).
// Limitations: measurements are fused at their arrival against the current state (latency not
// compensated: exact with zero delays); the camera's mean velocity over its frame interval is
// compared with the instantaneous velocity (an error a T_frame / 2); the ground is a level plane
// through the start point (the Flight-56 situation: a slope corrupts height and velocity scale);
// scale factors, misalignment and quantisation are not estimated; no innovation gating.
//
// Nothing here allocates (fixed-size Eigen). ResetEkf throws std::invalid_argument for an invalid
// model (Validate names the field).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/gnc/gnc_types.h"

namespace rotorsweep::gnc {

inline constexpr int kEkfStates = 15;
using EkfVector = Eigen::Matrix<double, kEkfStates, 1>;
using EkfMatrix = Eigen::Matrix<double, kEkfStates, kEkfStates>;

// One sensor's mount on B.
struct EkfMount {
  Eigen::Matrix3d R_BX = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_BX_B = Eigen::Vector3d::Zero();  // m
};

struct EkfImuNoise {
  double white_noise = 0;           // N: rad/s/√Hz or m/s²/√Hz
  double bias_random_walk = 0;      // √q: rad/s/√s or m/s²/√s (q = 2 σ_gm² / T_c)
  double initial_bias_sigma = 0;    // rad/s or m/s²
  Eigen::Vector3d initial_bias = Eigen::Vector3d::Zero();  // the known fixed turn-on bias
};

struct EkfModel {
  EkfMount imu, rangefinder, camera, inclinometer;
  EkfImuNoise gyro, accel;
  Eigen::Vector3d g_W = Eigen::Vector3d(0, 0, 9.80665);  // m/s²
  double ground_height = 0;   // h_g0: the ground plane's height above the datum, positive up, m
  double gear_height = 0;     // m: B origin above the ground plane of the feet
  // Measurement noise the filter assumes (the sensors' own figures in the simulator).
  double range_noise = 0.025, range_noise_fraction = 0;  // m, -
  double min_boresight_cos = 0.5;                        // c below which no range is fused
  double camera_pixel_noise = 0.5, camera_focal_length = 320;  // pixels
  double inclinometer_noise = 1.745e-4, inclinometer_resolution = 0;  // rad
  // Initial uncertainty.
  double initial_position_sigma = 0.05;   // m per axis
  double initial_velocity_sigma = 0.01;   // m/s per axis
  double initial_heading_sigma = 0.0175;  // rad
  double initial_tilt_sigma = 0.087;      // rad, used only without an inclinometer reading

  std::vector<std::string> Validate() const;
};

// Normalised innovation squared of one measurement kind: the last value, their sum and count.
struct EkfNis {
  double last = 0, sum = 0;
  std::int64_t count = 0;
  Eigen::Vector2d innovation = Eigen::Vector2d::Zero();  // last ν (first component for scalars)
  void Add(double nis);
};

struct EkfData {
  bool initialised = false;
  double time = 0;  // s: time of the nominal state (the last IMU packet)
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero(), b_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();  // last bias-corrected rate, rad/s in B
  EkfMatrix P = EkfMatrix::Zero();
  std::int64_t propagations = 0;
  EkfNis range, camera, inclinometer;
};

struct EkfInitialState {
  Eigen::Vector3d p_WI_W = Eigen::Vector3d::Zero();  // m
  double heading = 0;  // rad: yaw of B (ZYX), from North towards East
  bool has_leveling = false;
  Eigen::Vector2d roll_pitch_L = Eigen::Vector2d::Zero();  // inclinometer reading, rad
};

// The true state an error is measured against (for NEES and the logged errors).
struct EkfTruth {
  Eigen::Vector3d p_WB_W = Eigen::Vector3d::Zero(), v_WB_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_WB_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_I = Eigen::Vector3d::Zero(), accel_bias_I = Eigen::Vector3d::Zero();
};

// Validates (throws std::invalid_argument), sets the nominal state and P_0 at time t.
void ResetEkf(const EkfModel& model, EkfData& data, double t, const EkfInitialState& init);

// Propagates to the packet time t with the mean rate gyro_I and specific force accel_I over
// (data.time, t]. A packet not later than data.time only refreshes w_B.
void PropagateEkf(const EkfModel& model, EkfData& data, double t, const Eigen::Vector3d& gyro_I,
                  const Eigen::Vector3d& accel_I);

// Updates; each returns false (and changes nothing) when the geometry does not allow it
// (boresight too far from the vertical, a non-positive time-stamp interval, no features).
bool UpdateEkfRange(const EkfModel& model, EkfData& data, double range);
bool UpdateEkfCamera(const EkfModel& model, EkfData& data, const Eigen::Vector2d& velocity_K,
                     double depth, int features, double stamp_interval);
bool UpdateEkfLeveling(const EkfModel& model, EkfData& data, const Eigen::Vector2d& roll_pitch_L);

// Predicted measurements and their Jacobians H = ∂h/∂δx at the nominal state (what the updates
// use; exposed for tests). PredictEkfRange returns NaN (H untouched) when the boresight's cosine
// is below min_boresight_cos.
using EkfRow = Eigen::Matrix<double, 1, kEkfStates>;
using EkfRows2 = Eigen::Matrix<double, 2, kEkfStates>;
double PredictEkfRange(const EkfModel& model, const EkfData& data, EkfRow* H);
Eigen::Vector2d PredictEkfCamera(const EkfModel& model, const EkfData& data, EkfRows2* H);
Eigen::Vector2d PredictEkfLeveling(const EkfModel& model, const EkfData& data, EkfRows2* H);

// Adds an error-state correction to the nominal state: p += δp, v += δv, q ← q ⊗ Exp(δθ),
// b += δb (the injection of an update, without the covariance reset).
void InjectEkfError(EkfData& data, const EkfVector& dx);

// The estimate the GNC sees (contact and energy_used are left as they are).
void CalcEkfEstimate(const EkfModel& model, const EkfData& data, EstimatedState* estimate);

// δx of the truth against the estimate: [p − p̂, v − v̂, Log(q̂⁻¹ q), b_g − b̂_g, b_a − b̂_a] at I.
EkfVector CalcEkfErrorState(const EkfModel& model, const EkfData& data, const EkfTruth& truth);

// δxᵀ P⁻¹ δx (LDLT of P).
double CalcNees(const EkfData& data, const EkfVector& error);

}  // namespace rotorsweep::gnc
