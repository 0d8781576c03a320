#include "core/aero/inflow.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/math/constants.h"

namespace rotorsweep::aero {
namespace {

using rotorsweep::math::kPi;

struct Flow {
  double V_T, V, chi;
};

Flow CalcFlow(const InflowModel& m, double lambda0, const InflowInputs& in) {
  const double lam = in.mu_z + lambda0;
  const double floor = std::max(m.v_floor, m.vrs_floor * std::abs(lambda0));
  if (m.descent.kind == DescentModelKind::kMomentum) {
    const double V_T = std::max(std::sqrt(in.mu * in.mu + lam * lam), floor);
    const double V = std::max((in.mu * in.mu + lam * (lam + lambda0)) / V_T, floor);
    double chi = std::atan2(std::abs(in.mu), lam);
    chi = std::clamp(chi, 0.0, m.chi_max);
    return {V_T, V, chi};
  }
  // Johnson 2005: the mean mass flow that puts the steady state on the descent curve (descent.h);
  // equal to sqrt(mu^2 + lam^2) wherever the curve is momentum theory.
  const double V_Tm = std::max(std::sqrt(in.mu * in.mu + lam * lam), m.v_floor);
  const double V_T =
      std::max(CalcJohnsonMassFlow(m.descent.johnson, lambda0, in.C_T, in.mu, in.mu_z), m.v_floor);
  // V = V_T + lambda0 lam / V_m: written so that it is the momentum expression to the bit there
  const double V = std::max((in.mu * in.mu + lam * (lam + lambda0)) / V_Tm + (V_T - V_Tm), floor);
  double chi = std::atan2(std::abs(in.mu), std::abs(lam));
  chi = std::clamp(chi, 0.0, m.chi_max);
  return {V_T, V, chi};
}

// lambda0 = (L(lambda0) C)_0, bracketed around the guess and solved by Illinois regula falsi.
double SolveSteadyLambda0(const InflowModel& m, const InflowInputs& in, const Eigen::Vector3d& C,
                          double guess);

double M11(const InflowModel& m) { return m.corrected_m11 ? 128.0 / (75.0 * kPi) : 8.0 / (3.0 * kPi); }
constexpr double kM22 = 16.0 / (45.0 * kPi);

}  // namespace

std::vector<std::string> InflowModel::Validate() const {
  std::vector<std::string> e;
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (!(omega_floor > 0)) e.push_back("inflow.omega_floor = " + num(omega_floor) + ": must be > 0");
  if (!(chi_max > 0 && chi_max < kPi / 2 + 1e-12)) e.push_back("inflow.chi_max = " + num(chi_max) + ": must be in (0, pi/2]");
  if (!(v_floor > 0)) e.push_back("inflow.v_floor = " + num(v_floor) + ": must be > 0");
  if (!(vrs_floor >= 0)) e.push_back("inflow.vrs_floor = " + num(vrs_floor) + ": must be >= 0");
  for (std::string& d : descent.Validate()) e.push_back(std::move(d));
  return e;
}

InflowMatrices CalcInflowMatrices(const InflowModel& model, const Eigen::Vector3d& lambda, const InflowInputs& in) {
  const Flow f = CalcFlow(model, lambda[0], in);
  InflowMatrices out;
  out.V_T = f.V_T;
  out.V = f.V;
  out.chi = f.chi;
  out.M = Eigen::Vector3d(M11(model), kM22, kM22).asDiagonal();
  const double t = std::tan(f.chi / 2), c = std::cos(f.chi), k = 15 * kPi / 64;
  out.L.setZero();
  out.L(0, 0) = 1 / (2 * f.V_T);
  out.L(0, 2) = -k * t / f.V;
  out.L(1, 1) = 4 / ((1 + c) * f.V);
  out.L(2, 0) = k * t / f.V_T;
  out.L(2, 2) = 4 * c / ((1 + c) * f.V);
  return out;
}

Eigen::Vector3d CalcInflowRates(const InflowModel& model, const Eigen::Vector3d& lambda, const InflowInputs& in) {
  const Flow f = CalcFlow(model, lambda[0], in);
  const double t = std::tan(f.chi / 2), c = std::cos(f.chi), k = 15 * kPi / 64;
  const double L11 = 1 / (2 * f.V_T), L13 = -k * t / f.V, L22 = 4 / ((1 + c) * f.V), L31 = k * t / f.V_T,
               L33 = 4 * c / ((1 + c) * f.V);
  // L^-1 lambda: scalar for the sine state, 2x2 block for (lambda0, lambda_c)
  const double det = L11 * L33 - L13 * L31;
  const double y0 = (L33 * lambda[0] - L13 * lambda[2]) / det;
  const double y2 = (-L31 * lambda[0] + L11 * lambda[2]) / det;
  const double y1 = lambda[1] / L22;
  const double omega_ref = std::max(in.omega, model.omega_floor);
  return omega_ref * Eigen::Vector3d((in.C_T - y0) / M11(model), (in.C_L - y1) / kM22, (in.C_M - y2) / kM22);
}

Eigen::Vector3d CalcSteadyInflow(const InflowModel& model, const InflowInputs& in) {
  Eigen::Vector3d lam(SteadyHoverInflow(std::abs(in.C_T)), 0, 0);
  if (in.C_T < 0) lam[0] = -lam[0];
  const Eigen::Vector3d C(in.C_T, in.C_L, in.C_M);
  if (model.descent.kind == DescentModelKind::kJohnson2005 && in.C_T != 0) {
    // The damped fixed point diverges where d(z + v)/dz < 0 (the VRS): solve the scalar equation
    // in lambda0 (L depends on lambda0 only), starting on Johnson's axial curve.
    const double lh = std::abs(lam[0]);
    const double s = in.C_T > 0 ? 1.0 : -1.0;
    const double guess =
        s * lh * CalcJohnsonInducedVelocity(model.descent.johnson, in.mu / lh, s * in.mu_z / lh);
    lam[0] = SolveSteadyLambda0(model, in, C, guess);
    const InflowMatrices mm = CalcInflowMatrices(model, lam, in);
    const Eigen::Vector3d next = mm.L * C;
    return Eigen::Vector3d(lam[0], next[1], next[2]);
  }
  for (int it = 0; it < 200; ++it) {
    const InflowMatrices m = CalcInflowMatrices(model, lam, in);
    const Eigen::Vector3d next = m.L * C;
    const bool done = (next - lam).norm() < 1e-14;
    lam = 0.5 * (lam + next);
    if (done) break;
  }
  return lam;
}

double SteadyHoverInflow(double C_T) { return C_T > 0 ? std::sqrt(C_T / 2) : 0.0; }

namespace {
double SolveSteadyLambda0(const InflowModel& m, const InflowInputs& in, const Eigen::Vector3d& C,
                          double guess) {
  auto r = [&](double l0) {
    const InflowMatrices mm = CalcInflowMatrices(m, Eigen::Vector3d(l0, 0, 0), in);
    return mm.L(0, 0) * C[0] + mm.L(0, 2) * C[2] - l0;
  };
  const double r0 = r(guess);
  if (std::abs(r0) <= 1e-14 * std::abs(guess)) return guess;
  // r > 0 below the root and < 0 above it for C_T > 0 (mirrored for C_T < 0): step away from
  // the guess geometrically until the sign changes.
  const double up = (r0 > 0) == (guess > 0) ? 2.0 : 0.5;
  double a = guess, ra = r0, b = guess, rb = r0;
  for (int k = 0; k < 200 && (ra > 0) == (rb > 0); ++k) {
    a = b;
    ra = rb;
    b *= up;
    rb = r(b);
  }
  if ((ra > 0) == (rb > 0)) return guess;  // no sign change (C_T ~ 0): keep the curve value
  int side = 0;
  for (int it = 0; it < 200; ++it) {
    double c = (a * rb - b * ra) / (rb - ra);
    if (!(c > std::min(a, b) && c < std::max(a, b))) c = 0.5 * (a + b);
    const double rc = r(c);
    if (rc == 0) return c;
    if ((rc > 0) == (ra > 0)) {
      a = c;
      ra = rc;
      if (side == -1) rb *= 0.5;
      side = -1;
    } else {
      b = c;
      rb = rc;
      if (side == 1) ra *= 0.5;
      side = 1;
    }
    if (std::abs(b - a) <= 1e-14 * std::max(std::abs(a), std::abs(b))) break;
  }
  return 0.5 * (a + b);
}
}  // namespace

RotorWindAxes CalcRotorWindAxes(const Eigen::Vector3d& v_AS_S, double omega, double radius, int spin_sign,
                                double omega_floor) {
  RotorWindAxes a;
  const double vt = std::max(omega, omega_floor) * radius;
  const double vh = std::hypot(v_AS_S.x(), v_AS_S.y());
  a.mu = vh / vt;
  a.mu_z = -v_AS_S.z() / vt;
  if (vh > 1e-9 * vt) {
    a.cos_psi_w = -v_AS_S.x() / vh;
    a.sin_psi_w = spin_sign * v_AS_S.y() / vh;
  }
  return a;
}

void ShaftHarmonicsFromWind(const RotorWindAxes& a, double sin_w, double cos_w, double& sin_s, double& cos_s) {
  // psi_w = psi - psi_d
  const double s = sin_w * a.cos_psi_w + cos_w * a.sin_psi_w;
  const double c = cos_w * a.cos_psi_w - sin_w * a.sin_psi_w;
  sin_s = s;
  cos_s = c;
}

void WindHarmonicsFromShaft(const RotorWindAxes& a, double sin_s, double cos_s, double& sin_w, double& cos_w) {
  const double s = sin_s * a.cos_psi_w - cos_s * a.sin_psi_w;
  const double c = cos_s * a.cos_psi_w + sin_s * a.sin_psi_w;
  sin_w = s;
  cos_w = c;
}

double CalcGroundEffectFactor(const GroundEffectModel& model, double height, double radius, double mu,
                              double lambda_i) {
  if (!model.enabled) return 1.0;
  const double z = std::max(height, model.z_floor_ratio * radius);
  const double q = radius / (4 * z);
  double denom = 1;
  if (std::abs(mu) > 1e-12) denom += (mu * mu) / std::max(lambda_i * lambda_i, 1e-24);
  return 1 - q * q / denom;
}

std::vector<std::string> InterferenceModel::Validate() const {
  std::vector<std::string> e;
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (!(delta >= 0)) e.push_back("interference.delta = " + num(delta) + ": must be >= 0");
  if (!(contraction > 0 && contraction <= 1))
    e.push_back("interference.contraction = " + num(contraction) + ": must be in (0, 1]");
  if (!std::isfinite(offset)) e.push_back("interference.offset = " + num(offset) + ": must be finite");
  if (!(velocity_ratio >= 0 && velocity_ratio <= 2))
    e.push_back("interference.velocity_ratio = " + num(velocity_ratio) + ": must be in [0, 2]");
  return e;
}

double WakeVelocityRatio(double z) {
  z = std::max(z, 0.0);
  return 1 + z / std::sqrt(1 + z * z);
}

double UpstreamFluxRatio(double h) {
  h = std::abs(h);
  if (h == 0) return 1.0;
  // int_0^h Phi(s) ds with s = h u^2 (removes the logarithmic singularity of K at s = 0), R = 1,
  // composite 16-point Gauss-Legendre on 64 panels of u in [0, 1].
  static constexpr double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                  0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                  0.9445750230732326, 0.9894009349916499};
  static constexpr double w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                  0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                  0.0622535239386479, 0.0271524594117541};
  // Complete elliptic integrals K(k), E(k) by the arithmetic-geometric mean of 1 and the
  // complementary modulus k' (accurate as k -> 1, where the ring is close to the circle).
  auto phi = [](double s) {
    const double q = std::sqrt(4.0 + s * s), k = 2 / q, kp = s / q;
    double a = 1, b = kp, c2_sum = 0.5 * k * k, pow2 = 0.5;
    for (int it = 0; it < 40 && std::abs(a - b) > 1e-16 * a; ++it) {
      const double c = 0.5 * (a - b), an = 0.5 * (a + b);
      b = std::sqrt(a * b);
      a = an;
      pow2 *= 2;
      c2_sum += pow2 * c * c;
    }
    const double K = kPi / (2 * a), E = K * (1 - c2_sum);
    return (2 / k - k) * K - (2 / k) * E;
  };
  constexpr int kPanels = 64;
  double sum = 0;
  for (int p = 0; p < kPanels; ++p) {
    const double a = static_cast<double>(p) / kPanels, b = static_cast<double>(p + 1) / kPanels;
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    for (int j = 0; j < 8; ++j) {
      for (int sgn : {-1, 1}) {
        const double u = mid + sgn * half * x[j];
        sum += half * w[j] * phi(h * u * u) * 2 * h * u;
      }
    }
  }
  return 1 - 2 / kPi * sum;
}

