// compare-bounds: the numeric planar map against the paper's analytic regions, with the
// regions written here independently (inscribed angle; cameras' focal planes).
#include "vergence/stability/compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vergence/util/error.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// Inward rotation by alpha: stable where the baseline subtends more than 2 alpha (the
// circle of eq. 21 through both centres, by the inscribed angle theorem; z > 0 here).
// Outward: stable in front of both rotated cameras' focal planes.
bool Expected(double L, double alpha, double x, double z, double* slack) {
  const double h = L / 2;
  if (alpha > 0) {
    const double subtended = std::atan2(x + h, z) - std::atan2(x - h, z);
    *slack = subtended - 2 * alpha;
    return subtended > 2 * alpha;
  }
  // Camera 1 at (-h, 0) turned by alpha, camera 2 at (h, 0) by -alpha (alpha < 0:
  // outward); optical axes (sin theta, cos theta).
  const double d1 = std::sin(alpha) * (x + h) + std::cos(alpha) * z;
  const double d2 = std::sin(-alpha) * (x - h) + std::cos(-alpha) * z;
  *slack = std::min(d1, d2);
  return d1 > 0 && d2 > 0;
}

CompareBoundsOptions Options(double alpha_deg) {
  CompareBoundsOptions o;
  o.alpha = alpha_deg * kDeg;
  o.x = {-3, 3, 61};
  o.z = {0.05, 6, 60};
  o.map.threads = 1;
  return o;
}

TEST(CompareBounds, AnalyticFlagsAreThePapersRegions) {
  for (double a : {15.0, 5.0, -10.0, -20.0}) {
    const CompareBoundsResult r = CompareBounds(Options(a));
    ASSERT_EQ(r.points, 61 * 60);
    ASSERT_EQ(r.analytic.size(), static_cast<size_t>(r.points));
    int64_t checked = 0, stable = 0;
    for (int64_t i = 0; i < r.points; ++i) {
      double x, y, z;
      r.map.Position(i, &x, &y, &z);
      double slack = 0;
      const bool want = Expected(2.0, a * kDeg, x, z, &slack);
      if (std::abs(slack) < 1e-9) continue;  // on the boundary
      EXPECT_EQ(r.analytic[i] == 1, want) << "alpha " << a << " at " << x << ", " << z;
      ++checked;
      stable += want;
    }
    EXPECT_GT(checked, r.points - 10);
    EXPECT_GT(stable, 0) << a;
    EXPECT_LT(stable, checked) << a;
  }
}

TEST(CompareBounds, CountsAreConsistentAndTheMapMatchesTheBounds) {
  for (double a : {15.0, -10.0}) {
    const CompareBoundsResult r = CompareBounds(Options(a));
    int64_t agree = 0, inter = 0, uni = 0;
    for (int64_t i = 0; i < r.points; ++i) {
      const bool s = r.map.stable[i] == 1, an = r.analytic[i] == 1;
      agree += s == an;
      inter += s && an;
      uni += s || an;
    }
    EXPECT_EQ(r.agree, agree);
    EXPECT_EQ(r.agree + r.disagreeing, r.points);
    EXPECT_DOUBLE_EQ(r.agreement, static_cast<double>(agree) / r.points);
    EXPECT_DOUBLE_EQ(r.iou, static_cast<double>(inter) / uni);
    EXPECT_DOUBLE_EQ(r.cell_diagonal, std::hypot(6.0 / 60, 5.95 / 59) / 2.0);
    // The paper's claim: the numeric map is the analytic region; where a grid point
    // disagrees it lies within one grid cell of the boundary.
    EXPECT_GT(r.agreement, 0.97) << a;
    EXPECT_EQ(r.disagreeing_beyond_one_cell, 0) << a;
    EXPECT_LE(r.disagreeing_max_distance, r.cell_diagonal) << a;
  }
}

TEST(CompareBounds, RejectsAlphaWithoutABound) {
  CompareBoundsOptions o = Options(0);
  EXPECT_THROW(CompareBounds(o), InputError);  // every point stable: nothing to compare
  o = Options(46);                             // 2 alpha > 90 deg: no circle of eq. 21
  EXPECT_THROW(CompareBounds(o), InputError);
  o = Options(-50);
  EXPECT_THROW(CompareBounds(o), InputError);
  o = Options(10);
  o.baseline = 0;
  EXPECT_THROW(CompareBounds(o), InputError);
  o.baseline = std::nan("");
  EXPECT_THROW(CompareBounds(o), InputError);
}

}  // namespace
}  // namespace vergence::stability
