// Calibration with a board on the tool against the simulator's truth: a 7×5 ChArUco with
// 35 mm squares on the tool of the paper-like rig (cameras 0.9 m from the workspace), 20 tool
// poses, 0.3 px noise; the board's points projected through the true rig here, independently
// of the calibration's model. Also the same poses seen as one 4 cm marker's four corners, the
// single-marker calibration the board replaces.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/board/board.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/handeye_baseline.h"
#include "vergence/calibration/quality.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/camera.h"

namespace vergence::calibration {
namespace {

constexpr double kMaxCentreErrorM = 0.5e-3;
constexpr double kMaxRotationErrorDeg = 0.05;
// The nominal intrinsics start 3 % and 8 px off; refined, a tenth of that or better.
constexpr double kMaxRefinedFocalRelError = 0.003;
constexpr double kMaxRefinedPrincipalPointErrorPx = 3.0;
constexpr double kMaxBoardPoseErrorM = 1e-3;
constexpr double kNoisePx = 0.3;
constexpr int kPoses = 20;
// The poses: the board's centre uniform in ±25 cm across the cameras' view and ±15 cm in
// depth, the board tilted by up to 45° from facing the cameras.
constexpr double kMaxTiltDeg = 45.0;
constexpr double kDepthHalfM = 0.15;
constexpr double kBoxHalfM = 0.25;
// With refined intrinsics the covariance's σ is the reference: the truth within this many σ.
constexpr double kMaxSigmas = 4.0;

board::Board Charuco7x5() {
  board::BoardOptions o;
  o.type = "charuco";
  o.cols = 7;
  o.rows = 5;
  o.square = 0.035;
  return board::MakeBoard(o);
}

// The board's true pose on the tool: tilted a little, 6 cm out from the flange.
Eigen::Isometry3d TrueToolFromBoard() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(-0.03, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.01, -0.02, 0.06);
  return T;
}

struct Recording {
  io::MotionLog log;                                 // robot poses only
  std::vector<io::PointObservation> board_points;    // point = board point id
  std::vector<io::PointObservation> marker_corners;  // point = corner 0..3
  std::vector<Eigen::Vector3d> marker_corners_in_tool;
};

// One observation of `p_in_tool` at sample k in camera i, when it lies in front of the camera,
// inside its image and on the face of the board the camera sees (normal `n_in_tool`).
void Observe(const geometry::Camera& cam, const Eigen::Vector3d& x, const Eigen::Quaterniond& Q,
             const Eigen::Vector3d& p_in_tool, const Eigen::Vector3d& n_in_tool, int k, int i,
             int id, std::mt19937_64& rng, std::vector<io::PointObservation>* out) {
  const Eigen::Vector3d r = x + Q * p_in_tool;
  if ((Q * n_in_tool).dot(cam.c - r) <= 0) return;
  const std::optional<Eigen::Vector2d> uv = geometry::ProjectPixel(cam, r);
  if (!uv || uv->x() < 0 || uv->y() < 0 || uv->x() > cam.width || uv->y() > cam.height) return;
  std::normal_distribution<double> noise(0.0, kNoisePx);
  out->push_back({k, i, id, *uv + Eigen::Vector2d(noise(rng), noise(rng)), 0});
}

// Tool poses that put the board's centre in the box above, facing the cameras (board z
// toward +x of W) within kMaxTiltDeg.
Recording Simulate(const geometry::Rig& truth, const board::Board& board, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> box(-kBoxHalfM, kBoxHalfM);
  const Eigen::Isometry3d tb = TrueToolFromBoard();
  // The tool orientation that turns the board's z to +x and its y to +z (upright).
  Eigen::Matrix3d W_from_board;
  W_from_board.col(0) = Eigen::Vector3d(0, 1, 0);
  W_from_board.col(1) = Eigen::Vector3d(0, 0, 1);
  W_from_board.col(2) = Eigen::Vector3d(1, 0, 0);
  const Eigen::Quaterniond base(W_from_board * tb.linear().transpose());
  const Eigen::Vector3d centre_in_board(board.width / 2, board.height / 2, 0);
  const Eigen::Vector3d normal_in_tool = tb.linear() * Eigen::Vector3d::UnitZ();
  Recording rec;
  rec.log.num_cameras = static_cast<int>(truth.cameras.size());
  rec.log.has_orientations = true;
  rec.log.source = "sim.csv";
  for (const Eigen::Vector3d& c : MarkerCorners(0.04)) {
    rec.marker_corners_in_tool.push_back(tb * (centre_in_board + c));
  }
  for (int k = 0; k < kPoses; ++k) {
    io::MotionSample m;
    m.t = 0.1 * k;
    m.orientation = RandomTilt(rng, kMaxTiltDeg, base);
    const Eigen::Vector3d target(kDepthHalfM / kBoxHalfM * box(rng), box(rng), box(rng));
    m.position = target - m.orientation * (tb * centre_in_board);
    m.pixels.assign(truth.cameras.size(), std::nullopt);
    rec.log.samples.push_back(m);
    for (int i = 0; i < static_cast<int>(truth.cameras.size()); ++i) {
      for (const board::BoardPoint& p : board.points) {
        Observe(truth.cameras[i], m.position, m.orientation, tb * p.position, normal_in_tool, k, i,
                p.id, rng, &rec.board_points);
      }
      for (int c = 0; c < 4; ++c) {
        Observe(truth.cameras[i], m.position, m.orientation, rec.marker_corners_in_tool[c],
                normal_in_tool, k, i, c, rng, &rec.marker_corners);
      }
    }
  }
  return rec;
}

// The paper-like rig's geometry (two cameras at x = 0.9 m, 0.3 m apart, verging on the origin)
// moved out to 1 m, with 1280×720 images and a 1000 px focal length (a 65° field of view).
geometry::Rig BoardCellRig() {
  geometry::Rig rig = testing::PaperRig();
  for (geometry::Camera& c : rig.cameras) {
    c.K << 1000, 0, 640, 0, 1000, 360, 0, 0, 1;
    c.width = 1280;
    c.height = 720;
    c.c.x() = 1.0;
  }
  return rig;
}

// The rig's intrinsics without its poses (what --init gives when only K is known).
geometry::Rig IntrinsicsOnly(const geometry::Rig& rig) {
  geometry::Rig out = rig;
  for (geometry::Camera& c : out.cameras) c.has_extrinsics = false;
  return out;
}

void ExpectPosesNearTruth(const CalibrateSummary& s, const geometry::Rig& truth, uint64_t seed) {
  for (size_t i = 0; i < truth.cameras.size(); ++i) {
    EXPECT_LT(CentreError(s.rig.cameras[i], truth.cameras[i]), kMaxCentreErrorM)
        << "camera " << i << " seed " << seed;
    EXPECT_LT(RotationErrorDeg(s.rig.cameras[i], truth.cameras[i]), kMaxRotationErrorDeg)
        << "camera " << i << " seed " << seed;
  }
  ASSERT_TRUE(s.has_board);
  const Eigen::Isometry3d tb = TrueToolFromBoard();
  EXPECT_LT((s.board_translation - tb.translation()).norm(), kMaxBoardPoseErrorM) << seed;
  EXPECT_LT(
      Eigen::AngleAxisd(s.board_rotation.toRotationMatrix() * tb.linear().transpose()).angle() *
          180 / M_PI,
      kMaxRotationErrorDeg)
      << seed;
}

TEST(BoardCalibration, KnownIntrinsicsMeetsTheTargets) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = IntrinsicsOnly(truth);
  for (uint64_t seed : {1, 2, 3}) {
    const Recording rec = Simulate(truth, board, seed);
    const CalibrationData data =
        FromBoardObservations(rec.log, board, rec.board_points, "pts.csv", "board.json");
    const CalibrateSummary s = Calibrate(data, &init, CalibrateOptions{});
    EXPECT_EQ(s.refine, Refine::kNone);
    ExpectPosesNearTruth(s, truth, seed);
    ASSERT_TRUE(s.covariance_ok);
    // The residual noise estimate recovers the simulated noise.
    EXPECT_NEAR(s.sigma_px, kNoisePx, 0.05) << seed;
  }
}

