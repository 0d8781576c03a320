// Blade flap hinges (core/sim/flap_hinge.h): the hinged-blade bodies, the transfer of the blade
// elements' loads to them, their classic rotor dynamics, and hinged rotors in the closed loop.
//
// Rig tests: a heavy free fuselage (10 t) carrying one hub on its spin joint and the blades made by
// MakeBladeBodies, blade elements evaluated with each blade's hinge angle and rate and their loads
// applied by AddBladeLoads: the same functions the simulator calls, integrated here with RK4 so
// that the inflow can be held fixed (the classic relations assume a given uniform λ).
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>

#include "core/config/error.h"
#include "core/multibody/dynamics.h"
#include "core/sim/flap_hinge.h"
#include "tests/core/sim/sim_test_support.h"
#include "core/math/constants.h"

namespace rotorsweep::sim::test {
namespace {

using multibody::BodySpec;
using multibody::JointType;

using rotorsweep::math::kPi;

struct RigOptions {
  int n_blades = 3;
  int spin_sign = 1;
  double radius = 1.0;
  double omega = 30.0;
  FlapHingeSpec hinge;
  double fuselage_mass = 1e4;
  double fuselage_inertia = 1e4;
  Eigen::Vector3d g_W = Eigen::Vector3d::Zero();
  // Aerodynamics (density 0: vacuum).
  double density = 0;
  double chord = 0.06;
  double cl_alpha = 2 * kPi;
  double theta = 8 * kDeg;
  double lambda0 = 0.05;
  double forward_speed = 0;  // m/s along +x_S (= +x_B)
  double hold_speed_gain = 0;  // 1/s: spin-joint torque holding Ω (with the aerodynamic torque)
};

struct Rig {
  explicit Rig(const RigOptions& o) : opt(o) {
    std::vector<BodySpec> bodies;
    BodySpec f;
    f.name = "fuselage";
    f.joint = JointType::kFree;
    f.mass = o.fuselage_mass;
    f.I_Bcm_B = o.fuselage_inertia * Eigen::Matrix3d::Identity();
    bodies.push_back(f);
    BodySpec hub;
    hub.name = "rotor";
    hub.parent = 0;
    hub.joint = JointType::kRevolute;
    hub.axis_J = Eigen::Vector3d(0, 0, o.spin_sign > 0 ? -1.0 : 1.0);  // S = B
    hub.mass = 0.1;
    hub.I_Bcm_B = Eigen::Vector3d(0.001, 0.001, 0.002).asDiagonal();
    bodies.push_back(hub);
    for (const BodySpec& b : MakeBladeBodies("rotor", 1, o.n_blades, o.spin_sign, o.hinge)) {
      blades.push_back(static_cast<int>(bodies.size()));
      bodies.push_back(b);
    }
    mb = std::make_unique<multibody::MultibodyModel>(bodies);
    data = std::make_unique<multibody::MultibodyData>(*mb);
    aero::RotorAeroParams p;
    p.radius = o.radius;
    p.n_blades = o.n_blades;
    p.spin_sign = o.spin_sign;
    p.root_cutout = o.hinge.offset;
    p.hinge_offset = o.hinge.offset;
    aero::BladeGeometryTable g;
    g.r_over_R = {0.0, 1.0};
    g.c_over_R = {o.chord / o.radius, o.chord / o.radius};
    g.twist = {0.0, 0.0};
    p.elements = aero::MakeBladeElements(g, o.radius, 60, aero::ElementSpacing::kUniform, o.hinge.offset);
    p.airfoils.push_back(std::make_shared<const aero::AirfoilTable>(
        aero::AirfoilTable::Linear(o.cl_alpha, 0.0, 0.0, 0.0, kPi)));
    rotor = std::make_unique<aero::RotorAeroModel>(p);
    ad = std::make_unique<aero::RotorAeroData>(*rotor);
    q = mb->NeutralQ();
    v = Eigen::VectorXd::Zero(mb->nv());
    v[mb->v_start(1)] = o.omega;
    v[3] = o.forward_speed;  // v_WB_B x
    for (int b : blades) q[mb->q_start(b)] = o.hinge.precone;
    beta.assign(o.n_blades, 0.0);
    beta_dot.assign(o.n_blades, 0.0);
  }

