// Certified maps (stability/certify.h) against independent references: the float kernels at
// points (a zero-width box must never prove the opposite of what the kernel computes), the
// paper's analytic circle and lines over whole proved boxes (corners and dense samples), the
// sampled coefficient test, and a dense sampled map 100x finer on rigs.
#include "vergence/stability/certify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <random>

#include "testing/rigs.h"
#include "vergence/control/point_status.h"
#include "vergence/geometry/perturb.h"
#include "vergence/sim/validate.h"
#include "vergence/stability/map.h"
#include "vergence/stability/margin.h"
#include "vergence/stability/planar.h"
#include "vergence/stability/sampled_kernel.h"
#include "vergence/util/error.h"
#include "vergence/util/units.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = util::kDegToRad;
// Points this close to the analytic boundary (in units of the baseline) are not used to
// judge a proof: AnalyticStable itself is rounded there.
constexpr double kBoundaryRounding = 1e-9;

MapProblem PlanarProblemOf(double alpha_deg, double baseline = 2.0) {
  MapProblem p;
  p.planar = true;
  p.planar_problem.truth = {baseline, alpha_deg * kDeg, -alpha_deg * kDeg};
  p.planar_problem.estimate = {baseline, 0, 0};
  return p;
}

// Whether (x, y, z) lies behind, in the focal plane of or at the centre of a true camera (where
// M is undefined: the point cannot be measured), from the problem's own poses, not the kernels.
bool BehindATrueCamera(const MapProblem& p, double x, double y, double z) {
  if (p.planar) {
    const PlanarFrames t = MakePlanarFrames(p.planar_problem.truth);
    for (int i = 0; i < 2; ++i) {
      if ((x - t.cx[i]) * t.bx[i] + z * t.bz[i] <= 0) return true;
    }
    return false;
  }
  for (const geometry::Camera& cam : p.truth.cameras) {
    if (cam.PointInCam({x, y, z}).z() <= 0) return true;
  }
  return false;
}

// Where a dense sample lies and the kernel's reason there, for failure messages.
std::string SampleText(const StabilityMap& m, int64_t i, double x, double y, double z) {
  return std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(z) + " (" +
         control::ToString(static_cast<control::PointStatus>(m.reason[i])) + ")";
}

TEST(CellBounds, TileTheAxisAroundEachSample) {
  const GridAxis a{-3, 3, 7};
  for (int i = 0; i < a.n; ++i) {
    const Interval c = CellBounds(a, i);
    EXPECT_LT(c.lo, a.Value(i));
    EXPECT_GT(c.hi, a.Value(i));
    EXPECT_NEAR(c.Width(), a.Step(), 1e-12);
    if (i > 0) {
      EXPECT_EQ(c.lo, CellBounds(a, i - 1).hi);  // no gap, no overlap
    }
  }
  EXPECT_DOUBLE_EQ(CellBounds(a, 0).lo, -3.5);
  const Interval fixed = CellBounds(GridAxis{0.25, 0.25, 1}, 0);
  EXPECT_EQ(fixed.lo, 0.25);
  EXPECT_EQ(fixed.hi, 0.25);
}

// At a point the proof must agree with the float kernel wherever the kernel is valid and
// proves anything, and it must prove almost every valid point (the reformulation without
// divisions is the same M).
TEST(Certifier, PlanarPointsAgreeWithTheFloatKernel) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> angle(-20, 20), px(-3, 3), pz(0.05, 6);
  int64_t proved = 0, valid = 0;
  for (int trial = 0; trial < 40; ++trial) {
    MapProblem p;
    p.planar = true;
    p.planar_problem.truth = {2.0, angle(rng) * kDeg, angle(rng) * kDeg};
    p.planar_problem.estimate = {1.0 + 0.5 * trial / 40.0, 0.3 * angle(rng) * kDeg,
                                 0.3 * angle(rng) * kDeg};
    const Certifier c(p, {});
    const PlanarFrames t = MakePlanarFrames(p.planar_problem.truth);
    const PlanarFrames e = MakePlanarFrames(p.planar_problem.estimate);
    for (int k = 0; k < 500; ++k) {
      const double x = px(rng), z = pz(rng);
      uint8_t reason, ok, stable;
      PlanarRowKernel(t, e, x, 0, 1, z, &reason, &ok, &stable);
      const CellLabel l = c.Box(x, 0.0, z);
      if (!ok) {  // a proof of either verdict proves M defined
        EXPECT_TRUE(l == CellLabel::kUndecided || l == CellLabel::kInvalid) << x << " " << z;
        continue;
      }
      ++valid;
      EXPECT_NE(l, CellLabel::kInvalid);
      if (l == CellLabel::kProvedStable) {
        EXPECT_TRUE(stable) << trial << " " << x << " " << z;
      }
      if (l == CellLabel::kProvedUnstable) {
        EXPECT_FALSE(stable) << trial << " " << x << " " << z;
      }
      proved += l == CellLabel::kProvedStable || l == CellLabel::kProvedUnstable;
    }
  }
  EXPECT_GT(proved, 0.99 * valid);
}

