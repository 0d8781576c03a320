#include "core/aero/fuselage_drag.h"

namespace rotorsweep::aero {

Eigen::Vector3d CalcFuselageDrag(const FuselageDragModel& model, const Eigen::Vector3d& v_AB, double density) {
  return -0.5 * density * model.cd_area * v_AB.norm() * v_AB;
}

}  // namespace rotorsweep::aero