  void Derivative(const Eigen::VectorXd& qs, const Eigen::VectorXd& vs, Eigen::VectorXd& qd,
                  Eigen::VectorXd& vd) {
    multibody::CalcKinematics(*mb, qs, vs, *data);
    multibody::ClearExternalForces(*data);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(mb->nv());
    if (opt.density > 0) {
      const Eigen::Matrix3d& R_WS = data->X_WB[0].R;  // S = B
      aero::RotorAeroInputs in;
      in.v_AS_S = R_WS.transpose() * multibody::CalcPointVelocity_W(*mb, *data, 0, Eigen::Vector3d::Zero());
      in.w_WS_S = data->V_WB_B[0].head<3>();
      in.omega = vs[mb->v_start(1)];
      in.psi = qs[mb->q_start(1)];
      in.theta0 = opt.theta;
      in.lambda0 = opt.lambda0;
      in.density = opt.density;
      for (std::size_t k = 0; k < blades.size(); ++k) {
        beta[k] = qs[mb->q_start(blades[k])];
        beta_dot[k] = vs[mb->v_start(blades[k])];
      }
      in.flap_angle = beta;
      in.flap_rate = beta_dot;
      aero::CalcBladeResolved(*rotor, *ad, in);
      AddBladeLoads(*data, 1, blades, R_WS, *ad, data->F_ext_B);
      tau[mb->v_start(1)] = ad->loads.torque + opt.hold_speed_gain * 0.05 * (opt.omega - in.omega);
    }
    multibody::CalcForwardDynamicsAfterKinematics(*mb, qs, vs, tau, data->F_ext_B, opt.g_W, *data, vd);
    multibody::CalcQDot(*mb, qs, vs, qd);
  }

  void Step(double h) {
    const int nq = mb->nq(), nv = mb->nv();
    Eigen::VectorXd k1q(nq), k2q(nq), k3q(nq), k4q(nq), k1v(nv), k2v(nv), k3v(nv), k4v(nv);
    Derivative(q, v, k1q, k1v);
    Eigen::VectorXd qa = q + 0.5 * h * k1q, va = v + 0.5 * h * k1v;
    Derivative(qa, va, k2q, k2v);
    qa = q + 0.5 * h * k2q;
    va = v + 0.5 * h * k2v;
    Derivative(qa, va, k3q, k3v);
    qa = q + h * k3q;
    va = v + h * k3v;
    Derivative(qa, va, k4q, k4v);
    q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    multibody::NormalizeQ(*mb, q);
  }

  double Flap(int k) const { return q[mb->q_start(blades[k])]; }
  double Energy() {
    multibody::CalcKinematics(*mb, q, v, *data);
    return multibody::CalcKineticEnergy(*mb, *data) + multibody::CalcPotentialEnergy(*mb, *data, opt.g_W) +
           multibody::CalcSpringEnergy(*mb, q);
  }

