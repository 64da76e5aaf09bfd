// Reprojection error of a tracked point for calibration, as Ceres cost functors.
//
// Frames and parameters (one camera, units in brackets):
//   q  [4]  cam_from_world rotation as a unit quaternion (w, x, y, z), Ceres order. It lives on
//           RotationManifold: q ⊞ δ = Exp(δ) ⊗ q, δ a rotation vector in RADIANS about the
//           camera's own x, y, z axes (x image right, y image down, z optical axis). This is the
//           parameterisation of "rx, ry, rz" in the covariance written by calibration.
//   c  [3]  optical centre in W [m] ("cx, cy, cz").
//   k  [4]  intrinsics fx, fy, u0, v0 [px] (the skew K[0][1] stays fixed).
//   d  [5]  distortion k1, k2, p1, p2, k3 (OpenCV order; k4..k6 of an 8-term model stay fixed).
//   p  [3]  the tracked point in the tool frame [m] (zero and constant when the log has no
//           orientations: the logged position is the tracked point itself).
// Model (docs/method.md, "1. Frames and cameras"; OpenCV's distortion model):
//   r = x_k + Q_k p                 tracked point in W (x_k, Q_k: logged tool position, rotation)
//   P = R(q) (r - c)                camera coordinates
//   (x, y) = (P_x / P_z, P_y / P_z) normalised
//   (x_d, y_d) = distort(x, y; d)
//   u = fx x_d + s y_d + u0,  v = fy y_d + v0
//   residual = (u, v) - observed    [px]
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <ceres/autodiff_manifold.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "vergence/geometry/distortion.h"

namespace vergence::calibration {

// q ⊞ δ = Exp(δ) ⊗ q with a full-angle rotation vector δ (Ceres's own QuaternionManifold uses
// half angles; this one makes the tangent space, and so the covariance, plain radians).
struct RotationManifoldFunctor {
  template <typename T>
  bool Plus(const T* q, const T* delta, T* q_plus_delta) const {
    T dq[4];
    ceres::AngleAxisToQuaternion(delta, dq);
    ceres::QuaternionProduct(dq, q, q_plus_delta);
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    const T x_conj[4] = {x[0], -x[1], -x[2], -x[3]};
    T dq[4];
    ceres::QuaternionProduct(y, x_conj, dq);
    if (dq[0] < T(0)) {
      for (T& v : dq) v = -v;
    }
    ceres::QuaternionToAngleAxis(dq, y_minus_x);
    return true;
  }
};

using RotationManifold = ceres::AutoDiffManifold<RotationManifoldFunctor, 4, 3>;

// Pixel projection of r (in W) for the parameters above; `dist8` holds all eight OpenCV
// coefficients (k1, k2, p1, p2, k3, k4, k5, k6). Returns the camera depth P_z.
template <typename T>
T ProjectToPixel(const T* q, const T* c, const T fx, const T fy, const T u0, const T v0,
                 const T skew, const T* dist8, const T* r, T* uv) {
  const T rc[3] = {r[0] - c[0], r[1] - c[1], r[2] - c[2]};
  T p[3];
  ceres::UnitQuaternionRotatePoint(q, rc, p);
  const T x = p[0] / p[2], y = p[1] / p[2];
  const geometry::Distortion<T> d = geometry::Distort(dist8, x, y);
  uv[0] = fx * d.xd + skew * d.yd + u0;
  uv[1] = fy * d.yd + v0;
  return p[2];
}

// The tracked point in W: x + Q p.
template <typename T>
void TrackedPoint(const Eigen::Vector3d& position, const Eigen::Quaterniond& tool_in_W,
                  const T* p_in_tool, T* r) {
  const double qt[4] = {tool_in_W.w(), tool_in_W.x(), tool_in_W.y(), tool_in_W.z()};
  const T qT[4] = {T(qt[0]), T(qt[1]), T(qt[2]), T(qt[3])};
  T rotated[3];
  ceres::UnitQuaternionRotatePoint(qT, p_in_tool, rotated);
  for (int k = 0; k < 3; ++k) r[k] = T(position[k]) + rotated[k];
}

// Fixed intrinsics (the default: calibrated offline). Blocks: q[4], c[3], p[3].
class PoseReprojectionError {
 public:
  PoseReprojectionError(const Eigen::Vector2d& observed, const Eigen::Vector3d& position,
                        const Eigen::Quaterniond& tool_in_W, const Eigen::Matrix3d& K,
                        const std::array<double, 8>& dist8)
      : observed_(observed), position_(position), tool_(tool_in_W), K_(K), dist8_(dist8) {}

