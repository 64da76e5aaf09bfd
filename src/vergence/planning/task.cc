#include "vergence/planning/task.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <boost/math/special_functions/gamma.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/matrix3.h"
#include "vergence/geometry/stereo.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/stability/discrete.h"
#include "vergence/util/error.h"

namespace vergence::planning {
namespace {

using namespace calibration;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kBoundaryAngles = 720;
constexpr double kStep = 1e-6;  // central differences of M (rad, m)

// The eigenvalues of a real 3 × 3 matrix from its characteristic polynomial (closed form: the
// inner loop of the criterion).
std::array<std::complex<double>, 3> CubicEigenvalues(const Eigen::Matrix3d& m) {
  const double tr = m.trace();  // Eigen's pairwise sum, as the planner's results were made with
  const double c2 = geometry::PrincipalMinorSum3(m);
  const double det = geometry::Determinant3(m);
  // λ³ + a λ² + b λ + c, λ = t − a/3: t³ + p t + q.
  const double a = -tr, b = c2, c = -det;
  const double p = b - a * a / 3.0;
  const double q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
  const double shift = -a / 3.0;
  const double disc = q * q / 4.0 + p * p * p / 27.0;
  std::array<std::complex<double>, 3> out;
  if (disc > 0) {
    const double s = std::sqrt(disc);
    const double u = std::cbrt(-q / 2.0 + s), v = std::cbrt(-q / 2.0 - s);
    const double re = -(u + v) / 2.0, im = std::sqrt(3.0) / 2.0 * (u - v);
    out = {std::complex<double>(u + v + shift, 0), std::complex<double>(re + shift, im),
           std::complex<double>(re + shift, -im)};
  } else if (p < 0) {
    const double r = 2.0 * std::sqrt(-p / 3.0);
    const double arg = std::clamp(3.0 * q / (p * r), -1.0, 1.0);
    const double phi = std::acos(arg) / 3.0;
    for (int k = 0; k < 3; ++k) {
      out[k] =
          std::complex<double>(r * std::cos(phi - 2.0 * std::numbers::pi * k / 3.0) + shift, 0);
    }
  } else {
    out = {std::complex<double>(shift, 0), std::complex<double>(shift, 0),
           std::complex<double>(shift, 0)};
  }
  return out;
}

bool LoopStable(const std::optional<stability::SampledOptions>& sampled, std::complex<double> l) {
  if (!sampled) return l.real() > 0;
  return stability::AnalyseEigenvalue(*sampled, l).stable;
}

// R(φ): how far from λ = 1 along e^{iφ} the loop stays stable (the first exit).
std::vector<double> Boundary(const std::optional<stability::SampledOptions>& sampled) {
  std::vector<double> out(kBoundaryAngles, 0.0);
  if (!LoopStable(sampled, 1.0)) return out;
  for (int k = 0; k < kBoundaryAngles; ++k) {
    const std::complex<double> dir = std::polar(1.0, 2.0 * std::numbers::pi * k / kBoundaryAngles);
    double lo = 0, hi = kInf;
    for (double r = 1e-7; r < 1e4; r *= 1.25) {
      if (!LoopStable(sampled, 1.0 + r * dir)) {
        hi = r;
        break;
      }
      lo = r;
    }
    if (!std::isfinite(hi)) {
      out[k] = kInf;
      continue;
    }
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (LoopStable(sampled, 1.0 + mid * dir) ? lo : hi) = mid;
    }
    out[k] = lo;
  }
  return out;
}

}  // namespace

StabilityTask StabilityTask::OfBox(const geometry::Rig& nominal, const Eigen::Vector3d& lo,
                                   const Eigen::Vector3d& hi, int samples) {
  Require(samples >= 1 && samples <= 50, Param("region_samples") + ": must be in 1..50");
  StabilityTask t;
  t.problem.planar = false;
  t.problem.truth = t.problem.estimate = nominal;
  t.problem.x = {lo.x(), hi.x(), hi.x() > lo.x() ? samples : 1};
  t.problem.y = {lo.y(), hi.y(), hi.y() > lo.y() ? samples : 1};
  t.problem.z = {lo.z(), hi.z(), hi.z() > lo.z() ? samples : 1};
  return t;
}

