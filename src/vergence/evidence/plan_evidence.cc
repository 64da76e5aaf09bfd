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
          const uint64_t seed = EvidenceSeed(SeedsOf(eo.seed_set).first + static_cast<uint64_t>(s),
                                             SeedUse::kRealSimulation, rs->k);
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

// The camera-centre errors (mm, per camera) of the log calibrated from `nominal`; empty when the
// calibration fails.
std::vector<double> CalibratedErrors(const io::MotionLog& log, const geometry::Rig& nominal,
                                     const geometry::Rig& truth) {
  CalibrateOptions fast;
  fast.covariance = false;
  std::vector<double> errors;
  try {
    AppendCentreErrors(Calibrate(FromMotionLog(log), &nominal, fast).rig, truth, &errors);
  } catch (const InputError&) {
    errors.clear();
  }
  return errors;
}

// The predicted RMS centre σ per camera (mm), √(Σ var / cameras); NaN when undetermined.
double PredictedRms(const PlanPrediction& p, int cameras) {
  return p.determined ? std::sqrt(p.centre_trace_mm2 / cameras) : static_cast<double>(NAN);
}

// One experiment of the simulated evidence: its nominal rig, candidates and plan options.
struct Experiment {
  uint64_t seed = 0;
  geometry::Rig nominal;
  CandidateOptions box;  // the candidates' box, without the lattice
  std::vector<PlanPose> candidates;
  PlanOptions plan;  // N poses, refined within the box
};
Experiment MakeExperiment(const geometry::Rig& truth, const PlanEvidenceOptions& eo,
                          uint64_t seed) {
  Experiment x;
  x.seed = seed;
  x.nominal = EvidenceNominal(truth, EvidenceSeed(seed, SeedUse::kNominal));
  x.candidates =
      EvidenceCandidates(eo.candidates, EvidenceSeed(seed, SeedUse::kCandidates), &x.box);
  x.plan.poses = eo.poses;
  x.plan.noise_px = eo.noise_px;
  x.plan.lost_fraction = std::min(0.99, eo.outlier_fraction + eo.drop_fraction);
  x.plan.threads = 1;
  // As plan-calibration --box plans by default: refined within the candidates' box.
  x.plan.refine = true;
  x.plan.refine_region = x.box;
  return x;
}

// What one experiment measured: per camera errors (empty: the calibration failed), predictions.
struct ExperimentOutcome {
  std::array<std::vector<double>, 2> planned;  // D, A
  std::array<double, 2> planned_predicted = {NAN, NAN}, path = {NAN, NAN};
  std::array<double, 2> coincident = {NAN, NAN};
  std::array<double, 3> max_std = {NAN, NAN, NAN};  // D, A, MV at N poses (MV: reach only)
  std::vector<double> uniform, corners;
  double uniform_predicted = NAN, corners_predicted = NAN;
  // Reach experiments only.
  double reference = NAN;
  std::array<int, 3> reach = {0, 0, 0};  // D, A, MV
  std::array<double, 3> reach_std = {NAN, NAN, NAN}, reach_coincident = {NAN, NAN, NAN};
  int corners_reach = 0;
};

// The most poses a reach plan may take.
constexpr int kReachMostPoses = 100;

