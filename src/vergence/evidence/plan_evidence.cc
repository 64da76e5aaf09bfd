#include "vergence/evidence/plan_evidence.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <utility>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/problem.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/camera.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"
#include "vergence/util/parallel.h"
#include "vergence/util/statistics.h"
#include "vergence/util/suggest.h"
#include "vergence/util/units.h"

namespace vergence::evidence {

namespace {

using namespace calibration;
using namespace planning;

// Camera-centre errors (mm) of a calibrated rig against the truth, appended per camera.
void AppendCentreErrors(const geometry::Rig& est, const geometry::Rig& truth,
                        std::vector<double>* errors) {
  for (size_t i = 0; i < truth.cameras.size(); ++i) {
    errors->push_back(1e3 * CentreError(est.cameras[i], truth.cameras[i]));
  }
}

// A random k-subset of the log's rows in which every camera sees at least `min_views` poses.
// Every draw, refused or not, takes one from `*draws_left`; `refused` counts the draws refused.
// Empty when the draws ran out before one was accepted.
std::vector<int> DrawSubset(std::mt19937_64& rng, const io::MotionLog& log, int k, int min_views,
                            int* draws_left, int* refused) {
  std::vector<int> idx(log.samples.size());
  while (*draws_left > 0) {
    --*draws_left;
    std::iota(idx.begin(), idx.end(), 0);
    std::shuffle(idx.begin(), idx.end(), rng);
    const std::vector<int> rows(idx.begin(), idx.begin() + k);
    bool feasible = true;
    for (int i = 0; i < log.num_cameras; ++i) {
      int views = 0;
      for (int r : rows) views += log.samples[r].pixels[i].has_value();
      feasible = feasible && views >= min_views;
    }
    if (feasible) return rows;
    ++*refused;
  }
  return {};
}

// Mean distance (mm) of the camera centres of the calibration of the log's rows (from the
// intrinsics alone, without covariance) from `reference`'s; NaN when it fails.
double SubsetDistance(const io::MotionLog& log, const std::vector<int>& rows,
                      const geometry::Rig& intrinsics, const geometry::Rig& reference) {
  io::MotionLog sub = log;
  sub.samples.clear();
  for (int r : rows) sub.samples.push_back(log.samples[r]);
  CalibrateOptions fast;
  fast.covariance = false;
  try {
    const CalibrateSummary s = Calibrate(FromMotionLog(sub), &intrinsics, fast);
    double d = 0;
    for (int i = 0; i < log.num_cameras; ++i) {
      d += CentreError(s.rig.cameras[i], reference.cameras[i]);
    }
    return 1e3 * d / log.num_cameras;
  } catch (const InputError&) {
    return static_cast<double>(NAN);
  }
}

// One recording of the control (seeded): the planner's distances (NaN: its calibration failed),
// the random subsets' distances and the fraction of them closer than each planner (a failed
// planner ranks last). No random distances when the recording's own calibration failed or no
// subset calibrated.
struct SimulatedSeed {
  std::array<double, 2> planner = {NAN, NAN}, closer = {NAN, NAN};
  std::vector<double> random;
};
SimulatedSeed MeasureSimulatedSeed(const PlanEvidenceOptions& eo, const io::MotionLog& log,
                                   const geometry::Rig& intrinsics, const CalibrateSummary& joint,
                                   int min_views, const PlanEvidence::RealSize& rs, uint64_t seed) {
  SimulatedSeed out;
  const io::MotionLog sim = SimulatedRecording(log, joint, seed);
  CalibrateSummary reference;
  try {
    reference = Calibrate(FromMotionLog(sim), &intrinsics, CalibrateOptions{});
  } catch (const InputError&) {
    return out;
  }
  for (int c = 0; c < 2; ++c) {
    out.planner[c] = SubsetDistance(sim, rs.planners[c].planned_rows, intrinsics, reference.rig);
  }
  std::mt19937_64 rng(seed);
  int refused = 0;
  for (int t = 0; t < eo.real_simulated_subsets; ++t) {
    int draws_left = 100000;  // for each subset
    const std::vector<int> rows = DrawSubset(rng, sim, rs.k, min_views, &draws_left, &refused);
    if (rows.empty()) break;
    const double d = SubsetDistance(sim, rows, intrinsics, reference.rig);
    if (std::isfinite(d)) out.random.push_back(d);
  }
  if (out.random.empty()) return out;
  for (int c = 0; c < 2; ++c) {
    int closer = 0;
    for (double d : out.random) closer += !(d >= out.planner[c]);
    out.closer[c] = static_cast<double>(closer) / static_cast<double>(out.random.size());
  }
  return out;
}

// The simulated control of one k (PlanEvidenceOptions::real_simulated_seeds) into `rs`.
void MeasureSimulatedRecording(const PlanEvidenceOptions& eo, const io::MotionLog& log,
                               const geometry::Rig& intrinsics, const CalibrateSummary& joint,
                               int min_views, PlanEvidence::RealSize* rs) {
  std::vector<SimulatedSeed> seeds(eo.real_simulated_seeds);
  util::ParallelFor(
      eo.real_simulated_seeds, util::ResolveThreads(eo.threads), [&](int64_t b, int64_t e) {
        for (int64_t s = b; s < e; ++s) {
          const uint64_t seed = eo.first_seed + 7919 * static_cast<uint64_t>(rs->k) + s;
          seeds[s] = MeasureSimulatedSeed(eo, log, intrinsics, joint, min_views, *rs, seed);
        }
      });
  std::array<std::vector<double>, 2> planner;
  std::vector<double> random;
  std::array<double, 2> real_closer;  // on the recording (a failed planner ranks last)
  for (int c = 0; c < 2; ++c) {
    const PlanEvidence::RealPlanner& pl = rs->planners[c];
    real_closer[c] = !std::isfinite(pl.planner_mm) ? 1.0
                     : rs->random > 0 ? static_cast<double>(pl.random_better) / rs->random
                                      : static_cast<double>(NAN);
  }
  for (PlanEvidence::RealPlanner& pl : rs->planners) pl.sim_random_closer = 0;
  for (const SimulatedSeed& s : seeds) {
    if (s.random.empty()) continue;
    ++rs->sim_seeds;
    for (int c = 0; c < 2; ++c) {
      PlanEvidence::RealPlanner& pl = rs->planners[c];
      pl.sim_in_best += s.closer[c] <= 0.1;
      pl.sim_as_bad += s.closer[c] >= real_closer[c];
      pl.sim_random_closer += s.closer[c];
      if (std::isfinite(s.planner[c])) {
        planner[c].push_back(s.planner[c]);
      } else {
        ++pl.sim_planner_failed;
      }
    }
    random.insert(random.end(), s.random.begin(), s.random.end());
  }
  for (int c = 0; c < 2; ++c) {
    PlanEvidence::RealPlanner& pl = rs->planners[c];
    pl.sim_random_closer = rs->sim_seeds ? pl.sim_random_closer / rs->sim_seeds : NAN;
    pl.sim_planner_median_mm = util::Median(planner[c]);
  }
  rs->sim_random_median_mm = util::Median(random);
}

// The evidence on the real recording.
void MeasureReal(const PlanEvidenceOptions& eo, PlanEvidence* ev) {
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  const std::string dir = eo.real_data_dir;
  const geometry::Rig intr = io::ReadVergenceRig(dir + "/intrinsics.json", check).rig;
  const io::MotionLog log = io::ReadMotions(dir + "/motions.csv");
  const CalibrateSummary joint = Calibrate(FromMotionLog(log), &intr, CalibrateOptions{});
  ev->real_joint_sigma_px = joint.sigma_px;
  const std::vector<PlanPose> candidates = CandidatesFromLog(log);
  PlanOptions po;
  po.orientations = log.has_orientations;
  if (!joint.tool_points.empty()) po.tool_offset = joint.tool_points[0];
  po.noise_px = joint.sigma_px;
  po.min_cameras = 1;
  po.threads = 1;
  const int cams = log.num_cameras;
  // The predicted RMS centre σ (mm) of the rows at the joint solution.
  const auto predicted = [&](const std::vector<int>& rows) {
    std::vector<PlanPose> poses;
    for (int r : rows) poses.push_back(candidates[r]);
    const PlanPrediction p = PredictPlan(joint.rig, poses, po);
    return p.determined ? std::sqrt(p.centre_trace_mm2 / cams) : static_cast<double>(INFINITY);
  };
  for (int k : eo.real_k) {
    PlanEvidence::RealSize rs;
    rs.k = k;
    po.poses = k;
    for (int c = 0; c < 2; ++c) {
      PlanEvidence::RealPlanner pl;
      pl.criterion = po.criterion = kEvidenceCriteria[c];
      pl.planned_rows = PlanCalibration(joint.rig, candidates, po).chosen;
      std::sort(pl.planned_rows.begin(), pl.planned_rows.end());
      pl.planner_mm = SubsetDistance(log, pl.planned_rows, intr, joint.rig);  // NaN: failed
      pl.planner_predicted_mm = predicted(pl.planned_rows);
      rs.planners.push_back(std::move(pl));
    }
    std::mt19937_64 rng(eo.first_seed + static_cast<uint64_t>(k));
    std::vector<double> dist, pred;
    int draws_left = 100000;
    while (rs.random + rs.random_failed < eo.real_subsets && draws_left > 0) {
      const std::vector<int> rows =
          DrawSubset(rng, log, k, po.min_views_per_camera, &draws_left, &rs.infeasible_draws);
      if (rows.empty()) break;
      const double d = SubsetDistance(log, rows, intr, joint.rig);
      if (!std::isfinite(d)) {
        ++rs.random_failed;
        continue;
      }
      ++rs.random;
      dist.push_back(d);
      const double p = predicted(rows);
      pred.push_back(p);
      for (PlanEvidence::RealPlanner& pl : rs.planners) {
        pl.random_better += !(d >= pl.planner_mm);
        pl.random_predicted_better += p < pl.planner_predicted_mm;
      }
    }
    rs.random_median_mm = util::Median(dist);
    rs.random_predicted_median_mm = util::Median(pred);
    rs.random_p10_mm = util::Quantile(dist, 0.1);
    rs.random_best_mm = dist.empty() ? NAN : *std::min_element(dist.begin(), dist.end());
    if (eo.real_simulated_seeds > 0) {
      MeasureSimulatedRecording(eo, log, intr, joint, po.min_views_per_camera, &rs);
    }
    ev->real.push_back(rs);
  }
}

}  // namespace

io::MotionLog SimulatedRecording(const io::MotionLog& log, const CalibrateSummary& joint,
                                 uint64_t seed) {
  SimulateOptions so;
  so.plan = &log;
  so.orientations = log.has_orientations;
  if (!joint.tool_points.empty()) so.tool_offset = joint.tool_points[0];
  so.noise_px = joint.sigma_px;
  so.seed = seed;
  io::MotionLog sim = SimulateLog(joint.rig, so).log;
  for (size_t j = 0; j < log.samples.size(); ++j) {
    for (int i = 0; i < log.num_cameras; ++i) {
      if (!log.samples[j].pixels[i]) sim.samples[j].pixels[i].reset();
    }
  }
  return sim;
}

geometry::Rig EvidenceNominal(const geometry::Rig& truth, uint64_t seed) {
  return PerturbRigRandomly(truth, 3.0, 0.03, seed);
}

SimulateOptions EvidenceSimulation(double noise_px, double outlier_fraction, double drop_fraction,
                                   const io::MotionLog* plan, int samples, uint64_t seed) {
  SimulateOptions so;
  so.noise_px = noise_px;
  so.outlier_fraction = outlier_fraction;
  so.drop_fraction = drop_fraction;
  so.seed = seed;
  so.plan = plan;
  so.samples = samples;
  return so;
}

const CriterionEvidence& PlanEvidence::Of(PlanCriterion criterion) const {
  for (const CriterionEvidence& ce : criteria) {
    if (ce.criterion == criterion) return ce;
  }
  VERGENCE_CHECK(false, "plan evidence: no evidence for " + planning::ToString(criterion));
  return criteria.front();
}

CriterionEvidence& PlanEvidence::Of(PlanCriterion criterion) {
  return const_cast<CriterionEvidence&>(std::as_const(*this).Of(criterion));
}

void PlanEvidenceOptions::Check() const {
  Require(seeds >= 1, "plan evidence: seeds must be >= 1");
  Require(poses >= 6, "plan evidence: poses must be >= 6");
  Require(candidates >= poses, "plan evidence: candidates must be >= poses");
  Require(reference_random >= 6, "plan evidence: reference_random must be >= 6");
  Require(target_std_m > 0, "plan evidence: target_std_m must be > 0");
  Require(real_subsets >= 1, "plan evidence: real_subsets must be >= 1");
  Require(real_simulated_seeds >= 0, "plan evidence: real_simulated_seeds must be >= 0");
  Require(real_simulated_subsets >= 1, "plan evidence: real_simulated_subsets must be >= 1");
}

std::vector<PlanPose> EvidenceCandidates(int count, uint64_t seed, CandidateOptions* uniform) {
  CandidateOptions co;
  co.count = count;
  co.seed = seed;
  co.lattice = true;
  std::vector<PlanPose> out = SampleCandidates(co);
  co.lattice = false;
  if (uniform) *uniform = co;
  return out;
}

std::vector<PlanPose> EvidencePoses(const io::MotionLog& log) {
  std::vector<PlanPose> poses;
  for (const io::MotionSample& m : log.samples) {
    PlanPose pose;
    pose.position = m.position;
    poses.push_back(pose);
  }
  return poses;
}

PlanEvidence MeasurePlanEvidence(const geometry::Rig& truth, const PlanEvidenceOptions& eo) {
  eo.Check();
  const auto t0 = std::chrono::steady_clock::now();
  PlanEvidence ev;
  ev.options = eo;
  for (const PlanCriterion c : kEvidenceCriteria) ev.criteria.push_back({.criterion = c});
  const int cams = static_cast<int>(truth.cameras.size());
  const geometry::Rig nominal = EvidenceNominal(truth, eo.first_seed);
  CandidateOptions co;
  const std::vector<PlanPose> candidates = EvidenceCandidates(eo.candidates, eo.first_seed, &co);
  PlanOptions po;
  po.poses = eo.poses;
  po.noise_px = eo.noise_px;
  po.lost_fraction = std::min(0.99, eo.outlier_fraction + eo.drop_fraction);
  po.threads = 1;
  // As plan-calibration --box plans by default: refined within the candidates' box.
  po.refine = true;
  po.refine_region = co;
  CalibrateOptions fast;
  fast.covariance = false;
  // The simulated logs' noise, glitches and drops, at `plan` (null: uniform) for `seed`.
  const auto simulation = [&](const io::MotionLog* plan, uint64_t seed) {
    return EvidenceSimulation(eo.noise_px, eo.outlier_fraction, eo.drop_fraction, plan, eo.poses,
                              seed);
  };
  // The poses of a reach plan without refinement (0: not within its most poses).
  const auto reached_unrefined = [&](PlanOptions reach) {
    reach.refine = false;
    const CalibrationPlan plan = PlanCalibration(nominal, candidates, reach);
    return plan.target_met ? static_cast<int>(plan.poses.size()) : 0;
  };
  // Uniform poses, new every seed.
  std::vector<double> uniform_err, uniform_pred;
  for (int s = 0; s < eo.seeds; ++s) {
    const SimulatedLog sim =
        SimulateLog(truth, simulation(nullptr, eo.first_seed + 1 + static_cast<uint64_t>(s)));
    const PlanPrediction pred = PredictPlan(nominal, EvidencePoses(sim.log), po);
    if (pred.determined) uniform_pred.push_back(std::sqrt(pred.centre_trace_mm2 / cams));
    try {
      AppendCentreErrors(Calibrate(FromMotionLog(sim.log), &nominal, fast).rig, truth,
                         &uniform_err);
    } catch (const InputError&) {
      ++ev.uniform_failed;
    }
  }
  ev.uniform_mean_mm = util::Mean(uniform_err);
  ev.uniform_max_mm = util::Max(uniform_err);
  ev.uniform_predicted_mm = util::Mean(uniform_pred);
  // The σ of many random poses.
  std::vector<double> reference;
  for (int s = 0; s < eo.seeds; ++s) {
    CandidateOptions rc = co;
    rc.count = eo.reference_random;
    rc.seed = eo.first_seed + 500 + static_cast<uint64_t>(s);
    const PlanPrediction p = PredictPlan(nominal, SampleCandidates(rc), po);
    if (p.determined) reference.push_back(1e3 * p.max_centre_std_m);
  }
  ev.reference_max_std_mm = util::Mean(reference);
  for (int c = 0; c < 2; ++c) {
    CriterionEvidence& ce = ev.criteria[c];
    po.criterion = ce.criterion;
    // N planned poses, simulated over the seeds.
    const CalibrationPlan plan = PlanCalibration(nominal, candidates, po);
    ce.planned_predicted_mm = std::sqrt(plan.prediction.centre_trace_mm2 / cams);
    ce.planned_path_m = plan.path_length_m;
    const io::MotionLog plan_log = PlanMotionLog(plan.poses, false);
    std::vector<double> planned_err;
    for (int s = 0; s < eo.seeds; ++s) {
      try {
        const SimulatedLog sim =
            SimulateLog(truth, simulation(&plan_log, eo.first_seed + 1 + static_cast<uint64_t>(s)));
        AppendCentreErrors(Calibrate(FromMotionLog(sim.log), &nominal, fast).rig, truth,
                           &planned_err);
      } catch (const InputError&) {
        ++ce.planned_failed;
      }
    }
    ce.planned_mean_mm = util::Mean(planned_err);
    ce.planned_max_mm = util::Max(planned_err);
    // The planned poses that reach the σ of many random ones.
    PlanOptions reach = po;
    reach.poses = 100;
    reach.target_std_m = 1e-3 * ev.reference_max_std_mm;
    reach.target_quantile = 0;  // predicted against predicted
    const CalibrationPlan reached = PlanCalibration(nominal, candidates, reach);
    ce.reach_poses = reached.target_met ? static_cast<int>(reached.poses.size()) : 0;
    ce.reach_max_std_mm = 1e3 * reached.prediction.max_centre_std_m;
    ce.planned_max_std_mm = 1e3 * plan.prediction.max_centre_std_m;
    ce.planned_coincident = plan.coincident_poses;
    ce.reach_coincident = reached.coincident_poses;
    ce.reach_poses_unrefined = reached_unrefined(reach);
    // A plan for the target σ.
    PlanOptions target = po;
    target.poses = 100;
    target.target_std_m = eo.target_std_m;
    const CalibrationPlan tplan = PlanCalibration(nominal, candidates, target);
    ce.target_poses = static_cast<int>(tplan.poses.size());
    ce.target_predicted_mm = 1e3 * tplan.prediction.max_centre_std_m;
    ce.target_inflation = tplan.target_inflation;
    const io::MotionLog tlog = PlanMotionLog(tplan.poses, false);
    std::vector<double> reported, err2;
    for (int s = 0; s < eo.seeds; ++s) {
      const SimulateOptions so = simulation(&tlog, eo.first_seed + 1000 + static_cast<uint64_t>(s));
      try {
        const CalibrateSummary sm =
            Calibrate(FromMotionLog(SimulateLog(truth, so).log), &nominal, CalibrateOptions{});
        double worst = 0;
        for (int i = 0; i < cams; ++i) {
          worst = std::max(worst, sm.cameras[i].std_centre_mm.maxCoeff());
          const Eigen::Vector3d e = 1e3 * (sm.rig.cameras[i].c - truth.cameras[i].c);
          for (int a = 0; a < 3; ++a) err2.push_back(e[a] * e[a]);
        }
        reported.push_back(worst);
        ce.target_met += worst <= 1e3 * eo.target_std_m;
      } catch (const InputError&) {
        ++ce.target_failed;
      }
    }
    ce.target_reported_median_mm = util::Median(reported);
    ce.target_error_rms_mm = std::sqrt(util::Mean(err2));
  }
  {
    // MV-optimal (the largest centre variance, the measure itself) for the same reach.
    PlanOptions reach = po;
    reach.criterion = PlanCriterion::kMvOptimal;
    reach.poses = 100;
    reach.target_std_m = 1e-3 * ev.reference_max_std_mm;
    reach.target_quantile = 0;
    const CalibrationPlan reached = PlanCalibration(nominal, candidates, reach);
    CriterionEvidence& mv = ev.Of(PlanCriterion::kMvOptimal);
    mv.reach_poses = reached.target_met ? static_cast<int>(reached.poses.size()) : 0;
    mv.reach_max_std_mm = 1e3 * reached.prediction.max_centre_std_m;
    mv.reach_coincident = reached.coincident_poses;
    mv.reach_poses_unrefined = reached_unrefined(reach);
    reach.poses = eo.poses;
    reach.target_std_m = 0;
    mv.planned_max_std_mm =
        1e3 * PlanCalibration(nominal, candidates, reach).prediction.max_centre_std_m;
  }
  if (!eo.real_data_dir.empty()) MeasureReal(eo, &ev);
  ev.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ev;
}

}  // namespace vergence::evidence