std::vector<Eigen::Vector3d> StabilityTask::Points() const {
  std::vector<Eigen::Vector3d> out;
  for (int iz = 0; iz < problem.z.n; ++iz) {
    for (int iy = 0; iy < problem.y.n; ++iy) {
      for (int ix = 0; ix < problem.x.n; ++ix) {
        out.emplace_back(problem.x.Value(ix), problem.y.Value(iy), problem.z.Value(iz));
      }
    }
  }
  return out;
}

double StabilityTask::MeanPStable(const std::vector<std::string>& names,
                                  const Eigen::MatrixXd& cov) const {
  const stability::ProbabilityMap pm = stability::StabilityProbability(
      problem, {names, cov}, probability, sampled ? &*sampled : nullptr);
  const std::vector<double>& v = sampled ? pm.p_disc_stable : pm.p_stable;
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? NAN : sum / static_cast<double>(v.size());
}

LinearStabilityTask::LinearStabilityTask(const StabilityTask& task,
                                         const std::vector<std::string>& names, int directions,
                                         uint64_t seed)
    : n_(static_cast<int>(names.size())) {
  Require(!task.problem.planar, Param("task") + ": needs a stereo rig");
  Require(directions >= 2 && directions <= 100000,
          Param("task_directions") + ": must be in 2..100000");
  const geometry::Rig& nominal = task.problem.estimate;
  const stability::RigCovariance cov{names, Eigen::MatrixXd::Zero(n_, n_)};
  const auto typed = stability::CovarianceParameters(nominal, cov);
  const geometry::StereoViews<double> ev = geometry::MakeViews(nominal);
  const auto closed_loop = [&](const geometry::Rig& truth, const Eigen::Vector3d& r,
                               Eigen::Matrix3d* m) {
    stability::ClosedLoop cl;
    if (!stability::ComputeClosedLoop(geometry::MakeViews(truth, nominal), ev,
                                      task.problem.projection, r, &cl)) {
      return false;
    }
    *m = cl.M();
    return m->allFinite();
  };
  // The perturbed rigs, once per parameter and sign.
  std::vector<std::array<geometry::Rig, 2>> rigs(n_);
  std::vector<uint8_t> moves(n_, 0);
  for (int j = 0; j < n_; ++j) {
    if (!typed[j]) continue;
    moves[j] = 1;
    for (int s = 0; s < 2; ++s) {
      Eigen::VectorXd delta = Eigen::VectorXd::Zero(n_);
      delta(j) = s == 0 ? kStep : -kStep;
      rigs[j][s] = stability::ApplyCovarianceDelta(nominal, typed, delta);
    }
  }
  for (const Eigen::Vector3d& r : task.Points()) {
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(9, n_);
    Eigen::Matrix3d m0;
    bool ok = closed_loop(nominal, r, &m0);
    for (int j = 0; ok && j < n_; ++j) {
      if (!moves[j]) continue;
      Eigen::Matrix3d plus, minus;
      ok = closed_loop(rigs[j][0], r, &plus) && closed_loop(rigs[j][1], r, &minus);
      const Eigen::Matrix3d d = (plus - minus) / (2.0 * kStep);
      g.col(j) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(d.data());
    }
    valid_.push_back(ok);
    jacobians_.push_back(ok ? g : Eigen::MatrixXd::Zero(9, n_));
  }
  boundary_ = Boundary(task.sampled);
  // Random orthonormal frames and their negatives (a stratified sample of the sphere: 2 n
  // directions a frame), as many frames as give at least `directions`.
  const int frames = std::max(1, (directions + 2 * n_ - 1) / std::max(1, 2 * n_));
  omega_.resize(n_, 2 * n_ * frames);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int f = 0; f < frames; ++f) {
    Eigen::MatrixXd g(n_, n_);
    for (int j = 0; j < n_ * n_; ++j) g.data()[j] = normal(rng);
    const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
    omega_.middleCols(2 * n_ * f, n_) = q;
    omega_.middleCols(2 * n_ * f + n_, n_) = -q;
  }
  // F_χn on a grid of the radius (linear interpolation; 1 beyond it).
  chi_cdf_.resize(kChiSteps + 1);
  for (int k = 0; k <= kChiSteps; ++k) {
    const double r = kChiMax * k / kChiSteps;
    chi_cdf_[k] = r == 0 ? 0.0 : boost::math::gamma_p(0.5 * n_, 0.5 * r * r);
  }
}

