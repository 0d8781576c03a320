#include "core/gnc/estimation_error.h"

#include <algorithm>
#include <cmath>

namespace rotorsweep::gnc {

EstimationError CalcEstimationError(const EstimatedState& est, const TruthState& truth) {
  EstimationError e;
  e.position = (est.p_WB_W - truth.p_WB_W).norm();
  e.velocity = (est.v_WB_W - truth.v_WB_W).norm();
  const Eigen::Quaterniond dq = truth.q_WB.conjugate() * est.q_WB;
  e.attitude = 2.0 * std::atan2(dq.vec().norm(), std::abs(dq.w()));
  return e;
}

void StepEstimationError(EstimationErrorData& d, const EstimatedState& est, const TruthState& truth,
                         bool touched_down) {
  if (touched_down && !d.touchdown_recorded) {
    d.touchdown = d.current;
    d.touchdown_recorded = true;
  }
  d.current = CalcEstimationError(est, truth);
  if (!d.touchdown_recorded) {
    d.max.position = std::max(d.max.position, d.current.position);
    d.max.velocity = std::max(d.max.velocity, d.current.velocity);
    d.max.attitude = std::max(d.max.attitude, d.current.attitude);
  }
}

}  // namespace rotorsweep::gnc
