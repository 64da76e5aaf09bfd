// The simulated robot: a Cartesian positioner driven by velocity commands.
//
// Two models:
//   ideal       the commanded velocity acts from the instant it arrives and the point
//               moves exactly with it (the model of stability/discrete.h);
//   inner servo the robot's own controller runs at `servo_rate_hz` (140 Hz, as in the
//               paper's rig). At each of its ticks it reads the latest command u,
//               integrates it into a position set point s (integral action: a constant u
//               is followed with no steady-state error) and sets the velocity for the next
//               tick from the error s - p, limited in acceleration and speed; the set point
//               is pulled back when a limit acts (no windup). Between ticks the point moves
//               at constant velocity. The response to the set point (`response`):
//                 first order   v = u + (s - p + ki I) / tau  (the set point's speed fed
//                               forward; without feedforward, `feedforward` false:
//                               v = (s - p + ki I) / tau, a lag of time constant tau)
//                 second order  v += dt [wn² (s - p + ki I) + 2 zeta wn (u - v)]
//                               (natural frequency wn = 2 pi `natural_frequency_hz`,
//                               damping zeta: overshoot and ringing of its own below 1)
//               with I the integral of s - p over the ticks (`integral_gain` ki, 1/s;
//               0: none): the error the servo acts on is s - p + ki I. The paper does
//               not give its robot's dynamics; these are the models the Figure 6 sweep
//               fits (paper report, "Explanations").
// The clock is the caller's: AdvanceTo(t) integrates exactly up to t, no wall clock.
#pragma once

#include <Eigen/Core>
#include <string>

namespace vergence::sim {

enum class RobotResponse { kFirstOrder, kSecondOrder };
const char* ToString(RobotResponse r);                      // "first-order", "second-order"
RobotResponse ParseRobotResponse(const std::string& text);  // throws InputError

struct RobotOptions {
  bool ideal = false;
  double servo_rate_hz = 140;  // inner servo
  RobotResponse response = RobotResponse::kFirstOrder;
  double time_constant_s = 0.01;     // first-order response to the set point
  bool feedforward = true;           // first-order: the command u added to the velocity
  double natural_frequency_hz = 10;  // second-order response
  double damping = 1.0;              // second-order response (1: critically damped)
  double integral_gain = 0;          // 1/s, on the integral of s - p (both responses)
  double max_speed_m_s = 0.5;        // velocity limit (both models)
  double max_accel_m_s2 = 5.0;       // acceleration limit (inner servo)
  void Check() const;                // throws InputError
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
  double t_ = 0, dt_ = 0, inv_tau_ = 0, dv_max_ = 0, wn_ = 0;
  double max_speed_ = 0;
  long long tick_ = 0;  // index of the next inner-servo tick (time tick_ * dt_)
  Eigen::Vector3d p_, v_ = Eigen::Vector3d::Zero(), u_ = Eigen::Vector3d::Zero(), s_;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();  // of s - p over the ticks (m s)
};

}  // namespace vergence::sim