TEST(Certifier, RigPointsAgreeWithTheFloatKernelForEveryDroppedRow) {
  std::mt19937 rng(23);
  int64_t proved = 0, valid = 0, stable_seen = 0, unstable_seen = 0;
  for (int drop = 0; drop < 4; ++drop) {
    for (int trial = 0; trial < 6; ++trial) {
      MapProblem p;
      p.planar = false;
      p.estimate = testing::PaperRig();
      std::uniform_real_distribution<double> inward(-12, 12);
      p.truth = geometry::ApplyPerturbation(
          p.estimate, "inward=" + std::to_string(inward(rng)) +
                          ",left.pitch=" + std::to_string(0.3 * inward(rng)) + ",right.x=0.01");
      p.projection = static_cast<control::Reduction>(drop);
      const Certifier c(p, {});
      std::vector<Eigen::Vector3d> pts;
      std::uniform_real_distribution<double> u(-0.4, 0.4);
      for (int k = 0; k < 200; ++k) pts.push_back({u(rng), u(rng), u(rng)});
      MapOptions mo;
      mo.threads = 1;
      mo.visibility = false;
      const StabilityMap m = PointsMap(p, pts, mo);
      for (size_t k = 0; k < pts.size(); ++k) {
        const CellLabel l = c.Box(pts[k].x(), pts[k].y(), pts[k].z());
        if (!m.valid[k]) {  // a proof of either verdict proves M defined
          EXPECT_TRUE(l == CellLabel::kUndecided || l == CellLabel::kInvalid) << drop << " " << k;
          continue;
        }
        EXPECT_NE(l, CellLabel::kInvalid) << drop << " " << k;
        ++valid;
        if (l == CellLabel::kProvedStable) {
          EXPECT_TRUE(m.stable[k]) << drop << " " << k;
        }
        if (l == CellLabel::kProvedUnstable) {
          EXPECT_FALSE(m.stable[k]) << drop << " " << k;
        }
        proved += l == CellLabel::kProvedStable || l == CellLabel::kProvedUnstable;
        stable_seen += m.stable[k];
        unstable_seen += !m.stable[k];
      }
    }
  }
  EXPECT_GT(proved, 0.99 * valid);
  EXPECT_GT(stable_seen, 100);  // both outcomes are exercised
  EXPECT_GT(unstable_seen, 100);
}

// Random boxes of every size: each proved box lies on the side of the analytic bound that its
// label says, at its corners and on a dense sample.
TEST(Certifier, ProvedPlanarBoxesLieOnTheirSideOfTheAnalyticBound) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> px(-3, 3), pz(0.05, 6), logw(-4, 0);
  for (double alpha : {-20.0, -15.0, -10.0, -5.0, 5.0, 10.0, 15.0, 20.0}) {
    const MapProblem p = PlanarProblemOf(alpha);
    const Certifier c(p, {});
    int proved_stable = 0, proved_outside = 0;
    for (int k = 0; k < 3000; ++k) {
      const double x = px(rng), z = pz(rng), w = std::pow(10.0, logw(rng));
      const Interval bx(x, x + w), bz(z, z + w);
      const CellLabel l = c.Box(bx, 0.0, bz);
      // Outward, the region below a line is behind that camera: proved invalid, not unstable.
      proved_outside += l == CellLabel::kInvalid;
      if (l == CellLabel::kUndecided) continue;
      if (l != CellLabel::kInvalid)
        (l == CellLabel::kProvedStable ? proved_stable : proved_outside)++;
      constexpr int kDense = 9;
      for (int i = 0; i < kDense; ++i) {
        for (int j = 0; j < kDense; ++j) {
          const double sx = bx.lo + bx.Width() * i / (kDense - 1);
          const double sz = bz.lo + bz.Width() * j / (kDense - 1);
          if (l == CellLabel::kInvalid) {
            ASSERT_TRUE(BehindATrueCamera(p, sx, 0, sz))
                << "alpha " << alpha << " invalid box x " << bx.lo << ".." << bx.hi << " z "
                << bz.lo << ".." << bz.hi << " holds " << sx << "," << sz;
            continue;
          }
          if (DistanceToAnalyticBoundary(2.0, alpha * kDeg, sx, sz) < kBoundaryRounding) continue;
          ASSERT_EQ(AnalyticStable(2.0, alpha * kDeg, sx, sz), l == CellLabel::kProvedStable)
              << "alpha " << alpha << " box x " << bx.lo << ".." << bx.hi << " z " << bz.lo << ".."
              << bz.hi;
        }
      }
    }
    EXPECT_GT(proved_stable, 100) << alpha;
    EXPECT_GT(proved_outside, 20) << alpha;
  }
}

