#include "core/aero/blade_element.h"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <vector>

#include "tests/core/aero/aero_test_rotors.h"

using namespace rotorsweep::aero;
using namespace rotorsweep::aero::testing;

namespace {
RotorAeroInputs HoverInputs(double omega, double rho, double a = 1e9) {
  RotorAeroInputs in;
  in.omega = omega;
  in.density = rho;
  in.speed_of_sound = a;
  return in;
}

// Blade-resolved loads averaged over one revolution (n samples).
RotorAeroLoads RevolutionAverage(const RotorAeroModel& model, RotorAeroData& data, RotorAeroInputs in, int n) {
  RotorAeroLoads avg;
  for (int i = 0; i < n; ++i) {
    in.psi = 2 * kPi * i / n;
    CalcBladeResolved(model, data, in);
    avg.force_S += data.loads.force_S / n;
    avg.moment_S += data.loads.moment_S / n;
    avg.thrust += data.loads.thrust / n;
    avg.power_shaft += data.loads.power_shaft / n;
    avg.power_induced += data.loads.power_induced / n;
  }
  return avg;
}
}  // namespace

TEST_CASE("FastAtan2 matches std::atan2 to 1e-5 rad on the whole circle") {
  double max_err = 0;
  for (int i = 0; i < 20000; ++i) {
    const double t = -kPi + 2 * kPi * (i + 0.5) / 20000;
    for (double rad : {1e-3, 1.0, 300.0}) {
      const double y = rad * std::sin(t), x = rad * std::cos(t);
      max_err = std::max(max_err, std::abs(detail::FastAtan2(y, x) - std::atan2(y, x)));
    }
  }
  CHECK(max_err < 1e-5);
  CHECK(detail::FastAtan2(0, 0) == 0);
  CHECK(detail::FastAtan2(0, -1) == Approx(kPi));
}

TEST_CASE("Ideal rotor in hover matches momentum theory (Leishman, Principles of Helicopter Aerodynamics, 2006, 2.x/3.x)") {
  // ideal twist, linear lift, zero drag, 400 elements: inflow uniform; each annulus obeys
  // dT = 4 pi rho r v_i^2 dr; C_T = (sigma a / 4)(theta_tip - lambda); P = T^1.5 / sqrt(2 rho A).
  const double theta_tip = 0.08;
  const RotorAeroModel model(IdealRotorParams(theta_tip));
  RotorAeroData data(model);
  RotorAeroInputs in = HoverInputs(100.0, 1.2);
  SolveHoverInflow(model, data, in);
  const double R = model.radius(), A = model.disk_area(), rho = in.density;
  const double T = data.loads.thrust, vi = in.lambda0 * in.omega * R;
  const double v_mt = std::sqrt(T / (2 * rho * A));
  const double P_mt = std::pow(T, 1.5) / std::sqrt(2 * rho * A);
  REQUIRE(T > 0);
  // induced velocity and power vs momentum theory: with zero drag and uniform inflow the element
  // identity F_t U_T = F_n U_P makes Q Omega = T v_i exact; measured 2e-12 (required 1e-6)
  CHECK(vi == Approx(v_mt).epsilon(1e-6));
  CHECK(data.loads.power_shaft == Approx(P_mt).epsilon(1e-6));
  CHECK(data.loads.power_induced == Approx(P_mt).epsilon(1e-6));
  CHECK(data.loads.power_profile == Approx(0).margin(1e-12));
  // blade-element theory closed form for ideal twist (small angles), within 2 %
  // full-span solidity 4 c / (pi R); the span starts at the 0.05 R root cutout
  const double sigma = 4 * 0.05 / kPi, lambda = in.lambda0;
  CHECK(data.loads.C_T == Approx(sigma * 2 * kPi / 4 * (theta_tip - lambda) * (1 - 0.05 * 0.05)).epsilon(0.02));
  // local momentum per annulus, r/R > 0.3, within 2 % (small-angle inflow angle assumed by the
  // ideal-twist solution departs from atan(lambda/r) inboard)
  CalcBladeResolved(model, data, in);
  const auto& el = model.element_arrays();
  double worst = 0;
  for (size_t i = 0; i < el.r.size(); ++i) {
    if (el.r_bar[i] < 0.3) continue;
    const double dT = model.n_blades() * data.element_thrust[i];
    const double dT_mt = 4 * kPi * rho * el.r[i] * vi * vi * el.dr[i];
    worst = std::max(worst, std::abs(dT / dT_mt - 1));
  }
  INFO("worst annulus deviation " << worst);
  CHECK(worst < 0.02);
}

