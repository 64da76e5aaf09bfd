// The streaming normal equations (calibration/streaming.h) against Ceres' problem on logs both
// can solve: the same calibration, every parameter to 1e-8 (relative to max(1, |value|): SI
// units and pixels; both stop at a relative step of 1e-10 or a relative cost change of 1e-12,
// and on the designed board recording with refined intrinsics they stop up to 4e-9 apart), the same
// inliers, the same noise estimate, and the same covariance; and the memory check before solving,
// which refuses a log beyond the memory allowed.
#include <gtest/gtest.h>

#include <cmath>

#include "testing/board_recording.h"
#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/quality.h"
#include "vergence/calibration/simulate.h"

namespace vergence::calibration {
namespace {

constexpr double kEqualTol = 1e-8;       // parameters, noise estimate
constexpr double kCovarianceTol = 1e-6;  // |ΔC_ij| / √(C_ii C_jj)

void ExpectNear(double a, double b, const std::string& what) {
  EXPECT_LE(std::abs(a - b), kEqualTol * std::max(1.0, std::abs(a)))
      << what << ": " << a << " against " << b;
}

// Two calibrations of the same log, Ceres' (a) and the streaming one (b).
void ExpectEqual(const CalibrateSummary& a, const CalibrateSummary& b) {
  ASSERT_EQ(a.rig.cameras.size(), b.rig.cameras.size());
  EXPECT_EQ(a.estimate.solver, Solver::kCeres);
  EXPECT_EQ(b.estimate.solver, Solver::kStreaming);
  EXPECT_TRUE(a.converged && b.converged) << a.termination << " / " << b.termination;
  for (size_t i = 0; i < a.rig.cameras.size(); ++i) {
    const geometry::Camera &ca = a.rig.cameras[i], &cb = b.rig.cameras[i];
    const std::string cam = "camera " + std::to_string(i);
    EXPECT_LE(RotationErrorDeg(ca, cb) * M_PI / 180, kEqualTol) << cam << " rotation";
    for (int j = 0; j < 3; ++j) ExpectNear(ca.c[j], cb.c[j], cam + " centre");
    for (int j = 0; j < 9; ++j) ExpectNear(ca.K.data()[j], cb.K.data()[j], cam + " K");
    ASSERT_EQ(ca.distortion.size(), cb.distortion.size());
    for (size_t j = 0; j < ca.distortion.size(); ++j) {
      ExpectNear(ca.distortion[j], cb.distortion[j], cam + " distortion");
    }
    EXPECT_EQ(a.cameras[i].used, b.cameras[i].used) << cam;
  }
  EXPECT_EQ(a.inlier, b.inlier);
  ASSERT_EQ(a.tool_points.size(), b.tool_points.size());
  for (size_t p = 0; p < a.tool_points.size(); ++p) {
    for (int j = 0; j < 3; ++j) ExpectNear(a.tool_points[p][j], b.tool_points[p][j], "tool");
  }
  EXPECT_LE(a.board_rotation.angularDistance(b.board_rotation), kEqualTol);
  for (int j = 0; j < 3; ++j) {
    ExpectNear(a.board_translation[j], b.board_translation[j], "board");
  }
  ExpectNear(a.sigma_px, b.sigma_px, "sigma_px");
  ASSERT_TRUE(a.covariance_ok && b.covariance_ok);
  EXPECT_EQ(a.parameter_names, b.parameter_names);
  ASSERT_EQ(a.covariance.rows(), b.covariance.rows());
  for (int r = 0; r < a.covariance.rows(); ++r) {
    for (int c = 0; c < a.covariance.cols(); ++c) {
      const double scale = std::sqrt(a.covariance(r, r) * a.covariance(c, c));
      EXPECT_LE(std::abs(a.covariance(r, c) - b.covariance(r, c)), kCovarianceTol * scale)
          << a.parameter_names[r] << " / " << a.parameter_names[c];
    }
  }
}

CalibrateSummary With(Solver solver, const CalibrationData& data, const geometry::Rig& init,
                      CalibrateOptions o) {
  o.solver = solver;
  return Calibrate(data, &init, o);
}

TEST(StreamingCalibration, EqualsCeresOnAMotionLogWithGlitches) {
  const geometry::Rig truth = testing::PaperRig();
  SimulateOptions so;
  so.samples = 600;
  so.outlier_fraction = 0.05;
  so.drop_fraction = 0.05;
  so.seed = 3;
  const CalibrationData data = FromMotionLog(SimulateLog(truth, so).log);
  const geometry::Rig init = PerturbRigRandomly(truth, 3.0, 0.03, 11);
  const CalibrateOptions o;
  const CalibrateSummary a = With(Solver::kCeres, data, init, o);
  const CalibrateSummary b = With(Solver::kStreaming, data, init, o);
  EXPECT_GT(a.cameras[0].rejected, 0);  // the glitches were flagged
  ExpectEqual(a, b);
}

TEST(StreamingCalibration, EqualsCeresWithAToolOffsetAndRefinedIntrinsics) {
  const geometry::Rig truth = testing::PaperRig();
  SimulateOptions so;
  so.samples = 500;
  so.orientations = true;
  so.tool_offset = Eigen::Vector3d(0.02, -0.01, 0.12);
  so.outlier_fraction = 0.03;
  so.seed = 5;
  const CalibrationData data = FromMotionLog(SimulateLog(truth, so).log);
  const geometry::Rig init = PerturbRigRandomly(truth, 2.0, 0.02, 13);
  CalibrateOptions o;
  o.refine = Refine::kIntrinsics;
  const CalibrateSummary a = With(Solver::kCeres, data, init, o);
  const CalibrateSummary b = With(Solver::kStreaming, data, init, o);
  ExpectEqual(a, b);
}

TEST(StreamingCalibration, EqualsCeresOnABoardRecordingWithIntrinsics) {
  const testing::BoardRecording rec = testing::SimulateBoardRecording(30, 3, 0.3, 7);
  const CalibrationData data =
      FromBoardObservations(rec.log, rec.board, rec.observations, "points.csv", "board.json");
  geometry::Rig init = PerturbRigRandomly(rec.truth, 1.0, 0.01, 17);
  for (geometry::Camera& c : init.cameras) {
    c.K(0, 0) *= 1.02;
    c.K(1, 1) *= 0.98;
    c.K(0, 2) += 5;
  }
  CalibrateOptions o;
  o.refine = Refine::kIntrinsics;
  const CalibrateSummary a = With(Solver::kCeres, data, init, o);
  const CalibrateSummary b = With(Solver::kStreaming, data, init, o);
  EXPECT_TRUE(b.has_board);
  ExpectEqual(a, b);
  // The observability analysis reads the streaming solve's information: the same result as
  // from Ceres' Jacobian.
  const ObservabilityResult qa = AnalyseObservability(data, a), qb = AnalyseObservability(data, b);
  ASSERT_TRUE(qa.valid && qb.valid);
  for (int e = 0; e < qa.eigenvalues.size(); ++e) {
    EXPECT_NEAR(qa.eigenvalues[e], qb.eigenvalues[e], 1e-6 * qa.eigenvalues[e]);
  }
}

TEST(CalibrationEstimate, ChoosesTheSolverAndRefusesALogBeyondTheMemoryAllowed) {
  const testing::BoardRecording rec = testing::SimulateBoardRecording(10, 2, 0.3, 2);
  const CalibrationData data =
      FromBoardObservations(rec.log, rec.board, rec.observations, "points.csv", "board.json");
  CalibrateOptions o;
  o.max_memory = 1ull << 40;
  const int64_t n = static_cast<int64_t>(data.observations.size());
  o.streaming_min_observations = n + 1;
  EXPECT_EQ(EstimateCalibration(data, &rec.truth, o).solver, Solver::kCeres);
  o.streaming_min_observations = n;
  const CalibrationEstimate e = EstimateCalibration(data, &rec.truth, o);
  EXPECT_EQ(e.solver, Solver::kStreaming);
  EXPECT_EQ(e.observations, n);
  EXPECT_EQ(e.parameters, 2 * 6 + 6);  // known intrinsics: the poses and the board's
  EXPECT_GT(e.bytes, 0);
  EXPECT_EQ(e.limit, o.max_memory);
  o.max_memory = static_cast<uint64_t>(e.bytes) - 1;
  testing::ExpectInputError([&] { Calibrate(data, &rec.truth, o); }, "max_memory");
  o.max_memory = static_cast<uint64_t>(e.bytes) + 1;
  EXPECT_EQ(Calibrate(data, &rec.truth, o).estimate.solver, Solver::kStreaming);
}

}  // namespace
}  // namespace vergence::calibration
