// The 3 × 3 formulas of geometry/matrix3.h in doubles, against Eigen: the adjugate is
// det m · m⁻¹ (and m · adj m = det m · I, singular m included), the invariants are the
// elementary symmetric functions of the eigenvalues, the determinant has Eigen's bits, and
// plain arrays give the bits of Eigen storage. The interval forms are checked in
// tests/stability/interval_test.cc.
#include "vergence/geometry/matrix3.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <complex>
#include <random>

#include "vergence/geometry/stereo_constants.h"

namespace vergence::geometry {
namespace {

constexpr double kRelTol = 1e-12;  // relative to the entries' scale (condition below 1e3)

Eigen::Matrix3d RandomMatrix(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = u(rng);
  return m;
}

TEST(Adjugate3, IsTheDeterminantTimesTheInverseForEigenMatrices) {
  std::mt19937_64 rng(3);
  int tested = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Matrix3d m = RandomMatrix(rng);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m);
    const Eigen::Vector3d s = svd.singularValues();
    if (s(2) < 1e-3 * s(0)) continue;  // the inverse itself is then inaccurate
    ++tested;
    Eigen::Matrix3d g;
    const double det = Adjugate3(m, g);
    const double scale = s(0) * s(0);  // adjugate entries are 2 × 2 minors
    EXPECT_NEAR(det, m.determinant(), kRelTol * s(0) * scale) << k;
    const Eigen::Matrix3d expected = m.determinant() * m.inverse();
    EXPECT_LE((g - expected).cwiseAbs().maxCoeff(), kRelTol * scale) << k << "\n" << m;
  }
  EXPECT_GT(tested, 1500);
}

TEST(Adjugate3, TimesTheMatrixIsTheDeterminantEvenWhenSingular) {
  std::mt19937_64 rng(5);
  for (int k = 0; k < 500; ++k) {
    Eigen::Matrix3d m = RandomMatrix(rng);
    if (k % 2) m.row(2) = 0.5 * m.row(0) - 1.5 * m.row(1);  // rank 2: adj m ≠ 0, det m ≈ 0
    Eigen::Matrix3d g;
    const double det = Adjugate3(m, g);
    const double scale = m.cwiseAbs().maxCoeff();
    const double tol = 1e-14 * scale * scale * scale;
    EXPECT_LE((m * g - det * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), tol) << k;
    EXPECT_LE((g * m - det * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), tol) << k;
    if (k % 2) {
      EXPECT_NEAR(det, 0.0, tol) << k;
      EXPECT_GT(g.cwiseAbs().maxCoeff(), 1e-6) << k;
    }
  }
}

TEST(Adjugate3, PlainArraysAndRowPointersGiveTheBitsOfEigenStorage) {
  std::mt19937_64 rng(9);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Matrix3d m = RandomMatrix(rng);
    double a[3][3], ga[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a[i][j] = m(i, j);
    Eigen::Matrix3d g;
    const double det = Adjugate3(m, g);
    const double(*rows)[3] = a;
    double(*out)[3] = ga;
    EXPECT_EQ(Adjugate3(rows, out), det);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_EQ(ga[i][j], g(i, j)) << k << " " << i << j;
    EXPECT_EQ(Trace3(a), Trace3(m));
    EXPECT_EQ(PrincipalMinorSum3(a), PrincipalMinorSum3(m));
    EXPECT_EQ(Determinant3(a), Determinant3(m));
  }
}

TEST(CharacteristicInvariants3, AreTheSymmetricFunctionsOfTheEigenvalues) {
  std::mt19937_64 rng(13);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Matrix3d m = RandomMatrix(rng);
    const Eigen::Vector3cd l = Eigen::EigenSolver<Eigen::Matrix3d>(m, false).eigenvalues();
    const Invariants3<double> c = CharacteristicInvariants3(m);
    const double scale = std::max(1.0, l.cwiseAbs().maxCoeff());
    const double tol = 1e-10 * scale * scale * scale;
    EXPECT_NEAR(c.tr, (l(0) + l(1) + l(2)).real(), tol) << k;
    EXPECT_NEAR(c.c2, (l(0) * l(1) + l(0) * l(2) + l(1) * l(2)).real(), tol) << k;
    EXPECT_NEAR(c.det, (l(0) * l(1) * l(2)).real(), tol) << k;
    // Eigen's determinant has the same expansion, so the same bits; the trace sums left to
    // right.
    EXPECT_EQ(c.det, m.determinant()) << k;
    EXPECT_EQ(c.tr, (m(0, 0) + m(1, 1)) + m(2, 2)) << k;
  }
}

TEST(KeptRows, AreTheOtherThreeRowsInOrder) {
  for (int drop = 0; drop < 4; ++drop) {
    int j = 0;
    for (int row = 0; row < 4; ++row) {
      if (row == drop) continue;
      ASSERT_LT(j, 3);
      EXPECT_EQ(kKeptRows[drop][j], row) << "drop " << drop;
      ++j;
    }
  }
}

}  // namespace
}  // namespace vergence::geometry
