// The loop's stability as a calibration task (docs/method.md, "Planning a calibration", "Task"):
// the expected probability that the servo loop is stable over a region of set points when the
// true rig is drawn around the nominal rig from a predicted covariance. This layer knows both the
// planner (plan.h) and the stability module, which the calibration library itself does not.
//
// Two evaluations of the same quantity:
// - Monte Carlo (MeanPStable): stability/probability.h, the full model, `probability.samples`
//   seeded draws of the true rig, the mean over the region's points of the fraction stable;
// - linearised (LinearStabilityTask), fast enough to be the planner's criterion: per point i, the
//   closed-loop matrix M_i = I + E_i at the nominal rig (truth = estimate gives M = I), with E_i
//   linear in the parameter error δ, vec E_i = G_i δ (G_i: 9 × n, central differences of M
//   through the stability module, computed once). The eigenvalues of M_i are 1 + e for the
//   eigenvalues e of E_i, and along a ray δ = ρ u they are 1 + ρ e(u): the loop leaves the stable
//   set at ρ*(u) = min_e R(arg e) / |e|, R(φ) the distance from λ = 1 to the loop's stability
//   boundary in the direction φ of the λ plane (tabulated once by bisection on the sampled or
//   continuous criterion). The margin min Re eig is not differentiable at δ = 0 (M = I has a
//   triple eigenvalue: it falls along both δ and −δ), so it is not linearised itself; instead
//   δ = L z (Σ = L Lᵀ), z = r ω with r ~ χ_n independent of the direction ω, and
//     P_i(Σ) = E_ω[ F_χn( ρ*(L ω) ) ],
//   the expectation over fixed directions ω (random orthonormal frames and their negatives, at
//   least `directions`, seeded: the same ones for every Σ, so that plans are compared on the
//   same draws). The criterion is the mean of
//   P_i over the points (maximised). Points where M is undefined at the nominal rig count 0.
// Stability of a ray assumes the stable set in λ is star-shaped about λ = 1 (the first exit
// counts); the linearisation holds for errors small against the rig's geometry (σ of mm and
// tenths of a degree here).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vergence/planning/plan.h"
#include "vergence/stability/map.h"
#include "vergence/stability/probability.h"

namespace vergence::planning {

struct StabilityTask {
  stability::MapProblem problem;  // a rig problem: estimate = the nominal rig, the region's grid
  stability::ProbabilityOptions probability;
  std::optional<stability::SampledOptions> sampled;  // nullopt: the continuous criterion

  // The region's box sampled with `samples` points per axis (one where an axis is flat).
  static StabilityTask OfBox(const geometry::Rig& nominal, const Eigen::Vector3d& lo,
                             const Eigen::Vector3d& hi, int samples);
  std::vector<Eigen::Vector3d> Points() const;
  // Monte Carlo: the mean over the points of P(stable) (sampled criterion with `sampled`).
  double MeanPStable(const std::vector<std::string>& names, const Eigen::MatrixXd& cov) const;
  double MeanPStable(const PlanPrediction& p) const {
    return MeanPStable(p.parameter_names, p.covariance);
  }
};

class LinearStabilityTask {
 public:
  // `names`: the covariance's parameters (PlanParameters; those that are not rig parameters,
  // e.g. the tool point, leave M unchanged). `directions` >= 2 (rounded up to whole frames of
  // 2 n).
  LinearStabilityTask(const StabilityTask& task, const std::vector<std::string>& names,
                      int directions = 240, uint64_t seed = 1);

  int Points() const { return static_cast<int>(jacobians_.size()); }
  int Parameters() const { return n_; }
  // vec(E_i) = G_i δ (column-major vec of the 3 × 3 matrix; δ in SI).
  const Eigen::MatrixXd& Jacobian(int i) const { return jacobians_[i]; }
  bool Valid(int i) const { return valid_[i] != 0; }
  // R(φ) for the direction of e in the λ plane, divided by |e|: how far the ray 1 + ρ e stays
  // stable (infinity when e = 0 or never unstable).
  double ExitRadius(std::complex<double> e) const;
  // P_i and their mean for a covariance (SI, n × n).
  std::vector<double> PointPStable(const Eigen::MatrixXd& cov) const;
  double MeanPStable(const Eigen::MatrixXd& cov) const;
  // Σ_i G_iᵀ G_i over the valid points: tr(W Σ) = Σ_i E‖E_i‖²_F, the planner's screen.
  Eigen::MatrixXd Weight() const;
  // F_χn(r) = P(n / 2, r² / 2) (the regularised lower incomplete gamma function, Boost.Math),
  // tabulated and interpolated linearly: the distribution of the radius of a standard normal
  // error in n parameters.
  double ChiCdf(double r) const;
  // The planner's task (PlanOptions::task) for this task; the object must outlive it.
  std::shared_ptr<const PlanTask> ToPlanTask(int screen = 32) const;

 private:
  int n_ = 0;
  std::vector<Eigen::MatrixXd> jacobians_;  // 9 × n each
  std::vector<uint8_t> valid_;
  static constexpr int kChiSteps = 4096;
  static constexpr double kChiMax = 16.0;
  std::vector<double> boundary_;  // R at angles 2π k / size
  Eigen::MatrixXd omega_;         // n × directions, unit columns
  std::vector<double> chi_cdf_;   // F_χn at kChiMax k / kChiSteps
};

}  // namespace vergence::planning
