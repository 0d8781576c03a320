#include "core/aero/airfoil_table.h"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/math/constants.h"

using rotorsweep::aero::AirfoilTable;

namespace {
using rotorsweep::math::kPi;
constexpr double kDeg = kPi / 180;
const std::string kDir = std::string(RS_SOURCE_DIR) + "/templates/airfoils/";

std::string Grid(const std::string& body) { return "# test table\nmach,alpha_deg,cl,cd,cm\n" + body; }

// Expects loading `text` to throw a message containing `where` and `what`.
void ExpectReject(const std::string& text, const std::string& where, const std::string& what) {
  try {
    AirfoilTable::FromCsvText(text, "bad.csv");
    FAIL("table was accepted: " << text);
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find(where) != std::string::npos);
    CHECK(msg.find(what) != std::string::npos);
  }
}
}  // namespace

TEST_CASE("CLF5605 template reproduces the measured us-fp polar at M = 0.60 (NASA/TM-20240004230 Table A.1)") {
  const AirfoilTable t = AirfoilTable::FromCsvFile(kDir + "clf5605.csv");
  // single measurements
  CHECK(t.Lookup(0.6, 4.0 * kDeg).cl == Approx(0.601181).epsilon(1e-6));
  CHECK(t.Lookup(0.6, 4.0 * kDeg).cd == Approx(0.070632).epsilon(1e-6));
  CHECK(t.Lookup(0.6, -2.0 * kDeg).cl == Approx(0.041741).epsilon(1e-6));
  // repeated angles are averaged
  CHECK(t.Lookup(0.6, 0.0).cl == Approx(0.5 * (0.247152 + 0.252750)).epsilon(1e-6));
  CHECK(t.Lookup(0.6, 6.0 * kDeg).cd == Approx(0.5 * (0.098460 + 0.099153)).epsilon(1e-5));
  // between nodes: linear (measured 2.0 and 2.5 deg lie on the 0.25 deg fine grid)
  CHECK(t.Lookup(0.6, 2.25 * kDeg).cl == Approx(0.5 * (0.422462 + 0.477280)).epsilon(1e-6));
}

TEST_CASE("CLF5605 Mach dependence is Prandtl-Glauert on C_l about M = 0.6 and clamps beyond 0.8") {
  const AirfoilTable t = AirfoilTable::FromCsvFile(kDir + "clf5605.csv");
  const double a = 3 * kDeg;
  const double pg = std::sqrt(1 - 0.36) / std::sqrt(1 - 0.49);
  CHECK(t.Lookup(0.7, a).cl == Approx(t.Lookup(0.6, a).cl * pg).epsilon(1e-5));
  CHECK(t.Lookup(0.7, a).cd == Approx(t.Lookup(0.6, a).cd).epsilon(1e-9));
  CHECK(t.Lookup(0.95, a).cl == Approx(t.Lookup(0.8, a).cl).epsilon(1e-12));
  CHECK(t.Lookup(-1.0, a).cl == Approx(t.Lookup(0.0, a).cl).epsilon(1e-12));
  // O(1) Mach segment search agrees with the source model's linear scan across the whole range
  double worst = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double m = -0.05 + 0.9 * i / 1000;
    worst = std::max(worst, std::abs(t.Lookup(m, 2.5 * kDeg).cl - t.EvaluateSource(m, 2.5 * kDeg).cl));
  }
  CHECK(worst < 1e-9);
  // bilinear between Mach rows: midpoint of 0.6 and 0.7
  CHECK(t.Lookup(0.65, a).cl == Approx(0.5 * (t.Lookup(0.6, a).cl + t.Lookup(0.7, a).cl)).epsilon(1e-9));
}

TEST_CASE("Airfoil extension to +-180 deg is continuous and reaches the flat plate (Viterna-Corrigan)") {
  for (const char* file : {"clf5605.csv", "naca0012_like.csv"}) {
    INFO(file);
    const AirfoilTable t = AirfoilTable::FromCsvFile(kDir + file);
    const double cd_max = t.options().cd_max;
    // flat plate at +-90 deg
    CHECK(t.Lookup(0.5, kPi / 2).cl == Approx(0).margin(2e-2));
    CHECK(t.Lookup(0.5, kPi / 2).cd == Approx(cd_max).epsilon(1e-3));
    CHECK(t.Lookup(0.5, -kPi / 2).cd == Approx(cd_max).epsilon(1e-3));
    // continuity: no jump larger than the local slope allows, over the whole circle
    double max_jump = 0;
    auto prev = t.Lookup(0.5, -kPi);
    for (int i = 1; i <= 36000; ++i) {
      const auto c = t.Lookup(0.5, -kPi + i * 2 * kPi / 36000);
      max_jump = std::max({max_jump, std::abs(c.cl - prev.cl), std::abs(c.cd - prev.cd), std::abs(c.cm - prev.cm)});
      prev = c;
    }
    CHECK(max_jump < 0.01);
    // wrap-around: alpha and alpha + 2 pi agree, +-180 agree
    CHECK(t.Lookup(0.5, 0.1 + 2 * kPi).cl == Approx(t.Lookup(0.5, 0.1).cl).epsilon(1e-9));
    CHECK(t.Lookup(0.5, kPi - 1e-9).cl == Approx(t.Lookup(0.5, -kPi).cl).margin(1e-6));
    // the fine grid matches the source model between nodes
    double max_err = 0;
    for (int i = 0; i < 7919; ++i) {
      const double a = -kPi + 2 * kPi * (i + 0.37) / 7919;
      max_err = std::max(max_err, std::abs(t.Lookup(0.55, a).cl - t.EvaluateSource(0.55, a).cl));
    }
    CHECK(max_err < 5e-3);
  }
}

