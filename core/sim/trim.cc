#include "core/sim/trim.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/core.h>
#include <limits>

#include "core/math/constants.h"

namespace rotorsweep::sim {

std::vector<ControlChannel> MakeControlChannels(const SimulationModel& model) {
  std::vector<ControlChannel> channels;
  for (int i = 0; i < static_cast<int>(model.rotors.size()); ++i) {
    const RotorComponent& r = model.rotors[i];
    if (r.swashplate) {
      const double range = r.collective_max - r.collective_min;
      channels.push_back({i, ChannelKind::kCollective, r.collective_min, r.collective_max,
                          range * range});
      channels.push_back(
          {i, ChannelKind::kCyclicCos, -r.cyclic_max, r.cyclic_max, r.cyclic_max * r.cyclic_max});
      channels.push_back(
          {i, ChannelKind::kCyclicSin, -r.cyclic_max, r.cyclic_max, r.cyclic_max * r.cyclic_max});
    } else {
      const double range = 0.8 * r.nominal_speed;
      channels.push_back({i, ChannelKind::kSpeed, 0.3 * r.nominal_speed, 1.5 * r.nominal_speed,
                          range * range});
    }
  }
  return channels;
}

namespace {

// Per-rotor pitch and speed from the channel vector.
struct RotorSetting {
  double theta0 = 0, theta1c = 0, theta1s = 0, omega = 0;
};

std::vector<RotorSetting> SettingsFrom(const SimulationModel& model,
                                       const std::vector<ControlChannel>& channels,
                                       const Eigen::VectorXd& c) {
  std::vector<RotorSetting> s(model.rotors.size());
  for (std::size_t i = 0; i < model.rotors.size(); ++i) {
    s[i].theta0 = model.rotors[i].collective_initial;
    s[i].omega = model.rotors[i].nominal_speed;
  }
  for (std::size_t k = 0; k < channels.size(); ++k) {
    RotorSetting& r = s[channels[k].rotor];
    switch (channels[k].kind) {
      case ChannelKind::kCollective: r.theta0 = c[k]; break;
      case ChannelKind::kCyclicCos: r.theta1c = c[k]; break;
      case ChannelKind::kCyclicSin: r.theta1s = c[k]; break;
      case ChannelKind::kSpeed: r.omega = c[k]; break;
    }
  }
  return s;
}

}  // namespace

QuasiSteadyPoint CalcQuasiSteadyHover(const SimulationModel& model,
                                      const std::vector<ControlChannel>& channels,
                                      const Eigen::VectorXd& c, double rho, double a,
                                      const QuasiSteadyPoint* guess) {
  const std::size_t n = model.rotors.size();
  const std::vector<RotorSetting> set = SettingsFrom(model, channels, c);
  QuasiSteadyPoint p;
  const bool warm = guess && guess->lambda0.size() == n && guess->lambda0_inner.size() == n;
  p.lambda0 = warm ? guess->lambda0 : std::vector<double>(n, 0.05);
  p.lambda0_inner = warm ? guess->lambda0_inner : std::vector<double>(n, 0.05);
  // Secant iteration per inflow state on r(λ) = λ_steady(λ) − λ (a Jacobi sweep over the rotors,
  // which couple through interference); the first step of each state is the relaxed fixed point.
  // State 2i is rotor i's uniform (outer) inflow, 2i+1 its inner-region inflow.
  std::vector<double> lambda_prev(2 * n, 0.0), r_prev(2 * n, 0.0);
  std::vector<bool> has_prev(2 * n, false);
  p.thrust.assign(n, 0.0);
  p.torque.assign(n, 0.0);
  p.power.assign(n, 0.0);
  std::vector<aero::RotorAeroData> data;
  data.reserve(n);
  for (const auto& r : model.rotors) data.emplace_back(*r.aero);
  auto own_mean = [&](std::size_t j) {
    const RotorComponent& r = model.rotors[j];
    if (!r.two_region_inflow()) return p.lambda0[j];
    return r.wake_area_fraction * p.lambda0_inner[j] + (1 - r.wake_area_fraction) * p.lambda0[j];
  };
  auto secant = [&](std::size_t k, double lambda, double steady) {
    const double r = steady - lambda;
    double next = lambda + 0.5 * r;
    if (has_prev[k] && r != r_prev[k]) {
      const double sec = lambda - r * (lambda - lambda_prev[k]) / (r - r_prev[k]);
      // Keep the secant step when it stays in the physical range and does not overshoot wildly.
      if (std::isfinite(sec) && sec > 0 && std::abs(sec - lambda) <= 4 * std::abs(r) + 1e-12) next = sec;
    }
    lambda_prev[k] = lambda;
    r_prev[k] = r;
    has_prev[k] = true;
    return next;
  };

  for (int it = 0; it < 200; ++it) {
    double change = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const RotorComponent& rot = model.rotors[i];
      const double R = rot.aero->radius();
      const double omega_ref = std::max(set[i].omega, rot.inflow.omega_floor);
      aero::RotorAeroInputs in;
      in.omega = set[i].omega;
      in.theta0 = set[i].theta0;
      in.theta1c = set[i].theta1c;
      in.theta1s = set[i].theta1s;
      in.lambda0 = p.lambda0[i];
      if (rot.two_region_inflow()) in.lambda0_inner = p.lambda0_inner[i];
      in.interference_radius = rot.wake_radius;
      in.density = rho;
      in.speed_of_sound = a;
      for (const auto& src : rot.interference) {
        const RotorComponent& s = model.rotors[src.source];
        const double v_src =
            own_mean(src.source) * std::max(set[src.source].omega, s.inflow.omega_floor) * s.aero->radius();
        const aero::InterferenceResult ir = aero::CalcInterference(src.model, v_src, s.aero->radius(), 0.0);
        in.interference_velocity += ir.velocity;
        in.uniform_interference_velocity += ir.uniform_velocity;
      }
      aero::CalcAzimuthAveraged(*rot.aero, data[i], in);
      aero::InflowInputs disk;
      disk.mu = 0;
      disk.mu_z = in.uniform_interference_velocity / (omega_ref * R);
      disk.C_T = data[i].loads.C_T;
      disk.omega = set[i].omega;
      disk.radius = R;
      double steady_outer = 0, steady_inner = 0;
      if (rot.two_region_inflow()) {
        aero::TwoRegionInflowInputs two;
        two.disk = disk;
        two.C_T_inner = data[i].loads.C_T_inner;
        two.inner_area = rot.wake_area_fraction;
        two.wake_inflow = in.interference_velocity / (omega_ref * R);
        const Eigen::Vector2d st = aero::CalcSteadyTwoRegionInflow(rot.inflow, two);
        steady_outer = st[0];
        steady_inner = st[1];
      } else {
        steady_outer = steady_inner = aero::CalcSteadyInflow(rot.inflow, disk)[0];
      }
      change = std::max(change, std::abs(steady_outer - p.lambda0[i]));  // fixed-point residual
      p.lambda0[i] = secant(2 * i, p.lambda0[i], steady_outer);
      if (rot.two_region_inflow()) {
        change = std::max(change, std::abs(steady_inner - p.lambda0_inner[i]));
        p.lambda0_inner[i] = secant(2 * i + 1, p.lambda0_inner[i], steady_inner);
      } else {
        p.lambda0_inner[i] = p.lambda0[i];
      }
    }
    if (change < 1e-11) break;
  }

