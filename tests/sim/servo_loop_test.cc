#include "vergence/sim/servo_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "testing/rigs.h"
#include "vergence/geometry/perturb.h"
#include "vergence/sim/robot.h"
#include "vergence/stability/discrete.h"
#include "vergence/util/error.h"

namespace vergence::sim {
namespace {

using testing::PaperRig;

// T = 0.063 s, one sample of delay, ideal robot: the sampled model predicts k_osc = 3.97
// and k_max = 15.87 at exact calibration (M = I).
ServoOptions PaperTiming(double gain) {
  ServoOptions o;
  o.rate_hz = 1 / 0.063;
  o.latency_s = 0.063;  // exactly one sample
  o.gain = gain;
  o.duration_s = 20;
  o.robot.ideal = true;
  o.converge_tol_m = 1e-4;
  return o;
}

TEST(ServoLoop, ExactCalibrationFollowsTheSampledModel) {
  const geometry::Rig rig = PaperRig();
  const Eigen::Vector3d goal(0, 0, 0), start(0.03, 0.02, -0.02);
  const ServoSummary slow = RunServo(rig, rig, start, goal, PaperTiming(3.0));
  EXPECT_TRUE(slow.converged);
  EXPECT_FALSE(slow.oscillating);
  EXPECT_LT(slow.overshoot_m, 1e-4);  // overdamped (k < k_osc): no overshoot
  EXPECT_LT(slow.final_position_error_m, 1e-6);
  const ServoSummary fast = RunServo(rig, rig, start, goal, PaperTiming(10.0));
  EXPECT_TRUE(fast.converged);
  EXPECT_FALSE(fast.oscillating);     // rings, but the ringing decays
  EXPECT_GT(fast.overshoot_m, 1e-3);  // underdamped between k_osc and k_max
  const ServoSummary unstable = RunServo(rig, rig, start, goal, PaperTiming(16.5));
  EXPECT_FALSE(unstable.converged);  // beyond k_max = 15.87
  // The growing oscillation saturates at the robot's speed limit: a persistent cycle.
  EXPECT_TRUE(unstable.oscillating);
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

TEST(ServoLoop, TheErrorFollowsTheSampledRecursionExactly) {
  // Exact calibration, ideal robot, one sample of delay: e[n+1] = e[n] - T k e[n-1] holds
  // for small errors, so |e| follows the scalar recursion started at e[0], e[1] = e[0].
  const geometry::Rig rig = PaperRig();
  ServoOptions o = PaperTiming(6.0);
  o.duration_s = 2;
  const ServoSummary s =
      RunServo(rig, rig, Eigen::Vector3d(1e-5, 0, 0), Eigen::Vector3d::Zero(), o);
  const double c = 0.063 * 6.0;
  double e_prev = 1, e = 1;  // relative to e[0]
  const double e0 = s.trajectory[0].error_px.head<3>().norm();
  for (size_t n = 1; n + 1 < s.trajectory.size() && n < 25; ++n) {
    const double next = e - c * e_prev;
    e_prev = e;
    e = next;
    const Eigen::Vector3d en = s.trajectory[n + 1].error_px.head<3>();
    const double signed_ratio = en.dot(s.trajectory[0].error_px.head<3>()) / (e0 * e0);
    EXPECT_NEAR(signed_ratio, e, 1e-4) << "sample " << n + 1;
  }
}

// Reversals (gyration) count the sign changes of the along-track error beyond 2 % of the
// move: at exact calibration with an ideal robot the error follows e[n+1] = e[n] - T k e[n-1]
// along the approach line (a 0.1 mm move: linear to rounding), so the count is the
// recursion's. k = 3 (overdamped): none; k = 10 (underdamped, decaying): the recursion's 4.
TEST(ServoLoop, ReversalsCountTheGyrationOfTheSampledRecursion) {
  const geometry::Rig rig = PaperRig();
  const Eigen::Vector3d goal(0, 0, 0), start(6e-5, 4e-5, -4e-5);
  for (const double k : {3.0, 10.0}) {
    ServoOptions o = PaperTiming(k);
    o.converge_tol_m = 1e-7;
    const ServoSummary s = RunServo(rig, rig, start, goal, o);
    const double c = 0.063 * k;
    double e_prev = 1, e = 1, sign = 1;
    int expected = 0;
    for (int n = 0; n < 300; ++n) {
      const double next = e - c * e_prev;
      e_prev = e;
      e = next;
      if (std::abs(e) > 0.02) {
        const double sg = e > 0 ? 1 : -1;
        expected += sg != sign;
        sign = sg;
      }
    }
    EXPECT_EQ(s.reversals, expected) << "k = " << k;
    EXPECT_EQ(expected, k < 4 ? 0 : 4) << "k = " << k;  // the recursion itself
  }
}

TEST(ServoLoop, ImageTrajectoryUnderPControlIsAStraightLine) {
  // Exact calibration, P control: e decays along its initial direction, so the robot
  // point's image moves along the straight line to the goal in camera 1 (both rows
  // controlled) and, to within the epipolar coupling of row 4, in camera 2; the path in
  // space is curved.
  const geometry::Rig rig = PaperRig();
  ServoOptions o = PaperTiming(2.0);
  o.duration_s = 5;
  const ServoSummary s =
      RunServo(rig, rig, Eigen::Vector3d(0.08, 0.06, 0.05), Eigen::Vector3d::Zero(), o);
  ASSERT_TRUE(s.converged);
  for (int cam = 0; cam < 2; ++cam) {
    const Eigen::Vector2d a = s.trajectory.front().y.segment<2>(2 * cam);
    const Eigen::Vector2d b = s.trajectory.back().y.segment<2>(2 * cam);
    const Eigen::Vector2d d = (b - a).normalized();
    double worst = 0;
    for (const auto& p : s.trajectory) {
      const Eigen::Vector2d q = p.y.segment<2>(2 * cam) - a;
      worst = std::max(worst, std::abs(q.x() * d.y() - q.y() * d.x()));
    }
    const double chord_px = 961.5 * (b - a).norm();
    // Camera 1: off the line by a tiny fraction of its length (the robot moves straight
    // in space within each sample, which curves its image by second-order terms).
    EXPECT_LT(961.5 * worst, (cam == 0 ? 0.002 : 0.01) * chord_px) << "camera " << cam + 1;
  }
  // In space the path is not straight.
  const Eigen::Vector3d a = s.trajectory.front().r, b = s.trajectory.back().r;
  double off = 0;
  for (const auto& p : s.trajectory) {
    off = std::max(off,
                   ((p.r - a) - (p.r - a).dot((b - a).normalized()) * (b - a).normalized()).norm());
  }
  EXPECT_GT(off, 1e-3);
}

TEST(ServoLoop, ProportionalIntegralControlFollowsTheSampledPiModel) {
  // Exact calibration (M = I), ideal robot, T = 0.063 s, one sample of delay: the PI loop is
  // stable exactly when the roots of (x - 1)^2 x + T k (x - 1) + T^2 k2 lie inside the unit
  // circle (stability/discrete.h). Check a stable and an unstable integral gain.
  const geometry::Rig rig = PaperRig();
  const Eigen::Vector3d goal(0, 0, 0), start(0.01, 0.01, 0.005);
  for (double k2 : {2.0, 40.0}) {
    stability::SampledOptions so;
    so.period = 0.063;
    so.delay = 1;
    so.gain = 3;
    so.integral_gain = k2;
    const bool predicted = stability::AnalyseEigenvalue(so, 1.0).stable;
    EXPECT_EQ(predicted, k2 < 10) << "the two cases straddle the PI stability limit";
    ServoOptions o = PaperTiming(3);
    o.integral_gain = k2;
    o.duration_s = 40;
    const ServoSummary s = RunServo(rig, rig, start, goal, o);
    EXPECT_EQ(s.converged, predicted) << "k2 = " << k2;
    if (predicted) {
      EXPECT_LT(s.final_position_error_m, 1e-6);
    }
  }
}

TEST(ServoLoop, ObserverEstimateConvergesToTheRobotPoint) {
  // Eq. (17): dr_hat/dt = u - k3 A^T (A r_hat - b). Under a calibration error the observer's
  // fixed point is the controller's triangulated point, which it approaches exponentially;
  // the loop still converges to the true goal (image-based).
  const geometry::Rig est = PaperRig();
  const geometry::Rig truth = geometry::ApplyPerturbation(est, "1.yaw=1,2.x=0.005");
  ServoOptions o = PaperTiming(1.0);
  o.observer = true;
  o.observer_gain = 5;
  o.duration_s = 30;
  const Eigen::Vector3d goal(0, 0, 0);
  const ServoSummary s = RunServo(truth, est, Eigen::Vector3d(0.02, 0.01, 0.01), goal, o);
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.final_position_error_m, 1e-6);
  // At the end r_hat equals the triangulation of the (constant) measurement.
  ServoOptions tri = o;
  tri.observer = false;
  const ServoSummary t = RunServo(truth, est, Eigen::Vector3d(0.02, 0.01, 0.01), goal, tri);
  EXPECT_LT((s.trajectory.back().r_hat - t.trajectory.back().r_hat).norm(), 1e-5);
  // A weak observer (k3 = 0.05: depth rate ~ k3 * 0.03 /s) has not caught up by the end.
  ServoOptions weak = o;
  weak.observer_gain = 0.05;
  const ServoSummary w = RunServo(truth, est, Eigen::Vector3d(0.02, 0.01, 0.01), goal, weak);
  EXPECT_GT((w.trajectory.back().r_hat - t.trajectory.back().r_hat).norm(),
            100 * (s.trajectory.back().r_hat - t.trajectory.back().r_hat).norm());
}

TEST(ServoLoop, StiffObserverStaysStable) {
  // k3 = 40 at 18.5 Hz: an explicit Euler step would multiply the estimate's error by
  // 1 - T k3 |A^T A| < -1 in the lateral directions; the implicit step is stable.
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.robot.ideal = true;
  o.observer = true;
  o.observer_gain = 40;
  const ServoSummary s =
      RunServo(rig, rig, Eigen::Vector3d(0.02, 0.01, 0.01), Eigen::Vector3d::Zero(), o);
  EXPECT_TRUE(s.converged);
  EXPECT_LT((s.trajectory.back().r_hat - s.trajectory.back().r).norm(), 1e-6);
}

TEST(ServoLoop, TheSetPointRampIsAFunctionOfTimeNotOfMeasuredFrames) {
  // A moving set point (20 px/s) with frames dropped during the ramp: the true set point at
  // every frame is the same as without the drop, and so is the time the ramp ends.
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.task.image_speed_px_s = 20;
  o.duration_s = 8;
  const Eigen::Vector3d start(0.02, 0.02, 0.01);
  const ServoSummary clean = RunServo(rig, rig, start, Eigen::Vector3d::Zero(), o);
  o.faults = {ParseFault("drop@0.5+0.3")};
  const ServoSummary dropped = RunServo(rig, rig, start, Eigen::Vector3d::Zero(), o);
  ASSERT_EQ(clean.trajectory.size(), dropped.trajectory.size());
  for (size_t n = 0; n < clean.trajectory.size(); ++n) {
    EXPECT_LT((clean.trajectory[n].set_point - dropped.trajectory[n].set_point).norm(), 1e-12)
        << "frame " << n;
  }
  EXPECT_TRUE(clean.converged);
  EXPECT_TRUE(dropped.converged);
}

TEST(ServoLoop, InnerServoRobotStillConvergesAndRespectsItsLimits) {
  const geometry::Rig rig = PaperRig();
  ServoOptions o;  // paper timing: 18.5 Hz, 63 ms latency, 140 Hz inner servo
  o.gain = 3;
  o.robot.max_speed_m_s = 0.05;
  const ServoSummary s =
      RunServo(rig, rig, Eigen::Vector3d(0.1, 0.05, 0.05), Eigen::Vector3d::Zero(), o);
  EXPECT_TRUE(s.converged);
  EXPECT_LE(s.max_speed_m_s, 0.05 + 1e-12);
  EXPECT_GT(s.max_speed_m_s, 0.049);  // the limit was reached
}

TEST(ServoLoop, CameraBumpMidRunRecovers) {
  // Image-based control: a camera moved 3 cm and turned 3 degrees while running moves the
  // images of both the robot point and the goal; the loop converges to the same point.
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.duration_s = 12;
  o.faults = {ParseFault("move@5:1.y=0.03,1.yaw=3,2.x=-0.02,2.pitch=-2")};
  const ServoSummary s =
      RunServo(rig, rig, Eigen::Vector3d(0.02, 0.02, 0.02), Eigen::Vector3d::Zero(), o);
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.final_position_error_m, 1e-6);
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_TRUE(s.faults[0].recovered);
  EXPECT_LT(s.faults[0].recovery_time_s, 5.0);
}

TEST(ServoLoop, DroppedFramesLostFeaturesAndLatencySpikesAreReported) {
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.duration_s = 15;
  o.faults = {ParseFault("drop@1+0.5"), ParseFault("lose@3+0.3:2"),
              ParseFault("spike@6.01+0.5:0.2")};
  const ServoSummary s =
      RunServo(rig, rig, Eigen::Vector3d(0.02, 0.01, 0.01), Eigen::Vector3d::Zero(), o);
  EXPECT_TRUE(s.converged);
  ASSERT_EQ(s.faults.size(), 3u);
  // Frames at n / 18.5 s: [1, 1.5) holds frames 19..27, [3, 3.3) 56..61, [6.01, 6.51)
  // 112..120.
  EXPECT_EQ(s.faults[0].frames_affected, 9);
  EXPECT_EQ(s.faults[1].frames_affected, 6);
  EXPECT_EQ(s.faults[2].frames_affected, 9);
  EXPECT_EQ(s.lost_frames, 15);  // dropped, or camera 2 without the robot point (drop4)
  EXPECT_EQ(s.track_losses, 1);
  for (const FaultReport& f : s.faults) EXPECT_TRUE(f.recovered) << f.fault.spec;
}

TEST(ServoLoop, PersistentOscillationIgnoresDecayAndNoise) {
  std::vector<Eigen::Vector3d> ring, steady, noise;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1e-3);
  for (int n = 0; n < 400; ++n) {
    const double c = std::cos(2 * M_PI * n / 17.0);
    ring.emplace_back(0.01 * std::exp(-n / 30.0) * c, 0, 0);
    steady.emplace_back(0.01 * c, 0.004 * c, 0);
    noise.push_back({g(rng), g(rng), g(rng)});
  }
  EXPECT_FALSE(PersistentOscillation(ring, 1e-4));
  EXPECT_TRUE(PersistentOscillation(steady, 1e-4));
  EXPECT_FALSE(PersistentOscillation(noise, 1e-4));  // broadband
  EXPECT_FALSE(PersistentOscillation(steady, 0.1));  // below the amplitude floor
}

