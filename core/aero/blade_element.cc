#include "core/aero/blade_element.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "core/config/trim.h"
#include "core/math/constants.h"

namespace rotorsweep::aero {
namespace {

using rotorsweep::math::kPi;

// Sums over the elements of one blade, in the blade's (e_r, e_t, u) basis.
struct BladeSums {
  double fr = 0, ft = 0, fu = 0;       // force components
  double fu_inner = 0;                 // fu of the elements inside the interference radius
  double a_ft = 0, a_fu = 0;           // horizontal arm a times force
  double b_fr = 0, b_ft = 0;           // vertical arm b times force
  double flap = 0;                     // sum (r - e) F_n
  double p_ind = 0, p_prof = 0;        // induced and profile power
  int alpha_out = 0, stall = 0, mach_out = 0, re_out = 0;  // validity monitors (AirfoilValidityCounts)
};

// Prandtl's tip-loss factor F(f) = (2/pi) acos(exp(-f)) for f in [0, 12], tabulated in
// s = sqrt(f) (F is smooth in s; its slope in f is infinite at 0) and interpolated linearly:
// |error| < 2e-6 (checked against the closed form in tests). acos and exp per element were a
// fifth of the blade-resolved run time.
class PrandtlTable {
 public:
  static constexpr int kN = 1024;
  static constexpr double kSMax = 3.4641016151377544;  // sqrt(12)
  PrandtlTable() {
    for (int i = 0; i <= kN; ++i) {
      const double sv = kSMax * i / kN;
      table_[i] = (2 / kPi) * std::acos(std::exp(-sv * sv));
    }
  }
  double operator()(double f) const {
    double x = std::sqrt(f) * (kN / kSMax);
    if (!(x < kN)) x = kN;  // also NaN: never cast a NaN to int
    const int i = std::min(static_cast<int>(x), kN - 1);
    const double t = x - i;
    return table_[i] + t * (table_[i + 1] - table_[i]);
  }

