#include "vergence/geometry/perturb.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vergence/util/error.h"

namespace vergence::geometry {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

TEST(Perturb, PitchAndRollAreAboutOwnXAndZ) {
  Camera cam;
  cam.has_extrinsics = true;
  cam.R = RotY(-0.3);  // optical axis turned toward +x
  const Eigen::Vector3d z0 = cam.OpticalAxis();
  Camera rolled = cam;
  RotateCameraAboutOwnAxis(&rolled, 2, 0.4);
  EXPECT_NEAR((rolled.OpticalAxis() - z0).norm(), 0, 1e-12);  // roll keeps the optical axis
  Camera pitched = cam;
  RotateCameraAboutOwnAxis(&pitched, 0, 0.4);
  // pitch keeps the camera's x axis
  EXPECT_NEAR((pitched.R.row(0) - cam.R.row(0)).norm(), 0, 1e-12);
  EXPECT_GT((pitched.OpticalAxis() - z0).norm(), 0.1);
}

TEST(Perturb, EntriesApplyInOrderAndCompose) {
  Rig rig;
  rig.cameras.resize(2);
  for (auto& c : rig.cameras) c.has_extrinsics = true;
  rig.cameras[1].c = Eigen::Vector3d(1, 0, 0);
  const Rig a = ApplyPerturbation(rig, "1.yaw=5,1.yaw=-5");
  EXPECT_NEAR((a.cameras[0].R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  // Each step on its own: yaw = +5 deg on R = I is R' = RotY(5 deg)^T, written out by
  // hand (c = cos 5 deg, s = sin 5 deg), and -5 deg is its transpose; the other camera
  // is untouched.
  const double c = std::cos(5 * kDeg), s = std::sin(5 * kDeg);
  Eigen::Matrix3d yaw_plus;
  yaw_plus << c, 0, -s, 0, 1, 0, s, 0, c;
  const Rig plus = ApplyPerturbation(rig, "1.yaw=5");
  EXPECT_NEAR((plus.cameras[0].R - yaw_plus).norm(), 0, 1e-15);
  EXPECT_NEAR((plus.cameras[1].R - Eigen::Matrix3d::Identity()).norm(), 0, 0);
  const Rig minus = ApplyPerturbation(rig, "1.yaw=-5");
  EXPECT_NEAR((minus.cameras[0].R - yaw_plus.transpose()).norm(), 0, 1e-15);
  // Positive yaw turns the optical axis (R'^T e_z) toward +x, negative toward -x.
  EXPECT_NEAR(plus.cameras[0].OpticalAxis().x(), s, 1e-15);
  EXPECT_LT(minus.cameras[0].OpticalAxis().x(), 0);
  // The composition really is in order: yaw then pitch differs from pitch then yaw.
  const Rig yp = ApplyPerturbation(rig, "1.yaw=5,1.pitch=5");
  const Rig py = ApplyPerturbation(rig, "1.pitch=5,1.yaw=5");
  EXPECT_NEAR((yp.cameras[0].R - RotX(5 * kDeg).transpose() * yaw_plus).norm(), 0, 1e-15);
  EXPECT_GT((yp.cameras[0].R - py.cameras[0].R).norm(), 1e-3);
  EXPECT_THROW(ApplyPerturbation(rig, ""), InputError);
  EXPECT_THROW(ApplyPerturbation(rig, "yaw"), InputError);
}

// The documented senses, for a camera of any orientation R: after the change, the new
// camera axes expressed in the OLD camera's frame (R * axis_in_W) are the hand-computed
//   yaw   +a: optical axis (sin a, 0, cos a)   toward the image's +x (right);
//   pitch +a: optical axis (0, -sin a, cos a)  toward the image's -y (up: y is down);
//   roll  +a: image x axis (cos a, sin a, 0)   toward the image's +y, optical axis kept.
TEST(Perturb, YawPitchRollTurnTheDocumentedWayForAnyOrientation) {
  const double a = 5 * kDeg;
  const double c = std::cos(a), s = std::sin(a);
  for (const Eigen::Matrix3d& R0 :
       {Eigen::Matrix3d(Eigen::Matrix3d::Identity()), Eigen::Matrix3d(RotY(-0.3)),
        Eigen::Matrix3d(RotZ(0.7) * RotX(-1.1) * RotY(2.0))}) {
    Rig rig;
    rig.cameras.resize(1);
    rig.cameras[0].has_extrinsics = true;
    rig.cameras[0].R = R0;
    const auto in_old = [&](const Eigen::Matrix3d& R, int axis) -> Eigen::Vector3d {
      return R0 * R.row(axis).transpose();
    };
    const Eigen::Matrix3d yaw = ApplyPerturbation(rig, "1.yaw=5").cameras[0].R;
    EXPECT_NEAR((in_old(yaw, 2) - Eigen::Vector3d(s, 0, c)).norm(), 0, 1e-14);
    EXPECT_NEAR((in_old(yaw, 1) - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-14);  // about y
    const Eigen::Matrix3d yaw_neg = ApplyPerturbation(rig, "1.yaw=-5").cameras[0].R;
    EXPECT_NEAR((in_old(yaw_neg, 2) - Eigen::Vector3d(-s, 0, c)).norm(), 0, 1e-14);
    const Eigen::Matrix3d pitch = ApplyPerturbation(rig, "1.pitch=5").cameras[0].R;
    EXPECT_NEAR((in_old(pitch, 2) - Eigen::Vector3d(0, -s, c)).norm(), 0, 1e-14);
    EXPECT_NEAR((in_old(pitch, 0) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-14);  // about x
    const Eigen::Matrix3d roll = ApplyPerturbation(rig, "1.roll=5").cameras[0].R;
    EXPECT_NEAR((in_old(roll, 0) - Eigen::Vector3d(c, s, 0)).norm(), 0, 1e-14);
    EXPECT_NEAR((in_old(roll, 2) - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-14);  // about z
    // R' = Rot_axis(a)^T R (perturb.h's convention), with Rot_axis written out by hand.
    Eigen::Matrix3d rot_y, rot_x, rot_z;
    rot_y << c, 0, s, 0, 1, 0, -s, 0, c;
    rot_x << 1, 0, 0, 0, c, -s, 0, s, c;
    rot_z << c, -s, 0, s, c, 0, 0, 0, 1;
    EXPECT_NEAR((yaw - rot_y.transpose() * R0).norm(), 0, 1e-14);
    EXPECT_NEAR((pitch - rot_x.transpose() * R0).norm(), 0, 1e-14);
    EXPECT_NEAR((roll - rot_z.transpose() * R0).norm(), 0, 1e-14);
  }
}

// x, y, z move the optical centre along the camera's own axes (rows of R); f scales both
// focal lengths (and the skew) and leaves the principal point.
TEST(Perturb, TranslationAlongOwnAxesAndFocalFactor) {
  Rig rig;
  rig.cameras.resize(1);
  Camera& cam = rig.cameras[0];
  cam.has_extrinsics = cam.has_intrinsics = true;
  cam.R = RotZ(std::numbers::pi / 2);  // image x axis = -y of W, image y axis = +x of W
  cam.c = Eigen::Vector3d(1, 2, 3);
  cam.K << 800, 2, 320, 0, 900, 240, 0, 0, 1;
  EXPECT_NEAR((ApplyPerturbation(rig, "1.x=0.1").cameras[0].c - Eigen::Vector3d(1, 1.9, 3)).norm(),
              0, 1e-15);
  EXPECT_NEAR((ApplyPerturbation(rig, "1.y=0.1").cameras[0].c - Eigen::Vector3d(1.1, 2, 3)).norm(),
              0, 1e-15);
  EXPECT_NEAR((ApplyPerturbation(rig, "1.z=-0.5").cameras[0].c - Eigen::Vector3d(1, 2, 2.5)).norm(),
              0, 1e-15);
  Eigen::Matrix3d k;
  k << 808, 2.02, 320, 0, 909, 240, 0, 0, 1;
  EXPECT_NEAR((ApplyPerturbation(rig, "1.f=1.01").cameras[0].K - k).norm(), 0, 1e-12);
  EXPECT_THROW(ApplyPerturbation(rig, "1.f=0"), InputError);
  EXPECT_THROW(ApplyPerturbation(rig, "1.shear=1"), InputError);
}

}  // namespace
}  // namespace vergence::geometry
