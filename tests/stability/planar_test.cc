#include "vergence/stability/planar.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "vergence/stability/compare.h"
#include "vergence/stability/criteria.h"
#include "vergence/stability/map.h"
#include "vergence/util/units.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = util::kDegToRad;

// Independent planar reference: image coordinate y_i = tan(angle of r seen from c_i
// relative to the optical axis), differentiated numerically.
double Image(double cx, double theta, double x, double z) {
  return std::tan(std::atan2(x - cx, z) - theta);
}

Eigen::Matrix2d ReferenceM(const PlanarProblem& p, double x, double z) {
  const double h = 1e-6;
  auto J = [&](const PlanarCalibration& c, double px, double pz) {
    Eigen::Matrix2d j;
    const double th[2] = {c.theta1, c.theta2};
    for (int i = 0; i < 2; ++i) {
      const double cx = (i == 0 ? -0.5 : 0.5) * c.baseline;
      j(i, 0) = (Image(cx, th[i], px + h, pz) - Image(cx, th[i], px - h, pz)) / (2 * h);
      j(i, 1) = (Image(cx, th[i], px, pz + h) - Image(cx, th[i], px, pz - h)) / (2 * h);
    }
    return j;
  };
  // Triangulate by intersecting the estimated rays through the measured angles.
  const double th_t[2] = {p.truth.theta1, p.truth.theta2};
  const double th_e[2] = {p.estimate.theta1, p.estimate.theta2};
  double ang[2];
  for (int i = 0; i < 2; ++i) {
    const double cx_t = (i == 0 ? -0.5 : 0.5) * p.truth.baseline;
    ang[i] = std::atan(Image(cx_t, th_t[i], x, z)) + th_e[i];  // ray angle from +z
  }
  const double c1 = -0.5 * p.estimate.baseline, c2 = 0.5 * p.estimate.baseline;
  // x = c_i + z tan(ang_i)
  const double zh = (c2 - c1) / (std::tan(ang[0]) - std::tan(ang[1]));
  const double xh = c1 + zh * std::tan(ang[0]);
  return J(p.truth, x, z) * J(p.estimate, xh, zh).inverse();
}

TEST(Planar, ClosedLoopMatchesIndependentReference) {
  PlanarProblem p;
  p.truth = {2.0, 12 * kDeg, -7 * kDeg};
  p.estimate = {1.7, 2 * kDeg, -1 * kDeg};
  const PlanarFrames t = MakePlanarFrames(p.truth), e = MakePlanarFrames(p.estimate);
  for (double x : {-1.5, -0.3, 0.0, 0.8}) {
    for (double z : {1.0, 2.5, 4.0}) {
      double n[4], d;
      ASSERT_TRUE(PlanarClosedLoop(t, e, x, z, n, &d));
      Eigen::Matrix2d m;
      m << n[0], n[1], n[2], n[3];
      const auto a = Eigenvalues2(m / d);
      const auto b = Eigenvalues2(ReferenceM(p, x, z));
      EXPECT_LT(std::abs(a[0] - b[0]), 1e-6 * (1 + std::abs(b[0]))) << x << "," << z;
      EXPECT_LT(std::abs(a[1] - b[1]), 1e-6 * (1 + std::abs(b[1]))) << x << "," << z;
    }
  }
}

TEST(Planar, IdentityForExactCalibration) {
  PlanarProblem p;
  p.truth = p.estimate = {2.0, 0.1, -0.2};
  const PlanarFrames f = MakePlanarFrames(p.truth);
  double n[4], d;
  ASSERT_TRUE(PlanarClosedLoop(f, f, 0.3, 2.0, n, &d));
  EXPECT_NEAR(n[0] / d, 1, 1e-9);
  EXPECT_NEAR(n[1] / d, 0, 1e-9);
  EXPECT_NEAR(n[2] / d, 0, 1e-9);
  EXPECT_NEAR(n[3] / d, 1, 1e-9);
}