  RigOptions opt;
  std::unique_ptr<multibody::MultibodyModel> mb;
  std::unique_ptr<multibody::MultibodyData> data;
  std::unique_ptr<aero::RotorAeroModel> rotor;
  std::unique_ptr<aero::RotorAeroData> ad;
  std::vector<int> blades;
  Eigen::VectorXd q, v;
  std::vector<double> beta, beta_dot;
};

// Period of blade 0's free flap oscillation from its zero crossings (linear interpolation).
double MeasuredFlapFrequency(Rig& rig, double expected_w, int periods) {
  const double h = 2 * kPi / expected_w / 400;
  double prev = rig.Flap(0), t = 0, first = -1, last = -1;
  int crossings = 0;
  while (crossings < 2 * periods + 1) {
    rig.Step(h);
    t += h;
    const double now = rig.Flap(0);
    if ((prev < 0) != (now < 0)) {
      const double tc = t - h + h * prev / (prev - now);
      if (first < 0) first = tc;
      last = tc;
      ++crossings;
    }
    prev = now;
  }
  return kPi * (crossings - 1) / (last - first);
}

TEST_CASE("flap hinge: natural flap frequency in vacuum nu^2 = 1 + (3/2) e/(R - e) + K/(I_beta "
          "Omega^2) (Leishman, Principles of Helicopter Aerodynamics, ch. 4; Johnson, Rotorcraft "
          "Aeromechanics)") {
  struct Case { double e, K; int spin; };
  for (const Case c : {Case{0.0, 0.0, 1}, Case{0.05, 0.0, 1}, Case{0.12, 0.0, -1}, Case{0.05, 40.0, 1}}) {
    RigOptions o;
    o.radius = 0.6;
    o.omega = 40;
    o.spin_sign = c.spin;
    o.hinge = UniformBladeHinge(o.radius, c.e, 0.035);
    o.hinge.stiffness = c.K;
    const double I_beta = o.hinge.blade_inertia;
    Rig rig(o);
    for (int b : rig.blades) rig.q[rig.mb->q_start(b)] = 0.02;  // released from 0.02 rad at rest
    const double nu2 = 1 + 1.5 * c.e / (o.radius - c.e) + c.K / (I_beta * o.omega * o.omega);
    REQUIRE(FlapFrequencyRatioSquared(o.hinge, o.omega) == Approx(nu2).epsilon(1e-12));
    const double w = MeasuredFlapFrequency(rig, std::sqrt(nu2) * o.omega, 4);
    INFO("e = " << c.e << " K = " << c.K << ": nu measured " << w / o.omega << ", theory " << std::sqrt(nu2));
    CHECK(w / o.omega == Approx(std::sqrt(nu2)).epsilon(2e-3));
  }
}

TEST_CASE("flap hinge: with a spring about the precone the blade settles where spring and "
          "centrifugal moments balance: K (beta_p - beta) = I_beta Omega^2 (1 + e S_beta / I_beta) beta") {
  RigOptions o;
  o.radius = 0.6;
  o.omega = 40;
  o.hinge = UniformBladeHinge(o.radius, 0.05, 0.035);
  o.hinge.stiffness = 40;
  o.hinge.damping = 0.3;
  o.hinge.precone = 3 * kDeg;
  Rig rig(o);
  REQUIRE(rig.Flap(0) == Approx(3 * kDeg));  // starts at its rest angle
  const double w = std::sqrt(FlapFrequencyRatioSquared(o.hinge, o.omega)) * o.omega;
  const double h = 2 * kPi / w / 200;
  for (double t = 0; t < 3.0; t += h) rig.Step(h);
  const double centrifugal =
      o.hinge.blade_inertia * o.omega * o.omega * (FlapFrequencyRatioSquared(o.hinge, o.omega) -
                                                   o.hinge.stiffness / (o.hinge.blade_inertia * o.omega * o.omega));
  const double expected = o.hinge.stiffness * o.hinge.precone / (o.hinge.stiffness + centrifugal);
  for (int k = 0; k < o.n_blades; ++k) {
    INFO("blade " << k << ": " << rig.Flap(k) / kDeg << " deg, expected " << expected / kDeg << " deg");
    CHECK(rig.Flap(k) == Approx(expected).epsilon(2e-3));  // small-angle balance (sin β cos β ≈ β)
  }
}

TEST_CASE("flap hinge: energy of a spinning hinged rotor on a free fuselage is conserved in vacuum "
          "without damping (gravity, springs, precone; RK4)") {
  RigOptions o;
  o.n_blades = 2;
  o.radius = 0.6;
  o.omega = 100;
  o.fuselage_mass = 2.0;
  o.fuselage_inertia = 0.03;
  o.g_W = Eigen::Vector3d(0, 0, 3.711);
  o.hinge = UniformBladeHinge(o.radius, 0.05, 0.035);
  o.hinge.stiffness = 5.0;
  o.hinge.precone = 2 * kDeg;
  Rig rig(o);
  rig.q[rig.mb->q_start(rig.blades[0])] = 0.05;
  rig.q[rig.mb->q_start(rig.blades[1])] = -0.03;
  rig.v[0] = 0.3;  // a roll rate couples the fuselage, hub and blades
  const double E0 = rig.Energy();
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    rig.Step(2e-4);
    if (i % 100 == 99) worst = std::max(worst, std::abs(rig.Energy() - E0) / E0);
  }
  INFO("max |dE|/E0 = " << worst);
  CHECK(worst < 1e-7);
}

TEST_CASE("flap hinge: hover coning beta0 = (gamma/8)(theta - 4/3 lambda) for a centrally hinged "
          "uniform blade, linear lift, uniform inflow (Lock number gamma = rho a c R^4 / I_beta; "
          "Leishman ch. 4, Johnson)") {
  for (const int spin : {1, -1}) {
    RigOptions o;
    o.spin_sign = spin;
    o.density = 1.0;
    o.hold_speed_gain = 50;
    // gamma = 8: I_beta = rho a c R^4 / 8 with a uniform blade I_beta = m R^2 / 3.
    const double gamma = 8.0;
    const double I_beta = o.density * o.cl_alpha * o.chord / gamma;
    o.hinge = UniformBladeHinge(o.radius, 0.0, 3 * I_beta);
    REQUIRE(o.hinge.blade_inertia == Approx(I_beta));
    Rig rig(o);
    const double rev = 2 * kPi / o.omega, h = rev / 120;
    for (int i = 0; i < 12 * 120; ++i) rig.Step(h);  // aero damping gamma/16 = 0.5: settled
    double mean = 0;
    int n = 0;
    for (int i = 0; i < 120; ++i) {
      rig.Step(h);
      for (int k = 0; k < o.n_blades; ++k, ++n) mean += rig.Flap(k);
    }
    mean /= n;
    const double theory = gamma / 8 * (o.theta - 4.0 / 3.0 * o.lambda0);
    INFO("spin " << spin << ": beta0 = " << mean / kDeg << " deg, theory " << theory / kDeg << " deg");
    CHECK(mean == Approx(theory).epsilon(0.02));
  }
}

TEST_CASE("flap hinge: in forward flight the tip-path plane tilts back, beta_1c = 2 mu (4/3 theta - "
          "lambda), and towards the advancing side, beta_1s = (4/3) mu beta0, to first order in mu "
          "(e = 0, uniform inflow; Leishman ch. 4), both spin senses") {
  for (const int spin : {1, -1}) {
    RigOptions o;
    o.spin_sign = spin;
    o.density = 1.0;
    o.hold_speed_gain = 50;
    const double gamma = 8.0;
    o.hinge = UniformBladeHinge(o.radius, 0.0, 3 * o.density * o.cl_alpha * o.chord / gamma);
    const double mu = 0.1;
    o.forward_speed = mu * o.omega * o.radius;
    Rig rig(o);
    const double rev = 2 * kPi / o.omega, h = rev / 120;
    for (int i = 0; i < 12 * 120; ++i) rig.Step(h);
    // First harmonics of the flap angle over the blades' azimuths in S (ψ = 0 forward, along +x_S).
    double a1 = 0, b1 = 0;
    int n = 0;
    for (int i = 0; i < 120; ++i) {
      rig.Step(h);
      const double psi = rig.q[rig.mb->q_start(1)];
      for (int k = 0; k < o.n_blades; ++k, ++n) {
        const double psi_k = psi + 2 * kPi * k / o.n_blades;
        a1 += rig.Flap(k) * std::cos(psi_k);
        b1 += rig.Flap(k) * std::sin(psi_k);
      }
    }
    a1 *= 2.0 / n;
    b1 *= 2.0 / n;
    const double theory = 2 * mu * (4.0 / 3.0 * o.theta - o.lambda0);
    INFO("spin " << spin << ": forward-blade-up harmonic " << a1 / kDeg << " deg, theory "
                 << theory / kDeg << " deg; side harmonic " << b1 / kDeg << " deg");
    CHECK(a1 > 0);  // the blade over the nose is higher: the disk tilts back
    CHECK(a1 == Approx(theory).epsilon(0.1));
    // Lateral flapping from coning: the blade at shaft azimuth 90° (on the retreating side for
    // either spin sense) is higher, beta_1s = (4/3) mu beta0 to first order (same references).
    const double beta0 = gamma / 8 * (o.theta - 4.0 / 3.0 * o.lambda0);
    CHECK(b1 > 0);
    CHECK(b1 == Approx(4.0 / 3.0 * mu * beta0).epsilon(0.1));
  }
}

TEST_CASE("flap hinge: a blade's load moved from the hub centre to its hinge equals the point "
          "forces applied directly, and its hinge-axis moment equals the blade elements' flap "
          "moment") {
  RigOptions o;
  o.n_blades = 2;
  o.spin_sign = -1;
  o.hinge = UniformBladeHinge(0.6, 0.05, 0.035);
  o.density = 0.015;
  o.radius = 0.6;
  o.omega = 280;
  o.forward_speed = 5;
  Rig rig(o);
  // An arbitrary pose: tilted fuselage, azimuth, flap angles and rates.
  const Eigen::Quaterniond qf = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0.5).normalized()));
  rig.q.segment<4>(3) << qf.w(), qf.x(), qf.y(), qf.z();
  rig.q[rig.mb->q_start(1)] = 0.7;
  rig.q[rig.mb->q_start(rig.blades[0])] = 0.08;
  rig.q[rig.mb->q_start(rig.blades[1])] = -0.05;
  rig.v[rig.mb->v_start(rig.blades[0])] = 3.0;
  Eigen::VectorXd qd(rig.mb->nq()), vd(rig.mb->nv());
  rig.Derivative(rig.q, rig.v, qd, vd);
  const auto& d = *rig.data;
  const Eigen::Matrix3d& R_WS = d.X_WB[0].R;
  for (int k = 0; k < 2; ++k) {
    const int b = rig.blades[k];
    // The same force applied at an arbitrary point P: the moment about the hub centre is p_HP × F.
    const Eigen::Vector3d F_S(1.0, -2.0, 3.0), p_HP_S(0.2, 0.1, -0.05);
    const math::Vector6d viaHub =
        BladeSpatialForce_K(R_WS.transpose() * d.X_WB[b].R, R_WS.transpose() * (d.X_WB[b].p - d.X_WB[1].p),
                            F_S, p_HP_S.cross(F_S));
    std::vector<math::Vector6d> direct(rig.mb->num_bodies(), math::Vector6d::Zero());
    multibody::AddForceAtPoint_W(d, b, R_WS * F_S, d.X_WB[1].p + R_WS * p_HP_S, direct);
    CHECK((viaHub - direct[b]).norm() < 1e-12);
    // Hinge axis +y_K: the aerodynamic moment about it is the elements' flap moment Σ (r − e) F_n.
    CHECK(d.F_ext_B[b][1] == Approx(rig.ad->flap_moment[k]).epsilon(1e-10));
    CHECK(std::abs(rig.ad->flap_moment[k]) > 1e-3);
  }
  // Blade loads summed and moved back to the hub centre are the rotor's hub loads.
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2; ++k) {
    const int b = rig.blades[k];
    const Eigen::Vector3d f_S = R_WS.transpose() * d.X_WB[b].R * d.F_ext_B[b].tail<3>();
    const Eigen::Vector3d p_S = R_WS.transpose() * (d.X_WB[b].p - d.X_WB[1].p);
    f += f_S;
    m += R_WS.transpose() * d.X_WB[b].R * d.F_ext_B[b].head<3>() + p_S.cross(f_S);
  }
  CHECK((f - rig.ad->loads.force_S).norm() < 1e-10 * rig.ad->loads.force_S.norm());
  CHECK((m - rig.ad->loads.moment_S).norm() < 1e-10 * rig.ad->loads.moment_S.norm());
}

