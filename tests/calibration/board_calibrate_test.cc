// Calibration with a board on the tool against the simulator's truth: a 7×5 ChArUco with
// 35 mm squares on the tool of the paper-like rig (cameras 1 m from the workspace), 20 tool
// poses, 0.3 px noise; the board's points projected through the true rig by the simulator
// (SimulateBoardOnTool, geometry::ProjectPixel), independently of the calibration's model. Also the
// same poses seen as one 4 cm marker's four corners, the single-marker calibration the board
// replaces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/board/board.h"
#include "vergence/calibration/board_views.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/handeye_baseline.h"
#include "vergence/calibration/quality.h"
#include "vergence/calibration/simulate.h"
#include "vergence/evidence/board_comparison.h"
#include "vergence/geometry/camera.h"

namespace vergence::calibration {
namespace {

constexpr double kMaxCentreErrorM = 0.5e-3;
constexpr double kMaxRotationErrorDeg = 0.05;
// The nominal intrinsics start 3 % and 8 px off; refined, the targets: focal lengths within
// 0.2 % and principal points within 1 px of the truth.
constexpr double kMaxRefinedFocalRelError = 0.002;
constexpr double kMaxRefinedPrincipalPointErrorPx = 1.0;
constexpr double kMaxBoardPoseErrorM = 1e-3;
constexpr double kNoisePx = 0.3;
constexpr int kPoses = 20;
// The poses: DesignBoardPoses' recording advice (the board's centre over the cameras' common
// field of view and a range of distances, tilted by up to 45° from facing the cameras).
constexpr double kMaxTiltDeg = 45.0;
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
Eigen::Isometry3d TrueToolFromBoard() { return evidence::BoardCellBoardInTool(); }

using Recording = BoardRecording;

Recording Simulate(const geometry::Rig& truth, const board::Board& board, uint64_t seed) {
  BoardSimulationOptions o;
  o.design.poses = kPoses;
  o.design.max_tilt_deg = kMaxTiltDeg;
  o.design.seed = seed;
  o.noise_px = kNoisePx;
  o.board_in_tool = TrueToolFromBoard();
  return SimulateBoardOnTool(truth, board, o);
}

// The paper-like rig's geometry (two cameras at x = 0.9 m, 0.3 m apart, verging on the origin)
// moved out to 1 m, with 1280×720 images and a 1000 px focal length (a 65° field of view).
geometry::Rig BoardCellRig() { return evidence::BoardCellRig(testing::PaperRig()); }

// The rig's intrinsics without its poses (what --init gives when only K is known).
geometry::Rig IntrinsicsOnly(const geometry::Rig& rig) {
  geometry::Rig out = rig;
  for (geometry::Camera& c : out.cameras) c.has_extrinsics = false;
  return out;
}

// The nominal intrinsics 3 % and 8 px off the truth.
geometry::Rig NominalIntrinsics(const geometry::Rig& truth) {
  return evidence::BoardCellNominal(truth);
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
// distance (the σ of the centre along the optical axis is the largest): the truth is checked
// against the calibration's own σ, and the refinement must have removed the nominal error down
// to the targets.
TEST(BoardCalibration, RefinedIntrinsicsAgreeWithTheTruthWithinTheirSigma) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = NominalIntrinsics(truth);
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

// With refined intrinsics the errors are as large as the covariance says the data allows. Over
// 20 recordings the camera centres' errors, each over its own σ, have an RMS near 1 (an
// estimator that reached less than the data allows, or a σ that understated it, would give
// more), and started from the true intrinsics the solver ends where it ends from the nominal
// ones (the minimum, not a stop short of it). The designed poses (the board over the common
// field of view and a range of distances) keep that σ well below the 0.5 mm centre target.
TEST(BoardCalibration, RefinedIntrinsicsErrorsAreTheirSigma) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = NominalIntrinsics(truth);
  const geometry::Rig known = IntrinsicsOnly(truth);
  CalibrateOptions o;
  o.refine = Refine::kIntrinsics;
  constexpr double kSameMinimumMm = 1e-3;
  double sum_z2 = 0, mean_sigma_mm = 0;
  int n = 0;
  for (uint64_t seed = 31; seed <= 50; ++seed) {
    const Recording rec = Simulate(truth, board, seed);
    const CalibrationData data =
        FromBoardObservations(rec.log, board, rec.board_points, "pts.csv", "board.json");
    const CalibrateSummary s = Calibrate(data, &init, o);
    const CalibrateSummary from_truth = Calibrate(data, &known, o);
    ASSERT_TRUE(s.covariance_ok) << seed;
    for (size_t i = 0; i < truth.cameras.size(); ++i) {
      EXPECT_LT(1e3 * (s.rig.cameras[i].c - from_truth.rig.cameras[i].c).norm(), kSameMinimumMm)
          << seed;
      const Eigen::Vector3d dc = 1e3 * (s.rig.cameras[i].c - truth.cameras[i].c);
      for (int a = 0; a < 3; ++a) {
        const double z = dc[a] / s.cameras[i].std_centre_mm[a];
        sum_z2 += z * z;
        ++n;
      }
      mean_sigma_mm += s.cameras[i].std_centre_mm.maxCoeff();
    }
  }
  const double rms_z = std::sqrt(sum_z2 / n);
  mean_sigma_mm /= 40;
  ::testing::Test::RecordProperty("centre_error_rms_over_sigma_x1000",
                                  static_cast<int>(std::lround(1e3 * rms_z)));
  EXPECT_GT(rms_z, 0.7);
  EXPECT_LT(rms_z, 1.3);
  // The σ itself: the largest centre coordinate's, on average below half the 0.5 mm target.
  EXPECT_LT(mean_sigma_mm, 0.25);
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

// The board against one 4 cm marker's four corners at its centre, on the same poses: the board's
// 24 points give at least √(24/4) = 2.45 times less σ of the camera centres (the number of
// points alone; its extent adds to it), and its errors are at least twice smaller.
TEST(BoardCalibration, MoreAccurateThanTheMarkersFourCorners) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = IntrinsicsOnly(truth);
  double board_error = 0, marker_error = 0, board_sigma = 0, marker_sigma = 0;
  for (uint64_t seed : {11, 12, 13}) {
    const Recording rec = Simulate(truth, board, seed);
    const CalibrateSummary sb =
        Calibrate(FromBoardObservations(rec.log, board, rec.board_points, "pts.csv", "b.json"),
                  &init, CalibrateOptions{});
    const CalibrateSummary sm =
        Calibrate(FromPointObservations(rec.log, rec.marker_corners, "corners.csv"), &init,
                  CalibrateOptions{});
    ASSERT_TRUE(sb.covariance_ok && sm.covariance_ok) << seed;
    for (size_t i = 0; i < truth.cameras.size(); ++i) {
      board_error += CentreError(sb.rig.cameras[i], truth.cameras[i]);
      marker_error += CentreError(sm.rig.cameras[i], truth.cameras[i]);
      board_sigma += sb.cameras[i].std_centre_mm.norm();
      marker_sigma += sm.cameras[i].std_centre_mm.norm();
    }
  }
  EXPECT_GT(marker_sigma / board_sigma, std::sqrt(24.0 / 4.0));
  ::testing::Test::RecordProperty("board_mean_centre_error_um",
                                  static_cast<int>(std::lround(1e6 * board_error / 6)));
  ::testing::Test::RecordProperty("marker_mean_centre_error_um",
                                  static_cast<int>(std::lround(1e6 * marker_error / 6)));
  EXPECT_LT(2 * board_error, marker_error)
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

// ---------------------------------------------------------------------------------------------
// The designed poses (DesignBoardPoses), checked on the logged tool poses through the true
// camera's projection (geometry::ProjectPixel), independently of the design's own checks.

// The board's pose in W at logged sample `s`.
Eigen::Isometry3d BoardInW(const io::MotionSample& s, const Eigen::Isometry3d& board_in_tool) {
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.linear() = s.orientation.toRotationMatrix();
  tool.translation() = s.position;
  return tool * board_in_tool;
}

// The design of the board cell's recording.
BoardPoses DesignOnCell(const BoardPoseOptions& o) {
  return DesignBoardPoses(BoardCellRig(), Charuco7x5(), TrueToolFromBoard(), o);
}

TEST(BoardPoseDesign, EveryCameraSeesTheWholeBoardInsideTheMargin) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  BoardPoseOptions o;
  o.poses = 60;
  const BoardPoses d = DesignOnCell(o);
  ASSERT_EQ(d.poses.log.samples.size(), 60u);
  EXPECT_EQ(d.partly_seen, 0);
  for (size_t k = 0; k < d.poses.log.samples.size(); ++k) {
    const Eigen::Isometry3d W_from_board = BoardInW(d.poses.log.samples[k], TrueToolFromBoard());
    EXPECT_LT((W_from_board.matrix() - d.world_from_board[k].matrix()).norm(), 1e-9) << k;
    for (const geometry::Camera& cam : truth.cameras) {
      for (const board::BoardPoint& p : board.points) {
        const Eigen::Vector3d r = W_from_board * p.position;
        EXPECT_GT(W_from_board.linear().col(2).dot(cam.c - r), 0) << k;  // the face it sees
        const std::optional<Eigen::Vector2d> uv = geometry::ProjectPixel(cam, r);
        ASSERT_TRUE(uv.has_value()) << k;
        EXPECT_GE(uv->x(), o.image_margin_px) << k;
        EXPECT_GE(uv->y(), o.image_margin_px) << k;
        EXPECT_LE(uv->x(), cam.width - o.image_margin_px) << k;
        EXPECT_LE(uv->y(), cam.height - o.image_margin_px) << k;
      }
    }
  }
}

// The board's centre reaches the edges of the images and the ends of the distance range, and
// the tilts stay within the largest while turning about every direction.
TEST(BoardPoseDesign, CoversTheFieldOfViewDistancesAndTilts) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  BoardPoseOptions o;  // 20 poses
  const BoardPoses d = DesignOnCell(o);
  const Eigen::Vector3d centre_in_board(board.width / 2, board.height / 2, 0);
  const Eigen::Vector3d mean_c = 0.5 * (truth.cameras[0].c + truth.cameras[1].c);
  // The cameras' optical axes meet at x = 0.1 m (the paper rig's verging cameras moved out).
  const double working_distance = (mean_c - Eigen::Vector3d(0.1, 0, 0)).norm();
  double u_min = 1e9, u_max = -1e9, v_min = 1e9, v_max = -1e9, d_min = 1e9, d_max = 0;
  int up = 0, down = 0, left = 0, right = 0;
  for (const Eigen::Isometry3d& T : d.world_from_board) {
    const Eigen::Vector3d r = T * centre_in_board;
    const Eigen::Vector2d uv = *geometry::ProjectPixel(truth.cameras[0], r);
    u_min = std::min(u_min, uv.x());
    u_max = std::max(u_max, uv.x());
    v_min = std::min(v_min, uv.y());
    v_max = std::max(v_max, uv.y());
    const double dist = (r - mean_c).norm();
    d_min = std::min(d_min, dist);
    d_max = std::max(d_max, dist);
    // The tilt: the board's normal against the direction to the cameras.
    const Eigen::Vector3d n = T.linear().col(2);
    const double tilt = std::acos(std::clamp(n.dot((mean_c - r).normalized()), -1.0, 1.0));
    EXPECT_LE(tilt * 180 / M_PI, o.max_tilt_deg + 0.5);
    EXPECT_GE(tilt * 180 / M_PI, o.max_tilt_deg / 16 - 0.5);
    // Which way the normal leans in the first camera's image.
    const Eigen::Vector3d n_cam = truth.cameras[0].R * n;
    (n_cam.x() > 0 ? right : left) += 1;
    (n_cam.y() > 0 ? down : up) += 1;
  }
  EXPECT_LT(u_min, 0.25 * truth.cameras[0].width);
  EXPECT_GT(u_max, 0.75 * truth.cameras[0].width);
  EXPECT_LT(v_min, 0.25 * truth.cameras[0].height);
  EXPECT_GT(v_max, 0.75 * truth.cameras[0].height);
  EXPECT_LT(d_min, 0.7 * working_distance);
  EXPECT_GT(d_max, 1.3 * working_distance);
  EXPECT_GE(std::min({up, down, left, right}), 4);
}

TEST(BoardPoseDesign, DeterministicForTheSeedAndInsideTheReach) {
  const board::Board board = Charuco7x5();
  BoardPoseOptions o;
  o.seed = 9;
  const BoardPoses a = DesignOnCell(o);
  const BoardPoses b = DesignOnCell(o);
  o.seed = 10;
  const BoardPoses c = DesignOnCell(o);
  double same = 0, other = 0;
  for (size_t k = 0; k < a.world_from_board.size(); ++k) {
    same += (a.world_from_board[k].matrix() - b.world_from_board[k].matrix()).norm();
    other += (a.world_from_board[k].matrix() - c.world_from_board[k].matrix()).norm();
  }
  EXPECT_EQ(same, 0);
  EXPECT_GT(other, 0.1);
  // A reach box (the robot's): every centre inside it.
  o.reach = Box{Eigen::Vector3d(-0.1, -0.15, -0.1), Eigen::Vector3d(0.1, 0.15, 0.1)};
  const BoardPoses r = DesignOnCell(o);
  EXPECT_EQ(r.partly_seen, 0);
  const Eigen::Vector3d centre_in_board(board.width / 2, board.height / 2, 0);
  for (const Eigen::Isometry3d& T : r.world_from_board) {
    const Eigen::Vector3d p = T * centre_in_board;
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p[a], o.reach->min[a] - 1e-12);
      EXPECT_LE(p[a], o.reach->max[a] + 1e-12);
    }
  }
}

