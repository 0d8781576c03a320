#include "core/environment/wind.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rotorsweep::environment {
namespace {

constexpr double kKarman = 0.4;
constexpr double kFoot = 0.3048;
constexpr double kMaxDrydenHeight = 1000.0 * kFoot;  // MIL-F-8785C low-altitude model limit

void Require(bool ok, const std::string& field, double value, const char* rule) {
  if (!ok) {
    throw std::invalid_argument("WindModel." + field + " = " + std::to_string(value) + ": " + rule);
  }
}

void RequireOptionalPositive(const std::optional<double>& v, const char* field) {
  if (v) Require(std::isfinite(*v) && *v > 0.0, field, *v, "must be finite and > 0");
}

}  // namespace

void WindModel::Validate() const {
  for (int i = 0; i < 3; ++i) {
    Require(std::isfinite(steady_W[i]), "steady_W[" + std::to_string(i) + "]", steady_W[i],
            "must be finite");
  }
  if (boundary_layer.enabled) {
    Require(std::isfinite(boundary_layer.friction_velocity) &&
                boundary_layer.friction_velocity >= 0.0,
            "boundary_layer.friction_velocity", boundary_layer.friction_velocity,
            "must be finite and >= 0");
    Require(std::isfinite(boundary_layer.roughness_length) && boundary_layer.roughness_length > 0.0,
            "boundary_layer.roughness_length", boundary_layer.roughness_length,
            "must be finite and > 0");
    Require(std::isfinite(boundary_layer.direction_from), "boundary_layer.direction_from",
            boundary_layer.direction_from, "must be finite");
  }
  if (!profile.height.empty()) {
    const std::size_t n = profile.height.size();
    if (n < 2 || profile.north.size() != n || profile.east.size() != n) {
      throw std::invalid_argument("WindModel.profile: needs >= 2 nodes and equal lengths of height (" +
                                  std::to_string(n) + "), north (" +
                                  std::to_string(profile.north.size()) + ") and east (" +
                                  std::to_string(profile.east.size()) + ")");
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::string idx = "[";  // appended, not "[" + s: GCC 12 misreports that form (-Wrestrict, PR105651)
      idx += std::to_string(i);
      idx += ']';
      Require(std::isfinite(profile.height[i]) && (i == 0 || profile.height[i] > profile.height[i - 1]),
              "profile.height" + idx, profile.height[i], "must be finite and strictly increasing");
      Require(std::isfinite(profile.north[i]), "profile.north" + idx, profile.north[i], "must be finite");
      Require(std::isfinite(profile.east[i]), "profile.east" + idx, profile.east[i], "must be finite");
    }
  }
  for (std::size_t k = 0; k < gusts.size(); ++k) {
    const std::string g = "gusts[" + std::to_string(k) + "]";
    Require(std::isfinite(gusts[k].start_time), g + ".start_time", gusts[k].start_time,
            "must be finite");
    Require(std::isfinite(gusts[k].duration) && gusts[k].duration > 0.0, g + ".duration",
            gusts[k].duration, "must be finite and > 0");
    for (int i = 0; i < 3; ++i) {
      Require(std::isfinite(gusts[k].amplitude_W[i]), g + ".amplitude_W[" + std::to_string(i) + "]",
              gusts[k].amplitude_W[i], "must be finite");
    }
  }
  if (turbulence.enabled) {
    const DrydenModel& d = turbulence;
    Require(std::isfinite(d.sigma_w) && d.sigma_w >= 0.0, "turbulence.sigma_w", d.sigma_w,
            "must be finite and >= 0");
    Require(std::isfinite(d.rate) && d.rate > 0.0, "turbulence.rate", d.rate,
            "must be finite and > 0");
    Require(std::isfinite(d.min_airspeed) && d.min_airspeed > 0.0, "turbulence.min_airspeed",
            d.min_airspeed, "must be finite and > 0 (hover needs a floor)");
    Require(std::isfinite(d.min_height) && d.min_height > 0.0 && d.min_height <= kMaxDrydenHeight,
            "turbulence.min_height", d.min_height, "must be in (0, 304.8] m");
    if (d.sigma_u) {
      Require(std::isfinite(*d.sigma_u) && *d.sigma_u >= 0.0, "turbulence.sigma_u", *d.sigma_u,
              "must be finite and >= 0");
    }
    if (d.sigma_v) {
      Require(std::isfinite(*d.sigma_v) && *d.sigma_v >= 0.0, "turbulence.sigma_v", *d.sigma_v,
              "must be finite and >= 0");
    }
    RequireOptionalPositive(d.length_u, "turbulence.length_u");
    RequireOptionalPositive(d.length_v, "turbulence.length_v");
    RequireOptionalPositive(d.length_w, "turbulence.length_w");
  }
}

