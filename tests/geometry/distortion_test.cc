#include "vergence/geometry/distortion.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "vergence/geometry/camera.h"

namespace vergence::geometry {
namespace {

constexpr double kClosedFormTol = 1e-14;  // relative, same polynomial in another order
constexpr double kOpenCvTol = 1e-12;
constexpr double kDerivativeTol = 1e-7;  // central differences with h = 1e-6

// A realistic 8-coefficient model (k1, k2, p1, p2, k3, k4, k5, k6).
std::array<double, 8> Coefficients() {
  return {-0.28, 0.07, 0.0011, -0.0007, -0.009, 0.02, -0.004, 0.001};
}

// The model written out term by term, independently of distortion.h.
void ClosedForm(const std::array<double, 8>& d, double x, double y, double* xd, double* yd) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4], k4 = d[5], k5 = d[6],
               k6 = d[7];
  const double r = std::hypot(x, y);
  const double radial = (1 + k1 * std::pow(r, 2) + k2 * std::pow(r, 4) + k3 * std::pow(r, 6)) /
                        (1 + k4 * std::pow(r, 2) + k5 * std::pow(r, 4) + k6 * std::pow(r, 6));
  *xd = x * radial + 2 * p1 * x * y + p2 * (r * r + 2 * x * x);
  *yd = y * radial + p1 * (r * r + 2 * y * y) + 2 * p2 * x * y;
}

TEST(Distort, MatchesTheClosedForm) {
  const std::array<double, 8> d = Coefficients();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int i = 0; i < 200; ++i) {
    const double x = u(rng), y = u(rng);
    double xd, yd;
    ClosedForm(d, x, y, &xd, &yd);
    const Distortion<double> got = Distort(d, x, y);
    EXPECT_NEAR(got.xd, xd, kClosedFormTol * std::max(1.0, std::abs(xd)));
    EXPECT_NEAR(got.yd, yd, kClosedFormTol * std::max(1.0, std::abs(yd)));
    EXPECT_NEAR(got.r2, x * x + y * y, kClosedFormTol);
    EXPECT_DOUBLE_EQ(got.radial, got.num / got.den);
  }
}

TEST(Distort, MatchesOpenCvProjectPoints) {
  const std::array<double, 8> d = Coefficients();
  std::vector<cv::Point3d> pts;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 50; ++i) pts.push_back({u(rng), u(rng), 1.0});
  std::vector<cv::Point2d> uv;
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  const cv::Mat dist(1, 8, CV_64F, const_cast<double*>(d.data()));
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, uv);
  for (size_t i = 0; i < pts.size(); ++i) {
    const Distortion<double> got = Distort(d, pts[i].x, pts[i].y);
    EXPECT_NEAR(got.xd, uv[i].x, kOpenCvTol);
    EXPECT_NEAR(got.yd, uv[i].y, kOpenCvTol);
  }
}

TEST(Distort, CameraModelUsesTheSameArithmetic) {
  // The camera's vector model (five coefficients; the rational ones are zero) is the
  // template, bit for bit; an empty model is the identity.
  const std::vector<double> d5 = {-0.05, 0.01, 0.001, -0.002, 0.003};
  const std::array<double, 8> d8 = {d5[0], d5[1], d5[2], d5[3], d5[4], 0, 0, 0};
  for (const Eigen::Vector2d xy : {Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(-0.41, 0.07)}) {
    const Eigen::Vector2d via_camera = Distort(d5, xy);
    const Distortion<double> direct = Distort(d8, xy.x(), xy.y());
    EXPECT_EQ(via_camera.x(), direct.xd);
    EXPECT_EQ(via_camera.y(), direct.yd);
    EXPECT_TRUE(Distort(std::vector<double>{}, xy) == xy);
  }
}

TEST(Distort, JetDerivativesMatchCentralDifferences) {
  // Ten variables: x, y and the eight coefficients.
  using J = ceres::Jet<double, 10>;
  const std::array<double, 8> d = Coefficients();
  const double x = 0.31, y = -0.22;
  std::array<J, 8> dj;
  for (int k = 0; k < 8; ++k) dj[k] = J(d[k], 2 + k);
  const Distortion<J> got = Distort(dj, J(x, 0), J(y, 1));
  constexpr double h = 1e-6;
  for (int v = 0; v < 10; ++v) {
    std::array<double, 10> plus{}, minus{};
    for (int k = 0; k < 10; ++k) plus[k] = minus[k] = k < 2 ? (k == 0 ? x : y) : d[k - 2];
    plus[v] += h;
    minus[v] -= h;
    auto eval = [](const std::array<double, 10>& p) {
      std::array<double, 8> c;
      for (int k = 0; k < 8; ++k) c[k] = p[2 + k];
      return Distort(c, p[0], p[1]);
    };
    const Distortion<double> a = eval(plus), b = eval(minus);
    EXPECT_NEAR(got.xd.v[v], (a.xd - b.xd) / (2 * h), kDerivativeTol) << "variable " << v;
    EXPECT_NEAR(got.yd.v[v], (a.yd - b.yd) / (2 * h), kDerivativeTol) << "variable " << v;
  }
  EXPECT_EQ(got.xd.a, Distort(d, x, y).xd);  // the value part is the double evaluation
  EXPECT_EQ(got.yd.a, Distort(d, x, y).yd);
}

}  // namespace
}  // namespace vergence::geometry