// The circle of eq. (21) through (0, 6) with L = 2: the lines of sight meet at
// 2 atan(1/6), so the critical inward rotation is atan(1/6) = 9.4623 deg.
TEST(Planar, CriticalInwardRotationAtZeroSix) {
  const double critical = std::atan(1.0 / 6.0) / kDeg;
  EXPECT_NEAR(critical, 9.462, 0.001);
  auto stable_at = [](double alpha_deg) {
    PlanarProblem p;
    p.truth = {2.0, alpha_deg * kDeg, -alpha_deg * kDeg};
    p.estimate = {2.0, 0, 0};
    double n[4], d;
    const bool ok =
        PlanarClosedLoop(MakePlanarFrames(p.truth), MakePlanarFrames(p.estimate), 0, 6, n, &d);
    return ok && StableScaled2(n[0], n[1], n[2], n[3], d);
  };
  EXPECT_TRUE(stable_at(critical - 0.02));
  EXPECT_FALSE(stable_at(critical + 0.02));
}

TEST(Planar, AgreesWithAnalyticBoundsAwayFromTheBoundary) {
  for (double a : {2.0, 5.0, 10.0, 15.0, 20.0, 25.0}) {
    for (double sign : {1.0, -1.0}) {
      CompareBoundsOptions o;
      o.alpha = sign * a * kDeg;
      o.x = {-3, 3, 241};
      o.z = {0.05, 6, 240};
      const CompareBoundsResult r = CompareBounds(o);
      EXPECT_EQ(r.disagreeing_beyond_one_cell, 0) << "alpha " << sign * a;
      EXPECT_GT(r.agreement, 0.99) << "alpha " << sign * a;
      // The test is meaningful: both regions are substantial.
      EXPECT_GT(r.map.StablePoints(), r.points / 20) << "alpha " << sign * a;
      EXPECT_LT(r.map.StablePoints(), r.points) << "alpha " << sign * a;
    }
  }
}

TEST(Planar, PaperGridAgreesEverywhereAtTenAndFifteenDegrees) {
  for (double a : {-15.0, -10.0, 10.0, 15.0}) {
    CompareBoundsOptions o;
    o.alpha = a * kDeg;
    o.x = {-3, 3, 601};
    o.z = {0.05, 6, 600};
    const CompareBoundsResult r = CompareBounds(o);
    EXPECT_EQ(r.disagreeing, 0) << "alpha " << a << " max distance " << r.disagreeing_max_distance;
  }
}

TEST(Planar, EstimatedBaselineDoesNotChangeStableSet) {
  PlanarProblem p;
  p.truth = {2.0, 15 * kDeg, -15 * kDeg};
  p.estimate = {2.0, 1 * kDeg, -3 * kDeg};  // also with an estimated rotation
  const GridAxis x{-3, 3, 201}, z{0.05, 6, 200};
  const StabilityMap ref = PlanarMap(p, x, z);
  ASSERT_GT(ref.StablePoints(), 1000);
  for (double l : {0.3, 1.0, 5.0}) {
    p.estimate.baseline = l;
    const StabilityMap m = PlanarMap(p, x, z);
    EXPECT_EQ(m.stable, ref.stable) << "estimated baseline " << l;
  }
}

TEST(Planar, AnalyticDistanceIsZeroOnTheBoundary) {
  // Circle through both cameras.
  EXPECT_NEAR(DistanceToAnalyticBoundary(2, 15 * kDeg, -1, 0), 0, 1e-12);
  EXPECT_NEAR(DistanceToAnalyticBoundary(2, 15 * kDeg, 1, 0), 0, 1e-12);
  // Lines through the cameras, meeting above the origin.
  EXPECT_NEAR(DistanceToAnalyticBoundary(2, -15 * kDeg, 0, std::tan(15 * kDeg)), 0, 1e-12);
  EXPECT_NEAR(DistanceToAnalyticBoundary(2, -15 * kDeg, 1 + 1, 3 * std::tan(15 * kDeg)), 0, 1e-12);
  EXPECT_TRUE(AnalyticStable(2, 15 * kDeg, 0, 1));
  EXPECT_FALSE(AnalyticStable(2, 15 * kDeg, 0, 5));
  EXPECT_TRUE(AnalyticStable(2, -15 * kDeg, 0, 5));
  EXPECT_FALSE(AnalyticStable(2, -15 * kDeg, 0, 0.1));
}

}  // namespace
}  // namespace vergence::stability
