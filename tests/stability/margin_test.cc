#include "vergence/stability/margin.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/geometry/camera.h"
#include "vergence/stability/map.h"
#include "vergence/util/error.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = M_PI / 180.0;

MapProblem PlanarBase(double L = 2.0) {
  MapProblem p;
  p.planar = true;
  p.planar_problem.truth = p.planar_problem.estimate = {L, 0, 0};
  return p;
}

// Half the angle the baseline subtends at (x, z): where the circle of eq. (21) passes.
double AnalyticCriticalAlphaDeg(double L, double x, double z) {
  return 0.5 * (std::atan2(x + L / 2, z) - std::atan2(x - L / 2, z)) / kDeg;
}

TEST(Margin, PlanarPointZeroSixIsNinePointFourSixDegrees) {
  const MapProblem base = PlanarBase();
  const PerturbationFamily f = ParseFamily("inward", base);
  const Region region = ParseRegion("point:0,6", 1, true);
  const MarginResult r = LargestStableRadius(base, region, f, MarginOptions{});
  EXPECT_NEAR(r.largest_radius, 9.462, 0.02);
  EXPECT_NEAR(r.largest_radius, AnalyticCriticalAlphaDeg(2, 0, 6), 1e-3);
  EXPECT_FALSE(r.unbounded);
  ASSERT_EQ(r.worst.p.size(), 1u);
  EXPECT_GT(r.worst.p[0], 0);  // the destabilising direction is inward
  EXPECT_LT(r.worst.margin, 0);
}

TEST(Margin, PlanarPointsMatchHalfTheSubtendedAngle) {
  const MapProblem base = PlanarBase(1.5);
  const PerturbationFamily f = ParseFamily("inward", base);
  for (const auto& [x, z] :
       std::vector<std::pair<double, double>>{{0.5, 3}, {-1, 2}, {1.5, 4}, {0, 1}}) {
    const Region region =
        ParseRegion("point:" + std::to_string(x) + "," + std::to_string(z), 1, true);
    const MarginResult r = LargestStableRadius(base, region, f, MarginOptions{});
    EXPECT_NEAR(r.largest_radius, AnalyticCriticalAlphaDeg(1.5, x, z), 1e-3) << x << "," << z;
  }
}

TEST(Margin, RegionMarginIsTheMinimumOverItsPoints) {
  const MapProblem base = PlanarBase();
  const PerturbationFamily f = ParseFamily("inward", base);
  const Region region = ParseRegion("x=-1:1:5,z=2:4:5", 5, true);
  ASSERT_EQ(region.points.size(), 25u);
  double expected = 1e9;
  for (const auto& p : region.points) {
    expected = std::min(expected, AnalyticCriticalAlphaDeg(2, p.x(), p.z()));
  }
  const MarginResult r = LargestStableRadius(base, region, f, MarginOptions{});
  EXPECT_NEAR(r.largest_radius, expected, 1e-3);
}

// Per point, the margin under an inward turn is positive exactly where the turn is below the
// point's analytic critical angle; RegionMargin is the points' minimum.
TEST(Margin, PointMarginsAreStableBelowEachPointsCriticalAngle) {
  const MapProblem base = PlanarBase();
  const PerturbationFamily f = ParseFamily("inward", base);
  const Region region = ParseRegion("x=-1:1:5,z=2:4:5", 5, true);
  std::vector<double> critical;
  for (const auto& p : region.points) critical.push_back(AnalyticCriticalAlphaDeg(2, p.x(), p.z()));
  std::vector<double> sorted = critical;
  std::sort(sorted.begin(), sorted.end());
  const double alpha = 0.5 * (sorted[8] + sorted[9]);  // between two points' critical angles
  const MapProblem turned = ApplyFamily(f, {alpha}, base);
  const std::vector<double> m = PointMargins(turned, region, MarginOptions{});
  ASSERT_EQ(m.size(), region.points.size());
  int unstable = 0;
  for (size_t k = 0; k < m.size(); ++k) {
    EXPECT_EQ(m[k] > 0, alpha < critical[k]) << "point " << k << " margin " << m[k];
    unstable += !(m[k] > 0);
  }
  EXPECT_EQ(unstable, 9);
  int64_t region_unstable = 0;
  EXPECT_EQ(RegionMargin(turned, region, MarginOptions{}, &region_unstable),
            *std::min_element(m.begin(), m.end()));
  EXPECT_EQ(region_unstable, unstable);
}