TEST_CASE("Thrust scales with rho Omega^2 at fixed collective and inflow ratio (BET similarity)") {
  const RotorAeroModel model(IdealRotorParams(0.1, 60));
  RotorAeroData data(model);
  RotorAeroInputs in = HoverInputs(80.0, 1.0);
  in.theta0 = 0.02;
  in.lambda0 = 0.04;
  CalcBladeResolved(model, data, in);
  const double T0 = data.loads.thrust, Q0 = data.loads.torque;
  in.density = 2.0;
  CalcBladeResolved(model, data, in);
  CHECK(data.loads.thrust == Approx(2 * T0).epsilon(1e-12));
  in.density = 1.0;
  in.omega = 120.0;
  CalcBladeResolved(model, data, in);
  CHECK(data.loads.thrust == Approx(T0 * 1.5 * 1.5).epsilon(1e-12));
  CHECK(data.loads.torque == Approx(Q0 * 1.5 * 1.5).epsilon(1e-12));
  CHECK(data.loads.C_T == Approx(T0 / (1.0 * model.disk_area() * std::pow(80.0 * model.radius(), 2))).epsilon(1e-12));
}

TEST_CASE("Ingenuity-class rotor hover sanity (ingenuity.md: C_T/sigma ~ 0.1, v_i ~ 9.8 m/s per isolated rotor)") {
  const RotorAeroModel model(IngenuityRotorParams(12));
  RotorAeroData data(model);
  RotorAeroInputs in = HoverInputs(2537 * 2 * kPi / 60, 0.015, 233.1);
  const double theta0 = CollectiveForHoverThrust(model, data, in, 3.34);
  const double vi = in.lambda0 * in.omega * model.radius();
  const double sigma_t = model.thrust_weighted_solidity();
  INFO("theta0 = " << theta0 / kDeg << " deg, theta_0.75 = " << (theta0 / kDeg + 4.13) << " deg, C_T = "
                   << data.loads.C_T << ", sigma_T = " << sigma_t << ", C_T/sigma = " << data.loads.C_T / sigma_t
                   << ", v_i = " << vi << " m/s, P = " << data.loads.power_shaft << " W (induced "
                   << data.loads.power_induced << ", profile " << data.loads.power_profile << ")");
  CHECK(data.loads.thrust == Approx(3.34).epsilon(1e-6));
  CHECK(sigma_t == Approx(0.0739).epsilon(0.05));        // NASA TM: 0.0739 per rotor
  CHECK(data.loads.C_T == Approx(0.0075).epsilon(0.05));  // ingenuity.md derived check
  CHECK(data.loads.C_T / sigma_t == Approx(0.10).epsilon(0.1));
  // one isolated rotor carrying 3.34 N: momentum v_i = sqrt(T / (2 rho A)) = 9.84 m/s (13.9 m/s for
  // one disk carrying 6.68 N); Prandtl tip loss and non-uniform loading keep it within 5 %
  CHECK(vi == Approx(std::sqrt(3.34 / (2 * 0.015 * model.disk_area()))).epsilon(0.05));
  CHECK(data.loads.power_shaft > 60);
  CHECK(data.loads.power_shaft < 200);
  CHECK(theta0 + 4.13 * kDeg > 4 * kDeg);
  CHECK(theta0 + 4.13 * kDeg < 16 * kDeg);
  CHECK(data.loads.torque > 0);
}

