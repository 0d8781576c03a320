// Rotor blade-element model (blade-resolved and azimuth-averaged), one rotor.
//
// Frames (docs/notation.md): S is the non-rotating shaft frame, z_S along the shaft pointing down,
// thrust along -z_S; azimuth psi = 0 along x_S. Write u = -z_S ("up"). A rotor spins with angular
// velocity Omega * s * u relative to S, s = spin_sign = +1 for counter-clockwise seen from above
// (d = -z_S), -1 for clockwise. Blade k is at psi_k = psi + 2 pi k / N_b; its span direction is
//   e_r = (cos psi_k, -s sin psi_k, 0)_S,   its direction of motion e_t = (-sin psi_k, -s cos psi_k, 0)_S.
// A flap angle beta (up positive, hinge at hinge_offset e on the span) tilts the span to
// e_r' = cos(beta) e_r + sin(beta) u and the normal to n' = -sin(beta) e_r + cos(beta) u.
//
// Per element (quarter chord at radius r, physics.md section 1; Johnson, Rotorcraft Aeromechanics,
// 2013, ch. 9): with v the element's velocity relative to the air (hub velocity v_AS_S, body rate
// w_WS_S and rotor rotation, flap rate) and v_i the induced + interference velocity (along +z_S):
//   U_T = v . e_t,   U_P = v_i cos(beta) + v . n',   U_R = -v_i sin(beta) - v . e_r'
//   (sweep Lambda rotates (U_T, U_R) by Lambda in the blade plane, aft sweep positive)
//   phi = atan2(U_P, U_T),  alpha = theta - phi,  theta = theta0 + twist(r) + theta1c cos psi_k + theta1s sin psi_k
//   U = sqrt(U_T^2 + U_P^2)  (yawed flow: U_R dropped),  M = U / a
//   dL = 1/2 rho U^2 c C_l(alpha, M) F dr,  dD = 1/2 rho U^2 c C_d dr    (F: tip loss, on lift only)
//   normal force (along n')       F_n = dL cos phi - dD sin phi
//   in-plane force (along -e_t)   F_t = dL sin phi + dD cos phi
//   radial drag (along e_r')      F_r = dD U_R / U                          (Johnson's radial drag)
// Induced inflow over the disk in the shaft azimuth (harmonics rotated from rotor wind axes by
// ShaftHarmonicsFromWind in inflow.h), non-dimensional by Omega_ref R, Omega_ref = max(Omega, omega_floor):
//   v_i(r, psi) = k_GE Omega_ref R (lambda0 + (r/R)(lambda_s sin psi + lambda_c cos psi)) + v_int [r < r_int]
// Outputs: force and moment on the hub about the hub centre, in S; thrust T = -F.z_S; shaft torque
// Q = -M.(s u) (positive opposing rotation); P_shaft = Q Omega; P_induced = sum F_n v_i; P_profile =
// sum dD U + radial drag power; C_T = T / (rho A (Omega_ref R)^2); first harmonics of the thrust
// moment in the shaft azimuth for the inflow model:
//   C_M^S = sum dT r cos psi / (rho A (Omega_ref R)^2 R)   (= pitch moment about y_S from thrust)
//   C_L^S = sum dT r sin psi / (rho A (Omega_ref R)^2 R)   (= s * roll moment about x_S from thrust)
// Flap-hinge moment per blade: sum (r - e) F_n (positive lifting the blade).
// Tip loss: none | Prandtl F = (2/pi) acos(exp(-f)), f = (N_b/2)(1 - r/R)/((r/R) max(|phi|, 0.01))
// | tip factor B (no lift outboard of B R; partial elements weighted by their inboard fraction).
//
// Nothing per evaluation allocates or throws. Construction (RotorAeroModel) throws
// std::invalid_argument listing every invalid field.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/aero/airfoil_table.h"
#include "core/math/constants.h"

