#include "vergence/sim/robot.h"

#include <algorithm>
#include <cmath>

#include "vergence/util/error.h"

namespace vergence::sim {

const char* ToString(RobotResponse r) {
  return r == RobotResponse::kSecondOrder ? "second-order" : "first-order";
}

RobotResponse ParseRobotResponse(const std::string& text) {
  if (text == "first-order") return RobotResponse::kFirstOrder;
  if (text == "second-order") return RobotResponse::kSecondOrder;
  throw InputError(Parameter{"robot_response"},
                   "expected first-order or second-order, got '" + text + "'");
}

void RobotOptions::Check() const {
  Require(std::isfinite(max_speed_m_s) && max_speed_m_s > 0, "robot speed limit: must be > 0 m/s");
  if (ideal) return;
  Require(std::isfinite(servo_rate_hz) && servo_rate_hz > 0 && servo_rate_hz <= 1e5,
          Param("servo_rate") + ": the robot's inner servo rate must be in (0, 100000] Hz");
  Require(std::isfinite(time_constant_s) && time_constant_s > 0,
          Param("robot_time_constant") + ": must be > 0 s");
  Require(
      std::isfinite(natural_frequency_hz) && natural_frequency_hz > 0,
      Param("robot_bandwidth") + ": the second-order response's natural frequency must be > 0 Hz");
  // The tick's explicit step of the second-order response stays stable (and meaningful)
  // while wn dt is small; beyond a quarter of the servo rate it is no longer a model of a
  // continuous response.
  Require(natural_frequency_hz <= servo_rate_hz / 4,
          Param("robot_bandwidth") + ": at most a quarter of " + Param("servo_rate") + " (" +
              std::to_string(servo_rate_hz / 4) + " Hz)");
  Require(feedforward || response == RobotResponse::kFirstOrder,
          Param("robot_feedforward") + ": off applies to the first-order response only");
  Require(std::isfinite(damping) && damping > 0 && damping <= 10,
          Param("robot_damping") + ": expected a damping ratio in (0, 10]");
  Require(std::isfinite(integral_gain) && integral_gain >= 0,
          Param("robot_integral_gain") + ": must be >= 0 (1/s)");
  Require(std::isfinite(max_accel_m_s2) && max_accel_m_s2 > 0,
          "robot acceleration limit: must be > 0 m/s^2");
}

Robot::Robot(const RobotOptions& options, const Eigen::Vector3d& start)
    : o_(options), p_(start), s_(start) {
  o_.Check();
  dt_ = o_.ideal ? 0 : 1 / o_.servo_rate_hz;
  inv_tau_ = 1 / o_.time_constant_s;
  wn_ = 2 * M_PI * o_.natural_frequency_hz;
  dv_max_ = o_.max_accel_m_s2 * dt_;
}

namespace {
Eigen::Vector3d Clamp(const Eigen::Vector3d& v, double limit) {
  const double n2 = v.squaredNorm();
  if (n2 <= limit * limit) return v;
  return v * (limit / std::sqrt(n2));
}
}  // namespace

void Robot::Command(const Eigen::Vector3d& u) {
  u_ = u;
  if (o_.ideal) {
    v_ = Clamp(u, o_.max_speed_m_s);
    max_speed_ = std::max(max_speed_, v_.norm());
  }
}

void Robot::Tick() {
  // s_ is the set point at this tick; it advances with the command over the tick.
  const Eigen::Vector3d err = s_ - p_;
  integral_ += err * dt_;
  const double ki = o_.integral_gain;
  Eigen::Vector3d want;
  if (o_.response == RobotResponse::kFirstOrder) {
    want = (o_.feedforward ? u_ : Eigen::Vector3d::Zero()) + (err + ki * integral_) * inv_tau_;
  } else {
    const double w2 = wn_ * wn_;
    want = v_ + dt_ * (w2 * (err + ki * integral_) + 2 * o_.damping * wn_ * (u_ - v_));
  }
  Eigen::Vector3d v = v_ + Clamp(want - v_, dv_max_);
  v = Clamp(v, o_.max_speed_m_s);
  // Back-calculation: where a limit acted, the set point is what the motion achieves (the
  // error term that would have asked for v).
  if ((v - want).squaredNorm() > 1e-24) {
    if (o_.response == RobotResponse::kFirstOrder) {
      s_ = p_ + (v - (o_.feedforward ? u_ : Eigen::Vector3d::Zero())) * o_.time_constant_s -
           ki * integral_;
    } else {
      const double w2 = wn_ * wn_;
      s_ = p_ + ((v - v_) / dt_ - 2 * o_.damping * wn_ * (u_ - v_)) / w2 - ki * integral_;
    }
  }
  s_ += u_ * dt_;
  v_ = v;
  max_speed_ = std::max(max_speed_, v_.norm());
}

void Robot::AdvanceTo(double t) {
  if (!(t > t_)) return;
  if (o_.ideal) {
    p_ += (t - t_) * v_;
    t_ = t;
    return;
  }
  // Ticks fall at tick_ * dt_ (computed, not accumulated, so the clock does not drift).
  for (double next = tick_ * dt_; next <= t; next = tick_ * dt_) {
    p_ += (next - t_) * v_;
    t_ = next;
    Tick();
    ++tick_;
  }
  p_ += (t - t_) * v_;
  t_ = t;
}

}  // namespace vergence::sim