TEST_CASE("Blade-resolved and azimuth-averaged agree: hover within 2 %, forward flight revolution mean") {
  const RotorAeroModel model(IngenuityRotorParams(12));
  RotorAeroData data(model);
  RotorAeroInputs in = HoverInputs(2537 * 2 * kPi / 60, 0.015, 233.1);
  CollectiveForHoverThrust(model, data, in, 3.34);
  const RotorAeroLoads avg = data.loads;
  const RotorAeroLoads res = RevolutionAverage(model, data, in, 36);
  CHECK(res.thrust == Approx(avg.thrust).epsilon(0.02));
  CHECK(res.power_shaft == Approx(avg.power_shaft).epsilon(0.02));
  // forward flight with cyclic and inflow harmonics: the revolution mean of the blade-resolved
  // loads equals the azimuth average with many stations
  in.v_AS_S = Eigen::Vector3d(8.0, 3.0, -0.5);
  in.theta1c = -2 * kDeg;
  in.theta1s = 1 * kDeg;
  in.lambda_c = 0.01;
  in.lambda_s = -0.004;
  RotorAeroParams p = model.params();
  p.azimuth_stations = 72;
  const RotorAeroModel fine(p);
  RotorAeroData fdata(fine);
  CalcAzimuthAveraged(fine, fdata, in);
  const RotorAeroLoads rev = RevolutionAverage(model, data, in, 720);
  CHECK(rev.thrust == Approx(fdata.loads.thrust).epsilon(1e-3));
  CHECK(rev.power_shaft == Approx(fdata.loads.power_shaft).epsilon(1e-3));
  CHECK((rev.moment_S - fdata.loads.moment_S).norm() < 2e-3 * fdata.loads.thrust * model.radius());
  CHECK((rev.force_S - fdata.loads.force_S).norm() < 2e-3 * fdata.loads.thrust);
  // the default station count (4) stays within 0.5 % on thrust, power and hub moment here
  CHECK(model.params().azimuth_stations == 4);
  CalcAzimuthAveraged(model, data, in);
  CHECK(data.loads.thrust == Approx(fdata.loads.thrust).epsilon(0.005));
  CHECK(data.loads.power_shaft == Approx(fdata.loads.power_shaft).epsilon(0.005));
  CHECK((data.loads.moment_S - fdata.loads.moment_S).norm() < 0.005 * fdata.loads.thrust * model.radius());
}

TEST_CASE("Forward flight: the advancing side lifts the rotor into a roll towards the retreating side (sign test)") {
  for (int spin : {+1, -1}) {
    const RotorAeroModel model(IngenuityRotorParams(12, spin));
    RotorAeroData data(model);
    RotorAeroInputs in = HoverInputs(2537 * 2 * kPi / 60, 0.015, 233.1);
    CollectiveForHoverThrust(model, data, in, 3.34);
    in.v_AS_S = Eigen::Vector3d(10.0, 0, 0);  // flying along +x_S, rigid blades, no cyclic
    CalcAzimuthAveraged(model, data, in);
    // ccw from above (spin +1): the blade advances on +y_S, so +y_S lifts: roll moment about x_S < 0
    INFO("spin " << spin << ": M = " << data.loads.moment_S.transpose());
    if (spin > 0) CHECK(data.loads.moment_S.x() < 0);
    else CHECK(data.loads.moment_S.x() > 0);
    // in-plane H-force opposes the motion through the air; the torque still opposes rotation
    CHECK(data.loads.force_S.x() < 0);
    CHECK(data.loads.torque > 0);
    // the shaft-harmonic C_L_S, defined as spin * roll moment from thrust, says the same
    CHECK(data.loads.C_L_S * spin * data.loads.moment_S.x() > 0);
  }
}

TEST_CASE("Swept element in pure edgewise flow: lift falls as cos^2(sweep) (simple sweep theory)") {
  RotorAeroParams p = IdealRotorParams(0.0, 1, 1);
  p.elements = {BladeElementSpec{0.8, 0.1, 0.05, 0.1, 0.0, 0}};
  const RotorAeroModel straight(p);
  p.elements[0].sweep = 30 * kDeg;
  const RotorAeroModel swept(p);
  RotorAeroData d0(straight), d1(swept);
  RotorAeroInputs in = HoverInputs(100, 1.2);
  CalcBladeResolved(straight, d0, in);
  CalcBladeResolved(swept, d1, in);
  CHECK(d1.loads.thrust == Approx(d0.loads.thrust * 0.75).epsilon(1e-6));
}