TEST(Margin, SampledModelIsMoreRestrictive) {
  const MapProblem base = PlanarBase();
  const PerturbationFamily f = ParseFamily("inward", base);
  const Region region = ParseRegion("point:0,3", 1, true);
  MarginOptions cont, samp;
  samp.model = MarginModel::kSampled;
  samp.sampled.period = 0.063;
  samp.sampled.delay = 1;
  samp.sampled.gain = 1.0;
  const double c = LargestStableRadius(base, region, f, cont).largest_radius;
  const double s = LargestStableRadius(base, region, f, samp).largest_radius;
  EXPECT_GT(s, 0);
  EXPECT_LT(s, c);
  samp.sampled.gain = 0.5;  // a lower gain tolerates more error
  EXPECT_GT(LargestStableRadius(base, region, f, samp).largest_radius, s);
}

// The sampled margin's sign is the maps' verdict (the coefficient test for P control with a
// whole-sample delay): the region is stable under a perturbation exactly when the sampled map
// at its points says every point is, and the unstable points are the map's.
TEST(Margin, SampledRegionMarginHasTheMapsVerdict) {
  const MapProblem planar = PlanarBase();
  MapProblem rig;
  rig.planar = false;
  rig.estimate = rig.truth = testing::PaperLikeRig();
  for (const MapProblem* base : {&planar, static_cast<const MapProblem*>(&rig)}) {
    const PerturbationFamily f =
        ParseFamily(base->planar ? "inward" : "inward,left.pitch=1deg", *base);
    const Region region =
        ParseRegion(base->planar ? "x=-1:1:5,z=2:4:5" : "box:x=-0.15:0.15,y=-0.1:0.1,z=0.7:1.1",
                    base->planar ? 5 : 3, base->planar);
    MarginOptions o;
    o.model = MarginModel::kSampled;
    o.sampled.gain = 8;
    int stable_seen = 0, unstable_seen = 0;
    for (int k = 0; k <= 24; ++k) {
      std::vector<double> p(f.Dim(), 0.0);
      p[0] = (base->planar ? 0.8 : 0.6) * k;
      if (f.Dim() > 1) p[1] = 0.3 * k * (k % 2 ? 1 : -1);
      const MapProblem perturbed = ApplyFamily(f, p, *base);
      int64_t unstable = 0;
      const double m = RegionMargin(perturbed, region, o, &unstable);
      MapOptions mo;
      mo.threads = 1;
      const StabilityMap map = ComputeSampledPoints(perturbed, region.points, mo, o.sampled);
      ASSERT_TRUE(map.SampledFromCoefficients());
      int64_t map_unstable = 0;
      for (int64_t i = 0; i < map.Points(); ++i)
        map_unstable += !(map.valid[i] && map.disc_stable[i]);
      EXPECT_EQ(unstable, map_unstable) << "step " << k;
      EXPECT_EQ(m > 0, map_unstable == 0) << "step " << k << " margin " << m;
      (m > 0 ? stable_seen : unstable_seen)++;
    }
    EXPECT_GT(stable_seen, 0) << (base->planar ? "planar" : "rig");
    EXPECT_GT(unstable_seen, 0) << (base->planar ? "planar" : "rig");
  }
}