ExperimentOutcome MeasureExperiment(const geometry::Rig& truth, const PlanEvidenceOptions& eo,
                                    const Experiment& x, bool reach) {
  ExperimentOutcome out;
  const int cams = static_cast<int>(truth.cameras.size());
  const auto simulate = [&](const io::MotionLog* plan, SeedUse use) {
    return SimulateLog(truth, EvidenceSimulation(eo.noise_px, eo.outlier_fraction, eo.drop_fraction,
                                                 plan, eo.poses, EvidenceSeed(x.seed, use)))
        .log;
  };
  const io::MotionLog uniform = simulate(nullptr, SeedUse::kUniform);
  out.uniform_predicted =
      PredictedRms(PredictPlan(x.nominal, EvidencePoses(uniform), x.plan), cams);
  out.uniform = CalibratedErrors(uniform, x.nominal, truth);
  const std::vector<PlanPose> corners = BoxCornersAndCentre(x.box.box_min, x.box.box_max, eo.poses);
  const io::MotionLog corners_log = PlanMotionLog(corners, false);
  out.corners_predicted = PredictedRms(PredictPlan(x.nominal, corners, x.plan), cams);
  out.corners = CalibratedErrors(simulate(&corners_log, SeedUse::kSimulation), x.nominal, truth);
  for (int c = 0; c < 2; ++c) {
    PlanOptions po = x.plan;
    po.criterion = kEvidenceCriteria[c];
    const CalibrationPlan plan = PlanCalibration(x.nominal, x.candidates, po);
    out.planned_predicted[c] = PredictedRms(plan.prediction, cams);
    out.path[c] = plan.path_length_m;
    out.coincident[c] = plan.coincident_poses;
    out.max_std[c] = 1e3 * plan.prediction.max_centre_std_m;
    const io::MotionLog log = PlanMotionLog(plan.poses, false);
    out.planned[c] = CalibratedErrors(simulate(&log, SeedUse::kSimulation), x.nominal, truth);
  }
  if (!reach) return out;
  // The σ of many random poses, and the fewest planned (or corner) poses that reach it.
  CandidateOptions rc = x.box;
  rc.count = eo.reference_random;
  rc.seed = EvidenceSeed(x.seed, SeedUse::kReference);
  const PlanPrediction ref = PredictPlan(x.nominal, SampleCandidates(rc), x.plan);
  if (!ref.determined) return out;
  out.reference = 1e3 * ref.max_centre_std_m;
  for (int c = 0; c < 3; ++c) {
    PlanOptions po = x.plan;
    po.criterion = kEvidenceCriteria[c];
    if (c == 2)
      out.max_std[c] =
          1e3 * PlanCalibration(x.nominal, x.candidates, po).prediction.max_centre_std_m;
    po.poses = kReachMostPoses;
    po.target_std_m = ref.max_centre_std_m;
    po.target_quantile = 0;  // predicted against predicted
    const CalibrationPlan reached = PlanCalibration(x.nominal, x.candidates, po);
    out.reach[c] = reached.target_met ? static_cast<int>(reached.poses.size()) : 0;
    out.reach_std[c] = 1e3 * reached.prediction.max_centre_std_m;
    out.reach_coincident[c] = reached.coincident_poses;
  }
  // Adding poses only adds information, so the corners' σ does not grow with their number.
  for (int n = 9; n <= kReachMostPoses && out.corners_reach == 0; ++n) {
    const PlanPrediction p =
        PredictPlan(x.nominal, BoxCornersAndCentre(x.box.box_min, x.box.box_max, n), x.plan);
    if (p.determined && p.max_centre_std_m <= ref.max_centre_std_m) out.corners_reach = n;
  }
  return out;
}

// Mean over the cameras per experiment (NaN: failed), and the failures.
std::vector<double> ExperimentMeans(const std::vector<std::vector<double>>& errors, int* failed) {
  std::vector<double> means;
  for (const std::vector<double>& e : errors) {
    means.push_back(e.empty() ? static_cast<double>(NAN) : util::Mean(e));
    *failed += e.empty();
  }
  return means;
}

// Σ num / Σ den over the experiments finite in both, with its bootstrap interval.
RatioEstimate RatioOfMeans(const std::vector<double>& num, const std::vector<double>& den,
                           const util::BootstrapOptions& bootstrap) {
  std::vector<double> a, b;
  for (size_t i = 0; i < num.size() && i < den.size(); ++i) {
    if (std::isfinite(num[i]) && std::isfinite(den[i])) a.push_back(num[i]), b.push_back(den[i]);
  }
  RatioEstimate r;
  r.experiments = static_cast<int>(a.size());
  if (a.empty()) return r;
  r.value = util::Mean(a) / util::Mean(b);
  r.ci = util::PercentileBootstrap(
      r.experiments,
      [&](const std::vector<int>& idx) {
        double sa = 0, sb = 0;
        for (int i : idx) sa += a[i], sb += b[i];
        return sa / sb;
      },
      bootstrap);
  return r;
}

