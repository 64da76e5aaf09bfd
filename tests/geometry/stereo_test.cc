#include "vergence/geometry/stereo.h"

#include <gtest/gtest.h>

#include <random>

#include "testing/jacobian.h"
#include "testing/rigs.h"

namespace vergence::geometry {
namespace {

constexpr double kJacobianTol = 1e-6;  // relative, central differences
constexpr double kRoundTripTol = 1e-9;

using testing::RandomPoint;
using testing::RandomViews;

TEST(StereoProject, JacobianMatchesCentralDifferences) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    const StereoViews<double> v = RandomViews(&rng, trial % 2 == 1);
    const Eigen::Vector3d r = RandomPoint(&rng);
    Eigen::Vector4d y;
    Eigen::Matrix<double, 4, 3> J;
    ASSERT_TRUE(StereoProject(v, r, &y, &J));
    int failed = 0;
    const Eigen::MatrixXd Jn = testing::NumericalJacobian(
        [&](const Eigen::Vector3d& x) {
          Eigen::Vector4d yx;
          failed += !StereoProject(v, x, &yx);
          return yx;
        },
        r, 1e-6);
    ASSERT_EQ(failed, 0);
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
    int failed = 0;
    const Eigen::MatrixXd Dn = testing::NumericalJacobian(
        [&](const Eigen::Vector4d& yy) {
          Eigen::Vector3d rr;
          failed += !Triangulate(v, yy, -1, &rr);
          return rr;
        },
        y, 1e-7);
    ASSERT_EQ(failed, 0);
    EXPECT_LT((D - Dn).norm() / D.norm(), kJacobianTol) << "trial " << trial;
  }
}

}  // namespace
}  // namespace vergence::geometry