InterferenceModel MakeInterferenceModel(double delta, double offset, double source_radius,
                                        double contraction_override) {
  InterferenceModel m;
  m.delta = delta;
  m.offset = offset;
  const double z = offset / source_radius;
  if (m.downstream()) {
    m.velocity_ratio = WakeVelocityRatio(z);
    m.contraction = std::isnan(contraction_override) ? 1 / std::sqrt(m.velocity_ratio) : contraction_override;
  } else {
    m.velocity_ratio = UpstreamFluxRatio(z);
    m.contraction = 1;
  }
  return m;
}

double EqualCircleOverlap(double rc, double d) {
  d = std::abs(d);
  if (!(rc > 0) || d >= 2 * rc) return 0.0;
  const double x = d / (2 * rc);
  return (2 / kPi) * (std::acos(x) - x * std::sqrt(1 - x * x));
}

InterferenceResult CalcInterference(const InterferenceModel& model, double v_source, double source_radius,
                                    double chi_source) {
  InterferenceResult r;
  const double chi = std::clamp(chi_source, 0.0, 1.5533);
  const double rc = model.contraction * source_radius;
  r.overlap = EqualCircleOverlap(rc, std::abs(model.offset) * std::tan(chi));
  const double v = model.delta * r.overlap * model.velocity_ratio * std::max(v_source, 0.0);
  if (model.downstream()) {
    r.radius = rc;
    r.velocity = v;
  } else {
    r.uniform_velocity = v;
  }
  return r;
}