// With the intrinsics refined from 20 poses the focal length trades against each camera's
// distance (σ of the centre along the optical axis near 1 mm here): the truth is checked
// against the calibration's own σ, and the refinement must have removed the nominal error.
TEST(BoardCalibration, RefinedIntrinsicsAgreeWithTheTruthWithinTheirSigma) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  // Nominal intrinsics 3 % off in focal length and 8 px off in the principal point.
  geometry::Rig init = IntrinsicsOnly(truth);
  for (geometry::Camera& c : init.cameras) {
    c.K(0, 0) *= 1.03;
    c.K(1, 1) *= 1.03;
    c.K(0, 2) += 8;
    c.K(1, 2) -= 6;
  }
  CalibrateOptions o;
  o.refine = Refine::kIntrinsics;
  for (uint64_t seed : {4, 5, 6}) {
    const Recording rec = Simulate(truth, board, seed);
    const CalibrationData data =
        FromBoardObservations(rec.log, board, rec.board_points, "pts.csv", "board.json");
    const CalibrateSummary s = Calibrate(data, &init, o);
    ASSERT_TRUE(s.covariance_ok);
    for (size_t i = 0; i < truth.cameras.size(); ++i) {
      const CameraStats& st = s.cameras[i];
      const Eigen::Vector3d dc = 1e3 * (s.rig.cameras[i].c - truth.cameras[i].c);
      for (int a = 0; a < 3; ++a) {
        EXPECT_LT(std::abs(dc[a]), kMaxSigmas * st.std_centre_mm[a]) << i << " seed " << seed;
      }
      const Eigen::Matrix3d& K = s.rig.cameras[i].K;
      const Eigen::Matrix3d& Kt = truth.cameras[i].K;
      const double err[4] = {K(0, 0) - Kt(0, 0), K(1, 1) - Kt(1, 1), K(0, 2) - Kt(0, 2),
                             K(1, 2) - Kt(1, 2)};
      ASSERT_EQ(st.std_intrinsics.size(), 4u);
      for (int a = 0; a < 4; ++a) {
        EXPECT_LT(std::abs(err[a]), kMaxSigmas * st.std_intrinsics[a].second)
            << st.std_intrinsics[a].first << " camera " << i << " seed " << seed;
      }
      EXPECT_LT(std::abs(K(0, 0) / Kt(0, 0) - 1), kMaxRefinedFocalRelError) << i << " " << seed;
      EXPECT_LT(std::abs(K(0, 2) - Kt(0, 2)), kMaxRefinedPrincipalPointErrorPx) << i << " " << seed;
      EXPECT_LT(std::abs(K(1, 2) - Kt(1, 2)), kMaxRefinedPrincipalPointErrorPx) << i << " " << seed;
    }
  }
}

