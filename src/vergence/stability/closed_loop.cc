#include "vergence/stability/closed_loop.h"

#include "vergence/geometry/matrix3.h"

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
  // Eigen's trace (a pairwise sum: m00 + (m11 + m22)), which the sampled maps and margins of
  // the position and full reductions were made with; geometry::Trace3 sums left to right.
  out[0] = m.trace();
  out[1] = geometry::PrincipalMinorSum3(m);
  out[2] = geometry::Determinant3(m);
  out[3] = loop.d;
}

}  // namespace vergence::stability
