// The accuracy model against independent references: the closed form of a parallel rig
// (depth σ = √2 Z² σ_px / (f b), lateral Z σ_px / (√2 f)) and Monte Carlo with the real
// nonlinear operations (noisy pixels triangulated, rigs drawn from the covariance, the servo's
// equilibrium solved by Newton's method), within 10 % at several points of the distorted,
// verging paper rig.
#include "vergence/stability/accuracy.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <random>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/control/controller.h"
#include "vergence/geometry/camera.h"
#include "vergence/stability/probability.h"

namespace vergence::stability {
namespace {

constexpr double kMonteCarloTol = 0.10;  // the brief: within 10 %
constexpr int kDraws = 20000;            // σ of a sample std ≈ 1/√(2N) = 0.5 %
constexpr double kClosedFormTol = 1e-4;  // relative; central differences of the camera model

// Two parallel cameras at x = ±b/2 looking along +z, f px, no distortion, 640 x 480.
geometry::Rig ParallelRig(double b, double f) {
  geometry::Rig rig;
  for (int i = 0; i < 2; ++i) {
    geometry::Camera cam;
    cam.name = i == 0 ? "left" : "right";
    cam.c = Eigen::Vector3d((i == 0 ? -0.5 : 0.5) * b, 0, 0);
    cam.K << f, 0, 320, 0, f, 240, 0, 0, 1;
    cam.width = 640;
    cam.height = 480;
    cam.has_intrinsics = cam.has_extrinsics = true;
    rig.cameras.push_back(cam);
  }
  return rig;
}

Eigen::Vector4d Pixels(const geometry::Rig& rig, const Eigen::Vector3d& r) {
  Eigen::Vector4d u;
  for (int i = 0; i < 2; ++i) u.segment<2>(2 * i) = *geometry::ProjectPixel(rig.cameras[i], r);
  return u;
}

// Sample depth and lateral 1σ (mm) of displacements about the depth axis d.
void SampleDepthLateral(const std::vector<Eigen::Vector3d>& dr, const Eigen::Vector3d& d,
                        double* depth, double* lateral) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : dr) mean += v;
  mean /= dr.size();
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const auto& v : dr) c += (v - mean) * (v - mean).transpose();
  c /= dr.size() - 1;
  const Eigen::Vector3d any =
      std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  Eigen::Matrix<double, 3, 2> L;
  L.col(0) = d.cross(any).normalized();
  L.col(1) = d.cross(L.col(0));
  *depth = 1e3 * std::sqrt(d.dot(c * d));
  const Eigen::Matrix2d lat = L.transpose() * c * L;
  *lateral = 1e3 * std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(lat).eigenvalues()(1));
}

// A covariance of the paper rig's calibration: every pose parameter of both cameras (σ about
// 0.05° and 1 mm, correlated), camera 1's focal lengths (0.5 px), and a tool point that the
// model must ignore.
RigCovariance PaperCovariance() {
  RigCovariance cov;
  for (const char* cam : {"left", "right"}) {
    for (const char* p : {"rx", "ry", "rz", "cx", "cy", "cz"}) {
      cov.parameters.push_back(std::string(cam) + "." + p);
    }
  }
  cov.parameters.push_back("left.fx");
  cov.parameters.push_back("left.fy");
  cov.parameters.push_back("tool.x");
  const int n = static_cast<int>(cov.parameters.size());
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i) {
    const double scale = i < 12 ? ((i % 6) < 3 ? 8.7e-4 : 1e-3) : (i < 14 ? 0.5 : 1e-3);
    for (int j = 0; j < n; ++j) A(i, j) = scale * (i == j ? 1.0 : 0.3 * normal(rng)) / 1.3;
  }
  cov.matrix = A * A.transpose();
  return cov;
}

const std::vector<Eigen::Vector3d> kPoints = {
    {0, 0, 0}, {0.05, 0.08, -0.06}, {-0.1, -0.1, 0.1}, {0.2, 0.05, 0.0}};

