#include "vergence/calibration/initialise.h"

#include <Eigen/Dense>
#include <algorithm>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

namespace vergence::calibration {
namespace {

using Matrix34 = Eigen::Matrix<double, 3, 4>;

// Normalising similarity for 3-D points (mean 0, mean distance √3) and pixels (√2).
template <int N>
Eigen::Matrix<double, N + 1, N + 1> Normaliser(const std::vector<Eigen::Matrix<double, N, 1>>& v,
                                               const std::vector<int>& idx) {
  Eigen::Matrix<double, N, 1> mean = Eigen::Matrix<double, N, 1>::Zero();
  for (int i : idx) mean += v[i];
  mean /= static_cast<double>(idx.size());
  double dist = 0;
  for (int i : idx) dist += (v[i] - mean).norm();
  dist /= static_cast<double>(idx.size());
  const double s = dist > 0 ? std::sqrt(static_cast<double>(N)) / dist : 1.0;
  Eigen::Matrix<double, N + 1, N + 1> T = Eigen::Matrix<double, N + 1, N + 1>::Identity();
  T.template topLeftCorner<N, N>() *= s;
  T.template topRightCorner<N, 1>() = -s * mean;
  return T;
}

std::optional<Matrix34> Dlt(const std::vector<Eigen::Vector3d>& X,
                            const std::vector<Eigen::Vector2d>& x, const std::vector<int>& idx) {
  if (idx.size() < 6) return std::nullopt;
  const Eigen::Matrix4d T3 = Normaliser<3>(X, idx);
  const Eigen::Matrix3d T2 = Normaliser<2>(x, idx);
  Eigen::MatrixXd A(2 * idx.size(), 12);
  for (size_t k = 0; k < idx.size(); ++k) {
    const Eigen::Vector4d Xh = T3 * X[idx[k]].homogeneous();
    const Eigen::Vector3d xh = T2 * x[idx[k]].homogeneous();
    A.row(2 * k) << Xh.transpose(), Eigen::RowVector4d::Zero(), -xh.x() * Xh.transpose();
    A.row(2 * k + 1) << Eigen::RowVector4d::Zero(), Xh.transpose(), -xh.y() * Xh.transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd s = svd.singularValues();
  // Degenerate (coplanar or collinear points): a second null direction.
  if (!(s(10) > 1e-9 * s(0))) return std::nullopt;
  const Eigen::VectorXd p = svd.matrixV().col(11);
  Matrix34 Pn;
  Pn << p.segment<4>(0).transpose(), p.segment<4>(4).transpose(), p.segment<4>(8).transpose();
  const Matrix34 P = T2.inverse() * Pn * T3;
  if (!P.allFinite()) return std::nullopt;
  return P;
}

double ReprojectionError(const Matrix34& P, const Eigen::Vector3d& X, const Eigen::Vector2d& x) {
  const Eigen::Vector3d h = P * X.homogeneous();
  if (!(std::abs(h.z()) > 0)) return INFINITY;
  return (h.hnormalized() - x).norm();
}

// P = K R [I | -c]; nullopt when M = P[:, :3] is singular.
std::optional<geometry::Camera> Decompose(Matrix34 P) {
  Eigen::Matrix3d M = P.leftCols<3>();
  const double det = M.determinant();
  if (!(std::abs(det) > 0) || !std::isfinite(det)) return std::nullopt;
  if (det < 0) {
    P = -P;
    M = -M;
  }
  // RQ via QR of the row-reversed transpose.
  Eigen::Matrix3d J;
  J << 0, 0, 1, 0, 1, 0, 1, 0, 0;
  Eigen::HouseholderQR<Eigen::Matrix3d> qr((J * M).transpose());
  const Eigen::Matrix3d Q = qr.householderQ();
  const Eigen::Matrix3d U = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d K = J * U.transpose() * J;
  Eigen::Matrix3d R = J * Q.transpose();
  for (int i = 0; i < 3; ++i) {
    if (K(i, i) < 0) {
      K.col(i) *= -1;
      R.row(i) *= -1;
    }
  }
  if (R.determinant() < 0) return std::nullopt;  // cannot happen with det M > 0
  geometry::Camera cam;
  cam.c = -M.inverse() * P.col(3);
  K /= K(2, 2);
  K(0, 1) = 0;  // no skew
  cam.K = K;
  cam.R = R;
  cam.has_intrinsics = cam.has_extrinsics = true;
  return cam;
}

}  // namespace

std::optional<geometry::Camera> InitialiseDlt(const std::vector<Eigen::Vector3d>& points,
                                              const std::vector<Eigen::Vector2d>& pixels,
                                              const PoseInitOptions& options,
                                              std::vector<uint8_t>* inliers) {
  const int n = static_cast<int>(points.size());
  if (n < 6 || pixels.size() != points.size()) return std::nullopt;
  std::mt19937_64 rng(options.seed);
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> best;
  for (int it = 0; it < options.iterations && n > 6; ++it) {
    std::vector<int> pick;
    while (pick.size() < 6) {
      const int k = std::uniform_int_distribution<int>(0, n - 1)(rng);
      if (std::find(pick.begin(), pick.end(), k) == pick.end()) pick.push_back(k);
    }
    const std::optional<Matrix34> P = Dlt(points, pixels, pick);
    if (!P) continue;
    std::vector<int> in;
    for (int k = 0; k < n; ++k) {
      if (ReprojectionError(*P, points[k], pixels[k]) < options.threshold_px) in.push_back(k);
    }
    if (in.size() > best.size()) best = std::move(in);
    if (static_cast<int>(best.size()) == n) break;
  }
  if (n == 6) best = all;
  if (best.size() < 6) return std::nullopt;
  // Refit on the inliers, then re-collect them once.
  std::optional<Matrix34> P = Dlt(points, pixels, best);
  if (!P) return std::nullopt;
  std::vector<int> in;
  for (int k = 0; k < n; ++k) {
    if (ReprojectionError(*P, points[k], pixels[k]) < options.threshold_px) in.push_back(k);
  }
  if (in.size() >= best.size()) {
    if (auto P2 = Dlt(points, pixels, in)) P = P2;
    best = in;
  }
  if (inliers) {
    inliers->assign(n, 0);
    for (int k : best) (*inliers)[k] = 1;
  }
  return Decompose(*P);
}

geometry::Camera CameraFromOpenCvPose(const geometry::Camera& intrinsics, const cv::Mat& rvec,
                                      const cv::Mat& tvec) {
  cv::Mat Rm;
  cv::Rodrigues(rvec, Rm);
  geometry::Camera cam = intrinsics;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cam.R(r, c) = Rm.at<double>(r, c);
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  cam.c = -cam.R.transpose() * t;
  cam.has_extrinsics = true;
  return cam;
}

std::optional<geometry::Camera> InitialisePnp(const geometry::Camera& intrinsics,
                                              const std::vector<Eigen::Vector3d>& points,
                                              const std::vector<Eigen::Vector2d>& pixels,
                                              const PoseInitOptions& options,
                                              std::vector<uint8_t>* inliers) {
  const int n = static_cast<int>(points.size());
  if (n < 4 || pixels.size() != points.size()) return std::nullopt;
  std::vector<cv::Point3d> obj(n);
  std::vector<cv::Point2d> img(n);
  for (int k = 0; k < n; ++k) {
    obj[k] = {points[k].x(), points[k].y(), points[k].z()};
    img[k] = {pixels[k].x(), pixels[k].y()};
  }
  cv::Mat K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = intrinsics.K(r, c);
  cv::Mat dist(1, static_cast<int>(intrinsics.distortion.size()), CV_64F);
  for (size_t k = 0; k < intrinsics.distortion.size(); ++k) {
    dist.at<double>(0, static_cast<int>(k)) = intrinsics.distortion[k];
  }
  if (intrinsics.distortion.empty()) dist = cv::Mat();
  cv::Mat rvec, tvec;
  std::vector<int> in;
  cv::setRNGSeed(static_cast<int>(options.seed & 0x7fffffff));
  bool ok = false;
  try {
    ok = cv::solvePnPRansac(obj, img, K, dist, rvec, tvec, false, options.iterations,
                            static_cast<float>(options.threshold_px), 0.999, in, cv::SOLVEPNP_EPNP);
    if (ok && in.size() >= 4) {
      std::vector<cv::Point3d> o2;
      std::vector<cv::Point2d> i2;
      for (int k : in) {
        o2.push_back(obj[k]);
        i2.push_back(img[k]);
      }
      ok = cv::solvePnP(o2, i2, K, dist, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (!ok || in.size() < 4) return std::nullopt;
  const geometry::Camera cam = CameraFromOpenCvPose(intrinsics, rvec, tvec);
  if (!cam.R.allFinite() || !cam.c.allFinite()) return std::nullopt;
  if (inliers) {
    inliers->assign(n, 0);
    for (int k : in) (*inliers)[k] = 1;
  }
  return cam;
}

}  // namespace vergence::calibration
