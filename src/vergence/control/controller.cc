#include "vergence/control/controller.h"

#include <Eigen/LU>

#include "vergence/geometry/matrix3.h"
#include "vergence/geometry/stereo_constants.h"

namespace vergence::control {
Eigen::Matrix3d KeepRows(const Eigen::Matrix<double, 4, 3>& m, int drop) {
  Eigen::Matrix3d out;
  for (int j = 0; j < 3; ++j) out.row(j) = m.row(geometry::kKeptRows[drop][j]);
  return out;
}

const char* ToString(PointStatus status) {
  switch (status) {
    case PointStatus::kOk:
      return "ok";
    case PointStatus::kBehindCamera:
      return "behind_camera";
    case PointStatus::kSingularTriangulation:
      return "singular_triangulation";
    case PointStatus::kEstimateInFocalPlane:
      return "estimate_in_focal_plane";
    case PointStatus::kSingularInteraction:
      return "singular_interaction";
  }
  return "unknown";
}

bool FullRank(const Eigen::Matrix3d& S) {
  const double scale = S.row(0).norm() * S.row(1).norm() * S.row(2).norm();
  return std::abs(S.determinant()) > geometry::kRankTol * scale;
}

Eigen::Matrix3d Linearisation::W() const {
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(T);
  if (!lu.isInvertible()) return Eigen::Matrix3d::Constant(std::nan(""));
  return lu.solve(S);
}

Controller::Controller(const geometry::StereoViews<double>& estimate,
                       const ControllerOptions& options, const std::array<double, 4>& pixel_scale)
    : estimate_(estimate), options_(options), pixel_scale_(pixel_scale) {}

bool Controller::TriangulateRobot(const Eigen::Vector4d& y, Eigen::Vector3d* r_hat) const {
  return geometry::Triangulate(estimate_, y, TriangulationDropRow(options_.reduction), r_hat);
}

PointStatus Controller::ControllerMatrix(const Eigen::Vector3d& r_hat, Eigen::Matrix3d* S,
                                         Eigen::Matrix<double, 4, 3>* J_hat) const {
  Eigen::Vector4d y_hat;
  if (!geometry::StereoProject(estimate_, r_hat, &y_hat, J_hat, /*require_in_front=*/false)) {
    return PointStatus::kEstimateInFocalPlane;
  }
  *S = options_.reduction == Reduction::kFull ? Eigen::Matrix3d(J_hat->transpose() * *J_hat)
                                              : KeepRows(*J_hat, DroppedRow(options_.reduction));
  return FullRank(*S) ? PointStatus::kOk : PointStatus::kSingularInteraction;
}

Command Controller::Step(const Eigen::Vector4d& y, const Eigen::Vector4d& y_star, double t,
                         double period, ControllerState* state) const {
  const ControllerOptions& o = options_;
  Command c;
  Eigen::Vector3d r_tri;
  if (!TriangulateRobot(y, &r_tri)) return c;
  c.triangulated = true;
  c.r_hat = r_tri;
  if (o.observer) {
    if (!state->observer_r) {
      state->observer_r = r_tri;  // eq. (16) starts the observer
    } else {
      Eigen::Matrix<double, 4, 3> A;
      Eigen::Vector4d b;
      geometry::TriangulationSystem(estimate_, y, &A, &b);
      // Implicit (backward Euler) step over the time since the last update: stable for
      // every gain, unlike the explicit one (which needs dt k3 |AᵀA| < 2).
      const double dt = t - state->observer_t;
      const double k = dt * o.observer_gain;
      const Eigen::Matrix3d lhs = Eigen::Matrix3d::Identity() + k * (A.transpose() * A);
      *state->observer_r = lhs.partialPivLu().solve(*state->observer_r + dt * state->last_u +
                                                    k * (A.transpose() * b));
    }
    state->observer_t = t;
    c.r_hat = *state->observer_r;
  }
  const Eigen::Vector4d e4 = y - y_star;
  c.error = e4;
  const Eigen::Vector4d e4_px = e4.cwiseProduct(Eigen::Vector4d(pixel_scale_.data()));
  if (o.reduction == Reduction::kPosition) {
    Eigen::Vector3d r_star;
    if (!geometry::Triangulate(estimate_, y_star, -1, &r_star)) return c;
    const Eigen::Vector3d e = r_tri - r_star;
    c.u = -(o.gain * e + o.integral_gain * state->z);
    state->z += period * e;
    c.image_error_px = e4.norm() * pixel_scale_[0];
    c.valid = true;
    return c;
  }
  Eigen::Matrix3d S;
  Eigen::Matrix<double, 4, 3> J;
  if (ControllerMatrix(c.r_hat, &S, &J) != PointStatus::kOk) return c;
  if (o.reduction == Reduction::kFull) {
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(S);
    c.u = -lu.solve(J.transpose() * (o.gain * e4 + o.integral_gain * state->z_full));
    state->z_full += period * e4;
    c.image_error_px = e4_px.norm();
  } else {
    const int drop = DroppedRow(o.reduction);
    Eigen::Vector3d e, e_px;
    for (int j = 0; j < 3; ++j) {
      e(j) = e4(geometry::kKeptRows[drop][j]);
      e_px(j) = e4_px(geometry::kKeptRows[drop][j]);
    }
    c.u = -(S.inverse() * (o.gain * e + o.integral_gain * state->z));
    state->z += period * e;
    c.image_error_px = e_px.norm();
  }
  c.valid = true;
  return c;
}

bool Controller::Linearise(const geometry::StereoViews<double>& truth, const Eigen::Vector3d& r,
                           Linearisation* out, PointStatus* status) const {
  PointStatus unused;
  PointStatus& st = status ? *status : unused;
  Eigen::Vector4d y;
  Eigen::Matrix<double, 4, 3> J;
  st = PointStatus::kBehindCamera;
  if (!geometry::StereoProject(truth, r, &y, &J)) return false;
  st = PointStatus::kSingularTriangulation;
  if (options_.reduction == Reduction::kPosition) {
    // u = -(r̂(y) - r̂(y*)): S = I, T = dr̂/dy · J_g.
    Eigen::Matrix<double, 3, 4> d_r_d_y;
    if (!geometry::TriangulationJacobian(estimate_, y, &out->r_hat, &d_r_d_y)) return false;
    out->N = d_r_d_y * J;
    out->d = 1.0;
    out->S.setIdentity();
    out->T = out->N;
    st = PointStatus::kOk;
    return true;
  }
  Eigen::Matrix<double, 4, 3> J_hat;
  if (!TriangulateRobot(y, &out->r_hat)) return false;
  st = ControllerMatrix(out->r_hat, &out->S, &J_hat);
  if (st != PointStatus::kOk) return false;
  out->T = options_.reduction == Reduction::kFull ? Eigen::Matrix3d(J_hat.transpose() * J)
                                                  : KeepRows(J, DroppedRow(options_.reduction));
  out->d = out->S.determinant();
  Eigen::Matrix3d adj;
  geometry::Adjugate3(out->S, adj);
  out->N = adj * out->T;
  return true;
}

}  // namespace vergence::control