TEST(Accuracy, ParallelRigMatchesTheClosedForm) {
  const double b = 0.3, f = 1000, sigma = 0.7;
  AccuracyOptions o;
  o.noise_px = sigma;
  const AccuracyModel model(ParallelRig(b, f), nullptr, o);
  for (double Z : {0.5, 1.0, 2.0}) {
    const PointAccuracy p = model.At(Eigen::Vector3d(0, 0, Z));
    ASSERT_TRUE(p.valid);
    EXPECT_EQ(p.reason, control::PointStatus::kOk);
    EXPECT_TRUE(p.visible);
    const double depth = 1e3 * std::sqrt(2.0) * Z * Z * sigma / (f * b);
    const double lateral = 1e3 * Z * sigma / (std::sqrt(2.0) * f);
    EXPECT_NEAR(p.depth_px_mm, depth, kClosedFormTol * depth) << Z;
    EXPECT_NEAR(p.lateral_px_mm, lateral, kClosedFormTol * lateral) << Z;
    // Without a covariance the total is the pixel part and the calibration part is absent.
    EXPECT_DOUBLE_EQ(p.depth_total_mm, p.depth_px_mm);
    EXPECT_TRUE(std::isnan(p.depth_cal_mm));
    // Depth axis: straight ahead.
    EXPECT_NEAR(p.depth_axis.z(), 1.0, 1e-12);
  }
}

// The paper's one-pixel analysis on this rig (docs/method.md §10: ≈2.8 mm in depth, ≈0.94 mm
// lateral for a one-pixel error in one image) is the same geometry: with σ = 1 px on every
// coordinate the disparity has σ √2 px, so depth 1σ ≈ 2.8 √2 mm and lateral (the mean of two
// rays) ≈ 0.94 / √2 mm at the target.
TEST(Accuracy, PaperRigAgreesWithTheOnePixelAnalysis) {
  const AccuracyModel model(testing::PaperRig(), nullptr, {});
  const PointAccuracy p = model.At(Eigen::Vector3d::Zero());
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.depth_px_mm, 2.8 * std::sqrt(2.0), 0.1 * 2.8 * std::sqrt(2.0));
  EXPECT_NEAR(p.lateral_px_mm, 0.94 / std::sqrt(2.0), 0.1 * 0.94 / std::sqrt(2.0));
}

TEST(Accuracy, PixelNoiseMatchesMonteCarlo) {
  const geometry::Rig rig = testing::PaperRig();  // distorted, verging on the origin
  AccuracyOptions o;
  o.noise_px = 1.0;
  const AccuracyModel model(rig, nullptr, o);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  for (const Eigen::Vector3d& r : kPoints) {
    const PointAccuracy p = model.At(r);
    ASSERT_TRUE(p.valid) << r.transpose();
    const Eigen::Vector4d u = Pixels(rig, r);
    std::vector<Eigen::Vector3d> dr;
    for (int s = 0; s < kDraws; ++s) {
      Eigen::Vector4d noisy = u;
      for (int k = 0; k < 4; ++k) noisy(k) += o.noise_px * normal(rng);
      Eigen::Vector3d r_hat;
      ASSERT_TRUE(TriangulatePixels(rig, noisy, &r_hat));
      dr.push_back(r_hat - r);
    }
    double depth, lateral;
    SampleDepthLateral(dr, p.depth_axis, &depth, &lateral);
    EXPECT_NEAR(p.depth_px_mm, depth, kMonteCarloTol * depth) << r.transpose();
    EXPECT_NEAR(p.lateral_px_mm, lateral, kMonteCarloTol * lateral) << r.transpose();
    // Not vacuous: depth is the poorly measured direction of a 0.3 m baseline at 0.9 m.
    EXPECT_GT(p.depth_px_mm, 2 * p.lateral_px_mm);
  }
}