TEST_CASE("flap hinge: positive joint angle lifts the blade (towards -z_S), both spin senses, "
          "and the blade span follows the blade elements' azimuth psi + 2 pi k / N_b") {
  for (const int spin : {1, -1}) {
    RigOptions o;
    o.spin_sign = spin;
    o.hinge = UniformBladeHinge(1.0, 0.1, 0.1);
    Rig rig(o);
    rig.q[rig.mb->q_start(1)] = 0.4;
    for (int b : rig.blades) rig.q[rig.mb->q_start(b)] = 0.1;
    multibody::CalcKinematics(*rig.mb, rig.q, rig.v, *rig.data);
    for (int k = 0; k < o.n_blades; ++k) {
      const int b = rig.blades[k];
      const double psi = 0.4 + 2 * kPi * k / o.n_blades;
      const Eigen::Vector3d e_r(std::cos(psi), -spin * std::sin(psi), 0);
      const Eigen::Vector3d span = rig.data->X_WB[b].R.col(0);
      const Eigen::Vector3d expected = std::cos(0.1) * e_r + std::sin(0.1) * Eigen::Vector3d(0, 0, -1);
      CHECK((span - expected).norm() < 1e-12);
      CHECK((rig.data->X_WB[b].p - 0.1 * e_r).norm() < 1e-12);
    }
  }
}

