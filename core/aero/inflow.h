// Rotor inflow: Pitt-Peters / Peters-HaQuang 3-state dynamic inflow, rotor wind axes, ground
// effect (Cheeseman-Bennett) and rotor-on-rotor interference (fuselage drag: core/aero/fuselage_drag.h).
//
// Dynamic inflow (Pitt & Peters, Vertica 5, 1981; Peters & HaQuang, JAHS 33(4), 1988; physics.md §2).
// Induced inflow over the disk, non-dimensional by Omega_ref R, in rotor WIND axes (psi_w = 0 downwind,
// psi_w increasing in the direction of rotation):
//     lambda_i(r/R, psi_w) = lambda0 + (r/R)(lambda_s sin psi_w + lambda_c cos psi_w)
//     M dlambda/dtau + L^-1 lambda = C,  tau = Omega t,  lambda = (lambda0, lambda_s, lambda_c),  C = (C_T, C_L, C_M)
//     lambda = mu_z + lambda0 (total axial inflow),  V_T = sqrt(mu^2 + lambda^2),
//     V = (mu^2 + lambda (lambda + lambda0)) / V_T,  chi = atan2(mu, lambda)
//     M = diag(128/(75 pi), 16/(45 pi), 16/(45 pi))   (M11 = 8/(3 pi) with corrected_m11 = false)
//     L = [ 1/(2 V_T)                  0                -(15 pi/64) tan(chi/2)/V ]
//         [ 0                          4/((1+cos chi)V)  0                        ]
//         [ (15 pi/64) tan(chi/2)/V_T  0                4 cos chi/((1+cos chi)V)  ]
// Here C_L and C_M are the sine and cosine first harmonics of the thrust moment in the wind azimuth
// (C_M = sum dT r cos psi_w / (rho A (Omega_ref R)^2 R), C_L likewise with sin): with this
// convention-free definition the "natural" sign form above puts more downwash where there is more
// lift (pinned by a sign test) and gives the usual longitudinal gradient lambda_c > 0 (more inflow
// at the rear, downwind) in forward flight.
// Floors (document and keep finite): Omega_ref = max(Omega, omega_floor); chi clamped to [0, chi_max].
// Descent (core/aero/descent.h; descent_model):
//   johnson2005 (default): V_T is the mass-flow parameter of Johnson's induced-velocity model through
//     the vortex-ring, turbulent-wake and windmill-brake states (NASA/TP-2005-213477), moved by a
//     term of the current C_T so that the steady lambda0 is that curve; wherever the curve is
//     momentum theory, V_T is the momentum value above; V = V_T + lambda0 lambda / sqrt(mu^2 + lambda^2) (the expression above with V_T
//     replaced), floored at max(v_floor, vrs_floor |lambda0|) (Johnson's model is a mean-inflow
//     model: the harmonics' mass flow keeps the guard); chi = atan2(mu, |lambda|) (in the turbulent
//     wake and windmill brake states the wake leaves upwards: no skew in axial flow).
//   momentum: the former guard, V and V_T >= max(v_floor, vrs_floor |lambda0|): in descent lambda0
//     stays at its hover value (kept for comparison; not a VRS model).
//
// Ground effect (Cheeseman & Bennett, ARC R&M 3021, 1955): k_GE = 1 - (R/(4z))^2 / (1 + (mu/lambda_i)^2),
// the factor on the induced inflow the blades see (RotorAeroInputs::ground_effect_factor); hover
// T_IGE/T_OGE = 1/k_GE at constant power. z = max(height of this rotor's hub above terrain,
// z_floor_ratio R), z_floor_ratio = 0.5 by default (k_GE >= 0.75: the formula diverges at z = R/4).
//
// Coaxial / rotor-on-rotor interference (docs/physics/aerodynamics.md section 5). A pair (source,
// affected) is placed by the signed axial offset h of the affected disk from the source disk along
// the source's wake (down its shaft): h > 0 downstream (in the source's wake), h < 0 upstream.
// Downstream (e.g. the lower rotor of a coaxial): the source's slipstream at distance h carries the
// on-axis velocity of a uniformly loaded actuator disk (Leishman, Principles of Helicopter
// Aerodynamics, 2nd ed., 2006, sec. 2.14; the same vortex-cylinder solution as below),
//     kappa(h) = v_w / v_source = 1 + (h/R_s) / sqrt(1 + (h/R_s)^2)     (1 at the disk, 2 far below)
// inside the radius that continuity gives, r_c = R_s / sqrt(kappa) (1/sqrt(2) only far below),
//     v_wake = delta * overlap * kappa * v_source   for r < r_c.
// Upstream (e.g. the upper rotor of a coaxial seeing the lower one): the velocity the source induces
// at distance |h| ahead of it, averaged (as a flux) over an equal coaxial disk,
//     f(h) = 1 - (2 / (pi R^2)) int_0^|h| Phi(s) ds,   Phi(s) = R ((2/k - k) K(k) - (2/k) E(k)),
//     k^2 = 4 R^2 / (4 R^2 + s^2)
// (the source's wake as a semi-infinite vortex cylinder; Phi is the flux of one of its rings through
// the coaxial circle, Maxwell's mutual-inductance formula; f(0) = 1, f(0.164) = 0.697), uniform over
// the affected disk: v_up = delta * overlap * f * v_source.
// `overlap` fades either as the source's wake skews away: the area fraction of the wake circle that
// still covers the affected one when displaced by |h| tan(chi_source).
// The lower rotor's own inflow is double-valued (Leishman & Ananthan, JAHS 53(4), 2008, coaxial
// BEMT, in the quasi-steady limit): one uniform state inside r_c, where its blades see v_wake on top
// of it, one outside; each obeys the Pitt-Peters uniform-inflow row with the thrust of its own
// elements over its own area and its own mass flow (CalcTwoRegionInflowRates).
// Nothing here allocates or throws except the Validate()/constructor paths.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/aero/descent.h"