TEST(BoardCalibration, QualityAnalysisRunsOnTheBoardPose) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = IntrinsicsOnly(truth);
  const Recording rec = Simulate(truth, board, 7);
  const CalibrationData data =
      FromBoardObservations(rec.log, board, rec.board_points, "pts.csv", "board.json");
  const CalibrateSummary s = Calibrate(data, &init, CalibrateOptions{});
  QualityOptions qo;
  qo.bootstrap = 30;
  const CalibrationQuality q = AnalyseQuality(data, s, qo);
  ASSERT_TRUE(q.held_out.has_value());
  EXPECT_EQ(q.held_out->failed, 0);
  for (const HeldOutCamera& c : q.held_out->cameras) {
    // Held out, a pose's points are predicted from the other 19 poses: a little above the
    // training RMS, both near the simulated noise (√2 · 0.3 px per point).
    EXPECT_GT(c.held_out_rms_px, c.training_rms_px);
    EXPECT_LT(c.held_out_rms_px, 2 * kNoisePx * std::sqrt(2.0));
  }
  ASSERT_TRUE(q.bootstrap.has_value());
  EXPECT_GT(q.bootstrap->resamples, 20);
  // The bootstrap spread of the board's translation agrees with its σ within a factor 2.
  for (const SpreadParameter& p : q.bootstrap->parameters) {
    if (p.name.rfind("board.", 0) != 0) continue;
    EXPECT_GT(p.ratio, 0.5) << p.name;
    EXPECT_LT(p.ratio, 2.0) << p.name;
  }
}

