// Probability of stability under calibration uncertainty: true rigs are drawn around
// the estimate from the covariance that calibration stores (docs/formats.md), and each
// grid point records the fraction of draws in which it is stable.
//
// Covariance parameters understood (others, e.g. distortion or the tool point, are
// marginalised out: they are drawn jointly and then ignored, as they do not change M):
//   CAM.rx, CAM.ry, CAM.rz  rotation vector (radians) in the camera's own frame,
//                           R = Exp([rx, ry, rz]) R_estimate;
//   CAM.cx, CAM.cy, CAM.cz  optical centre offset in W (metres);
//   CAM.fx, CAM.fy, CAM.u0, CAM.v0  intrinsics (pixels).
// Draws use the eigen-decomposition of the (symmetrised, PSD-clipped) covariance and a
// seeded std::mt19937_64, so results are reproducible.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/stability/map.h"

namespace vergence::stability {

struct RigCovariance {
  std::vector<std::string> parameters;
  Eigen::MatrixXd matrix;
};

// Reads the "covariance" object of a rig document; throws InputError naming `source`.
RigCovariance CovarianceFromJson(const nlohmann::json& doc, const std::string& source);

// The rig with one parameter vector `delta` (in the covariance's order) applied.
geometry::Rig ApplyCovarianceDelta(const geometry::Rig& estimate, const RigCovariance& cov,
                                   const Eigen::VectorXd& delta);

struct ProbabilityOptions {
  int samples = 200;
  uint64_t seed = 1;
  int threads = 0;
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
// `sampled`, the sampled-time criterion is accumulated too (slower: eigenvalues).
ProbabilityMap StabilityProbability(const MapProblem& problem, const RigCovariance& cov,
                                    const ProbabilityOptions& options,
                                    const SampledOptions* sampled = nullptr);

}  // namespace vergence::stability
