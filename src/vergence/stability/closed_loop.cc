#include "vergence/stability/closed_loop.h"

namespace vergence::stability {

bool ComputeClosedLoop(const geometry::StereoViews<double>& truth,
                       const geometry::StereoViews<double>& estimate, control::Reduction reduction,
                       const Eigen::Vector3d& r, ClosedLoop* out, PointStatus* status) {
  control::ControllerOptions options;
  options.reduction = reduction;
  return control::Controller(estimate, options).Linearise(truth, r, out, status);
}

void ScaledInvariants(const ClosedLoop& loop, double out[4]) {
  const Eigen::Matrix3d& m = loop.N;
  out[0] = m.trace();
  out[1] = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0) + m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0) +
           m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
  out[2] = m.determinant();
  out[3] = loop.d;
}

}  // namespace vergence::stability
