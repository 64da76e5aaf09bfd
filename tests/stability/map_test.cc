#include "vergence/stability/map.h"

#include <gtest/gtest.h>

#include "vergence/geometry/camera.h"
#include "vergence/geometry/perturb.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The planar problem as a 3-D rig: cameras at (-L/2, 0, 0) and (L/2, 0, 0), rotated
// about y by theta (toward +x for theta > 0).
geometry::Rig PlanarRig(double L, double th1, double th2) {
  geometry::Rig rig;
  for (int i = 0; i < 2; ++i) {
    geometry::Camera c;
    c.name = i == 0 ? "left" : "right";
    c.c = Eigen::Vector3d((i == 0 ? -0.5 : 0.5) * L, 0, 0);
    c.R = geometry::RotY(-(i == 0 ? th1 : th2));
    c.has_extrinsics = true;
    rig.cameras.push_back(c);
  }
  return rig;
}

TEST(RigMap, YZeroSliceEqualsPlanarMap) {
  const GridAxis x{-3, 3, 121}, y{0, 0, 1}, z{0.05, 6, 120};
  for (double a : {-15.0, 8.0, 15.0}) {
    PlanarProblem p;
    p.truth = {2.0, a * kDeg, -a * kDeg};
    p.estimate = {2.0, 0, 0};
    const StabilityMap planar = PlanarMap(p, x, z);
    const geometry::Rig truth = PlanarRig(2.0, a * kDeg, -a * kDeg);
    const geometry::Rig est = PlanarRig(2.0, 0, 0);
    const StabilityMap slice = RigMap(truth, est, control::Projection::kDrop4, x, y, z);
    ASSERT_EQ(slice.Points(), planar.Points());
    int64_t differ = 0;
    for (int64_t i = 0; i < planar.Points(); ++i) differ += slice.stable[i] != planar.stable[i];
    EXPECT_EQ(differ, 0) << "alpha " << a;
    EXPECT_GT(planar.StablePoints(), 100);
  }
}

TEST(RigMap, PerturbInwardMatchesPlanarRotation) {
  const geometry::Rig est = PlanarRig(2.0, 0, 0);
  const geometry::Rig truth = geometry::ApplyPerturbation(est, "inward=12");
  const geometry::Rig direct = PlanarRig(2.0, 12 * kDeg, -12 * kDeg);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT((truth.cameras[i].R - direct.cameras[i].R).norm(), 1e-12);
  }
}

TEST(RigMap, ThreadCountDoesNotChangeResult) {
  const geometry::Rig est = PlanarRig(0.3, 9 * kDeg, -9 * kDeg);
  const geometry::Rig truth = geometry::ApplyPerturbation(est, "1.yaw=3,2.pitch=2,2.x=0.01");
  const GridAxis x{-0.3, 0.3, 31}, y{-0.2, 0.2, 21}, z{0.5, 1.5, 17};
  MapOptions one, two;
  one.threads = 1;
  two.threads = 2;
  two.eigenvalues = true;
  const StabilityMap a = RigMap(truth, est, control::Projection::kDrop4, x, y, z, one);
  const StabilityMap b = RigMap(truth, est, control::Projection::kDrop4, x, y, z, two);
  EXPECT_EQ(a.stable, b.stable);
  EXPECT_EQ(a.valid, b.valid);
  ASSERT_EQ(b.eig.size(), static_cast<size_t>(b.Points() * 3));
  // Stability from the closed form agrees with the eigenvalues written out.
  for (int64_t i = 0; i < b.Points(); ++i) {
    if (!b.valid[i]) continue;
    const double m = b.MinRealEigenvalue(i);
    if (std::abs(m) > 1e-9) EXPECT_EQ(b.stable[i] == 1, m > 0) << i;
  }
}

TEST(RigMap, IndexOrderIsXFastestThenYThenZ) {
  StabilityMap m;
  m.x = {0, 1, 2};
  m.y = {10, 11, 2};
  m.z = {20, 22, 3};
  double x, y, z;
  m.Position(m.Index(1, 0, 2), &x, &y, &z);
  EXPECT_EQ(x, 1);
  EXPECT_EQ(y, 10);
  EXPECT_EQ(z, 22);
  EXPECT_EQ(m.Index(1, 1, 1), 1 + 2 * (1 + 2 * 1));
}

}  // namespace
}  // namespace vergence::stability
