// Fuselage blunt-body drag (core/aero/fuselage_drag.h).
#include "core/aero/fuselage_drag.h"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

using namespace rotorsweep::aero;

TEST_CASE("Fuselage blunt-body drag D = 1/2 rho C_D A |V| V opposes the motion through the air") {
  const FuselageDragModel f{0.04};
  const Eigen::Vector3d v(3, 0, -4);
  const Eigen::Vector3d F = CalcFuselageDrag(f, v, 0.015);
  CHECK(F.norm() == Approx(0.5 * 0.015 * 0.04 * 25));
  CHECK(F.dot(v) < 0);
  CHECK(F.cross(v).norm() < 1e-15);
}