TEST(ServoLoop, SquareTaskVisitsItsCorners) {
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.task = SquareTask(0.04445, 20, 0.5);
  o.duration_s = 40;
  const ServoSummary s =
      RunServo(rig, rig, Eigen::Vector3d(0.0, 0.01, 0.01), Eigen::Vector3d::Zero(), o);
  EXPECT_TRUE(s.converged) << "one full round: " << s.legs_completed << " legs";
  // The set point's true 3D path spans the square: 1.75 in up and across.
  double zmax = -1, ymax = -1;
  for (const auto& p : s.trajectory) {
    zmax = std::max(zmax, p.set_point.z());
    ymax = std::max(ymax, p.set_point.y());
  }
  EXPECT_NEAR(zmax, 0.04445, 0.003);
  EXPECT_NEAR(ymax, 0.04445, 0.003);
}

TEST(ServoLoopImages, ExactCalibrationConvergesToWithinTheTrackersPrecision) {
  // Rendered images and corner tracking, the paper's timing and the inner-servo robot.
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.mode = Mode::kImages;
  o.duration_s = 8;
  const Eigen::Vector3d start(0.03, 0.02, 0.02), goal(0, 0, 0);
  const ServoSummary img = RunServo(rig, rig, start, goal, o);
  EXPECT_TRUE(img.converged);
  EXPECT_EQ(img.track_losses, 0);
  // The tracker's corner bias (< 0.35 px, imaging tests) maps to well under a millimetre.
  EXPECT_LT(img.final_position_error_m, 1e-3);
  EXPECT_LT(img.final_image_error_px, 0.2);
  // Fast mode (exact projections) follows the same path to within the tracker's error.
  o.mode = Mode::kFast;
  const ServoSummary fast = RunServo(rig, rig, start, goal, o);
  ASSERT_EQ(fast.trajectory.size(), img.trajectory.size());
  double worst = 0;
  for (size_t n = 0; n < fast.trajectory.size(); ++n) {
    worst = std::max(worst, (fast.trajectory[n].r - img.trajectory[n].r).norm());
  }
  EXPECT_LT(worst, 1.5e-3);
  EXPECT_LT(fast.final_position_error_m, 1e-4);  // still closing in at e^-8
}