TEST_CASE("Per-blade loads: flap-hinge moment equals the blade's thrust moment (rigid, zero offset)") {
  const RotorAeroModel model(IngenuityRotorParams(12));
  RotorAeroData data(model);
  RotorAeroInputs in = HoverInputs(266, 0.015, 233.1);
  in.theta0 = 8 * kDeg;
  in.lambda0 = 0.05;
  in.psi = 0;  // blade 0 along +x_S, moving towards -y_S: flap moment appears about +y_S
  CalcBladeResolved(model, data, in);
  CHECK(data.blade_moment_S[0].y() == Approx(data.flap_moment[0]).epsilon(1e-9));
  CHECK(data.flap_moment[0] > 0);
  // a flapped-up blade with positive flap rate sees more inflow: less flap moment
  const double m0 = data.flap_moment[0];
  const double beta[2] = {0.05, 0.05}, beta_dot[2] = {2.0, 2.0};
  in.flap_angle = beta;
  in.flap_rate = beta_dot;
  CalcBladeResolved(model, data, in);
  CHECK(data.flap_moment[0] < m0);
}

TEST_CASE("Ground-effect factor and interference act on the blades' inflow (sign tests)") {
  const RotorAeroModel model(IngenuityRotorParams(12));
  RotorAeroData data(model);
  RotorAeroInputs in = HoverInputs(266, 0.015, 233.1);
  in.theta0 = 6 * kDeg;
  in.lambda0 = 0.06;
  CalcAzimuthAveraged(model, data, in);
  const double T = data.loads.thrust;
  in.ground_effect_factor = 0.8;
  CalcAzimuthAveraged(model, data, in);
  CHECK(data.loads.thrust > T);
  in.ground_effect_factor = 1;
  in.interference_velocity = 10;
  in.interference_radius = 0.7 * model.radius();
  CalcAzimuthAveraged(model, data, in);
  CHECK(data.loads.thrust < T);
}

TEST_CASE("Rotor parameters are validated with field names; geometry loader and element spacing") {
  RotorAeroParams p = IngenuityRotorParams(12);
  p.radius = -1;
  p.n_blades = 0;
  p.elements[3].chord = 0;
  CHECK_THROWS_WITH(RotorAeroModel(p), Catch::Contains("rotor.radius = -1: must be > 0") &&
                                           Catch::Contains("rotor.n_blades = 0") &&
                                           Catch::Contains("rotor.elements[3].chord = 0"));
  CHECK_THROWS_WITH(BladeGeometryFromCsvText("r_over_R,c_over_R,twist_deg\n0.2,0.1,3\n0.1,0.1,2\n", "g.csv"),
                    Catch::Contains("g.csv:3") && Catch::Contains("increase"));
  const BladeGeometryTable g = BladeGeometryFromCsvText(kIngenuityGeometryCsv, "geom");
  CHECK(g.r_over_R.size() == 30);
  for (ElementSpacing s : {ElementSpacing::kUniform, ElementSpacing::kEqualArea, ElementSpacing::kCosine}) {
    const auto el = MakeBladeElements(g, 0.605, 10, s, 0.055);
    double span = 0;
    for (const auto& e : el) span += e.dr;
    CHECK(span == Approx(0.605 - 0.055).epsilon(1e-12));
  }
  const auto ea = MakeBladeElements(g, 0.605, 10, ElementSpacing::kEqualArea, 0.055);
  CHECK(ea[0].r * ea[0].dr == Approx(ea[9].r * ea[9].dr).epsilon(1e-9));  // equal annulus areas
  // chord at 0.75 R of the NASA table: 0.074 m
  const auto one = MakeBladeElements(g, 0.605, 1, ElementSpacing::kUniform, 0.5 * 0.605);
  CHECK(one[0].chord == Approx(0.074).epsilon(0.03));
}

TEST_CASE("Yawed flow: radial drag acts along the spanwise flow (Johnson, Rotorcraft Aeromechanics, ch. 9)") {
  // one blade at psi = 0 (span along +x_S) while the hub moves along +x_S: the air flows inward
  // along the span; with drag the blade feels an extra force along -x_S, k C_d U_R per element
  RotorAeroParams p = IdealRotorParams(0.0, 20, 1);
  const RotorAeroModel no_drag(p);
  p.airfoils = {std::make_shared<const AirfoilTable>(AirfoilTable::Linear(2 * kPi, 0.05))};
  const RotorAeroModel drag(p);
  RotorAeroData d0(no_drag), d1(drag);
  RotorAeroInputs in = HoverInputs(100, 1.2);
  in.theta0 = 0.05;
  in.lambda0 = 0.03;
  in.v_AS_S = Eigen::Vector3d(15, 0, 0);
  in.psi = 0;
  CalcBladeResolved(no_drag, d0, in);
  CalcBladeResolved(drag, d1, in);
  CHECK(std::abs(d0.loads.force_S.x()) < 1e-9 * d0.loads.thrust);  // lift has no radial part
  double expect = 0;  // sum of k C_d U_R with U_R = -15 (inflow along -x = -e_r)
  const auto& el = drag.element_arrays();
  for (std::size_t i = 0; i < el.r.size(); ++i) {
    const double UT = 100 * el.r[i], UP = 0.03 * 100;
    expect += 1.2 * el.half_c_dr[i] * std::sqrt(UT * UT + UP * UP) * 0.05 * (-15);
  }
  CHECK(d1.loads.force_S.x() == Approx(expect).epsilon(1e-9));
}