// The map: every proved cell (with subdivision) on its side of the bound, the measures add
// up, and the undecided area shrinks as the minimum cell shrinks.
TEST(CertifyMap, PlanarLabelsMatchTheAnalyticBoundAndTheBandShrinks) {
  const GridAxis x{-3, 3, 61}, z{0.05, 6, 60};
  for (double alpha : {-15.0, 10.0, 15.0}) {
    MapProblem p = PlanarProblemOf(alpha);
    p.x = x;
    p.z = z;
    double previous = std::numeric_limits<double>::infinity();
    for (double min_cell : {0.0, 0.05, 0.0125, 0.003}) {
      CertifyOptions o;
      o.min_cell = min_cell;
      o.threads = 1;
      const CertifiedMap m = CertifyMap(p, o);
      double sum = 0;
      for (double v : m.measure) sum += v;
      EXPECT_NEAR(sum, m.total_measure, 1e-9 * m.total_measure);
      EXPECT_NEAR(m.total_measure, (x.max - x.min + x.Step()) * (z.max - z.min + z.Step()), 1e-9);
      const double undecided = m.measure[static_cast<int>(CellLabel::kUndecided)];
      EXPECT_LT(undecided, previous) << alpha << " " << min_cell;
      previous = undecided;
      for (int iz = 0; iz < z.n; ++iz) {
        for (int ix = 0; ix < x.n; ++ix) {
          const auto l = static_cast<CellLabel>(m.label[iz * x.n + ix]);
          if (l != CellLabel::kProvedStable && l != CellLabel::kProvedUnstable) continue;
          const Interval bx = CellBounds(x, ix), bz = CellBounds(z, iz);
          for (int i = 0; i <= 6; ++i) {
            for (int j = 0; j <= 6; ++j) {
              const double sx = bx.lo + bx.Width() * i / 6, sz = bz.lo + bz.Width() * j / 6;
              if (DistanceToAnalyticBoundary(2.0, alpha * kDeg, sx, sz) < kBoundaryRounding) {
                continue;
              }
              ASSERT_EQ(AnalyticStable(2.0, alpha * kDeg, sx, sz), l == CellLabel::kProvedStable)
                  << alpha << " cell " << ix << "," << iz;
            }
          }
        }
      }
      if (min_cell == 0.003) {
        // What is left undecided hugs the boundary: a band a few minimum cells wide (times
        // the boundary's length in the box, < 40 L), plus the cells at the cameras.
        EXPECT_LT(undecided, 0.05 * m.total_measure) << alpha;
      }
    }
  }
}

TEST(CertifyMap, SampledPointsAgreeWithTheCoefficientTest) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> px(-2, 2), pz(0.2, 5);
  for (int delay : {0, 1, 2}) {
    MapProblem p = PlanarProblemOf(8.0);
    CertifyOptions o;
    o.sampled = true;
    o.sampled_options.period = 0.063;
    o.sampled_options.gain = 6.0;
    o.sampled_options.delay = delay;
    const Certifier c(p, o);
    const PlanarFrames t = MakePlanarFrames(p.planar_problem.truth);
    const PlanarFrames e = MakePlanarFrames(p.planar_problem.estimate);
    int proved = 0, stable = 0, unstable = 0, valid = 0;
    for (int k = 0; k < 3000; ++k) {
      const double x = px(rng), z = pz(rng);
      double n[4], d;
      if (!PlanarClosedLoop(t, e, x, z, n, &d)) continue;
      ++valid;
      const double tr = (n[0] + n[3]) / d, det = (n[0] * n[3] - n[1] * n[2]) / (d * d);
      const bool flag = SampledStableInvariants(2, tr, det, 0, 0.063 * 6.0, delay);
      const CellLabel l = c.Box(x, 0.0, z);
      if (l == CellLabel::kProvedStable) {
        EXPECT_TRUE(flag) << x << " " << z;
        ++stable;
      }
      if (l == CellLabel::kProvedUnstable) {
        EXPECT_FALSE(flag) << x << " " << z;
        ++unstable;
      }
      proved += l != CellLabel::kUndecided;
    }
    EXPECT_GT(proved, 0.98 * valid) << delay;
    EXPECT_GT(stable, 100) << delay;
    EXPECT_GT(unstable, 100) << delay;
  }
}

TEST(Certifier, DegenerateBoxesAreNeverProved) {
  const MapProblem p = PlanarProblemOf(10.0);
  const Certifier c(p, {});
  // A box around a camera centre (depth 0 there).
  EXPECT_EQ(c.Box(Interval(-1.01, -0.99), 0.0, Interval(-0.01, 0.01)), CellLabel::kUndecided);
  // A box across the analytic circle, where r̂ runs off to infinity (δ = 0 inside).
  const double zc = 1.0 / std::tan(20 * kDeg), rad = 1.0 / std::sin(20 * kDeg);
  EXPECT_EQ(c.Box(Interval(-0.01, 0.01), 0.0, Interval(zc + rad - 0.01, zc + rad + 0.01)),
            CellLabel::kUndecided);
  // Entirely behind both cameras: invalid, proved.
  EXPECT_EQ(c.Box(Interval(-0.5, 0.5), 0.0, Interval(-2.0, -1.0)), CellLabel::kInvalid);
  // The whole plane is never proved anything but undecided.
  EXPECT_EQ(c.Box(Interval::Entire(), 0.0, Interval::Entire()), CellLabel::kUndecided);
}

TEST(CertifyMap, RefusesReductionsItCannotBound) {
  MapProblem p;
  p.planar = false;
  p.estimate = p.truth = testing::PaperRig();
  p.projection = control::Reduction::kFull;
  std::string why;
  EXPECT_FALSE(CanCertify(p, &why));
  EXPECT_NE(why.find("drop1..drop4"), std::string::npos);
  CertifyOptions bad;
  bad.min_cell = -1;
  EXPECT_THROW(bad.Check(), InputError);
}

// The grid cell of coordinate v along an axis (the cell whose closed box holds it).
int CellOf(const GridAxis& a, double v) {
  if (a.n == 1) return 0;
  const int i = static_cast<int>(std::floor((v - CellBounds(a, 0).lo) / a.Step()));
  return std::clamp(i, 0, a.n - 1);
}

// The grid cell holding the point (x, y, z), in the map's order.
int64_t CellAt(const GridAxis& ax, const GridAxis& ay, const GridAxis& az, double x, double y,
               double z) {
  return (static_cast<int64_t>(CellOf(az, z)) * ay.n + CellOf(ay, y)) * ax.n + CellOf(ax, x);
}

// The axis's cells' extent sampled `fine` times as densely (an axis of one sample unchanged).
GridAxis Finer(const GridAxis& a, int fine) {
  if (a.n == 1) return a;
  return GridAxis{CellBounds(a, 0).lo, CellBounds(a, a.n - 1).hi, a.n * fine};
}

