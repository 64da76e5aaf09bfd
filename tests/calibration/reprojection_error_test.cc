// The cost functions' automatic derivatives against numerical ones (ceres::GradientChecker),
// the rotation manifold, and the initialisers.
#include "vergence/calibration/reprojection_error.h"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "testing/rigs.h"
#include "vergence/calibration/initialise.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/camera.h"

namespace vergence::calibration {
namespace {

constexpr double kGradientTol = 1e-7;    // relative, GradientChecker
constexpr double kProjectionTol = 1e-9;  // px

geometry::Camera LeftCamera() { return testing::PaperRig().cameras[0]; }

TEST(ReprojectionError, MatchesTheGeometryModulesProjection) {
  geometry::Camera cam = LeftCamera();
  cam.distortion = {-0.05, 0.01, 0.001, -0.002, 0.003};
  const Eigen::Quaterniond q(cam.R);
  const double qq[4] = {q.w(), q.x(), q.y(), q.z()};
  const std::array<double, 8> d8 = {-0.05, 0.01, 0.001, -0.002, 0.003, 0, 0, 0};
  const double tool[3] = {0.01, -0.02, 0.03};
  const Eigen::Quaterniond Q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d x(0.05, -0.03, 0.08);
  const Eigen::Vector3d r = x + Q * Eigen::Vector3d(tool[0], tool[1], tool[2]);
  const Eigen::Vector2d expected = *geometry::ProjectPixel(cam, r);
  PoseReprojectionError f(Eigen::Vector2d::Zero(), x, Q, cam.K, d8);
  double res[2];
  ASSERT_TRUE(f(qq, cam.c.data(), tool, res));
  EXPECT_NEAR(res[0], expected.x(), kProjectionTol);
  EXPECT_NEAR(res[1], expected.y(), kProjectionTol);
}

TEST(ReprojectionError, GradientCheckerAcceptsBothFunctors) {
  const geometry::Camera cam = LeftCamera();
  const Eigen::Quaterniond q(cam.R);
  double qq[4] = {q.w(), q.x(), q.y(), q.z()};
  double c[3] = {cam.c.x(), cam.c.y(), cam.c.z()};
  double k[4] = {961.5, 960.0, 320.0, 240.0};
  double d[5] = {-0.05, 0.01, 0.001, -0.002, 0.003};
  double tool[3] = {0.01, -0.02, 0.03};
  const Eigen::Quaterniond Q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d x(0.05, -0.03, 0.08);
  const Eigen::Vector2d obs(300.0, 250.0);
  RotationManifold manifold;
  ceres::NumericDiffOptions nd;
  {
    std::unique_ptr<ceres::CostFunction> cost(PoseReprojectionError::Create(
        obs, x, Q, cam.K, {-0.05, 0.01, 0.001, -0.002, 0.003, 0, 0, 0}));
    const std::vector<const ceres::Manifold*> manifolds = {&manifold, nullptr, nullptr};
    ceres::GradientChecker checker(cost.get(), &manifolds, nd);
    ceres::GradientChecker::ProbeResults results;
    const double* params[3] = {qq, c, tool};
    EXPECT_TRUE(checker.Probe(params, kGradientTol, &results)) << results.error_log;
  }
  {
    std::unique_ptr<ceres::CostFunction> cost(
        FullReprojectionError::Create(obs, x, Q, 0.0, {0, 0, 0}));
    const std::vector<const ceres::Manifold*> manifolds = {&manifold, nullptr, nullptr, nullptr,
                                                           nullptr};
    ceres::GradientChecker checker(cost.get(), &manifolds, nd);
    ceres::GradientChecker::ProbeResults results;
    const double* params[5] = {qq, c, k, d, tool};
    EXPECT_TRUE(checker.Probe(params, kGradientTol, &results)) << results.error_log;
  }
}

// The board functor: the geometry module's projection of x + Q (R_b X + t_b), and its
// derivatives against numerical ones with both rotations on the manifold.
TEST(ReprojectionError, BoardFunctorMatchesTheProjectionAndItsGradient) {
  geometry::Camera cam = LeftCamera();
  cam.distortion = {-0.05, 0.01, 0.001, -0.002, 0.003};
  const Eigen::Quaterniond q(cam.R);
  double qq[4] = {q.w(), q.x(), q.y(), q.z()};
  double c[3] = {cam.c.x(), cam.c.y(), cam.c.z()};
  double k[4] = {cam.K(0, 0), cam.K(1, 1), cam.K(0, 2), cam.K(1, 2)};
  double d[5] = {-0.05, 0.01, 0.001, -0.002, 0.003};
  const Eigen::Quaterniond b(Eigen::AngleAxisd(0.3, Eigen::Vector3d(-1, 2, 0.5).normalized()));
  double bq[4] = {b.w(), b.x(), b.y(), b.z()};
  double bt[3] = {0.01, -0.02, 0.06};
  const Eigen::Vector3d X(0.105, 0.07, 0.0);
  const Eigen::Quaterniond Q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d x(0.05, -0.03, 0.08);
  const Eigen::Vector3d r = x + Q * (b * X + Eigen::Vector3d(bt[0], bt[1], bt[2]));
  const Eigen::Vector2d expected = *geometry::ProjectPixel(cam, r);
  std::unique_ptr<ceres::CostFunction> cost(
      BoardReprojectionError::Create(Eigen::Vector2d::Zero(), x, Q, 0.0, {0, 0, 0}, X));
  const double* params[6] = {qq, c, k, d, bq, bt};
  double res[2];
  ASSERT_TRUE(cost->Evaluate(params, res, nullptr));
  EXPECT_NEAR(res[0], expected.x(), kProjectionTol);
  EXPECT_NEAR(res[1], expected.y(), kProjectionTol);
  RotationManifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold, nullptr,   nullptr,
                                                         nullptr,   &manifold, nullptr};
  ceres::GradientChecker checker(cost.get(), &manifolds, ceres::NumericDiffOptions{});
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params, kGradientTol, &results)) << results.error_log;
}

