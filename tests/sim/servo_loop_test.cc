#include "vergence/sim/servo_loop.h"

#include <gtest/gtest.h>

#include "vergence/geometry/perturb.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"

namespace vergence::sim {
namespace {

geometry::Rig PaperRig() {
  return io::ReadRig(std::string(VERGENCE_SOURCE_DIR) + "/data/rigs/paper.json").rig;
}

// T = 0.063 s, one sample of delay: the sampled model predicts k_osc = 3.97 and k_max = 15.87
// at exact calibration (M = I).
ServoOptions PaperTiming(double gain) {
  ServoOptions o;
  o.rate_hz = 1 / 0.063;
  o.latency_s = 0.063;  // exactly one sample
  o.gain = gain;
  o.duration_s = 20;
  return o;
}

TEST(ServoLoop, ExactCalibrationFollowsTheSampledModel) {
  const geometry::Rig rig = PaperRig();
  const Eigen::Vector3d goal(0, 0, 0), start(0.03, 0.02, -0.02);
  const ServoSummary slow = RunServo(rig, rig, start, goal, PaperTiming(3.0));
  EXPECT_TRUE(slow.converged);
  EXPECT_FALSE(slow.oscillating);
  EXPECT_LT(slow.overshoot_m, 1e-4);  // overdamped: no overshoot
  EXPECT_LT(slow.final_position_error_m, 1e-6);
  const ServoSummary fast = RunServo(rig, rig, start, goal, PaperTiming(10.0));
  EXPECT_TRUE(fast.converged);
  EXPECT_TRUE(fast.oscillating);  // underdamped between k_osc and k_max
  EXPECT_GT(fast.overshoot_m, 1e-3);
  const ServoSummary unstable = RunServo(rig, rig, start, goal, PaperTiming(16.5));
  EXPECT_FALSE(unstable.converged);  // beyond k_max = 15.87
  const ServoSummary edge = RunServo(rig, rig, start, goal, PaperTiming(15.0));
  EXPECT_TRUE(edge.converged);
}

TEST(ServoLoop, Figure7InwardRotationGainOneFailsGainHalfHolds) {
  // Inside the band the analysis finds (7.10..7.79 deg for this rig): gain 1.0 is
  // unstable, gain 0.5 is stable, and the converged point is the true goal.
  const geometry::Rig est = PaperRig();
  const geometry::Rig truth = geometry::ApplyPerturbation(est, "inward=7.45");
  const Eigen::Vector3d goal(0, 0, 0), start(0.01, -0.005, 0.005);
  const ServoSummary k1 = RunServo(truth, est, start, goal, PaperTiming(1.0));
  EXPECT_FALSE(k1.converged);
  const ServoSummary k05 = RunServo(truth, est, start, goal, PaperTiming(0.5));
  EXPECT_TRUE(k05.converged);
  EXPECT_LT(k05.final_position_error_m, 1e-6);  // image-based: precision unchanged
  // Outside the band on the stable side both gains hold.
  const geometry::Rig mild = geometry::ApplyPerturbation(est, "inward=5");
  EXPECT_TRUE(RunServo(mild, est, start, goal, PaperTiming(1.0)).converged);
}

TEST(ServoLoop, TheDelayIsWhatLimitsTheGain) {
  // Without delay the limit is |1 - T k| < 1, k < 2/T = 31.7: the gain that fails with one
  // sample of delay (16.5) converges, and 33 fails.
  const geometry::Rig rig = PaperRig();
  const Eigen::Vector3d goal(0, 0, 0), start(0.03, 0.02, -0.02);
  ServoOptions o = PaperTiming(16.5);
  o.latency_s = 0;
  EXPECT_TRUE(RunServo(rig, rig, start, goal, o).converged);
  o.gain = 33;
  EXPECT_FALSE(RunServo(rig, rig, start, goal, o).converged);
}

TEST(ServoLoop, RejectsBadOptions) {
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.rate_hz = 0;
  EXPECT_THROW(RunServo(rig, rig, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), o),
               InputError);
  o = ServoOptions{};
  o.projection = control::Projection::kPosition;
  EXPECT_THROW(RunServo(rig, rig, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), o),
               InputError);
}

}  // namespace
}  // namespace vergence::sim
