#include "vergence/geometry/camera.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>

#include "vergence/geometry/distortion.h"

namespace vergence::geometry {

std::optional<Eigen::Vector2d> ProjectNormalized(const Camera& cam, const Eigen::Vector3d& r) {
  const Eigen::Vector3d p = cam.PointInCam(r);
  if (!(p.z() > 0)) return std::nullopt;
  return Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
}

Eigen::Vector2d Distort(const std::vector<double>& d, const Eigen::Vector2d& xy) {
  if (d.empty()) return xy;
  std::array<double, 8> d8{};  // the coefficients a shorter model leaves out are zero
  std::copy_n(d.begin(), std::min(d.size(), d8.size()), d8.begin());
  const Distortion<double> out = Distort(d8, xy.x(), xy.y());
  return {out.xd, out.yd};
}

Eigen::Vector2d Undistort(const std::vector<double>& d, const Eigen::Vector2d& xy_d) {
  if (d.empty()) return xy_d;
  Eigen::Vector2d xy = xy_d;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d err = Distort(d, xy) - xy_d;
    xy -= err;
    if (err.norm() < 1e-14) break;
  }
  return xy;
}

Eigen::Vector2d NormalizedToPixel(const Camera& cam, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d d = Distort(cam.distortion, xy);
  const Eigen::Vector3d uv = cam.K * Eigen::Vector3d(d.x(), d.y(), 1.0);
  return {uv.x() / uv.z(), uv.y() / uv.z()};
}

Eigen::Vector2d PixelToNormalized(const Camera& cam, const Eigen::Vector2d& uv) {
  const Eigen::Vector3d xy = cam.K.inverse() * Eigen::Vector3d(uv.x(), uv.y(), 1.0);
  return Undistort(cam.distortion, Eigen::Vector2d(xy.x() / xy.z(), xy.y() / xy.z()));
}

std::optional<Eigen::Vector2d> ProjectPixel(const Camera& cam, const Eigen::Vector3d& r) {
  const auto xy = ProjectNormalized(cam, r);
  if (!xy) return std::nullopt;
  return NormalizedToPixel(cam, *xy);
}

bool IsVisible(const Camera& cam, const Eigen::Vector3d& r, double m) {
  const auto uv = ProjectPixel(cam, r);
  if (!uv) return false;
  if (cam.width <= 0 || cam.height <= 0) return true;
  return uv->x() >= m && uv->y() >= m && uv->x() <= cam.width - m && uv->y() <= cam.height - m;
}

Eigen::Matrix3d RotX(double a) {
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return m;
}
Eigen::Matrix3d RotY(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return m;
}
Eigen::Matrix3d RotZ(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}

}  // namespace vergence::geometry
