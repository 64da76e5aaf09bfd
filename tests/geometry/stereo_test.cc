#include "vergence/geometry/stereo.h"

#include <gtest/gtest.h>

#include <random>

namespace vergence::geometry {
namespace {

constexpr double kJacobianTol = 1e-6;  // relative, central differences
constexpr double kRoundTripTol = 1e-9;

// A random converging stereo pair: centres ~0.3 m apart, looking at a workspace ~0.9 m
// away, with small random rotations; optionally with non-orthonormal projection rows
// (an intrinsics mismatch K_hat^-1 K).
StereoViews<double> RandomViews(std::mt19937* rng, bool skew_rows = false) {
  std::uniform_real_distribution<double> u(-1, 1);
  StereoViews<double> v;
  for (int i = 0; i < 2; ++i) {
    Camera cam;
    cam.c =
        Eigen::Vector3d((i == 0 ? -0.15 : 0.15) + 0.02 * u(*rng), 0.02 * u(*rng), 0.02 * u(*rng));
    cam.R = RotZ(0.05 * u(*rng)) * RotX(0.05 * u(*rng)) *
            RotY((i == 0 ? -1 : 1) * 0.16 + 0.05 * u(*rng));
    v[i].P = cam.R;
    v[i].c = cam.c;
    if (skew_rows) {
      Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
      k(0, 0) = 1 + 0.05 * u(*rng);
      k(1, 1) = 1 + 0.05 * u(*rng);
      k(0, 2) = 0.01 * u(*rng);
      k(1, 2) = 0.01 * u(*rng);
      v[i].P = k * cam.R;
    }
  }
  return v;
}

Eigen::Vector3d RandomPoint(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  return Eigen::Vector3d(0.15 * u(*rng), 0.15 * u(*rng), 0.9 + 0.15 * u(*rng));
}

TEST(StereoProject, JacobianMatchesCentralDifferences) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    const StereoViews<double> v = RandomViews(&rng, trial % 2 == 1);
    const Eigen::Vector3d r = RandomPoint(&rng);
    Eigen::Vector4d y;
    Eigen::Matrix<double, 4, 3> J;
    ASSERT_TRUE(StereoProject(v, r, &y, &J));
    Eigen::Matrix<double, 4, 3> Jn;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d rp = r, rm = r;
      rp(k) += h;
      rm(k) -= h;
      Eigen::Vector4d yp, ym;
      ASSERT_TRUE(StereoProject(v, rp, &yp));
      ASSERT_TRUE(StereoProject(v, rm, &ym));
      Jn.col(k) = (yp - ym) / (2 * h);
    }
    EXPECT_LT((J - Jn).norm() / J.norm(), kJacobianTol) << "trial " << trial;
  }
}

TEST(StereoProject, MatchesPaperFormulaForNormalisedCoordinates) {
  std::mt19937 rng(3);
  const StereoViews<double> v = RandomViews(&rng);
  const Eigen::Vector3d r = RandomPoint(&rng);
  Eigen::Vector4d y;
  ASSERT_TRUE(StereoProject(v, r, &y));
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d d = r - v[i].c;
    EXPECT_NEAR(y(2 * i), d.dot(v[i].P.row(0)) / d.dot(v[i].P.row(2)), 1e-15);
    EXPECT_NEAR(y(2 * i + 1), d.dot(v[i].P.row(1)) / d.dot(v[i].P.row(2)), 1e-15);
  }
}

TEST(StereoProject, RejectsPointBehindACamera) {
  std::mt19937 rng(5);
  const StereoViews<double> v = RandomViews(&rng);
  Eigen::Vector4d y;
  EXPECT_FALSE(StereoProject(v, Eigen::Vector3d(0, 0, -0.5), &y));
}

TEST(Triangulate, RoundTripForEveryRowChoice) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const StereoViews<double> v = RandomViews(&rng, trial % 2 == 1);
    const Eigen::Vector3d r = RandomPoint(&rng);
    Eigen::Vector4d y;
    ASSERT_TRUE(StereoProject(v, r, &y));
    for (int drop = -1; drop < 4; ++drop) {
      Eigen::Vector3d r_hat;
      ASSERT_TRUE(Triangulate(v, y, drop, &r_hat)) << "drop " << drop;
      EXPECT_LT((r_hat - r).norm(), kRoundTripTol) << "drop " << drop << " trial " << trial;
    }
  }
}

TEST(Triangulate, DetectsPointCollinearWithCentres) {
  StereoViews<double> v;
  v[0].P = RotY(-0.3);
  v[0].c = Eigen::Vector3d(-1, 0, 0);
  v[1].P = RotY(-0.3);
  v[1].c = Eigen::Vector3d(1, 0, 0);
  // A point on the baseline's extension (x = 3) is seen by both cameras (axes turned
  // toward +x) but the two rays coincide: rank loss.
  const Eigen::Vector3d r(3, 0, 0);
  Eigen::Vector4d y;
  ASSERT_TRUE(StereoProject(v, r, &y));
  for (int drop = -1; drop < 4; ++drop) {
    Eigen::Vector3d r_hat;
    EXPECT_FALSE(Triangulate(v, y, drop, &r_hat)) << "drop " << drop;
  }
}

TEST(Triangulate, CoincidentCentresAreRankDeficient) {
  StereoViews<double> v;
  v[0].P = RotY(0.1);
  v[1].P = RotY(-0.1);
  const Eigen::Vector3d r(0.05, 0.02, 1.0);
  Eigen::Vector4d y;
  ASSERT_TRUE(StereoProject(v, r, &y));
  Eigen::Vector3d r_hat;
  EXPECT_FALSE(Triangulate(v, y, -1, &r_hat));
}

TEST(TriangulationJacobian, MatchesCentralDifferencesOffTheConsistentSet) {
  std::mt19937 rng(23);
  std::normal_distribution<double> noise(0, 0.01);
  for (int trial = 0; trial < 100; ++trial) {
    const StereoViews<double> v = RandomViews(&rng);
    Eigen::Vector4d y;
    ASSERT_TRUE(StereoProject(v, RandomPoint(&rng), &y));
    for (int k = 0; k < 4; ++k) y(k) += noise(rng);  // rays no longer meet: residual != 0
    Eigen::Vector3d r_hat;
    Eigen::Matrix<double, 3, 4> D;
    ASSERT_TRUE(TriangulationJacobian(v, y, &r_hat, &D));
    Eigen::Vector3d r_ls;
    ASSERT_TRUE(Triangulate(v, y, -1, &r_ls));
    EXPECT_LT((r_hat - r_ls).norm(), 1e-12);
    Eigen::Matrix<double, 3, 4> Dn;
    const double h = 1e-7;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector4d yp = y, ym = y;
      yp(k) += h;
      ym(k) -= h;
      Eigen::Vector3d rp, rm;
      ASSERT_TRUE(Triangulate(v, yp, -1, &rp));
      ASSERT_TRUE(Triangulate(v, ym, -1, &rm));
      Dn.col(k) = (rp - rm) / (2 * h);
    }
    EXPECT_LT((D - Dn).norm() / D.norm(), kJacobianTol) << "trial " << trial;
  }
}

}  // namespace
}  // namespace vergence::geometry
