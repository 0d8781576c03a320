#include "core/aero/airfoil_table.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/config/trim.h"
#include "core/math/constants.h"

namespace rotorsweep::aero {
namespace {

using rotorsweep::math::kPi;
constexpr double kDeg = kPi / 180.0;

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(s);
  while (std::getline(in, cell, ',')) out.emplace_back(config::Trim(cell));
  if (!s.empty() && s.back() == ',') out.push_back("");
  return out;
}

std::string Num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

[[noreturn]] void Fail(const std::string& src, int line, const std::string& what) {
  throw std::runtime_error(src + ":" + std::to_string(line) + ": " + what);
}

double ParseNumber(const std::string& cell, const std::string& src, int line, const std::string& col) {
  if (cell.empty()) Fail(src, line, "column '" + col + "' is empty");
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(cell, &used);
  } catch (const std::exception&) {
    Fail(src, line, "column '" + col + "': cannot parse '" + cell + "' as a number");
  }
  if (used != cell.size()) Fail(src, line, "column '" + col + "': trailing characters in '" + cell + "'");
  if (!std::isfinite(v)) Fail(src, line, "column '" + col + "': value '" + cell + "' is not finite");
  return v;
}

// Linear interpolation in a strictly increasing abscissa (caller guarantees range).
double Interp(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  auto it = std::upper_bound(x.begin(), x.end(), xq);
  size_t k = static_cast<size_t>(it - x.begin());
  if (k == 0) k = 1;
  if (k >= x.size()) k = x.size() - 1;
  const double t = (xq - x[k - 1]) / (x[k] - x[k - 1]);
  return y[k - 1] + t * (y[k] - y[k - 1]);
}

}  // namespace

AirfoilTable AirfoilTable::FromCsvFile(const std::string& path, AirfoilExtensionOptions options) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open airfoil table");
  std::stringstream ss;
  ss << in.rdbuf();
  return FromCsvText(ss.str(), path, options);
}