  // Wrench about the system centre of mass, in B.
  for (std::size_t i = 0; i < n; ++i) {
    const RotorComponent& rot = model.rotors[i];
    const Eigen::Vector3d F_B = rot.R_BS * data[i].loads.force_S;
    const Eigen::Vector3d M_B =
        rot.R_BS * data[i].loads.moment_S + (rot.p_BH - model.p_BBcm_total).cross(F_B);
    p.u[0] += -F_B.z();
    p.u.tail<3>() += M_B;
    p.thrust[i] = data[i].loads.thrust;
    p.torque[i] = data[i].loads.torque;
    p.power[i] = data[i].loads.power_shaft;
  }
  return p;
}

TrimResult CalcHoverTrim(const SimulationModel& model, double rho, double a) {
  TrimResult r;
  r.channels = MakeControlChannels(model);
  const int n = static_cast<int>(r.channels.size());
  r.c.resize(n);
  Eigen::VectorXd w(n);
  for (int k = 0; k < n; ++k) {
    const ControlChannel& ch = r.channels[k];
    const RotorComponent& rot = model.rotors[ch.rotor];
    r.c[k] = ch.kind == ChannelKind::kCollective ? rot.collective_initial
             : ch.kind == ChannelKind::kSpeed    ? rot.nominal_speed
                                                 : 0.0;
    w[k] = ch.weight;
  }
  const Eigen::Vector4d target(model.total_mass * model.gravity.g, 0, 0, 0);
  // ∂u/∂c by central differences, each perturbed point's inflow started from `near`.
  auto effectiveness = [&](const Eigen::VectorXd& c, const QuasiSteadyPoint& near) {
    Eigen::MatrixXd B(4, n);
    for (int k = 0; k < n; ++k) {
      const double h = r.channels[k].kind == ChannelKind::kSpeed ? 1e-3 * c[k] : 1e-4;
      Eigen::VectorXd cp = c, cm = c;
      cp[k] += h;
      cm[k] -= h;
      B.col(k) = (CalcQuasiSteadyHover(model, r.channels, cp, rho, a, &near).u -
                  CalcQuasiSteadyHover(model, r.channels, cm, rho, a, &near).u) /
                 (2 * h);
    }
    return B;
  };

  // Chord-Newton iterations: B is refreshed only when an iteration fails to halve the residual
  // (u(c) is close to linear near hover, so one B usually serves the whole trim).
  const double thrust_scale = std::max(target[0], 1e-6);
  r.point = CalcQuasiSteadyHover(model, r.channels, r.c, rho, a);
  r.B = effectiveness(r.c, r.point);
  double previous = std::numeric_limits<double>::infinity();
  for (r.iterations = 0; r.iterations < 30; ++r.iterations) {
    r.u = r.point.u;
    const Eigen::Vector4d e = target - r.u;
    r.residual = e.norm();
    if (r.residual < 1e-6 * thrust_scale) {
      r.converged = true;
      break;
    }
    if (r.residual > 0.5 * previous) r.B = effectiveness(r.c, r.point);
    previous = r.residual;
    const Eigen::MatrixXd WBt = w.asDiagonal() * r.B.transpose();
    const Eigen::Matrix4d BWBt = r.B * WBt;
    Eigen::VectorXd step = WBt * BWBt.ldlt().solve(e);
    // Keep inside the channel limits (damped step).
    double scale = 1.0;
    for (int k = 0; k < n; ++k) {
      const ControlChannel& ch = r.channels[k];
      const double next = r.c[k] + step[k];
      if (next > ch.max && step[k] > 0) scale = std::min(scale, (ch.max - r.c[k]) / step[k]);
      if (next < ch.min && step[k] < 0) scale = std::min(scale, (ch.min - r.c[k]) / step[k]);
    }
    if (scale <= 1e-9) {
      r.message = fmt::format("hover trim hits a control limit (residual {:.3g})", r.residual);
      break;
    }
    r.c += scale * step;
    r.point = CalcQuasiSteadyHover(model, r.channels, r.c, rho, a, &r.point);
  }
  r.B = effectiveness(r.c, r.point);
  // Thrust margin (trim.h): the collectives (speeds) together from the trim to their limits.
  {
    constexpr int kSteps = 32;
    Eigen::VectorXd c = r.c;
    QuasiSteadyPoint near = r.point;
    r.c_peak = r.c;
    r.max_thrust = r.u[0];
    for (int s = 1; s <= kSteps; ++s) {
      const double f = static_cast<double>(s) / kSteps;
      for (int k = 0; k < n; ++k) {
        const ChannelKind kind = r.channels[k].kind;
        if (kind == ChannelKind::kCollective || kind == ChannelKind::kSpeed) {
          c[k] = r.c[k] + f * (r.channels[k].max - r.c[k]);
        }
      }
      const QuasiSteadyPoint q = CalcQuasiSteadyHover(model, r.channels, c, rho, a, &near);
      near = q;
      if (q.u[0] > r.max_thrust) {
        r.max_thrust = q.u[0];
        r.c_peak = c;
      }
      if (s == kSteps) r.limit_thrust_to_weight = q.u[0] / thrust_scale;
    }
    r.max_thrust_to_weight = r.max_thrust / thrust_scale;
  }
  std::string margin = fmt::format("T/W {:.3f} at most", r.max_thrust_to_weight);
  for (int k = 0; k < n; ++k) {
    if (r.channels[k].kind != ChannelKind::kCollective) continue;
    margin += r.c_peak[k] < r.channels[k].max
                  ? fmt::format(" (collective {:.1f} deg, thrust falls beyond; {:.3f} at the "
                                "{:.0f} deg stop)", r.c_peak[k] * 180 / rotorsweep::math::kPi,
                                r.limit_thrust_to_weight, r.channels[k].max * 180 / rotorsweep::math::kPi)
                  : std::string(" (at the collective stop)");
    break;
  }
  if (r.converged) {
    r.message = fmt::format("hover trim converged in {} iterations (residual {:.2e}); {}",
                            r.iterations, r.residual, margin);
  } else if (r.message.empty()) {
    r.message = fmt::format("hover trim did not converge in {} iterations (residual {:.3g} N); {}",
                            r.iterations, r.residual, margin);
  } else {
    r.message += "; " + margin;
  }
  return r;
}

}  // namespace rotorsweep::sim