// Every sample of a dense map inside a decided cell agrees with the proof: a plane 100x
// finer along each axis and a volume 10x finer along each (1000 samples a cell). A proved
// cell proves M defined at every point of it, so a sample the float kernel calls invalid
// there is a failure as much as one of the other verdict; a cell proved invalid holds no
// sample in front of both true cameras (checked on the rig's poses) nor one where the
// kernel finds M defined. The last case reaches behind the cameras (x > 0.9 m) so that
// invalid cells are exercised.
TEST(CertifyMap, RigProofsHoldOnADenseSampledMap) {
  struct Case {
    const char* perturb;
    control::Reduction projection;
    GridAxis x, y, z;
    int fine;
    bool reaches_behind;
  };
  // The paper rig's image x axes lie along its baseline: dropping an x row (drop1, drop3)
  // keeps two vertical coordinates whose planes both hold the baseline, a triangulation
  // that is singular everywhere, so the rows dropped here are vertical ones.
  const std::vector<Case> cases = {
      {"inward=8",
       control::Reduction::kDrop4,
       {-0.5, 0.6, 12},
       {-0.4, 0.4, 9},
       {0, 0, 1},
       100,
       false},
      {"inward=8,left.pitch=2",
       control::Reduction::kDrop2,
       {-0.5, 0.6, 12},
       {-0.4, 0.4, 9},
       {0, 0, 1},
       100,
       false},
      {"inward=8,right.x=0.02",
       control::Reduction::kDrop4,
       {-0.4, 0.4, 12},
       {-0.3, 0.3, 10},
       {-0.2, 0.2, 6},
       10,
       false},
      {"inward=8",
       control::Reduction::kDrop4,
       {-0.5, 1.6, 22},
       {-0.4, 0.4, 9},
       {0, 0, 1},
       40,
       true},
  };
  for (const Case& c : cases) {
    MapProblem p;
    p.planar = false;
    p.estimate = testing::PaperRig();
    p.truth = geometry::ApplyPerturbation(p.estimate, c.perturb);
    p.projection = c.projection;
    p.x = c.x;
    p.y = c.y;
    p.z = c.z;
    CertifyOptions o;
    o.min_cell = c.x.Step() / (c.z.n > 1 ? 8 : 32);  // 3 halvings of a side in a volume
    o.threads = 2;
    const CertifiedMap cert = CertifyMap(p, o);
    EXPECT_GT(cert.cells[static_cast<int>(CellLabel::kProvedStable)], 0) << c.perturb;
    EXPECT_GT(cert.cells[static_cast<int>(CellLabel::kProvedUnstable)], 0) << c.perturb;
    MapOptions mo;
    mo.visibility = false;
    mo.threads = 1;
    const StabilityMap dense = RigMap(p.truth, p.estimate, p.projection, Finer(c.x, c.fine),
                                      Finer(c.y, c.fine), Finer(c.z, c.fine), mo);
    int64_t checked = 0, checked_invalid = 0;
    for (int64_t i = 0; i < dense.Points(); ++i) {
      double x, y, z;
      dense.Position(i, &x, &y, &z);
      const auto l = static_cast<CellLabel>(cert.label[CellAt(c.x, c.y, c.z, x, y, z)]);
      if (l == CellLabel::kUndecided) continue;
      ++checked;
      const auto where = [&] { return c.perturb + (" at " + SampleText(dense, i, x, y, z)); };
      if (l == CellLabel::kInvalid) {
        ++checked_invalid;
        ASSERT_TRUE(BehindATrueCamera(p, x, y, z)) << where();
        ASSERT_FALSE(dense.valid[i]) << where();
        continue;
      }
      ASSERT_TRUE(dense.valid[i]) << "invalid inside a cell proved " << ToString(l) << ": "
                                  << where();
      ASSERT_EQ(dense.stable[i] != 0, l == CellLabel::kProvedStable) << where();
    }
    EXPECT_GT(checked, dense.Points() / 2) << c.perturb;
    if (c.reaches_behind) {
      EXPECT_GT(cert.cells[static_cast<int>(CellLabel::kInvalid)], 0) << c.perturb;
      EXPECT_GT(checked_invalid, dense.Points() / 10) << c.perturb;
    }
  }
}