TEST_CASE("Tip loss reduces thrust at fixed collective and inflow; tip factor B cuts lift outboard of B R") {
  RotorAeroInputs in = HoverInputs(266, 0.015, 233.1);
  in.theta0 = 6 * kDeg;
  in.lambda0 = 0.06;
  double T[3];
  int i = 0;
  for (TipLossKind k : {TipLossKind::kNone, TipLossKind::kPrandtl, TipLossKind::kTipFactor}) {
    const RotorAeroModel m(IngenuityRotorParams(24, +1, k));
    RotorAeroData d(m);
    CalcAzimuthAveraged(m, d, in);
    T[i++] = d.loads.thrust;
  }
  CHECK(T[1] < T[0]);
  CHECK(T[2] < T[0]);
  CHECK(T[1] > 0.85 * T[0]);
  CHECK(T[2] > 0.85 * T[0]);
}

TEST_CASE("tabulated Prandtl tip-loss factor matches (2/pi) acos(exp(-f)) to 2e-6",
          "[aero][tiploss]") {
  // Prandtl's helicopter form (Leishman, Principles of Helicopter Aerodynamics, eq. 3.126).
  double worst = 0;
  for (int i = 0; i < 24000; ++i) {  // f in [0, 12): the table's range
    const double f = 12.0 * i / 24000.0;
    const double exact = 2.0 / 3.14159265358979323846 * std::acos(std::exp(-f));
    worst = std::max(worst, std::abs(rotorsweep::aero::PrandtlTipLossFactor(f) - exact));
  }
  CHECK(worst < 2e-6);
  CHECK(rotorsweep::aero::PrandtlTipLossFactor(0.0) == 0.0);
  // Beyond f = 12 the factor is taken as 1: its exact value differs by less than 4e-6 there.
  CHECK(rotorsweep::aero::PrandtlTipLossFactor(12.0) == 1.0);
  CHECK(1.0 - 2.0 / 3.14159265358979323846 * std::acos(std::exp(-12.0)) < 4e-6);
}