double LinearStabilityTask::ChiCdf(double r) const {
  if (!(r < kChiMax)) return 1.0;
  const double at = r / kChiMax * kChiSteps;
  const int k = static_cast<int>(at);
  const double f = at - k;
  return (1 - f) * chi_cdf_[k] + f * chi_cdf_[k + 1];
}

double LinearStabilityTask::ExitRadius(std::complex<double> e) const {
  const double mag = std::abs(e);
  if (!(mag > 0)) return kInf;
  double phi = std::arg(e);
  if (phi < 0) phi += 2.0 * std::numbers::pi;
  const double at = phi / (2.0 * std::numbers::pi) * kBoundaryAngles;
  const int k0 = static_cast<int>(std::floor(at)) % kBoundaryAngles;
  const int k1 = (k0 + 1) % kBoundaryAngles;
  const double f = at - std::floor(at);
  const double r0 = boundary_[k0], r1 = boundary_[k1];
  double r;
  if (std::isinf(r0) && std::isinf(r1)) {
    r = kInf;
  } else if (std::isinf(r0) || std::isinf(r1)) {
    r = std::min(r0, r1);
  } else {
    r = (1 - f) * r0 + f * r1;
  }
  return r / mag;
}

std::vector<double> LinearStabilityTask::PointPStable(const Eigen::MatrixXd& cov) const {
  Require(cov.rows() == n_ && cov.cols() == n_,
          Param("task") + ": the covariance does not match the parameters");
  const Eigen::MatrixXd sym = 0.5 * (cov + cov.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  const Eigen::MatrixXd L =
      es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  const Eigen::MatrixXd deltas = L * omega_;  // n × directions
  const int k_count = static_cast<int>(omega_.cols());
  std::vector<double> out(jacobians_.size(), 0.0);
  for (size_t i = 0; i < jacobians_.size(); ++i) {
    if (!valid_[i]) continue;
    const Eigen::MatrixXd e = jacobians_[i] * deltas;  // 9 × directions
    double sum = 0;
    for (int k = 0; k < k_count; ++k) {
      const Eigen::Map<const Eigen::Matrix3d> ek(e.col(k).data());
      double r = kInf;
      for (const std::complex<double>& l : CubicEigenvalues(ek)) r = std::min(r, ExitRadius(l));
      sum += ChiCdf(r);
    }
    out[i] = sum / k_count;
  }
  return out;
}

double LinearStabilityTask::MeanPStable(const Eigen::MatrixXd& cov) const {
  const std::vector<double> p = PointPStable(cov);
  double sum = 0;
  for (double x : p) sum += x;
  return p.empty() ? NAN : sum / static_cast<double>(p.size());
}

Eigen::MatrixXd LinearStabilityTask::Weight() const {
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n_, n_);
  for (size_t i = 0; i < jacobians_.size(); ++i) {
    if (valid_[i]) w.noalias() += jacobians_[i].transpose() * jacobians_[i];
  }
  return w;
}

std::shared_ptr<const PlanTask> LinearStabilityTask::ToPlanTask(int screen) const {
  auto t = std::make_shared<PlanTask>();
  t->value = [this](const Eigen::MatrixXd& cov) { return MeanPStable(cov); };
  t->weight = Weight();
  t->screen = screen;
  return t;
}

}  // namespace vergence::planning
