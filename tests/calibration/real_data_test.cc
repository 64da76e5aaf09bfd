// The real recording in data/real (facebookresearch/fairo eyehandcal test data, MIT): three
// fixed cameras, an ArUco marker on a Franka arm, 20 poses (docs/method.md, "The real recording").
// No reference numbers exist; these are the checks its README names.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/calibration/track_markers.h"
#include "vergence/evidence/plan_evidence.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/units.h"

namespace vergence::calibration {
namespace {

using namespace evidence;

constexpr double kMaxRmsPx = 0.8;           // "well under 1 px" (corner 0)
constexpr double kMaxAloneVsJointM = 5e-3;  // "within a few millimetres"
constexpr double kMarkerSideM = 0.04;       // "about 4 cm"
constexpr double kMarkerSideTolM = 2.5e-3;

std::string Data(const std::string& name) {
  return std::string(VERGENCE_SOURCE_DIR) + "/data/real/" + name;
}

geometry::Rig Intrinsics() {
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  return io::ReadVergenceRig(Data("intrinsics.json"), check).rig;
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
    std::printf(
        "%s: %d used %d rejected, RMS %.3f px, c = (%.4f, %.4f, %.4f) m, sigma c %.2f "
        "%.2f %.2f mm\n",
        c.name.c_str(), c.used, c.rejected, c.rms_px, s.rig.cameras[i].c.x(),
        s.rig.cameras[i].c.y(), s.rig.cameras[i].c.z(), c.std_centre_mm.x(), c.std_centre_mm.y(),
        c.std_centre_mm.z());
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
    std::printf(
        "%s alone: centre %.2f mm from the joint solution (its sigma %.2f mm), rotation "
        "%.3f deg, tool point %.2f mm away\n",
        intr.cameras[i].name.c_str(), 1e3 * d, alone.cameras[0].std_centre_mm.norm(),
        aa.angle() * util::kRadToDeg, 1e3 * (alone.tool_points[0] - joint.tool_points[0]).norm());
    EXPECT_LT(d, kMaxAloneVsJointM);
    EXPECT_LT(alone.cameras[0].rms_px, kMaxRmsPx);
  }
}

// The planner's evidence re-simulates the recording without model error (plan_evidence.h): the
// same poses and detections, the joint solution's projections plus its σ̂. Calibrated, such a
// recording must show σ̂ again and land near the joint solution; a wrong tool point, orientation
// or camera would show as a σ̂ many times larger.
TEST(RealData, SimulatedRecordingIsTheJointSolutionWithItsNoise) {
  const io::MotionLog log = io::ReadMotions(Data("motions.csv"));
  const geometry::Rig intr = Intrinsics();
  const CalibrateSummary joint = Calibrate(FromMotionLog(log), &intr, CalibrateOptions{});
  const io::MotionLog sim = SimulatedRecording(log, joint, 11);
  ASSERT_EQ(sim.samples.size(), log.samples.size());
  ASSERT_EQ(sim.num_cameras, log.num_cameras);
  EXPECT_EQ(sim.has_orientations, log.has_orientations);
  int real_views = 0, sim_views = 0;
  double moved = 0;  // largest pixel difference from the recording
  for (size_t j = 0; j < log.samples.size(); ++j) {
    EXPECT_LT((sim.samples[j].position - log.samples[j].position).norm(), 1e-12);
    EXPECT_LT(sim.samples[j].orientation.angularDistance(log.samples[j].orientation), 1e-12);
    for (int i = 0; i < log.num_cameras; ++i) {
      real_views += log.samples[j].pixels[i].has_value();
      sim_views += sim.samples[j].pixels[i].has_value();
      if (sim.samples[j].pixels[i]) {
        ASSERT_TRUE(log.samples[j].pixels[i]) << "a detection the recording does not have";
        moved = std::max(moved, (*sim.samples[j].pixels[i] - *log.samples[j].pixels[i]).norm());
      }
    }
  }
  EXPECT_EQ(sim_views, real_views);  // every detection is in the joint solution's images
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, 10.0);  // the joint's residuals are below a pixel; its noise 0.5 px
  const CalibrateSummary again = Calibrate(FromMotionLog(sim), &intr, CalibrateOptions{});
  std::printf("simulated recording: sigma %.3f px (joint %.3f px)\n", again.sigma_px,
              joint.sigma_px);
  EXPECT_NEAR(again.sigma_px, joint.sigma_px, 0.3 * joint.sigma_px);
  for (int i = 0; i < log.num_cameras; ++i) {
    const double d_mm = 1e3 * CentreError(again.rig.cameras[i], joint.rig.cameras[i]);
    const double sigma_mm = joint.cameras[i].std_centre_mm.norm();
    std::printf("%s: %.2f mm from the joint (sigma %.2f mm)\n", joint.cameras[i].name.c_str(), d_mm,
                sigma_mm);
    EXPECT_LT(d_mm, 5 * sigma_mm);
  }
  // Seeded: the same seed gives the same pixels, another seed others.
  const io::MotionLog same = SimulatedRecording(log, joint, 11);
  const io::MotionLog other = SimulatedRecording(log, joint, 12);
  for (size_t j = 0; j < log.samples.size(); ++j) {
    for (int i = 0; i < log.num_cameras; ++i) {
      if (!sim.samples[j].pixels[i]) continue;
      EXPECT_EQ(*same.samples[j].pixels[i], *sim.samples[j].pixels[i]);
      EXPECT_NE(*other.samples[j].pixels[i], *sim.samples[j].pixels[i]);
    }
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

TEST(RealData, TrackMarkersReproducesTheShippedDetections) {
  io::MotionReadOptions ro;
  ro.require_pixels = false;
  const io::MotionLog poses = io::ReadMotions(Data("poses.csv"), ro);
  ASSERT_EQ(poses.samples.size(), 20u);
  TrackMarkersOptions o;
  o.marker_id = 9;
  o.num_cameras = 3;
  const TrackedMarkers t = TrackMarkers(poses, Data("images"), o);
  EXPECT_EQ(t.images_read, 60);
  EXPECT_EQ(t.detections, 14 + 16 + 20);
  const std::vector<io::PointObservation> shipped =
      io::ReadPointObservations(Data("observations.csv"), 20, 3);
  ASSERT_EQ(t.corners.size(), shipped.size());
  double worst = 0;
  int identical = 0;
  for (const io::PointObservation& s : shipped) {
    bool found = false;
    for (const io::PointObservation& m : t.corners) {
      if (m.sample != s.sample || m.camera != s.camera || m.point != s.point) continue;
      worst = std::max(worst, (m.uv - s.uv).norm());
      identical += (m.uv - s.uv).norm() < 1e-4;  // the file has 4 decimals
      found = true;
    }
    EXPECT_TRUE(found) << "pose " << s.sample << " camera " << s.camera << " corner " << s.point;
  }
  std::printf("shipped detections: %d of %zu identical, largest difference %.5f px\n", identical,
              shipped.size(), worst);
  // Same OpenCV version and settings: nearly all identical; sub-pixel refinement on a JPEG
  // decoded by another libjpeg may move a corner by a few hundredths of a pixel.
  EXPECT_GE(identical, static_cast<int>(shipped.size()) * 8 / 10);  // measured: 174 of 200
  EXPECT_LT(worst, 0.1);
  // Against the recording's own corner-0 detections (another detector): close, not equal.
  const std::vector<io::PointObservation> original =
      io::ReadPointObservations(Data("observations_original_corner0.csv"), 20, 3);
  double sum = 0, max_d = 0;
  int n = 0;
  for (const io::PointObservation& s : original) {
    const auto& px = t.log.samples[s.sample].pixels[s.camera];
    ASSERT_TRUE(px.has_value()) << "pose " << s.sample << " camera " << s.camera;
    const double d = (*px - s.uv).norm();
    sum += d;
    max_d = std::max(max_d, d);
    ++n;
  }
  std::printf("against the recording's own corner 0 (%d detections): mean %.3f px, max %.3f px\n",
              n, sum / n, max_d);
  EXPECT_EQ(n, 49);  // the recording's own file has 49 of our 50 detections
  EXPECT_LT(max_d, 1.0);
}

}  // namespace
}  // namespace vergence::calibration