// --- scenarios ---

std::string HingeSet(int rotor, double stiffness, double precone_deg = 0) {
  return "/vehicle/rotors/" + std::to_string(rotor) +
         "/flap_hinge={\"enabled\":true,\"offset\":\"0.05 m\",\"blade_mass\":\"0.035 kg\","
         "\"stiffness\":" + std::to_string(stiffness) + ",\"damping\":0.01,\"precone\":\"" +
         std::to_string(precone_deg) + " deg\"}";
}

TEST_CASE("flap hinge scenario: hub_mass and the rotor inertias stay the totals of hub and blades; "
          "inconsistent numbers and the azimuth-averaged mode are refused with the pointer") {
  const auto rigid = scenario::LoadScenario({Template("ingenuity_flight59")}, {});
  const auto hinged =
      scenario::LoadScenario({Template("ingenuity_flight59")}, {HingeSet(0, 0), HingeSet(1, 0)});
  const auto& mr = *rigid.model.multibody;
  const auto& mh = *hinged.model.multibody;
  CHECK(mh.num_bodies() == mr.num_bodies() + 4);
  CHECK(hinged.model.total_mass == Approx(rigid.model.total_mass).epsilon(1e-12));
  CHECK(hinged.model.inertia_total_B(2, 2) == Approx(rigid.model.inertia_total_B(2, 2)).epsilon(1e-9));
  const RotorComponent& r0 = hinged.model.rotors[0];
  REQUIRE(r0.blade_bodies.size() == 2);
  CHECK(mh.body(r0.blade_bodies[1]).name == "lower.blade1");
  CHECK(mh.parent(r0.blade_bodies[0]) == r0.body);
  CHECK(r0.aero->params().hinge_offset == Approx(0.05));
  // Spin inertia about the shaft through the hub: hub body + blades = the scenario's 0.010 kg m^2.
  const Eigen::Matrix3d J = BladesInertiaAboutHub_H(
      std::span<const BodySpec>(&mh.body(r0.blade_bodies[0]), 2));
  CHECK(mh.body(r0.body).I_Bcm_B(2, 2) + J(2, 2) == Approx(0.010).epsilon(1e-12));
  // The rk4 step is bounded by the flap frequency: 0.5 / (nu Omega).
  const double w_beta = r0.nominal_speed * std::sqrt(FlapFrequencyRatioSquared(r0.flap, r0.nominal_speed));
  CHECK(hinged.model.settings.integrator.max_step == Approx(0.5 / w_beta));

  auto refused = [](const std::vector<std::string>& sets, const std::string& pointer) {
    try {
      scenario::LoadScenario({Template("ingenuity_flight59")}, sets);
    } catch (const config::ConfigErrors& e) {
      for (const auto& err : e.errors()) {
        if (err.pointer == pointer) return err.message;
      }
      return std::string("other error: ") + e.what();
    }
    return std::string("accepted");
  };
  const std::string averaged = refused({HingeSet(0, 0), "/simulation/rotor_mode=azimuth_averaged"},
                                       "/simulation/rotor_mode");
  CHECK_THAT(averaged, Catch::Contains("blade_resolved"));
  CHECK_THAT(refused({"/vehicle/rotors/0/flap_hinge/enabled=true"}, "/vehicle/rotors/0/flap_hinge/blade_mass"),
             Catch::Contains("required"));
  CHECK_THAT(refused({HingeSet(1, 0), "/vehicle/rotors/1/hub_mass=0.05"}, "/vehicle/rotors/1/hub_mass"),
             Catch::Contains("must exceed"));
  CHECK_THAT(refused({HingeSet(1, 0), "/vehicle/rotors/1/spin_inertia=\"0.008 kg m^2\""},
                     "/vehicle/rotors/1/spin_inertia"),
             Catch::Contains("must stay > 0"));
  CHECK_THAT(refused({HingeSet(0, 0), "/vehicle/rotors/0/flap_hinge/offset=\"0.1 m\""},
                     "/vehicle/rotors/0/flap_hinge/offset"),
             Catch::Contains("inner end of the lifting blade"));
  CHECK_THAT(refused({HingeSet(0, 0), "/vehicle/rotors/0/flap_hinge/blade_inertia=\"0.001 kg m^2\""},
                     "/vehicle/rotors/0/flap_hinge"),
             Catch::Contains("must exceed m_b x_cg^2"));
}