TEST(ServoLoopImages, TracksLostByABumpOrAnOcclusionAreReacquired) {
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.mode = Mode::kImages;
  o.duration_s = 14;
  o.faults = {ParseFault("move@5:1.y=0.03,1.yaw=3"), ParseFault("lose@9+0.5:2")};
  const ServoSummary s =
      RunServo(rig, rig, Eigen::Vector3d(0.03, 0.02, 0.02), Eigen::Vector3d::Zero(), o);
  EXPECT_TRUE(s.converged);
  EXPECT_GE(s.track_losses, 5);  // every corner of camera 1 at the bump, the robot's in camera 2
  EXPECT_LT(s.final_position_error_m, 1e-3);
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_TRUE(s.faults[0].recovered);
  EXPECT_LT(s.faults[0].max_error_m, 1e-3);  // the bump has no adverse effect
  EXPECT_TRUE(s.faults[1].recovered);
  EXPECT_EQ(s.faults[1].frames_affected, 9);
}

TEST(Robot, InnerServoFollowsAConstantCommandWithoutSteadyStateError) {
  RobotOptions ro;
  ro.max_accel_m_s2 = 1e6;  // limits out of the way
  Robot free(ro, Eigen::Vector3d::Zero());
  free.Command(Eigen::Vector3d(0.1, 0, 0));
  free.AdvanceTo(2.0);
  // Integral action: the point ends on the integrated command, no lag.
  EXPECT_NEAR(free.velocity().x(), 0.1, 1e-9);
  EXPECT_NEAR(free.position().x(), 0.2, 1e-9);
  // With the 5 m/s^2 limit the ramp-up (20 ms) costs at most u^2 / (2 a) = 1 mm.
  ro.max_accel_m_s2 = 5;
  Robot limited(ro, Eigen::Vector3d::Zero());
  limited.Command(Eigen::Vector3d(0.1, 0, 0));
  limited.AdvanceTo(0.005);
  EXPECT_LE(limited.velocity().x(), 5 * (0.005 + 1 / 140.0) + 1e-12);
  limited.AdvanceTo(2.0);
  EXPECT_NEAR(limited.velocity().x(), 0.1, 1e-9);
  EXPECT_GT(limited.position().x(), 0.2 - 0.001);
  EXPECT_LT(limited.position().x(), 0.2);
  ro.ideal = true;
  Robot ideal(ro, Eigen::Vector3d::Zero());
  ideal.Command(Eigen::Vector3d(0.1, 0, 0));
  ideal.AdvanceTo(2.0);
  EXPECT_DOUBLE_EQ(ideal.position().x(), 0.2);
}

