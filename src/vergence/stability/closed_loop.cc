#include "vergence/stability/closed_loop.h"

namespace vergence::stability {

bool ComputeClosedLoop(const geometry::StereoViews<double>& truth,
                       const geometry::StereoViews<double>& estimate, control::Reduction reduction,
                       const Eigen::Vector3d& r, ClosedLoop* out, PointStatus* status) {
  control::ControllerOptions options;
  options.reduction = reduction;
  return control::Controller(estimate, options).Linearise(truth, r, out, status);
}

}  // namespace vergence::stability
