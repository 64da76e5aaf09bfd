#include "vergence/imaging/scene.h"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "vergence/util/error.h"

namespace vergence::imaging {

std::array<Eigen::Vector3d, 4> Disk::FrontCorners() const {
  return {corner0, corner0 + edge_u, corner0 + edge_u + edge_v, corner0 + edge_v};
}

Eigen::Vector3d Disk::Normal() const { return edge_u.cross(edge_v).normalized(); }

std::array<Eigen::Vector3d, 8> Disk::Vertices() const {
  const std::array<Eigen::Vector3d, 4> f = FrontCorners();
  const Eigen::Vector3d back = -thickness_m * Normal();
  return {f[0], f[1], f[2], f[3], f[0] + back, f[1] + back, f[2] + back, f[3] + back};
}

void Disk::Check() const {
  Require(corner0.allFinite() && edge_u.allFinite() && edge_v.allFinite(),
          "disk corner and edges must be finite", "", 0, "disk");
  Require(edge_u.cross(edge_v).norm() > 1e-6 * edge_u.norm() * edge_v.norm() && edge_u.norm() > 0 &&
              edge_v.norm() > 0,
          "disk edges must be non-zero and not parallel", "", 0, "disk.edge_u/edge_v");
  Require(std::isfinite(thickness_m) && thickness_m >= 0, "expected a thickness >= 0", "", 0,
          "disk.thickness_m");
  Require(reflectance >= 0 && reflectance <= 1, "expected a reflectance in 0..1", "", 0,
          "disk.reflectance");
}

void Scene::Check() const {
  Require(background >= 0 && background <= 1, "expected a background radiance in 0..1", "", 0,
          "scene.background");
  for (const Disk& d : disks) d.Check();
}

std::optional<Corner> ProjectCorner(const geometry::Camera& cam, const Disk& disk, int index) {
  Require(index >= 0 && index < 4, "expected a corner index 0..3, got " + std::to_string(index), "",
          0, "index");
  const std::array<Eigen::Vector3d, 4> f = disk.FrontCorners();
  const Eigen::Vector3d& p = f[index];
  const auto uv = geometry::ProjectPixel(cam, p);
  if (!uv) return std::nullopt;
  // Tangents of the projected edges by a short forward difference (1/1000 of the edge).
  constexpr double kStep = 1e-3;
  auto tangent = [&](const Eigen::Vector3d& towards) -> std::optional<Eigen::Vector2d> {
    const auto q = geometry::ProjectPixel(cam, p + kStep * (towards - p));
    if (!q || (*q - *uv).norm() == 0) return std::nullopt;
    return (*q - *uv).normalized();
  };
  const auto a = tangent(f[(index + 1) % 4]), b = tangent(f[(index + 3) % 4]);
  if (!a || !b) return std::nullopt;
  return Corner{*uv, *a, *b};
}

}  // namespace vergence::imaging
