#include "core/environment/terrain.h"

#include "core/environment/dem.h"

#include <algorithm>
#include <cmath>
#include <Eigen/Cholesky>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace rotorsweep::environment {
namespace {

void RequireFinite(double v, std::size_t k, const char* field) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument("TerrainModel.components[" + std::to_string(k) + "]." + field +
                                " = " + std::to_string(v) + ": must be finite");
  }
}

void Fail(std::size_t k, const char* field, double v, const char* rule) {
  throw std::invalid_argument("TerrainModel.components[" + std::to_string(k) + "]." + field +
                              " = " + std::to_string(v) + ": " + rule);
}

struct Validator {
  std::size_t k;
  void operator()(const FlatTerrain& t) const { RequireFinite(t.elevation, k, "elevation"); }
  void operator()(const PlaneTerrain& t) const {
    RequireFinite(t.elevation, k, "elevation");
    RequireFinite(t.downhill_azimuth, k, "downhill_azimuth");
    if (!(t.slope >= 0.0 && t.slope < 0.5 * std::numbers::pi)) {
      Fail(k, "slope", t.slope, "must be in [0, pi/2) rad");
    }
  }
  void operator()(const SinusoidTerrain& t) const {
    RequireFinite(t.amplitude, k, "amplitude");
    RequireFinite(t.direction, k, "direction");
    RequireFinite(t.phase, k, "phase");
    if (!(std::isfinite(t.wavelength) && t.wavelength > 0.0)) {
      Fail(k, "wavelength", t.wavelength, "must be finite and > 0");
    }
  }
  void operator()(const GridTerrain& t) const {
    RequireFinite(t.origin_north, k, "origin_north");
    RequireFinite(t.origin_east, k, "origin_east");
    if (!(std::isfinite(t.spacing_north) && t.spacing_north > 0.0)) {
      Fail(k, "spacing_north", t.spacing_north, "must be finite and > 0");
    }
    if (!(std::isfinite(t.spacing_east) && t.spacing_east > 0.0)) {
      Fail(k, "spacing_east", t.spacing_east, "must be finite and > 0");
    }
    if (t.rows < 2) Fail(k, "rows", t.rows, "must be >= 2");
    if (t.cols < 2) Fail(k, "cols", t.cols, "must be >= 2");
    if (t.heights.size() != static_cast<std::size_t>(t.rows) * static_cast<std::size_t>(t.cols)) {
      Fail(k, "heights.size()", static_cast<double>(t.heights.size()), "must equal rows * cols");
    }
    for (double h : t.heights) RequireFinite(h, k, "heights[]");
  }
  void operator()(const DemTerrain& t) const {
    if (!t.raster) throw std::invalid_argument("TerrainModel.components[" + std::to_string(k) + "]: DEM not opened");
  }
};

// Height and gradient (dh/dN, dh/dE) of one component.
struct Evaluator {
  double n, e;
  double* grad;  // [2], accumulated
  bool need_gradient = true;  // false: a DEM skips its derivative (the analytic ones cost nothing)
  double operator()(const FlatTerrain& t) const { return t.elevation; }
  double operator()(const PlaneTerrain& t) const {
    const double s = std::tan(t.slope);
    const double c = std::cos(t.downhill_azimuth), d = std::sin(t.downhill_azimuth);
    grad[0] -= s * c;
    grad[1] -= s * d;
    return t.elevation - s * (n * c + e * d);
  }
  double operator()(const SinusoidTerrain& t) const {
    const double c = std::cos(t.direction), d = std::sin(t.direction);
    const double kw = 2.0 * std::numbers::pi / t.wavelength;
    const double arg = kw * (n * c + e * d) + t.phase;
    const double dh_ds = t.amplitude * kw * std::cos(arg);
    grad[0] += dh_ds * c;
    grad[1] += dh_ds * d;
    return t.amplitude * std::sin(arg);
  }
  double operator()(const GridTerrain& t) const {
    // Fractional indices, clamped to the grid.
    const double fi_raw = (n - t.origin_north) / t.spacing_north;
    const double fj_raw = (e - t.origin_east) / t.spacing_east;
    const double fi = std::clamp(fi_raw, 0.0, static_cast<double>(t.rows - 1));
    const double fj = std::clamp(fj_raw, 0.0, static_cast<double>(t.cols - 1));
    const int i = std::min(static_cast<int>(fi), t.rows - 2);
    const int j = std::min(static_cast<int>(fj), t.cols - 2);
    const double u = fi - i, v = fj - j;
    const std::size_t c = static_cast<std::size_t>(t.cols);
    const double h00 = t.heights[i * c + j], h01 = t.heights[i * c + j + 1];
    const double h10 = t.heights[(i + 1) * c + j], h11 = t.heights[(i + 1) * c + j + 1];
    const bool inside_n = fi_raw >= 0.0 && fi_raw <= t.rows - 1;
    const bool inside_e = fj_raw >= 0.0 && fj_raw <= t.cols - 1;
    if (inside_n) grad[0] += ((1 - v) * (h10 - h00) + v * (h11 - h01)) / t.spacing_north;
    if (inside_e) grad[1] += ((1 - u) * (h01 - h00) + u * (h11 - h10)) / t.spacing_east;
    return (1 - u) * (1 - v) * h00 + (1 - u) * v * h01 + u * (1 - v) * h10 + u * v * h11;
  }
  double operator()(const DemTerrain& t) const {
    if (!need_gradient) return t.raster->Height(n, e, nullptr, nullptr);
    double dn = 0, de = 0;
    const double h = t.raster->Height(n, e, &dn, &de);
    grad[0] += dn;
    grad[1] += de;
    return h;
  }
};

}  // namespace