TEST(Margin, RigSixParameterFamilyFindsAConsistentRadius) {
  MapProblem base;
  base.planar = false;
  base.truth = base.estimate = testing::PaperLikeRig();
  const PerturbationFamily f = ParseFamily("left.yaw=1deg,right.yaw=1deg,left.pitch=1deg", base);
  ASSERT_EQ(f.Dim(), 3);
  const Region region = ParseRegion("x=-0.05:0.05:3,y=-0.05:0.05:3,z=0.85:0.95:3", 3, false);
  MarginOptions o;
  o.global_evaluations = 300;
  const MarginResult r = LargestStableRadius(base, region, f, o);
  ASSERT_FALSE(r.unbounded);
  EXPECT_GT(r.largest_radius, 1.0);
  // The reported worst perturbation really destabilises the region ...
  EXPECT_LT(RegionMargin(ApplyFamily(f, r.worst.p, base), region, o), 0);
  // ... and no random perturbation inside the radius does.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  for (int t = 0; t < 200; ++t) {
    std::vector<double> p(3);
    double norm = 0;
    for (double& v : p) {
      v = n(rng);
      norm += v * v;
    }
    for (double& v : p) v *= 0.98 * r.largest_radius / std::sqrt(norm);
    EXPECT_GT(RegionMargin(ApplyFamily(f, p, base), region, o), 0) << "trial " << t;
  }
  // Symmetric inward yaw alone: the search cannot do better than the worst
  // one-parameter direction it contains.
  const PerturbationFamily inward = ParseFamily("inward", base);
  const double r_inward = LargestStableRadius(base, region, inward, o).largest_radius;
  EXPECT_LE(r.largest_radius, r_inward * std::sqrt(2.0) * 1.01);
}

TEST(Margin, ParsersRejectBadSpecs) {
  MapProblem rig;
  rig.planar = false;
  rig.truth = rig.estimate = testing::PaperLikeRig();
  EXPECT_EQ(ParseFamily("rot=1deg,trans=0.01", rig).Dim(), 12);
  EXPECT_THROW(ParseFamily("rot=0", rig), InputError);
  EXPECT_THROW(ParseFamily("middle.yaw=1", rig), InputError);
  EXPECT_THROW(ParseFamily("theta=1", rig), InputError);
  EXPECT_EQ(ParseFamily("theta=1", PlanarBase()).Dim(), 2);
  EXPECT_THROW(ParseRegion("box:x=0:1", 3, false), InputError);
  EXPECT_THROW(ParseRegion("cube:1", 3, false), InputError);
  EXPECT_THROW(ParseRegion("point:0,1,2", 1, true), InputError);  // y != 0 in planar
  // 11 x 11 lattice with step R/5: the integer points with i² + k² <= 25 (Gauss: 81).
  EXPECT_EQ(ParseRegion("disc:0,3,1", 11, true).points.size(), 81u);
}

// Found by fuzzing (margin_region): a disc sampled 2 x 2 has only the corners of its square,
// all outside it, and was accepted as an empty region; a box of N = 1e8 per axis asked for
// 1e24 points (std::bad_alloc). Both are refused with what was wrong.
TEST(Region, EmptyAndOversizedRegionsAreRefused) {
  EXPECT_EQ(testing::InputErrorMessage([] { ParseRegion("disc:0,3,1", 2, true); }),
            "region disc: no sample point falls inside '0,3,1' with 2 region samples (use 1 or "
            "at least 3)");
  EXPECT_EQ(ParseRegion("disc:0,3,1", 1, true).points.size(), 1u);
  EXPECT_EQ(ParseRegion("disc:0,3,1", 3, true).points.size(), 5u);
  EXPECT_EQ(testing::InputErrorMessage(
                [] { ParseRegion("x=0:1:100000000,y=0:1:100000000,z=0:1:100000000", 3, false); }),
            "region 'x=0:1:100000000,y=0:1:100000000,z=0:1:100000000': 1e+24 sample points; at "
            "most 1000000 are allowed (fewer samples per axis)");
  EXPECT_EQ(ParseRegion("x=0:1:100,y=0:1:100,z=0:1:100", 3, false).points.size(), 1000000u);
  EXPECT_THROW(ParseRegion("disc:0,3,1", 1001, true), InputError);
}

}  // namespace
}  // namespace vergence::stability