Eigen::Vector3d MakeSteadyWind_W(double speed, double direction_from) {
  return Eigen::Vector3d(-speed * std::cos(direction_from), -speed * std::sin(direction_from), 0.0);
}

double CalcFrictionVelocity(double speed, double reference_height, double roughness_length) {
  if (!(roughness_length > 0.0) || !(reference_height > roughness_length)) {
    throw std::invalid_argument("CalcFrictionVelocity: reference_height (" +
                                std::to_string(reference_height) +
                                " m) must exceed roughness_length (" +
                                std::to_string(roughness_length) + " m) > 0");
  }
  return kKarman * speed / std::log(reference_height / roughness_length);
}

double CalcLogLawSpeed(const BoundaryLayerModel& model, double height_above_ground) {
  if (!model.enabled || height_above_ground <= model.roughness_length) return 0.0;
  return model.friction_velocity / kKarman * std::log(height_above_ground / model.roughness_length);
}

Eigen::Vector2d CalcProfileWind_NE(const WindProfile& profile, double height) {
  const std::vector<double>& z = profile.height;
  if (z.empty()) return Eigen::Vector2d::Zero();
  // Clamped outside the table; NaN height falls to the first node.
  if (!(height > z.front())) return {profile.north.front(), profile.east.front()};
  if (height >= z.back()) return {profile.north.back(), profile.east.back()};
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(z.begin(), z.end(), height) - z.begin()) - 1;
  const double s = (height - z[i]) / (z[i + 1] - z[i]);
  return {profile.north[i] + s * (profile.north[i + 1] - profile.north[i]),
          profile.east[i] + s * (profile.east[i + 1] - profile.east[i])};
}

Eigen::Vector3d CalcGusts_W(const WindModel& model, double t) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (const GustModel& g : model.gusts) {
    const double s = t - g.start_time;
    if (s < 0.0 || s > g.duration) continue;
    v += 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * s / g.duration)) * g.amplitude_W;
  }
  return v;
}

DrydenScales CalcDrydenScales(const DrydenModel& model, double height_above_ground) {
  const double h = (height_above_ground >= model.min_height)
                       ? std::min(height_above_ground, kMaxDrydenHeight)
                       : model.min_height;
  const double h_ft = h / kFoot;
  const double base = 0.177 + 0.000823 * h_ft;
  const double length_uv = h_ft / std::pow(base, 1.2) * kFoot;
  const double ratio = 1.0 / std::pow(base, 0.4);
  DrydenScales s;
  s.sigma_w = model.sigma_w;
  s.sigma_u = model.sigma_u ? *model.sigma_u : ratio * model.sigma_w;
  s.sigma_v = model.sigma_v ? *model.sigma_v : ratio * model.sigma_w;
  s.length_u = model.length_u ? *model.length_u : length_uv;
  s.length_v = model.length_v ? *model.length_v : length_uv;
  s.length_w = model.length_w ? *model.length_w : h;
  return s;
}

WindData::WindData(const WindModel& model, std::uint64_t seed, std::uint64_t run_id)
    : stream(seed, run_id, "turbulence") {
  model.Validate();
  // u axis: direction the mean horizontal wind blows towards.
  const Eigen::Vector2d steady_NE = model.steady_W.head<2>();
  if (steady_NE.norm() > 1e-9) {
    axis_u_NE = steady_NE.normalized();
  } else if (model.boundary_layer.enabled && model.boundary_layer.friction_velocity > 0.0) {
    const double a = model.boundary_layer.direction_from;
    axis_u_NE = Eigen::Vector2d(-std::cos(a), -std::sin(a));
  }
  // Start the normalised filters in their stationary distribution (covariance independent of
  // V and L): u ~ N(0,1); (z1, z2) ~ N(0, [[1/2, 1/4], [1/4, 1/4]]). Uses draw indices 0..4;
  // tick k then uses 5(k+1) .. 5(k+1)+4.
  if (model.turbulence.enabled) {
    state_u = stream.NormalAt(0);
    const double n1 = stream.NormalAt(1), n2 = stream.NormalAt(2);
    const double n3 = stream.NormalAt(3), n4 = stream.NormalAt(4);
    const double l11 = std::sqrt(0.5), l21 = 0.25 / l11, l22 = std::sqrt(0.25 - l21 * l21);
    state_v = Eigen::Vector2d(l11 * n1, l21 * n1 + l22 * n2);
    state_w = Eigen::Vector2d(l11 * n3, l21 * n3 + l22 * n4);
  }
}

