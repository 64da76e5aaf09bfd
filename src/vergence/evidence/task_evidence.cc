#include "vergence/evidence/task_evidence.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/evidence/plan_evidence.h"
#include "vergence/planning/plan.h"
#include "vergence/planning/task.h"
#include "vergence/util/error.h"

namespace vergence::evidence {

using namespace calibration;
using namespace planning;

void TaskEvidenceOptions::Check() const {
  Require(seeds >= 1 && seeds <= SeedsOf(seed_set).count,
          Param("seeds") + ": must be in 1.." + std::to_string(SeedsOf(seed_set).count));
  Require(!poses.empty(), "task evidence: no sizes");
  for (int n : poses) Require(n >= 6, "task evidence: poses must be >= 6");
  Require(candidates >= 6, "task evidence: candidates must be >= 6");
  Require(mc_samples >= 1, "task evidence: mc_samples must be >= 1");
}

TaskEvidence MeasureTaskEvidence(const geometry::Rig& truth, const TaskEvidenceOptions& eo) {
  eo.Check();
  const auto t0 = std::chrono::steady_clock::now();
  TaskEvidence ev;
  ev.options = eo;
  const uint64_t first = SeedsOf(eo.seed_set).first;
  const geometry::Rig nominal = EvidenceNominal(truth, EvidenceSeed(first, SeedUse::kNominal));
  const std::vector<PlanPose> candidates =
      EvidenceCandidates(eo.candidates, EvidenceSeed(first, SeedUse::kCandidates));
  const uint64_t directions_seed = EvidenceSeed(first, SeedUse::kTaskDirections);
  // The simulated pixels of experiment s (the planned logs), or its uniform poses.
  const auto seed_of = [&](const io::MotionLog* plan, int s) {
    return EvidenceSeed(first + static_cast<uint64_t>(s),
                        plan ? SeedUse::kSimulation : SeedUse::kUniform);
  };
  StabilityTask task = StabilityTask::OfBox(nominal, eo.region_lo, eo.region_hi, eo.region_samples);
  stability::SampledOptions so;
  so.gain = eo.gain;
  so.period = eo.period;
  so.delay = eo.delay;
  task.sampled = so;
  task.probability.samples = eo.mc_samples;
  task.probability.seed = directions_seed;
  task.probability.threads = 1;
  ev.nominal_margin = 1.0 - stability::AnalyseEigenvalue(so, 1.0).max_modulus;
  PlanOptions po;
  po.noise_px = eo.noise_px;
  po.lost_fraction = std::min(0.99, eo.outlier_fraction + eo.drop_fraction);
  po.threads = 1;
  std::vector<std::string> names, units;
  PlanParameters(nominal, false, &names, &units);
  const LinearStabilityTask linear(task, names, eo.directions, directions_seed);
  po.task = linear.ToPlanTask(eo.screen);
  CalibrateOptions fast;
  fast.covariance = false;
  // The loop with the true rig and a calibrated estimate: the fraction of region points stable.
  stability::MapProblem sim_problem = task.problem;
  sim_problem.truth = truth;
  stability::MapOptions mo;
  mo.threads = 1;
  mo.visibility = false;
  mo.sampled_stability = &so;
  const auto stable_fraction = [&](const geometry::Rig& estimate) {
    sim_problem.estimate = estimate;
    const stability::StabilityMap m = stability::ComputeMap(sim_problem, mo);
    int64_t stable = 0;
    for (uint8_t s : m.sampled_stable) stable += s;
    return static_cast<double>(stable) / static_cast<double>(m.Points());
  };
  const auto simulate = [&](const io::MotionLog* plan, int samples, uint64_t seed) {
    return SimulateLog(truth, EvidenceSimulation(eo.noise_px, eo.outlier_fraction, eo.drop_fraction,
                                                 plan, samples, seed));
  };
  // Simulated fractions over the seeds for a fixed plan (null: uniform poses every seed).
  const auto simulated = [&](const io::MotionLog* plan, int samples, TaskEvidence::Row* row) {
    std::vector<double> f;
    for (int s = 0; s < eo.seeds; ++s) {
      try {
        const SimulatedLog sim = simulate(plan, samples, seed_of(plan, s));
        f.push_back(stable_fraction(Calibrate(FromMotionLog(sim.log), &nominal, fast).rig));
      } catch (const InputError&) {
        ++row->failed;
      }
    }
    double sum = 0;
    for (double x : f) sum += x;
    row->simulated_p = f.empty() ? NAN : sum / static_cast<double>(f.size());
    row->simulated_min = f.empty() ? NAN : *std::min_element(f.begin(), f.end());
    double ss = 0;
    for (double x : f) ss += (x - row->simulated_p) * (x - row->simulated_p);
    row->simulated_se =
        f.size() > 1 ? std::sqrt(ss / static_cast<double>(f.size() - 1) / f.size()) : NAN;
  };
  for (int n : eo.poses) {
    po.poses = n;
    for (PlanCriterion c :
         {PlanCriterion::kDOptimal, PlanCriterion::kAOptimal, PlanCriterion::kTaskOptimal}) {
      po.criterion = c;
      TaskEvidence::Row row;
      row.criterion = ToString(c);
      row.poses = n;
      const CalibrationPlan plan = PlanCalibration(nominal, candidates, po);
      row.plan_seconds = plan.seconds;
      row.linear_p = linear.MeanPStable(plan.prediction.covariance);
      row.mc_p = task.MeanPStable(plan.prediction);
      row.max_centre_std_mm = 1e3 * plan.prediction.max_centre_std_m;
      row.log_det = plan.prediction.log_det;
      const io::MotionLog log = PlanMotionLog(plan.poses, false);
      simulated(&log, n, &row);
      ev.rows.push_back(row);
    }
    // Uniform poses: the prediction of each seed's draw, and the simulation.
    TaskEvidence::Row row;
    row.criterion = "uniform";
    row.poses = n;
    std::vector<double> lin, mc;
    for (int s = 0; s < eo.seeds; ++s) {
      const SimulatedLog sim = simulate(nullptr, n, seed_of(nullptr, s));
      const PlanPrediction p = PredictPlan(nominal, EvidencePoses(sim.log), po);
      if (!p.determined) continue;
      lin.push_back(linear.MeanPStable(p.covariance));
      if (s < 5) mc.push_back(task.MeanPStable(p));  // five draws: the Monte Carlo is the slow part
    }
    const auto mean = [](const std::vector<double>& v) {
      double sum = 0;
      for (double x : v) sum += x;
      return v.empty() ? NAN : sum / static_cast<double>(v.size());
    };
    row.linear_p = mean(lin);
    row.mc_p = mean(mc);
    simulated(nullptr, n, &row);
    ev.rows.push_back(row);
  }
  ev.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ev;
}

}  // namespace vergence::evidence