TEST(BoardPoseDesign, OptionsOutOfRangeNameTheirField) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  BoardPoseOptions o;
  o.near = 1.5;
  testing::ExpectInputError([&] { DesignOnCell(o); }, "near");
  o = BoardPoseOptions{};
  o.max_tilt_deg = 95;
  testing::ExpectInputError([&] { DesignOnCell(o); }, "max_tilt_deg");
  // Cameras that do not verge (parallel optical axes): the working distance must be given.
  geometry::Rig parallel = truth;
  parallel.cameras[1].R = parallel.cameras[0].R;
  o = BoardPoseOptions{};
  testing::ExpectInputError([&] { DesignBoardPoses(parallel, board, TrueToolFromBoard(), o); },
                            "distance_m");
  o.distance_m = 1.0;
  EXPECT_EQ(DesignBoardPoses(parallel, board, TrueToolFromBoard(), o).poses.log.samples.size(),
            20u);
}

// ---------------------------------------------------------------------------------------------
// Without robot poses (calibrate --board --no-robot): the same recordings, the robot poses
// dropped; the truth is the rig in the first camera's frame.

// camera i of `rig` in the frame of camera 0: R_i R_0ᵀ and R_0 (c_i − c_0).
geometry::Camera InFirstCameraFrame(const geometry::Rig& rig, int i) {
  geometry::Camera c = rig.cameras[i];
  c.R = rig.cameras[i].R * rig.cameras[0].R.transpose();
  c.c = rig.cameras[0].R * (rig.cameras[i].c - rig.cameras[0].c);
  return c;
}