// Every sample of a map `fine` times finer along each axis inside a decided cell of the
// sampled certified map agrees with it: in a proved cell the kernel finds M defined and the
// eigenvalue path (ApplySampledModel: the roots of each eigenvalue's scalar loop) gives the
// cell's verdict; in an invalid cell the sample is behind a true camera and the kernel finds
// M undefined. Returns how many samples lay in proved stable, proved unstable and invalid
// cells.
std::array<int64_t, 3> ExpectSampledProofsHoldDensely(const MapProblem& p, const CertifyOptions& o,
                                                      int fine) {
  const CertifiedMap cert = CertifyMap(p, o);
  MapProblem dense_problem = p;
  dense_problem.x = Finer(p.x, fine);
  dense_problem.y = Finer(p.y, fine);
  dense_problem.z = Finer(p.z, fine);
  MapOptions mo;
  mo.eigenvalues = true;
  mo.visibility = false;
  mo.threads = 2;
  StabilityMap dense = ComputeMap(dense_problem, mo);
  ApplySampledModel(&dense, o.sampled_options, 2);
  std::array<int64_t, 3> checked{};
  for (int64_t i = 0; i < dense.Points(); ++i) {
    double x, y, z;
    dense.Position(i, &x, &y, &z);
    const int64_t cell = CellAt(p.x, p.y, p.z, x, y, z);
    const auto l = static_cast<CellLabel>(cert.label[cell]);
    if (l == CellLabel::kUndecided) continue;
    const auto where = [&] {
      return "delay " + std::to_string(o.sampled_options.delay) + " gain " +
             std::to_string(o.sampled_options.gain) + " at " + SampleText(dense, i, x, y, z) +
             " (cell " + std::to_string(cell) + ", " + ToString(l) + ")";
    };
    if (l == CellLabel::kInvalid) {
      EXPECT_TRUE(BehindATrueCamera(p, x, y, z)) << where();
      EXPECT_FALSE(dense.valid[i]) << where();
      ++checked[2];
      continue;
    }
    EXPECT_TRUE(dense.valid[i]) << "M undefined inside a proved cell: " << where();
    if (!dense.valid[i]) continue;
    const bool stable = l == CellLabel::kProvedStable;
    EXPECT_EQ(dense.disc_stable[i] != 0, stable) << where();
    ++checked[stable ? 0 : 1];
  }
  return checked;
}

// The sampled proofs near both kinds of boundary: where a root of the loop crosses the unit
// circle (the smaller disc, aλ = 1 for d = 1) and where M runs off to infinity (the
// analytic circle, μ = 0), with the proofs by the constant coefficient (|p(0)| >= 1) and by
// the circle test on the affine coefficients; samples 24 times finer along each axis than
// cells that are split down to 1/32 of the step.
TEST(CertifyMap, SampledPlanarProofsHoldOnADenseEigenvalueMap) {
  for (int delay : {0, 1, 2}) {
    for (double gain : {1.0, 6.0}) {
      MapProblem p = PlanarProblemOf(15.0);
      p.x = GridAxis{-2.4, 2.4, 25};
      p.z = GridAxis{-0.9, 4.2, 26};  // from behind the cameras (z < 0)
      CertifyOptions o;
      o.sampled = true;
      o.sampled_options.period = 0.063;
      o.sampled_options.delay = delay;
      o.sampled_options.gain = gain;
      o.min_cell = p.x.Step() / 32;
      o.threads = 2;
      const std::array<int64_t, 3> proved = ExpectSampledProofsHoldDensely(p, o, 24);
      EXPECT_GT(proved[0], 1000) << delay << " " << gain;
      EXPECT_GT(proved[1], 1000) << delay << " " << gain;
      EXPECT_GT(proved[2], 1000) << delay << " " << gain;
    }
  }
}

// Near the analytic circle M = G / μ is unbounded: boxes close to it (not touching it) are
// proved unstable by |aⁿ det G| >= |μ|ⁿ, which needs no enclosure of 1 / μ, and every point
// of them is unstable by the eigenvalues.
TEST(Certifier, SampledBoxesNearTheSingularCircleAreProvedUnstable) {
  const double alpha = 15.0;
  MapProblem p = PlanarProblemOf(alpha);
  CertifyOptions o;
  o.sampled = true;
  const Certifier c(p, o);
  // The analytic circle's top on x = 0 (eq. 21: the circle through both cameras).
  const double zc = 1.0 / std::tan(2 * alpha * kDeg), rad = 1.0 / std::sin(2 * alpha * kDeg);
  const double top = zc + rad;
  for (double gap : {1e-2, 1e-3, 1e-4}) {
    for (double side : {-1.0, 1.0}) {
      const double near = top + side * gap;
      const Interval z =
          side > 0 ? Interval(near, near + 0.5 * gap) : Interval(near - 0.5 * gap, near);
      const Interval x(-0.25 * gap, 0.25 * gap);
      EXPECT_EQ(c.Box(x, 0.0, z), CellLabel::kProvedUnstable) << gap << " " << side;
      for (int i = 0; i <= 4; ++i) {
        for (int j = 0; j <= 4; ++j) {
          std::array<std::complex<double>, 3> eig;
          int dim = 0;
          const double sx = x.lo + x.Width() * i / 4, sz = z.lo + z.Width() * j / 4;
          ASSERT_TRUE(PointEigenvalues(p, sx, 0, sz, &eig, &dim));
          EXPECT_FALSE(AnalyseEigenvalues(o.sampled_options, eig.data(), dim).stable)
              << sx << "," << sz;
        }
      }
    }
  }
}

// A sampled rig plane and a small volume, against the eigenvalue path.
TEST(CertifyMap, SampledRigProofsHoldOnADenseEigenvalueMap) {
  struct Case {
    const char* perturb;
    GridAxis x, y, z;
    int fine;
  };
  const std::vector<Case> cases = {
      {"inward=8,left.pitch=1", {-0.5, 0.6, 12}, {-0.4, 0.4, 9}, {0, 0, 1}, 40},
      {"inward=8,left.pitch=1", {0, 0.4, 24}, {-0.04, 0.04, 5}, {-0.04, 0.04, 5}, 6},
  };
  for (const Case& c : cases) {
    MapProblem p;
    p.planar = false;
    p.estimate = testing::PaperRig();
    p.truth = geometry::ApplyPerturbation(p.estimate, c.perturb);
    p.projection = control::Reduction::kDrop4;
    p.x = c.x;
    p.y = c.y;
    p.z = c.z;
    CertifyOptions o;
    o.sampled = true;
    o.sampled_options.period = 0.063;
    o.sampled_options.delay = 1;
    o.sampled_options.gain = 1.0;
    o.min_cell = c.x.Step() / (c.z.n > 1 ? 8 : 32);
    o.threads = 2;
    const std::array<int64_t, 3> proved = ExpectSampledProofsHoldDensely(p, o, c.fine);
    EXPECT_GT(proved[0], 100) << c.perturb;
    EXPECT_GT(proved[1], 100) << c.perturb;
  }
}