namespace rotorsweep::aero {

namespace detail {
/// atan2 by an odd minimax polynomial on [0, 1] and octant reduction; |error| < 1e-5 rad
/// (checked against std::atan2 in tests); several times cheaper than libm's atan2.
inline double FastAtan2(double y, double x) {
  // Written without early returns or if-statements (selects only) so that the element loop
  // vectorises; same values as the branchy form (FastAtan2(0, 0) = 0).
  using rotorsweep::math::kPi;
  const double aax = x < 0 ? -x : x, ay = y < 0 ? -y : y;
  const bool steep = ay > aax;
  const double mx = aax > ay ? aax : ay, mn = aax > ay ? ay : aax;
  const double a = mn / (mx == 0 ? 1.0 : mx);
  const double s = a * a;
  double r = ((((((-0.01172120 * s + 0.05265332) * s - 0.11643287) * s + 0.19354346) * s - 0.33262347) * s +
               0.99997726) * a);
  r = steep ? kPi / 2 - r : r;
  r = x < 0 ? kPi - r : r;
  r = y < 0 ? -r : r;
  return mx == 0 ? 0.0 : r;
}
}  // namespace detail

enum class TipLossKind { kNone, kPrandtl, kTipFactor };

/// Prandtl's tip-loss factor F = (2/pi) acos(exp(-f)) for f >= 0, from a table in sqrt(f)
/// (|error| < 2e-6; 1 for f >= 12). The blade-element loop uses the same table.
double PrandtlTipLossFactor(double f);

/// One blade element: quarter-chord radius r (m), width dr (m), chord (m), twist (rad, added to
/// the collective), sweep (rad, aft positive), index into RotorAeroParams::airfoils.
struct BladeElementSpec {
  double r = 0;
  double dr = 0;
  double chord = 0;
  double twist = 0;
  double sweep = 0;
  int airfoil = 0;
};

/// Blade planform table: stations r/R, c/R, twist (rad, relative to any datum: added to collective).
struct BladeGeometryTable {
  std::vector<double> r_over_R;
  std::vector<double> c_over_R;
  std::vector<double> twist;
};

/// Reads a CSV with header columns r_over_R,c_over_R,twist_deg (others ignored; '#' comments),
/// e.g. /work/shared/reference/data/ingenuity_blade_geometry.csv. Throws std::runtime_error
/// naming file and line (missing column, non-finite, non-increasing r_over_R).
BladeGeometryTable LoadBladeGeometryCsv(const std::string& path);
/// Same from text in memory; `source_name` stands for the file name in messages.
BladeGeometryTable BladeGeometryFromCsvText(const std::string& text, const std::string& source_name);

enum class ElementSpacing {
  kUniform,    ///< equal widths dr
  kEqualArea,  ///< equal annulus areas (boundaries uniform in r^2): more elements outboard
  kCosine,     ///< boundaries r_0 + (R - r_0)(1 - cos(pi i/N))/2: clustered at root and tip
};

/// Makes n elements between root_cutout (m) and radius (m); element radius at the midpoint of its
/// segment; chord and twist linearly interpolated in the table (clamped to its end values outside
/// its r/R range). Throws std::invalid_argument.
std::vector<BladeElementSpec> MakeBladeElements(const BladeGeometryTable& geometry, double radius, int n,
                                                ElementSpacing spacing, double root_cutout, int airfoil = 0);

/// Everything that defines one rotor aerodynamically (plain struct; validated by RotorAeroModel).
struct RotorAeroParams {
  double radius = 0;        ///< m, tip radius R
  int n_blades = 2;         ///< N_b >= 1
  int spin_sign = +1;       ///< +1 ccw seen from above (spin vector -z_S), -1 cw
  double root_cutout = 0;   ///< m; every element must lie outboard (r - dr/2 >= root_cutout)
  double hinge_offset = 0;  ///< m; flap hinge radius (used only with flap angles)
  TipLossKind tip_loss = TipLossKind::kNone;
  double tip_factor = 0.97;  ///< B for kTipFactor, in (0, 1]
  std::vector<BladeElementSpec> elements;
  std::vector<std::shared_ptr<const AirfoilTable>> airfoils;  ///< indexed by BladeElementSpec::airfoil
  int azimuth_stations = 4;   ///< M for CalcAzimuthAveraged, >= 1; 4: within 0.5 % of M = 360 up to mu ~ 0.19
  double omega_floor = 1.0;   ///< rad/s; Omega_ref = max(Omega, omega_floor) in non-dimensional quantities
  /// Empty vector when valid, else one message per broken rule ("rotor.radius = -1: must be > 0").
  std::vector<std::string> Validate() const;
};

/// Immutable rotor model with per-element constants precomputed. Throws std::invalid_argument.
class RotorAeroModel {
 public:
  explicit RotorAeroModel(RotorAeroParams params);
  const RotorAeroParams& params() const { return params_; }
  double radius() const { return params_.radius; }
  int n_blades() const { return params_.n_blades; }
  int n_elements() const { return static_cast<int>(params_.elements.size()); }
  double disk_area() const { return area_; }
  /// Geometric solidity sigma = N_b sum(c dr) / (pi R^2) over the elements.
  double solidity() const { return solidity_; }
  /// Thrust-weighted solidity sigma_T = 3 N_b sum(c r^2 dr) / (pi R^4).
  double thrust_weighted_solidity() const { return solidity_t_; }

