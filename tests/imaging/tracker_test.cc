#include "vergence/imaging/tracker.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <string>

#include "testing/rigs.h"
#include "vergence/util/error.h"

namespace vergence::imaging {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

using testing::PaperRig;

// A disk centred at `centre`, facing the cameras (+x), turned in its plane by `spin` and
// tilted by `yaw` (about z) and `pitch` (about y).
Disk MakeDisk(const Eigen::Vector3d& centre, double spin, double yaw, double pitch,
              double thickness_m) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Disk d;
  d.edge_u = R * Eigen::Vector3d(0, 0.094, 0);
  d.edge_v = R * Eigen::Vector3d(0, 0, 0.090);
  d.corner0 = centre - 0.5 * (d.edge_u + d.edge_v);
  d.thickness_m = thickness_m;
  return d;
}

// Centred within 5 mm of the origin, any spin, tilted up to `max_tilt` about z and y.
Disk RandomDisk(std::mt19937& rng, double thickness_m, double max_tilt) {
  std::uniform_real_distribution<double> shift(-0.005, 0.005), spin(0, 2 * std::numbers::pi),
      tilt(-max_tilt, max_tilt);
  // One draw a statement: a call's arguments are evaluated in an unspecified order.
  const Eigen::Vector3d centre{0, shift(rng), shift(rng)};
  const double spin_angle = spin(rng), yaw = tilt(rng), pitch = tilt(rng);
  return MakeDisk(centre, spin_angle, yaw, pitch, thickness_m);
}

Eigen::Vector2d Perp(const Eigen::Vector2d& d) { return {-d.y(), d.x()}; }

Eigen::Vector2d Intersect(const Eigen::Vector2d& p, const Eigen::Vector2d& dp,
                          const Eigen::Vector2d& q, const Eigen::Vector2d& dq) {
  const double lambda =
      ((q - p).x() * dq.y() - (q - p).y() * dq.x()) / (dp.x() * dq.y() - dp.y() * dq.x());
  return p + lambda * dp;
}

// Where the silhouette's two long edges at front corner i meet: for each edge, the outer (farther
// from the face centre) of the projected front and back edge lines. Independent of the renderer.
Eigen::Vector2d SilhouetteCorner(const geometry::Camera& cam, const Disk& disk, int i) {
  const auto v = disk.Vertices();
  auto px = [&](int k) { return *geometry::ProjectPixel(cam, v[k]); };
  const Eigen::Vector2d centre = *geometry::ProjectPixel(cam, 0.5 * (v[0] + v[2]));
  auto outer = [&](int j, Eigen::Vector2d* point, Eigen::Vector2d* dir) {
    Eigen::Vector2d n = Perp(px(j) - px(i));
    if (n.dot(centre - px(i)) < 0) n = -n;
    const int k = n.dot(px(i + 4) - centre) < n.dot(px(i) - centre) ? 4 : 0;  // back is outer
    *point = px(i + k);
    *dir = (px(j + k) - px(i + k)).normalized();
  };
  Eigen::Vector2d pa, da, pb, db;
  outer((i + 1) % 4, &pa, &da);
  outer((i + 3) % 4, &pb, &db);
  return Intersect(pa, da, pb, db);
}

Corner Perturbed(const Corner& c, std::mt19937& rng, double shift_px, double turn_rad) {
  std::uniform_real_distribution<double> s(-shift_px, shift_px), t(-turn_rad, turn_rad);
  const Eigen::Rotation2Dd ra(t(rng)), rb(t(rng));
  return Corner{c.uv + Eigen::Vector2d{s(rng), s(rng)}, ra * c.dir_a, rb * c.dir_b};
}

struct ErrorStats {
  double max_px = 0, sum_sq = 0, max_bias_px = 0;
  int n = 0, lost = 0;
  double rms() const { return std::sqrt(sum_sq / std::max(n, 1)); }
};

