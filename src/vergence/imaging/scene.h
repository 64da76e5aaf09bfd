// The paper's scene: 3.5-inch floppy disks (dark plastic boxes, 94 mm x 90 mm x 2.5 mm) in
// front of a bright background, and the exact pixel projection of their corners.
//
// A disk is a box in W (metres). Its front face is the parallelogram
//   corner0, corner0 + edge_u, corner0 + edge_u + edge_v, corner0 + edge_v   (front corners 0..3)
// and the box is extruded by `thickness_m` behind it, along -n with n = (edge_u x edge_v) / |.|;
// the front face is the one that faces +n (towards the cameras for the default disk, which
// lies in the plane x = 0 with n = +x). Radiances are 0..1 (Lambertian, no shading): the
// renderer (render.h) turns them into 8-bit values per camera.
//
// Pixel convention (OpenCV's): pixel (i, j) covers [i - 0.5, i + 0.5] x [j - 0.5, j + 0.5],
// its centre is at (i, j); geometry::ProjectPixel returns coordinates in that frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "vergence/geometry/camera.h"

namespace vergence::imaging {

struct Disk {
  Eigen::Vector3d corner0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d edge_u = Eigen::Vector3d(0, 0.094, 0), edge_v = Eigen::Vector3d(0, 0, 0.090);
  double thickness_m = 0.0025;  // extruded behind the front face, along -n
  double reflectance = 0.12;    // radiance of the disk, 0..1

  // Front corners in the order of the file comment.
  std::array<Eigen::Vector3d, 4> FrontCorners() const;
  // Front 4 then back 4 (back corner i = front corner i - thickness_m n).
  std::array<Eigen::Vector3d, 8> Vertices() const;
  // The unit front-face normal n.
  Eigen::Vector3d Normal() const;
  // Throws InputError for non-finite values, degenerate (parallel or zero) edges, a negative
  // thickness or a reflectance outside 0..1.
  void Check() const;
};

struct Scene {
  double background = 0.8;  // radiance of everything that is not a disk, 0..1
  std::vector<Disk> disks;
  void Check() const;  // throws InputError (see Disk::Check)
};

// A corner in pixels and the unit image directions along its two edges, pointing away from the
// corner; the dark disk lies inside the wedge between them.
struct Corner {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero(), dir_a = Eigen::Vector2d::UnitX(),
                  dir_b = Eigen::Vector2d::UnitY();
};

// Pixel projection of front corner `index` (0..3) of `disk` with its two edge directions:
// dir_a towards front corner index + 1, dir_b towards front corner index + 3 (mod 4), each the
// tangent of the (distorted) projected edge at the corner. nullopt when the corner is behind
// the camera. Throws InputError for an index outside 0..3.
std::optional<Corner> ProjectCorner(const geometry::Camera& cam, const Disk& disk, int index);

}  // namespace vergence::imaging
