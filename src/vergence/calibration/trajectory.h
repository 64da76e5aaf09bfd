// The tool pose between the robot's samples, templated on the scalar so that Ceres gets the
// derivative with respect to time (the clock offset δ between the images and the robot: the
// pose of an image stamped t is the trajectory at t + δ; docs/method.md, "Clock offset").
//
// Positions: cubic Hermite with Catmull-Rom tangents on non-uniform stamps,
//   m_i = (x_{i+1} - x_{i-1}) / (t_{i+1} - t_{i-1})   (one-sided at the two ends),
//   x(t) = h00(s) x_i + h10(s) h m_i + h01(s) x_{i+1} + h11(s) h m_{i+1},
//   s = (t - t_i) / h, h = t_{i+1} - t_i, h00 = 2s³ - 3s² + 1, h10 = s³ - 2s² + s,
//   h01 = -2s³ + 3s², h11 = s³ - s²:
// continuous with a continuous first derivative, exact for quadratics on uniform stamps.
// Rotation: SLERP on the shorter arc, Q(t) = Q_i Exp(s ω_i), ω_i = Log(Q_iᵀ Q_{i+1}) (a
// rotation vector in the tool frame, radians): continuous, differentiable inside a segment.
// Outside [t_0, t_last] the end segment is extended (callers check coverage first).
#pragma once

#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <vector>

#include "vergence/io/trajectory_csv.h"

namespace vergence::calibration {

namespace internal {
inline double ScalarPart(double v) { return v; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& v) {
  return ScalarPart(v.a);
}
}  // namespace internal

class TrajectoryInterpolant {
 public:
  explicit TrajectoryInterpolant(const io::Trajectory& trajectory);

  double first_time() const { return t_.front(); }
  double last_time() const { return t_.back(); }
  const io::Trajectory& trajectory() const { return trajectory_; }

  // The tool origin x(t) in W (m) and orientation q(t) (w, x, y, z) in W.
  template <typename T>
  void PoseAt(const T& t, T* x, T* q) const {
    const int i = Segment(internal::ScalarPart(t));
    const double h = t_[i + 1] - t_[i];
    const T s = (t - T(t_[i])) / T(h);
    const T s2 = s * s, s3 = s2 * s;
    const T h00 = T(2) * s3 - T(3) * s2 + T(1), h10 = s3 - T(2) * s2 + s;
    const T h01 = T(-2) * s3 + T(3) * s2, h11 = s3 - s2;
    for (int k = 0; k < 3; ++k) {
      x[k] = h00 * T(x_[i][k]) + h10 * T(h * m_[i][k]) + h01 * T(x_[i + 1][k]) +
             h11 * T(h * m_[i + 1][k]);
    }
    const T w[3] = {s * T(omega_[i][0]), s * T(omega_[i][1]), s * T(omega_[i][2])};
    T dq[4];
    ceres::AngleAxisToQuaternion(w, dq);
    const T qi[4] = {T(q_[i].w()), T(q_[i].x()), T(q_[i].y()), T(q_[i].z())};
    ceres::QuaternionProduct(qi, dq, q);
  }

  Eigen::Vector3d PositionAt(double t) const;
  Eigen::Quaterniond OrientationAt(double t) const;
  // dx/dt (m/s) and the angular speed |ω_i| / h (rad/s) at t.
  Eigen::Vector3d VelocityAt(double t) const;
  double AngularSpeedAt(double t) const;

 private:
  int Segment(double t) const {
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    const int i = static_cast<int>(it - t_.begin()) - 1;
    return std::clamp(i, 0, static_cast<int>(t_.size()) - 2);
  }

  io::Trajectory trajectory_;
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> x_, m_, omega_;
  std::vector<Eigen::Quaterniond> q_;
};

}  // namespace vergence::calibration