TEST(Accuracy, CalibrationAndTotalMatchMonteCarlo) {
  const geometry::Rig rig = testing::PaperRig();
  const RigCovariance cov = PaperCovariance();
  AccuracyOptions o;
  o.noise_px = 0.5;
  const AccuracyModel model(rig, &cov, o);
  EXPECT_EQ(model.used_parameters().size(), 14u);
  ASSERT_EQ(model.ignored_parameters().size(), 1u);
  EXPECT_EQ(model.ignored_parameters()[0], "tool.x");
  // Draws δ ~ N(0, Σ) through the probability maps' own rig perturbation.
  const Eigen::MatrixXd L = cov.matrix.llt().matrixL();
  std::mt19937_64 rng(12);
  std::normal_distribution<double> normal;
  for (const Eigen::Vector3d& r : kPoints) {
    const PointAccuracy p = model.At(r);
    ASSERT_TRUE(p.valid);
    const Eigen::Vector4d u = Pixels(rig, r);
    std::vector<Eigen::Vector3d> cal, total;
    Eigen::VectorXd z(cov.parameters.size());
    for (int s = 0; s < kDraws; ++s) {
      for (int k = 0; k < z.size(); ++k) z(k) = normal(rng);
      const geometry::Rig drawn = ApplyCovarianceDelta(rig, cov, L * z);
      Eigen::Vector3d a, b;
      ASSERT_TRUE(TriangulatePixels(drawn, u, &a));
      Eigen::Vector4d noisy = u;
      for (int k = 0; k < 4; ++k) noisy(k) += o.noise_px * normal(rng);
      ASSERT_TRUE(TriangulatePixels(drawn, noisy, &b));
      cal.push_back(a - r);
      total.push_back(b - r);
    }
    double depth, lateral;
    SampleDepthLateral(cal, p.depth_axis, &depth, &lateral);
    EXPECT_NEAR(p.depth_cal_mm, depth, kMonteCarloTol * depth) << r.transpose();
    EXPECT_NEAR(p.lateral_cal_mm, lateral, kMonteCarloTol * lateral) << r.transpose();
    SampleDepthLateral(total, p.depth_axis, &depth, &lateral);
    EXPECT_NEAR(p.depth_total_mm, depth, kMonteCarloTol * depth) << r.transpose();
    EXPECT_NEAR(p.lateral_total_mm, lateral, kMonteCarloTol * lateral) << r.transpose();
    // The calibration's share is not negligible here (the test would not see it otherwise).
    EXPECT_GT(p.depth_cal_mm, 0.3 * p.depth_px_mm);
    EXPECT_GT(p.depth_total_mm, p.depth_px_mm);
  }
}

// The set point the servo settles at with a noisy image error: drop-k Π(u(r') − u(r) − n) = 0
// by Newton's method, full (drop < 0) Jᵀ(u(r') − u(r) − n) = 0 by Gauss-Newton, with a
// numerical Jacobian.
Eigen::Vector3d ServoEquilibrium(const geometry::Rig& rig, const Eigen::Vector3d& r, int drop,
                                 const Eigen::Vector4d& n) {
  const Eigen::Vector4d target = Pixels(rig, r) + n;
  Eigen::Vector3d x = r;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector4d res = Pixels(rig, x) - target;
    Eigen::Matrix<double, 4, 3> J;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[k] = 1e-7;
      J.col(k) = (Pixels(rig, x + e) - Pixels(rig, x - e)) / 2e-7;
    }
    Eigen::Vector3d step;
    if (drop < 0) {
      step = (J.transpose() * J).ldlt().solve(J.transpose() * res);
    } else {
      Eigen::Vector3d kept;
      for (int k = 0, j = 0; k < 4; ++k) {
        if (k != drop) kept(j++) = res(k);
      }
      step = control::KeepRows(J, drop).partialPivLu().solve(kept);
    }
    x -= step;
    if (step.norm() < 1e-13) break;
  }
  return x;
}

