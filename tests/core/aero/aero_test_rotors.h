// Rotors shared by the aero tests (test-only helpers).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "core/aero/airfoil_table.h"
#include "core/aero/blade_element.h"
#include "core/math/constants.h"

namespace rotorsweep::aero::testing {

using rotorsweep::math::kPi;
constexpr double kDeg = kPi / 180;

inline std::string SourcePath(const std::string& rel) { return std::string(RS_SOURCE_DIR) + "/" + rel; }

/// Copy of /work/shared/reference/data/ingenuity_blade_geometry.csv (NASA/TM-20240001510 Table 2).
inline const char* kIngenuityGeometryCsv = R"csv(# Ingenuity rotor blade geometry (one blade; both rotors use the same blade).
# Source: NASA/TM-20240001510 "Mars Helicopter Ingenuity Rotor Geometry", Table 2 (as transcribed publicly).
# R = 0.605 m. Twist is relative to the tip. airfoil: station label where given (blank = interpolated).
r_over_R,c_over_R,twist_deg,t_over_c,airfoil
0.0908,0.0506,16.316,0.973,station_1
0.1158,0.0631,16.716,0.707,
0.1551,0.0967,17.316,0.391,
0.2000,0.1407,17.616,0.220,station_2
0.2472,0.1758,17.216,0.140,
0.2950,0.1968,15.916,0.098,station_3
0.3429,0.2021,14.142,0.074,
0.3903,0.1968,12.067,0.060,station_4
0.4369,0.1863,10.703,0.052,
0.4826,0.1743,9.495,0.050,
0.5271,0.1627,8.433,0.050,clf5605
0.5704,0.1530,7.486,0.050,
0.6121,0.1446,6.632,0.050,
0.6523,0.1375,5.858,0.050,clf5605
0.6908,0.1314,5.156,0.050,
0.7274,0.1259,4.512,0.050,
0.7621,0.1209,3.926,0.050,
0.7947,0.1160,3.388,0.050,
0.8252,0.1111,2.901,0.050,clf5605
0.8535,0.1058,2.461,0.050,
0.8794,0.1001,2.061,0.050,
0.9030,0.0935,1.706,0.050,
0.9241,0.0860,1.390,0.050,clf5605
0.9427,0.0775,1.117,0.050,
0.9588,0.0679,0.881,0.050,
0.9722,0.0573,0.543,0.050,clf5605
0.9830,0.0460,0.179,0.050,
0.9912,0.0341,0.057,0.050,clf5605
0.9966,0.0223,0.019,0.050,
1.0000,0.0123,0.000,0.050,clf5605
)csv";

/// Idealised rotor (momentum-theory check case): ideal twist theta = theta_tip / (r/R) carried in
/// the element twist, constant chord, linear lift a = 2 pi, zero drag, many uniform elements.
inline RotorAeroParams IdealRotorParams(double theta_tip, int n_elements = 400, int n_blades = 4) {
  RotorAeroParams p;
  p.radius = 1.0;
  p.n_blades = n_blades;
  p.root_cutout = 0.05;
  p.airfoils = {std::make_shared<const AirfoilTable>(AirfoilTable::Linear(2 * kPi, 0.0))};
  BladeGeometryTable g{{0.0, 1.0}, {0.05, 0.05}, {0.0, 0.0}};
  p.elements = MakeBladeElements(g, p.radius, n_elements, ElementSpacing::kUniform, p.root_cutout);
  for (BladeElementSpec& e : p.elements) e.twist = theta_tip / (e.r / p.radius);
  return p;
}

/// Ingenuity-class rotor: R = 0.605 m, 2 blades from the NASA geometry table, CLF5605 template.
inline RotorAeroParams IngenuityRotorParams(int n_elements = 12, int spin_sign = +1,
                                            TipLossKind tip = TipLossKind::kPrandtl) {
  RotorAeroParams p;
  p.radius = 0.605;
  p.n_blades = 2;
  p.spin_sign = spin_sign;
  p.tip_loss = tip;
  const BladeGeometryTable g = BladeGeometryFromCsvText(kIngenuityGeometryCsv, "ingenuity_blade_geometry.csv");
  p.root_cutout = g.r_over_R.front() * p.radius;
  p.airfoils = {std::make_shared<const AirfoilTable>(AirfoilTable::FromCsvFile(SourcePath("templates/airfoils/clf5605.csv")))};
  p.elements = MakeBladeElements(g, p.radius, n_elements, ElementSpacing::kEqualArea, p.root_cutout);
  return p;
}

}  // namespace rotorsweep::aero::testing

namespace rotorsweep::aero::testing {

/// Uniform hover inflow consistent with momentum theory: iterate lambda0 = sqrt(C_T / 2).
inline void SolveHoverInflow(const RotorAeroModel& model, RotorAeroData& data, RotorAeroInputs& in) {
  for (int it = 0; it < 200; ++it) {
    CalcAzimuthAveraged(model, data, in);
    const double next = std::sqrt(std::max(data.loads.C_T, 0.0) / 2);
    if (std::abs(next - in.lambda0) < 1e-13) break;
    in.lambda0 = 0.5 * (in.lambda0 + next);
  }
  CalcAzimuthAveraged(model, data, in);
}

/// Collective giving `thrust` in hover with momentum inflow (bisection).
inline double CollectiveForHoverThrust(const RotorAeroModel& model, RotorAeroData& data, RotorAeroInputs& in,
                                       double thrust) {
  double lo = -5 * kDeg, hi = 25 * kDeg;
  for (int it = 0; it < 60; ++it) {
    in.theta0 = 0.5 * (lo + hi);
    SolveHoverInflow(model, data, in);
    (data.loads.thrust > thrust ? hi : lo) = in.theta0;
  }
  in.theta0 = 0.5 * (lo + hi);
  SolveHoverInflow(model, data, in);
  return in.theta0;
}

}  // namespace rotorsweep::aero::testing