// The mean reach over the experiments that reached (> 0), its interval, and the misses.
void SummariseReach(const std::vector<int>& poses, const util::BootstrapOptions& bootstrap,
                    double* mean, util::Interval* ci, int* missed) {
  std::vector<double> reached;
  for (int n : poses) {
    if (n > 0) reached.push_back(n);
    *missed += n == 0;
  }
  *mean = util::Mean(reached);
  *ci = util::BootstrapMean(reached, bootstrap);
}

// Camera-centre errors over every camera of every experiment: mean and max into the baseline.
BaselineEvidence SummariseBaseline(const std::vector<std::vector<double>>& errors,
                                   const std::vector<double>& predicted) {
  BaselineEvidence b;
  b.experiment_mm = ExperimentMeans(errors, &b.failed);
  std::vector<double> all, pred;
  for (const std::vector<double>& e : errors) all.insert(all.end(), e.begin(), e.end());
  for (double p : predicted) {
    if (std::isfinite(p)) pred.push_back(p);
  }
  b.mean_mm = util::Mean(all);
  b.max_mm = util::Max(all);
  b.predicted_mm = util::Mean(pred);
  return b;
}

// A plan for the target σ at the first experiment, simulated once per experiment.
void MeasureTarget(const geometry::Rig& truth, const PlanEvidenceOptions& eo, const Experiment& x,
                   CriterionEvidence* ce) {
  const int cams = static_cast<int>(truth.cameras.size());
  PlanOptions target = x.plan;
  target.criterion = ce->criterion;
  target.poses = kReachMostPoses;
  target.target_std_m = eo.target_std_m;
  const CalibrationPlan tplan = PlanCalibration(x.nominal, x.candidates, target);
  ce->target_poses = static_cast<int>(tplan.poses.size());
  ce->target_predicted_mm = 1e3 * tplan.prediction.max_centre_std_m;
  ce->target_inflation = tplan.target_inflation;
  const io::MotionLog tlog = PlanMotionLog(tplan.poses, false);
  const uint64_t first = SeedsOf(eo.seed_set).first;
  std::vector<double> reported, err2;
  for (int s = 0; s < eo.seeds; ++s) {
    const SimulateOptions so =
        EvidenceSimulation(eo.noise_px, eo.outlier_fraction, eo.drop_fraction, &tlog, eo.poses,
                           EvidenceSeed(first + static_cast<uint64_t>(s), SeedUse::kTarget));
    try {
      const CalibrateSummary sm =
          Calibrate(FromMotionLog(SimulateLog(truth, so).log), &x.nominal, CalibrateOptions{});
      double worst = 0;
      for (int i = 0; i < cams; ++i) {
        worst = std::max(worst, sm.cameras[i].std_centre_mm.maxCoeff());
        const Eigen::Vector3d e = 1e3 * (sm.rig.cameras[i].c - truth.cameras[i].c);
        for (int a = 0; a < 3; ++a) err2.push_back(e[a] * e[a]);
      }
      reported.push_back(worst);
      ce->target_met += worst <= 1e3 * eo.target_std_m;
    } catch (const InputError&) {
      ++ce->target_failed;
    }
  }
  ce->target_reported_median_mm = util::Median(reported);
  ce->target_error_rms_mm = std::sqrt(util::Mean(err2));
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
    std::mt19937_64 rng(EvidenceSeed(SeedsOf(eo.seed_set).first, SeedUse::kRealSubsets, k));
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

EvidenceSeeds SeedsOf(EvidenceSeedSet set) {
  return set == EvidenceSeedSet::kHeldOut ? kHeldOutSeeds : kTuningSeeds;
}

std::string ToString(EvidenceSeedSet set) {
  return set == EvidenceSeedSet::kHeldOut ? "held-out" : "tuning";
}

uint64_t EvidenceSeed(uint64_t experiment, SeedUse use, int index) {
  VERGENCE_CHECK(index >= 0 && index < kSeedIndices, "evidence seed: index out of range");
  return (experiment * kSeedUses + static_cast<uint64_t>(use)) * kSeedIndices +
         static_cast<uint64_t>(index);
}

std::vector<PlanPose> BoxCornersAndCentre(const Eigen::Vector3d& box_min,
                                          const Eigen::Vector3d& box_max, int count) {
  std::vector<PlanPose> poses(static_cast<size_t>(std::max(0, count)));
  for (int i = 0; i < count; ++i) {
    const int j = i % 9;
    Eigen::Vector3d& p = poses[i].position;
    if (j == 8) {
      p = 0.5 * (box_min + box_max);
      continue;
    }
    for (int a = 0; a < 3; ++a) p[a] = (j >> a) & 1 ? box_max[a] : box_min[a];
  }
  return poses;
}

geometry::Rig RealWideBaselineRig(const std::string& real_data_dir) {
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  const geometry::Rig intr = io::ReadVergenceRig(real_data_dir + "/intrinsics.json", check).rig;
  const io::MotionLog log = io::ReadMotions(real_data_dir + "/motions.csv");
  const CalibrateSummary joint = Calibrate(FromMotionLog(log), &intr, CalibrateOptions{});
  const Eigen::Vector3d tool =
      joint.tool_points.empty() ? Eigen::Vector3d::Zero() : joint.tool_points[0];
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const io::MotionSample& m : log.samples) centre += m.position + m.orientation * tool;
  centre /= static_cast<double>(log.samples.size());
  geometry::Rig rig = joint.rig;
  for (geometry::Camera& cam : rig.cameras) cam.c -= centre;
  return rig;
}

