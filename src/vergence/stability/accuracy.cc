#include "vergence/stability/accuracy.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <chrono>
#include <cmath>

#include "vergence/control/controller.h"
#include "vergence/geometry/camera.h"
#include "vergence/geometry/stereo.h"
#include "vergence/geometry/stereo_constants.h"
#include "vergence/stability/map.h"
#include "vergence/stability/probability.h"
#include "vergence/util/error.h"
#include "vergence/util/memory.h"
#include "vergence/util/parallel.h"
#include "vergence/util/progress.h"

namespace vergence::stability {
namespace {

using control::PointStatus;

// Central-difference step of the camera model's ∂u/∂y (normalised units).
constexpr double kNormalisedStep = 1e-7;
// Step of the parameter derivatives, in standard deviations of each parameter.
constexpr double kParameterStep = 1e-3;

// ∂u/∂y of one camera at the normalised point y (2×2, px per unit).
Eigen::Matrix2d PixelJacobian(const geometry::Camera& cam, const Eigen::Vector2d& y) {
  Eigen::Matrix2d J;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d e = Eigen::Vector2d::Zero();
    e[k] = kNormalisedStep;
    J.col(k) = (geometry::NormalizedToPixel(cam, y + e) - geometry::NormalizedToPixel(cam, y - e)) /
               (2 * kNormalisedStep);
  }
  return J;
}

bool Triangulate(const geometry::Rig& rig, const geometry::StereoViews<double>& views,
                 const Eigen::Vector4d& u, Eigen::Vector3d* r) {
  Eigen::Vector4d y;
  for (int i = 0; i < 2; ++i) {
    y.segment<2>(2 * i) = geometry::PixelToNormalized(rig.cameras[i], u.segment<2>(2 * i));
  }
  return geometry::Triangulate(views, y, -1, r);
}

// √λ_max of a symmetric PSD matrix (0 for rounding below zero).
template <int N>
double LargestSigma(const Eigen::Matrix<double, N, N>& c) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(0.5 * (c + c.transpose()),
                                                                      Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()(N - 1)));
}

// Depth and lateral 1σ (mm) of a covariance (m²) about the depth axis d.
void DepthLateral(const Eigen::Matrix3d& c, const Eigen::Vector3d& d, double* depth,
                  double* lateral) {
  const Eigen::Vector3d any =
      std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  Eigen::Matrix<double, 3, 2> L;
  L.col(0) = d.cross(any).normalized();
  L.col(1) = d.cross(L.col(0));
  *depth = 1e3 * std::sqrt(std::max(0.0, d.dot(c * d)));
  *lateral = 1e3 * LargestSigma<2>(L.transpose() * c * L);
}

}  // namespace

void AccuracyOptions::Check() const {
  Require(std::isfinite(noise_px) && noise_px > 0,
          Param("noise") + ": expected a pixel standard deviation > 0, got " +
              std::to_string(noise_px));
  Require(threads >= 0 && threads <= 1024, Param("threads") + ": expected 0 (all cores) .. 1024");
}

bool TriangulatePixels(const geometry::Rig& rig, const Eigen::Vector4d& u, Eigen::Vector3d* r) {
  return Triangulate(rig, geometry::MakeViews(rig), u, r);
}

AccuracyModel::AccuracyModel(const geometry::Rig& rig, const geometry::RigCovariance* cov,
                             const AccuracyOptions& options)
    : rig_(rig), options_(options) {
  options.Check();
  Require(rig.cameras.size() == 2, "accuracy needs exactly two cameras");
  for (const geometry::Camera& cam : rig.cameras) {
    Require(cam.has_intrinsics,
            "camera " + cam.name + " has no intrinsics (K): pixel noise needs them");
    Require(cam.has_extrinsics, "camera " + cam.name + " has no pose (R, c)");
  }
  CheckImageMargin(rig, options.image_margin_px);
  if (!cov) return;
  const int m = static_cast<int>(cov->parameters.size());
  Require(cov->matrix.rows() == m && cov->matrix.cols() == m,
          Param("covariance") + ": expected a square matrix with one row per parameter");
  const std::vector<std::optional<geometry::RigParameter>> typed = CovarianceParameters(rig, *cov);
  std::vector<int> keep;
  for (int k = 0; k < m; ++k) {
    const double var = cov->matrix(k, k);
    if (typed[k] && std::isfinite(var) && var > 0) {
      keep.push_back(k);
      used_.push_back(cov->parameters[k]);
    } else {
      ignored_.push_back(cov->parameters[k]);
    }
  }
  Require(!keep.empty(),
          Param("covariance") +
              ": no rig parameter (CAM.rx .. CAM.cz, fx, fy, u0, v0) with a variance > 0");
  const int n = static_cast<int>(keep.size());
  sigma_.resize(n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) sigma_(a, b) = cov->matrix(keep[a], keep[b]);
  }
  Require(sigma_.allFinite(),
          Param("covariance") + ": the rig parameters' block has a non-finite entry");
  for (int a = 0; a < n; ++a) {
    const double h = kParameterStep * std::sqrt(sigma_(a, a));
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(m);
    delta(keep[a]) = h;
    plus_.push_back(ApplyCovarianceDelta(rig, typed, delta));
    minus_.push_back(ApplyCovarianceDelta(rig, typed, -delta));
    plus_views_.push_back(geometry::MakeViews(plus_.back()));
    minus_views_.push_back(geometry::MakeViews(minus_.back()));
    step_.push_back(h);
  }
}