 private:
  double table_[kN + 1];
};

const PrandtlTable& Prandtl() {
  static const PrandtlTable table;
  return table;
}

struct RotorConsts {
  double s, rho, inv_a, omega, e;
};

// Scratch arrays of one blade evaluation, n elements each, in RotorAeroData::element_work.
constexpr int kWorkArrays = 8;
struct ElementWork {
  double *UT, *UP, *UR, *U, *phi, *vi, *cl, *cd;
  ElementWork(double* w, int n)
      : UT(w), UP(w + n), UR(w + 2 * n), U(w + 3 * n), phi(w + 4 * n), vi(w + 5 * n), cl(w + 6 * n), cd(w + 7 * n) {}
};

// Evaluates all elements of one blade at azimuth (c, sn), flap (beta, beta_dot). Three passes
// over the elements, each short and free of loop-carried dependencies except the final sums:
// 1. velocities, inflow angle (selects only: vectorises); 2. airfoil table and tip loss;
// 3. element forces and the blade sums (in element order). Every per-element expression is the
// one of the physics in the header, evaluated in the same order as a single-pass loop would.
inline BladeSums EvalBlade(const RotorAeroModel& model, const RotorAeroInputs& in, const RotorConsts& rc,
                           double c, double sn, double cb, double sb, double beta_dot, double omega_ref_R,
                           double* work, double* elem_fu) {
  const double s = rc.s;
  const Eigen::Vector3d e_r(c, -s * sn, 0), e_t(-sn, -s * c, 0), u(0, 0, -1);
  const Eigen::Vector3d er_f = cb * e_r + sb * u, n_f = -sb * e_r + cb * u;
  const Eigen::Vector3d w = in.w_WS_S + Eigen::Vector3d(0, 0, -s * rc.omega);
  const Eigen::Vector3d X = w.cross(e_r), Y = w.cross(u);
  const double e = rc.e;
  // arms: a(r) = a0 + a1 r, b(r) = b0 + b1 r
  const double a0 = e * (1 - cb), a1 = cb, b0 = -e * sb, b1 = sb;
  const Eigen::Vector3d& vh = in.v_AS_S;
  const double T0 = vh.dot(e_t) + a0 * X.dot(e_t) + b0 * Y.dot(e_t);
  const double T1 = a1 * X.dot(e_t) + b1 * Y.dot(e_t);
  const double P0 = vh.dot(n_f) + a0 * X.dot(n_f) + b0 * Y.dot(n_f) - e * beta_dot;
  const double P1 = a1 * X.dot(n_f) + b1 * Y.dot(n_f) + beta_dot;
  const double R0 = vh.dot(er_f) + a0 * X.dot(er_f) + b0 * Y.dot(er_f);
  const double R1 = a1 * X.dot(er_f) + b1 * Y.dot(er_f);
  // induced inflow, linear in r/R, plus interference inside its radius
  const double k = in.ground_effect_factor * omega_ref_R;
  const double I0 = k * in.lambda0 + in.uniform_interference_velocity;
  const double I1 = k * (in.lambda_s * sn + in.lambda_c * c);
  const double theta_b = in.theta0 + in.theta1c * c + in.theta1s * sn;
  // inside the wake radius: the wake's velocity, and the inner region's own inflow instead of lambda0
  const double r_int = in.interference_radius;
  const double v_int = in.interference_velocity +
                       (std::isnan(in.lambda0_inner) ? 0.0 : k * (in.lambda0_inner - in.lambda0));
  const RotorAeroModel::ElementArrays& el = model.element_arrays();
  const int n = model.n_elements();
  const double* __restrict r = el.r.data();
  const double* __restrict r_bar = el.r_bar.data();
  const ElementWork W(work, n);
  double* __restrict UTa = W.UT;
  double* __restrict UPa = W.UP;
  double* __restrict URa = W.UR;
  double* __restrict Ua = W.U;
  double* __restrict phia = W.phi;
  double* __restrict via = W.vi;

  // 1. Element velocities (U_R before sweep), inflow angle.
  for (int i = 0; i < n; ++i) {
    double vi = I0 + I1 * r_bar[i];
    vi += r[i] < r_int ? v_int : 0.0;
    via[i] = vi;
    UTa[i] = T0 + T1 * r[i];
    UPa[i] = vi * cb + P0 + P1 * r[i];
    URa[i] = -vi * sb - (R0 + R1 * r[i]);
  }
  if (model.any_sweep()) {
    // sweep rotates (U_T, U_R) in the blade plane
    for (int i = 0; i < n; ++i) {
      const double ut = el.cos_sweep[i] * UTa[i] - el.sin_sweep[i] * URa[i];
      URa[i] = el.sin_sweep[i] * UTa[i] + el.cos_sweep[i] * URa[i];
      UTa[i] = ut;
    }
  }
  for (int i = 0; i < n; ++i) {
    Ua[i] = std::sqrt(UTa[i] * UTa[i] + UPa[i] * UPa[i]);
    phia[i] = detail::FastAtan2(UPa[i], UTa[i]);
  }

  // 2. Section coefficients; lift with the tip-loss factor. One airfoil for the whole blade (the
  // usual case): its grid is held in registers across the loop.
  const TipLossKind tip = model.params().tip_loss;
  const PrandtlTable& prandtl = Prandtl();
  const double* __restrict twist = el.twist.data();
  const double* __restrict lift_factor = el.lift_factor.data();
  const double* __restrict tip_f_coef = el.tip_f_coef.data();
  double* __restrict cla = W.cl;
  double* __restrict cda = W.cd;
  const double inv_a = rc.inv_a;
  const double* __restrict chord = el.chord.data();
  const double re_per_speed = in.viscosity > 0 ? rc.rho / in.viscosity : 0.0;
  int alpha_out = 0, stall = 0, mach_out = 0, re_out = 0;
  // `monitor` (std::true_type / std::false_type): count this evaluation for the validity
  // monitors (the simulator samples one evaluation per controller tick; the others skip it).
  auto section = [&](auto monitor, const AirfoilTable::Grid& g, const AirfoilValidity& v, int i) {
    double cl, cd;
    const double mach = Ua[i] * inv_a;
    double alpha = theta_b + twist[i] - phia[i];
    g.LookupLiftDrag(mach, alpha, cl, cd);
    if constexpr (decltype(monitor)::value) {
      if (alpha >= kPi || alpha < -kPi) alpha -= 2 * kPi * std::floor((alpha + kPi) / (2 * kPi));
      alpha_out += (alpha < v.alpha_min) | (alpha > v.alpha_max);
      stall += (alpha < v.stall_neg) | (alpha > v.stall_pos);
      mach_out += (mach < v.mach_min) | (mach > v.mach_max);
      if (re_per_speed > 0) {
        const double re = re_per_speed * Ua[i] * chord[i];
        re_out += (re < v.reynolds_min) | (re > v.reynolds_max);
      }
    }
    cl *= lift_factor[i];
    if (tip == TipLossKind::kPrandtl) {
      // F = (2/pi) acos(exp(-f)) (tabulated); for f > 12, 1 - F < 4e-6: skipped (inboard)
      const double f = tip_f_coef[i] / std::max(std::abs(phia[i]), 0.01);
      if (f < 12) cl *= prandtl(f);
    }
    cla[i] = cl;
    cda[i] = cd;
  };
  auto sections = [&](auto monitor) {
    if (model.single_airfoil()) {
      const AirfoilTable::Grid g = el.table[0]->grid();
      const AirfoilValidity v = el.table[0]->validity();
      for (int i = 0; i < n; ++i) section(monitor, g, v, i);
    } else {
      for (int i = 0; i < n; ++i) section(monitor, el.table[i]->grid(), el.table[i]->validity(), i);
    }
  };
  if (in.monitor_validity) {
    sections(std::true_type{});
  } else {
    sections(std::false_type{});
  }

  // 3. Element forces and the blade sums.
  const bool sweep = model.any_sweep();
  BladeSums S;
  S.alpha_out = alpha_out;
  S.stall = stall;
  S.mach_out = mach_out;
  S.re_out = re_out;
  for (int i = 0; i < n; ++i) {
    const double UT = UTa[i], UP = UPa[i], UR = URa[i], cl = cla[i], cd = cda[i];
    const double kq = rc.rho * el.half_c_dr[i] * Ua[i];
    const double Fn = kq * (cl * UT - cd * UP);
    double Ft = kq * (cl * UP + cd * UT);
    double Fr = kq * cd * UR;
    if (sweep) {
      const double ft = el.cos_sweep[i] * Ft + el.sin_sweep[i] * Fr;
      Fr = -el.sin_sweep[i] * Ft + el.cos_sweep[i] * Fr;
      Ft = ft;
    }
    const double fr = -Fn * sb + Fr * cb, ft = -Ft, fu = Fn * cb + Fr * sb;
    const double a = a0 + a1 * r[i], b = b0 + b1 * r[i];
    S.fr += fr;
    S.ft += ft;
    S.fu += fu;
    S.fu_inner += r[i] < r_int ? fu : 0.0;
    S.a_ft += a * ft;
    S.a_fu += a * fu;
    S.b_fr += b * fr;
    S.b_ft += b * ft;
    S.flap += el.r_minus_e[i] * Fn;
    S.p_ind += Fn * via[i];
    S.p_prof += kq * cd * ((UT * UT + UP * UP) + UR * UR);
    if (elem_fu) elem_fu[i] = fu;
  }
  return S;
}

inline void CountValidity(const BladeSums& S, int n_elements, bool monitored, AirfoilValidityCounts& c) {
  if (!monitored) return;
  c.evaluations += n_elements;
  c.alpha_outside += S.alpha_out;
  c.stall += S.stall;
  c.mach_outside += S.mach_out;
  c.reynolds_outside += S.re_out;
}

// Blade sums to force and moment in S.
inline void BladeToS(const BladeSums& S, double s, double c, double sn, Eigen::Vector3d& f, Eigen::Vector3d& m) {
  const Eigen::Vector3d e_r(c, -s * sn, 0), e_t(-sn, -s * c, 0), u(0, 0, -1);
  f = S.fr * e_r + S.ft * e_t + S.fu * u;
  m = s * (-S.b_ft * e_r + (S.b_fr - S.a_fu) * e_t + S.a_ft * u);
}

}  // namespace

double PrandtlTipLossFactor(double f) { return f >= 12 ? 1.0 : Prandtl()(std::max(f, 0.0)); }

BladeGeometryTable LoadBladeGeometryCsv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open blade geometry table");
  std::stringstream ss;
  ss << f.rdbuf();
  return BladeGeometryFromCsvText(ss.str(), path);
}