TEST(ServoLoop, RejectsBadOptions) {
  const geometry::Rig rig = PaperRig();
  ServoOptions o;
  o.rate_hz = 0;
  EXPECT_THROW(RunServo(rig, rig, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), o),
               InputError);
  o = ServoOptions{};
  o.task.set_points[0].w = {0.5, 0, 0};
  EXPECT_THROW(RunServo(rig, rig, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), o),
               InputError);
  o.task.set_points[0].w = {1, 0, 0};
  o.task.repeat = true;  // a repeating task needs two set points
  EXPECT_THROW(RunServo(rig, rig, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), o),
               InputError);
  o = ServoOptions{};
  o.observer = true;
  o.projection = control::Reduction::kPosition;
  EXPECT_THROW(RunServo(rig, rig, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), o),
               InputError);
  EXPECT_THROW(ParseFault("move@2"), InputError);
  EXPECT_THROW(ParseFault("drop@2"), InputError);
  EXPECT_THROW(ParseFault("bump@2:1.x=1"), InputError);
  EXPECT_THROW(ParseFault("spike@x+1:0.1"), InputError);
  o = ServoOptions{};
  o.faults = {ParseFault("lose@1+1:cam9")};
  EXPECT_THROW(RunServo(rig, rig, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), o),
               InputError);
}

}  // namespace
}  // namespace vergence::sim