TerrainModel::TerrainModel(std::vector<TerrainComponent> components)
    : components_(std::move(components)) {
  if (components_.empty()) {
    throw std::invalid_argument("TerrainModel: needs at least one component");
  }
  for (std::size_t k = 0; k < components_.size(); ++k) std::visit(Validator{k}, components_[k]);
}

PlaneTerrain MakePlaneFromGradient(double elevation, double dh_dn, double dh_de) {
  PlaneTerrain p;
  p.elevation = elevation;
  const double g = std::hypot(dh_dn, dh_de);
  p.slope = std::atan(g);
  p.downhill_azimuth = (g > 0.0) ? std::atan2(-dh_de, -dh_dn) : 0.0;
  return p;
}

TerrainPoint CalcTerrain(const TerrainModel& model, double north, double east) {
  TerrainPoint p;
  double grad[2] = {0.0, 0.0};
  double h = 0.0;
  for (const TerrainComponent& c : model.components()) {
    h += std::visit(Evaluator{north, east, grad, true}, c);
  }
  p.height = h;
  p.gradient = Eigen::Vector2d(grad[0], grad[1]);
  p.normal_W = Eigen::Vector3d(-grad[0], -grad[1], -1.0).normalized();
  return p;
}

TerrainSite CalcTerrainSite(const TerrainModel& model, double north, double east, double radius) {
  constexpr int kRings = 6;
  // Points relative to the centre, and the normal equations of h = a + b dN + c dE.
  double s1 = 0, sn = 0, se = 0, snn = 0, see = 0, sne = 0, sh = 0, snh = 0, seh = 0;
  auto sample = [&](auto&& visit) {
    visit(0.0, 0.0);
    for (int k = 1; k <= kRings; ++k) {
      const double r = radius * k / kRings;
      for (int j = 0; j < 8 * k; ++j) {
        const double a = 2.0 * std::numbers::pi * j / (8 * k);
        visit(r * std::cos(a), r * std::sin(a));
      }
    }
  };
  sample([&](double dn, double de) {
    const double h = CalcTerrainHeight(model, north + dn, east + de);
    s1 += 1, sn += dn, se += de, snn += dn * dn, see += de * de, sne += dn * de;
    sh += h, snh += dn * h, seh += de * h;
  });
  Eigen::Matrix3d A;
  A << s1, sn, se, sn, snn, sne, se, sne, see;
  const Eigen::Vector3d x = A.ldlt().solve(Eigen::Vector3d(sh, snh, seh));
  double lo = INFINITY, hi = -INFINITY;
  sample([&](double dn, double de) {
    const double res = CalcTerrainHeight(model, north + dn, east + de) - (x(0) + x(1) * dn + x(2) * de);
    lo = std::min(lo, res);
    hi = std::max(hi, res);
  });
  TerrainSite site;
  site.slope = std::atan(std::hypot(x(1), x(2)));
  site.roughness = hi - lo;
  if (!std::isfinite(sh)) site.slope = site.roughness = std::numeric_limits<double>::quiet_NaN();
  return site;
}

double CalcTerrainHeight(const TerrainModel& model, double north, double east) {
  double grad[2] = {0.0, 0.0};
  double h = 0.0;
  for (const TerrainComponent& c : model.components()) {
    h += std::visit(Evaluator{north, east, grad, false}, c);
  }
  return h;
}

namespace {

struct UpperBounder {
  double n, e, r;
  double operator()(const FlatTerrain& t) const { return t.elevation; }
  double operator()(const PlaneTerrain& t) const {
    const double s = std::tan(t.slope);
    return t.elevation - s * (n * std::cos(t.downhill_azimuth) + e * std::sin(t.downhill_azimuth)) + std::abs(s) * r;
  }
  double operator()(const SinusoidTerrain& t) const { return std::abs(t.amplitude); }
  double operator()(const GridTerrain& t) const {
    // The bilinear patch never exceeds its corners: the largest height of the cells touched.
    auto span = [](double lo, double hi, int size, int& i0, int& i1) {
      const double a = std::clamp(lo, 0.0, size - 1.0), b = std::clamp(hi, 0.0, size - 1.0);
      i0 = std::min(static_cast<int>(a), size - 2);
      i1 = std::min(static_cast<int>(b), size - 2) + 1;
    };
    int i0, i1, j0, j1;
    span((n - r - t.origin_north) / t.spacing_north, (n + r - t.origin_north) / t.spacing_north, t.rows, i0, i1);
    span((e - r - t.origin_east) / t.spacing_east, (e + r - t.origin_east) / t.spacing_east, t.cols, j0, j1);
    double hi = -INFINITY;
    const std::size_t c = static_cast<std::size_t>(t.cols);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) hi = std::max(hi, t.heights[i * c + j]);
    return hi;
  }
  double operator()(const DemTerrain& t) const { return t.raster->UpperBound(n, e, r); }
};

}  // namespace

