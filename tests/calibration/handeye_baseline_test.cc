// The OpenCV hand-eye baselines (calibration/handeye_baseline.h): their eye-to-hand conventions
// on a synthetic rig where the answer is known exactly, their accuracy against vergence's on
// simulated logs (errors against the simulated truth), the real recording (where the only
// reference is vergence's own solution), and input errors.
#include "vergence/calibration/handeye_baseline.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "vergence/calibration/simulate.h"
#include "vergence/evidence/handeye_comparison.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"

namespace vergence::calibration {
namespace {

using namespace evidence;

constexpr double kCentreTolM = 1e-3;  // the brief: every method to < 1 mm at 0 px
constexpr double kRotationTolDeg = 0.01;
constexpr double kExactRmsPx = 1e-3;
constexpr double kSide = 0.04;
constexpr double kSquareFitTolMm = 2.0;  // the real corners against the ideal 4 cm square
// vergence on data/real, every corner (outliers included; the inliers' RMS is under 1 px).
constexpr double kMaxVergenceRmsPx = 2.0;

std::string Data(const std::string& name) {
  return std::string(VERGENCE_SOURCE_DIR) + "/data/real/" + name;
}

geometry::Camera LookAt(const std::string& name, const Eigen::Vector3d& c,
                        const Eigen::Vector3d& target) {
  geometry::Camera cam;
  cam.name = name;
  cam.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  cam.width = 640;
  cam.height = 480;
  const Eigen::Vector3d z = (target - c).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);                                      // image down
  cam.R.row(0) = x.transpose();
  cam.R.row(1) = y.transpose();
  cam.R.row(2) = z.transpose();
  cam.c = c;
  cam.has_intrinsics = cam.has_extrinsics = true;
  return cam;
}

// Two fixed cameras about 0.6 m from the workspace; a 4 cm marker on the gripper, 10 cm from the
// flange and turned, its face towards the cameras (tilted up to 20°) at `poses` positions in a
// 20 cm box. Every corner is observed in every camera (pixels left zero, for
// SimulateLikeObservations).
struct Synthetic {
  geometry::Rig truth;
  Eigen::Isometry3d gripper_T_marker = Eigen::Isometry3d::Identity();
  CalibrationData like;
};

Synthetic MakeSynthetic(int poses, uint64_t seed) {
  Synthetic s;
  const Eigen::Vector3d centre(0.5, 0.0, 0.3);
  s.truth.cameras = {LookAt("left", {0.5, -0.6, 0.4}, centre),
                     LookAt("right", {1.1, 0.1, 0.35}, centre)};
  s.gripper_T_marker.linear() =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  s.gripper_T_marker.translation() = Eigen::Vector3d(0.02, -0.01, 0.10);
  // The marker's z (its face) towards the middle of the two cameras.
  const Eigen::Vector3d face =
      (0.5 * (s.truth.cameras[0].c + s.truth.cameras[1].c) - centre).normalized();
  const Eigen::Quaterniond facing =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), face);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  s.like.num_cameras = 2;
  s.like.num_points = 4;
  s.like.has_orientations = true;
  s.like.source = "synthetic";
  for (int i = 0; i < poses; ++i) {
    const Eigen::Quaterniond marker_in_W = RandomTilt(rng, 20.0, facing);
    const Eigen::Quaterniond q(marker_in_W.toRotationMatrix() *
                               s.gripper_T_marker.linear().transpose());
    const double dx = u(rng), dy = u(rng), dz = u(rng);
    const Eigen::Vector3d marker_centre = centre + Eigen::Vector3d(dx, dy, dz);
    s.like.orientations.push_back(q);
    s.like.positions.push_back(marker_centre - q * s.gripper_T_marker.translation());
    for (int c = 0; c < 2; ++c) {
      for (int k = 0; k < 4; ++k) s.like.observations.push_back({i, c, k, Eigen::Vector2d::Zero()});
    }
  }
  return s;
}

std::vector<Eigen::Vector3d> TruePoints(const Synthetic& s) {
  std::vector<Eigen::Vector3d> pts;
  for (const Eigen::Vector3d& p : MarkerCorners(kSide)) pts.push_back(s.gripper_T_marker * p);
  return pts;
}

geometry::Rig IntrinsicsOnly(geometry::Rig rig) {
  for (geometry::Camera& c : rig.cameras) c.has_extrinsics = false;
  return rig;
}