TEST_CASE("CLF5605 post-stall: linear to the assumed stall angle, then lift falls and drag rises") {
  const AirfoilTable t = AirfoilTable::FromCsvFile(kDir + "clf5605.csv");
  const double cl6 = t.Lookup(0.6, 6 * kDeg).cl, cl9 = t.Lookup(0.6, 9 * kDeg).cl;
  CHECK(cl9 > cl6);
  CHECK(t.Lookup(0.6, 20 * kDeg).cl < cl9);
  CHECK(t.Lookup(0.6, 20 * kDeg).cd > t.Lookup(0.6, 9 * kDeg).cd);
  CHECK(t.Lookup(0.6, -10 * kDeg).cl < 0);
}

TEST_CASE("AirfoilTable::Linear is exactly linear where it should be (analytic table for checks)") {
  const AirfoilTable t = AirfoilTable::Linear(2 * kPi, 0.01, 0.5);
  for (double a : {-0.3, -0.01, 0.0, 0.05, 0.2, 1.0}) {
    CHECK(t.Lookup(0.3, a).cl == Approx(2 * kPi * a).margin(1e-12));
    CHECK(t.Lookup(0.3, a).cd == Approx(0.01 + 0.5 * a * a).margin(1e-5));
  }
  const AirfoilTable s = AirfoilTable::Linear(5.7, 0.02, 0, 0, 12 * kDeg);
  CHECK(s.Lookup(0, 10 * kDeg).cl == Approx(5.7 * 10 * kDeg).epsilon(1e-9));
  CHECK(s.Lookup(0, 30 * kDeg).cl < 5.7 * 12 * kDeg);
}

TEST_CASE("Airfoil CSV rejections name the file and line") {
  // hole: second Mach row lacks alpha = 2
  ExpectReject(Grid("0.1,0,0,0.01,0\n0.1,2,0.2,0.01,0\n0.1,-2,0,0,0\n"), "bad.csv:5", "not increasing");
  ExpectReject(Grid("0.1,-2,-.2,0.01,0\n0.1,0,0,0.01,0\n0.1,2,0.2,0.01,0\n0.2,-2,-.2,0.01,0\n0.2,0,0,0.01,0\n"
                    "0.3,-2,-.2,0.01,0\n0.3,0,0,0.01,0\n0.3,2,0.2,0.01,0\n"),
               "bad.csv:7", "hole in the grid: mach 0.2 has 2 angles");
  ExpectReject(Grid("0.1,-2,-.2,0.01,0\n0.1,0,0,0.01,0\n0.1,2,0.2,0.01,0\n0.2,-2,-.2,0.01,0\n0.2,1,0,0.01,0\n"),
               "bad.csv:7", "hole in the grid");
  ExpectReject(Grid("0.1,-2,-.2,0.01,0\n0.1,0,0,0.01,0\n0.1,2,0.2,0.01,0\n0.2,-2,-.2,0.01,0\n0.2,0,0,0.01,0\n"),
               "bad.csv", "hole in the grid");
  // duplicate / non-monotonic axes
  ExpectReject(Grid("0.1,-2,-.2,0.01,0\n0.1,-2,0,0.01,0\n0.1,2,0.2,0.01,0\n"), "bad.csv:4", "duplicate");
  ExpectReject(Grid("0.2,-2,-.2,0.01,0\n0.2,2,0.2,0.01,0\n0.1,-2,-.2,0.01,0\n0.1,2,0.2,0.01,0\n"), "bad.csv:5",
               "mach 0.1 is not increasing");
  // NaN, inf, missing column, bad number, wrong column count
  ExpectReject(Grid("0.1,-2,nan,0.01,0\n0.1,2,0.2,0.01,0\n"), "bad.csv:3", "not finite");
  ExpectReject(Grid("0.1,-2,-.2,inf,0\n0.1,2,0.2,0.01,0\n"), "bad.csv:3", "not finite");
  ExpectReject("mach,alpha_deg,cl,cd\n0.1,-2,-.2,0.01\n0.1,2,0.2,0.01\n", "bad.csv:1", "missing column(s): cm");
  ExpectReject(Grid("0.1,-2,x,0.01,0\n0.1,2,0.2,0.01,0\n"), "bad.csv:3", "cannot parse");
  ExpectReject(Grid("0.1,-2,0.1,0.01\n"), "bad.csv:3", "expected 5 columns");
  ExpectReject("# @cd_mx = 2\n" + Grid("0.1,-2,0.1,0.01,0\n"), "bad.csv:1", "unknown directive");
  // range must straddle zero (the extension is singular at 0)
  ExpectReject(Grid("0.1,1,0.1,0.01,0\n0.1,5,0.5,0.01,0\n"), "bad.csv", "[-1, 1] deg");
  CHECK_THROWS_WITH(AirfoilTable::FromCsvFile("/nonexistent/x.csv"), Catch::Contains("/nonexistent/x.csv"));
}