namespace {

// One exact step of the normalised second-order Dryden filter over dimensionless x = dt V / L:
// z1' = -lambda z1 + sqrt(lambda) xi, z2' = lambda (z1 - z2), y = sqrt3 z1 + (1 - sqrt3) z2.
void StepSecondOrder(double x, double n1, double n2, Eigen::Vector2d& z) {
  const double e = std::exp(-x);
  const double e2 = e * e;
  const double one_minus_e2 = -std::expm1(-2.0 * x);
  const double q11 = 0.5 * one_minus_e2;
  const double q12 = 0.25 * (one_minus_e2 - 2.0 * x * e2);
  const double q22 = 0.125 * (2.0 * one_minus_e2 - e2 * (4.0 * x + 4.0 * x * x));
  const double l11 = std::sqrt(q11);
  const double l21 = q12 / l11;
  const double l22 = std::sqrt(std::max(0.0, q22 - l21 * l21));
  const double z1 = e * z[0];
  const double z2 = e * (x * z[0] + z[1]);
  z[0] = z1 + l11 * n1;
  z[1] = z2 + l21 * n1 + l22 * n2;
}

double SecondOrderOutput(const Eigen::Vector2d& z) {
  const double r3 = std::sqrt(3.0);
  return r3 * z[0] + (1.0 - r3) * z[1];
}

}  // namespace

void StepTurbulence(const WindModel& model, WindData& data, double airspeed,
                    double height_above_ground) {
  const DrydenModel& d = model.turbulence;
  if (!d.enabled) return;
  const DrydenScales s = CalcDrydenScales(d, height_above_ground);
  // Floors written so that a NaN input falls back to the floor instead of poisoning the filters.
  const double v = (airspeed > d.min_airspeed) ? airspeed : d.min_airspeed;
  const double dt = 1.0 / d.rate;
  const std::uint64_t base = 5 * (data.tick + 1);
  const random::RandomStream& r = data.stream;

  // u: first-order Gauss-Markov, exact: x <- a x + sqrt(1 - a^2) n.
  const double xu = dt * v / s.length_u;
  const double a = std::exp(-xu);
  data.state_u = a * data.state_u + std::sqrt(-std::expm1(-2.0 * xu)) * r.NormalAt(base);
  StepSecondOrder(dt * v / s.length_v, r.NormalAt(base + 1), r.NormalAt(base + 2), data.state_v);
  StepSecondOrder(dt * v / s.length_w, r.NormalAt(base + 3), r.NormalAt(base + 4), data.state_w);
  ++data.tick;

  const double u = s.sigma_u * data.state_u;
  const double lat = s.sigma_v * SecondOrderOutput(data.state_v);
  const double w = s.sigma_w * SecondOrderOutput(data.state_w);
  const Eigen::Vector2d& eu = data.axis_u_NE;
  data.turbulence_W = Eigen::Vector3d(u * eu[0] - lat * eu[1], u * eu[1] + lat * eu[0], w);
}

Eigen::Vector3d CalcWind_W(const WindModel& model, const WindData& data, double t,
                           const Eigen::Vector3d& p_W, double height_above_ground) {
  Eigen::Vector3d v = model.steady_W + CalcGusts_W(model, t) + data.turbulence_W;
  if (!model.profile.height.empty()) v.head<2>() += CalcProfileWind_NE(model.profile, -p_W.z());
  const double u_bl = CalcLogLawSpeed(model.boundary_layer, height_above_ground);
  if (u_bl != 0.0) {
    const double a = model.boundary_layer.direction_from;
    v[0] -= u_bl * std::cos(a);
    v[1] -= u_bl * std::sin(a);
  }
  return v;
}

}  // namespace rotorsweep::environment