// The observations of image k seen by every camera at the same board points, as
// stereoCalibrate takes them (one object point list per image pair).
struct StereoPoints {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image[2];
  std::vector<io::PointObservation> observations;  // the same points, for vergence
};
StereoPoints CommonPoints(const Recording& rec, const board::Board& board) {
  StereoPoints sp;
  for (int k = 0; k < kPoses; ++k) {
    std::map<int, Eigen::Vector2d> seen[2];
    for (const io::PointObservation& o : rec.board_points) {
      if (o.sample == k) seen[o.camera][o.point] = o.uv;
    }
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> img[2];
    std::vector<io::PointObservation> obs;
    for (const auto& [id, uv0] : seen[0]) {
      const auto it = seen[1].find(id);
      if (it == seen[1].end()) continue;
      const Eigen::Vector3d& X = board.points[board.PointIndex(id)].position;
      obj.emplace_back(X.x(), X.y(), X.z());
      img[0].emplace_back(uv0.x(), uv0.y());
      img[1].emplace_back(it->second.x(), it->second.y());
      obs.push_back({k, 0, id, uv0, 0});
      obs.push_back({k, 1, id, it->second, 0});
    }
    if (obj.size() < 6) continue;
    sp.object.push_back(obj);
    sp.image[0].push_back(img[0]);
    sp.image[1].push_back(img[1]);
    sp.observations.insert(sp.observations.end(), obs.begin(), obs.end());
  }
  return sp;
}

