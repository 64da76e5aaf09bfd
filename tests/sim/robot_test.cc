// The simulated robot: exact motion of the ideal model; the inner servo's integral action,
// acceleration and speed limits, no windup, and a clock that does not drift.
#include "vergence/sim/robot.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vergence::sim
