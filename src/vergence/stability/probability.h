// Probability of stability under calibration uncertainty: true rigs are drawn around
// the estimate from the covariance that calibration stores (docs/formats.md; read by
// io/covariance_json.h), and each grid point records the fraction of draws in which it is stable.
//
// Covariance parameters are rig parameters (geometry/rig_parameter.h: CAM.rx, ry, rz a
// rotation vector in radians, R = Exp(δ) R_estimate; CAM.cx, cy, cz the centre in W in
// metres; CAM.fx, fy, u0, v0 in pixels). Others (distortion, the tool point) are
// marginalised out: drawn jointly, then ignored, as M does not depend on them.
// Draws use the eigen-decomposition of the (symmetrised, PSD-clipped) covariance and a
// seeded std::mt19937_64, so results are reproducible.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vergence/geometry/rig_parameter.h"
#include "vergence/stability/map.h"

namespace vergence::stability {

using geometry::RigCovariance;

// The typed parameter of each covariance name, parsed once (nullopt: not a rig parameter,
// e.g. the tool point or distortion, which M does not depend on).
std::vector<std::optional<geometry::RigParameter>> CovarianceParameters(
    const geometry::Rig& estimate, const RigCovariance& cov);

// The rig with one parameter vector `delta` (in the covariance's order and its names'
// units) applied.
geometry::Rig ApplyCovarianceDelta(const geometry::Rig& estimate,
                                   const std::vector<std::optional<geometry::RigParameter>>& typed,
                                   const Eigen::VectorXd& delta);
geometry::Rig ApplyCovarianceDelta(const geometry::Rig& estimate, const RigCovariance& cov,
                                   const Eigen::VectorXd& delta);

struct ProbabilityOptions {
  int samples = 200;
  uint64_t seed = 1;
  int threads = 0;
  bool progress = false;  // a progress line over the draws on a terminal (util/progress.h)
  // The sampled criterion from eigenvalues even for P control (the reference path, for
  // tests and benchmarks).
  bool sampled_eigenvalues = false;
  void Check() const;
};

struct ProbabilityMap {
  std::vector<double> p_stable;       // continuous criterion
  std::vector<double> p_disc_stable;  // sampled criterion (when asked)
  int samples = 0;
  double max_standard_error = 0;  // max over points (and criteria) of sqrt(p (1 - p) / N)
  double seconds = 0;
};

// `problem` must be a rig problem (its truth is ignored: draws replace it). With
// `sampled`, the sampled-time criterion is accumulated too: for P control by the coefficient
// test of sampled_kernel.h in the map's stability pass, for PI control from eigenvalues
// (ApplySampledModel; slower).
ProbabilityMap StabilityProbability(const MapProblem& problem, const RigCovariance& cov,
                                    const ProbabilityOptions& options,
                                    const SampledOptions* sampled = nullptr);

}  // namespace vergence::stability
