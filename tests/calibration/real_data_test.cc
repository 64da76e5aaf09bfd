// The real recording in data/real (facebookresearch/fairo eyehandcal test data, MIT): three
// fixed cameras, an ArUco marker on a Franka arm, 20 poses (issue #4 §7). No reference
// numbers exist; these are the checks its README names.
#include <gtest/gtest.h>

#include <cstdio>

#include "vergence/calibration/calibrate.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"

namespace vergence::calibration {
namespace {

constexpr double kMaxRmsPx = 0.8;               // "well under 1 px" (corner 0)
constexpr double kMaxAloneVsJointM = 5e-3;      // "within a few millimetres"
constexpr double kMarkerSideM = 0.04;           // "about 4 cm"
constexpr double kMarkerSideTolM = 2.5e-3;

std::string Data(const std::string& name) {
  return std::string(VERGENCE_SOURCE_DIR) + "/data/real/" + name;
}

geometry::Rig Intrinsics() {
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  return io::ReadRig(Data("intrinsics.json"), check).rig;
}

TEST(RealData, JointCalibrationFitsWellUnderAPixel) {
  const io::MotionLog log = io::ReadMotions(Data("motions.csv"));
  ASSERT_EQ(log.num_cameras, 3);
  ASSERT_TRUE(log.has_orientations);
  const geometry::Rig intr = Intrinsics();
  const CalibrateSummary s = Calibrate(FromMotionLog(log), &intr, CalibrateOptions{});
  const int seen[3] = {14, 16, 20};  // README: the marker is seen in 14, 16 and 20 poses
  for (int i = 0; i < 3; ++i) {
    const CameraStats& c = s.cameras[i];
    std::printf("%s: %d used %d rejected, RMS %.3f px, c = (%.4f, %.4f, %.4f) m, sigma c %.2f "
                "%.2f %.2f mm\n",
                c.name.c_str(), c.used, c.rejected, c.rms_px, s.rig.cameras[i].c.x(),
                s.rig.cameras[i].c.y(), s.rig.cameras[i].c.z(), c.std_centre_mm.x(),
                c.std_centre_mm.y(), c.std_centre_mm.z());
    EXPECT_EQ(c.used + c.rejected, seen[i]);
    EXPECT_LT(c.rms_px, kMaxRmsPx);
  }
  ASSERT_TRUE(s.has_tool_points);
  std::printf("tool point (%.4f, %.4f, %.4f) m, sigma %.2f %.2f %.2f mm\n", s.tool_points[0].x(),
              s.tool_points[0].y(), s.tool_points[0].z(), 1e3 * s.tool_points_std[0].x(),
              1e3 * s.tool_points_std[0].y(), 1e3 * s.tool_points_std[0].z());
  // The marker sits a few centimetres from the flange, not at it.
  EXPECT_GT(s.tool_points[0].norm(), 0.02);
  EXPECT_LT(s.tool_points[0].norm(), 0.2);
  EXPECT_TRUE(s.covariance_ok);
}

TEST(RealData, EachCameraAloneLandsNearTheJointSolution) {
  const io::MotionLog log = io::ReadMotions(Data("motions.csv"));
  const geometry::Rig intr = Intrinsics();
  const CalibrationData all = FromMotionLog(log);
  const CalibrateSummary joint = Calibrate(all, &intr, CalibrateOptions{});
  for (int i = 0; i < 3; ++i) {
    geometry::Rig one;
    one.cameras.push_back(intr.cameras[i]);
    const CalibrateSummary alone = Calibrate(SelectCameras(all, {i}), &one, CalibrateOptions{});
    const double d = (alone.rig.cameras[0].c - joint.rig.cameras[i].c).norm();
    const Eigen::AngleAxisd aa(
        Eigen::Matrix3d(alone.rig.cameras[0].R * joint.rig.cameras[i].R.transpose()));
    std::printf("%s alone: centre %.2f mm from the joint solution (its sigma %.2f mm), rotation "
                "%.3f deg, tool point %.2f mm away\n",
                intr.cameras[i].name.c_str(), 1e3 * d, alone.cameras[0].std_centre_mm.norm(),
                aa.angle() * 180 / 3.14159265358979, 1e3 * (alone.tool_points[0] - joint.tool_points[0]).norm());
    EXPECT_LT(d, kMaxAloneVsJointM);
    EXPECT_LT(alone.cameras[0].rms_px, kMaxRmsPx);
  }
}

TEST(RealData, TheFourCornersFormTheFourCentimetreMarker) {
  const io::MotionLog log = io::ReadMotions(Data("motions.csv"));
  const std::vector<io::PointObservation> obs =
      io::ReadPointObservations(Data("observations.csv"), static_cast<int>(log.samples.size()), 3);
  const geometry::Rig intr = Intrinsics();
  const CalibrateSummary s =
      Calibrate(FromPointObservations(log, obs, "observations.csv"), &intr, CalibrateOptions{});
  ASSERT_EQ(s.tool_points.size(), 4u);
  const auto& p = s.tool_points;
  for (int k = 0; k < 4; ++k) {
    const double side = (p[(k + 1) % 4] - p[k]).norm();
    std::printf("side %d-%d: %.2f mm\n", k, (k + 1) % 4, 1e3 * side);
    EXPECT_NEAR(side, kMarkerSideM, kMarkerSideTolM);
  }
  for (int k = 0; k < 2; ++k) {
    const double diag = (p[k + 2] - p[k]).norm();
    std::printf("diagonal %d-%d: %.2f mm\n", k, k + 2, 1e3 * diag);
    EXPECT_NEAR(diag, std::sqrt(2.0) * kMarkerSideM, std::sqrt(2.0) * kMarkerSideTolM);
  }
  // Flat: the fourth corner lies in the plane of the other three.
  const Eigen::Vector3d n = (p[1] - p[0]).cross(p[3] - p[0]).normalized();
  std::printf("corner 2 off the plane of 0, 1, 3: %.2f mm\n", 1e3 * std::abs(n.dot(p[2] - p[0])));
  EXPECT_LT(std::abs(n.dot(p[2] - p[0])), 2e-3);
  for (const CameraStats& c : s.cameras) EXPECT_LT(c.rms_px, 1.2);
}

}  // namespace
}  // namespace vergence::calibration