AirfoilTable AirfoilTable::FromCsvText(const std::string& text, const std::string& src,
                                       AirfoilExtensionOptions options) {
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  int col_mach = -1, col_alpha = -1, col_cl = -1, col_cd = -1, col_cm = -1;
  size_t n_cols = 0;
  bool have_header = false;
  std::vector<AirfoilRow> rows;
  std::vector<int> row_first_line;  // line where each Mach row starts
  while (std::getline(in, raw)) {
    ++line;
    const std::string s(config::Trim(raw));
    if (s.empty()) continue;
    if (s[0] == '#') {
      // directive "# @key = value"
      std::string body(config::Trim(s.substr(1)));
      if (!body.empty() && body[0] == '@') {
        const size_t eq = body.find('=');
        if (eq == std::string::npos) Fail(src, line, "directive '" + body + "' has no '='");
        const std::string key(config::Trim(body.substr(1, eq - 1)));
        const double v = ParseNumber(std::string(config::Trim(body.substr(eq + 1))), src, line, "@" + key);
        if (key == "cd_max") options.cd_max = v;
        else if (key == "cd_rev") options.cd_rev = v;
        else if (key == "alpha_stall_pos_deg") options.alpha_stall_pos = v * kDeg;
        else if (key == "alpha_stall_neg_deg") options.alpha_stall_neg = v * kDeg;
        else if (key == "alpha_step_deg") options.alpha_step = v * kDeg;
        else if (key == "mach_measured_min") options.mach_measured_min = v;
        else if (key == "mach_measured_max") options.mach_measured_max = v;
        else if (key == "reynolds_min") options.reynolds_min = v;
        else if (key == "reynolds_max") options.reynolds_max = v;
        else
          Fail(src, line, "unknown directive '@" + key +
                              "' (known: cd_max, cd_rev, alpha_stall_pos_deg, alpha_stall_neg_deg, alpha_step_deg, "
                              "mach_measured_min, mach_measured_max, reynolds_min, reynolds_max)");
      }
      continue;
    }
    const std::vector<std::string> cells = SplitCommas(s);
    if (!have_header) {
      for (size_t k = 0; k < cells.size(); ++k) {
        const std::string& c = cells[k];
        int* slot = c == "mach" ? &col_mach : c == "alpha_deg" ? &col_alpha : c == "cl" ? &col_cl
                  : c == "cd" ? &col_cd : c == "cm" ? &col_cm : nullptr;
        if (slot) {
          if (*slot >= 0) Fail(src, line, "header: column '" + c + "' appears twice");
          *slot = static_cast<int>(k);
        }
      }
      std::string missing;
      if (col_mach < 0) missing += " mach";
      if (col_alpha < 0) missing += " alpha_deg";
      if (col_cl < 0) missing += " cl";
      if (col_cd < 0) missing += " cd";
      if (col_cm < 0) missing += " cm";
      if (!missing.empty())
        Fail(src, line, "header is missing column(s):" + missing + " (expected mach,alpha_deg,cl,cd,cm)");
      n_cols = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != n_cols)
      Fail(src, line, "expected " + std::to_string(n_cols) + " columns, found " + std::to_string(cells.size()));
    const double mach = ParseNumber(cells[col_mach], src, line, "mach");
    const double alpha = ParseNumber(cells[col_alpha], src, line, "alpha_deg") * kDeg;
    const double cl = ParseNumber(cells[col_cl], src, line, "cl");
    const double cd = ParseNumber(cells[col_cd], src, line, "cd");
    const double cm = ParseNumber(cells[col_cm], src, line, "cm");
    if (rows.empty() || mach != rows.back().mach) {
      if (!rows.empty() && mach < rows.back().mach)
        Fail(src, line, "mach " + cells[col_mach] + " is not increasing (rows must be sorted by mach, then alpha)");
      if (!rows.empty()) {
        for (const AirfoilRow& r : rows)
          if (r.mach == mach) Fail(src, line, "mach " + cells[col_mach] + " appears in two separate blocks");
      }
      // the previous block must be complete before a new one starts
      if (rows.size() >= 2 && rows.back().alpha.size() != rows.front().alpha.size())
        Fail(src, line - 1, "hole in the grid: mach " + Num(rows.back().mach) + " has " +
                                std::to_string(rows.back().alpha.size()) + " angles, mach " +
                                Num(rows.front().mach) + " has " +
                                std::to_string(rows.front().alpha.size()));
      rows.push_back(AirfoilRow{mach, {}, {}, {}, {}});
      row_first_line.push_back(line);
    }
    AirfoilRow& r = rows.back();
    if (!r.alpha.empty() && alpha <= r.alpha.back())
      Fail(src, line, "alpha_deg " + cells[col_alpha] + (alpha == r.alpha.back() ? " is a duplicate" : " is not increasing") +
                          " within mach " + cells[col_mach]);
    if (rows.size() >= 2) {
      const AirfoilRow& first = rows.front();
      const size_t k = r.alpha.size();
      if (k >= first.alpha.size() || std::abs(first.alpha[k] - alpha) > 1e-12)
        Fail(src, line, "hole in the grid: alpha_deg " + cells[col_alpha] + " at mach " + cells[col_mach] +
                            " does not match the angles of mach " + Num(first.mach));
    }
    r.alpha.push_back(alpha);
    r.cl.push_back(cl);
    r.cd.push_back(cd);
    r.cm.push_back(cm);
  }
  if (!have_header) Fail(src, line, "no header line (expected mach,alpha_deg,cl,cd,cm)");
  if (rows.empty()) Fail(src, line, "no data rows");
  if (rows.size() >= 2 && rows.back().alpha.size() != rows.front().alpha.size())
    Fail(src, line, "hole in the grid: last mach " + Num(rows.back().mach) + " has " +
                        std::to_string(rows.back().alpha.size()) + " angles, mach " +
                        Num(rows.front().mach) + " has " + std::to_string(rows.front().alpha.size()));
  try {
    return FromRows(std::move(rows), options, src);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(src + ": " + e.what());
  }
}

