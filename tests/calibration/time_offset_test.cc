// The clock offset between the images and the robot: the trajectory's interpolant and its
// derivative against numerical ones, the timed cost function against ceres::GradientChecker,
// and calibrations of simulated continuous-motion logs against the simulator's true offset.
#include "vergence/calibration/time_offset.h"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/calibration/trajectory.h"
#include "vergence/evidence/time_offset_evidence.h"
#include "vergence/io/trajectory_csv.h"

namespace vergence::calibration {
namespace {

constexpr double kKnotTol = 1e-12;       // m, rad: the interpolant through its samples
constexpr double kDerivativeTol = 1e-6;  // relative to the speed: jets against differences
// Relative, GradientChecker, with the small first step below (it costs digits on the tiny
// derivatives with respect to k3).
constexpr double kGradientTol = 1e-5;
constexpr double kOffsetTol = 1e-3;  // s: the target's "within 1 ms"

// A smooth test trajectory on non-uniform stamps: a helix with a turning tool.
io::Trajectory Helix(int n, double rate) {
  io::Trajectory tr;
  tr.source = "helix";
  double t = 0;
  for (int k = 0; k < n; ++k) {
    t += (1.0 + 0.3 * std::sin(1.7 * k)) / rate;
    tr.t.push_back(t);
    tr.positions.emplace_back(0.1 * std::cos(2 * t), 0.1 * std::sin(2 * t), 0.05 * t);
    tr.orientations.emplace_back(Eigen::AngleAxisd(0.8 * t, Eigen::Vector3d(1, 2, 3).normalized()) *
                                 Eigen::AngleAxisd(0.3 * std::sin(t), Eigen::Vector3d::UnitX()));
  }
  return tr;
}

TEST(Trajectory, PassesThroughItsSamples) {
  const io::Trajectory tr = Helix(50, 100.0);
  const TrajectoryInterpolant f(tr);
  for (size_t k = 0; k < tr.t.size(); ++k) {
    EXPECT_LT((f.PositionAt(tr.t[k]) - tr.positions[k]).norm(), kKnotTol);
    EXPECT_LT(f.OrientationAt(tr.t[k]).angularDistance(tr.orientations[k]), 1e-9);
  }
}

TEST(Trajectory, IsExactForAQuadraticOnUniformStamps) {
  io::Trajectory tr;
  for (int k = 0; k < 10; ++k) {
    const double t = 0.01 * k;
    tr.t.push_back(t);
    tr.positions.emplace_back(3 * t * t - t + 1, -2 * t * t, t);
    tr.orientations.push_back(Eigen::Quaterniond::Identity());
  }
  const TrajectoryInterpolant f(tr);
  for (double t = 0.012; t < 0.08; t += 0.0071) {
    const Eigen::Vector3d expected(3 * t * t - t + 1, -2 * t * t, t);
    EXPECT_LT((f.PositionAt(t) - expected).norm(), 1e-12) << t;
    const Eigen::Vector3d velocity(6 * t - 1, -4 * t, 1);
    EXPECT_LT((f.VelocityAt(t) - velocity).norm(), 1e-9) << t;
  }
}

// The jets' derivative of the pose with respect to time against central differences, inside
// segments (the rotation's derivative jumps at the samples; the position's does not).
TEST(Trajectory, JetDerivativeMatchesCentralDifferences) {
  const io::Trajectory tr = Helix(60, 80.0);
  const TrajectoryInterpolant f(tr);
  using Jet = ceres::Jet<double, 1>;
  for (int j = 1; j < 40; ++j) {
    const double t = tr.t[j] + 0.37 * (tr.t[j + 1] - tr.t[j]);
    Jet x[3], q[4];
    f.PoseAt(Jet(t, 0), x, q);
    const double h = 1e-6;
    double xp[3], qp[4], xm[3], qm[4];
    f.PoseAt(t + h, xp, qp);
    f.PoseAt(t - h, xm, qm);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(x[a].v[0], (xp[a] - xm[a]) / (2 * h), kDerivativeTol) << "x" << a << " t " << t;
    }
    for (int a = 0; a < 4; ++a) {
      EXPECT_NEAR(q[a].v[0], (qp[a] - qm[a]) / (2 * h), kDerivativeTol) << "q" << a << " t " << t;
    }
  }
  // Continuity of the velocity across a sample.
  for (int j = 2; j < 40; ++j) {
    const double e = 1e-9;
    EXPECT_LT((f.VelocityAt(tr.t[j] - e) - f.VelocityAt(tr.t[j] + e)).norm(), 1e-5);
  }
}

TEST(TimedReprojectionError, GradientCheckerAcceptsItWithTheOffset) {
  const geometry::Rig rig = testing::PaperRig();
  const geometry::Camera& cam = rig.cameras[0];
  io::Trajectory tr = Helix(80, 100.0);
  // Move the helix in front of the camera.
  for (Eigen::Vector3d& p : tr.positions) p.z() -= 0.02;
  const TrajectoryInterpolant f(tr);
  const Eigen::Quaterniond q(cam.R);
  double qq[4] = {q.w(), q.x(), q.y(), q.z()};
  double c[3] = {cam.c.x(), cam.c.y(), cam.c.z()};
  double k[4] = {cam.K(0, 0), cam.K(1, 1), cam.K(0, 2), cam.K(1, 2)};
  double d[5] = {-0.05, 0.01, 0.001, -0.002, 0.003};
  double tool[3] = {0.01, -0.02, 0.03};
  double delta[1] = {0.013};
  RotationManifold manifold;
  for (bool oriented : {false, true}) {
    std::unique_ptr<ceres::CostFunction> cost(TimedReprojectionError::Create(
        Eigen::Vector2d(300, 250), &f, tr.t[30] + 0.004, oriented, 0.0, {0, 0, 0}));
    const std::vector<const ceres::Manifold*> manifolds = {&manifold, nullptr, nullptr,
                                                           nullptr,   nullptr, nullptr};
    // Ridders' first step kept well inside one segment of the trajectory: the interpolant's
    // second derivative jumps at the samples (it is C1), which a wide step straddles.
    ceres::NumericDiffOptions nd;
    nd.ridders_relative_initial_step_size = 1e-4;
    ceres::GradientChecker checker(cost.get(), &manifolds, nd);
    ceres::GradientChecker::ProbeResults results;
    const double* params[6] = {qq, c, k, d, tool, delta};
    EXPECT_TRUE(checker.Probe(params, kGradientTol, &results)) << results.error_log;
    // dr/dδ is not zero: the offset moves the image.
    EXPECT_GT(results.jacobians[5].norm(), 1.0);
  }
}

SimulateOptions ContinuousLog(uint64_t seed, double delta, double speed = 0.15) {
  SimulateOptions o;
  o.samples = 300;
  o.noise_px = 0.3;
  o.trajectory_rate_hz = 250;
  o.speed_m_s = speed;
  o.time_offset_s = delta;
  o.seed = seed;
  return o;
}

CalibrationData DataOf(const SimulatedLog& sim) {
  CalibrationData data = FromMotionLog(sim.log);
  data.trajectory = std::make_shared<const TrajectoryInterpolant>(sim.trajectory);
  return data;
}

TEST(TimeOffset, SimulatorPutsTheImageAtTheShiftedPose) {
  const geometry::Rig truth = testing::PaperRig();
  const SimulatedLog sim = SimulateLog(truth, ContinuousLog(3, 0.04));
  const TrajectoryInterpolant f(sim.trajectory);
  for (size_t k = 0; k < sim.log.samples.size(); k += 17) {
    const double t = sim.log.samples[k].t;
    EXPECT_LT((f.PositionAt(t + 0.04) - sim.tracked_points[k]).norm(), 1e-6);
    EXPECT_LT((f.PositionAt(t) - sim.log.samples[k].position).norm(), 1e-6);
  }
}

// The cross-correlation is a start for the solver, not the estimate: the image speed is not
// proportional to the tool's (depth, direction), so its peak sits some milliseconds off.
constexpr double kStartTol = 0.025;  // s

TEST(TimeOffset, SpeedCorrelationStartsNearTheTruth) {
  const geometry::Rig truth = testing::PaperRig();
  for (double delta : {-0.045, 0.0, 0.03}) {
    const SpeedCorrelation c =
        InitialTimeOffset(DataOf(SimulateLog(truth, ContinuousLog(5, delta))), 0.2);
    EXPECT_NEAR(c.seconds, delta, kStartTol) << delta;
    EXPECT_GT(c.correlation, 0.5);
  }
}

TEST(TimeOffset, EstimatedWithinAMillisecondAndRefusedWhenStill) {
  const geometry::Rig truth = testing::PaperRig();
  const geometry::Rig nominal = PerturbRigRandomly(truth, 3.0, 0.03, 7);
  CalibrateOptions o;
  o.time_offset.mode = TimeOffsetMode::kEstimate;
  const double delta = 0.032;
  const SimulatedLog sim = SimulateLog(truth, ContinuousLog(11, delta));
  const CalibrateSummary s = Calibrate(DataOf(sim), &nominal, o);
  ASSERT_TRUE(s.covariance_ok);
  EXPECT_NEAR(s.time_offset.seconds, delta, kOffsetTol);
  EXPECT_GT(s.time_offset.std_s, 0);
  EXPECT_LT(std::abs(s.time_offset.seconds - delta), 4 * s.time_offset.std_s);
  EXPECT_EQ(s.parameter_names.back(), "time_offset");
  for (int i = 0; i < 2; ++i) EXPECT_LT(CentreError(s.rig.cameras[i], truth.cameras[i]), 1.5e-3);
  // Ignored, the same log's centres are off by about the speed times δ; the figure that
  // says so is within 30 % of the error.
  CalibrateOptions none;
  const CalibrateSummary n = Calibrate(DataOf(sim), &nominal, none);
  EXPECT_NEAR(n.time_offset.indicated_s, delta, 0.003);
  for (int i = 0; i < 2; ++i) {
    const double error_mm = 1e3 * CentreError(n.rig.cameras[i], truth.cameras[i]);
    EXPECT_GT(error_mm, 2.0);
    EXPECT_NEAR(n.time_offset.effect_mm[i], error_mm, 0.3 * error_mm) << i;
  }
  // Stop-and-go: still at every image, nothing to estimate.
  SimulateOptions still = ContinuousLog(11, 0.0, 0.0);
  still.sample_period_s = 0.5;
  testing::ExpectInputError([&] { Calibrate(DataOf(SimulateLog(truth, still)), &nominal, o); },
                            "time_offset none");
}

TEST(TimeOffset, RefusesATrajectoryThatDoesNotCoverTheImages) {
  const geometry::Rig truth = testing::PaperRig();
  SimulatedLog sim = SimulateLog(truth, ContinuousLog(2, 0.0));
  sim.log.samples[5].line = 9;
  io::Trajectory cut = sim.trajectory;
  cut.t.resize(cut.t.size() / 2);
  cut.positions.resize(cut.t.size());
  cut.orientations.resize(cut.t.size());
  CalibrationData data = FromMotionLog(sim.log);
  data.log_source = "log.csv";
  data.trajectory = std::make_shared<const TrajectoryInterpolant>(cut);
  CalibrateOptions o;
  o.time_offset.mode = TimeOffsetMode::kEstimate;
  testing::ExpectInputError([&] { CheckTimeOffsetInput(data, o); }, "field 't': the stamp");
  // Stamps that go backwards.
  CalibrationData back = DataOf(sim);
  back.log_source = "log.csv";
  std::swap(back.sample_times[8], back.sample_times[9]);
  back.sample_lines[9] = 12;
  testing::ExpectInputError([&] { CheckTimeOffsetInput(back, o); }, "log.csv:12: field 't'");
  // A clock offset without a trajectory.
  CalibrationData bare = FromMotionLog(sim.log);
  testing::ExpectInputError([&] { CheckTimeOffsetInput(bare, o); }, "robot.csv");
}

TEST(TimeOffset, ParsesItsValues) {
  EXPECT_EQ(ParseTimeOffset("estimate").mode, TimeOffsetMode::kEstimate);
  EXPECT_EQ(ParseTimeOffset("none").mode, TimeOffsetMode::kNone);
  EXPECT_DOUBLE_EQ(ParseTimeOffset("-0.025").seconds, -0.025);
  testing::ExpectInputError([] { ParseTimeOffset("20ms"); }, "expected estimate, none");
  testing::ExpectInputError([] { ParseTimeOffset("nan"); }, "expected estimate, none");
}

// The report's targets (reports/calibration.md, "Clock offset", 20 held-out experiments) on a
// few experiments of the tuning set: δ within 1 ms, error/σ RMS within 0.7–1.4, the centre
// error with δ estimated within 1.2× that of the δ = 0 log, and with δ ignored the bias figure
// within 30 % of the measured centre error.
TEST(TimeOffset, MeetsTheReportsTargetsOnTuningSeeds) {
  evidence::TimeOffsetEvidenceOptions o;
  o.seeds = 6;
  o.seed_set = evidence::EvidenceSeedSet::kTuning;
  const evidence::TimeOffsetEvidence ev =
      evidence::MeasureTimeOffsetEvidence(testing::PaperRig(), o);
  ASSERT_EQ(ev.rows.size(), 6u);
  EXPECT_LE(ev.max_error_ms, 1.0);
  EXPECT_GE(ev.z_rms, 0.7);
  EXPECT_LE(ev.z_rms, 1.4);
  EXPECT_LE(ev.centre_ratio, 1.2);
  EXPECT_EQ(ev.bias_within_30, 6);
  for (const evidence::TimeOffsetRow& r : ev.rows) {
    EXPECT_LE(std::abs(r.truth_s), o.max_abs_offset_s);
    EXPECT_GT(r.std_s, 0);
  }
}

TEST(TrajectoryCsv, ReadsWhatItWritesAndNamesBadRows) {
  io::Trajectory tr = Helix(5, 100.0);
  const io::Trajectory back = io::ParseTrajectoryCsv(io::TrajectoryToCsv(tr), "robot.csv");
  ASSERT_EQ(back.t.size(), tr.t.size());
  for (size_t k = 0; k < tr.t.size(); ++k) {
    EXPECT_NEAR(back.t[k], tr.t[k], 1e-9);
    EXPECT_LT((back.positions[k] - tr.positions[k]).norm(), 1e-11);
  }
  testing::ExpectInputError(
      [] {
        io::ParseTrajectoryCsv("t,x,y,z,qw,qx,qy,qz\n0.1,0,0,0,1,0,0,0\n0.1,0,0,0,1,0,0,0\n",
                               "robot.csv");
      },
      "robot.csv:3: field 't': stamps must increase");
  testing::ExpectInputError(
      [] { io::ParseTrajectoryCsv("t,x,y,z,qw,qx,qy\n0,0,0,0,1,0,0\n", "robot.csv"); },
      "column 'qz' is missing");
  testing::ExpectInputError(
      [] {
        io::ParseTrajectoryCsv("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,2,0,0,0\n1,0,0,0,1,0,0,0\n",
                               "robot.csv");
      },
      "robot.csv:2: field 'qw': expected a unit quaternion");
  testing::ExpectInputError(
      [] { io::ParseTrajectoryCsv("t,x,y,z,qw,qx,qy,qz\n0,abc,0,0,1,0,0,0\n", "robot.csv"); },
      "robot.csv:2: field 'x'");
}

}  // namespace
}  // namespace vergence::calibration