cv::Mat ToCv(const Eigen::Matrix3d& K) {
  cv::Mat m(3, 3, CV_64F);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m.at<double>(a, b) = K(a, b);
  return m;
}

// The camera's distortion (the truth's, k1 = −0.05, no tangential terms), which OpenCV keeps
// fixed as vergence does.
cv::Mat DistortionOf(const geometry::Camera& c) {
  cv::Mat d = cv::Mat::zeros(5, 1, CV_64F);
  for (size_t j = 0; j < std::min<size_t>(5, c.distortion.size()); ++j)
    d.at<double>(j) = c.distortion[j];
  return d;
}
constexpr int kFixedDistortion =
    cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;

TEST(BoardViews, NoRobotAgreesWithTheTruthWithinItsSigma) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = NominalIntrinsics(truth);
  for (uint64_t seed : {21, 22, 23}) {
    const Recording rec = Simulate(truth, board, seed);
    const CalibrationData data =
        FromBoardViews(board, rec.board_points, "pts.csv", "board.json", 2, kPoses);
    const BoardViewsSummary r = CalibrateBoardViews(data, init, CalibrateOptions{}, "init.json");
    const CalibrateSummary& s = r.calibration;
    EXPECT_EQ(s.refine, Refine::kIntrinsics);
    ASSERT_TRUE(s.covariance_ok);
    EXPECT_NEAR(s.sigma_px, kNoisePx, 0.05) << seed;
    // The first camera is the frame.
    EXPECT_LT((s.rig.cameras[0].R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_LT(s.rig.cameras[0].c.norm(), 1e-12);
    const geometry::Camera t1 = InFirstCameraFrame(truth, 1);
    const Eigen::Vector3d dc = 1e3 * (s.rig.cameras[1].c - t1.c);
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(std::abs(dc[a]), kMaxSigmas * s.cameras[1].std_centre_mm[a]) << a << " " << seed;
    }
    for (int i = 0; i < 2; ++i) {
      const Eigen::Matrix3d& K = s.rig.cameras[i].K;
      const Eigen::Matrix3d& Kt = truth.cameras[i].K;
      const double err[4] = {K(0, 0) - Kt(0, 0), K(1, 1) - Kt(1, 1), K(0, 2) - Kt(0, 2),
                             K(1, 2) - Kt(1, 2)};
      for (int a = 0; a < 4; ++a) {
        EXPECT_LT(std::abs(err[a]), kMaxSigmas * s.cameras[i].std_intrinsics[a].second)
            << s.cameras[i].std_intrinsics[a].first << " camera " << i << " seed " << seed;
      }
    }
    // Every image's board pose, against the truth in the first camera's frame.
    Eigen::Isometry3d cam0_from_W = Eigen::Isometry3d::Identity();
    cam0_from_W.linear() = truth.cameras[0].R;
    cam0_from_W.translation() = -truth.cameras[0].R * truth.cameras[0].c;
    ASSERT_EQ(r.board_in_W.size(), static_cast<size_t>(kPoses));
    for (int k = 0; k < kPoses; ++k) {
      ASSERT_TRUE(r.board_in_W[k].has_value()) << k;
      const Eigen::Isometry3d t = cam0_from_W * rec.board_in_W[k];
      EXPECT_LT((r.board_in_W[k]->translation() - t.translation()).norm(), 0.02) << k;
    }
  }
}

