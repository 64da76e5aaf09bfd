// A calibration plan from plain options, as `vergence plan-calibration` makes one: the
// candidates (a log's poses, or sampled in a box and refined within it), the task-optimal
// criterion's linearised task, a target probability of stability, the plan, and the random
// subsets of the candidates its figure compares the plan with.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"
#include "vergence/planning/plan.h"
#include "vergence/planning/task.h"

namespace vergence::planning {

struct PlanRequest {
  // The planner's options (criterion, poses, noise, targets, tool offset, threads); the
  // candidates' orientations, the refinement and the task-optimal task are set from the fields
  // below.
  PlanOptions options;
  // The candidates: the poses of this log (with its orientations; not refined), else sampled
  // by `box` (with its orientations) and, with `refine`, refined within it (never for
  // task-optimal: plan.h).
  const io::MotionLog* candidate_log = nullptr;
  CandidateOptions box;
  bool refine = true;
  // The loop's stability over a region (null: none). Task-optimal needs it; with
  // `target_p_stable` > 0 the plan is the fewest poses whose expected P(stable) reaches it.
  const StabilityTask* task = nullptr;
  double target_p_stable = 0;
  // Task-optimal: the linearised task's directions and seed, and its exchange screen.
  int task_directions = 240;
  uint64_t task_seed = 1;
  int task_screen = 32;
};

struct PlannedCalibration {
  PlanOptions options;  // as planned (orientations, refinement, the task)
  std::vector<PlanPose> candidates;
  CalibrationPlan plan;
  // The task's expected P(stable) of the plan (Monte Carlo; NaN without a task).
  double mean_p_stable = NAN;
  // Task-optimal: the linearised task behind options.task (kept alive with it).
  std::shared_ptr<const LinearStabilityTask> linear;
};

PlannedCalibration PlanFromRequest(const geometry::Rig& nominal, const PlanRequest& request);

// The mean predicted σ per parameter (the order of PlanPrediction::parameter_names) of up to
// `subsets` random n-subsets of the candidates (seeded); NaN where no subset determines the
// rig. `used`: the subsets that did.
std::vector<double> RandomSubsetSigma(const geometry::Rig& nominal,
                                      const std::vector<PlanPose>& candidates, int n,
                                      const PlanOptions& options, size_t parameters, uint64_t seed,
                                      int subsets, int* used);

}  // namespace vergence::planning