  /// The per-element constants as parallel arrays (the element loop's layout): radius r, r / R,
  /// width dr, the distance r - e from the flap hinge, twist, sweep, c dr / 2, the tip-loss lift
  /// factor and Prandtl coefficient, chord and airfoil table.
  struct ElementArrays {
    std::vector<double> r, r_bar, dr, r_minus_e, twist, cos_sweep, sin_sweep, half_c_dr, lift_factor, tip_f_coef, chord;
    std::vector<const AirfoilTable*> table;
  };
  const ElementArrays& element_arrays() const { return arr_; }
  const std::vector<double>& station_cos() const { return st_cos_; }
  const std::vector<double>& station_sin() const { return st_sin_; }
  bool any_sweep() const { return any_sweep_; }
  /// True when every element uses the same airfoil table.
  bool single_airfoil() const { return single_airfoil_; }

 private:
  RotorAeroParams params_;
  ElementArrays arr_;
  std::vector<double> st_cos_, st_sin_;
  double area_ = 0, solidity_ = 0, solidity_t_ = 0;
  bool any_sweep_ = false;
  bool single_airfoil_ = true;
};

/// Momentum area fraction a_in of the region inside a wake boundary at r_int (m), consistent with
/// the elements: the boundary lies between the last element with r < r_int and the next one
/// (at r_int itself when no element is inside; a_in = 1 when all are), a_in = (boundary / R)^2.
double InnerRegionAreaFraction(const RotorAeroModel& model, double r_int);

/// Inputs of one rotor evaluation (fill in one place per derivative evaluation).
struct RotorAeroInputs {
  Eigen::Vector3d v_AS_S = Eigen::Vector3d::Zero();  ///< m/s, velocity of the hub centre relative to the air, in S
  Eigen::Vector3d w_WS_S = Eigen::Vector3d::Zero();  ///< rad/s, angular velocity of S (body rates), in S
  double omega = 0;    ///< rad/s, rotor speed >= 0
  double psi = 0;      ///< rad, azimuth of blade 0 (blade-resolved only)
  double theta0 = 0;   ///< rad, collective (pitch where twist = 0)
  double theta1c = 0;  ///< rad, cyclic: theta += theta1c cos psi_k + theta1s sin psi_k (shaft azimuth)
  double theta1s = 0;
  double lambda0 = 0;   ///< uniform induced inflow, by Omega_ref R (inflow state, OGE)
  double lambda_s = 0;  ///< sine harmonic in the SHAFT azimuth (see ShaftHarmonicsFromWind)
  double lambda_c = 0;  ///< cosine harmonic in the SHAFT azimuth
  double ground_effect_factor = 1;    ///< k_GE multiplying the induced inflow (CalcGroundEffectFactor)
  double interference_velocity = 0;   ///< m/s along +z_S, added for r < interference_radius (a wake)
  double interference_radius = 0;     ///< m
  /// Own uniform inflow inside interference_radius (the inner region of a rotor in another's wake,
  /// by Omega_ref R, OGE); NaN: lambda0 everywhere.
  double lambda0_inner = std::numeric_limits<double>::quiet_NaN();
  double uniform_interference_velocity = 0;  ///< m/s along +z_S over the whole disk (upstream influence)
  double density = 0;                 ///< kg/m^3
  double speed_of_sound = 340;        ///< m/s
  double viscosity = 0;               ///< Pa s, dynamic (0: the Reynolds number is not monitored)
  bool monitor_validity = true;       ///< count this evaluation in RotorAeroData::validity
  std::span<const double> flap_angle;  ///< rad per blade (size n_blades) or empty: rigid
  std::span<const double> flap_rate;   ///< rad/s per blade or empty
};

/// Loads on the hub, about the hub centre, in S.
struct RotorAeroLoads {
  Eigen::Vector3d force_S = Eigen::Vector3d::Zero();   ///< N
  Eigen::Vector3d moment_S = Eigen::Vector3d::Zero();  ///< N m about the hub centre
  double thrust = 0;         ///< N, -force_S.z
  double torque = 0;         ///< N m, positive opposing rotation
  double power_shaft = 0;    ///< W, torque * Omega
  double power_induced = 0;  ///< W, sum F_n v_i (interference included)
  double power_profile = 0;  ///< W, drag power
  double C_T = 0;            ///< T / (rho A (Omega_ref R)^2)
  double C_T_inner = 0;      ///< the same for the elements inside interference_radius only
  double C_L_S = 0;          ///< sine thrust-moment harmonic, shaft azimuth (see header)
  double C_M_S = 0;          ///< cosine thrust-moment harmonic, shaft azimuth
};

/// Model-validity monitors: element evaluations since the last Reset, and how many of them lay
/// outside the airfoil data (AirfoilValidity): alpha outside the measured range, past the stall
/// angles (post-stall extension), Mach or Reynolds number outside the data's range.
struct AirfoilValidityCounts {
  std::int64_t evaluations = 0, alpha_outside = 0, stall = 0, mach_outside = 0, reynolds_outside = 0;
  void Reset() { *this = AirfoilValidityCounts{}; }
  AirfoilValidityCounts& operator+=(const AirfoilValidityCounts& o) {
    evaluations += o.evaluations;
    alpha_outside += o.alpha_outside;
    stall += o.stall;
    mach_outside += o.mach_outside;
    reynolds_outside += o.reynolds_outside;
    return *this;
  }
  AirfoilValidityCounts& operator-=(const AirfoilValidityCounts& o) {
    evaluations -= o.evaluations;
    alpha_outside -= o.alpha_outside;
    stall -= o.stall;
    mach_outside -= o.mach_outside;
    reynolds_outside -= o.reynolds_outside;
    return *this;
  }
};

/// Workspace: outputs of the last evaluation, sized once for the model.
struct RotorAeroData {
  explicit RotorAeroData(const RotorAeroModel& model);
  RotorAeroLoads loads;
  AirfoilValidityCounts validity;  ///< accumulated over the calls with monitor_validity (the caller resets it)
  std::vector<Eigen::Vector3d> blade_force_S;   ///< per blade (blade-resolved) / per-blade mean (averaged)
  std::vector<Eigen::Vector3d> blade_moment_S;  ///< about the hub centre
  std::vector<double> flap_moment;              ///< N m about each blade's flap hinge
  std::vector<double> element_thrust;           ///< N per element of blade 0 (last blade-resolved call)
  std::vector<double> element_work;             ///< scratch of the element loop (not an output)
};

/// Each blade at its actual azimuth psi + 2 pi k / N_b: instantaneous loads.
void CalcBladeResolved(const RotorAeroModel& model, RotorAeroData& data, const RotorAeroInputs& in);

/// Loads averaged over the model's M azimuth stations psi_j = 2 pi j / M (in.psi ignored),
/// each station carrying N_b blades; per-blade outputs are the station means. Flap angle/rate of
/// blade 0 (if given) are used at every station.
void CalcAzimuthAveraged(const RotorAeroModel& model, RotorAeroData& data, const RotorAeroInputs& in);

}  // namespace rotorsweep::aero
