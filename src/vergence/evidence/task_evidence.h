// The planner's evidence for the task-optimal criterion (reports/calibration.md): simulated
// calibrations of the plans each criterion makes, and how often the loop they calibrate is stable
// over the task's region.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/evidence/plan_evidence.h"
#include "vergence/geometry/rig.h"

namespace vergence::evidence {

// The planner's evidence for the task-optimal criterion (reports/calibration.md): the nominal rig
// and candidates of MeasurePlanEvidence's first experiment of `seed_set` (the truth with each
// camera turned 3° and moved 3 cm; candidates uniform in the 24 cm cube), a region and the sampled
// loop at a gain near its limit; for each N and each criterion (D, A, task), one plan: the mean
// P(stable) over the region from its predicted covariance, linearised and by Monte Carlo
// (`mc_samples` draws); then `seeds` simulated logs of the plan (noise, glitches, drops as
// MeasurePlanEvidence; the pixels of the set's experiments 0 .. seeds − 1), each calibrated from
// the nominal rig, and the fraction of region points at which the loop with the true rig and the
// calibrated estimate is stable (sampled criterion). Uniform poses (new every seed) as a baseline.
struct TaskEvidenceOptions {
  // The tuning set by default: the report asks for the held-out set by name.
  EvidenceSeedSet seed_set = EvidenceSeedSet::kTuning;
  int seeds = 20;
  std::vector<int> poses = {12, 24};
  int candidates = 5000;
  double noise_px = 0.3, outlier_fraction = 0.05, drop_fraction = 0.05;
  Eigen::Vector3d region_lo = Eigen::Vector3d::Constant(-0.1);
  Eigen::Vector3d region_hi = Eigen::Vector3d::Constant(0.1);
  int region_samples = 4;
  double gain = 15.8, period = 0.063;
  int delay = 1;
  int mc_samples = 2000;
  int directions = 480;
  int screen = 16;
  void Check() const;
};

struct TaskEvidence {
  TaskEvidenceOptions options;
  struct Row {
    std::string criterion;  // "d-optimal", "a-optimal", "task-optimal", "uniform"
    int poses = 0;
    double linear_p = NAN;       // the linearised criterion of the plan's prediction
    double mc_p = NAN;           // Monte Carlo from the plan's prediction
    double simulated_p = NAN;    // mean over seeds of the fraction of region points stable
    double simulated_min = NAN;  // the worst seed
    double simulated_se = NAN;   // standard error of the mean over the seeds
    int failed = 0;              // calibrations that failed
    double max_centre_std_mm = NAN;
    double log_det = NAN;
    double plan_seconds = NAN;
  };
  std::vector<Row> rows;
  double nominal_margin = NAN;  // the sampled loop's margin at exact calibration
  double seconds = 0;
};

TaskEvidence MeasureTaskEvidence(const geometry::Rig& truth, const TaskEvidenceOptions& options);

}  // namespace vergence::evidence
