// The servo scene's disk layout (sim/scene_layout.h): the frame, the corners, and how the
// disks appear in the paper rig's images.
#include "vergence/sim/scene_layout.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/geometry/camera.h"

namespace vergence::sim {
namespace {

using testing::ExpectInputError;

void ExpectRightHandedFrame(const SceneLayout& s) {
  EXPECT_NEAR(s.normal.norm(), 1, 1e-15);
  EXPECT_NEAR(s.up.norm(), 1, 1e-15);
  EXPECT_NEAR(s.right.norm(), 1, 1e-15);
  EXPECT_NEAR(s.up.dot(s.normal), 0, 1e-15);
  EXPECT_NEAR(s.right.dot(s.normal), 0, 1e-15);
  EXPECT_NEAR((s.right.cross(s.up) - s.normal).norm(), 0, 1e-15);
}

TEST(SceneLayout, TheTargetFacesTheCamerasWithCornerAAtTheGoal) {
  const geometry::Rig rig = testing::PaperRig();  // cameras at x = 0.9, y = -+0.15
  const Eigen::Vector3d goal(0.01, -0.02, 0.03);
  const SceneLayout s(rig, goal);
  ExpectRightHandedFrame(s);
  const Eigen::Vector3d mid(0.9, 0, 0);
  EXPECT_NEAR((s.normal - (mid - goal).normalized()).norm(), 0, 1e-15);
  EXPECT_GT(s.up.z(), 0.99);  // W's z made orthogonal to the normal
  const auto f = s.TargetFeatures();
  EXPECT_EQ(f[kCornerA], goal);
  EXPECT_NEAR((f[kCornerB] - (goal - kDiskSideU * s.right)).norm(), 0, 1e-15);
  EXPECT_NEAR((f[kCornerD] - (goal - kDiskSideV * s.up)).norm(), 0, 1e-15);
  // The features are the target disk's front corners named in kFeatureCorner.
  const auto corners = s.target.FrontCorners();
  for (int k = 0; k < kTargetFeatures; ++k) {
    EXPECT_NEAR((corners[kFeatureCorner[1 + k]] - f[k]).norm(), 0, 1e-15) << k;
  }
  EXPECT_NEAR((s.target.Normal() - s.normal).norm(), 0, 1e-12);  // the front faces the rig
}

// In both images the target extends left and down from corner A, the robot's disk right
// and up from its corner 0, so the two corners can meet without the disks overlapping.
TEST(SceneLayout, DisksExtendAwayFromEachOtherInBothImages) {
  const geometry::Rig rig = testing::PaperRig();
  const SceneLayout s(rig, Eigen::Vector3d::Zero());
  const imaging::Disk robot = s.RobotDisk(Eigen::Vector3d(0.002, 0.001, -0.001));
  EXPECT_EQ(robot.corner0, Eigen::Vector3d(0.002, 0.001, -0.001));
  EXPECT_NEAR((robot.Normal() - s.normal).norm(), 0, 1e-12);
  EXPECT_EQ(s.FeatureDisk(0, robot.corner0).corner0, robot.corner0);
  EXPECT_EQ(s.FeatureDisk(2, robot.corner0).corner0, s.target.corner0);
  for (const geometry::Camera& cam : rig.cameras) {
    const auto t = s.target.FrontCorners();
    const Eigen::Vector2d a = *geometry::ProjectPixel(cam, t[0]);
    const Eigen::Vector2d b = *geometry::ProjectPixel(cam, t[1]);
    const Eigen::Vector2d d = *geometry::ProjectPixel(cam, t[3]);
    EXPECT_LT(b.x(), a.x() - 50) << cam.name;  // left
    EXPECT_GT(d.y(), a.y() + 50) << cam.name;  // down (image y grows downwards)
    const auto r = robot.FrontCorners();
    const Eigen::Vector2d r0 = *geometry::ProjectPixel(cam, r[0]);
    const Eigen::Vector2d r1 = *geometry::ProjectPixel(cam, r[1]);
    const Eigen::Vector2d r3 = *geometry::ProjectPixel(cam, r[3]);
    EXPECT_GT(r1.x(), r0.x() + 50) << cam.name;  // right
    EXPECT_LT(r3.y(), r0.y() - 50) << cam.name;  // up
  }
}

TEST(SceneLayout, CamerasStraightAboveUseWsXAsUp) {
  geometry::Rig rig = testing::PaperLikeRig();            // cameras on the x axis
  const SceneLayout s(rig, Eigen::Vector3d(0, 0, -0.9));  // the normal is +z
  ExpectRightHandedFrame(s);
  EXPECT_NEAR((s.normal - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-15);
  EXPECT_NEAR((s.up - Eigen::Vector3d::UnitX()).norm(), 0, 1e-15);
}

TEST(SceneLayout, RejectsRigsWithoutAStereoPairAndAGoalBetweenTheCameras) {
  geometry::Rig one = testing::PaperRig();
  one.cameras.pop_back();
  ExpectInputError([&] { const SceneLayout s(one, Eigen::Vector3d::Zero()); }, "two-camera rig");
  ExpectInputError([] { const SceneLayout s(testing::PaperRig(), Eigen::Vector3d(0.9, 0, 0)); },
                   "the goal coincides with the cameras' midpoint");
}

}  // namespace
}  // namespace vergence::sim
