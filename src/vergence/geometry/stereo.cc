#include "vergence/geometry/stereo.h"

#include <Eigen/LU>

#include "vergence/util/error.h"

namespace vergence::geometry {

StereoViews<double> MakeViews(const Rig& rig, const Rig& normalising) {
  Require(rig.cameras.size() == 2 && normalising.cameras.size() == 2,
          "stereo analysis needs exactly two cameras");
  StereoViews<double> v;
  for (int i = 0; i < 2; ++i) {
    const Camera& cam = rig.cameras[i];
    const Eigen::Matrix3d k_map = normalising.cameras[i].K.inverse() * cam.K;
    v[i].P = k_map * cam.R;
    v[i].c = cam.c;
  }
  return v;
}

}  // namespace vergence::geometry