TEST(HandEyeBaseline, EveryMethodRecoversTheSyntheticCamerasAtZeroNoise) {
  const Synthetic s = MakeSynthetic(12, 7);
  const CalibrationData data = SimulateLikeObservations(s.like, s.truth, TruePoints(s), 0.0, 1);
  HandEyeOptions o;
  o.marker_side_m = kSide;
  const HandEyeBaseline b = RunHandEyeBaselines(data, IntrinsicsOnly(s.truth), o);
  ASSERT_EQ(b.cameras.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const HandEyeCamera& hc = b.cameras[i];
    EXPECT_EQ(hc.poses, 12);
    ASSERT_EQ(hc.methods.size(), static_cast<size_t>(kHandEyeMethods));
    for (int m = 0; m < kHandEyeMethods; ++m) {
      const HandEyeEstimate& e = hc.methods[m];
      SCOPED_TRACE(hc.name + " " + ToString(static_cast<HandEyeMethod>(m)));
      ASSERT_TRUE(e.camera) << e.failure;
      EXPECT_LT(CentreError(*e.camera, s.truth.cameras[i]), kCentreTolM);
      EXPECT_LT(RotationErrorDeg(*e.camera, s.truth.cameras[i]), kRotationTolDeg);
      ASSERT_TRUE(e.gripper_T_marker);
      EXPECT_LT((e.gripper_T_marker->translation() - s.gripper_T_marker.translation()).norm(),
                kCentreTolM);
      EXPECT_LT(e.rms_px, kExactRmsPx);
      EXPECT_EQ(e.behind, 0);
    }
  }
}

TEST(HandEyeBaseline, RealRecordingCornersFormTheIdealSquareInArucoOrder) {
  // The four corners calibrated by vergence against MarkerCorners: a rigid fit is within a
  // couple of millimetres, and the fitted marker's z (its printed face) points towards every
  // camera that sees it. The mirrored order (0, 3, 2, 1) fits as well (a square flipped about its
  // diagonal) but faces away: what a wrong corner layout would give IPPE_SQUARE.
  const io::MotionLog log = io::ReadMotions(Data("motions.csv"));
  const CalibrationData data = FromPointObservations(
      log, io::ReadPointObservations(Data("observations.csv"), 20, 3), "observations.csv");
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  const geometry::Rig intr = io::ReadVergenceRig(Data("intrinsics.json"), check).rig;
  const CalibrateSummary v = Calibrate(data, &intr, CalibrateOptions{});
  struct Fit {
    double rms_mm = 0;
    int facing = 0, away = 0;  // observations whose camera is in front of / behind the face
  };
  auto fit = [&](const std::array<int, 4>& order) {
    Eigen::Matrix<double, 3, 4> src, dst;
    const auto ideal = MarkerCorners(kSide);
    for (int k = 0; k < 4; ++k) {
      src.col(k) = ideal[order[k]];
      dst.col(k) = v.tool_points[k];
    }
    const Eigen::Isometry3d gripper_T_marker(Eigen::Matrix4d(Eigen::umeyama(src, dst, false)));
    Fit f;
    for (int k = 0; k < 4; ++k)
      f.rms_mm += (gripper_T_marker * src.col(k) - dst.col(k)).squaredNorm();
    f.rms_mm = 1e3 * std::sqrt(f.rms_mm / 4);
    for (const CalibrationObservation& o : data.observations) {
      const Eigen::Matrix3d q = data.orientations[o.sample].normalized().toRotationMatrix();
      const Eigen::Vector3d centre = data.positions[o.sample] + q * gripper_T_marker.translation();
      const Eigen::Vector3d face = q * gripper_T_marker.linear().col(2);
      (face.dot(v.rig.cameras[o.camera].c - centre) > 0 ? f.facing : f.away)++;
    }
    return f;
  };
  const Fit aruco = fit({0, 1, 2, 3}), mirrored = fit({0, 3, 2, 1});
  EXPECT_LT(aruco.rms_mm, kSquareFitTolMm);
  EXPECT_EQ(aruco.away, 0);
  EXPECT_GT(aruco.facing, 0);
  EXPECT_EQ(mirrored.facing, 0);

  // On data/real there is no truth: what the report's table gives are the solvers' distances
  // to vergence's own solution, and comparing reprojection RMS would judge the solvers on
  // vergence's objective. Checked here: every solver returns a camera, and vergence's own fit
  // is what the recording's noise allows. Accuracy is compared on simulated logs below.
  HandEyeOptions o;
  o.marker_side_m = kSide;
  const HandEyeBaseline b = RunHandEyeBaselines(data, intr, o);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(ReprojectionRmsPx(data, i, v.rig.cameras[i], v.tool_points), kMaxVergenceRmsPx);
    for (int m = 0; m < kHandEyeMethods; ++m) {
      const HandEyeEstimate& e = b.cameras[i].methods[m];
      SCOPED_TRACE(b.cameras[i].name + " " + ToString(static_cast<HandEyeMethod>(m)));
      ASSERT_TRUE(e.camera) << e.failure;
    }
  }
}

