// The closed-form stability tests (Routh–Hurwitz on the scaled matrix N / d) against
// eigenvalues, and the small eigenvalue solvers against hand-computed spectra.
#include "vergence/stability/criteria.h"

#include <gtest/gtest.h>

#include <random>

#include "vergence/stability/hurwitz.h"

namespace vergence::stability {
namespace {

using C = std::complex<double>;

TEST(Criteria, Eigenvalues2OfHandComputedMatrices) {
  Eigen::Matrix2d m;
  m << 3, 0, 0, 1;
  auto e = Eigenvalues2(m);  // sorted by real part
  EXPECT_NEAR(std::abs(e[0] - C(1, 0)), 0, 1e-15);
  EXPECT_NEAR(std::abs(e[1] - C(3, 0)), 0, 1e-15);
  m << 0, -1, 1, 0;  // rotation by 90 degrees: +-i, equal real parts, sorted by imaginary
  e = Eigenvalues2(m);
  EXPECT_NEAR(std::abs(e[0] - C(0, -1)), 0, 1e-15);
  EXPECT_NEAR(std::abs(e[1] - C(0, 1)), 0, 1e-15);
  m << 2, 1, -4, 2;  // (s - 2)^2 + 4 = 0: 2 +- 2i
  e = Eigenvalues2(m);
  EXPECT_NEAR(std::abs(e[0] - C(2, -2)), 0, 1e-14);
  EXPECT_NEAR(std::abs(e[1] - C(2, 2)), 0, 1e-14);
}

TEST(Criteria, Eigenvalues3OfHandComputedMatrices) {
  Eigen::Matrix3d m;
  m << 1, -2, 0, 2, 1, 0, 0, 0, -4;  // 1 +- 2i and -4
  auto e = Eigenvalues3(m);
  EXPECT_NEAR(std::abs(e[0] - C(-4, 0)), 0, 1e-12);
  EXPECT_NEAR(std::abs(e[1] - C(1, -2)), 0, 1e-12);
  EXPECT_NEAR(std::abs(e[2] - C(1, 2)), 0, 1e-12);
  m << 2, 1, 0, 0, 3, 1, 0, 0, 5;  // triangular: the diagonal
  e = Eigenvalues3(m);
  EXPECT_NEAR(e[0].real(), 2, 1e-12);
  EXPECT_NEAR(e[1].real(), 3, 1e-12);
  EXPECT_NEAR(e[2].real(), 5, 1e-12);
  for (const C& z : e) EXPECT_NEAR(z.imag(), 0, 1e-12);
}

TEST(Criteria, ScaledTestsKnowTheSignOfD) {
  const Eigen::Matrix3d n = Eigen::Vector3d(1, 2, 3).asDiagonal();
  EXPECT_TRUE(StableScaled3(n, 1));
  EXPECT_TRUE(StableScaled3(n, 0.001));
  EXPECT_FALSE(StableScaled3(n, -1));  // M = -N: every eigenvalue negative
  EXPECT_TRUE(StableScaled3(-n, -2));
  EXPECT_TRUE(StableScaled2(1, 0, 0, 2, 1));
  EXPECT_FALSE(StableScaled2(1, 0, 0, 2, -1));
  EXPECT_FALSE(StableScaled2(1, 0, 0, -2, 1));  // a saddle: det < 0
  // A lightly damped pair: Re = +0.01 is stable, Re = -0.01 is not.
  Eigen::Matrix3d m;
  m << 0.01, -5, 0, 5, 0.01, 0, 0, 0, 1;
  EXPECT_TRUE(StableScaled3(m, 1));
  m(0, 0) = m(1, 1) = -0.01;
  EXPECT_FALSE(StableScaled3(m, 1));
}

// Routh–Hurwitz says "every eigenvalue of N / d has a positive real part": check it
// against the eigenvalues themselves on random matrices and random scales.
TEST(Criteria, RouthHurwitzAgreesWithTheEigenvalues) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> scale(-3, 3);
  int stable3 = 0, stable2 = 0;
  for (int t = 0; t < 20000; ++t) {
    Eigen::Matrix3d n;
    for (int k = 0; k < 9; ++k) n(k / 3, k % 3) = g(rng);
    n += 1.5 * Eigen::Matrix3d::Identity();  // about half of them stable
    double d = scale(rng);
    if (d == 0) d = 1;
    const auto e3 = Eigenvalues3(n / d);
    const double min3 = std::min({e3[0].real(), e3[1].real(), e3[2].real()});
    if (std::abs(min3) > 1e-9) {
      EXPECT_EQ(StableScaled3(n, d), min3 > 0) << n << "\nd = " << d;
      stable3 += min3 > 0;
    }
    const Eigen::Matrix2d n2 = n.topLeftCorner<2, 2>();
    const auto e2 = Eigenvalues2(n2 / d);
    const double min2 = std::min(e2[0].real(), e2[1].real());
    if (std::abs(min2) > 1e-9) {
      EXPECT_EQ(StableScaled2(n2(0, 0), n2(0, 1), n2(1, 0), n2(1, 1), d), min2 > 0) << n2;
      stable2 += min2 > 0;
    }
  }
  // Both outcomes occur often enough for the comparison to mean something.
  EXPECT_GT(stable3, 2000);
  EXPECT_LT(stable3, 18000);
  EXPECT_GT(stable2, 2000);
  EXPECT_LT(stable2, 18000);
}

}  // namespace
}  // namespace vergence::stability
