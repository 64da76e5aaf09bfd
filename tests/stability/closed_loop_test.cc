#include "vergence/stability/closed_loop.h"

#include <gtest/gtest.h>

#include <random>

#include "testing/jacobian.h"
#include "testing/rigs.h"
#include "vergence/stability/criteria.h"

namespace vergence::stability {
namespace {

using control::Reduction;
using geometry::StereoViews;

constexpr double kIdentityTol = 1e-9;
constexpr double kNumericTol = 1e-5;  // relative, numerical differentiation of the loop
constexpr double kBox = 0.12;         // half-width of the random points' box (m)
const Reduction kAll[] = {Reduction::kDrop1, Reduction::kDrop2,    Reduction::kDrop3,
                          Reduction::kDrop4, Reduction::kPosition, Reduction::kFull};

// Cameras separated diagonally (in x and y) so that every row choice keeps depth
// information: with a purely horizontal baseline, dropping y_1x or y_2x leaves an
// ill-conditioned system (a property of those reductions, not of the code).
StereoViews<double> Views(double yaw1, double yaw2, double dx = 0, double pitch = 0) {
  StereoViews<double> v;
  v[0].P = geometry::RotX(pitch + 0.1) * geometry::RotY(-yaw1);
  v[0].c = Eigen::Vector3d(-0.15 + dx, -0.1, 0);
  v[1].P = geometry::RotX(-0.1) * geometry::RotY(-yaw2) * geometry::RotZ(0.02);
  v[1].c = Eigen::Vector3d(0.15, 0.1, 0.005);
  return v;
}

TEST(ClosedLoop, IsIdentityForExactCalibrationForEveryReduction) {
  std::mt19937 rng(1);
  const StereoViews<double> v = Views(0.16, -0.16);
  for (Reduction p : kAll) {
    for (int trial = 0; trial < 50; ++trial) {
      ClosedLoop cl;
      ASSERT_TRUE(ComputeClosedLoop(v, v, p, testing::RandomPoint(&rng, kBox), &cl))
          << control::ToString(p);
      EXPECT_LT((cl.M() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), kIdentityTol)
          << control::ToString(p);
    }
  }
}

// Reduced measurement Π(g(r; views)) for the drop reductions.
Eigen::Vector3d Reduced(const StereoViews<double>& v, const Eigen::Vector3d& r, int drop) {
  Eigen::Vector4d y;
  EXPECT_TRUE(geometry::StereoProject(v, r, &y));
  Eigen::Vector3d out;
  for (int k = 0, i = 0; k < 4; ++k) {
    if (k != drop) out(i++) = y(k);
  }
  return out;
}

// M from numerical derivatives of the loop's pieces: an independent reference for the
// analytic scaled form.
Eigen::Matrix3d ReferenceM(const StereoViews<double>& t, const StereoViews<double>& e, Reduction p,
                           const Eigen::Vector3d& r) {
  Eigen::Vector4d y;
  EXPECT_TRUE(geometry::StereoProject(t, r, &y));
  const int drop = control::DroppedRow(p);
  Eigen::Vector3d r_hat;
  EXPECT_TRUE(geometry::Triangulate(e, y, drop, &r_hat));
  auto g4 = [](const StereoViews<double>& v) {
    return [&v](const Eigen::Vector3d& x) {
      Eigen::Vector4d yy;
      geometry::StereoProject(v, x, &yy);
      return Eigen::VectorXd(yy);
    };
  };
  if (p == Reduction::kPosition) {
    // e = Π(g(r; q); q̂) is the triangulated point; M = d e / d r (the controller's
    // Jacobian of Π∘g at the estimate is the identity).
    auto f = [&](const Eigen::Vector3d& x) {
      Eigen::Vector4d yy;
      geometry::StereoProject(t, x, &yy);
      Eigen::Vector3d rr;
      geometry::Triangulate(e, yy, -1, &rr);
      return Eigen::VectorXd(rr);
    };
    return testing::NumericalJacobian(f, r);
  }
  if (p == Reduction::kFull) {
    const Eigen::MatrixXd J = testing::NumericalJacobian(g4(t), r);
    const Eigen::MatrixXd Jh = testing::NumericalJacobian(g4(e), r_hat);
    return (Jh.transpose() * Jh).inverse() * Jh.transpose() * J;
  }
  auto red = [drop](const StereoViews<double>& v) {
    return [&v, drop](const Eigen::Vector3d& x) { return Eigen::VectorXd(Reduced(v, x, drop)); };
  };
  const Eigen::MatrixXd J = testing::NumericalJacobian(red(t), r);
  const Eigen::MatrixXd Jh = testing::NumericalJacobian(red(e), r_hat);
  return J * Jh.inverse();
}

TEST(ClosedLoop, MatchesNumericalReferenceUnderCalibrationError) {
  std::mt19937 rng(9);
  const StereoViews<double> truth = Views(0.16 + 0.05, -0.16 - 0.03, 0.01, 0.02);
  const StereoViews<double> est = Views(0.16, -0.16);
  for (Reduction p : kAll) {
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3d r = testing::RandomPoint(&rng, kBox);
      ClosedLoop cl;
      ASSERT_TRUE(ComputeClosedLoop(truth, est, p, r, &cl));
      const Eigen::Matrix3d ref = ReferenceM(truth, est, p, r);
      // Similar matrices: compare spectra (sorted), which is what stability depends on.
      const auto a = Eigenvalues3(cl.M());
      const auto b = Eigenvalues3(ref);
      for (int k = 0; k < 3; ++k) {
        EXPECT_LT(std::abs(a[k] - b[k]), kNumericTol * (1 + std::abs(b[k])))
            << control::ToString(p) << " trial " << trial;
      }
    }
  }
}

TEST(ClosedLoop, UndefinedBehindACamera) {
  const StereoViews<double> v = Views(0.16, -0.16);
  ClosedLoop cl;
  for (Reduction p : kAll) {
    EXPECT_FALSE(ComputeClosedLoop(v, v, p, Eigen::Vector3d(0, 0, -0.5), &cl));
  }
}

TEST(Criteria, ClosedFormMatchesEigenvaluesOnRandomMatrices) {
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0, 1);
  int stable3 = 0, stable2 = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) m(i) = n(rng) + (i % 4 == 0 ? 1.0 : 0.0);
    const double d = (trial % 3 == 0 ? -1 : 1) * (0.1 + std::abs(n(rng)));
    const auto ev = Eigenvalues3(m / d);
    const bool ref = ev[0].real() > 0 && ev[1].real() > 0 && ev[2].real() > 0;
    const double margin = std::min({ev[0].real(), ev[1].real(), ev[2].real()});
    if (std::abs(margin) < 1e-9) continue;
    EXPECT_EQ(StableScaled3(m, d), ref) << m << " / " << d;
    stable3 += ref;
    const auto e2 = Eigenvalues2(m.topLeftCorner<2, 2>() / d);
    const bool ref2 = e2[0].real() > 0 && e2[1].real() > 0;
    EXPECT_EQ(StableScaled2(m(0, 0), m(0, 1), m(1, 0), m(1, 1), d), ref2);
    stable2 += ref2;
  }
  // Both outcomes must be exercised for the comparison to mean anything.
  EXPECT_GT(stable3, 1000);
  EXPECT_LT(stable3, 19000);
  EXPECT_GT(stable2, 1000);
}

}  // namespace
}  // namespace vergence::stability