TEST(Accuracy, ServoPrecisionMatchesMonteCarlo) {
  const geometry::Rig rig = testing::PaperRig();
  AccuracyOptions o;
  o.noise_px = 1.0;
  // The paper rig's baseline is along the images' x: a reduction that drops a u row keeps two
  // nearly parallel v rows (singular on the plane through both centres and the target).
  for (control::Reduction p :
       {control::Reduction::kDrop4, control::Reduction::kDrop2, control::Reduction::kFull}) {
    o.projection = p;
    const AccuracyModel model(rig, nullptr, o);
    const int drop = control::DroppedRow(p);
    std::mt19937_64 rng(13);
    std::normal_distribution<double> normal;
    for (const Eigen::Vector3d& r : kPoints) {
      const PointAccuracy a = model.At(r);
      ASSERT_TRUE(a.valid);
      Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
      constexpr int kServoDraws = 5000;
      for (int s = 0; s < kServoDraws; ++s) {
        Eigen::Vector4d n;
        for (int k = 0; k < 4; ++k) n(k) = o.noise_px * normal(rng);
        const Eigen::Vector3d d = ServoEquilibrium(rig, r, drop, n) - r;
        c += d * d.transpose();
      }
      c /= kServoDraws;
      const double sample =
          1e3 * std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c).eigenvalues()(2));
      EXPECT_NEAR(a.servo_precision_mm, sample, kMonteCarloTol * sample)
          << control::ToString(p) << " " << r.transpose();
    }
  }
}

TEST(Accuracy, DegeneratePointsAreInvalidWithTheirReason) {
  const geometry::Rig rig = testing::PaperRig();
  const AccuracyModel model(rig, nullptr, {});
  const Eigen::Vector3d c1 = rig.cameras[0].c, c2 = rig.cameras[1].c;
  const PointAccuracy behind = model.At(c1 - 0.3 * rig.cameras[0].OpticalAxis());
  EXPECT_FALSE(behind.valid);
  EXPECT_FALSE(behind.visible);
  EXPECT_EQ(behind.reason, control::PointStatus::kBehindCamera);
  EXPECT_TRUE(std::isnan(behind.depth_total_mm));
  const PointAccuracy baseline = model.At(0.5 * (c1 + c2));
  EXPECT_FALSE(baseline.valid);
  EXPECT_EQ(baseline.reason, control::PointStatus::kSingularTriangulation);
  // Drop1 keeps both v rows, parallel at the target (v = 0 in both images): the servo's
  // matrix is singular there.
  AccuracyOptions drop1;
  drop1.projection = control::Reduction::kDrop1;
  const PointAccuracy singular = AccuracyModel(rig, nullptr, drop1).At(Eigen::Vector3d::Zero());
  EXPECT_FALSE(singular.valid);
  EXPECT_EQ(singular.reason, control::PointStatus::kSingularInteraction);
  // In front of both cameras but outside their images: valid, not visible.
  const PointAccuracy outside = model.At(Eigen::Vector3d(0, 0.6, 0));
  EXPECT_TRUE(outside.valid);
  EXPECT_FALSE(outside.visible);
}

TEST(Accuracy, BadInputIsRefused) {
  const geometry::Rig rig = testing::PaperRig();
  AccuracyOptions o;
  o.noise_px = 0;
  testing::ExpectInputError([&] { AccuracyModel(rig, nullptr, o); }, "noise");
  geometry::Rig no_k = testing::PlanarRig(0.3, 0, 0);
  testing::ExpectInputError([&] { AccuracyModel(no_k, nullptr, {}); }, "no intrinsics");
  RigCovariance tool_only;
  tool_only.parameters = {"tool.x"};
  tool_only.matrix = Eigen::MatrixXd::Identity(1, 1);
  testing::ExpectInputError([&] { AccuracyModel(rig, &tool_only, {}); }, "no rig parameter");
}

}  // namespace
}  // namespace vergence::stability