PointAccuracy AccuracyModel::At(const Eigen::Vector3d& r) const {
  PointAccuracy out;
  out.visible = geometry::IsVisible(rig_.cameras[0], r, options_.image_margin_px) &&
                geometry::IsVisible(rig_.cameras[1], r, options_.image_margin_px);
  const geometry::StereoViews<double> views = geometry::MakeViews(rig_);
  Eigen::Vector4d y;
  Eigen::Matrix<double, 4, 3> J_y;  // ∂y/∂r (normalised)
  out.reason = PointStatus::kBehindCamera;
  if (!r.allFinite() || !geometry::StereoProject(views, r, &y, &J_y)) return out;
  // Pixels of the true point and the camera model's ∂u/∂y.
  Eigen::Vector4d u;
  Eigen::Matrix4d du_dy = Eigen::Matrix4d::Zero(), dy_du = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 2; ++i) {
    const geometry::Camera& cam = rig_.cameras[i];
    u.segment<2>(2 * i) = geometry::NormalizedToPixel(cam, y.segment<2>(2 * i));
    const Eigen::Matrix2d b = PixelJacobian(cam, y.segment<2>(2 * i));
    du_dy.block<2, 2>(2 * i, 2 * i) = b;
    dy_du.block<2, 2>(2 * i, 2 * i) = b.inverse();
  }
  Eigen::Vector3d r_hat;
  Eigen::Matrix<double, 3, 4> dr_dy;
  out.reason = PointStatus::kSingularTriangulation;
  if (!geometry::TriangulationJacobian(views, y, &r_hat, &dr_dy)) return out;
  const Eigen::Matrix<double, 3, 4> J_u = dr_dy * dy_du;  // ∂r̂/∂u (m/px)
  const double var = options_.noise_px * options_.noise_px;
  out.cov_px = var * J_u * J_u.transpose();
  // The servo's left inverse G of J = ∂u/∂r.
  const Eigen::Matrix<double, 4, 3> J = du_dy * J_y;
  Eigen::Matrix<double, 3, 4> G;
  const control::Reduction p = options_.projection;
  if (p == control::Reduction::kPosition) {
    G = J_u;
  } else if (p == control::Reduction::kFull) {
    const Eigen::Matrix3d JtJ = J.transpose() * J;
    out.reason = PointStatus::kSingularInteraction;
    if (!control::FullRank(JtJ)) return out;
    G = JtJ.inverse() * J.transpose();
  } else {
    const int drop = control::DroppedRow(p);
    const Eigen::Matrix3d S = control::KeepRows(J, drop);
    out.reason = PointStatus::kSingularInteraction;
    if (!control::FullRank(S)) return out;
    const Eigen::Matrix3d S_inv = S.inverse();
    G.setZero();
    for (int j = 0; j < 3; ++j) G.col(geometry::kKeptRows[drop][j]) = S_inv.col(j);
  }
  // Depth axis: the mean unit viewing direction.
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (const geometry::Camera& cam : rig_.cameras) d += (r - cam.c).normalized();
  out.depth_axis = d.normalized();
  DepthLateral(out.cov_px, out.depth_axis, &out.depth_px_mm, &out.lateral_px_mm);
  out.servo_precision_mm = 1e3 * LargestSigma<3>(Eigen::Matrix3d(var * G * G.transpose()));
  Eigen::Matrix3d total = out.cov_px;
  if (has_covariance()) {
    const int n = static_cast<int>(step_.size());
    Eigen::MatrixXd J_q(3, n);
    for (int k = 0; k < n; ++k) {
      Eigen::Vector3d a, b;
      out.reason = PointStatus::kSingularTriangulation;
      if (!Triangulate(plus_[k], plus_views_[k], u, &a) ||
          !Triangulate(minus_[k], minus_views_[k], u, &b)) {
        return out;
      }
      J_q.col(k) = (a - b) / (2 * step_[k]);
    }
    out.cov_cal = J_q * sigma_ * J_q.transpose();
    DepthLateral(out.cov_cal, out.depth_axis, &out.depth_cal_mm, &out.lateral_cal_mm);
    total += out.cov_cal;
  }
  DepthLateral(total, out.depth_axis, &out.depth_total_mm, &out.lateral_total_mm);
  out.reason = PointStatus::kOk;
  out.valid = true;
  return out;
}

void AccuracyMap::Position(int64_t idx, double* px, double* py, double* pz) const {
  *px = x.Value(static_cast<int>(idx % x.n));
  *py = y.Value(static_cast<int>((idx / x.n) % y.n));
  *pz = z.Value(static_cast<int>(idx / (static_cast<int64_t>(x.n) * y.n)));
}

AccuracyMap ComputeAccuracyMap(const AccuracyModel& model, const GridAxis& x, const GridAxis& y,
                               const GridAxis& z) {
  AccuracyMap map;
  map.x = x;
  map.y = y;
  map.z = z;
  const int64_t n = static_cast<int64_t>(x.n) * y.n * z.n;
  Require(n >= 1, "accuracy map: the grid has no points");
  util::RequireMemory("a grid of " + std::to_string(x.n) + " x " + std::to_string(y.n) + " x " +
                          std::to_string(z.n) + " points",
                      static_cast<double>(n), sizeof(PointAccuracy),
                      "use fewer samples (N in MIN:MAX:N)");
  map.points.resize(n);
  map.threads_used = util::ResolveThreads(model.options().threads);
  Progress progress("accuracy map", n, model.options().progress);
  const auto start = std::chrono::steady_clock::now();
  util::ParallelFor(n, map.threads_used, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      double px, py, pz;
      map.Position(i, &px, &py, &pz);
      map.points[i] = model.At(Eigen::Vector3d(px, py, pz));
    }
    progress.Add(e - b);
  });
  progress.Finish();
  map.compute_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace vergence::stability