TEST_CASE("flap hinge flight: the Ingenuity-class template with stiff hinges (nu_beta ~ 3/rev) flies "
          "the same short flight as its rigid rotors (landing point within 2 cm)") {
  const std::string plan =
      "/flight_plan/segments=[{\"type\":\"takeoff\",\"altitude\":3,\"rate\":1.0},{\"type\":"
      "\"goto\",\"north\":2,\"east\":1,\"speed\":1},{\"type\":\"hover\",\"duration\":2},"
      "{\"type\":\"land\",\"rate\":0.75}]";
  const auto rigid = Fly("ingenuity_flight59", {plan});
  const auto stiff = Fly("ingenuity_flight59", {plan, HingeSet(0, 2000), HingeSet(1, 2000)});
  INFO(rigid->status.message << " / " << stiff->status.message);
  REQUIRE(rigid->status.outcome == SimOutcome::kLanded);
  REQUIRE(stiff->status.outcome == SimOutcome::kLanded);
  const double dn = stiff->Metric("landing_north") - rigid->Metric("landing_north");
  const double de = stiff->Metric("landing_east") - rigid->Metric("landing_east");
  INFO("landing difference " << std::hypot(dn, de) << " m; touchdown "
       << stiff->Metric("touchdown_vertical_speed") << " vs " << rigid->Metric("touchdown_vertical_speed"));
  CHECK(std::hypot(dn, de) < 0.02);
  CHECK(stiff->Metric("touchdown_vertical_speed") ==
        Approx(rigid->Metric("touchdown_vertical_speed")).margin(0.03));
  CHECK(stiff->Metric("touchdown_time") == Approx(rigid->Metric("touchdown_time")).margin(0.05));
  CHECK(stiff->Metric("energy") == Approx(rigid->Metric("energy")).epsilon(0.01));
}