AirfoilTable AirfoilTable::FromRows(std::vector<AirfoilRow> rows, const AirfoilExtensionOptions& options,
                                    const std::string& name) {
  if (rows.empty()) throw std::invalid_argument("airfoil table '" + name + "': no rows");
  if (!(options.cd_max > 0) || !std::isfinite(options.cd_max))
    throw std::invalid_argument("airfoil table '" + name + "': cd_max must be > 0");
  if (!(options.cd_rev >= 0) || !std::isfinite(options.cd_rev))
    throw std::invalid_argument("airfoil table '" + name + "': cd_rev must be >= 0");
  const double n_steps = 2 * kPi / options.alpha_step;
  if (!(options.alpha_step > 0) || std::abs(n_steps - std::round(n_steps)) > 1e-6 || n_steps > 1e6)
    throw std::invalid_argument("airfoil table '" + name + "': alpha_step must divide 360 deg");
  for (size_t j = 0; j < rows.size(); ++j) {
    const AirfoilRow& r = rows[j];
    if (j > 0 && !(r.mach > rows[j - 1].mach))
      throw std::invalid_argument("airfoil table '" + name + "': Mach rows not strictly increasing");
    if (r.alpha.size() < 2 || r.cl.size() != r.alpha.size() || r.cd.size() != r.alpha.size() ||
        r.cm.size() != r.alpha.size())
      throw std::invalid_argument("airfoil table '" + name + "': each Mach row needs >= 2 angles with cl, cd, cm");
    for (size_t k = 0; k < r.alpha.size(); ++k) {
      if (!std::isfinite(r.alpha[k]) || !std::isfinite(r.cl[k]) || !std::isfinite(r.cd[k]) || !std::isfinite(r.cm[k]))
        throw std::invalid_argument("airfoil table '" + name + "': non-finite value");
      if (k > 0 && !(r.alpha[k] > r.alpha[k - 1]))
        throw std::invalid_argument("airfoil table '" + name + "': alpha not strictly increasing");
    }
    if (!(r.alpha.front() <= -kDeg + 1e-12 && r.alpha.back() >= kDeg - 1e-12))
      throw std::invalid_argument("airfoil table '" + name + "': measured alpha range must contain [-1, 1] deg "
                                  "(the Viterna-Corrigan extension is singular at 0)");
    if (r.alpha.front() < -kPi / 2 || r.alpha.back() > kPi / 2)
      throw std::invalid_argument("airfoil table '" + name + "': measured alpha range must lie inside [-90, 90] deg");
  }
  AirfoilTable t;
  t.name_ = name;
  t.options_ = options;
  t.rows_ = std::move(rows);
  t.Build();
  return t;
}

