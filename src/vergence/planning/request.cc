#include "vergence/planning/request.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "vergence/util/error.h"

namespace vergence::planning {

PlannedCalibration PlanFromRequest(const geometry::Rig& nominal, const PlanRequest& r) {
  PlannedCalibration out;
  PlanOptions& o = out.options;
  o = r.options;
  if (r.task && r.target_p_stable > 0) {
    const StabilityTask* task = r.task;
    const double target = r.target_p_stable;
    o.target_accepts = [task, target](const PlanPrediction& p) {
      return task->MeanPStable(p) >= target;
    };
  }
  if (r.candidate_log) {
    out.candidates = CandidatesFromLog(*r.candidate_log);
    o.orientations = r.candidate_log->has_orientations;
  } else {
    out.candidates = SampleCandidates(r.box);
    o.orientations = r.box.orientations;
    o.refine = r.refine && o.criterion != PlanCriterion::kTaskOptimal;
    o.refine_region = r.box;
  }
  // Task-optimal: the linearised probability of stability (task.h) as the criterion.
  if (o.criterion == PlanCriterion::kTaskOptimal) {
    Require(r.task != nullptr, "task: the task-optimal criterion needs the task's region");
    std::vector<std::string> names, units;
    PlanParameters(nominal, o.orientations, &names, &units);
    out.linear =
        std::make_shared<const LinearStabilityTask>(*r.task, names, r.task_directions, r.task_seed);
    o.task = out.linear->ToPlanTask(r.task_screen);
  }
  out.plan = PlanCalibration(nominal, out.candidates, o);
  if (r.task) out.mean_p_stable = r.task->MeanPStable(out.plan.prediction);
  return out;
}

std::vector<double> RandomSubsetSigma(const geometry::Rig& nominal,
                                      const std::vector<PlanPose>& candidates, int n,
                                      const PlanOptions& options, size_t parameters, uint64_t seed,
                                      int subsets, int* used) {
  std::mt19937_64 rng(seed);
  std::vector<int> idx(candidates.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<double> sum(parameters, 0.0);
  *used = 0;
  for (int k = 0; k < subsets && n <= static_cast<int>(idx.size()); ++k) {
    std::shuffle(idx.begin(), idx.end(), rng);
    std::vector<PlanPose> subset;
    for (int j = 0; j < n; ++j) subset.push_back(candidates[idx[j]]);
    const PlanPrediction p = PredictPlan(nominal, subset, options);
    if (!p.determined) continue;
    for (size_t j = 0; j < sum.size(); ++j) sum[j] += p.Sigma(static_cast<int>(j));
    ++*used;
  }
  for (double& v : sum) v = *used > 0 ? v / *used : NAN;
  return sum;
}

}  // namespace vergence::planning
