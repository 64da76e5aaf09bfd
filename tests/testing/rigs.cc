#include "rigs.h"

#include <numbers>

#include "vergence/geometry/camera.h"
#include "vergence/io/rig_json.h"

namespace vergence::testing {
namespace {

// One camera of RandomRig / RandomViews (index 0: left, 1: right); six draws.
geometry::Camera RandomCamera(std::mt19937* rng, int i) {
  std::uniform_real_distribution<double> u(-1, 1);
  geometry::Camera cam;
  cam.name = i == 0 ? "left" : "right";
  cam.c = Eigen::Vector3d((i == 0 ? -0.15 : 0.15) + 0.02 * u(*rng), 0.02 * u(*rng), 0.02 * u(*rng));
  cam.R = geometry::RotZ(0.05 * u(*rng)) * geometry::RotX(0.05 * u(*rng)) *
          geometry::RotY((i == 0 ? -1 : 1) * 0.16 + 0.05 * u(*rng));
  cam.has_extrinsics = true;
  return cam;
}

}  // namespace

std::string SourcePath(const std::string& rel) {
  return std::string(VERGENCE_SOURCE_DIR) + "/" + rel;
}

geometry::Rig PaperRig() { return io::ReadVergenceRig(SourcePath("data/rigs/paper.json")).rig; }

geometry::Rig PlanarRig(double L, double theta_left, double theta_right) {
  geometry::Rig rig;
  for (int i = 0; i < 2; ++i) {
    geometry::Camera c;
    c.name = i == 0 ? "left" : "right";
    c.c = Eigen::Vector3d((i == 0 ? -0.5 : 0.5) * L, 0, 0);
    c.R = geometry::RotY(-(i == 0 ? theta_left : theta_right));
    c.has_extrinsics = true;
    rig.cameras.push_back(c);
  }
  return rig;
}

geometry::Rig PaperLikeRig() {
  constexpr double kDeg = std::numbers::pi / 180;
  return PlanarRig(0.3, 9.46 * kDeg, -9.46 * kDeg);
}

geometry::Rig RandomRig(std::mt19937* rng) {
  geometry::Rig rig;
  for (int i = 0; i < 2; ++i) rig.cameras.push_back(RandomCamera(rng, i));
  return rig;
}

geometry::StereoViews<double> RandomViews(std::mt19937* rng, bool skew_rows) {
  std::uniform_real_distribution<double> u(-1, 1);
  geometry::StereoViews<double> v;
  for (int i = 0; i < 2; ++i) {
    const geometry::Camera cam = RandomCamera(rng, i);
    v[i].P = cam.R;
    v[i].c = cam.c;
    if (skew_rows) {
      Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
      k(0, 0) = 1 + 0.05 * u(*rng);
      k(1, 1) = 1 + 0.05 * u(*rng);
      k(0, 2) = 0.01 * u(*rng);
      k(1, 2) = 0.01 * u(*rng);
      v[i].P = k * cam.R;
    }
  }
  return v;
}

Eigen::Vector3d RandomPoint(std::mt19937* rng, double half) {
  std::uniform_real_distribution<double> u(-1, 1);
  return Eigen::Vector3d(half * u(*rng), half * u(*rng), 0.9 + half * u(*rng));
}

}  // namespace vergence::testing
