#include "vergence/stability/probability.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <random>

#include "vergence/stability/sampled_kernel.h"
#include "vergence/util/error.h"
#include "vergence/util/progress.h"

namespace vergence::stability {

std::vector<std::optional<geometry::RigParameter>> CovarianceParameters(
    const geometry::Rig& estimate, const RigCovariance& cov) {
  std::vector<std::optional<geometry::RigParameter>> out;
  for (const std::string& name : cov.parameters) {
    out.push_back(geometry::TryParseRigParameter(estimate, name));
  }
  return out;
}

geometry::Rig ApplyCovarianceDelta(const geometry::Rig& estimate,
                                   const std::vector<std::optional<geometry::RigParameter>>& typed,
                                   const Eigen::VectorXd& delta) {
  std::vector<geometry::RigParameter> params;
  params.reserve(typed.size());
  for (size_t k = 0; k < typed.size(); ++k) {
    if (!typed[k]) continue;  // e.g. the tool point: drawn jointly, then ignored
    params.push_back(*typed[k]);
    params.back().value = delta(static_cast<int>(k)) * geometry::Info(typed[k]->kind).to_si;
  }
  return geometry::Applied(estimate, params);
}

geometry::Rig ApplyCovarianceDelta(const geometry::Rig& estimate, const RigCovariance& cov,
                                   const Eigen::VectorXd& delta) {
  return ApplyCovarianceDelta(estimate, CovarianceParameters(estimate, cov), delta);
}

void ProbabilityOptions::Check() const {
  Require(samples >= 1 && samples <= 1000000, Param("samples") + ": must be in 1..1000000");
  Require(threads >= 0, Param("threads") + ": must be >= 0");
}

ProbabilityMap StabilityProbability(const MapProblem& problem, const RigCovariance& cov,
                                    const ProbabilityOptions& o, const SampledOptions* sampled) {
  o.Check();
  Require(!problem.planar, "a probability map needs a stereo rig with a covariance");
  const auto start = std::chrono::steady_clock::now();
  // Σ = V Λ Vᵀ, draws V sqrt(max(Λ, 0)) z.
  const Eigen::MatrixXd sym = 0.5 * (cov.matrix + cov.matrix.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  const Eigen::MatrixXd L =
      es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  MapProblem p = problem;
  MapOptions mo;
  mo.threads = o.threads;
  mo.visibility = false;  // the estimate's map has it; the draws change only what M is
  // P control: the coefficient test in the stability pass (no eigenvalues); PI: the
  // eigenvalue path (ApplySampledModel).
  const bool coefficients = sampled && CoefficientTestCovers(*sampled) && !o.sampled_eigenvalues;
  if (coefficients) mo.sampled_stability = sampled;
  mo.eigenvalues = sampled != nullptr && !coefficients;
  const int64_t n = static_cast<int64_t>(p.x.n) * p.y.n * p.z.n;
  ProbabilityMap out;
  out.samples = o.samples;
  out.p_stable.assign(n, 0.0);
  if (sampled) out.p_disc_stable.assign(n, 0.0);
  Eigen::VectorXd z(sym.rows());
  const std::vector<std::optional<geometry::RigParameter>> typed =
      CovarianceParameters(problem.estimate, cov);
  Progress progress("probability map", o.samples, o.progress);
  for (int s = 0; s < o.samples; ++s) {
    for (int k = 0; k < z.size(); ++k) z(k) = normal(rng);
    p.truth = ApplyCovarianceDelta(problem.estimate, typed, L * z);
    StabilityMap m = ComputeMap(p, mo);
    for (int64_t i = 0; i < n; ++i) out.p_stable[i] += m.stable[i];
    if (coefficients) {
      for (int64_t i = 0; i < n; ++i) out.p_disc_stable[i] += m.sampled_stable[i];
    } else if (sampled) {
      ApplySampledModel(&m, *sampled, o.threads);
      for (int64_t i = 0; i < n; ++i) out.p_disc_stable[i] += m.disc_stable[i];
    }
    progress.Add();
  }
  progress.Finish();
  for (int64_t i = 0; i < n; ++i) {
    out.p_stable[i] /= o.samples;
    const double q = out.p_stable[i];
    out.max_standard_error = std::max(out.max_standard_error, std::sqrt(q * (1 - q) / o.samples));
    if (sampled) {
      const double r = out.p_disc_stable[i] /= o.samples;
      out.max_standard_error = std::max(out.max_standard_error, std::sqrt(r * (1 - r) / o.samples));
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace vergence::stability