namespace rotorsweep::aero {

struct InflowModel {
  bool corrected_m11 = true;   ///< M11 = 128/(75 pi) (true) or 8/(3 pi) (false)
  double omega_floor = 1.0;    ///< rad/s, Omega_ref = max(Omega, omega_floor)
  double chi_max = 1.5533;     ///< rad (89 deg), wake-skew clamp
  double v_floor = 1e-4;       ///< absolute floor on V and V_T (non-dimensional)
  double vrs_floor = 1.0;      ///< V >= vrs_floor * |lambda0| (and V_T with descent_model momentum)
  DescentModel descent;        ///< induced velocity through descent (Johnson 2005 or the old guard)
  std::vector<std::string> Validate() const;
};

/// Rotor operating point for the inflow model (wind axes).
struct InflowInputs {
  double mu = 0;      ///< in-plane advance ratio |v_inplane| / (Omega_ref R)
  double mu_z = 0;    ///< axial inflow ratio (climb and interference), positive down through the disk
  double C_T = 0;     ///< thrust coefficient
  double C_L = 0;     ///< sine thrust-moment harmonic, WIND azimuth
  double C_M = 0;     ///< cosine thrust-moment harmonic, WIND azimuth
  double omega = 0;   ///< rad/s rotor speed
  double radius = 0;  ///< m
};

/// The matrices of one evaluation (for tests and linearisation).
struct InflowMatrices {
  Eigen::Matrix3d M, L;
  double V_T = 0, V = 0, chi = 0;
};
InflowMatrices CalcInflowMatrices(const InflowModel& model, const Eigen::Vector3d& lambda, const InflowInputs& in);

/// d lambda / dt in physical time (1/s): Omega_ref M^-1 (C - L^-1 lambda).
Eigen::Vector3d CalcInflowRates(const InflowModel& model, const Eigen::Vector3d& lambda, const InflowInputs& in);

/// Steady state L C for fixed C: the fixed point in lambda0 through V_T, V (damped iteration, 200
/// at most; with descent_model johnson2005 a bracketed scalar solve of lambda0 = (L(lambda0) C)_0,
/// whose root in axial flow is lambda_h F(0, mu_z/lambda_h), Johnson's curve).
Eigen::Vector3d CalcSteadyInflow(const InflowModel& model, const InflowInputs& in);

/// Momentum theory hover: lambda0 = sqrt(C_T / 2) (0 for C_T <= 0).
double SteadyHoverInflow(double C_T);

/// Rotor wind axes of one rotor from the hub velocity relative to the air in S.
struct RotorWindAxes {
  double mu = 0;         ///< in-plane advance ratio
  double mu_z = 0;       ///< axial ratio, -v_z / (Omega_ref R) (climb positive)
  double cos_psi_w = 1;  ///< shaft azimuth psi_d of the downwind direction: cos, sin
  double sin_psi_w = 0;
};
/// psi_d is measured like the blade azimuth (psi = 0 on x_S, increasing with rotation, spin_sign
/// s: direction (cos psi, -s sin psi, 0)_S); with no in-plane wind psi_d = 0.
RotorWindAxes CalcRotorWindAxes(const Eigen::Vector3d& v_AS_S, double omega, double radius, int spin_sign,
                                double omega_floor = 1.0);

/// Harmonic pair (sine, cosine) of any first-harmonic quantity: wind azimuth -> shaft azimuth
/// (psi = psi_w + psi_d) and back. Used for lambda_s, lambda_c (wind -> shaft, into the BET) and
/// C_L, C_M (shaft -> wind, into the inflow model).
void ShaftHarmonicsFromWind(const RotorWindAxes& axes, double sin_w, double cos_w, double& sin_s, double& cos_s);
void WindHarmonicsFromShaft(const RotorWindAxes& axes, double sin_s, double cos_s, double& sin_w, double& cos_w);

struct GroundEffectModel {
  bool enabled = true;
  double z_floor_ratio = 0.5;  ///< z >= z_floor_ratio * R
};
/// k_GE in (0, 1]; lambda_i the induced inflow (its magnitude is used; 1 when |lambda_i| ~ 0 and mu = 0
/// is handled as hover).
double CalcGroundEffectFactor(const GroundEffectModel& model, double height, double radius, double mu,
                              double lambda_i);

struct InterferenceModel {
  double delta = 1.0;   ///< fraction of the physical interference that is applied (0: none)
  double offset = 0;    ///< m, signed axial offset of the affected disk along the source's wake (> 0: downstream)
  double velocity_ratio = 1;   ///< kappa(h) downstream, f(h) upstream (MakeInterferenceModel)
  double contraction = 1;      ///< r_c / R_source at the affected disk (downstream; 1 upstream)
  bool downstream() const { return offset > 0; }
  std::vector<std::string> Validate() const;
};
/// The pair's model from its geometry: kappa(h) and r_c by continuity downstream, f(h) upstream.
/// contraction_override in (0, 1] replaces the continuity value of r_c / R_source (NaN: none).
InterferenceModel MakeInterferenceModel(double delta, double offset, double source_radius,
                                        double contraction_override);

/// kappa(z) = 1 + z / sqrt(1 + z^2), z = h / R >= 0: slipstream velocity / velocity at the disk.
double WakeVelocityRatio(double h_over_R);
/// f(h): upstream flux-mean velocity over an equal coaxial disk at |h| / R ahead of an actuator
/// disk, by the velocity at the disk (Gauss-Legendre quadrature of the ring flux; model build only).
double UpstreamFluxRatio(double h_over_R);

struct InterferenceResult {
  double velocity = 0;          ///< m/s along the affected rotor's +z_S, for r < radius (downstream wake)
  double radius = 0;            ///< m, r_c (0 upstream)
  double overlap = 0;           ///< [0, 1]
  double uniform_velocity = 0;  ///< m/s over the whole affected disk (upstream influence)
};
/// source_induced_velocity = the source's own mean induced velocity (m/s, OGE, >= 0 used);
/// chi_source = its wake skew (rad).
InterferenceResult CalcInterference(const InterferenceModel& model, double source_induced_velocity,
                                    double source_radius, double chi_source);

/// Two-region (double-valued) uniform inflow of a rotor partly inside another's wake.
struct TwoRegionInflowInputs {
  InflowInputs disk;            ///< the whole rotor: mu, mu_z (incl. uniform interference), C_T, C_L, C_M, omega, radius
  double C_T_inner = 0;         ///< thrust coefficient of the elements inside the wake boundary
  double inner_area = 0;        ///< area fraction a_in in (0, 1) of the inner region
  double wake_inflow = 0;       ///< v_wake / (Omega_ref R): the source's wake through the inner region
};
/// Rates (1/s) of (lambda_out, lambda_s, lambda_c [wind axes], lambda_in). Each uniform state
/// follows the Pitt-Peters uniform row of its own region: C_T,reg / a_reg in place of C_T and the
/// region's own axial flow (mu_z, plus wake_inflow inside) in the mass flow; the harmonic rows are
/// the whole disk's, with the area-weighted mean of the two uniform states.
Eigen::Vector4d CalcTwoRegionInflowRates(const InflowModel& model, const Eigen::Vector4d& lambda,
                                         const TwoRegionInflowInputs& in);
/// Steady state of CalcTwoRegionInflowRates for fixed loads (hover and axial flight: closed form).
Eigen::Vector2d CalcSteadyTwoRegionInflow(const InflowModel& model, const TwoRegionInflowInputs& in);

/// Area fraction of a circle of radius rc covered by an equal circle displaced by d (lens formula).
double EqualCircleOverlap(double rc, double d);

}  // namespace rotorsweep::aero