// Every front corner of `trials` random disks in both cameras, tracked for one frame from a
// prediction up to 2 px and 4 deg off. Error against the silhouette corner (= the front corner
// when the disk has no thickness); bias = silhouette corner - front corner.
ErrorStats TrackRandomCorners(const Imaging& im, double thickness_m, double max_tilt, int trials,
                              uint32_t seed) {
  const geometry::Rig rig = PaperRig();
  std::mt19937 rng(seed);
  ErrorStats stats;
  for (int trial = 0; trial < trials; ++trial) {
    Scene scene;
    scene.disks.push_back(RandomDisk(rng, thickness_m, max_tilt));
    for (const geometry::Camera& cam : rig.cameras) {
      const Frame frame(cam, scene, im, 1000 + trial);
      for (int i = 0; i < 4; ++i) {
        const Corner exact = *ProjectCorner(cam, scene.disks[0], i);
        const Eigen::Vector2d truth = SilhouetteCorner(cam, scene.disks[0], i);
        CornerTracker tracker;
        tracker.Init(Perturbed(exact, rng, 2.0, 4 * kDeg));
        if (!tracker.Update(frame)) {
          ++stats.lost;
          continue;
        }
        const double e = (tracker.corner().uv - truth).norm();
        stats.max_px = std::max(stats.max_px, e);
        stats.sum_sq += e * e;
        stats.max_bias_px = std::max(stats.max_bias_px, (truth - exact.uv).norm());
        ++stats.n;
        EXPECT_GT(tracker.corner().dir_a.dot(exact.dir_a), std::cos(2 * kDeg));
        EXPECT_GT(tracker.corner().dir_b.dot(exact.dir_b), std::cos(2 * kDeg));
      }
    }
  }
  return stats;
}

Imaging NoNoise() {
  Imaging im;
  im.noise_sigma_dn = 0;
  return im;
}

TEST(CornerTracker, SubPixelAccurateWithoutNoise) {
  const ErrorStats s = TrackRandomCorners(NoNoise(), 0.0, 15 * kDeg, 60, 1);
  std::cout << "noise off, thickness 0: " << s.n << " corners, max error " << s.max_px
            << " px, rms " << s.rms() << " px\n";
  // Measured: max 0.060 px, rms 0.011 px (exact-area rendering, area edge estimator). The
  // bounds leave ~1.7x margin; a 0.05 px systematic shift fails the rms bound.
  EXPECT_EQ(s.lost, 0);
  EXPECT_LT(s.max_px, 0.1);
  EXPECT_LT(s.rms(), 0.025);
}

TEST(CornerTracker, SubPixelAccurateWithSensorNoise) {
  const ErrorStats s = TrackRandomCorners(Imaging{}, 0.0, 15 * kDeg, 60, 2);
  std::cout << "noise 1.5 DN, thickness 0: " << s.n << " corners, max error " << s.max_px
            << " px, rms " << s.rms() << " px\n";
  // Measured: max 0.095 px, rms 0.030 px over 480 corners; the max is ~3.2 rms, the bound 5 rms.
  EXPECT_EQ(s.lost, 0);
  EXPECT_LT(s.max_px, 0.15);
  EXPECT_LT(s.rms(), 0.05);
}

// The silhouette of a 2.5 mm box is not its front face: where a side face shows, the tracked
// corner sits on the silhouette, off the front corner by the parallax of the back edge. Disks
// facing the cameras as in the paper (tilted: the side faces show more).
TEST(CornerTracker, ThickDiskIsTrackedOnItsSilhouette) {
  const ErrorStats s = TrackRandomCorners(NoNoise(), 0.0025, 0.0, 60, 3);
  std::cout << "noise off, thickness 2.5 mm, facing: " << s.n
            << " corners, max error vs silhouette " << s.max_px
            << " px, max silhouette - front corner " << s.max_bias_px << " px\n";
  EXPECT_EQ(s.lost, 0);
  EXPECT_LT(s.max_px, 0.1);        // measured 0.050 px
  EXPECT_GT(s.max_bias_px, 0.15);  // the bias exists (0.32 px measured) ...
  EXPECT_LT(s.max_bias_px, 0.5);   // ... and is the size the geometry predicts
  const ErrorStats tilted = TrackRandomCorners(NoNoise(), 0.0025, 15 * kDeg, 30, 4);
  std::cout << "noise off, thickness 2.5 mm, tilted <= 15 deg: max error vs silhouette "
            << tilted.max_px << " px, max silhouette - front corner " << tilted.max_bias_px
            << " px\n";
  EXPECT_EQ(tilted.lost, 0);
  EXPECT_LT(tilted.max_px, 0.1);  // measured 0.031 px, while the bias reaches 1.0 px
}