TEST_CASE("flap hinge flight: a hinged Ingenuity-class rotor (e = 0.05 m, K_beta = 150 N m/rad) "
          "flies the Flight-59 plan blade-resolved: holds each altitude within 0.2 m RMS, lands "
          "upright on the target, logs rotorN.flap with a small positive hover coning") {
  // Navigation knowledge error off: the landing point then measures the vehicle, not the nav model.
  const auto f = Fly("ingenuity_flight59", {HingeSet(0, 150), HingeSet(1, 150), "/navigation/enabled=false"});
  INFO(f->status.message);
  REQUIRE(f->status.outcome == SimOutcome::kLanded);
  CHECK(f->Metric("touchdown_tilt") < 3 * kDeg);
  CHECK(f->Metric("max_tilt") < 5 * kDeg);
  CHECK(f->Metric("landing_distance") < f->Metric("nav_error_final") + 0.1);
  CHECK(f->Metric("touchdown_vertical_speed") == Approx(0.75).margin(0.1));
  const auto mode = f->Series("controller.mode");
  const auto h = f->Series("body.height_agl"), ref = f->Series("reference.height_agl");
  const auto hovers = Segments(mode, gnc::FlightMode::kHover);
  REQUIRE(hovers.size() == 4);
  for (const auto& [i0, i1] : hovers) {
    double s = 0;
    for (std::size_t i = i0; i < i1; ++i) s += (h[i] - ref[i]) * (h[i] - ref[i]);
    CHECK(std::sqrt(s / static_cast<double>(i1 - i0)) < 0.2);
  }
  // Hover coning: flap moment / (I_beta Omega^2 nu^2) with the blade carrying about a quarter of
  // the weight at ~0.7 R: (6.68 N / 4)(0.40 m) / (0.0036 kg m^2 (283 rad/s)^2 1.66) = 0.08 deg.
  for (const char* rotor : {"lower", "upper"}) {
    for (int k = 0; k < 2; ++k) {
      const auto beta = f->Series(std::string(rotor) + ".flap", k);
      const auto [i0, i1] = hovers[1];
      double mean = 0;
      for (std::size_t i = i0; i < i1; ++i) mean += beta[i];
      mean /= static_cast<double>(i1 - i0);
      INFO(rotor << " blade " << k << " coning " << mean / kDeg << " deg");
      CHECK(mean > 0.04 * kDeg);
      CHECK(mean < 0.16 * kDeg);
    }
  }
}

}  // namespace
}  // namespace rotorsweep::sim::test
