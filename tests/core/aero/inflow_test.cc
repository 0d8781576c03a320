#include "core/aero/inflow.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>

#include "core/aero/blade_element.h"
#include "tests/core/aero/aero_test_rotors.h"

using namespace rotorsweep::aero;
using namespace rotorsweep::aero::testing;

namespace {
// Wind-axis inflow inputs and shaft-frame BET inflow for one rotor, from the BET loads.
InflowInputs InflowFromLoads(const RotorAeroModel& model, const RotorAeroLoads& L, const RotorWindAxes& ax,
                             double omega) {
  InflowInputs ii;
  ii.mu = ax.mu;
  ii.mu_z = ax.mu_z;
  ii.C_T = L.C_T;
  WindHarmonicsFromShaft(ax, L.C_L_S, L.C_M_S, ii.C_L, ii.C_M);
  ii.omega = omega;
  ii.radius = model.radius();
  return ii;
}

void SetShaftInflow(const RotorWindAxes& ax, const Eigen::Vector3d& lam_w, RotorAeroInputs& in) {
  in.lambda0 = lam_w[0];
  ShaftHarmonicsFromWind(ax, lam_w[1], lam_w[2], in.lambda_s, in.lambda_c);
}

// Integrates the coupled BET (azimuth-averaged) + Pitt-Peters states with RK4.
Eigen::Vector3d IntegrateCoupled(const RotorAeroModel& model, RotorAeroData& data, RotorAeroInputs& in,
                                 const InflowModel& im, Eigen::Vector3d lam, double t_end, double dt) {
  const RotorWindAxes ax = CalcRotorWindAxes(in.v_AS_S, in.omega, model.radius(), model.params().spin_sign);
  auto f = [&](const Eigen::Vector3d& l) {
    SetShaftInflow(ax, l, in);
    CalcAzimuthAveraged(model, data, in);
    return CalcInflowRates(im, l, InflowFromLoads(model, data.loads, ax, in.omega));
  };
  for (double t = 0; t < t_end; t += dt) {
    const Eigen::Vector3d k1 = f(lam), k2 = f(lam + 0.5 * dt * k1), k3 = f(lam + 0.5 * dt * k2), k4 = f(lam + dt * k3);
    lam += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  SetShaftInflow(ax, lam, in);
  CalcAzimuthAveraged(model, data, in);
  return lam;
}
}  // namespace

TEST_CASE("Pitt-Peters hover steady state is momentum theory lambda0 = sqrt(C_T/2)") {
  const InflowModel m;
  InflowInputs in;
  in.C_T = 0.0075;
  in.omega = 266;
  in.radius = 0.605;
  CHECK(SteadyHoverInflow(0.0075) == Approx(std::sqrt(0.00375)));
  CHECK(SteadyHoverInflow(-1) == 0);
  const Eigen::Vector3d lam = CalcSteadyInflow(m, in);
  CHECK(lam[0] == Approx(std::sqrt(0.00375)).epsilon(1e-10));
  CHECK(std::abs(lam[1]) < 1e-14);
  CHECK(std::abs(lam[2]) < 1e-14);
  CHECK(CalcInflowRates(m, lam, in).norm() < 1e-9);
}

TEST_CASE("Pitt-Peters forward-flight steady state is Glauert momentum with the 15pi/32 tan(chi/2) gradient") {
  const InflowModel m;
  InflowInputs in;
  in.C_T = 0.006;
  in.mu = 0.15;
  in.mu_z = 0.01;
  in.omega = 300;
  in.radius = 1;
  const Eigen::Vector3d lam = CalcSteadyInflow(m, in);
  const double l = in.mu_z + lam[0];
  CHECK(lam[0] == Approx(in.C_T / (2 * std::sqrt(in.mu * in.mu + l * l))).epsilon(1e-9));
  const double chi = std::atan2(in.mu, l);
  CHECK(lam[2] == Approx(15 * kPi / 32 * std::tan(chi / 2) * lam[0]).epsilon(1e-9));
  CHECK(lam[2] > 0);  // more inflow at the rear (downwind, psi_w = 0): Coleman/Glauert
  CHECK(CalcInflowRates(m, lam, in).norm() < 1e-8);
}

TEST_CASE("Coupled BET + Pitt-Peters integrated to steady state equals momentum theory (hover and forward flight)") {
  const RotorAeroModel model(IngenuityRotorParams(12));
  RotorAeroData data(model);
  RotorAeroInputs in;
  in.omega = 2537 * 2 * kPi / 60;
  in.density = 0.015;
  in.speed_of_sound = 233.1;
  in.theta0 = 5.3 * kDeg;
  const InflowModel im;
  Eigen::Vector3d lam = IntegrateCoupled(model, data, in, im, Eigen::Vector3d(0.01, 0, 0), 0.25, 2e-4);
  const double T = data.loads.thrust;
  CHECK(lam[0] == Approx(std::sqrt(data.loads.C_T / 2)).epsilon(1e-6));
  CHECK(lam[0] * in.omega * model.radius() == Approx(std::sqrt(T / (2 * in.density * model.disk_area()))).epsilon(1e-6));
  CHECK(T == Approx(3.34).epsilon(0.05));
  // forward flight, oblique wind, cw rotor: steady state satisfies lambda = L(lambda) C in wind axes
  RotorAeroParams p = IngenuityRotorParams(12, -1);
  const RotorAeroModel cw(p);
  RotorAeroData d2(cw);
  in.v_AS_S = Eigen::Vector3d(6.0, -4.0, 0.3);
  lam = IntegrateCoupled(cw, d2, in, im, Eigen::Vector3d(0.05, 0, 0), 0.3, 2e-4);
  const RotorWindAxes ax = CalcRotorWindAxes(in.v_AS_S, in.omega, cw.radius(), -1);
  const InflowInputs ii = InflowFromLoads(cw, d2.loads, ax, in.omega);
  const Eigen::Vector3d steady = CalcInflowMatrices(im, lam, ii).L * Eigen::Vector3d(ii.C_T, ii.C_L, ii.C_M);
  CHECK((steady - lam).norm() < 1e-6 * lam.norm());
  const double l = ii.mu_z + lam[0];
  CHECK(lam[0] == Approx(ii.C_T / (2 * std::sqrt(ii.mu * ii.mu + l * l)) +
                         CalcInflowMatrices(im, lam, ii).L(0, 2) * ii.C_M).epsilon(1e-6));
}

TEST_CASE("lambda0 time constant: M11/(2 lambda0 Omega) at frozen mass flow (physics.md; ~0.017 s for Ingenuity)") {
  const InflowModel m;
  InflowInputs in;
  in.C_T = 0.0075;
  in.omega = 2537 * 2 * kPi / 60;
  in.radius = 0.605;
  const double l0 = SteadyHoverInflow(in.C_T);
  const Eigen::Vector3d lam(l0, 0, 0);
  const InflowMatrices mx = CalcInflowMatrices(m, lam, in);
  const double M11 = 128 / (75 * kPi);
  CHECK(mx.M(0, 0) == Approx(M11));
  // frozen matrices: d(dl0)/dt = -Omega M11^-1 (L^-1)_11 dl0
  const Eigen::Matrix3d A = -in.omega * mx.M.inverse() * mx.L.inverse();
  const double tau_frozen = -1 / A(0, 0);
  CHECK(tau_frozen == Approx(M11 / (2 * l0 * in.omega)).epsilon(1e-9));
  CHECK(tau_frozen == Approx(0.017).epsilon(0.05));
  // the nonlinear model's own linearisation also perturbs V_T = lambda0: rate 4 lambda0 / M11,
  // i.e. the Peters-HaQuang perturbation form 2V/M11 with V = 2 lambda0 (half the frozen tau)
  const double h = 1e-7;
  const double dfdl = (CalcInflowRates(m, lam + Eigen::Vector3d(h, 0, 0), in)[0] -
                       CalcInflowRates(m, lam - Eigen::Vector3d(h, 0, 0), in)[0]) / (2 * h);
  CHECK(-1 / dfdl == Approx(M11 / (4 * l0 * in.omega)).epsilon(1e-5));
  InflowModel old = m;
  old.corrected_m11 = false;
  CHECK(CalcInflowMatrices(old, lam, in).M(0, 0) == Approx(8 / (3 * kPi)));
}

TEST_CASE("Sign test: more lift on the rear (or one side) of the disk puts more steady downwash there") {
  for (int spin : {+1, -1}) {
    for (double wind_dir : {0.0, 2.2}) {
      const RotorAeroModel model(IngenuityRotorParams(12, spin));
      RotorAeroData data(model);
      RotorAeroInputs in;
      in.omega = 266;
      in.density = 0.015;
      in.speed_of_sound = 233.1;
      in.theta0 = 5 * kDeg;
      in.lambda0 = 0.06;
      // a whisper of in-plane wind fixes the wind axes in an arbitrary direction (chi ~ 0)
      in.v_AS_S = 1e-3 * Eigen::Vector3d(std::cos(wind_dir), std::sin(wind_dir), 0);
      const RotorWindAxes ax = CalcRotorWindAxes(in.v_AS_S, in.omega, model.radius(), spin);
      // shaft azimuth of a direction (x, y) in S: cos psi = x, sin psi = -spin y
      struct Case { double x, y; const char* name; };
      for (const Case& c : {Case{-1, 0, "rear"}, Case{0, 1, "right"}, Case{0.6, -0.8, "front-left"}}) {
        INFO("spin " << spin << ", wind dir " << wind_dir << ", more lift at " << c.name);
        const double cpsi = c.x, spsi = -spin * c.y;
        in.theta1c = 2 * kDeg * cpsi;  // more pitch where the blade points to (x, y)
        in.theta1s = 2 * kDeg * spsi;
        in.lambda_s = in.lambda_c = 0;
        CalcAzimuthAveraged(model, data, in);
        InflowInputs ii = InflowFromLoads(model, data.loads, ax, in.omega);
        const Eigen::Vector3d lam = CalcSteadyInflow(InflowModel{}, ii);
        double ls = 0, lc = 0;
        ShaftHarmonicsFromWind(ax, lam[1], lam[2], ls, lc);
        const double down_there = lam[0] + ls * spsi + lc * cpsi;
        const double down_opposite = lam[0] - ls * spsi - lc * cpsi;
        CHECK(down_there > down_opposite);
        CHECK((ls * spsi + lc * cpsi) > 0.9 * std::hypot(ls, lc));  // aligned with the lift excess
        // feeding the harmonics back reduces the moment (inflow opposes the lift excess)
        const double moment_before = data.loads.C_M_S * cpsi + data.loads.C_L_S * spsi;
        in.lambda_s = ls;
        in.lambda_c = lc;
        CalcAzimuthAveraged(model, data, in);
        const double moment_after = data.loads.C_M_S * cpsi + data.loads.C_L_S * spsi;
        CHECK(moment_before > 0);
        CHECK(moment_after < moment_before);
      }
    }
  }
}

TEST_CASE("Cheeseman-Bennett ground effect (ARC R&M 3021): 1.333 at z/R = 0.5, 1.067 at z/R = 1") {
  const GroundEffectModel ge;
  CHECK(1 / CalcGroundEffectFactor(ge, 0.5, 1.0, 0, 0.05) == Approx(4.0 / 3.0).epsilon(1e-12));
  CHECK(1 / CalcGroundEffectFactor(ge, 1.0, 1.0, 0, 0.05) == Approx(1.0666667).epsilon(1e-6));
  CHECK(1 / CalcGroundEffectFactor(ge, 0.6 * 0.5, 0.6, 0, 0.05) == Approx(4.0 / 3.0).epsilon(1e-12));
  // floor at z = R/2: lower heights (and negative) do not diverge
  CHECK(CalcGroundEffectFactor(ge, 0.1, 1.0, 0, 0.05) == Approx(0.75));
  CHECK(CalcGroundEffectFactor(ge, -3, 1.0, 0, 0.05) == Approx(0.75));
  // forward flight: (R/4z)^2 divided by 1 + (mu/lambda)^2
  CHECK(CalcGroundEffectFactor(ge, 0.5, 1.0, 0.05, 0.05) == Approx(1 - 0.25 / 2));
  CHECK(CalcGroundEffectFactor(ge, 20, 1.0, 0, 0.05) > 0.9998);
  GroundEffectModel off;
  off.enabled = false;
  CHECK(CalcGroundEffectFactor(off, 0.5, 1.0, 0, 0.05) == 1);
}

TEST_CASE("Slipstream development and upstream influence of an actuator disk (vortex-cylinder solution)") {
  // downstream, on the axis: kappa = 1 + z / sqrt(1 + z^2); contraction by continuity
  CHECK(WakeVelocityRatio(0) == 1);
  CHECK(WakeVelocityRatio(0.164) == Approx(1 + 0.164 / std::sqrt(1 + 0.164 * 0.164)).epsilon(1e-15));
  CHECK(WakeVelocityRatio(1e6) == Approx(2).epsilon(1e-9));
  CHECK(WakeVelocityRatio(-1) == 1);  // never below the disk value
  // upstream flux mean over an equal disk: quadrature of Maxwell's ring flux here, against an
  // independent evaluation (Biot-Savart velocity of the rings integrated over the disk, scipy
  // quad with elliptic integrals: scripts/validation/actuator_disk_upstream.py)
  const std::pair<double, double> reference[] = {{0.1, 0.784519}, {0.164, 0.697865}, {0.25, 0.605416},
                                                 {0.5, 0.422088}, {1.0, 0.232211}, {2.0, 0.093506}};
  for (const auto& [h, f] : reference) {
    INFO("h/R = " << h);
    CHECK(UpstreamFluxRatio(h) == Approx(f).epsilon(2e-5));
    CHECK(UpstreamFluxRatio(-h) == UpstreamFluxRatio(h));
  }
  CHECK(UpstreamFluxRatio(0) == 1);
  CHECK(UpstreamFluxRatio(1e-6) > 0.9999);
  // the flux mean is below the on-axis value 1 - h / sqrt(1 + h^2) (the field weakens off the axis)
  for (double h : {0.05, 0.164, 0.5, 1.0}) CHECK(UpstreamFluxRatio(h) < 1 - h / std::sqrt(1 + h * h));

  const InterferenceModel down = MakeInterferenceModel(1.0, 0.099, 0.605, std::nan(""));
  CHECK(down.downstream());
  CHECK(down.velocity_ratio == Approx(WakeVelocityRatio(0.099 / 0.605)));
  CHECK(down.contraction == Approx(1 / std::sqrt(down.velocity_ratio)));
  CHECK(down.contraction == Approx(0.928).margin(0.001));  // not the far-wake 0.707 at 0.16 R
  const InterferenceModel up = MakeInterferenceModel(1.0, -0.099, 0.605, std::nan(""));
  CHECK_FALSE(up.downstream());
  CHECK(up.velocity_ratio == Approx(UpstreamFluxRatio(0.099 / 0.605)));
  const InterferenceResult rd = CalcInterference(down, 10, 0.605, 0);
  CHECK(rd.velocity == Approx(10 * down.velocity_ratio));
  CHECK(rd.radius == Approx(0.605 * down.contraction));
  CHECK(rd.uniform_velocity == 0);
  const InterferenceResult ru = CalcInterference(up, 10, 0.605, 0);
  CHECK(ru.velocity == 0);
  CHECK(ru.radius == 0);
  CHECK(ru.uniform_velocity == Approx(10 * up.velocity_ratio));
  CHECK(MakeInterferenceModel(1.0, 0.099, 0.605, 0.8).contraction == 0.8);
}

namespace {
// Momentum theory of the two-region model in hover: the upper rotor (thrust T_u) alone or with the
// lower's upstream influence f v_l (uniform); the lower's inner region a_in inside the upper's
// slipstream (kappa v_u) and an outer region, each carrying thrust in proportion to its area
// (uniform loading). Solved with the model's own steady two-region inflow.
struct CoaxialMomentum {
  double kappa_int = 0;  // induced power / that of the two rotors isolated at the same thrusts
  double v_u = 0, v_in = 0, v_out = 0;
};
CoaxialMomentum SolveCoaxialMomentum(double h_over_R, bool upper_sees_lower, double thrust_ratio) {
  const InflowModel im;
  const double R = 1, omega = 100, vt = omega * R, rhoA = 1.0 * kPi * R * R, T_u = 100, T_l = thrust_ratio * T_u;
  const InterferenceModel wake = MakeInterferenceModel(1, h_over_R * R, R, std::nan(""));
  const InterferenceModel up = MakeInterferenceModel(1, -h_over_R * R, R, std::nan(""));
  const double a_in = std::min(1.0, wake.contraction * wake.contraction);
  double v_u = 0, v_l_mean = 0;
  CoaxialMomentum out;
  for (int it = 0; it < 200; ++it) {
    InflowInputs u;
    u.C_T = T_u / (rhoA * vt * vt);
    u.mu_z = upper_sees_lower ? CalcInterference(up, v_l_mean, R, 0).uniform_velocity / vt : 0;
    u.omega = omega;
    u.radius = R;
    v_u = CalcSteadyInflow(im, u)[0] * vt;
    TwoRegionInflowInputs l;
    l.disk.C_T = T_l / (rhoA * vt * vt);
    l.disk.omega = omega;
    l.disk.radius = R;
    l.C_T_inner = a_in * l.disk.C_T;
    l.inner_area = a_in;
    l.wake_inflow = CalcInterference(wake, v_u, R, 0).velocity / vt;
    const Eigen::Vector2d st = CalcSteadyTwoRegionInflow(im, l);
    out.v_out = st[0] * vt;
    out.v_in = st[1] * vt;
    v_l_mean = a_in * out.v_in + (1 - a_in) * out.v_out;
  }
  out.v_u = v_u;
  const double v_up = upper_sees_lower ? CalcInterference(up, v_l_mean, R, 0).uniform_velocity : 0;
  const double v_w = CalcInterference(wake, v_u, R, 0).velocity;
  const double P = T_u * (v_u + v_up) + a_in * T_l * (v_w + out.v_in) + (1 - a_in) * T_l * out.v_out;
  auto iso = [&](double T) { return std::pow(T, 1.5) / std::sqrt(2 * rhoA); };
  out.kappa_int = P / (iso(T_u) + iso(T_l));
  return out;
}
}  // namespace

TEST_CASE("Coaxial hover in momentum theory: the two-region model's closed forms and limits (Leishman PHA 2006 sec. 3.9: 1.2808, 1.2657, coplanar sqrt 2)") {
  // Far below (fully developed slipstream, 2 v_u inside R/sqrt 2), equal thrust, uniform loading:
  // v_in = (sqrt 2 - 1) v_u, v_out = v_u, kappa_int = 1 + sqrt(2)/4 = 1.3536 (a separate stream
  // tube per region; Leishman's fully mixed lower wake gives 1.2808).
  const CoaxialMomentum far = SolveCoaxialMomentum(1e4, false, 1.0);
  CHECK(far.v_in / far.v_u == Approx(std::sqrt(2.0) - 1).epsilon(1e-6));
  CHECK(far.v_out / far.v_u == Approx(1).epsilon(1e-6));
  CHECK(far.kappa_int == Approx(1 + std::sqrt(2.0) / 4).epsilon(1e-6));
  CHECK(far.kappa_int == Approx(1.2808).epsilon(0.07));
  // Coplanar with the mutual influence: the pair is one disk carrying both thrusts, kappa = sqrt 2.
  const CoaxialMomentum coplanar = SolveCoaxialMomentum(1e-9, true, 1.0);
  CHECK(coplanar.kappa_int == Approx(std::sqrt(2.0)).epsilon(1e-5));
  // Ingenuity's spacing 0.164 R: a clear penalty whichever way the upper rotor is treated, and it
  // grows with the upper's view of the lower.
  const CoaxialMomentum ing = SolveCoaxialMomentum(0.099 / 0.605, false, 1.0);
  const CoaxialMomentum ing_up = SolveCoaxialMomentum(0.099 / 0.605, true, 1.0);
  INFO("Ingenuity spacing: kappa_int " << ing.kappa_int << " (upper isolated), " << ing_up.kappa_int
                                       << " (upper sees the lower)");
  CHECK(ing.kappa_int > 1.25);
  CHECK(ing.kappa_int < 1.36);
  CHECK(ing_up.kappa_int > ing.kappa_int);
  CHECK(ing_up.kappa_int < std::sqrt(2.0));
}

TEST_CASE("Two-region inflow: steady state, rows, and regions without area") {
  const InflowModel im;
  TwoRegionInflowInputs in;
  in.disk.C_T = 0.008;
  in.disk.omega = 280;
  in.disk.radius = 0.605;
  in.C_T_inner = 0.006;
  in.inner_area = 0.8;
  in.wake_inflow = 0.05;
  const Eigen::Vector2d st = CalcSteadyTwoRegionInflow(im, in);
  // momentum per region: C_T,reg = 2 a lambda (lambda + external)
  CHECK(2 * 0.2 * st[0] * st[0] == Approx(0.002).epsilon(1e-9));
  CHECK(2 * 0.8 * st[1] * (st[1] + 0.05) == Approx(0.006).epsilon(1e-9));
  const Eigen::Vector4d r = CalcTwoRegionInflowRates(im, Eigen::Vector4d(st[0], 0, 0, st[1]), in);
  CHECK(r.cwiseAbs().maxCoeff() < 1e-9);
  // more thrust inside: the inner state rises, the outer falls
  in.C_T_inner = 0.007;
  const Eigen::Vector4d r2 = CalcTwoRegionInflowRates(im, Eigen::Vector4d(st[0], 0, 0, st[1]), in);
  CHECK(r2[3] > 0);
  CHECK(r2[0] < 0);
  // a region without area follows the other's equation (no division by zero)
  in.inner_area = 1.0;
  in.C_T_inner = in.disk.C_T;
  const Eigen::Vector2d all_in = CalcSteadyTwoRegionInflow(im, in);
  CHECK(std::isfinite(all_in[0]));
  CHECK(all_in[0] == Approx(all_in[1]));
  CHECK(CalcTwoRegionInflowRates(im, Eigen::Vector4d(0.03, 0, 0, 0.03), in).allFinite());
}

TEST_CASE("Interference fades as the wake is skewed away (geometric overlap of the displaced wake)") {
  CHECK(EqualCircleOverlap(1, 0) == Approx(1));
  CHECK(EqualCircleOverlap(1, 1) == Approx((2 / kPi) * (std::acos(0.5) - 0.5 * std::sqrt(0.75))));
  CHECK(EqualCircleOverlap(1, 2.5) == 0);
  InterferenceModel m = MakeInterferenceModel(1.0, 0.099, 0.605, std::nan(""));  // Ingenuity rotor spacing
  double prev = 1e9;
  for (double chi_deg : {0.0, 20.0, 45.0, 70.0, 80.0, 85.0}) {
    const InterferenceResult r = CalcInterference(m, 10, 0.605, chi_deg * kDeg);
    CHECK(r.velocity < prev + 1e-12);
    prev = r.velocity;
  }
  CHECK(CalcInterference(m, 10, 0.605, 0).velocity == Approx(10 * m.velocity_ratio));
  CHECK(CalcInterference(m, 10, 0.605, 85 * kDeg).velocity < 1.0);
  m.delta = 0.3;
  CHECK(CalcInterference(m, 10, 0.605, 0).velocity == Approx(3 * m.velocity_ratio));
  InterferenceModel bad;
  bad.contraction = 0;
  CHECK(bad.Validate().at(0).find("interference.contraction = 0") != std::string::npos);
}

TEST_CASE("Rotor wind axes: downwind azimuth and harmonics rotation are inverse and consistent") {
  for (int spin : {+1, -1}) {
    const Eigen::Vector3d v(3, -4, 1);  // hub moving +x, -y and down relative to the air
    const RotorWindAxes ax = CalcRotorWindAxes(v, 100, 0.5, spin);
    CHECK(ax.mu == Approx(5.0 / 50));
    CHECK(ax.mu_z == Approx(-1.0 / 50));
    // downwind direction (the air's motion relative to the hub) = -v_inplane / |v|
    CHECK(ax.cos_psi_w == Approx(-0.6));
    CHECK(-spin * ax.sin_psi_w == Approx(0.8));
    double s = 0, c = 0, s2 = 0, c2 = 0;
    ShaftHarmonicsFromWind(ax, 0.3, -0.7, s, c);
    WindHarmonicsFromShaft(ax, s, c, s2, c2);
    CHECK(s2 == Approx(0.3));
    CHECK(c2 == Approx(-0.7));
    // lambda_c = 1 in wind axes is largest at the downwind point
    ShaftHarmonicsFromWind(ax, 0, 1, s, c);
    CHECK(c * ax.cos_psi_w + s * ax.sin_psi_w == Approx(1));
  }
}

TEST_CASE("Inflow rates stay finite at Omega -> 0 and in steep descent (documented floors)") {
  const InflowModel m;
  InflowInputs in;
  in.radius = 0.6;
  in.omega = 0;
  CHECK(CalcInflowRates(m, Eigen::Vector3d::Zero(), in).allFinite());
  in.C_T = 0.5;
  CHECK(CalcInflowRates(m, Eigen::Vector3d::Zero(), in).allFinite());
  in.omega = 266;
  in.C_T = 0.0075;
  in.mu_z = -1.5 * 0.0612;  // descent near the vortex-ring state
  const Eigen::Vector3d r = CalcInflowRates(m, Eigen::Vector3d(0.0612, 0, 0), in);
  CHECK(r.allFinite());
  in.mu = 0.3;
  in.mu_z = -0.5;  // wake blown up through the disk: chi clamped
  CHECK(CalcInflowRates(m, Eigen::Vector3d(0.01, 0.001, 0.002), in).allFinite());
  CHECK(CalcSteadyInflow(m, in).allFinite());
  InflowModel bad;
  bad.omega_floor = 0;
  CHECK(bad.Validate().at(0).find("inflow.omega_floor = 0") != std::string::npos);
}