// The same points that stereoCalibrate takes (per image the board points both cameras see),
// from the same nominal intrinsics: both minimise the same reprojection error over the same
// unknowns (intrinsics, the second camera's pose, one board pose per image), so they find the
// same minimum, to a small fraction of its σ.
TEST(BoardViews, NoRobotFindsStereoCalibratesMinimumOnItsPoints) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = NominalIntrinsics(truth);
  constexpr double kMaxSigmaFraction = 0.05;
  for (uint64_t seed : {24, 25}) {
    const Recording rec = Simulate(truth, board, seed);
    const StereoPoints sp = CommonPoints(rec, board);
    ASSERT_GE(sp.object.size(), 10u);
    cv::Mat K[2] = {ToCv(init.cameras[0].K), ToCv(init.cameras[1].K)};
    cv::Mat D[2] = {DistortionOf(init.cameras[0]), DistortionOf(init.cameras[1])};
    cv::Mat R, T, E, F;
    const double rms = cv::stereoCalibrate(
        sp.object, sp.image[0], sp.image[1], K[0], D[0], K[1], D[1], cv::Size(1280, 720), R, T, E,
        F, cv::CALIB_USE_INTRINSIC_GUESS | kFixedDistortion,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 500, 1e-14));
    EXPECT_LT(rms, 2 * kNoisePx);
    CalibrateOptions o;
    o.loss = Loss::kNone;  // stereoCalibrate is plain least squares
    const CalibrateSummary s = CalibrateBoardViews(FromBoardViews(board, sp.observations, "pts.csv",
                                                                  "board.json", 2, kPoses),
                                                   init, o, "init.json")
                                   .calibration;
    ASSERT_TRUE(s.covariance_ok);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Matrix3d& Kv = s.rig.cameras[i].K;
      const int rc[4][2] = {{0, 0}, {1, 1}, {0, 2}, {1, 2}};
      for (int a = 0; a < 4; ++a) {
        const double diff = Kv(rc[a][0], rc[a][1]) - K[i].at<double>(rc[a][0], rc[a][1]);
        EXPECT_LT(std::abs(diff), kMaxSigmaFraction * s.cameras[i].std_intrinsics[a].second)
            << s.cameras[i].std_intrinsics[a].first << " camera " << i << " seed " << seed;
      }
    }
    // stereoCalibrate's (R, T): x_2 = R x_1 + T, so the second camera's centre in the first's
    // frame is −Rᵀ T.
    Eigen::Matrix3d Rcv;
    Eigen::Vector3d Tcv;
    for (int a = 0; a < 3; ++a) {
      Tcv[a] = T.at<double>(a);
      for (int b = 0; b < 3; ++b) Rcv(a, b) = R.at<double>(a, b);
    }
    const Eigen::Vector3d c_cv = -Rcv.transpose() * Tcv;
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(std::abs(1e3 * (s.rig.cameras[1].c[a] - c_cv[a])),
                kMaxSigmaFraction * s.cameras[1].std_centre_mm[a])
          << a << " seed " << seed;
    }
    const double rot_deg =
        Eigen::AngleAxisd(s.rig.cameras[1].R * Rcv.transpose()).angle() * 180 / M_PI;
    EXPECT_LT(rot_deg, kMaxSigmaFraction * s.cameras[1].std_rotation_deg.norm()) << seed;
  }
}