AirfoilTable AirfoilTable::Linear(double cl_alpha, double cd0, double cd2, double alpha0, double alpha_max,
                                  AirfoilExtensionOptions options) {
  if (!std::isfinite(cl_alpha) || !std::isfinite(cd0) || !std::isfinite(cd2) || !std::isfinite(alpha0) ||
      !(alpha_max > 0))
    throw std::invalid_argument("AirfoilTable::Linear: arguments must be finite, alpha_max > 0");
  AirfoilRow r;
  r.mach = 0;
  if (alpha_max >= kPi - 1e-12) {
    // linear law everywhere: sample on the fine grid itself (exact under linear interpolation of cl;
    // cd is quadratic, so it carries an O(step^2) interpolation error)
    AirfoilTable t;
    t.name_ = "linear";
    t.options_ = options;
    const int n = static_cast<int>(std::lround(2 * kPi / options.alpha_step)) + 1;
    r.alpha.resize(n);
    r.cl.resize(n);
    r.cd.resize(n);
    r.cm.assign(n, 0.0);
    for (int i = 0; i < n; ++i) {
      const double a = -kPi + i * options.alpha_step;
      r.alpha[i] = a;
      r.cl[i] = cl_alpha * (a - alpha0);
      r.cd[i] = cd0 + cd2 * (a - alpha0) * (a - alpha0);
    }
    t.rows_.push_back(std::move(r));
    t.mach_ = {0.0};
    t.n_mach_ = 1;
    t.n_alpha_ = n;
    t.inv_step_ = 1.0 / options.alpha_step;
    t.grid_.resize(3 * static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      t.grid_[3 * i + 0] = t.rows_[0].cl[i];
      t.grid_[3 * i + 1] = t.rows_[0].cd[i];
      t.grid_[3 * i + 2] = 0;
    }
    return t;
  }
  const int n = std::max(3, static_cast<int>(std::ceil(2 * alpha_max / options.alpha_step)) + 1);
  for (int i = 0; i < n; ++i) {
    const double a = -alpha_max + 2 * alpha_max * i / (n - 1);
    r.alpha.push_back(a);
    r.cl.push_back(cl_alpha * (a - alpha0));
    r.cd.push_back(cd0 + cd2 * (a - alpha0) * (a - alpha0));
    r.cm.push_back(0);
  }
  std::vector<AirfoilRow> rows;
  rows.push_back(std::move(r));
  return FromRows(std::move(rows), options, "linear");
}

AirfoilCoefficients AirfoilTable::EvaluateRow(const AirfoilRow& row, double a) const {
  const double cd_max = options_.cd_max;
  const double a_lo = row.alpha.front(), a_hi = row.alpha.back();
  if (a >= a_lo && a <= a_hi) return {Interp(row.alpha, row.cl, a), Interp(row.alpha, row.cd, a), Interp(row.alpha, row.cm, a)};
  const bool pos = a > a_hi;
  const size_t n = row.alpha.size();
  // edge values and slopes of the last measured segment
  const size_t k1 = pos ? n - 1 : 0, k0 = pos ? n - 2 : 1;
  const double a_e = row.alpha[k1];
  const double dcl = (row.cl[k1] - row.cl[k0]) / (row.alpha[k1] - row.alpha[k0]);
  const double dcd = (row.cd[k1] - row.cd[k0]) / (row.alpha[k1] - row.alpha[k0]);
  double a_s = pos ? std::max(a_e, std::min(options_.alpha_stall_pos, 80 * kDeg))
                   : std::min(a_e, std::max(options_.alpha_stall_neg, -80 * kDeg));
  const double cm_e = row.cm[k1];
  auto linear_ext = [&](double x) {
    const double cl = row.cl[k1] + dcl * (x - a_e);
    const double cd = std::max(row.cd[k1], row.cd[k1] + dcd * (x - a_e));
    return AirfoilCoefficients{cl, cd, cm_e};
  };
  if ((pos && a <= a_s) || (!pos && a >= a_s)) return linear_ext(a);
  const AirfoilCoefficients st = linear_ext(a_s);
  const double cm_fp_s = -cd_max * std::sin(a_s) * 0.5 * std::abs(a_s) / kPi;
  const double cm_fp = -cd_max * std::sin(a) * 0.5 * std::abs(a) / kPi;
  if (std::abs(a) <= kPi / 2) {
    const double ss = std::sin(a_s), cs = std::cos(a_s);
    const double B1 = cd_max, B2 = (st.cd - cd_max * ss * ss) / cs;
    const double A1 = cd_max / 2, A2 = (st.cl - cd_max * ss * cs) * ss / (cs * cs);
    const double sa = std::sin(a), ca = std::cos(a);
    const double w = (ca / cs) * (ca / cs);
    return {A1 * std::sin(2 * a) + A2 * ca * ca / sa, B1 * sa * sa + B2 * ca, cm_fp + (st.cm - cm_fp_s) * w};
  }
  const double sa = std::sin(a), ca = std::cos(a);
  return {cd_max * sa * ca, options_.cd_rev + (cd_max - options_.cd_rev) * sa * sa, cm_fp};
}

