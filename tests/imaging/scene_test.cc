// Disks and their corners: geometry of the box, checks, and corner projection with edge
// directions against hand-computed pixels.
#include "vergence/imaging/scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/input_error.h"

namespace vergence::imaging {
namespace {

using testing::ExpectInputError;

// A camera at (0, 0, -1) looking along +z (R = I), f = 100 px, principal point (0, 0).
geometry::Camera Camera() {
  geometry::Camera cam;
  cam.K << 100, 0, 0, 0, 100, 0, 0, 0, 1;
  cam.c = Eigen::Vector3d(0, 0, -1);
  cam.has_intrinsics = cam.has_extrinsics = true;
  return cam;
}

TEST(Scene, DefaultDiskFacesPlusXWithItsCornersInOrder) {
  Disk d;  // 94 mm x 90 mm in the plane x = 0, 2.5 mm thick
  d.corner0 = Eigen::Vector3d(0, -0.047, -0.045);
  EXPECT_NEAR((d.Normal() - Eigen::Vector3d::UnitX()).norm(), 0, 1e-15);
  const auto f = d.FrontCorners();
  EXPECT_EQ(f[0], Eigen::Vector3d(0, -0.047, -0.045));
  EXPECT_NEAR((f[1] - Eigen::Vector3d(0, 0.047, -0.045)).norm(), 0, 1e-15);
  EXPECT_NEAR((f[2] - Eigen::Vector3d(0, 0.047, 0.045)).norm(), 0, 1e-15);
  EXPECT_NEAR((f[3] - Eigen::Vector3d(0, -0.047, 0.045)).norm(), 0, 1e-15);
  const auto v = d.Vertices();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(v[i], f[i]);
    EXPECT_NEAR((v[i + 4] - (f[i] - Eigen::Vector3d(0.0025, 0, 0))).norm(), 0, 1e-15);
  }
  EXPECT_NO_THROW(d.Check());
}

TEST(Scene, NormalFollowsTheRightHandRule) {
  Disk d;
  d.edge_u = Eigen::Vector3d(0, 0, 0.2);  // swapping the edges turns the face around
  d.edge_v = Eigen::Vector3d(0, 0.1, 0);
  EXPECT_NEAR((d.Normal() - Eigen::Vector3d(-1, 0, 0)).norm(), 0, 1e-15);
  d.edge_u = Eigen::Vector3d(0.3, 0, 0);
  d.edge_v = Eigen::Vector3d(0.3, 0.3, 0);  // not perpendicular: still unit
  EXPECT_NEAR((d.Normal() - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-15);
}

TEST(Scene, ChecksNameTheField) {
  Disk d;
  d.edge_v = 2 * d.edge_u;
  ExpectInputError([&] { d.Check(); }, "disk.edge_u/edge_v");
  d = Disk{};
  d.edge_u.setZero();
  ExpectInputError([&] { d.Check(); }, "not parallel");
  d = Disk{};
  d.thickness_m = -0.001;
  ExpectInputError([&] { d.Check(); }, "disk.thickness_m");
  d = Disk{};
  d.reflectance = 1.2;
  ExpectInputError([&] { d.Check(); }, "disk.reflectance");
  d = Disk{};
  d.corner0.x() = std::nan("");
  ExpectInputError([&] { d.Check(); }, "finite");
  Scene s;
  s.background = -0.1;
  ExpectInputError([&] { s.Check(); }, "scene.background");
  s.background = 0.5;
  s.disks = {Disk{}, d};
  ExpectInputError([&] { s.Check(); }, "finite");  // every disk is checked
}

// A 0.1 m square in the plane z = 0, 1 m in front of the camera: 10 px per side, axes
// along the image axes.
TEST(Scene, CornerPixelsAndEdgeDirectionsOfAFrontoParallelSquare) {
  Disk d;
  d.corner0 = Eigen::Vector3d(0, 0, 0);
  d.edge_u = Eigen::Vector3d(0.1, 0, 0);
  d.edge_v = Eigen::Vector3d(0, 0.1, 0);
  const geometry::Camera cam = Camera();
  const Eigen::Vector2d uv[4] = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  // dir_a towards the next corner, dir_b towards the previous one.
  const Eigen::Vector2d a[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  const Eigen::Vector2d b[4] = {{0, 1}, {-1, 0}, {0, -1}, {1, 0}};
  for (int i = 0; i < 4; ++i) {
    const auto c = ProjectCorner(cam, d, i);
    ASSERT_TRUE(c.has_value()) << i;
    EXPECT_NEAR((c->uv - uv[i]).norm(), 0, 1e-12) << i;
    EXPECT_NEAR((c->dir_a - a[i]).norm(), 0, 1e-9) << i;
    EXPECT_NEAR((c->dir_b - b[i]).norm(), 0, 1e-9) << i;
  }
  ExpectInputError([&] { ProjectCorner(cam, d, 4); }, "expected a corner index 0..3, got 4");
  ExpectInputError([&] { ProjectCorner(cam, d, -1); }, "got -1");
}

// Without distortion, straight edges project to straight lines: the edge directions are
// the unit chords between the projected corners, also for a square seen obliquely.
TEST(Scene, EdgeDirectionsAreTheProjectedChordsWithoutDistortion) {
  Disk d;
  d.corner0 = Eigen::Vector3d(-0.05, 0.02, 0.1);
  d.edge_u = Eigen::Vector3d(0.1, 0.01, 0.08);
  d.edge_v = Eigen::Vector3d(-0.02, 0.09, 0.05);
  geometry::Camera cam = Camera();
  cam.K << 800, 0, 320, 0, 800, 240, 0, 0, 1;
  const auto f = d.FrontCorners();
  for (int i = 0; i < 4; ++i) {
    const auto c = ProjectCorner(cam, d, i);
    ASSERT_TRUE(c.has_value());
    const Eigen::Vector2d p = *geometry::ProjectPixel(cam, f[i]);
    const Eigen::Vector2d next = *geometry::ProjectPixel(cam, f[(i + 1) % 4]);
    const Eigen::Vector2d prev = *geometry::ProjectPixel(cam, f[(i + 3) % 4]);
    EXPECT_NEAR((c->uv - p).norm(), 0, 1e-12);
    EXPECT_NEAR((c->dir_a - (next - p).normalized()).norm(), 0, 1e-9) << i;
    EXPECT_NEAR((c->dir_b - (prev - p).normalized()).norm(), 0, 1e-9) << i;
  }
}

TEST(Scene, NoCornerBehindTheCamera) {
  Disk d;
  d.corner0 = Eigen::Vector3d(0, 0, -2);  // the camera is at z = -1 looking along +z
  d.edge_u = Eigen::Vector3d(0.1, 0, 0);
  d.edge_v = Eigen::Vector3d(0, 0.1, 0);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(ProjectCorner(Camera(), d, i).has_value()) << i;
}

}  // namespace
}  // namespace vergence::imaging