double CalcTerrainUpperBound(const TerrainModel& model, double north, double east, double radius) {
  double h = 0.0;
  for (const TerrainComponent& c : model.components()) h += std::visit(UpperBounder{north, east, radius}, c);
  return h;
}

GridTerrain ParseGridTerrain(const std::string& text, const std::string& source_name) {
  GridTerrain g;
  bool have_on = false, have_oe = false, have_sn = false, have_se = false;
  bool have_rows = false, have_cols = false;
  std::size_t expected = 0;
  bool in_data = false;
  int line_no = 0;
  auto fail = [&](const std::string& msg) {
    throw std::runtime_error(source_name + ":" + std::to_string(line_no) + ": " + msg);
  };
  auto parse_number = [&](const std::string& tok, const char* what) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || !std::isfinite(v)) {
      fail(std::string("bad ") + what + " '" + tok + "': expected a finite number");
    }
    return v;
  };
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream ls(line);
    std::string tok;
    if (!in_data) {
      if (!(ls >> tok)) continue;
      const bool is_key = std::isalpha(static_cast<unsigned char>(tok[0])) || tok[0] == '_';
      if (is_key) {
        std::string value, extra;
        if (!(ls >> value)) fail("header key '" + tok + "' has no value");
        if (ls >> extra) fail("header key '" + tok + "' has more than one value");
        if (tok == "origin_north") {
          g.origin_north = parse_number(value, "origin_north");
          have_on = true;
        } else if (tok == "origin_east") {
          g.origin_east = parse_number(value, "origin_east");
          have_oe = true;
        } else if (tok == "spacing") {
          g.spacing_north = g.spacing_east = parse_number(value, "spacing");
          have_sn = have_se = true;
        } else if (tok == "spacing_north") {
          g.spacing_north = parse_number(value, "spacing_north");
          have_sn = true;
        } else if (tok == "spacing_east") {
          g.spacing_east = parse_number(value, "spacing_east");
          have_se = true;
        } else if (tok == "rows" || tok == "cols") {
          const double v = parse_number(value, tok.c_str());
          if (v != std::floor(v) || v < 2 || v > 1e8) fail(tok + " must be an integer >= 2");
          (tok == "rows" ? g.rows : g.cols) = static_cast<int>(v);
          (tok == "rows" ? have_rows : have_cols) = true;
        } else {
          fail("unknown header key '" + tok +
               "' (expected origin_north, origin_east, spacing, spacing_north, spacing_east, "
               "rows, cols)");
        }
        if ((tok == "spacing" || tok == "spacing_north" || tok == "spacing_east") &&
            !((tok == "spacing_east" ? g.spacing_east : g.spacing_north) > 0.0)) {
          fail(tok + " must be > 0");
        }
        continue;
      }
      // First numeric token: the header must be complete.
      std::string missing;
      if (!have_on) missing += " origin_north";
      if (!have_oe) missing += " origin_east";
      if (!have_sn) missing += " spacing_north";
      if (!have_se) missing += " spacing_east";
      if (!have_rows) missing += " rows";
      if (!have_cols) missing += " cols";
      if (!missing.empty()) fail("elevation data before the header is complete; missing:" + missing);
      in_data = true;
      expected = static_cast<std::size_t>(g.rows) * static_cast<std::size_t>(g.cols);
      g.heights.reserve(expected);
      if (g.heights.size() >= expected) fail("more than rows * cols elevations");
      g.heights.push_back(parse_number(tok, "elevation"));
    }
    while (ls >> tok) {
      if (g.heights.size() >= expected) {
        fail("more than rows * cols = " + std::to_string(expected) + " elevations");
      }
      g.heights.push_back(parse_number(tok, "elevation"));
    }
  }
  if (!in_data) fail("no elevation data (header incomplete or file empty)");
  if (g.heights.size() != expected) {
    fail("expected rows * cols = " + std::to_string(expected) + " elevations, found " +
         std::to_string(g.heights.size()));
  }
  return g;
}

GridTerrain LoadGridTerrain(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ":0: cannot open terrain grid file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ParseGridTerrain(ss.str(), path);
}

}  // namespace rotorsweep::environment