AirfoilCoefficients AirfoilTable::EvaluateSource(double mach, double alpha) const {
  if (alpha >= kPi || alpha < -kPi) alpha -= 2 * kPi * std::floor((alpha + kPi) / (2 * kPi));
  if (rows_.size() == 1 || mach <= rows_.front().mach) return EvaluateRow(rows_.front(), alpha);
  if (mach >= rows_.back().mach) return EvaluateRow(rows_.back(), alpha);
  size_t j = 0;
  while (mach > rows_[j + 1].mach) ++j;
  const double u = (mach - rows_[j].mach) / (rows_[j + 1].mach - rows_[j].mach);
  const AirfoilCoefficients c0 = EvaluateRow(rows_[j], alpha), c1 = EvaluateRow(rows_[j + 1], alpha);
  return {c0.cl + u * (c1.cl - c0.cl), c0.cd + u * (c1.cd - c0.cd), c0.cm + u * (c1.cm - c0.cm)};
}

void AirfoilTable::Build() {
  n_mach_ = static_cast<int>(rows_.size());
  mach_.clear();
  inv_dmach_.clear();
  for (int j = 0; j < n_mach_; ++j) {
    mach_.push_back(rows_[j].mach);
    if (j + 1 < n_mach_) inv_dmach_.push_back(1.0 / (rows_[j + 1].mach - rows_[j].mach));
  }
  // uniform Mach buckets for the O(1) segment search
  bucket_.clear();
  if (n_mach_ > 1) {
    double min_seg = mach_[1] - mach_[0];
    for (int j = 1; j + 1 < n_mach_; ++j) min_seg = std::min(min_seg, mach_[j + 1] - mach_[j]);
    const double span = mach_[n_mach_ - 1] - mach_[0];
    n_bucket_ = std::min(100000, static_cast<int>(std::ceil(span / min_seg)) + 1);
    inv_bucket_ = n_bucket_ / span;
    for (int b = 0; b < n_bucket_; ++b) {
      const double m = mach_[0] + b / inv_bucket_;
      int j = 0;
      while (j + 2 < n_mach_ && m >= mach_[j + 1]) ++j;
      bucket_.push_back(j);
    }
  }
  // where the data end (the monitors' limits)
  validity_.alpha_min = -kPi;
  validity_.alpha_max = kPi;
  for (const AirfoilRow& r : rows_) {
    validity_.alpha_min = std::max(validity_.alpha_min, r.alpha.front());
    validity_.alpha_max = std::min(validity_.alpha_max, r.alpha.back());
  }
  validity_.stall_pos = std::max(validity_.alpha_max, std::min(options_.alpha_stall_pos, 80 * kDeg));
  validity_.stall_neg = std::min(validity_.alpha_min, std::max(options_.alpha_stall_neg, -80 * kDeg));
  validity_.mach_min = std::isnan(options_.mach_measured_min) ? mach_.front() : options_.mach_measured_min;
  validity_.mach_max = std::isnan(options_.mach_measured_max) ? mach_.back() : options_.mach_measured_max;
  validity_.reynolds_min = options_.reynolds_min;
  validity_.reynolds_max = options_.reynolds_max;

  n_alpha_ = static_cast<int>(std::lround(2 * kPi / options_.alpha_step)) + 1;
  inv_step_ = 1.0 / options_.alpha_step;
  grid_.assign(3 * static_cast<size_t>(n_alpha_) * n_mach_, 0.0);
  for (int j = 0; j < n_mach_; ++j) {
    for (int i = 0; i < n_alpha_; ++i) {
      const double a = -kPi + i * options_.alpha_step;
      const AirfoilCoefficients c = EvaluateRow(rows_[j], std::min(a, kPi));
      double* p = &grid_[3 * (static_cast<size_t>(j) * n_alpha_ + i)];
      p[0] = c.cl;
      p[1] = c.cd;
      p[2] = c.cm;
    }
  }
}

}  // namespace rotorsweep::aero
