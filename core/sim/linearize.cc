#include "core/sim/linearize.h"

#include <fmt/core.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/math/rotation.h"
#include "core/sim/contact_step.h"

namespace rotorsweep::sim {
namespace {

// A reduced coordinate of the full state: either a plain index, or one of the three components
// of a small body rotation δθ (q = q0 ⊗ [1, δθ/2], normalised).
struct Coordinate {
  int index = -1;     // plain state index
  int attitude = -1;  // 0..2 for δθ components
  std::string name;
};

Eigen::Vector4d Perturbed(const Eigen::Vector4d& q0, const Eigen::Vector3d& dtheta) {
  const Eigen::Vector4d dq(1.0, 0.5 * dtheta.x(), 0.5 * dtheta.y(), 0.5 * dtheta.z());
  return math::QuatNormalized(math::QuatMultiply(q0, dq));
}

}  // namespace

// How LinearizeAt works: Newton on the equilibrium first (refine), B as well (with_inputs),
// central or forward differences, and with resolved blades the average over the blade passage
// (average_azimuth) or the right-hand side at the guess's azimuths.
namespace {
struct LinearizeOptions {
  bool refine = true, with_inputs = true, central = true, average_azimuth = true;
};
}  // namespace

// A and B (no eigenvalues) about the hover guess at `height_agl`, flying level at
// `forward_speed` along body x (0: hover). The held inputs are the simulator's again on return.
static LinearModel LinearizeAt(Simulator& sim, double height_agl, double forward_speed,
                               const LinearizeOptions& opt) {
  const SimulationModel& m = sim.model();
  const std::vector<double> held_servo = sim.held_servo_commands(), held_voltage = sim.held_voltages();
  const StateLayout& L = sim.layout();
  const TrimResult& trim = sim.trim();
  const std::size_t nr = m.rotors.size();

  // --- the equilibrium guess ---
  std::vector<double> x(L.size, 0.0);
  const double ground = environment::CalcTerrainHeight(*m.terrain, m.initial_NE[0], m.initial_NE[1]);
  x[0] = m.initial_NE[0];
  x[1] = m.initial_NE[1];
  x[2] = -(ground + m.gear_height + height_agl);
  const Eigen::Vector4d q0 = math::QuatFromRpy(Eigen::Vector3d(0, 0, m.initial_heading));
  for (int k = 0; k < 4; ++k) x[3 + k] = q0[k];
  std::vector<double> servo(3 * nr, 0.0), voltage(nr, 0.0);
  for (std::size_t i = 0; i < nr; ++i) {
    const RotorComponent& r = m.rotors[i];
    double omega = r.nominal_speed;
    servo[3 * i] = r.collective_initial;
    for (std::size_t k = 0; k < trim.channels.size(); ++k) {
      const ControlChannel& ch = trim.channels[k];
      if (ch.rotor != static_cast<int>(i)) continue;
      if (ch.kind == ChannelKind::kSpeed) omega = trim.c[k];
      if (ch.kind == ChannelKind::kCollective) servo[3 * i] = trim.c[k];
      if (ch.kind == ChannelKind::kCyclicCos) servo[3 * i + 1] = trim.c[k];
      if (ch.kind == ChannelKind::kCyclicSin) servo[3 * i + 2] = trim.c[k];
    }
    x[L.v + r.v_index] = omega;
    x[L.inflow[i]] = trim.point.lambda0[i];
    if (L.inflow_inner[i] >= 0) x[L.inflow_inner[i]] = trim.point.lambda0_inner[i];
    const double load = trim.point.torque[i] + r.friction_torque;
    const double current = (load + actuators::CalcCoreLossTorque(r.motor, omega)) / r.motor.kt;
    voltage[i] = actuators::CalcMotorVoltageForTorque(r.motor, load, omega);
    if (L.motor_current[i] >= 0) x[L.motor_current[i]] = current;
  }
  auto place_servos = [&](std::vector<double>& state) {
    for (std::size_t i = 0; i < nr; ++i) {
      if (L.servo[i] < 0) continue;
      for (int c = 0; c < 3; ++c) {
        state[L.servo[i] + 2 * c] = servo[3 * i + c];
        state[L.servo[i] + 2 * c + 1] = 0.0;
      }
    }
  };
  place_servos(x);
  x[L.v + 3] = forward_speed;  // v_WB_B.x

  // With resolved blades the right-hand side is periodic in the rotor azimuths: the linearisation
  // is that of its average over one blade passage (kAzimuthSamples equally spaced azimuths of
  // every rotor's own passage 2π/N_b; exact for load harmonics below kAzimuthSamples·N_b per
  // revolution), the constant-coefficient approximation of the periodic system.
  const bool periodic = opt.average_azimuth && m.settings.rotor_mode == RotorMode::kBladeResolved;
  constexpr int kAzimuthSamples = 8;
  std::vector<double> f(L.size), scratch(L.size), sample(L.size);
  auto eval = [&](const std::vector<double>& state, std::vector<double>& out) {
    sim.SetHeldInputs(servo, voltage);
    if (!periodic) {
      sim.CalcDerivatives(0.0, state.data(), out.data());
      return;
    }
    std::fill(out.begin(), out.end(), 0.0);
    scratch = state;
    for (int k = 0; k < kAzimuthSamples; ++k) {
      for (const RotorComponent& r : m.rotors) {
        const double passage = 2 * std::numbers::pi / r.aero->n_blades();
        scratch[L.q + r.q_index] = state[L.q + r.q_index] + passage * k / kAzimuthSamples;
      }
      sim.CalcDerivatives(0.0, scratch.data(), sample.data());
      for (int i = 0; i < L.size; ++i) out[i] += sample[i] / kAzimuthSamples;
    }
  };

  // --- refine: Gauss–Newton on inflow, rotor speeds, voltages and pitch channels so that the
  // inflow, rotor-speed and body angular/vertical accelerations vanish ---
  std::vector<double*> unknowns;
  for (std::size_t i = 0; i < nr; ++i) {
    unknowns.push_back(&x[L.inflow[i]]);
    if (L.inflow_inner[i] >= 0) unknowns.push_back(&x[L.inflow_inner[i]]);
    unknowns.push_back(&x[L.v + m.rotors[i].v_index]);
    unknowns.push_back(&voltage[i]);
    if (m.rotors[i].swashplate) {
      for (int c = 0; c < 3; ++c) unknowns.push_back(&servo[3 * i + c]);
    }
  }
  std::vector<int> residual_index;
  for (std::size_t i = 0; i < nr; ++i) {
    residual_index.push_back(L.inflow[i]);
    if (L.inflow_inner[i] >= 0) residual_index.push_back(L.inflow_inner[i]);
    residual_index.push_back(L.v + m.rotors[i].v_index);
  }
  for (int k : {0, 1, 2, 5}) residual_index.push_back(L.v + k);  // ẇ (3) and v̇_z
  const int nu = static_cast<int>(unknowns.size());
  const int nres = static_cast<int>(residual_index.size());
  auto residual = [&]() {
    place_servos(x);
    eval(x, f);
    Eigen::VectorXd r(nres);
    for (int k = 0; k < nres; ++k) r[k] = f[residual_index[k]];
    return r;
  };
  LinearModel out;
  Eigen::VectorXd r = residual();
  for (out.iterations = 0; opt.refine && out.iterations < 20 && r.cwiseAbs().maxCoeff() > 1e-9;
       ++out.iterations) {
    Eigen::MatrixXd J(nres, nu);
    for (int j = 0; j < nu; ++j) {
      const double save = *unknowns[j];
      const double h = 1e-6 * std::max(1.0, std::abs(save));
      *unknowns[j] = save + h;
      const Eigen::VectorXd rp = residual();
      *unknowns[j] = save - h;
      const Eigen::VectorXd rm = residual();
      *unknowns[j] = save;
      J.col(j) = (rp - rm) / (2 * h);
    }
    const Eigen::VectorXd step = J.completeOrthogonalDecomposition().solve(-r);
    for (int j = 0; j < nu; ++j) *unknowns[j] += step[j];
    r = residual();
  }

  // --- reduced coordinates: everything but the rotor azimuths, the quaternion (→ δθ) and energy ---
  std::vector<Coordinate> coords;
  const char* axis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) coords.push_back({k, -1, fmt::format("p_WB.{} [m]", axis[k])});
  for (int k = 0; k < 3; ++k) coords.push_back({-1, k, fmt::format("theta_B.{} [rad]", axis[k])});
  const auto& mb = *m.multibody;
  for (int b = 1; b < mb.num_bodies(); ++b) {
    bool is_rotor = false;
    for (const RotorComponent& r : m.rotors) is_rotor |= r.body == b;
    if (!is_rotor && mb.nq_joint(b) == 1) {
      coords.push_back({L.q + mb.q_start(b), -1, mb.body(b).name + ".q [rad]"});
    }
  }
  for (int k = 0; k < 3; ++k) coords.push_back({L.v + k, -1, fmt::format("w_WB_B.{} [rad/s]", axis[k])});
  for (int k = 0; k < 3; ++k) coords.push_back({L.v + 3 + k, -1, fmt::format("v_WB_B.{} [m/s]", axis[k])});
  for (int b = 1; b < mb.num_bodies(); ++b) {
    if (mb.nv_joint(b) == 1) {
      coords.push_back({L.v + mb.v_start(b), -1, mb.body(b).name + ".v [rad/s]"});
    }
  }
  const char* harmonic[3] = {"lambda0", "lambda_s", "lambda_c"};
  const char* channel[3] = {"collective", "cyclic_cos", "cyclic_sin"};
  for (std::size_t i = 0; i < nr; ++i) {
    for (int k = 0; k < 3; ++k) {
      coords.push_back({L.inflow[i] + k, -1, fmt::format("{}.{} [1]", m.rotors[i].name, harmonic[k])});
    }
    if (L.inflow_inner[i] >= 0) {
      coords.push_back({L.inflow_inner[i], -1, fmt::format("{}.lambda0_inner [1]", m.rotors[i].name)});
    }
    if (L.servo[i] >= 0) {
      for (int c = 0; c < 3; ++c) {
        coords.push_back({L.servo[i] + 2 * c, -1, fmt::format("{}.{} [rad]", m.rotors[i].name, channel[c])});
        coords.push_back({L.servo[i] + 2 * c + 1, -1, fmt::format("{}.{}_rate [rad/s]", m.rotors[i].name, channel[c])});
      }
    }
    if (L.motor_current[i] >= 0) {
      coords.push_back({L.motor_current[i], -1, fmt::format("{}.current [A]", m.rotors[i].name)});
    }
  }
  const int n = static_cast<int>(coords.size());
  for (const Coordinate& c : coords) out.states.push_back(c.name);