// The circle test's first-order forms of w^k = (z^d (z − 1))^k over each arc enclose w^k at
// dense points of the arc (against std::complex; a slack of 1e-12 for its rounding).
TEST(CircleArcs, FirstOrderFormsEncloseThePowersOnEachArc) {
  for (int delay : {0, 1, 3}) {
    const std::vector<Certifier::ArcPowers> arcs = CircleArcs(3, delay);
    const int tree = (2 << kCircleArcDepth) - 1;
    ASSERT_EQ(arcs.size(), static_cast<size_t>(kCircleArcStart * tree));
    for (int s = 0; s < kCircleArcStart; ++s) {
      std::vector<std::array<double, 2>> theta(tree);
      theta[0] = {M_PI * s / kCircleArcStart, M_PI * (s + 1) / kCircleArcStart};
      for (int j = 0; j < tree; ++j) {
        const double lo = theta[j][0], hi = theta[j][1], mid = 0.5 * lo + 0.5 * hi;
        if (2 * j + 2 < tree) {
          theta[2 * j + 1] = {lo, mid};
          theta[2 * j + 2] = {mid, hi};
        }
        if (j % 37 != 0 && 2 * j + 2 < tree) continue;  // the deepest arcs and a sample
        const double h = std::max(mid - lo, hi - mid);
        const Certifier::ArcPowers& a = arcs[static_cast<size_t>(s) * tree + j];
        for (int i = 0; i <= 20; ++i) {
          const double t = lo + (hi - lo) * i / 20, u = (t - mid) / h;
          const std::complex<double> z = std::polar(1.0, t);
          const std::complex<double> w = std::pow(z, delay) * (z - 1.0);
          std::complex<double> wk = 1.0;
          for (int k = 1; k <= 3; ++k) {
            wk *= w;
            const double slack = a.rem[k - 1] + 1e-12;
            const double re_lo =
                a.re[k - 1].lo + std::min(u * a.d_re[k - 1].lo, u * a.d_re[k - 1].hi);
            const double re_hi =
                a.re[k - 1].hi + std::max(u * a.d_re[k - 1].lo, u * a.d_re[k - 1].hi);
            const double im_lo =
                a.im[k - 1].lo + std::min(u * a.d_im[k - 1].lo, u * a.d_im[k - 1].hi);
            const double im_hi =
                a.im[k - 1].hi + std::max(u * a.d_im[k - 1].lo, u * a.d_im[k - 1].hi);
            ASSERT_GE(wk.real(), re_lo - slack) << delay << " " << s << " " << j << " " << k;
            ASSERT_LE(wk.real(), re_hi + slack) << delay << " " << s << " " << j << " " << k;
            ASSERT_GE(wk.imag(), im_lo - slack) << delay << " " << s << " " << j << " " << k;
            ASSERT_LE(wk.imag(), im_hi + slack) << delay << " " << s << " " << j << " " << k;
          }
          // The remainder is second order in the arc's width: small on the deepest arcs.
          if (2 * j + 2 >= tree) {
            EXPECT_LT(a.rem[2], 1e-3) << delay << " " << s << " " << j;
          }
        }
      }
    }
  }
}

// `more` has every proof of `fewer` (two maps of one problem): `fewer` proves both classes
// somewhere, every cell it decides has the same label in `more`, and no proved class of
// `fewer` measures more than in `more`.
void ExpectOnlyMoreProofs(const CertifiedMap& fewer, const CertifiedMap& more,
                          const std::string& what) {
  EXPECT_GT(fewer.measure[static_cast<int>(CellLabel::kProvedStable)], 0) << what;
  EXPECT_GT(fewer.measure[static_cast<int>(CellLabel::kProvedUnstable)], 0) << what;
  ASSERT_EQ(fewer.label.size(), more.label.size());
  for (size_t i = 0; i < fewer.label.size(); ++i) {
    if (fewer.label[i] == static_cast<uint8_t>(CellLabel::kUndecided)) continue;
    ASSERT_EQ(fewer.label[i], more.label[i]) << what << " cell " << i;
  }
  for (int k = 1; k < kCellLabelCount; ++k) {
    EXPECT_LE(fewer.measure[k], more.measure[k] * (1 + 1e-12)) << what << " " << k;
  }
}