TEST(BoardCalibration, AtLeastThreeTimesMoreAccurateThanTheMarkersFourCorners) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = IntrinsicsOnly(truth);
  double board_error = 0, marker_error = 0;
  for (uint64_t seed : {11, 12, 13}) {
    const Recording rec = Simulate(truth, board, seed);
    const CalibrateSummary sb =
        Calibrate(FromBoardObservations(rec.log, board, rec.board_points, "pts.csv", "b.json"),
                  &init, CalibrateOptions{});
    const CalibrateSummary sm =
        Calibrate(FromPointObservations(rec.log, rec.marker_corners, "corners.csv"), &init,
                  CalibrateOptions{});
    for (size_t i = 0; i < truth.cameras.size(); ++i) {
      board_error += CentreError(sb.rig.cameras[i], truth.cameras[i]);
      marker_error += CentreError(sm.rig.cameras[i], truth.cameras[i]);
    }
  }
  ::testing::Test::RecordProperty("board_mean_centre_error_um",
                                  static_cast<int>(std::lround(1e6 * board_error / 6)));
  ::testing::Test::RecordProperty("marker_mean_centre_error_um",
                                  static_cast<int>(std::lround(1e6 * marker_error / 6)));
  EXPECT_LT(3 * board_error, marker_error)
      << "mean centre error: board " << 1e3 * board_error / 6 << " mm, four corners "
      << 1e3 * marker_error / 6 << " mm";
}

TEST(BoardCalibration, IdsNotOnTheBoardNameTheFileLineAndIds) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  Recording rec = Simulate(truth, board, 1);
  rec.board_points[5].point = 999;
  rec.board_points[5].line = 7;
  const std::string msg = testing::InputErrorMessage(
      [&] { FromBoardObservations(rec.log, board, rec.board_points, "pts.csv", "board.json"); });
  EXPECT_NE(msg.find("pts.csv:7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("999"), std::string::npos) << msg;
  EXPECT_NE(msg.find("board.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.." + std::to_string(board.points.back().id)), std::string::npos) << msg;
}

TEST(BoardCalibration, TooFewPosesForRefinedIntrinsicsIsRefused) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = IntrinsicsOnly(truth);
  Recording rec = Simulate(truth, board, 1);
  std::vector<io::PointObservation> two_poses;
  for (const io::PointObservation& o : rec.board_points) {
    if (o.camera == 0 || o.sample < 2) two_poses.push_back(o);  // camera 2: two poses
  }
  const CalibrationData data =
      FromBoardObservations(rec.log, board, two_poses, "pts.csv", "board.json");
  CalibrateOptions o;
  o.refine = Refine::kIntrinsics;
  testing::ExpectInputError([&] { Calibrate(data, &init, o); },
                            "'right' sees the board in only 2 poses");
  testing::ExpectInputError([&] { Calibrate(data, &init, o); }, "refine intrinsics frees");
}

}  // namespace
}  // namespace vergence::calibration
