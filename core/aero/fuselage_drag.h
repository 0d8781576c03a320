#pragma once
// Fuselage blunt-body drag: the air's force on the fuselage moving through it,
//     F = -1/2 rho C_D A |v_AB| v_AB,
// v_AB the velocity of the body relative to the air mass (v_WB - v_WA, any frame: F comes out in
// the frame of v_AB), rho the air density, C_D A the drag area (independent of direction: a blunt
// body). The simulator applies it at the fuselage's centre of mass in its aerodynamics stage
// (core/sim/stages.h). SI units; allocates nothing and does not throw.
#include <Eigen/Core>

namespace rotorsweep::aero {

struct FuselageDragModel {
  double cd_area = 0.03;  ///< m^2, C_D * A (blunt body, independent of direction)
};

/// Drag force on the body, F = -1/2 rho C_D A |v_AB| v_AB (any frame: result in the frame of v).
Eigen::Vector3d CalcFuselageDrag(const FuselageDragModel& model, const Eigen::Vector3d& v_AB, double density);

}  // namespace rotorsweep::aero
