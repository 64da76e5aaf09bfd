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
// Model (docs/paper-notes.md "Frames and cameras", OpenCV's distortion model):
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
  const T r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const T radial = (T(1) + dist8[0] * r2 + dist8[1] * r4 + dist8[4] * r6) /
                   (T(1) + dist8[5] * r2 + dist8[6] * r4 + dist8[7] * r6);
  const T xd = x * radial + T(2) * dist8[2] * x * y + dist8[3] * (r2 + T(2) * x * x);
  const T yd = y * radial + dist8[2] * (r2 + T(2) * y * y) + T(2) * dist8[3] * x * y;
  uv[0] = fx * xd + skew * yd + u0;
  uv[1] = fy * yd + v0;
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
    ProjectToPixel(q, c, T(K_(0, 0)), T(K_(1, 1)), T(K_(0, 2)), T(K_(1, 2)), T(K_(0, 1)), d, r,
                   uv);
    residuals[0] = uv[0] - T(observed_[0]);
    residuals[1] = uv[1] - T(observed_[1]);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed,
                                     const Eigen::Vector3d& position,
                                     const Eigen::Quaterniond& tool_in_W,
                                     const Eigen::Matrix3d& K, const std::array<double, 8>& dist8) {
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
    const T d[8] = {d5[0], d5[1], d5[2], d5[3], d5[4], T(k456_[0]), T(k456_[1]), T(k456_[2])};
    T uv[2];
    ProjectToPixel(q, c, k[0], k[1], k[2], k[3], T(skew_), d, r, uv);
    residuals[0] = uv[0] - T(observed_[0]);
    residuals[1] = uv[1] - T(observed_[1]);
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

}  // namespace vergence::calibration
