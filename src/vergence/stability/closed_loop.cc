#include "vergence/stability/closed_loop.h"

#include <cmath>

namespace vergence::stability {
namespace {

using geometry::StereoViews;

Eigen::Matrix3d Adjugate(const Eigen::Matrix3d& m) {
  Eigen::Matrix3d adj;
  adj(0, 0) = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
  adj(0, 1) = m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2);
  adj(0, 2) = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
  adj(1, 0) = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
  adj(1, 1) = m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0);
  adj(1, 2) = m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2);
  adj(2, 0) = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
  adj(2, 1) = m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1);
  adj(2, 2) = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  return adj;
}

Eigen::Matrix3d DropRow(const Eigen::Matrix<double, 4, 3>& j, int row) {
  Eigen::Matrix3d out;
  for (int k = 0, i = 0; k < 4; ++k) {
    if (k != row) out.row(i++) = j.row(k);
  }
  return out;
}

}  // namespace

bool ComputeClosedLoop(const StereoViews<double>& truth, const StereoViews<double>& estimate,
                       control::Projection proj, const Eigen::Vector3d& r, ClosedLoop* out) {
  Eigen::Vector4d y;
  Eigen::Matrix<double, 4, 3> J;
  if (!geometry::StereoProject(truth, r, &y, &J)) return false;
  const int drop = control::DroppedRow(proj);
  if (proj == control::Projection::kPosition) {
    Eigen::Matrix<double, 3, 4> d_r_d_y;
    if (!geometry::TriangulationJacobian(estimate, y, &out->r_hat, &d_r_d_y)) return false;
    out->N = d_r_d_y * J;
    out->d = 1.0;
    out->S.setIdentity();
    out->T = out->N;
    return true;
  }
  if (!geometry::Triangulate(estimate, y, drop, &out->r_hat)) return false;
  Eigen::Vector4d y_hat;
  Eigen::Matrix<double, 4, 3> J_hat;
  if (!geometry::StereoProject(estimate, out->r_hat, &y_hat, &J_hat, /*require_in_front=*/false)) {
    return false;
  }
  Eigen::Matrix3d S, T;
  if (proj == control::Projection::kFull) {
    S = J_hat.transpose() * J_hat;
    T = J_hat.transpose() * J;
  } else {
    S = DropRow(J_hat, drop);
    T = DropRow(J, drop);
  }
  out->d = S.determinant();
  const double scale = S.row(0).norm() * S.row(1).norm() * S.row(2).norm();
  if (!(std::abs(out->d) > geometry::kRankTol * scale)) return false;
  out->N = Adjugate(S) * T;
  out->S = S;
  out->T = T;
  return true;
}

Eigen::Matrix3d ClosedLoop::W() const {
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(T);
  if (!lu.isInvertible()) return Eigen::Matrix3d::Constant(std::nan(""));
  return lu.solve(S);
}

}  // namespace vergence::stability
