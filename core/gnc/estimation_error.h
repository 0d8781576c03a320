#pragma once
// Estimation error of the state the GNC flies on, whatever produced it (the knowledge-error model
// of nav_error.h or the EKF of ekf.h), against the truth, at the fuselage reference point B:
//   position  |p̂_WB − p_WB|                 [m]   (3-D, W)
//   velocity  |v̂_WB − v_WB|                 [m/s] (3-D, W)
//   attitude  |Log(q_WB⁻¹ q̂_WB)|            [rad] (the rotation angle between the two attitudes)
// StepEstimationError is called once per controller tick. The maxima run from the first tick to
// the touchdown tick; at the first tick that reports `touched_down` the errors of the previous tick
// (the first tick in ground contact, where the flight observer detected it) are kept as the
// touchdown errors (NaN until then). Allocates nothing, throws nothing.
#include <limits>

#include "core/gnc/gnc_types.h"

namespace rotorsweep::gnc {

struct EstimationError {
  double position = 0, velocity = 0, attitude = 0;
};

struct EstimationErrorData {
  EstimationError current;  // of the last tick
  EstimationError max;      // up to touchdown (or the end of the run)
  EstimationError touchdown{std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::quiet_NaN()};
  bool touchdown_recorded = false;
};

EstimationError CalcEstimationError(const EstimatedState& estimate, const TruthState& truth);

void StepEstimationError(EstimationErrorData& data, const EstimatedState& estimate,
                         const TruthState& truth, bool touched_down);

}  // namespace rotorsweep::gnc
