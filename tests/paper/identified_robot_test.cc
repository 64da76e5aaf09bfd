#include "vergence/paper/identified_robot.h"

#include <gtest/gtest.h>

#include "testing/rigs.h"
#include "vergence/util/format.h"

namespace vergence::paper {
namespace {

// The Figure 6 move of the sweep's manifest (data/experiments/figure6_robot.json).
SweptRobot Figure6Move(double latency) {
  SweptRobot s;
  s.label = "test model";
  s.latency_s = latency;
  s.start = {0.012, 0.015, 0.012};
  s.goal = {0, 0, 0};
  s.gain = 3;
  s.duration_s = 6;
  return s;
}

// A second-order robot of the sweep, identified back from its own gain-3 run: the simulator's
// latency, frequency and damping within 5 ms and 15 %, and the paragraph states those values.
TEST(IdentifiedRobot, SecondOrderModelIsIdentifiedBackFromItsOwnRun) {
  SweptRobot s = Figure6Move(0.063);
  s.robot.response = sim::RobotResponse::kSecondOrder;
  s.robot.natural_frequency_hz = 2;
  s.robot.damping = 0.4;
  const IdentifiedRobot id = IdentifyBack(testing::PaperRig(), s);
  ASSERT_EQ(id.model, identify::RobotModel::kSecondOrder);
  const identify::ModelFit& f = id.id.fit;
  EXPECT_NEAR(f.delay.value, 0.063, 0.005);
  ASSERT_TRUE(f.natural_frequency.identifiable) << f.natural_frequency.reason;
  EXPECT_NEAR(f.natural_frequency.value, 2, 0.15 * 2);
  EXPECT_NEAR(f.damping.value, 0.4, 0.15 * 0.4);
  EXPECT_TRUE(id.id.richer_warranted);
  const std::string md = IdentifiedRobotParagraph(s, id);
  EXPECT_NE(md.find(util::Format("%.3g", f.natural_frequency.value) + " ±"), std::string::npos)
      << md;
  EXPECT_NE(md.find(util::Format("%.1f", 1000 * f.delay.value) + " ±"), std::string::npos) << md;
  EXPECT_NE(md.find("swept 63.0 ms"), std::string::npos) << md;
  // The identified response is in the sampled model, and its limits say what the simulated loop
  // of this robot does (the Figure 6 sweep: gain 4 converges, with overshoot and reversals).
  EXPECT_EQ(id.id.timing.robot.response, stability::PlantResponse::kSecondOrder);
  EXPECT_NE(md.find("second-order response"), std::string::npos) << md;
  EXPECT_NE(md.find("k_max = " + util::Format("%.3g", id.id.bounds.k_max)), std::string::npos)
      << md;
  EXPECT_GT(id.id.bounds.k_max, 4);
  EXPECT_LT(id.id.bounds.k_osc, 4);
  EXPECT_NE(md.find("gain 4 is stable and underdamped"), std::string::npos) << md;
}

// The sweep's first-order robot feeds its command forward: the delay model is asked for, and its
// delay is the simulator's latency (with an acceleration limit that does not act on the move's
// first step: at the default 5 m/s^2 it does, and the step looks later and smaller).
TEST(IdentifiedRobot, FeedforwardRobotIsIdentifiedAsItsDelay) {
  SweptRobot s = Figure6Move(0.093);
  s.robot.time_constant_s = 0.04;
  s.robot.max_accel_m_s2 = 1000;
  const IdentifiedRobot id = IdentifyBack(testing::PaperRig(), s);
  ASSERT_EQ(id.model, identify::RobotModel::kDelay);
  EXPECT_NEAR(id.id.fit.delay.value, 0.093, 0.005);
  EXPECT_NEAR(id.id.fit.gain.value, 1, 0.02);
}

}  // namespace
}  // namespace vergence::paper
