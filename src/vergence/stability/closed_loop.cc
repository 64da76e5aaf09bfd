#include "vergence/stability/closed_loop.h"

namespace vergence::stability {

bool ComputeClosedLoop(const geometry::StereoViews<double>& truth,
                       const geometry::StereoViews<double>& estimate, control::Reduction reduction,
                       const Eigen::Vector3d& r, ClosedLoop* out) {
  control::ControllerOptions options;
  options.reduction = reduction;
  return control::Controller(estimate, options).Linearise(truth, r, out);
}

}  // namespace vergence::stability
