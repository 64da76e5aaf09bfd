#include "vergence/geometry/camera.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "vergence/geometry/perturb.h"
#include "vergence/util/error.h"

namespace vergence::geometry {
namespace {

constexpr double kTol = 1e-12;

Camera PaperCamera() {
  Camera cam;
  cam.name = "left";
  cam.K << 961.5, 0, 320, 0, 961.5, 240, 0, 0, 1;
  cam.distortion = {-0.12, 0.05, 0.001, -0.0005, 0.0};
  cam.width = 640;
  cam.height = 480;
  cam.R = RotY(0.1) * RotX(-0.05);
  cam.c = Eigen::Vector3d(0.1, -0.2, -0.9);
  cam.has_intrinsics = cam.has_extrinsics = true;
  return cam;
}

TEST(Camera, NormalizedProjectionUsesRowsAsAxes) {
  Camera cam;
  cam.R = Eigen::Matrix3d::Identity();
  cam.c = Eigen::Vector3d(1, 2, 3);
  const auto y = ProjectNormalized(cam, Eigen::Vector3d(2, 4, 5));
  ASSERT_TRUE(y.has_value());
  EXPECT_NEAR(y->x(), 0.5, kTol);
  EXPECT_NEAR(y->y(), 1.0, kTol);
  EXPECT_FALSE(ProjectNormalized(cam, Eigen::Vector3d(2, 4, 3)).has_value());  // on the plane
  EXPECT_FALSE(ProjectNormalized(cam, Eigen::Vector3d(2, 4, 1)).has_value());  // behind
}

TEST(Camera, PixelRoundTripThroughDistortion) {
  const Camera cam = PaperCamera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d xy{u(rng), u(rng)};  // braces: draws in order
    const Eigen::Vector2d back = PixelToNormalized(cam, NormalizedToPixel(cam, xy));
    EXPECT_NEAR((back - xy).norm(), 0.0, 1e-10);
  }
}

TEST(Camera, DistortionMatchesOpenCvFormula) {
  // k1 only: x_d = x (1 + k1 r^2).
  const Eigen::Vector2d d = Distort({0.1, 0, 0, 0, 0}, Eigen::Vector2d(0.2, 0.1));
  EXPECT_NEAR(d.x(), 0.2 * (1 + 0.1 * 0.05), kTol);
  EXPECT_NEAR(d.y(), 0.1 * (1 + 0.1 * 0.05), kTol);
}

TEST(Camera, VisibilityChecksImageBounds) {
  Camera cam;
  cam.K << 100, 0, 50, 0, 100, 50, 0, 0, 1;
  cam.width = cam.height = 100;
  EXPECT_TRUE(IsVisible(cam, Eigen::Vector3d(0, 0, 1)));
  EXPECT_FALSE(IsVisible(cam, Eigen::Vector3d(1, 0, 1)));   // u = 150: outside
  EXPECT_FALSE(IsVisible(cam, Eigen::Vector3d(0, 0, -1)));  // behind
}

TEST(Perturb, PositiveYawTurnsOpticalAxisTowardImageRight) {
  Camera cam;
  cam.has_extrinsics = true;
  RotateCameraAboutOwnAxis(&cam, 1, 0.2);
  EXPECT_NEAR(cam.OpticalAxis().x(), std::sin(0.2), kTol);
  EXPECT_NEAR(cam.OpticalAxis().z(), std::cos(0.2), kTol);
  EXPECT_NEAR((cam.R * cam.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, kTol);
}

TEST(Perturb, InwardTurnsBothAxesTowardEachOther) {
  Rig rig;
  for (int i = 0; i < 2; ++i) {
    Camera c;
    c.name = i == 0 ? "left" : "right";
    c.c = Eigen::Vector3d(i == 0 ? -1 : 1, 0, 0);
    c.has_extrinsics = true;
    rig.cameras.push_back(c);
  }
  const Rig out = ApplyPerturbation(rig, "inward=10");
  EXPECT_NEAR(out.cameras[0].OpticalAxis().x(), std::sin(10 * std::numbers::pi / 180), kTol);
  EXPECT_NEAR(out.cameras[1].OpticalAxis().x(), -std::sin(10 * std::numbers::pi / 180), kTol);
  const Rig moved = ApplyPerturbation(rig, "right.x=0.5,1.f=1.1");
  EXPECT_NEAR(moved.cameras[1].c.x(), 1.5, kTol);
  EXPECT_NEAR(moved.cameras[0].K(0, 0), 1.1, kTol);
}

TEST(Perturb, RejectsUnknownCameraAndParameter) {
  Rig rig;
  rig.cameras.resize(2);
  EXPECT_THROW(ApplyPerturbation(rig, "middle.yaw=1"), InputError);
  EXPECT_THROW(ApplyPerturbation(rig, "3.yaw=1"), InputError);
  EXPECT_THROW(ApplyPerturbation(rig, "1.spin=1"), InputError);
  EXPECT_THROW(ApplyPerturbation(rig, "1.yaw=abc"), InputError);
  EXPECT_THROW(ApplyPerturbation(rig, "1.f=-1"), InputError);
}

}  // namespace
}  // namespace vergence::geometry
