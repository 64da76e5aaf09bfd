// The simulated robot: a Cartesian positioner driven by velocity commands.
//
// Two models:
//   ideal       the commanded velocity acts from the instant it arrives and the point
//               moves exactly with it (the model of stability/discrete.h);
//   inner servo the robot's own controller runs at `servo_rate_hz` (140 Hz, as in the
//               paper's rig). At each of its ticks it reads the latest command u,
//               integrates it into a position set point s (integral action: a constant u
//               is followed with no steady-state error) and moves towards s with a
//               first-order response, v = u + (s - p) / tau, limited in acceleration
//               and speed; the set point is pulled back when a limit acts (no windup).
//               Between ticks the point moves at constant velocity.
// The clock is the caller's: AdvanceTo(t) integrates exactly up to t, no wall clock.
#pragma once

#include <Eigen/Core>

namespace vergence::sim {

struct RobotOptions {
  bool ideal = false;
  double servo_rate_hz = 140;     // inner servo
  double time_constant_s = 0.01;  // first-order response to the set point
  double max_speed_m_s = 0.5;     // velocity limit (both models)
  double max_accel_m_s2 = 5.0;    // acceleration limit (inner servo)
  void Check() const;             // throws InputError
};

class Robot {
 public:
  Robot(const RobotOptions& options, const Eigen::Vector3d& start);

  // A new velocity command, effective from the current time (call AdvanceTo first).
  void Command(const Eigen::Vector3d& u);
  // Integrates from the current time up to t (t >= time()).
  void AdvanceTo(double t);

  double time() const { return t_; }
  const Eigen::Vector3d& position() const { return p_; }
  const Eigen::Vector3d& velocity() const { return v_; }
  const Eigen::Vector3d& command() const { return u_; }
  double max_speed() const { return max_speed_; }

 private:
  void Tick();  // one inner-servo tick at t_ == next_tick_

  RobotOptions o_;
  double t_ = 0, dt_ = 0, inv_tau_ = 0, dv_max_ = 0;
  double max_speed_ = 0;
  long long tick_ = 0;  // index of the next inner-servo tick (time tick_ * dt_)
  Eigen::Vector3d p_, v_ = Eigen::Vector3d::Zero(), u_ = Eigen::Vector3d::Zero(), s_;
};

}  // namespace vergence::sim
