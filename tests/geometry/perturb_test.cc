#include "vergence/geometry/perturb.h"

#include <gtest/gtest.h>

#include "vergence/util/error.h"

namespace vergence::geometry {
namespace {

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
  EXPECT_THROW(ApplyPerturbation(rig, ""), InputError);
  EXPECT_THROW(ApplyPerturbation(rig, "yaw"), InputError);
}

}  // namespace
}  // namespace vergence::geometry
