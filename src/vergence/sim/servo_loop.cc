#include "vergence/sim/servo_loop.h"

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "vergence/geometry/stereo.h"
#include "vergence/util/error.h"

namespace vergence::sim {

void ServoOptions::Check() const {
  Require(std::isfinite(rate_hz) && rate_hz > 0, "--rate: must be > 0 Hz");
  Require(std::isfinite(latency_s) && latency_s >= 0 && latency_s * rate_hz <= 1000,
          "--latency: must be >= 0 s and at most 1000 samples");
  Require(std::isfinite(gain) && gain >= 0, "--gain: must be >= 0");
  Require(std::isfinite(duration_s) && duration_s > 0, "--duration: must be > 0 s");
  Require(noise_px >= 0 && pixel_focal > 0, "noise and focal length must be >= 0 and > 0");
  Require(max_speed_m_s > 0, "the robot speed limit must be > 0");
}

namespace {

Eigen::Vector3d Reduce(const Eigen::Vector4d& y, int drop) {
  Eigen::Vector3d out;
  for (int k = 0, i = 0; k < 4; ++k) {
    if (k != drop) out(i++) = y(k);
  }
  return out;
}

}  // namespace

ServoSummary RunServo(const geometry::Rig& truth, const geometry::Rig& estimate,
                      const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                      const ServoOptions& o) {
  o.Check();
  const int drop = control::DroppedRow(o.projection);
  Require(drop >= 0, "the fast-mode servo loop supports the drop-row reductions (drop1..drop4)");
  const geometry::StereoViews<double> tv = geometry::MakeViews(truth, estimate);
  const geometry::StereoViews<double> ev = geometry::MakeViews(estimate);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_px / o.pixel_focal);
  auto measure = [&](const Eigen::Vector3d& p, Eigen::Vector4d* y) {
    if (!geometry::StereoProject(tv, p, y)) return false;
    if (o.noise_px > 0) {
      for (int k = 0; k < 4; ++k) (*y)(k) += noise(rng);
    }
    return true;
  };
  ServoSummary s;
  Eigen::Vector4d y_goal;
  Require(geometry::StereoProject(tv, goal, &y_goal), "the goal is not seen by both cameras");
  const double T = 1.0 / o.rate_hz;
  const int steps = static_cast<int>(std::ceil(o.duration_s / T));
  // latency = (d + f) T: over [nT, (n+1)T) the robot moves with u[n-d-1] for f T, then with
  // u[n-d] (commands before the first sample are zero).
  const double delay = o.latency_s / T;
  const int d = static_cast<int>(std::floor(delay + 1e-9));
  const double f = std::max(0.0, delay - d);
  std::vector<Eigen::Vector3d> issued;
  auto command = [&](int k) {
    return k >= 0 && k < static_cast<int>(issued.size()) ? issued[k] : Eigen::Vector3d::Zero();
  };
  Eigen::Vector3d r = start;
  const Eigen::Vector3d axis =
      (goal - start).norm() > 0 ? (goal - start).normalized() : Eigen::Vector3d::UnitX();
  double last_sign = 0;
  int sign_changes = 0;
  double settle = -1;
  for (int n = 0; n <= steps; ++n) {
    ServoSample smp;
    smp.t = n * T;
    smp.r = r;
    Eigen::Vector4d y, yg = y_goal;
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    if (o.noise_px > 0) {
      for (int k = 0; k < 4; ++k) yg(k) += noise(rng);
    }
    Eigen::Vector3d r_hat;
    Eigen::Vector4d y_hat;
    Eigen::Matrix<double, 4, 3> J_hat;
    if (measure(r, &y) && geometry::Triangulate(ev, y, drop, &r_hat) &&
        geometry::StereoProject(ev, r_hat, &y_hat, &J_hat, /*require_in_front=*/false)) {
      Eigen::Matrix3d J3;
      for (int k = 0, i = 0; k < 4; ++k) {
        if (k != drop) J3.row(i++) = J_hat.row(k);
      }
      const Eigen::Vector3d e = Reduce(y, drop) - Reduce(yg, drop);
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(J3);
      if (lu.isInvertible()) {
        u = -o.gain * lu.solve(e);  // eq. (10), proportional
        smp.image_error = e.norm();
      } else {
        ++s.lost_samples;
      }
      smp.r_hat = r_hat;
    } else {
      ++s.lost_samples;
    }
    const double speed = u.norm();
    if (speed > o.max_speed_m_s) u *= o.max_speed_m_s / speed;
    smp.command = u;
    s.trajectory.push_back(smp);
    issued.push_back(u);
    const Eigen::Vector3d late = command(n - d - 1), now = command(n - d);
    s.max_speed_m_s = std::max({s.max_speed_m_s, late.norm(), now.norm()});
    r += f * T * late + (1 - f) * T * now;
    // Bookkeeping on the true error.
    const Eigen::Vector3d err = r - goal;
    const double dist = err.norm();
    if (dist > o.diverge_m || !std::isfinite(dist)) {
      s.diverged = true;
      break;
    }
    const double along = err.dot(axis);
    s.overshoot_m = std::max(s.overshoot_m, along);
    if (dist > o.converge_tol_m) {
      settle = -1;
      const double sign = along > 0 ? 1 : -1;
      if (last_sign != 0 && sign != last_sign) ++sign_changes;
      last_sign = sign;
    } else if (settle < 0) {
      settle = (n + 1) * T;
    }
  }
  s.final_position_error_m = (r - goal).norm();
  s.converged = !s.diverged && settle >= 0;
  s.settling_time_s = s.converged ? settle : NAN;
  s.oscillating = sign_changes >= 3;
  return s;
}

}  // namespace vergence::sim