// The corner pre-test (CertifyOptions::corner_pretest) only skips interval evaluations: the
// map with it evaluates a subset of the boxes of the map without it, so a cell keeps its
// label or becomes undecided (never the opposite label), and no class gains measure.
TEST(CertifyMap, TheCornerPretestOnlyLosesProofs) {
  struct Case {
    MapProblem p;
    bool sampled;
  };
  std::vector<Case> cases;
  for (bool sampled : {false, true}) {
    MapProblem planar = PlanarProblemOf(15.0);
    planar.x = GridAxis{-2.4, 2.4, 25};
    planar.z = GridAxis{0.1, 4.2, 21};
    cases.push_back({planar, sampled});
    MapProblem rig;
    rig.planar = false;
    rig.estimate = testing::PaperRig();
    rig.truth = geometry::ApplyPerturbation(rig.estimate, "inward=8,left.pitch=1");
    rig.projection = control::Reduction::kDrop4;
    rig.x = GridAxis{-0.5, 0.6, 12};
    rig.y = GridAxis{-0.4, 0.4, 9};
    rig.z = GridAxis{0, 0, 1};
    cases.push_back({rig, sampled});
    if (sampled) {  // a volume
      rig.x = GridAxis{0, 0.4, 12};
      rig.y = GridAxis{-0.04, 0.04, 3};
      rig.z = GridAxis{-0.04, 0.04, 3};
      cases.push_back({rig, sampled});
    }
  }
  for (const Case& c : cases) {
    CertifyOptions o;
    o.sampled = c.sampled;
    o.sampled_options.period = 0.063;
    o.sampled_options.delay = 1;
    o.sampled_options.gain = 1.0;
    o.min_cell = c.p.x.Step() / (c.p.z.n > 1 && c.p.y.n > 1 ? 8 : 16);
    o.threads = 2;
    o.corner_pretest = false;
    const CertifiedMap all = CertifyMap(c.p, o);
    o.corner_pretest = true;
    const CertifiedMap pre = CertifyMap(c.p, o);
    const std::string what =
        std::string(c.p.planar ? "planar" : "rig") + (c.sampled ? " sampled" : " continuous");
    EXPECT_EQ(all.boxes_skipped, 0) << what;
    EXPECT_GT(pre.boxes_skipped, 0) << what;
    ExpectOnlyMoreProofs(pre, all, what);
  }
}

// The piece models of a sampled rig map (restricted from a box to its pieces, tried before a
// piece's own evaluation) only add proofs: where the map without them decides a cell, the map
// with them gives it the same label, and each proved class's measure does not shrink.
TEST(CertifyMap, PieceModelsOnlyAddProofs) {
  MapProblem rig;
  rig.planar = false;
  rig.estimate = testing::PaperRig();
  rig.truth = geometry::ApplyPerturbation(rig.estimate, "inward=8,left.pitch=1");
  rig.projection = control::Reduction::kDrop4;
  std::vector<MapProblem> cases;
  rig.x = GridAxis{-0.5, 0.6, 12};
  rig.y = GridAxis{-0.4, 0.4, 9};
  rig.z = GridAxis{0, 0, 1};
  cases.push_back(rig);
  rig.x = GridAxis{0, 0.4, 12};
  rig.y = GridAxis{-0.04, 0.04, 3};
  rig.z = GridAxis{-0.04, 0.04, 3};
  cases.push_back(rig);
  for (const MapProblem& p : cases) {
    CertifyOptions o;
    o.sampled = true;
    o.sampled_options.period = 0.063;
    o.sampled_options.delay = 1;
    o.sampled_options.gain = 1.0;
    o.min_cell = p.x.Step() / 16;
    o.threads = 2;
    o.piece_models = false;
    const CertifiedMap fresh = CertifyMap(p, o);
    o.piece_models = true;
    const CertifiedMap with = CertifyMap(p, o);
    const std::string what = p.z.n > 1 ? "volume" : "plane";
    ExpectOnlyMoreProofs(fresh, with, what);
  }
}

// The servo simulator (ideal robot, fast mode) at the proved cells of a sampled certified
// map: every point of a proved_stable cell converges, every point of a proved_unstable one
// diverges or oscillates. Cameras 7.44 deg inward: gain 1 at T = 0.063 s, d = 1 is unstable
// near the target (the paper's Figure 7).
TEST(CertifyMap, TheSimulatorNeverContradictsASampledProof) {
  MapProblem p;
  p.planar = false;
  p.estimate = testing::PaperRig();
  p.truth = geometry::ApplyPerturbation(p.estimate, "inward=7.44");
  p.projection = control::Reduction::kDrop4;
  p.x = GridAxis{-0.3, 0.3, 7};
  p.y = GridAxis{-0.12, 0.12, 5};
  p.z = GridAxis{0, 0, 1};
  CertifyOptions o;
  o.sampled = true;
  o.sampled_options.period = 0.063;
  o.sampled_options.delay = 1;
  o.sampled_options.gain = 1.0;
  o.min_cell = p.x.Step() / 32;
  o.threads = 1;
  const CertifiedMap cert = CertifyMap(p, o);
  MapOptions mo;
  mo.eigenvalues = true;
  StabilityMap map = ComputeMap(p, mo);
  ApplySampledModel(&map, o.sampled_options);
  sim::ValidateOptions vo;
  vo.samples = 1000;  // every valid point in view
  vo.offsets = 1;
  vo.duration_s = 20;
  vo.servo.robot.ideal = true;
  vo.servo.projection = p.projection;
  vo.threads = 1;
  const sim::ValidationResult v = sim::Validate(p, map, vo);
  int stable_runs = 0, unstable_runs = 0;
  for (const sim::ValidationPoint& pt : v.points) {
    const auto l = static_cast<CellLabel>(cert.label[pt.index]);
    if (l == CellLabel::kProvedStable) {
      EXPECT_EQ(pt.observed, sim::Observed::kConverged) << pt.r.transpose();
      ++stable_runs;
    } else if (l == CellLabel::kProvedUnstable) {
      EXPECT_TRUE(pt.observed == sim::Observed::kDiverged ||
                  pt.observed == sim::Observed::kOscillating)
          << pt.r.transpose() << " " << sim::ToString(pt.observed);
      ++unstable_runs;
    }
  }
  EXPECT_GT(stable_runs, 3);
  EXPECT_GT(unstable_runs, 3);
}