  // Reduced derivative at a perturbed reduced state.
  const std::vector<double> x_eq = x;
  const std::vector<double> servo_eq = servo, voltage_eq = voltage;
  auto reduced_f = [&](const Eigen::VectorXd& dx, Eigen::VectorXd& dfx) {
    std::vector<double> xs = x_eq;
    Eigen::Vector3d dtheta = Eigen::Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      if (coords[k].attitude >= 0) {
        dtheta[coords[k].attitude] = dx[k];
      } else {
        xs[coords[k].index] += dx[k];
      }
    }
    const Eigen::Vector4d q = Perturbed(q0, dtheta);
    for (int k = 0; k < 4; ++k) xs[3 + k] = q[k];
    eval(xs, f);
    // δθ̇ = 2 vec(q⁻¹ ⊗ q̇)
    const Eigen::Vector4d qdot(f[3], f[4], f[5], f[6]);
    const Eigen::Vector4d w = 2.0 * math::QuatMultiply(math::QuatConjugate(q), qdot);
    for (int k = 0; k < n; ++k) {
      dfx[k] = coords[k].attitude >= 0 ? w[1 + coords[k].attitude] : f[coords[k].index];
    }
  };

  Eigen::VectorXd f0(n), fp(n), fm(n);
  servo = servo_eq;
  voltage = voltage_eq;
  reduced_f(Eigen::VectorXd::Zero(n), f0);
  out.residual = 0;
  for (int k = 0; k < n; ++k) out.residual = std::max(out.residual, std::abs(f0[k]));
  out.A.resize(n, n);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);
    const double h = 1e-6;
    dx[j] = h;
    reduced_f(dx, fp);
    if (opt.central) {
      dx[j] = -h;
      reduced_f(dx, fm);
      out.A.col(j) = (fp - fm) / (2 * h);
    } else {
      out.A.col(j) = (fp - f0) / h;
    }
  }
  // Inputs: servo commands of swashplate rotors, motor voltages.
  std::vector<double*> in_ptr;
  for (std::size_t i = 0; opt.with_inputs && i < nr; ++i) {
    if (m.rotors[i].swashplate) {
      for (int c = 0; c < 3; ++c) {
        in_ptr.push_back(&servo[3 * i + c]);
        out.inputs.push_back(fmt::format("{}.{}_command [rad]", m.rotors[i].name, channel[c]));
      }
    }
    in_ptr.push_back(&voltage[i]);
    out.inputs.push_back(fmt::format("{}.voltage [V]", m.rotors[i].name));
  }
  out.B.resize(n, static_cast<int>(in_ptr.size()));
  out.u0.resize(static_cast<int>(in_ptr.size()));
  for (std::size_t j = 0; j < in_ptr.size(); ++j) {
    const double save = *in_ptr[j];
    out.u0[j] = save;
    const double h = 1e-6 * std::max(1.0, std::abs(save));
    *in_ptr[j] = save + h;
    reduced_f(Eigen::VectorXd::Zero(n), fp);
    *in_ptr[j] = save - h;
    reduced_f(Eigen::VectorXd::Zero(n), fm);
    *in_ptr[j] = save;
    out.B.col(static_cast<int>(j)) = (fp - fm) / (2 * h);
  }
  out.x0.resize(n);
  for (int k = 0; k < n; ++k) out.x0[k] = coords[k].attitude >= 0 ? 0.0 : x_eq[coords[k].index];
  sim.SetHeldInputs(held_servo, held_voltage);
  return out;
}