namespace {
// Straightforward reference evaluation of one rotor from the header's equations: every element
// built as a point with its own velocity vector (hinge, flapped span, w x p, flap rate) and force
// vector, summed as vectors; no hoisted linear-in-r coefficients, no staged loops. Outputs:
// force, moment about the hub centre, thrust, torque, induced and profile power, C_L_S, C_M_S,
// per-blade flap moments; `scale` collects sums of magnitudes (the round-off yardstick).
struct Reference {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  double p_ind = 0, p_prof = 0, cm = 0, cl = 0;
  std::vector<double> flap;
  double scale_f = 0, scale_p = 0;
};

void ReferenceBlade(const RotorAeroParams& p, const RotorAeroInputs& in, double psi, double beta, double beta_dot,
                    double weight, Reference& out, double* flap_out) {
  const double s = p.spin_sign, R = p.radius, e = p.hinge_offset;
  const Eigen::Vector3d u(0, 0, -1);
  const Eigen::Vector3d e_r(std::cos(psi), -s * std::sin(psi), 0), e_t(-std::sin(psi), -s * std::cos(psi), 0);
  const Eigen::Vector3d er_f = std::cos(beta) * e_r + std::sin(beta) * u;
  const Eigen::Vector3d n_f = -std::sin(beta) * e_r + std::cos(beta) * u;
  const Eigen::Vector3d w = in.w_WS_S + s * in.omega * u;
  const double omega_ref = std::max(in.omega, p.omega_floor);
  for (const BladeElementSpec& el : p.elements) {
    const Eigen::Vector3d pos = e * e_r + (el.r - e) * er_f;
    const Eigen::Vector3d v = in.v_AS_S + w.cross(pos) + (el.r - e) * beta_dot * n_f;
    double vi = in.ground_effect_factor * omega_ref * R *
                (in.lambda0 + el.r / R * (in.lambda_s * std::sin(psi) + in.lambda_c * std::cos(psi)));
    if (el.r < in.interference_radius) vi += in.interference_velocity;
    const double UT0 = v.dot(e_t), UP = vi * std::cos(beta) + v.dot(n_f), UR0 = -vi * std::sin(beta) - v.dot(er_f);
    const double cL = std::cos(el.sweep), sL = std::sin(el.sweep);
    const double UT = cL * UT0 - sL * UR0, UR = sL * UT0 + cL * UR0;
    const double U = std::hypot(UT, UP);
    const double phi = detail::FastAtan2(UP, UT);
    const double theta = in.theta0 + el.twist + in.theta1c * std::cos(psi) + in.theta1s * std::sin(psi);
    const AirfoilCoefficients co = p.airfoils[el.airfoil]->Lookup(U / in.speed_of_sound, theta - phi);
    double cl = co.cl;
    if (p.tip_loss == TipLossKind::kTipFactor)
      cl *= std::clamp((p.tip_factor * R - (el.r - 0.5 * el.dr)) / el.dr, 0.0, 1.0);
    if (p.tip_loss == TipLossKind::kPrandtl)
      cl *= PrandtlTipLossFactor(0.5 * p.n_blades * (1 - el.r / R) / (el.r / R * std::max(std::abs(phi), 0.01)));
    const double kq = 0.5 * in.density * U * el.chord * el.dr;
    const double Fn = kq * (cl * UT - co.cd * UP), Ft_s = kq * (cl * UP + co.cd * UT), Fr_s = kq * co.cd * UR;
    const double Ft = cL * Ft_s + sL * Fr_s, Fr = -sL * Ft_s + cL * Fr_s;
    const Eigen::Vector3d F = Fn * n_f - Ft * e_t + Fr * er_f;
    out.force += weight * F;
    out.moment += weight * pos.cross(F);
    out.p_ind += weight * Fn * vi;
    out.p_prof += weight * kq * co.cd * (U * U + UR * UR);
    out.cm += weight * F.dot(u) * pos.dot(e_r) * std::cos(psi);
    out.cl += weight * F.dot(u) * pos.dot(e_r) * std::sin(psi);
    if (flap_out) *flap_out += (el.r - e) * Fn;
    out.scale_f += weight * (std::abs(Fn) + std::abs(Ft) + std::abs(Fr));
    out.scale_p += weight * (std::abs(Fn * vi) + std::abs(kq * co.cd) * (U * U + UR * UR));
  }
}

Reference ReferenceRotor(const RotorAeroParams& p, const RotorAeroInputs& in, bool averaged) {
  Reference out;
  out.flap.assign(p.n_blades, 0.0);
  if (averaged) {
    const double beta = in.flap_angle.empty() ? 0.0 : in.flap_angle[0];
    const double beta_dot = in.flap_rate.empty() ? 0.0 : in.flap_rate[0];
    double flap = 0;
    for (int j = 0; j < p.azimuth_stations; ++j)
      ReferenceBlade(p, in, 2 * kPi * j / p.azimuth_stations, beta, beta_dot,
                     static_cast<double>(p.n_blades) / p.azimuth_stations, out, &flap);
    for (double& f : out.flap) f = flap / p.azimuth_stations;
  } else {
    for (int k = 0; k < p.n_blades; ++k)
      ReferenceBlade(p, in, in.psi + 2 * kPi * k / p.n_blades, in.flap_angle.empty() ? 0.0 : in.flap_angle[k],
                     in.flap_rate.empty() ? 0.0 : in.flap_rate[k], 1.0, out, &out.flap[k]);
  }
  return out;
}
}  // namespace

