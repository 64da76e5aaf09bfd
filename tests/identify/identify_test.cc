#include "vergence/identify/identify.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/sim/servo_loop.h"

namespace vergence::identify {
namespace {

// A run of the servo simulator on the paper's rig (exact calibration), the square task,
// pixel noise; the robot's inner servo with the given response.
sim::ServoSummary SimulatedRun(double latency, const sim::RobotOptions& robot, uint64_t seed,
                               double noise_px = 0.3) {
  sim::ServoOptions o;
  o.latency_s = latency;
  o.gain = 2.0;
  o.duration_s = 12;
  o.task = sim::SquareTask();
  o.robot = robot;
  o.noise_px = noise_px;
  o.seed = seed;
  const geometry::Rig rig = testing::PaperRig();
  return sim::RunServo(rig, rig, {0.03, 0.02, -0.02}, {0, 0, 0}, o);
}

LoopLog ToLog(const sim::ServoSummary& s) { return LoopLogOfRun(s, "simulated run"); }

sim::RobotOptions SecondOrder(double hz, double zeta) {
  sim::RobotOptions r;
  r.response = sim::RobotResponse::kSecondOrder;
  r.natural_frequency_hz = hz;
  r.damping = zeta;
  return r;
}

// The simulator's first-order response feeds the set point's speed forward (v = u + (s-p)/τ):
// the error s - p stays zero, so τ leaves no trace in the motion while no limit acts.
TEST(IdentifyLoop, SimulatorsFirstOrderTimeConstantLeavesNoTrace) {
  sim::RobotOptions fast, slow;
  fast.time_constant_s = 0.005;
  slow.time_constant_s = 0.08;
  const sim::ServoSummary a = SimulatedRun(0.063, fast, 1, 0.0);
  const sim::ServoSummary b = SimulatedRun(0.063, slow, 1, 0.0);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  double diff = 0, travel = 0;
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    diff = std::max(diff, (a.trajectory[i].r - b.trajectory[i].r).norm());
    travel = std::max(travel, (a.trajectory[i].r - a.trajectory[0].r).norm());
  }
  EXPECT_GT(travel, 0.02);
  EXPECT_LT(diff, 1e-9);  // identical trajectories: the run cannot tell 5 ms from 80 ms
}

// Known truth: the simulator's latency, its robot's natural frequency and damping, gain 1. The
// identification models the 140 Hz inner servo's ticks (servo_rate), as the robot has them.
TEST(IdentifyLoop, DelayAndSecondOrderResponseOfSimulatedRuns) {
  struct Case {
    double latency, hz, zeta;
  };
  for (const Case c :
       {Case{0.063, 3.0, 0.7}, Case{0.0, 1.5, 1.0}, Case{0.12, 5.0, 0.3}, Case{0.063, 5.0, 1.0}}) {
    SCOPED_TRACE(::testing::Message()
                 << "latency " << c.latency << " s, " << c.hz << " Hz, damping " << c.zeta);
    const LoopLog log = ToLog(SimulatedRun(c.latency, SecondOrder(c.hz, c.zeta), 7));
    IdentifyOptions o;
    o.model = RobotModel::kSecondOrder;
    o.servo_rate = 140;
    const LoopIdentification id = IdentifyLoop(log, o);
    EXPECT_NEAR(id.period, 1 / 18.5, 1e-9);
    EXPECT_NEAR(id.fit.delay.value, c.latency, 0.005);
    EXPECT_NEAR(id.fit.gain.value, 1.0, 0.15);
    ASSERT_TRUE(id.fit.natural_frequency.identifiable) << id.fit.natural_frequency.reason;
    EXPECT_NEAR(id.fit.natural_frequency.value, c.hz, 0.15 * c.hz);
    EXPECT_NEAR(id.fit.damping.value, c.zeta, 0.15 * c.zeta);
    EXPECT_TRUE(id.richer_warranted);
    EXPECT_LT(id.fit.delay.std, 0.005);
  }
}

// The simulator's first-order robot (velocity feedforward): a lag fitted to its run is not
// identifiable, and says so instead of giving a number; the delay is still found.
TEST(IdentifyLoop, FirstOrderLagOfTheSimulatorsRobotIsNotIdentifiable) {
  sim::RobotOptions robot;
  robot.time_constant_s = 0.04;
  const LoopLog log = ToLog(SimulatedRun(0.063, robot, 3));
  IdentifyOptions o;
  o.model = RobotModel::kFirstOrder;
  o.servo_rate = 140;
  const LoopIdentification id = IdentifyLoop(log, o);
  EXPECT_FALSE(id.fit.time_constant.identifiable);
  EXPECT_TRUE(std::isnan(id.fit.time_constant.value));
  EXPECT_FALSE(id.fit.time_constant.reason.empty());
  EXPECT_FALSE(id.richer_warranted);
  EXPECT_NEAR(id.delay_fit.delay.value, 0.063, 0.005);
  EXPECT_NEAR(id.timing.Latency(), 0.063, 0.005);  // the delay model's timing, the one chosen
}

// The gain bounds are stability/discrete.h's at the identified timing: for an ideal robot
// with one sample of delay, the closed forms k_max = 1/T and k_osc = 1/(4T).
TEST(IdentifyLoop, GainBoundsAtTheIdentifiedTiming) {
  sim::RobotOptions robot;
  robot.ideal = true;
  sim::ServoOptions so;
  const double T = 1 / so.rate_hz;
  const LoopLog log = ToLog(SimulatedRun(T, robot, 5));
  const LoopIdentification id = IdentifyLoop(log, {});
  EXPECT_NEAR(id.fit.delay.value, T, 1e-3);
  EXPECT_NEAR(id.fit.gain.value, 1.0, 1e-3);
  const double g = id.fit.gain.value, d = id.fit.delay.value;
  // k_max of x^(d+2) - x^(d+1) + T k g ((1 - f) x + f) near d = 1 sample: 1/(T g) at f = 0.
  EXPECT_NEAR(id.bounds.k_max, 1 / (T * g), 0.03 / T);
  EXPECT_NEAR(id.bounds.k_osc, 1 / (4 * T * g), 0.03 / T);
  EXPECT_NEAR(id.timing.Latency(), d, 1e-12);
}

// Without feedforward (v = (s - p) / τ at each tick, the identified first-order model) the
// simulator's first-order robot lags its set point, and τ is identified with the delay: τ of
// 5-80 ms at delays of 0-120 ms, within 5 ms and 15 %.
TEST(IdentifyLoop, FirstOrderLagWithoutFeedforwardIsIdentified) {
  struct Case {
    double latency, tau;
  };
  for (const Case c : {Case{0.063, 0.01}, Case{0.0, 0.02}, Case{0.12, 0.08}, Case{0.03, 0.05}}) {
    SCOPED_TRACE(::testing::Message() << "latency " << c.latency << " s, tau " << c.tau << " s");
    sim::RobotOptions robot;
    robot.feedforward = false;
    robot.time_constant_s = c.tau;
    const LoopLog log = ToLog(SimulatedRun(c.latency, robot, 11));
    IdentifyOptions o;
    o.model = RobotModel::kFirstOrder;
    o.servo_rate = 140;
    const LoopIdentification id = IdentifyLoop(log, o);
    ASSERT_TRUE(id.fit.time_constant.identifiable) << id.fit.time_constant.reason;
    EXPECT_NEAR(id.fit.time_constant.value, c.tau, 0.15 * c.tau);
    EXPECT_NEAR(id.fit.delay.value, c.latency, 0.005);
    EXPECT_TRUE(id.richer_warranted);
  }
}

// The largest stable gain of the simulated loop, by bisection on the gain: a run from 2 mm away
// at exact calibration (M = I) is stable when it ends within a fifth of its start offset.
double SimulatedKMax(double latency, const sim::RobotOptions& robot, double lo, double hi) {
  auto stable = [&](double k) {
    sim::ServoOptions o;
    o.latency_s = latency;
    o.gain = k;
    o.duration_s = 15;
    o.robot = robot;
    const geometry::Rig rig = testing::PaperRig();
    const sim::ServoSummary s = sim::RunServo(rig, rig, {0.002, 0, 0}, {0, 0, 0}, o);
    return !s.diverged && s.final_position_error_m < 0.2 * 0.002;
  };
  EXPECT_TRUE(stable(lo));
  EXPECT_FALSE(stable(hi));
  while (hi - lo > 0.005 * lo) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The identified loop's predicted k_max (ComputeGainBounds at the identified period and latency,
// M = g I, with the identified robot's response) against the simulated loop's own, found by
// bisection: within 10 % for the ideal robot, the inner servo that feeds the command forward,
// its first-order lag without feedforward and its second-order response.
TEST(IdentifyLoop, PredictedKMaxMatchesTheSimulatedLoops) {
  struct Case {
    double latency;
    sim::RobotOptions robot;
    RobotModel model;
  };
  sim::RobotOptions ideal, servo, lag, slow_lag;
  ideal.ideal = true;
  lag.feedforward = slow_lag.feedforward = false;
  lag.time_constant_s = 0.04;
  slow_lag.time_constant_s = 0.075;
  const std::vector<Case> cases = {{0.02, ideal, RobotModel::kDelay},
                                   {0.063, ideal, RobotModel::kDelay},
                                   {0.11, ideal, RobotModel::kDelay},
                                   {0.063, servo, RobotModel::kDelay},
                                   {0.02, lag, RobotModel::kFirstOrder},
                                   {0.1, slow_lag, RobotModel::kFirstOrder},
                                   {0.03, SecondOrder(2, 0.5), RobotModel::kSecondOrder},
                                   {0.08, SecondOrder(4.5, 0.9), RobotModel::kSecondOrder}};
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message()
                 << "latency " << c.latency << " s, "
                 << (c.robot.ideal ? "ideal robot" : "inner servo") << ", " << ToString(c.model));
    IdentifyOptions o;
    o.model = c.model;
    o.servo_rate = c.robot.ideal ? 0 : 140;
    const LoopIdentification id = IdentifyLoop(ToLog(SimulatedRun(c.latency, c.robot, 13)), o);
    EXPECT_EQ(id.richer_warranted, c.model != RobotModel::kDelay);
    ASSERT_FALSE(id.bounds.k_max_unbounded);
    const double simulated =
        SimulatedKMax(c.latency, c.robot, 0.3 * id.bounds.k_max, 2 * id.bounds.k_max);
    EXPECT_NEAR(id.bounds.k_max, simulated, 0.1 * simulated);
  }
}

TEST(IdentifyLoop, RefusesBadRuns) {
  sim::RobotOptions robot;
  robot.ideal = true;
  LoopLog log = ToLog(SimulatedRun(0.063, robot, 9));
  LoopLog few = log;
  few.t.resize(10), few.u.resize(10), few.r.resize(10), few.line.resize(10);
  testing::ExpectInputError([&] { IdentifyLoop(few, {}); }, "too few frames");
  LoopLog still = log;
  for (auto& u : still.u) u.setZero();
  testing::ExpectInputError([&] { IdentifyLoop(still, {}); }, "every command is zero");
  LoopLog stuck = log;
  for (auto& r : stuck.r) r = log.r[0];
  testing::ExpectInputError([&] { IdentifyLoop(stuck, {}); }, "does not follow the commands");
  LoopLog uneven = log;
  for (size_t i = 40; i < uneven.t.size(); ++i) uneven.t[i] += 0.02;
  testing::ExpectInputError([&] { IdentifyLoop(uneven, {}); }, ":42: field 't'");
}

}  // namespace
}  // namespace vergence::identify