LinearModel LinearizeHover(Simulator& sim, double height_agl) {
  for (const RotorComponent& r : sim.model().rotors) {
    if (r.flap_hinged()) {
      throw std::invalid_argument(fmt::format(
          "linearize: rotor {} has flap-hinged blades: their flap coordinates rotate with the "
          "rotor, so the coupling to the fuselage is periodic in them and its average over a "
          "revolution is not the hover dynamics (that needs multiblade coordinates, and a "
          "two-bladed rotor has no constant-coefficient form); linearise the rigid-blade rotor",
          r.name));
    }
  }
  LinearModel out = LinearizeAt(sim, height_agl, 0.0, LinearizeOptions{});
  Eigen::EigenSolver<Eigen::MatrixXd> es(out.A, false);
  out.eigenvalues = es.eigenvalues();
  std::sort(out.eigenvalues.data(), out.eigenvalues.data() + out.eigenvalues.size(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              return a.real() > b.real();
            });
  out.message = fmt::format("hover at {:.1f} m above ground: equilibrium residual {:.2e} after {} "
                            "Newton iterations",
                            height_agl, out.residual, out.iterations);
  return out;
}

StepLimit CalcRk4StepLimit(Simulator& sim, double height_agl, double forward_speed, double safety) {
  constexpr double kSlowMode = 20.0;  // 1/s: flight-dynamics modes, never the step's limit
  StepLimit out;
  for (const double speed : {0.0, forward_speed}) {
    // Forward differences and eigenvalues only: a stability bound needs no more (this runs for
    // every rk4 simulation); the eigenvector naming the mode only for the binding eigenvalue.
    const LinearModel lm = LinearizeAt(sim, height_agl, speed, {false, false, false, false});
    if (!lm.A.allFinite()) continue;
    Eigen::EigenSolver<Eigen::MatrixXd> es(lm.A, false);
    const Eigen::VectorXcd& ev = es.eigenvalues();
    bool binding = false;
    for (Eigen::Index i = 0; i < ev.size(); ++i) {
      const std::complex<double> l = ev[i];
      // Slow modes, and physically unstable ones (the bare airframe's hover oscillations, a few
      // 1/s), set no bound. A fast mode that the differences put on or just right of the
      // imaginary axis (an undamped hinge) is bounded by RK4's imaginary-axis limit 2 sqrt 2.
      if (std::abs(l) < kSlowMode) continue;
      const double h = safety * (l.real() < 0 ? Rk4StableStepAlong(l) : 2.0 * std::sqrt(2.0) / std::abs(l));
      if (h < out.step) {
        out.step = h;
        out.lambda = l;
        out.forward_speed = speed;
        binding = true;
      }
    }
    if (binding) {
      // The state with the largest component of the binding mode: (A - lambda I) v = 0 by one
      // inverse iteration from ones.
      const Eigen::Index n = lm.A.rows();
      const Eigen::MatrixXcd shifted = lm.A.cast<std::complex<double>>() -
                                       (out.lambda * (1.0 + 1e-9)) * Eigen::MatrixXcd::Identity(n, n);
      const Eigen::VectorXcd v = shifted.partialPivLu().solve(Eigen::VectorXcd::Ones(n));
      Eigen::Index k = 0;
      v.cwiseAbs().maxCoeff(&k);
      out.state = lm.states[static_cast<std::size_t>(k)];
    }
    if (forward_speed <= 0) break;
  }
  return out;
}

}  // namespace rotorsweep::sim
