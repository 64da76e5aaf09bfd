// Validation of a stability map by simulation: sample map points, run the servo loop
// (fast mode) from small offsets around each, and compare what happened with what the
// continuous model (M's eigenvalues) and the sampled model (stability/discrete.h)
// predicted.
//
// Each run starts `offset_m` from the point in a random direction and servos to it.
// Observed:  converged   within offset/20 of the point until the end;
//            diverged    farther than 20 × offset, or out of a camera's view;
//            oscillating a persistent oscillation (sim::PersistentOscillation);
//            undecided   none of these within the run's duration.
// A point's observation is the worst of its runs (diverged > oscillating > undecided >
// converged). Predicted stable agrees with converged, predicted unstable with diverged
// or oscillating; an undecided run agrees with neither. A point is "away from the
// boundary" of a prediction when every grid neighbour within one cell (3×3 in a plane,
// 3×3×3 in a volume) is valid and predicted the same.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vergence/sim/servo_loop.h"
#include "vergence/stability/map.h"

namespace vergence::sim {

enum class Observed { kConverged = 0, kOscillating = 1, kDiverged = 2, kUndecided = 3 };
const char* ToString(Observed o);

struct ValidateOptions {
  int samples = 200;  // map points (random valid points inside both true images; all if fewer)
  int offsets = 2;    // runs per point
  double offset_m = 0.002;  // start distance from the point
  double duration_s = 30;   // per run
  uint64_t seed = 1;
  ServoOptions servo;  // robot, projection; rate, latency and gains come from the map
  int threads = 0;
  bool progress = false;  // a progress line over the points, on a terminal only
  // Keep each run's path: the robot point at up to this many frames, evenly spaced over the
  // run and always with its first and last (0: none; the runs' summaries are always kept).
  int trajectory_samples = 0;
  void Check() const;
};

// One run from a validation point: where it started, what it did, and (with
// ValidateOptions::trajectory_samples) its path.
struct ValidationRun {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Observed observed = Observed::kUndecided;
  double final_error_m = 0;      // |r - point| at the end
  double settling_time_s = NAN;  // ServoSummary::settling_time_s
  double max_speed_m_s = 0;
  int reversals = 0;
  int64_t steps = 0;               // frames
  std::vector<double> t;           // s, the kept frames
  std::vector<Eigen::Vector3d> r;  // the true robot point at those frames (W, m)
};

struct ValidationPoint {
  int64_t index = 0;  // grid index
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  bool continuous_stable = false, sampled_stable = false;
  bool near_continuous = false, near_sampled = false;  // within one cell of the boundary
  Observed observed = Observed::kUndecided;
  std::vector<ValidationRun> runs;  // ValidateOptions::offsets of them
};

struct Confusion {
  // [predicted: 0 stable, 1 unstable][observed: converged, oscillating, diverged, undecided]
  std::array<std::array<int64_t, 4>, 2> counts{};
  void Add(bool predicted_stable, Observed o);
  int64_t Total() const;
  int64_t Agreeing() const;
  double Agreement() const;  // Agreeing / Total (NaN when empty)
};

struct ValidationResult {
  std::vector<ValidationPoint> points;
  Confusion continuous_all, continuous_away, sampled_all, sampled_away;
  int64_t runs = 0, steps = 0;
  int64_t out_of_view = 0;  // valid map points outside a true camera's image (not sampled)
  // What decided the sampled predictions: the map's coefficient test (with the points of the
  // whole map where the roots disagree) or the roots (StabilityMap::SampledFromCoefficients).
  bool sampled_from_coefficients = false;
  int64_t sampled_root_disagreements = -1;
  double seconds = 0;
};

// `map` must hold the sampled model (ApplySampledModel) and come from `problem`, a rig
// problem (two posed cameras in truth and estimate).
ValidationResult Validate(const stability::MapProblem& problem, const stability::StabilityMap& map,
                          const ValidateOptions& options);

}  // namespace vergence::sim