void PlanEvidenceOptions::Check() const {
  const EvidenceSeeds set = SeedsOf(seed_set);
  Require(seeds >= 1 && seeds <= set.count, Param("seeds") + ": must be in 1.." +
                                                std::to_string(set.count) + " (the " +
                                                ToString(seed_set) + " set's experiments)");
  Require(reach_seeds >= 0 && reach_seeds <= seeds, Param("reach_seeds") + ": must be in 0..seeds");
  Require(poses >= 6, Param("poses") + ": must be >= 6");
  Require(candidates >= poses, Param("candidates") + ": must be >= poses");
  Require(reference_random >= 6, Param("reference_random") + ": must be >= 6");
  Require(target_std_m > 0, Param("target_std_m") + ": must be > 0");
  Require(real_subsets >= 1, Param("real_subsets") + ": must be >= 1");
  for (int k : real_k) {
    Require(k >= 1 && k < kSeedIndices,
            Param("real_k") + ": must be in 1.." + std::to_string(kSeedIndices - 1));
  }
  Require(real_simulated_seeds >= 0 && real_simulated_seeds <= set.count,
          Param("real_simulated_seeds") + ": must be in 0.." + std::to_string(set.count));
  Require(real_simulated_subsets >= 1, Param("real_simulated_subsets") + ": must be >= 1");
  bootstrap.Check();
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
  for (const PlanCriterion c : kEvidenceCriteria) {
    CriterionEvidence ce;
    ce.criterion = c;
    ev.criteria.push_back(ce);
  }
  const uint64_t first = SeedsOf(eo.seed_set).first;
  std::vector<ExperimentOutcome> outcomes(static_cast<size_t>(eo.seeds));
  util::ParallelFor(eo.seeds, util::ResolveThreads(eo.threads), [&](int64_t b, int64_t e) {
    for (int64_t s = b; s < e; ++s) {
      const Experiment x = MakeExperiment(truth, eo, first + static_cast<uint64_t>(s));
      outcomes[s] = MeasureExperiment(truth, eo, x, s < eo.reach_seeds);
    }
  });
  std::vector<std::vector<double>> uniform, corners;
  std::vector<double> uniform_pred, corners_pred;
  for (const ExperimentOutcome& o : outcomes) {
    uniform.push_back(o.uniform);
    corners.push_back(o.corners);
    uniform_pred.push_back(o.uniform_predicted);
    corners_pred.push_back(o.corners_predicted);
  }
  ev.uniform = SummariseBaseline(uniform, uniform_pred);
  ev.corners = SummariseBaseline(corners, corners_pred);
  ev.uniform_over_corners =
      RatioOfMeans(ev.uniform.experiment_mm, ev.corners.experiment_mm, eo.bootstrap);
  // The mean of a per-experiment value over the experiments where it is finite.
  const auto mean_of = [&](const auto& field, int n) {
    std::vector<double> v;
    for (int s = 0; s < n; ++s) {
      if (std::isfinite(field(outcomes[s]))) v.push_back(field(outcomes[s]));
    }
    return util::Mean(v);
  };
  for (int c = 0; c < 3; ++c) {
    CriterionEvidence& ce = ev.criteria[c];
    if (c < 2) {
      std::vector<std::vector<double>> planned;
      std::vector<double> pred;
      for (const ExperimentOutcome& o : outcomes) {
        planned.push_back(o.planned[c]);
        pred.push_back(o.planned_predicted[c]);
      }
      const BaselineEvidence p = SummariseBaseline(planned, pred);
      ce.planned_experiment_mm = p.experiment_mm;
      ce.planned_mean_mm = p.mean_mm;
      ce.planned_max_mm = p.max_mm;
      ce.planned_failed = p.failed;
      ce.planned_predicted_mm = p.predicted_mm;
      ce.planned_path_m = mean_of([&](const ExperimentOutcome& o) { return o.path[c]; }, eo.seeds);
      ce.planned_coincident =
          mean_of([&](const ExperimentOutcome& o) { return o.coincident[c]; }, eo.seeds);
      ce.uniform_over_planned =
          RatioOfMeans(ev.uniform.experiment_mm, ce.planned_experiment_mm, eo.bootstrap);
      ce.corners_over_planned =
          RatioOfMeans(ev.corners.experiment_mm, ce.planned_experiment_mm, eo.bootstrap);
    }
    ce.planned_max_std_mm = mean_of([&](const ExperimentOutcome& o) { return o.max_std[c]; },
                                    c < 2 ? eo.seeds : eo.reach_seeds);
    for (int s = 0; s < eo.reach_seeds; ++s) {
      if (std::isfinite(outcomes[s].reference)) {
        ce.reach_experiment_poses.push_back(outcomes[s].reach[c]);
      }
    }
    SummariseReach(ce.reach_experiment_poses, eo.bootstrap, &ce.reach_mean_poses, &ce.reach_ci,
                   &ce.reach_missed);
    ce.reach_max_std_mm =
        mean_of([&](const ExperimentOutcome& o) { return o.reach[c] > 0 ? o.reach_std[c] : NAN; },
                eo.reach_seeds);
    ce.reach_coincident = mean_of(
        [&](const ExperimentOutcome& o) { return o.reach[c] > 0 ? o.reach_coincident[c] : NAN; },
        eo.reach_seeds);
  }
  for (int s = 0; s < eo.reach_seeds; ++s) {
    if (!std::isfinite(outcomes[s].reference)) continue;
    ev.reference_experiment_mm.push_back(outcomes[s].reference);
    ev.corners_reach_experiment_poses.push_back(outcomes[s].corners_reach);
  }
  ev.reference_max_std_mm = util::Mean(ev.reference_experiment_mm);
  SummariseReach(ev.corners_reach_experiment_poses, eo.bootstrap, &ev.corners_reach_mean_poses,
                 &ev.corners_reach_ci, &ev.corners_reach_missed);
  if (eo.plan_for_target) {
    const Experiment x = MakeExperiment(truth, eo, first);
    for (int c = 0; c < 2; ++c) MeasureTarget(truth, eo, x, &ev.criteria[c]);
  }
  if (!eo.real_data_dir.empty()) MeasureReal(eo, &ev);
  ev.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ev;
}

}  // namespace vergence::evidence