// What the recording allows: OpenCV's calibrateCamera on one camera's points (one board pose
// per image, no robot) pins the focal length with a σ (its stdDeviationsIntrinsics) that the
// calibration without robot poses reproduces from the same points, and that the robot's known
// poses shrink many times.
TEST(BoardViews, RobotPosesPinTheFocalLengthFarBetterThanCalibrateCamera) {
  const geometry::Rig truth = BoardCellRig();
  const board::Board board = Charuco7x5();
  const geometry::Rig init = NominalIntrinsics(truth);
  CalibrateOptions o;
  o.refine = Refine::kIntrinsics;
  o.loss = Loss::kNone;
  for (uint64_t seed : {26, 27}) {
    const Recording rec = Simulate(truth, board, seed);
    const CalibrateSummary robot = Calibrate(
        FromBoardObservations(rec.log, board, rec.board_points, "pts.csv", "b.json"), &init, o);
    ASSERT_TRUE(robot.covariance_ok);
    // Camera 0 alone, as calibrateCamera sees it.
    std::vector<io::PointObservation> first;
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image;
    for (int k = 0; k < kPoses; ++k) {
      std::vector<cv::Point3f> obj;
      std::vector<cv::Point2f> img;
      std::vector<io::PointObservation> view;
      for (const io::PointObservation& p : rec.board_points) {
        if (p.sample != k || p.camera != 0) continue;
        const Eigen::Vector3d& X = board.points[board.PointIndex(p.point)].position;
        obj.emplace_back(X.x(), X.y(), X.z());
        img.emplace_back(p.uv.x(), p.uv.y());
        view.push_back(p);
      }
      if (obj.size() < 6) continue;
      object.push_back(obj);
      image.push_back(img);
      first.insert(first.end(), view.begin(), view.end());
    }
    cv::Mat K = ToCv(init.cameras[0].K), D = DistortionOf(init.cameras[0]), sd_in, sd_ex, per;
    std::vector<cv::Mat> rv, tv;
    cv::calibrateCamera(
        object, image, cv::Size(1280, 720), K, D, rv, tv, sd_in, sd_ex, per,
        cv::CALIB_USE_INTRINSIC_GUESS | kFixedDistortion,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 500, 1e-14));
    geometry::Rig one;
    one.cameras.push_back(init.cameras[0]);
    const CalibrateSummary views =
        CalibrateBoardViews(FromBoardViews(board, first, "pts.csv", "b.json", 1, kPoses), one, o,
                            "init.json")
            .calibration;
    ASSERT_TRUE(views.covariance_ok);
    const double sigma_cv = sd_in.at<double>(0);
    const double sigma_views = views.cameras[0].std_intrinsics[0].second;
    const double sigma_robot = robot.cameras[0].std_intrinsics[0].second;
    // OpenCV scales (JᵀJ)⁻¹ by its noise variance estimate, the squared pixel errors summed
    // over both coordinates but divided by (points − parameters) (calibrateCameraInternal);
    // vergence divides by (coordinates − parameters). With n points and p = 4 + 6 per view
    // the two σ differ by √((n − p) / (2n − p)), and by nothing else.
    const double n = static_cast<double>(first.size());
    const double p = 4.0 + 6.0 * static_cast<double>(object.size());
    EXPECT_NEAR(sigma_views / sigma_cv, std::sqrt((n - p) / (2 * n - p)), 1e-3) << seed;
    EXPECT_NEAR(views.rig.cameras[0].K(0, 0), K.at<double>(0, 0), 0.05 * sigma_cv) << seed;
    EXPECT_GT(sigma_cv, 10 * sigma_robot) << seed;
  }
}

}  // namespace
}  // namespace vergence::calibration