// A disk translated every frame so that corner 0 moves `step_px` along (sign) edge u or edge v:
// the other edge moves across itself by step_px.
struct Motion {
  geometry::Camera cam;
  Disk start;
  Eigen::Vector3d step_m;
  Disk At(int frame) const {
    Disk d = start;
    d.corner0 += frame * step_m;
    return d;
  }
};

Motion MakeMotion(const geometry::Camera& cam, int direction, double step_px) {
  Motion m{cam, MakeDisk(Eigen::Vector3d::Zero(), 0.2, 0, 0, 0.0025), Eigen::Vector3d::Zero()};
  const Eigen::Vector3d edge = direction < 2 ? m.start.edge_u : m.start.edge_v;
  const Eigen::Vector3d dir = (direction % 2 == 0 ? 1.0 : -1.0) * edge.normalized();
  const Eigen::Vector2d p0 = *geometry::ProjectPixel(cam, m.start.corner0);
  const Eigen::Vector2d p1 = *geometry::ProjectPixel(cam, m.start.corner0 + 1e-4 * dir);
  m.step_m = dir * step_px / ((p1 - p0).norm() / 1e-4);
  return m;
}

TEST(CornerTracker, StaysLockedUpToSearchMinusTwoPixelsPerFrame) {
  const geometry::Rig rig = PaperRig();
  double max_error = 0;
  for (int search : {10, 5}) {
    TrackerOptions o;
    o.search_px = search;
    for (double step : {1.0, static_cast<double>(search - 2)}) {
      for (int direction = 0; direction < 4; ++direction) {
        const Motion m = MakeMotion(rig.cameras[0], direction, step);
        CornerTracker tracker(o);
        tracker.Init(*ProjectCorner(m.cam, m.At(0), 0));
        for (int k = 1; k <= 12; ++k) {
          const Frame frame(m.cam, Scene{0.8, {m.At(k)}}, Imaging{}, k);
          ASSERT_TRUE(tracker.Update(frame)) << "search " << search << " step " << step
                                             << " direction " << direction << " frame " << k;
          const Eigen::Vector2d truth = SilhouetteCorner(m.cam, m.At(k), 0);
          max_error = std::max(max_error, (tracker.corner().uv - truth).norm());
        }
      }
    }
  }
  std::cout << "moving corner, 1.5 DN noise: max error " << max_error << " px\n";
  EXPECT_LT(max_error, 0.15);
}

TEST(CornerTracker, LosesBeyondSearchPlusThreeAndAcquireCornerFindsItAgain) {
  const geometry::Rig rig = PaperRig();
  for (int search : {10, 5}) {
    TrackerOptions o;
    o.search_px = search;
    for (double step : {search + 3.0, search + 10.0}) {
      for (int direction = 0; direction < 4; ++direction) {
        SCOPED_TRACE("search " + std::to_string(search) + " step " + std::to_string(step) +
                     " direction " + std::to_string(direction));
        const Motion m = MakeMotion(rig.cameras[1], direction, step);
        const Corner start = *ProjectCorner(m.cam, m.At(0), 0);
        CornerTracker tracker(o);
        tracker.Init(start);
        const Frame frame(m.cam, Scene{0.8, {m.At(1)}}, Imaging{}, 9);
        EXPECT_FALSE(tracker.Update(frame));
        EXPECT_TRUE(tracker.lost());
        EXPECT_EQ(tracker.corner().uv, start.uv);  // keeps the last good value
        const cv::Rect window(static_cast<int>(start.uv.x()) - 40,
                              static_cast<int>(start.uv.y()) - 40, 80, 80);
        const auto found = AcquireCorner(frame, window, tracker.corner(), o);
        ASSERT_TRUE(found);
        EXPECT_LT((found->uv - SilhouetteCorner(m.cam, m.At(1), 0)).norm(), 0.2);
        EXPECT_FALSE(tracker.Update(frame));  // lost stays lost until Init
        tracker.Init(*found);
        EXPECT_TRUE(tracker.Update(Frame(m.cam, Scene{0.8, {m.At(1)}}, Imaging{}, 10)));
      }
    }
  }
}