TEST(ReprojectionError, AnalyticJacobiansMatchAutomaticOnTheManifold) {
  constexpr double kTol = 1e-8;  // relative to the Jacobian's size
  const geometry::Camera cam = LeftCamera();
  const std::array<double, 8> d8 = {-0.05, 0.01, 0.001, -0.002, 0.003, 0.001, -0.002, 0.0005};
  const Eigen::Quaterniond Q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d x(0.05, -0.03, 0.08);
  const Eigen::Vector2d obs(300.0, 250.0);
  // Off the nominal pose, so that nothing is special.
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, -0.2, 0.9).normalized())) *
      Eigen::Quaterniond(cam.R);
  double qq[4] = {q.w(), q.x(), q.y(), q.z()};
  double c[3] = {cam.c.x() + 0.01, cam.c.y(), cam.c.z() - 0.02};
  double tool[3] = {0.01, -0.02, 0.03};
  const double* params[3] = {qq, c, tool};
  std::unique_ptr<ceres::CostFunction> autodiff(
      PoseReprojectionError::Create(obs, x, Q, cam.K, d8));
  PoseReprojectionErrorAnalytic analytic(obs, x, Q, cam.K, d8);
  double ra[2], rb[2];
  double ja0[8], ja1[6], ja2[6], jb0[8], jb1[6], jb2[6];
  double* ja[3] = {ja0, ja1, ja2};
  double* jb[3] = {jb0, jb1, jb2};
  ASSERT_TRUE(autodiff->Evaluate(params, ra, ja));
  ASSERT_TRUE(analytic.Evaluate(params, rb, jb));
  EXPECT_NEAR(ra[0], rb[0], kProjectionTol);
  EXPECT_NEAR(ra[1], rb[1], kProjectionTol);
  RotationManifold manifold;
  double plus_jac[12];
  manifold.PlusJacobian(qq, plus_jac);
  const Eigen::Map<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> L(plus_jac);
  const Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> Ja(ja0), Jb(jb0);
  const Eigen::Matrix<double, 2, 3> la = Ja * L, lb = Jb * L;
  EXPECT_LT((la - lb).norm(), kTol * la.norm()) << la << "\n" << lb;
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(ja1[k], jb1[k], kTol * 1e3) << k;
    EXPECT_NEAR(ja2[k], jb2[k], kTol * 1e3) << k;
  }
  // And GradientChecker accepts it against numerical derivatives. At this off-nominal point its
  // finite differences limit the agreement to ~1e-4 relative on one small entry (the automatic
  // derivatives show the same discrepancy against them, and agree with the hand-derived ones
  // to 1e-8 above), hence kFiniteDifferenceTol here.
  constexpr double kFiniteDifferenceTol = 1e-4;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold, nullptr, nullptr};
  const PoseReprojectionErrorAnalytic plain(obs, x, Q, cam.K,
                                            {-0.05, 0.01, 0.001, -0.002, 0.003, 0, 0, 0});
  ceres::GradientChecker checker(&plain, &manifolds, ceres::NumericDiffOptions());
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params, kFiniteDifferenceTol, &results)) << results.error_log;
  std::unique_ptr<ceres::CostFunction> ad(PoseReprojectionError::Create(
      obs, x, Q, cam.K, {-0.05, 0.01, 0.001, -0.002, 0.003, 0, 0, 0}));
  ceres::GradientChecker checker2(ad.get(), &manifolds, ceres::NumericDiffOptions());
  EXPECT_TRUE(checker2.Probe(params, kFiniteDifferenceTol, &results)) << results.error_log;
}