namespace {
// Each region's uniform-inflow inputs: its thrust over its own area and its own axial flow (the
// wake inside). A region without area follows the other's equation, so its state stays defined.
struct RegionInputs {
  InflowInputs outer, inner;
};
RegionInputs MakeRegionInputs(const TwoRegionInflowInputs& in) {
  constexpr double kTiny = 1e-9;
  const double a_in = in.inner_area, a_out = 1 - a_in;
  RegionInputs r{in.disk, in.disk};
  r.inner.mu_z += in.wake_inflow;
  r.inner.C_T = a_in > kTiny ? in.C_T_inner / a_in : (in.disk.C_T - in.C_T_inner) / a_out;
  r.outer.C_T = a_out > kTiny ? (in.disk.C_T - in.C_T_inner) / a_out : r.inner.C_T;
  if (!(a_out > kTiny)) r.outer.mu_z = r.inner.mu_z;
  if (!(a_in > kTiny)) r.inner.mu_z = r.outer.mu_z;
  return r;
}
}  // namespace

Eigen::Vector4d CalcTwoRegionInflowRates(const InflowModel& model, const Eigen::Vector4d& lambda,
                                         const TwoRegionInflowInputs& in) {
  const double a_in = in.inner_area;
  const double mean = a_in * lambda[3] + (1 - a_in) * lambda[0];
  // harmonic rows: the whole disk, mean uniform state, mean axial flow
  InflowInputs disk = in.disk;
  disk.mu_z += a_in * in.wake_inflow;
  const Eigen::Vector3d h = CalcInflowRates(model, Eigen::Vector3d(mean, lambda[1], lambda[2]), disk);
  // uniform rows: each region's own
  const RegionInputs r = MakeRegionInputs(in);
  const double r_out = CalcInflowRates(model, Eigen::Vector3d(lambda[0], lambda[1], lambda[2]), r.outer)[0];
  const double r_in = CalcInflowRates(model, Eigen::Vector3d(lambda[3], lambda[1], lambda[2]), r.inner)[0];
  return Eigen::Vector4d(r_out, h[1], h[2], r_in);
}

Eigen::Vector2d CalcSteadyTwoRegionInflow(const InflowModel& model, const TwoRegionInflowInputs& in) {
  const RegionInputs r = MakeRegionInputs(in);
  return Eigen::Vector2d(CalcSteadyInflow(model, r.outer)[0], CalcSteadyInflow(model, r.inner)[0]);
}

}  // namespace rotorsweep::aero
