// The simulated robot: exact motion of the ideal model; the inner servo's integral action,
// acceleration and speed limits, no windup, and a clock that does not drift.
#include "vergence/sim/robot.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "vergence/util/error.h"

namespace vergence::sim {
namespace {

RobotOptions Ideal() {
  RobotOptions o;
  o.ideal = true;
  return o;
}

TEST(Robot, IdealMovesExactlyWithTheCommand) {
  Robot r(Ideal(), Eigen::Vector3d(1, 2, 3));
  r.Command(Eigen::Vector3d(0.1, -0.2, 0.05));
  r.AdvanceTo(2.0);
  EXPECT_NEAR((r.position() - Eigen::Vector3d(1.2, 1.6, 3.1)).norm(), 0, 1e-15);
  EXPECT_EQ(r.time(), 2.0);
  r.Command(Eigen::Vector3d::Zero());
  r.AdvanceTo(5.0);
  EXPECT_NEAR((r.position() - Eigen::Vector3d(1.2, 1.6, 3.1)).norm(), 0, 1e-15);
  r.AdvanceTo(4.0);  // the clock does not go back
  EXPECT_EQ(r.time(), 5.0);
}

TEST(Robot, IdealClampsTheSpeedKeepingTheDirection) {
  Robot r(Ideal(), Eigen::Vector3d::Zero());  // limit 0.5 m/s
  r.Command(Eigen::Vector3d(3, 4, 0));        // 5 m/s
  EXPECT_NEAR((r.velocity() - Eigen::Vector3d(0.3, 0.4, 0)).norm(), 0, 1e-15);
  EXPECT_EQ(r.command(), Eigen::Vector3d(3, 4, 0));  // what was asked is kept
  r.AdvanceTo(1);
  EXPECT_NEAR((r.position() - Eigen::Vector3d(0.3, 0.4, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(r.max_speed(), 0.5, 1e-15);
}

// Without limits in reach, integral action follows a constant command with no error:
// the set point starts at the robot and both advance by u dt per tick.
TEST(Robot, InnerServoFollowsAConstantCommandWithoutError) {
  RobotOptions o;  // 140 Hz, tau 10 ms
  o.max_accel_m_s2 = 1e6;
  Robot r(o, Eigen::Vector3d(0, 0, 1));
  const Eigen::Vector3d u(0.02, -0.01, 0.03);
  r.Command(u);
  for (double t : {0.001, 0.3, 1.0, 2.5}) {
    r.AdvanceTo(t);
    EXPECT_NEAR((r.position() - (Eigen::Vector3d(0, 0, 1) + u * t)).norm(), 0, 1e-12) << t;
    EXPECT_NEAR((r.velocity() - u).norm(), 0, 1e-12) << t;
  }
}

// Starting from rest with the paper's limits (5 m/s^2, ticks of 1/140 s): the velocity
// ramps by at most a dt per tick, never overshoots the command, reaches it, and the
// position keeps the lag the ramp cost (the set point was pulled back: no catch-up).
TEST(Robot, InnerServoRampsWithoutOvershootOrWindup) {
  RobotOptions o;
  const double dt = 1 / o.servo_rate_hz, a = o.max_accel_m_s2;
  Robot r(o, Eigen::Vector3d::Zero());
  const double u = 0.2;
  r.Command(Eigen::Vector3d(u, 0, 0));
  double v_prev = 0, lag_lower = 0;
  for (int k = 0; k < 140; ++k) {
    r.AdvanceTo((k + 0.5) * dt);  // between ticks k and k + 1
    const double v = r.velocity().x();
    EXPECT_LE(v - v_prev, a * dt * (1 + 1e-12)) << "tick " << k;
    EXPECT_LE(v, u * (1 + 1e-12)) << "tick " << k;
    EXPECT_GE(v, v_prev - 1e-12 * u) << "tick " << k;  // monotone up to rounding
    EXPECT_NEAR(r.velocity().tail<2>().norm(), 0, 1e-15);
    v_prev = v;
    lag_lower += std::max(0.0, u - (k + 1) * a * dt) * dt;  // the fastest possible ramp
  }
  EXPECT_NEAR(r.velocity().x(), u, 1e-9);
  r.AdvanceTo(1.0);
  const double lag = u * 1.0 - r.position().x();
  EXPECT_GE(lag, lag_lower * (1 - 1e-9));
  EXPECT_LE(lag, u * u / (2 * a) + u * dt);  // the continuous ramp's lag, plus a tick
  r.AdvanceTo(3.0);
  EXPECT_NEAR(u * 3.0 - r.position().x(), lag, 1e-9);  // kept, not recovered
}

TEST(Robot, InnerServoRespectsTheSpeedLimit) {
  RobotOptions o;
  Robot r(o, Eigen::Vector3d::Zero());
  r.Command(Eigen::Vector3d(0, 2, 0));  // 4 x the limit
  for (int k = 1; k <= 100; ++k) {
    r.AdvanceTo(0.01 * k);
    EXPECT_LE(r.velocity().norm(), o.max_speed_m_s * (1 + 1e-12));
  }
  EXPECT_NEAR(r.velocity().y(), o.max_speed_m_s, 1e-9);
  EXPECT_LE(r.max_speed(), o.max_speed_m_s * (1 + 1e-12));
  // Stopping: the velocity falls to zero without reversing.
  r.Command(Eigen::Vector3d::Zero());
  double y_max = r.position().y();
  for (int k = 101; k <= 300; ++k) {
    r.AdvanceTo(0.01 * k);
    EXPECT_GE(r.velocity().y(), -1e-12);
    y_max = std::max(y_max, r.position().y());
  }
  EXPECT_NEAR(r.velocity().norm(), 0, 1e-9);
  EXPECT_NEAR(r.position().y(), y_max, 1e-12);
}

TEST(Robot, SmallStepsGiveTheSamePathAsOneStep) {
  RobotOptions o;
  Robot one(o, Eigen::Vector3d::Zero()), many(o, Eigen::Vector3d::Zero());
  const Eigen::Vector3d u(0.3, 0.1, -0.2);
  one.Command(u);
  many.Command(u);
  one.AdvanceTo(1.37);
  for (int k = 1; k <= 1370; ++k) many.AdvanceTo(0.001 * k);
  EXPECT_NEAR((one.position() - many.position()).norm(), 0, 1e-12);
  EXPECT_NEAR((one.velocity() - many.velocity()).norm(), 0, 1e-12);
}

TEST(Robot, OptionsAreChecked) {
  RobotOptions o;
  o.max_speed_m_s = 0;
  EXPECT_THROW({ const Robot r(o, Eigen::Vector3d::Zero()); }, InputError);
  o = RobotOptions{};
  o.servo_rate_hz = 0;
  EXPECT_THROW(o.Check(), InputError);
  o.servo_rate_hz = 2e5;
  EXPECT_THROW(o.Check(), InputError);
  o = RobotOptions{};
  o.time_constant_s = -1;
  EXPECT_THROW(o.Check(), InputError);
  o = RobotOptions{};
  o.max_accel_m_s2 = std::nan("");
  EXPECT_THROW(o.Check(), InputError);
  o.ideal = true;  // the ideal robot has no inner servo to check
  EXPECT_NO_THROW(o.Check());
}

// The documented continuous models, integrated by RK4 with a fine step (an independent
// reference for the inner servo's ticks): state p, v (second order), s, I; one axis.
//   first order   p' = u + (s - p + ki I) / tau
//   second order  p' = v, v' = wn² (s - p + ki I) + 2 zeta wn (u - v)
//   s' = u, I' = s - p
class ContinuousRobot {
 public:
  explicit ContinuousRobot(const RobotOptions& o) : o_(o) {}
  // Integrates with the command u up to t (steps of 10 µs from the last time).
  double AdvanceTo(double t, double u) {
    constexpr double h = 1e-5;
    for (; step_ * h < t - 1e-12; ++step_) {
      const auto k1 = F(u, x_), k2 = F(u, Add(x_, k1, h / 2)), k3 = F(u, Add(x_, k2, h / 2)),
                 k4 = F(u, Add(x_, k3, h));
      for (int k = 0; k < 4; ++k) x_[k] += h / 6 * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k]);
    }
    return x_[0];
  }

 private:
  using State = std::array<double, 4>;
  static State Add(const State& a, const State& b, double c) {
    State r{};
    for (int k = 0; k < 4; ++k) r[k] = a[k] + c * b[k];
    return r;
  }
  State F(double u, const State& x) const {
    const double wn = 2 * M_PI * o_.natural_frequency_hz, ki = o_.integral_gain;
    const double p = x[0], v = x[1], sp = x[2], i = x[3];
    State d{};
    if (o_.response == RobotResponse::kSecondOrder) {
      d[0] = v;
      d[1] = wn * wn * (sp - p + ki * i) + 2 * o_.damping * wn * (u - v);
    } else {
      d[0] = u + (sp - p + ki * i) / o_.time_constant_s;
    }
    d[2] = u;
    d[3] = sp - p;
    return d;
  }
  RobotOptions o_;
  State x_{};
  long step_ = 0;
};

// The robot's ticks at a high servo rate realise the documented continuous responses (first
// and second order, with and without integral gain): a 20 ms burst of command, then the
// response over 1.5 s, against RK4 of the equations in robot.h. The second order with
// damping 0.3 rings (overshoots its set point), as its equation says.
TEST(Robot, ResponsesFollowTheirDocumentedEquations) {
  struct Case {
    RobotResponse response;
    double tau, f_hz, zeta, ki;
  };
  for (const Case c : {Case{RobotResponse::kFirstOrder, 0.05, 10, 1, 0},
                       Case{RobotResponse::kFirstOrder, 0.05, 10, 1, 4},
                       Case{RobotResponse::kSecondOrder, 0.01, 2, 0.3, 0},
                       Case{RobotResponse::kSecondOrder, 0.01, 3, 1.0, 2}}) {
    RobotOptions o;
    o.servo_rate_hz = 20000;
    o.max_speed_m_s = 100;
    o.max_accel_m_s2 = 1e6;
    o.response = c.response;
    o.time_constant_s = c.tau;
    o.natural_frequency_hz = c.f_hz;
    o.damping = c.zeta;
    o.integral_gain = c.ki;
    Robot r(o, Eigen::Vector3d::Zero());
    ContinuousRobot ref_robot(o);
    const double u = 0.5, burst = 0.02;  // the set point moves 10 mm
    r.Command(Eigen::Vector3d(u, 0, 0));
    r.AdvanceTo(burst);
    ref_robot.AdvanceTo(burst, u);
    r.Command(Eigen::Vector3d::Zero());
    double peak = 0, worst = 0;
    for (int k = 1; k <= 150; ++k) {
      const double t = burst + 0.01 * k;
      r.AdvanceTo(t);
      const double ref = ref_robot.AdvanceTo(t, 0);
      worst = std::max(worst, std::abs(r.position().x() - ref));
      peak = std::max(peak, r.position().x());
    }
    SCOPED_TRACE(::testing::Message() << ToString(c.response) << " ki " << c.ki);
    // Of a 10 mm move: one tick of command timing (a command acts from the next tick: u dt =
    // 25 µm) and the ticks' O(dt) integration; a wrong term in a response is millimetres.
    EXPECT_LT(worst, 2 * u / o.servo_rate_hz);
    if (c.response == RobotResponse::kSecondOrder && c.zeta < 0.5) {
      EXPECT_GT(peak, 0.0101);  // rings beyond the set point by itself
    }
    EXPECT_NEAR(r.position().x(), 0.01, 1e-4);  // and settles on it
  }
}

// The second-order response keeps the limits (speed and acceleration) and does not wind up.
TEST(Robot, SecondOrderRespectsTheLimits) {
  RobotOptions o;
  o.response = RobotResponse::kSecondOrder;
  o.natural_frequency_hz = 5;
  o.damping = 0.5;
  o.integral_gain = 1;
  Robot r(o, Eigen::Vector3d::Zero());
  r.Command(Eigen::Vector3d(2, 0, 0));  // 4 x the speed limit
  double prev_v = 0;
  for (int k = 1; k <= 100; ++k) {
    r.AdvanceTo(0.01 * k);
    EXPECT_LE(r.velocity().norm(), o.max_speed_m_s + 1e-12);
    EXPECT_LE(std::abs(r.velocity().x() - prev_v), o.max_accel_m_s2 * 0.02 + 1e-12);
    prev_v = r.velocity().x();
  }
  const double at_stop = r.position().x();
  r.Command(Eigen::Vector3d::Zero());
  r.AdvanceTo(10);
  // No windup: the set point was pulled back, so stopping does not run far past.
  EXPECT_LT(r.position().x() - at_stop, 0.1);
  EXPECT_NEAR(r.velocity().norm(), 0, 1e-3);
}

TEST(Robot, ResponseOptionsAreChecked) {
  RobotOptions o;
  o.natural_frequency_hz = 0;
  EXPECT_THROW(o.Check(), InputError);
  o.natural_frequency_hz = 40;  // above a quarter of 140 Hz
  EXPECT_THROW(o.Check(), InputError);
  o = RobotOptions{};
  o.damping = 0;
  EXPECT_THROW(o.Check(), InputError);
  o = RobotOptions{};
  o.integral_gain = -1;
  EXPECT_THROW(o.Check(), InputError);
  EXPECT_EQ(ParseRobotResponse("second-order"), RobotResponse::kSecondOrder);
  EXPECT_THROW(ParseRobotResponse("third-order"), InputError);
}

}  // namespace
}  // namespace vergence::sim