TEST(RotationManifold, PlusIsALeftRotationByTheFullAngle) {
  const RotationManifoldFunctor f;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 0.6, 0.8)));
  const double x[4] = {q.w(), q.x(), q.y(), q.z()};
  const double delta[3] = {0.01, -0.02, 0.03};
  double y[4];
  f.Plus(x, delta, y);
  const Eigen::Vector3d dv(delta[0], delta[1], delta[2]);
  const Eigen::Quaterniond expected =
      Eigen::Quaterniond(Eigen::AngleAxisd(dv.norm(), dv.normalized())) * q;
  EXPECT_NEAR(Eigen::Quaterniond(y[0], y[1], y[2], y[3]).angularDistance(expected), 0, 1e-12);
  double back[3];
  f.Minus(y, x, back);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], delta[k], 1e-12);
}

// The pose OpenCV reports for a camera (rvec = Rodrigues(R), t = −R c: x_cam = R x + t) gives
// back that camera, and the camera projects points where cv::projectPoints does with that pose.
TEST(Initialise, CameraFromOpenCvPoseIsTheCameraOfTheWorldToCameraTransform) {
  geometry::Camera cam = LeftCamera();
  cam.distortion.clear();
  cv::Mat R(3, 3, CV_64F), rvec, K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      R.at<double>(r, c) = cam.R(r, c);
      K.at<double>(r, c) = cam.K(r, c);
    }
  }
  cv::Rodrigues(R, rvec);
  const Eigen::Vector3d t = -cam.R * cam.c;
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  geometry::Camera intrinsics = cam;
  intrinsics.R.setIdentity();
  intrinsics.c.setZero();
  intrinsics.has_extrinsics = false;
  const geometry::Camera back = CameraFromOpenCvPose(intrinsics, rvec, tvec);
  EXPECT_TRUE(back.has_extrinsics);
  EXPECT_LT((back.R - cam.R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((back.c - cam.c).norm(), 1e-12 * (1 + cam.c.norm()));
  EXPECT_EQ(back.K, cam.K);
  std::vector<cv::Point3d> obj;
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20; ++i) {
    pts.emplace_back(0.1 * std::sin(i * 1.3), 0.1 * std::cos(i * 0.7), 0.1 * std::sin(i * 2.1));
    obj.emplace_back(pts.back().x(), pts.back().y(), pts.back().z());
  }
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, rvec, tvec, K, cv::Mat(), img);
  for (int i = 0; i < 20; ++i) {
    const auto px = geometry::ProjectPixel(back, pts[i]);
    ASSERT_TRUE(px.has_value()) << i;
    EXPECT_NEAR(px->x(), img[i].x, 1e-8) << i;
    EXPECT_NEAR(px->y(), img[i].y, 1e-8) << i;
  }
}

TEST(Initialise, DltAndPnpRecoverTheCameraFromExactPairs) {
  const geometry::Camera cam = [] {
    geometry::Camera c = LeftCamera();
    c.distortion.clear();
    return c;
  }();
  std::vector<Eigen::Vector3d> pts;
  std::vector<Eigen::Vector2d> px;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d r(0.1 * std::sin(i * 1.3), 0.1 * std::cos(i * 0.7),
                            0.1 * std::sin(i * 2.1));
    pts.push_back(r);
    px.push_back(*geometry::ProjectPixel(cam, r));
  }
  px[3] += Eigen::Vector2d(30, -20);  // one gross outlier
  std::vector<uint8_t> inl;
  const auto dlt = InitialiseDlt(pts, px, PoseInitOptions{}, &inl);
  ASSERT_TRUE(dlt.has_value());
  EXPECT_EQ(inl[3], 0);
  EXPECT_LT((dlt->K - cam.K).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(RotationErrorDeg(*dlt, cam), 1e-6);
  EXPECT_LT(CentreError(*dlt, cam), 1e-8);
  const auto pnp = InitialisePnp(cam, pts, px, PoseInitOptions{}, &inl);
  ASSERT_TRUE(pnp.has_value());
  EXPECT_EQ(inl[3], 0);
  EXPECT_LT(RotationErrorDeg(*pnp, cam), 1e-4);
  EXPECT_LT(CentreError(*pnp, cam), 1e-6);
  // Coplanar points: no DLT.
  for (Eigen::Vector3d& p : pts) p.z() = 0;
  EXPECT_FALSE(InitialiseDlt(pts, px, PoseInitOptions{}).has_value());
}

}  // namespace
}  // namespace vergence::calibration