// The planar inward family at a point: the critical rotation is half the angle the baseline
// subtends there (docs/method.md section 5); the bracket must contain it and be tight.
TEST(CertifyMargin, PlanarInwardBracketContainsTheClosedForm) {
  MapProblem base;
  base.planar = true;
  base.planar_problem.estimate = base.planar_problem.truth = {2.0, 0, 0};
  const PerturbationFamily family = ParseFamily("inward", base);
  for (const auto& [x, z] : {std::pair{0.0, 6.0}, std::pair{1.0, 3.0}, std::pair{-0.5, 2.0}}) {
    const Region region =
        ParseRegion("point:" + std::to_string(x) + ",0," + std::to_string(z), 1, true);
    const double a1 = std::atan2(x + 1, z), a2 = std::atan2(x - 1, z);
    const double closed_deg = 0.5 * (a1 - a2) / kDeg;
    const CertifiedMargin c = CertifyMargin(base, region, family, MarginOptions{});
    EXPECT_LE(c.rho_lo, closed_deg) << x << "," << z;
    EXPECT_GE(c.rho_hi, closed_deg * (1 - 1e-5)) << x << "," << z;  // the search's tolerance
    EXPECT_LT(c.relative_gap, 0.01) << x << "," << z;
    EXPECT_GT(c.rho_lo, 0.99 * closed_deg);
    EXPECT_TRUE(c.rho_hi_found);
  }
}

// Draws two-parameter perturbations uniformly in the disc |p| <= rho (a dense random
// search), asserts that each keeps every point of the region stable, and returns how many
// it drew.
int StableDrawsInsideTheBall(const MapProblem& base, const Region& region,
                             const PerturbationFamily& family, double rho, const MarginOptions& o,
                             uint32_t seed, int draws) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  int tried = 0;
  for (int k = 0; k < draws; ++k) {
    std::vector<double> p = {u(rng), u(rng)};
    const double n = std::hypot(p[0], p[1]);
    if (n > 1 || n == 0) continue;
    const double radius = rho * std::sqrt(std::abs(u(rng)));
    p[0] *= radius / n;
    p[1] *= radius / n;
    if (std::hypot(p[0], p[1]) > rho) continue;  // not beyond it by rounding
    ++tried;
    EXPECT_GT(RegionMargin(ApplyFamily(family, p, base), region, o), 0) << p[0] << " " << p[1];
  }
  return tried;
}

// ρ_lo is a proof for every perturbation of the ball over the whole box: no perturbation a
// dense random search draws inside it destabilises a point of the box.
TEST(CertifyMargin, NoRandomPerturbationInsideTheProvedBallIsUnstable) {
  MapProblem base;
  base.planar = true;
  base.planar_problem.estimate = base.planar_problem.truth = {2.0, 0, 0};
  const PerturbationFamily family = ParseFamily("theta=1", base);
  const Region region = ParseRegion("box:x=-0.5:0.5,z=2.5:3.5", 3, true);
  MarginOptions o;
  o.global_evaluations = 200;
  CertifiedMarginOptions co;
  co.relative_gap = 0.01;
  const CertifiedMargin c = CertifyMargin(base, region, family, o, co);
  ASSERT_GT(c.rho_lo, 0.5);
  EXPECT_LE(c.rho_lo, c.rho_hi);
  const Region dense = ParseRegion("box:x=-0.5:0.5,z=2.5:3.5", 11, true);
  // 1500 draws, π/4 of them inside the unit disc.
  EXPECT_GT(StableDrawsInsideTheBall(base, dense, family, c.rho_lo, o, 9, 1500), 1000);
  // The box's worst point is at its bottom corners: the worst case at ρ_hi is unstable.
  EXPECT_LE(RegionMargin(ApplyFamily(family, c.worst_p, base), region, o), 0.0);
}

// A rig: both cameras' yaw at the target of the paper rig. Turning both inward by 9.462 deg
// (the half angle the 0.3 m baseline subtends at 0.9 m) is the critical case, |p| = 13.38;
// no random perturbation inside the proved ball destabilises the point.
TEST(CertifyMargin, RigYawBracketHoldsAgainstARandomSearch) {
  MapProblem base;
  base.planar = false;
  base.estimate = base.truth = testing::PaperRig();
  const PerturbationFamily family = ParseFamily("left.yaw=1,right.yaw=1", base);
  const Region region = ParseRegion("point:0,0,0", 1, false);
  MarginOptions o;
  o.global_evaluations = 100;
  o.local_evaluations = 20;
  const CertifiedMargin c = CertifyMargin(base, region, family, o);
  const double critical = std::sqrt(2.0) * std::atan(0.15 / 0.9) / kDeg;
  EXPECT_LE(c.rho_lo, critical);
  EXPECT_GE(c.rho_hi, critical * (1 - 1e-3));
  EXPECT_LT(c.relative_gap, 0.01);
  EXPECT_GT(StableDrawsInsideTheBall(base, region, family, c.rho_lo, o, 4, 2000), 1000);
}

TEST(CertifyMargin, RefusesFamiliesItCannotBound) {
  MapProblem base;
  base.planar = false;
  base.estimate = base.truth = testing::PaperRig();
  const PerturbationFamily family = ParseFamily("inward", base);
  const Region region = ParseRegion("point:0,0,0", 1, false);
  EXPECT_THROW(CertifyMargin(base, region, family, MarginOptions{}), InputError);
}

}  // namespace
}  // namespace vergence::stability
