#include "vergence/calibration/trajectory.h"

#include "vergence/util/error.h"

namespace vergence::calibration {

TrajectoryInterpolant::TrajectoryInterpolant(const io::Trajectory& trajectory)
    : trajectory_(trajectory), t_(trajectory.t), x_(trajectory.positions) {
  const int n = static_cast<int>(t_.size());
  VERGENCE_CHECK(n >= 2 && trajectory.positions.size() == t_.size() &&
                     trajectory.orientations.size() == t_.size(),
                 "a trajectory needs at least two samples with a pose each");
  m_.resize(n);
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - 1), b = std::min(n - 1, i + 1);
    m_[i] = (x_[b] - x_[a]) / (t_[b] - t_[a]);
  }
  q_.resize(n);
  for (int i = 0; i < n; ++i) q_[i] = trajectory.orientations[i].normalized();
  omega_.resize(n - 1);
  for (int i = 0; i + 1 < n; ++i) {
    Eigen::Quaterniond d = q_[i].conjugate() * q_[i + 1];
    if (d.w() < 0) d.coeffs() = -d.coeffs();
    const Eigen::AngleAxisd aa(d);
    omega_[i] = aa.angle() * aa.axis();
  }
}

Eigen::Vector3d TrajectoryInterpolant::PositionAt(double t) const {
  double x[3], q[4];
  PoseAt(t, x, q);
  return Eigen::Vector3d(x[0], x[1], x[2]);
}

Eigen::Quaterniond TrajectoryInterpolant::OrientationAt(double t) const {
  double x[3], q[4];
  PoseAt(t, x, q);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

Eigen::Vector3d TrajectoryInterpolant::VelocityAt(double t) const {
  using Jet = ceres::Jet<double, 1>;
  Jet x[3], q[4];
  PoseAt(Jet(t, 0), x, q);
  return Eigen::Vector3d(x[0].v[0], x[1].v[0], x[2].v[0]);
}

double TrajectoryInterpolant::AngularSpeedAt(double t) const {
  const int i = Segment(t);
  return omega_[i].norm() / (t_[i + 1] - t_[i]);
}

}  // namespace vergence::calibration