  template <typename T>
  bool operator()(const T* q, const T* c, const T* p_in_tool, T* residuals) const {
    T r[3];
    TrackedPoint(position_, tool_, p_in_tool, r);
    T d[8];
    for (int k = 0; k < 8; ++k) d[k] = T(dist8_[k]);
    T uv[2];
    ProjectToPixel(q, c, T(K_(0, 0)), T(K_(1, 1)), T(K_(0, 2)), T(K_(1, 2)), T(K_(0, 1)), d, r, uv);
    residuals[0] = uv[0] - T(observed_[0]);
    residuals[1] = uv[1] - T(observed_[1]);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed,
                                     const Eigen::Vector3d& position,
                                     const Eigen::Quaterniond& tool_in_W, const Eigen::Matrix3d& K,
                                     const std::array<double, 8>& dist8) {
    return new ceres::AutoDiffCostFunction<PoseReprojectionError, 2, 4, 3, 3>(
        new PoseReprojectionError(observed, position, tool_in_W, K, dist8));
  }

 private:
  Eigen::Vector2d observed_;
  Eigen::Vector3d position_;
  Eigen::Quaterniond tool_;
  Eigen::Matrix3d K_;
  std::array<double, 8> dist8_;
};

// The same residual as PoseReprojectionError with hand-derived Jacobians (the fast path of
// calibration with fixed intrinsics). With P = R (r - c), r = x + Q p:
// clang-format off
//   ∂res/∂P = Kd · D · ∂n/∂P,  Kd = [[fx, s], [0, fy]],  D = ∂(x_d, y_d)/∂(x, y),
//             n = (P_x, P_y) / P_z
//   ∂P/∂δ = -[P]×  (δ the rotation manifold's tangent),  ∂P/∂c = -R,  ∂P/∂p = R Q.
// clang-format on
// The 2×4 quaternion Jacobian is J_δ · 4 Lᵀ with L = ∂(q ⊞ δ)/∂δ at δ = 0 (LᵀL = I/4), so that
// J_q · L = J_δ: only its product with the manifold's Jacobian is meaningful, which is all that
// Ceres uses when the block is on RotationManifold (tested against automatic derivatives).
class PoseReprojectionErrorAnalytic : public ceres::SizedCostFunction<2, 4, 3, 3> {
 public:
  PoseReprojectionErrorAnalytic(const Eigen::Vector2d& observed, const Eigen::Vector3d& position,
                                const Eigen::Quaterniond& tool_in_W, const Eigen::Matrix3d& K,
                                const std::array<double, 8>& dist8)
      : observed_(observed),
        position_(position),
        Q_(tool_in_W.toRotationMatrix()),
        K_(K),
        d_(dist8) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* q = parameters[0];
    const Eigen::Map<const Eigen::Vector3d> c(parameters[1]);
    const Eigen::Map<const Eigen::Vector3d> p_in_tool(parameters[2]);
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    const Eigen::Matrix3d R = quat.normalized().toRotationMatrix();
    const Eigen::Vector3d P = R * (position_ + Q_ * p_in_tool - c);
    const double iz = 1.0 / P.z();
    const double x = P.x() * iz, y = P.y() * iz;
    const geometry::Distortion<double> dist = geometry::Distort(d_, x, y);
    const double r2 = dist.r2, r4 = dist.r4, num = dist.num, den = dist.den;
    const double radial = dist.radial, xd = dist.xd, yd = dist.yd;
    residuals[0] = K_(0, 0) * xd + K_(0, 1) * yd + K_(0, 2) - observed_.x();
    residuals[1] = K_(1, 1) * yd + K_(1, 2) - observed_.y();
    if (!jacobians) return true;
    const double dnum = d_[0] + 2 * d_[1] * r2 + 3 * d_[4] * r4;
    const double dden = d_[5] + 2 * d_[6] * r2 + 3 * d_[7] * r4;
    const double dradial = (dnum * den - num * dden) / (den * den);  // ∂radial/∂r2
    Eigen::Matrix2d D;
    D(0, 0) = radial + 2 * x * x * dradial + 2 * d_[2] * y + 6 * d_[3] * x;
    D(0, 1) = 2 * x * y * dradial + 2 * d_[2] * x + 2 * d_[3] * y;
    D(1, 0) = 2 * x * y * dradial + 2 * d_[2] * x + 2 * d_[3] * y;
    D(1, 1) = radial + 2 * y * y * dradial + 6 * d_[2] * y + 2 * d_[3] * x;
    // clang-format off
    Eigen::Matrix2d Kd;
    Kd << K_(0, 0), K_(0, 1),
          0,        K_(1, 1);
    Eigen::Matrix<double, 2, 3> dn_dP;
    dn_dP << iz, 0,  -x * iz,
             0,  iz, -y * iz;
    // clang-format on
    const Eigen::Matrix<double, 2, 3> d_res_d_P = Kd * D * dn_dP;
    if (jacobians[0]) {
      Eigen::Matrix3d Px;
      // clang-format off
      Px <<  0,     -P.z(),  P.y(),
             P.z(),  0,     -P.x(),
            -P.y(),  P.x(),  0;
      // clang-format on
      const Eigen::Matrix<double, 2, 3> J_delta = -d_res_d_P * Px;
      // L column i = 0.5 (e_i, 0) ⊗ q = 0.5 (-v_i, w e_i + e_i × v), (w, v) = q.
      const double w = q[0];
      const Eigen::Vector3d v(q[1], q[2], q[3]);
      Eigen::Matrix<double, 4, 3> L;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
        L(0, i) = -0.5 * v[i];
        L.block<3, 1>(1, i) = 0.5 * (w * e + e.cross(v));
      }
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j_q(jacobians[0]);
      j_q = 4.0 * J_delta * L.transpose();
    }
    if (jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j_c(jacobians[1]);
      j_c = -d_res_d_P * R;
    }
    if (jacobians[2]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j_p(jacobians[2]);
      j_p = d_res_d_P * R * Q_;
    }
    return true;
  }

 private:
  Eigen::Vector2d observed_;
  Eigen::Vector3d position_;
  Eigen::Matrix3d Q_;
  Eigen::Matrix3d K_;
  std::array<double, 8> d_;
};