BladeGeometryTable BladeGeometryFromCsvText(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  BladeGeometryTable g;
  std::string raw;
  int line = 0, cr = -1, cc = -1, ct = -1;
  bool header = false;
  while (std::getline(in, raw)) {
    ++line;
    const std::string s(config::Trim(raw));
    if (s.empty() || s[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.emplace_back(config::Trim(cell));
    if (!header) {
      for (size_t k = 0; k < cells.size(); ++k) {
        if (cells[k] == "r_over_R") cr = static_cast<int>(k);
        if (cells[k] == "c_over_R") cc = static_cast<int>(k);
        if (cells[k] == "twist_deg") ct = static_cast<int>(k);
      }
      if (cr < 0 || cc < 0 || ct < 0)
        throw std::runtime_error(path + ":" + std::to_string(line) +
                                 ": header must contain r_over_R, c_over_R, twist_deg");
      header = true;
      continue;
    }
    const int need = std::max({cr, cc, ct});
    if (static_cast<int>(cells.size()) <= need)
      throw std::runtime_error(path + ":" + std::to_string(line) + ": too few columns");
    double v[3];
    const int cols[3] = {cr, cc, ct};
    for (int k = 0; k < 3; ++k) {
      size_t used = 0;
      try {
        v[k] = std::stod(cells[cols[k]], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != cells[cols[k]].size() || !std::isfinite(v[k]))
        throw std::runtime_error(path + ":" + std::to_string(line) + ": bad number '" + cells[cols[k]] + "'");
    }
    if (!g.r_over_R.empty() && !(v[0] > g.r_over_R.back()))
      throw std::runtime_error(path + ":" + std::to_string(line) + ": r_over_R must increase");
    if (!(v[1] > 0)) throw std::runtime_error(path + ":" + std::to_string(line) + ": c_over_R must be > 0");
    g.r_over_R.push_back(v[0]);
    g.c_over_R.push_back(v[1]);
    g.twist.push_back(v[2] * kPi / 180);
  }
  if (g.r_over_R.size() < 2) throw std::runtime_error(path + ": blade geometry needs at least 2 stations");
  return g;
}

std::vector<BladeElementSpec> MakeBladeElements(const BladeGeometryTable& g, double radius, int n,
                                                ElementSpacing spacing, double root_cutout, int airfoil) {
  if (!(radius > 0) || n < 1 || !(root_cutout >= 0) || !(root_cutout < radius))
    throw std::invalid_argument("MakeBladeElements: need radius > 0, n >= 1, 0 <= root_cutout < radius");
  if (g.r_over_R.size() < 2 || g.c_over_R.size() != g.r_over_R.size() || g.twist.size() != g.r_over_R.size())
    throw std::invalid_argument("MakeBladeElements: geometry table needs >= 2 stations of equal-length columns");
  auto interp = [&](const std::vector<double>& y, double x) {
    if (x <= g.r_over_R.front()) return y.front();
    if (x >= g.r_over_R.back()) return y.back();
    size_t k = static_cast<size_t>(std::upper_bound(g.r_over_R.begin(), g.r_over_R.end(), x) - g.r_over_R.begin());
    const double t = (x - g.r_over_R[k - 1]) / (g.r_over_R[k] - g.r_over_R[k - 1]);
    return y[k - 1] + t * (y[k] - y[k - 1]);
  };
  std::vector<double> edge(n + 1);
  const double r0 = root_cutout, R = radius;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    switch (spacing) {
      case ElementSpacing::kUniform: edge[i] = r0 + (R - r0) * t; break;
      case ElementSpacing::kEqualArea: edge[i] = std::sqrt(r0 * r0 + (R * R - r0 * r0) * t); break;
      case ElementSpacing::kCosine: edge[i] = r0 + (R - r0) * 0.5 * (1 - std::cos(kPi * t)); break;
    }
  }
  edge[0] = r0;
  edge[n] = R;
  std::vector<BladeElementSpec> out(n);
  for (int i = 0; i < n; ++i) {
    BladeElementSpec& e = out[i];
    e.r = 0.5 * (edge[i] + edge[i + 1]);
    e.dr = edge[i + 1] - edge[i];
    e.chord = interp(g.c_over_R, e.r / R) * R;
    e.twist = interp(g.twist, e.r / R);
    e.airfoil = airfoil;
  }
  return out;
}

std::vector<std::string> RotorAeroParams::Validate() const {
  std::vector<std::string> m;
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (!(radius > 0) || !std::isfinite(radius)) m.push_back("rotor.radius = " + num(radius) + ": must be > 0");
  if (n_blades < 1) m.push_back("rotor.n_blades = " + std::to_string(n_blades) + ": must be >= 1");
  if (spin_sign != 1 && spin_sign != -1) m.push_back("rotor.spin_sign = " + std::to_string(spin_sign) + ": must be +1 or -1");
  if (!(root_cutout >= 0)) m.push_back("rotor.root_cutout = " + num(root_cutout) + ": must be >= 0");
  if (!(hinge_offset >= 0) || !(hinge_offset < radius))
    m.push_back("rotor.hinge_offset = " + num(hinge_offset) + ": must be in [0, radius)");
  if (tip_loss == TipLossKind::kTipFactor && !(tip_factor > 0 && tip_factor <= 1))
    m.push_back("rotor.tip_factor = " + num(tip_factor) + ": must be in (0, 1]");
  if (azimuth_stations < 1) m.push_back("rotor.azimuth_stations = " + std::to_string(azimuth_stations) + ": must be >= 1");
  if (!(omega_floor > 0)) m.push_back("rotor.omega_floor = " + num(omega_floor) + ": must be > 0");
  if (elements.empty()) m.push_back("rotor.elements: must not be empty");
  if (airfoils.empty()) m.push_back("rotor.airfoils: must not be empty");
  for (size_t i = 0; i < airfoils.size(); ++i)
    if (!airfoils[i]) m.push_back("rotor.airfoils[" + std::to_string(i) + "]: null table");
  for (size_t i = 0; i < elements.size(); ++i) {
    const BladeElementSpec& e = elements[i];
    const std::string p = "rotor.elements[" + std::to_string(i) + "]";
    if (!(e.dr > 0)) m.push_back(p + ".dr = " + num(e.dr) + ": must be > 0");
    if (!(e.chord > 0)) m.push_back(p + ".chord = " + num(e.chord) + ": must be > 0");
    if (!(e.r - 0.5 * e.dr >= root_cutout - 1e-9 * radius))
      m.push_back(p + ".r = " + num(e.r) + ": element extends inside the root cutout " + num(root_cutout));
    if (!(e.r + 0.5 * e.dr <= radius * (1 + 1e-9))) m.push_back(p + ".r = " + num(e.r) + ": element extends beyond the tip");
    if (!std::isfinite(e.twist) || !std::isfinite(e.sweep) || std::abs(e.sweep) >= kPi / 2)
      m.push_back(p + ": twist and sweep must be finite, |sweep| < 90 deg");
    if (e.airfoil < 0 || e.airfoil >= static_cast<int>(airfoils.size()))
      m.push_back(p + ".airfoil = " + std::to_string(e.airfoil) + ": no such airfoil table");
  }
  return m;
}

RotorAeroModel::RotorAeroModel(RotorAeroParams params) : params_(std::move(params)) {
  const std::vector<std::string> errors = params_.Validate();
  if (!errors.empty()) {
    std::string msg = "RotorAeroModel: invalid parameters:";
    for (const std::string& e : errors) msg += "\n  " + e;
    throw std::invalid_argument(msg);
  }
  const double R = params_.radius;
  area_ = kPi * R * R;
  double sum_c = 0, sum_c3 = 0;
  for (const BladeElementSpec& e : params_.elements) {
    const double r_bar = e.r / R;
    if (e.sweep != 0) any_sweep_ = true;
    if (e.airfoil != params_.elements.front().airfoil) single_airfoil_ = false;
    double lift_factor = 1;
    if (params_.tip_loss == TipLossKind::kTipFactor)
      lift_factor = std::clamp((params_.tip_factor * R - (e.r - 0.5 * e.dr)) / e.dr, 0.0, 1.0);
    arr_.r.push_back(e.r);
    arr_.r_bar.push_back(r_bar);
    arr_.dr.push_back(e.dr);
    arr_.r_minus_e.push_back(e.r - params_.hinge_offset);
    arr_.twist.push_back(e.twist);
    arr_.cos_sweep.push_back(std::cos(e.sweep));
    arr_.sin_sweep.push_back(std::sin(e.sweep));
    arr_.half_c_dr.push_back(0.5 * e.chord * e.dr);
    arr_.lift_factor.push_back(lift_factor);
    arr_.tip_f_coef.push_back(0.5 * params_.n_blades * (1 - r_bar) / r_bar);
    arr_.chord.push_back(e.chord);
    arr_.table.push_back(params_.airfoils[e.airfoil].get());
    sum_c += e.chord * e.dr;
    sum_c3 += e.chord * e.r * e.r * e.dr;
  }
  solidity_ = params_.n_blades * sum_c / (kPi * R * R);
  solidity_t_ = 3 * params_.n_blades * sum_c3 / (kPi * R * R * R * R);
  const int M = params_.azimuth_stations;
  for (int j = 0; j < M; ++j) {
    st_cos_.push_back(std::cos(2 * kPi * j / M));
    st_sin_.push_back(std::sin(2 * kPi * j / M));
  }
}

double InnerRegionAreaFraction(const RotorAeroModel& model, double r_int) {
  const double R = model.radius();
  double boundary = std::clamp(r_int, 0.0, R);
  bool any_inside = false, all_inside = true;
  double edge = 0;
  const RotorAeroModel::ElementArrays& el = model.element_arrays();
  for (std::size_t k = 0; k < el.r.size(); ++k) {
    if (el.r[k] < r_int) {
      any_inside = true;
      edge = std::max(edge, el.r[k] + 0.5 * el.dr[k]);
    } else {
      all_inside = false;
    }
  }
  if (all_inside) return 1.0;
  if (any_inside) boundary = edge;
  return (boundary / R) * (boundary / R);
}

RotorAeroData::RotorAeroData(const RotorAeroModel& model)
    : blade_force_S(model.n_blades(), Eigen::Vector3d::Zero()),
      blade_moment_S(model.n_blades(), Eigen::Vector3d::Zero()),
      flap_moment(model.n_blades(), 0.0),
      element_thrust(model.n_elements(), 0.0),
      element_work(static_cast<size_t>(kWorkArrays) * model.n_elements(), 0.0) {}

namespace {

void Finish(const RotorAeroModel& model, const RotorAeroInputs& in, double omega_ref, RotorAeroLoads& L,
            double p_ind, double p_prof, double cm_sum, double cl_sum, double thrust_inner) {
  const double R = model.radius();
  L.thrust = -L.force_S.z();
  L.torque = -model.params().spin_sign * (L.moment_S.dot(Eigen::Vector3d(0, 0, -1)));
  L.power_shaft = L.torque * in.omega;
  L.power_induced = p_ind;
  L.power_profile = p_prof;
  const double vt = omega_ref * R;
  const double norm = in.density * model.disk_area() * vt * vt;
  if (norm > 0) {
    L.C_T = L.thrust / norm;
    L.C_T_inner = thrust_inner / norm;
    L.C_M_S = cm_sum / (norm * R);
    L.C_L_S = cl_sum / (norm * R);
  } else {
    L.C_T = L.C_T_inner = L.C_M_S = L.C_L_S = 0;
  }
}

}  // namespace

void CalcBladeResolved(const RotorAeroModel& model, RotorAeroData& data, const RotorAeroInputs& in) {
  const RotorAeroParams& p = model.params();
  const double omega_ref = std::max(in.omega, p.omega_floor);
  const RotorConsts rc{static_cast<double>(p.spin_sign), in.density, 1.0 / in.speed_of_sound, in.omega,
                       p.hinge_offset};
  RotorAeroLoads& L = data.loads;
  L.force_S.setZero();
  L.moment_S.setZero();
  double p_ind = 0, p_prof = 0, cm = 0, cl = 0, t_in = 0;
  const int nb = p.n_blades;
  const double dpsi = 2 * kPi / nb;
  const double c0 = std::cos(in.psi), s0 = std::sin(in.psi);
  const double cd = std::cos(dpsi), sd = std::sin(dpsi);
  double c = c0, sn = s0;
  for (int k = 0; k < nb; ++k) {
    const double beta = in.flap_angle.empty() ? 0.0 : in.flap_angle[k];
    const double beta_dot = in.flap_rate.empty() ? 0.0 : in.flap_rate[k];
    const double cb = beta == 0 ? 1.0 : std::cos(beta), sb = beta == 0 ? 0.0 : std::sin(beta);
    const BladeSums S = EvalBlade(model, in, rc, c, sn, cb, sb, beta_dot, omega_ref * p.radius,
                                  data.element_work.data(), k == 0 ? data.element_thrust.data() : nullptr);
    BladeToS(S, rc.s, c, sn, data.blade_force_S[k], data.blade_moment_S[k]);
    data.flap_moment[k] = S.flap;
    L.force_S += data.blade_force_S[k];
    L.moment_S += data.blade_moment_S[k];
    p_ind += S.p_ind;
    p_prof += S.p_prof;
    t_in += S.fu_inner;
    cm += S.a_fu * c;
    cl += S.a_fu * sn;
    CountValidity(S, model.n_elements(), in.monitor_validity, data.validity);
    // next blade azimuth by rotation (no trig per blade)
    const double cn = c * cd - sn * sd;
    sn = sn * cd + c * sd;
    c = cn;
  }
  Finish(model, in, omega_ref, L, p_ind, p_prof, cm, cl, t_in);
}

void CalcAzimuthAveraged(const RotorAeroModel& model, RotorAeroData& data, const RotorAeroInputs& in) {
  const RotorAeroParams& p = model.params();
  const double omega_ref = std::max(in.omega, p.omega_floor);
  const RotorConsts rc{static_cast<double>(p.spin_sign), in.density, 1.0 / in.speed_of_sound, in.omega,
                       p.hinge_offset};
  const double beta = in.flap_angle.empty() ? 0.0 : in.flap_angle[0];
  const double beta_dot = in.flap_rate.empty() ? 0.0 : in.flap_rate[0];
  const double cb = std::cos(beta), sb = std::sin(beta);
  Eigen::Vector3d f_sum = Eigen::Vector3d::Zero(), m_sum = Eigen::Vector3d::Zero(), f, m;
  double flap = 0, p_ind = 0, p_prof = 0, cm = 0, cl = 0, t_in = 0;
  const int M = p.azimuth_stations;
  for (int j = 0; j < M; ++j) {
    const double c = model.station_cos()[j], sn = model.station_sin()[j];
    const BladeSums S = EvalBlade(model, in, rc, c, sn, cb, sb, beta_dot, omega_ref * p.radius,
                                  data.element_work.data(), nullptr);
    BladeToS(S, rc.s, c, sn, f, m);
    f_sum += f;
    m_sum += m;
    flap += S.flap;
    p_ind += S.p_ind;
    p_prof += S.p_prof;
    t_in += S.fu_inner;
    cm += S.a_fu * c;
    cl += S.a_fu * sn;
    CountValidity(S, model.n_elements(), in.monitor_validity, data.validity);
  }
  const double w = 1.0 / M, nb = p.n_blades;
  RotorAeroLoads& L = data.loads;
  L.force_S = nb * w * f_sum;
  L.moment_S = nb * w * m_sum;
  for (int k = 0; k < p.n_blades; ++k) {
    data.blade_force_S[k] = w * f_sum;
    data.blade_moment_S[k] = w * m_sum;
    data.flap_moment[k] = w * flap;
  }
  Finish(model, in, omega_ref, L, nb * w * p_ind, nb * w * p_prof, nb * w * cm, nb * w * cl, nb * w * t_in);
}

}  // namespace rotorsweep::aero