TEST_CASE("Element loop equals a straightforward per-element vector evaluation to round-off (random inputs)") {
  // Cross-check of two implementations: the production loop (hoisted linear-in-r velocities,
  // staged passes) against ReferenceRotor above, on seeded random flight states with flapping,
  // sweep, interference, every tip-loss kind, both spins, Mach up to the table's clamp and
  // reversed flow. Required: |difference| <= 1e-12 x (sum of magnitudes of the summed terms).
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto uniform = [&state](double lo, double hi) {  // splitmix64: a seeded, test-local stream
    state += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<double>(z >> 11) * 0x1.0p-53;
  };
  double worst = 0;
  int cases = 0;
  for (TipLossKind tip : {TipLossKind::kNone, TipLossKind::kPrandtl, TipLossKind::kTipFactor}) {
    for (int spin : {+1, -1}) {
      for (int variant = 0; variant < 3; ++variant) {
        RotorAeroParams p = IngenuityRotorParams(12, spin, tip);
        p.hinge_offset = 0.03;
        p.tip_factor = 0.93;
        p.azimuth_stations = 3 + variant;
        if (variant == 2)
          for (BladeElementSpec& el : p.elements) el.sweep = uniform(-0.3, 0.3);
        const RotorAeroModel model(p);
        RotorAeroData data(model);
        for (int k = 0; k < 40; ++k) {
          RotorAeroInputs in;
          in.v_AS_S = Eigen::Vector3d(uniform(-40, 40), uniform(-10, 10), uniform(-8, 8));
          in.w_WS_S = Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
          in.omega = k % 10 == 0 ? uniform(0, 2) : uniform(150, 380);
          in.psi = uniform(-7, 7);
          in.theta0 = uniform(-0.1, 0.5);
          in.theta1c = uniform(-0.1, 0.1);
          in.theta1s = uniform(-0.1, 0.1);
          in.lambda0 = uniform(-0.02, 0.1);
          in.lambda_s = uniform(-0.03, 0.03);
          in.lambda_c = uniform(-0.03, 0.03);
          in.ground_effect_factor = uniform(1, 1.4);
          in.interference_velocity = uniform(-2, 8);
          in.interference_radius = uniform(0, 0.6);
          in.density = uniform(0.01, 0.02);
          in.speed_of_sound = uniform(220, 245);
          const double beta[2] = {uniform(-0.1, 0.1), uniform(-0.1, 0.1)};
          const double beta_dot[2] = {uniform(-5, 5), uniform(-5, 5)};
          if (k % 2 == 1) {
            in.flap_angle = std::span<const double>(beta, 2);
            in.flap_rate = std::span<const double>(beta_dot, 2);
          }
          for (bool averaged : {false, true}) {
            averaged ? CalcAzimuthAveraged(model, data, in) : CalcBladeResolved(model, data, in);
            const Reference ref = ReferenceRotor(p, in, averaged);
            const RotorAeroLoads& L = data.loads;
            const double sf = ref.scale_f, sm = ref.scale_f * p.radius, sp = ref.scale_p;
            const double omega_ref = std::max(in.omega, p.omega_floor);
            const double norm = in.density * model.disk_area() * std::pow(omega_ref * p.radius, 2) * p.radius;
            double d = 0;
            d = std::max(d, (L.force_S - ref.force).norm() / sf);
            d = std::max(d, (L.moment_S - ref.moment).norm() / sm);
            d = std::max(d, std::abs(L.thrust + ref.force.z()) / sf);
            d = std::max(d, std::abs(L.torque - spin * ref.moment.z()) / sm);
            d = std::max(d, std::abs(L.power_induced - ref.p_ind) / sp);
            d = std::max(d, std::abs(L.power_profile - ref.p_prof) / sp);
            d = std::max(d, std::abs(L.C_M_S - ref.cm / norm) * norm / sm);
            d = std::max(d, std::abs(L.C_L_S - ref.cl / norm) * norm / sm);
            for (int b = 0; b < p.n_blades; ++b) d = std::max(d, std::abs(data.flap_moment[b] - ref.flap[b]) / sm);
            INFO("tip " << static_cast<int>(tip) << " spin " << spin << " variant " << variant << " case " << k
                        << (averaged ? " averaged" : " resolved") << ": relative difference " << d);
            CHECK(d <= 1e-12);
            worst = std::max(worst, d);
            ++cases;
          }
        }
      }
    }
  }
  INFO("worst relative difference " << worst << " over " << cases << " evaluations");
  CHECK(worst > 0);  // the two implementations really are different computations
  CHECK(cases == 1440);
}