// The pixel residual of the world point `r` in a camera whose intrinsics k = (fx, fy, u0, v0)
// and first five distortion terms d5 are parameters, with `skew` and the rational terms `k456`
// fixed: the projection minus `observed`.
template <typename T>
void FreeIntrinsicsResidual(const T* q, const T* c, const T* k, const T* d5, double skew,
                            const std::array<double, 3>& k456, const T* r,
                            const Eigen::Vector2d& observed, T* residuals) {
  const T d[8] = {d5[0], d5[1], d5[2], d5[3], d5[4], T(k456[0]), T(k456[1]), T(k456[2])};
  T uv[2];
  ProjectToPixel(q, c, k[0], k[1], k[2], k[3], T(skew), d, r, uv);
  residuals[0] = uv[0] - T(observed[0]);
  residuals[1] = uv[1] - T(observed[1]);
}

// Intrinsics and distortion as parameters (--refine). Blocks: q[4], c[3], k[4], d[5], p[3].
// `skew` and the rational terms `k456` stay fixed.
class FullReprojectionError {
 public:
  FullReprojectionError(const Eigen::Vector2d& observed, const Eigen::Vector3d& position,
                        const Eigen::Quaterniond& tool_in_W, double skew,
                        const std::array<double, 3>& k456)
      : observed_(observed), position_(position), tool_(tool_in_W), skew_(skew), k456_(k456) {}

  template <typename T>
  bool operator()(const T* q, const T* c, const T* k, const T* d5, const T* p_in_tool,
                  T* residuals) const {
    T r[3];
    TrackedPoint(position_, tool_, p_in_tool, r);
    FreeIntrinsicsResidual(q, c, k, d5, skew_, k456_, r, observed_, residuals);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed,
                                     const Eigen::Vector3d& position,
                                     const Eigen::Quaterniond& tool_in_W, double skew,
                                     const std::array<double, 3>& k456) {
    return new ceres::AutoDiffCostFunction<FullReprojectionError, 2, 4, 3, 4, 5, 3>(
        new FullReprojectionError(observed, position, tool_in_W, skew, k456));
  }

 private:
  Eigen::Vector2d observed_;
  Eigen::Vector3d position_;
  Eigen::Quaterniond tool_;
  double skew_;
  std::array<double, 3> k456_;
};

// A point of a calibration board on the tool (the board mode of calibration). Blocks: q[4],
// c[3], k[4], d[5], bq[4], bt[3]: the camera as in FullReprojectionError (k and d held constant
// when the intrinsics are known), then the board's pose on the tool, tool_from_board, as a unit
// quaternion (w, x, y, z; on RotationManifold: δ in radians about the TOOL frame's axes) and a
// translation [m, tool frame]. The point's board-frame coordinates X are fixed:
//   p = R(bq) X + bt                (the point in the tool frame)
//   r = x_k + Q_k p,  then the projection above.
class BoardReprojectionError {
 public:
  BoardReprojectionError(const Eigen::Vector2d& observed, const Eigen::Vector3d& position,
                         const Eigen::Quaterniond& tool_in_W, double skew,
                         const std::array<double, 3>& k456, const Eigen::Vector3d& p_in_board)
      : point_(observed, position, tool_in_W, skew, k456), board_(p_in_board) {}

  template <typename T>
  bool operator()(const T* q, const T* c, const T* k, const T* d5, const T* bq, const T* bt,
                  T* residuals) const {
    const T X[3] = {T(board_[0]), T(board_[1]), T(board_[2])};
    T p_in_tool[3];
    ceres::UnitQuaternionRotatePoint(bq, X, p_in_tool);
    for (int j = 0; j < 3; ++j) p_in_tool[j] += bt[j];
    return point_(q, c, k, d5, p_in_tool, residuals);
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed,
                                     const Eigen::Vector3d& position,
                                     const Eigen::Quaterniond& tool_in_W, double skew,
                                     const std::array<double, 3>& k456,
                                     const Eigen::Vector3d& p_in_board) {
    return new ceres::AutoDiffCostFunction<BoardReprojectionError, 2, 4, 3, 4, 5, 4, 3>(
        new BoardReprojectionError(observed, position, tool_in_W, skew, k456, p_in_board));
  }

 private:
  FullReprojectionError point_;  // the residual of the point at p_in_tool
  Eigen::Vector3d board_;
};

}  // namespace vergence::calibration