// The accuracy comparison, on the truth: simulated logs of the synthetic rig with pixel
// noise; per log and camera, vergence (calibrated from the intrinsics alone) is closer to the
// true camera than every solver, in centre and in rotation, and within a few millimetres.
TEST(HandEyeBaseline, VergenceIsCloserToTheTruthThanEverySolverOnSimulatedLogs) {
  constexpr double kNoisePx = 0.3;
  constexpr double kVergenceCentreTolM = 5e-3;
  constexpr double kVergenceRotationTolDeg = 0.5;
  const Synthetic s = MakeSynthetic(20, 11);
  const geometry::Rig intr = IntrinsicsOnly(s.truth);
  HandEyeOptions o;
  o.marker_side_m = kSide;
  for (uint64_t seed : {1, 2, 3}) {
    const CalibrationData data =
        SimulateLikeObservations(s.like, s.truth, TruePoints(s), kNoisePx, seed);
    const CalibrateSummary v = Calibrate(data, &intr, CalibrateOptions{});
    const HandEyeBaseline b = RunHandEyeBaselines(data, intr, o);
    for (int i = 0; i < 2; ++i) {
      const geometry::Camera& truth = s.truth.cameras[i];
      const double centre = CentreError(v.rig.cameras[i], truth);
      const double rotation = RotationErrorDeg(v.rig.cameras[i], truth);
      SCOPED_TRACE("seed " + std::to_string(seed) + " " + truth.name);
      EXPECT_LT(centre, kVergenceCentreTolM);
      EXPECT_LT(rotation, kVergenceRotationTolDeg);
      for (int m = 0; m < kHandEyeMethods; ++m) {
        const HandEyeEstimate& e = b.cameras[i].methods[m];
        SCOPED_TRACE(ToString(static_cast<HandEyeMethod>(m)));
        ASSERT_TRUE(e.camera) << e.failure;
        EXPECT_GT(CentreError(*e.camera, truth), centre);
        EXPECT_GT(RotationErrorDeg(*e.camera, truth), rotation);
      }
    }
  }
}

TEST(HandEyeBaseline, ComparisonOnTheRealGeometryIsExactAtZeroNoiseAndSeparatesAtNoise) {
  // The report's simulated table, two seeds: at 0 px every solver and vergence recover the truth;
  // at 0.3 px vergence stays within a few millimetres and every solver's mean centre error is
  // far larger.
  HandEyeComparisonOptions o;
  o.real_data_dir = std::string(VERGENCE_SOURCE_DIR) + "/data/real";
  o.seeds = 2;
  const HandEyeComparison h = CompareHandEyeBaselines(o);
  ASSERT_EQ(h.sim.size(), 2u);
  ASSERT_EQ(h.sim[0].size(), static_cast<size_t>(kHandEyeMethods + 1));
  EXPECT_NEAR(h.marker_side_m, kSide, 1e-3);
  for (int m = 0; m <= kHandEyeMethods; ++m) {
    SCOPED_TRACE(m);
    EXPECT_EQ(h.sim[0][m].failures, 0);
    EXPECT_LT(h.sim[0][m].centre_max_mm, 1e3 * kCentreTolM);
  }
  const double ours = h.sim[1][kHandEyeMethods].centre_mean_mm;
  EXPECT_LT(ours, 5.0);
  for (int m = 0; m < kHandEyeMethods; ++m) EXPECT_GT(h.sim[1][m].centre_mean_mm, 10 * ours) << m;
  EXPECT_EQ(h.real_pnp.images, 14 + 16 + 20);
}

TEST(HandEyeBaseline, TooFewPosesForACameraIsAnInputError) {
  const Synthetic s = MakeSynthetic(12, 7);
  CalibrationData data = SimulateLikeObservations(s.like, s.truth, TruePoints(s), 0.0, 1);
  // Camera "right" keeps two images with all four corners (and a third with three).
  std::vector<CalibrationObservation> kept;
  for (const CalibrationObservation& o : data.observations) {
    if (o.camera == 1 && (o.sample > 2 || (o.sample == 2 && o.point == 3))) continue;
    kept.push_back(o);
  }
  data.observations = kept;
  HandEyeOptions o;
  o.marker_side_m = kSide;
  try {
    RunHandEyeBaselines(data, IntrinsicsOnly(s.truth), o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'right' has 2 images"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at least 3"), std::string::npos) << msg;
  }
}

TEST(HandEyeBaseline, BadInputsAreInputErrors) {
  const Synthetic s = MakeSynthetic(5, 3);
  const geometry::Rig intr = IntrinsicsOnly(s.truth);
  CalibrationData data = SimulateLikeObservations(s.like, s.truth, TruePoints(s), 0.0, 1);
  HandEyeOptions o;
  o.marker_side_m = -0.04;
  EXPECT_THROW(RunHandEyeBaselines(data, intr, o), InputError);
  o.marker_side_m = kSide;
  o.min_poses = 2;
  EXPECT_THROW(RunHandEyeBaselines(data, intr, o), InputError);
  o.min_poses = 3;
  CalibrationData no_orientations = data;
  no_orientations.has_orientations = false;
  EXPECT_THROW(RunHandEyeBaselines(no_orientations, intr, o), InputError);
  CalibrationData fifth_corner = data;
  fifth_corner.observations[0].point = 4;
  EXPECT_THROW(RunHandEyeBaselines(fifth_corner, intr, o), InputError);
  geometry::Rig one = intr;
  one.cameras.pop_back();
  EXPECT_THROW(RunHandEyeBaselines(data, one, o), InputError);
}

}  // namespace
}  // namespace vergence::calibration