TEST(AcquireCorner, PicksTheMatchingCornerNearestTheExpectation) {
  const geometry::Camera cam = PaperRig().cameras[0];
  const Disk a = MakeDisk(Eigen::Vector3d(0, -0.06, 0), 0.1, 0, 0, 0.0025);
  const Disk b = MakeDisk(Eigen::Vector3d(0, 0.06, 0.02), 0.1, 0, 0, 0.0025);
  const Frame frame(cam, Scene{0.8, {a, b}}, Imaging{}, 3);
  const TrackerOptions o;
  const Corner ca = *ProjectCorner(cam, a, 1), cb = *ProjectCorner(cam, b, 0);
  // A window with corner 1 of disk a and corner 0 of disk b: their edge directions differ.
  const cv::Rect window =
      cv::Rect(cv::Point(static_cast<int>(std::min(ca.uv.x(), cb.uv.x())) - 30,
                         static_cast<int>(std::min(ca.uv.y(), cb.uv.y())) - 30),
               cv::Point(static_cast<int>(std::max(ca.uv.x(), cb.uv.x())) + 30,
                         static_cast<int>(std::max(ca.uv.y(), cb.uv.y())) + 30));
  const std::pair<const Disk*, int> wanted[] = {{&a, 1}, {&b, 0}};
  for (const auto& [disk, index] : wanted) {
    // Expected position half-way between the two: the directions decide.
    const Corner want = *ProjectCorner(cam, *disk, index);
    Corner expected = want;
    expected.uv = 0.5 * (ca.uv + cb.uv);
    const auto found = AcquireCorner(frame, window, expected, o);
    ASSERT_TRUE(found);
    EXPECT_LT((found->uv - SilhouetteCorner(cam, *disk, index)).norm(), 0.2);
    EXPECT_GT(found->dir_a.dot(want.dir_a), std::cos(2 * kDeg));
  }
  // Directions turned by 90 deg match no corner in a window around corner 0 of disk b only.
  const cv::Rect around_b(static_cast<int>(cb.uv.x()) - 30, static_cast<int>(cb.uv.y()) - 30, 60,
                          60);
  Corner turned = cb;
  turned.dir_a = Perp(cb.dir_a);
  turned.dir_b = Perp(cb.dir_b);
  EXPECT_FALSE(AcquireCorner(frame, around_b, turned, o));
  EXPECT_TRUE(AcquireCorner(frame, around_b, cb, o));
  // Nothing but background.
  EXPECT_FALSE(AcquireCorner(frame, cv::Rect(5, 5, 60, 60), cb, o));
  EXPECT_FALSE(AcquireCorner(frame, cv::Rect(-100, -100, 50, 50), cb, o));
}

TEST(CornerTracker, OutsideTheImageIsLostNotAnError) {
  const geometry::Camera cam = PaperRig().cameras[0];
  const Frame frame(cam, Scene{0.8, {MakeDisk(Eigen::Vector3d::Zero(), 0, 0, 0, 0.0025)}},
                    Imaging{}, 1);
  CornerTracker tracker;
  EXPECT_TRUE(tracker.lost());  // not initialised
  EXPECT_FALSE(tracker.Update(frame));
  tracker.Init(
      Corner{Eigen::Vector2d(-60, -60), Eigen::Vector2d::UnitX(), Eigen::Vector2d::UnitY()});
  EXPECT_FALSE(tracker.Update(frame));
  EXPECT_TRUE(tracker.lost());
}

TEST(TrackerOptions, ChecksItsInputs) {
  auto bad = [](auto change) {
    TrackerOptions o;
    change(o);
    EXPECT_THROW(o.Check(), InputError);
    EXPECT_THROW(CornerTracker{o}, InputError);
  };
  bad([](TrackerOptions& o) { o.segment_px = 2; });
  bad([](TrackerOptions& o) { o.search_px = 0; });
  bad([](TrackerOptions& o) { o.min_contrast_dn = -1; });
  bad([](TrackerOptions& o) { o.min_contrast_dn = std::nan(""); });
  bad([](TrackerOptions& o) { o.min_edge_points = 1; });
  bad([](TrackerOptions& o) { o.min_edge_points = 21; });
  EXPECT_NO_THROW(TrackerOptions{}.Check());
  CornerTracker tracker;
  EXPECT_THROW(
      tracker.Init(Corner{Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 0), Eigen::Vector2d(-2, 0)}),
      InputError);
  EXPECT_THROW(
      tracker.Init(Corner{Eigen::Vector2d(NAN, 1), Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)}),
      InputError);
  EXPECT_THROW(
      tracker.Init(Corner{Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero(), Eigen::Vector2d(0, 1)}),
      InputError);
}

}  // namespace
}  // namespace vergence::imaging
