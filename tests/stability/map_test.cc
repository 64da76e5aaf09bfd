#include "vergence/stability/map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/geometry/camera.h"
#include "vergence/geometry/perturb.h"
#include "vergence/geometry/stereo.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/stability/criteria.h"
#include "vergence/util/error.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The planar problem as a 3-D rig: cameras at (-L/2, 0, 0) and (L/2, 0, 0), rotated
// about y by theta (toward +x for theta > 0).
using testing::PlanarRig;

TEST(RigMap, YZeroSliceEqualsPlanarMap) {
  const GridAxis x{-3, 3, 121}, y{0, 0, 1}, z{0.05, 6, 120};
  for (double a : {-15.0, 8.0, 15.0}) {
    PlanarProblem p;
    p.truth = {2.0, a * kDeg, -a * kDeg};
    p.estimate = {2.0, 0, 0};
    const StabilityMap planar = PlanarMap(p, x, z);
    const geometry::Rig truth = PlanarRig(2.0, a * kDeg, -a * kDeg);
    const geometry::Rig est = PlanarRig(2.0, 0, 0);
    const StabilityMap slice = RigMap(truth, est, control::Reduction::kDrop4, x, y, z);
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
  const StabilityMap a = RigMap(truth, est, control::Reduction::kDrop4, x, y, z, one);
  const StabilityMap b = RigMap(truth, est, control::Reduction::kDrop4, x, y, z, two);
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

// PointsMap at the points of a grid gives the grid map's flags and eigenvalues, for the planar
// problem and a perturbed rig, and refuses what is not a point list.
TEST(PointsMap, AgreesWithTheGridMapAtItsPoints) {
  for (bool planar : {true, false}) {
    SCOPED_TRACE(planar);
    MapProblem p;
    p.planar = planar;
    p.planar_problem.truth = {2.0, 12 * kDeg, -12 * kDeg};
    p.planar_problem.estimate = {2.0, 0, 0};
    p.estimate = PlanarRig(0.3, 9 * kDeg, -9 * kDeg);
    p.truth = geometry::ApplyPerturbation(p.estimate, "inward=25,2.pitch=2,2.x=0.01");
    p.x = planar ? GridAxis{-3, 3, 25} : GridAxis{-1.5, 1.5, 9};
    p.y = planar ? GridAxis{0, 0, 1} : GridAxis{-0.2, 0.2, 5};
    p.z = planar ? GridAxis{0.05, 6, 24} : GridAxis{0.1, 3, 7};
    MapOptions o;
    o.eigenvalues = true;
    const StabilityMap grid = ComputeMap(p, o);
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k < p.z.n; ++k) {
      for (int j = 0; j < p.y.n; ++j) {
        for (int i = 0; i < p.x.n; ++i) pts.emplace_back(p.x.Value(i), p.y.Value(j), p.z.Value(k));
      }
    }
    const StabilityMap at = PointsMap(p, pts, o);
    ASSERT_EQ(at.Points(), grid.Points());
    EXPECT_EQ(at.valid, grid.valid);
    EXPECT_EQ(at.stable, grid.stable);
    EXPECT_EQ(at.reason, grid.reason);
    EXPECT_EQ(at.visible, grid.visible);
    EXPECT_EQ(at.visibility, grid.visibility);
    EXPECT_GT(at.StablePoints(), 0);
    EXPECT_LT(at.StablePoints(), at.Points());
    ASSERT_EQ(at.eig.size(), grid.eig.size());
    for (size_t i = 0; i < at.eig.size(); ++i) {
      if (!grid.valid[i / at.dim]) continue;
      EXPECT_NEAR(std::abs(at.eig[i] - grid.eig[i]), 0, 1e-9 * (1 + std::abs(grid.eig[i]))) << i;
    }
  }
  MapProblem planar;
  planar.planar_problem.truth = planar.planar_problem.estimate = {2.0, 0, 0};
  testing::ExpectInputError([&] { PointsMap(planar, {}); }, "at least one point");
  testing::ExpectInputError([&] { PointsMap(planar, {Eigen::Vector3d(0, 0.1, 2)}); }, "y = 0");
  testing::ExpectInputError([&] { PointsMap(planar, {Eigen::Vector3d(0, 0, NAN)}); }, "not finite");
}

// Visibility: the map's vectorised test against geometry::IsVisible at every grid point of a
// volume that reaches outside both images and behind the cameras, with and without a margin.
TEST(RigMap, VisibleMatchesADirectCountWithAndWithoutMargin) {
  const geometry::Rig rig = testing::PaperRig();  // 640 x 480, k1 = -0.05, cameras at x = 0.9
  const geometry::Rig truth = geometry::ApplyPerturbation(rig, "1.yaw=2,2.pitch=1");
  // x from behind the cameras (x > 0.9) to beyond the target; y, z wide enough to leave both
  // images at the near end.
  const GridAxis x{-0.6, 1.2, 37}, y{-0.4, 0.4, 21}, z{-0.3, 0.3, 13};
  int64_t previous = -1;
  for (double margin : {0.0, 40.0, 150.0}) {
    SCOPED_TRACE(margin);
    MapOptions o;
    o.image_margin_px = margin;
    const StabilityMap m = RigMap(truth, rig, control::Reduction::kDrop4, x, y, z, o);
    ASSERT_EQ(m.visibility, VisibilityTest::kImage);
    ASSERT_EQ(m.visible.size(), static_cast<size_t>(m.Points()));
    int64_t visible = 0, behind = 0, outside = 0, differ = 0;
    for (int64_t i = 0; i < m.Points(); ++i) {
      double px, py, pz;
      m.Position(i, &px, &py, &pz);
      const Eigen::Vector3d r(px, py, pz);
      const bool want = geometry::IsVisible(truth.cameras[0], r, margin) &&
                        geometry::IsVisible(truth.cameras[1], r, margin);
      differ += m.visible[i] != want;
      visible += want;
      const bool in_front =
          truth.cameras[0].PointInCam(r).z() > 0 && truth.cameras[1].PointInCam(r).z() > 0;
      behind += !in_front;
      outside += in_front && !want;
      // Behind a camera: never visible, and invalid for that reason.
      if (!in_front) {
        EXPECT_EQ(m.visible[i], 0);
        EXPECT_EQ(m.reason[i], static_cast<uint8_t>(PointStatus::kBehindCamera));
      }
      EXPECT_EQ(m.valid[i] == 1, m.reason[i] == 0);
    }
    EXPECT_EQ(differ, 0);
    EXPECT_EQ(m.VisiblePoints(), visible);
    // Not vacuous: points behind, points in front but outside an image, and visible ones.
    EXPECT_GT(behind, 0);
    EXPECT_GT(outside, 0);
    EXPECT_GT(visible, 100);
    // A larger margin sees strictly fewer points.
    if (previous >= 0) {
      EXPECT_LT(visible, previous);
    }
    previous = visible;
    // Valid and stable points the cameras cannot see: the reason for the new column.
    EXPECT_GT(m.StablePoints(), m.VisibleAnd(m.stable));
  }
  MapOptions too_wide;
  too_wide.image_margin_px = 240;  // half of 480
  testing::ExpectInputError(
      [&] { RigMap(truth, rig, control::Reduction::kDrop4, x, y, z, too_wide); },
      "leaves nothing of camera left's 640 x 480 px image");
  too_wide.image_margin_px = -1;
  testing::ExpectInputError(
      [&] { RigMap(truth, rig, control::Reduction::kDrop4, x, y, z, too_wide); }, ">= 0");
}

// The margin's meaning with round numbers: f = 100 px, principal point (100, 100), a
// 200 x 200 image; a point at normalised x = 0.5 has u = 150, 50 px from the right edge.
TEST(PointsMap, ImageMarginCountsPixelsFromTheEdge) {
  MapProblem p;
  p.planar = false;
  p.estimate = PlanarRig(0.2, 0, 0);
  for (geometry::Camera& cam : p.estimate.cameras) {
    cam.K << 100, 0, 100, 0, 100, 100, 0, 0, 1;
    cam.width = cam.height = 200;
    cam.has_intrinsics = true;
  }
  p.truth = p.estimate;
  // Camera 2 at x = 0.1: (0.6, 0, 1) is at u = 150 there and u = 170 in camera 1.
  const std::vector<Eigen::Vector3d> pts = {{0.6, 0, 1}};
  for (const auto& [margin, seen] : {std::pair{0.0, 1}, {29.0, 1}, {31.0, 0}, {60.0, 0}}) {
    MapOptions o;
    o.image_margin_px = margin;
    const StabilityMap m = PointsMap(p, pts, o);
    EXPECT_EQ(m.visible[0], seen) << margin;
    EXPECT_EQ(geometry::IsVisible(p.truth.cameras[0], pts[0], margin), seen == 1) << margin;
  }
}

TEST(RigMap, WithoutImageSizeVisibleMeansInFrontOfBothCameras) {
  const geometry::Rig rig = PlanarRig(0.3, 9 * kDeg, -9 * kDeg);  // no intrinsics, no size
  const GridAxis x{-2, 2, 41}, y{0, 0, 1}, z{-1, 3, 41};
  MapOptions o;
  o.image_margin_px = 50;  // no image: the margin cannot apply
  const StabilityMap m = RigMap(rig, rig, control::Reduction::kDrop4, x, y, z, o);
  EXPECT_EQ(m.visibility, VisibilityTest::kInFront);
  int64_t in_front = 0;
  for (int64_t i = 0; i < m.Points(); ++i) {
    double px, py, pz;
    m.Position(i, &px, &py, &pz);
    const Eigen::Vector3d r(px, py, pz);
    const bool want = rig.cameras[0].PointInCam(r).z() > 0 && rig.cameras[1].PointInCam(r).z() > 0;
    in_front += want;
    EXPECT_EQ(m.visible[i], want) << px << " " << pz;
  }
  EXPECT_GT(in_front, 0);
  EXPECT_LT(in_front, m.Points());
  // The planar problem: the same test.
  PlanarProblem p;
  p.truth = p.estimate = {2.0, 10 * kDeg, -10 * kDeg};
  const StabilityMap planar = PlanarMap(p, x, z);
  EXPECT_EQ(planar.visibility, VisibilityTest::kInFront);
  for (int64_t i = 0; i < planar.Points(); ++i) {
    EXPECT_EQ(planar.visible[i] == 0,
              planar.reason[i] == static_cast<uint8_t>(PointStatus::kBehindCamera));
    EXPECT_EQ(planar.valid[i] == 1, planar.reason[i] == 0);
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

namespace vergence::stability {
namespace {

// The vectorised drop-row kernel against the Eigen reference ComputeClosedLoop +
// StableScaled3, with extrinsic and intrinsic (focal) errors.
TEST(RigMap, KernelMatchesReferenceForEveryDroppedRow) {
  geometry::Rig est = PlanarRig(0.3, 9 * kDeg, -9 * kDeg);
  est.cameras[1].c.y() = 0.05;  // a little vertical baseline so no row choice is degenerate
  for (auto& c : est.cameras) {
    c.K << 960, 0, 320, 0, 960, 240, 0, 0, 1;
    c.has_intrinsics = true;
  }
  const geometry::Rig truth =
      geometry::ApplyPerturbation(est, "inward=8,1.roll=2,2.pitch=-3,2.z=0.02,2.f=1.03");
  // z from behind the cameras (z < 0: invalid, reason behind_camera) to 4 m.
  const GridAxis x{-0.8, 0.8, 41}, y{-0.3, 0.3, 13}, z{-0.5, 4.0, 19};
  const auto tv = geometry::MakeViews(truth, est);
  const auto ev = geometry::MakeViews(est);
  for (control::Reduction p : {control::Reduction::kDrop1, control::Reduction::kDrop2,
                               control::Reduction::kDrop3, control::Reduction::kDrop4}) {
    const StabilityMap m = RigMap(truth, est, p, x, y, z);
    int64_t stable = 0, mismatches = 0, reason_mismatches = 0, invalid = 0;
    for (int64_t i = 0; i < m.Points(); ++i) {
      double px, py, pz;
      m.Position(i, &px, &py, &pz);
      ClosedLoop cl;
      PointStatus status;
      const bool ok = ComputeClosedLoop(tv, ev, p, Eigen::Vector3d(px, py, pz), &cl, &status);
      const bool st = ok && StableScaled3(cl.N, cl.d);
      mismatches += (ok != (m.valid[i] == 1)) || (st != (m.stable[i] == 1));
      reason_mismatches += m.reason[i] != static_cast<uint8_t>(status);
      stable += st;
      invalid += !ok;
    }
    EXPECT_EQ(mismatches, 0) << control::ToString(p);
    EXPECT_EQ(reason_mismatches, 0) << control::ToString(p);
    EXPECT_GT(invalid, 0) << control::ToString(p);  // the reasons are put to the test
    EXPECT_GT(stable, m.Points() / 10) << control::ToString(p);
    EXPECT_LT(stable, m.Points()) << control::ToString(p);
  }
}

// The counts the stability pass takes row by row (StabilityMap::tally, what the summary
// reports) equal a plain count of the flags it wrote, for every kind of map: planar with and
// without visibility and with the sampled test, rig drop4 with an image margin, the Eigen path
// (position), on one and two threads.
TEST(MapTally, EqualsACountOfTheFlags) {
  const auto expect_counts = [](const StabilityMap& m, const std::string& what) {
    SCOPED_TRACE(what);
    ASSERT_TRUE(m.tally.has_value());
    const MapTally& t = *m.tally;
    const auto count = [](const std::vector<uint8_t>& v, uint8_t value) {
      return static_cast<int64_t>(std::count(v.begin(), v.end(), value));
    };
    for (int k = 0; k < control::kPointStatusCount; ++k) {
      EXPECT_EQ(t.reasons[k], count(m.reason, static_cast<uint8_t>(k))) << k;
    }
    EXPECT_EQ(t.Valid(), count(m.valid, 1));
    EXPECT_EQ(t.stable, count(m.stable, 1));
    int64_t visible = 0, valid_visible = 0, stable_visible = 0;
    for (size_t i = 0; i < m.visible.size(); ++i) {
      visible += m.visible[i];
      valid_visible += m.visible[i] && m.valid[i];
      stable_visible += m.visible[i] && m.stable[i];
    }
    EXPECT_EQ(t.visible, visible);
    EXPECT_EQ(t.valid_visible, valid_visible);
    EXPECT_EQ(t.stable_visible, stable_visible);
    // Not vacuous: valid, stable, invalid and (with visibility) unseen points.
    EXPECT_GT(t.stable, 0);
    EXPECT_LT(t.stable, t.Valid());
    EXPECT_LT(t.Valid(), m.Points());
    if (m.HasVisibility()) EXPECT_LT(t.visible, m.Points());
  };
  PlanarProblem planar;
  planar.truth = {2.0, 15 * kDeg, -15 * kDeg};
  planar.estimate = {1.8, 1 * kDeg, 0};
  const GridAxis px{-4, 4, 161}, pz{-1, 6, 150};
  SampledOptions loop;
  loop.period = 0.063;
  loop.delay = 1;
  const geometry::Rig est = testing::PaperRig();
  const geometry::Rig truth = geometry::ApplyPerturbation(est, "left.yaw=2,right.pitch=-1");
  const GridAxis rx{-0.6, 1.2, 37}, ry{-0.4, 0.4, 21}, rz{-0.3, 0.3, 13};
  for (int threads : {1, 2}) {
    MapOptions o;
    o.threads = threads;
    const std::string on = " on " + std::to_string(threads) + " threads";
    expect_counts(PlanarMap(planar, px, pz, o), "planar" + on);
    MapOptions sampled = o;
    sampled.sampled_stability = &loop;
    expect_counts(PlanarMap(planar, px, pz, sampled), "planar, sampled" + on);
    MapOptions hidden = o;
    hidden.visibility = false;
    expect_counts(PlanarMap(planar, px, pz, hidden), "planar without visibility" + on);
    MapOptions margin = o;
    margin.image_margin_px = 40;
    expect_counts(RigMap(truth, est, control::Reduction::kDrop4, rx, ry, rz, margin),
                  "rig drop4" + on);
    expect_counts(RigMap(truth, est, control::Reduction::kPosition, rx, ry, rz, o),
                  "rig position" + on);
  }
}

}  // namespace
}  // namespace vergence::stability

namespace vergence::stability {
namespace {

// A grid whose map cannot fit in memory is refused before anything is allocated, saying
// how much it would need (not a std::bad_alloc half-way through).
TEST(RigMap, GridLargerThanMemoryIsRefusedWithTheSizeItNeeds) {
  const GridAxis huge{-1, 1, 200000}, one{0, 0, 1};
  PlanarProblem p;
  p.truth = {2.0, 0, 0};
  p.estimate = {2.0, 0, 0};
  testing::ExpectInputError([&] { PlanarMap(p, huge, huge); },
                            "a grid of 200000 x 1 x 200000 points needs about 2.5 TB of memory");
  const geometry::Rig rig = PlanarRig(2.0, 0, 0);
  testing::ExpectInputError([&] { RigMap(rig, rig, control::Reduction::kDrop4, huge, huge, one); },
                            "N in MIN:MAX:N");
  // A large grid that fits is not refused (the check is not a fixed limit).
  EXPECT_NO_THROW(PlanarMap(p, GridAxis{-1, 1, 2000}, GridAxis{0.5, 3, 1000}));
}

}  // namespace
}  // namespace vergence::stability
