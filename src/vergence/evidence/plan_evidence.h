// The planner's evidence for reports/calibration.md (docs/method.md, "Planning a calibration"):
// planned against uniform poses in simulation, the poses that reach the σ of many random ones, a
// plan for a target σ, and the choice of k recorded poses on the real recording.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"
#include "vergence/planning/plan.h"
#include "vergence/util/statistics.h"

namespace vergence::evidence {

using calibration::CalibrateSummary;
using calibration::SimulateOptions;
using planning::CandidateOptions;
using planning::PlanCriterion;
using planning::PlanPose;

// The planner's evidence is measured on one of two named, disjoint seed sets. Each set is a range
// of experiment seeds (EvidenceSeeds::first .. first + count − 1); every random draw of one
// experiment (its nominal rig, candidates, uniform poses, simulated pixels, ...) is seeded by
// EvidenceSeed(experiment, use, index), which is one-to-one, so disjoint ranges draw disjoint
// seeds.
enum class EvidenceSeedSet {
  // The seeds the planner was developed and judged on (its lattice candidates, refinement, the
  // MV-optimal power mean): use them while changing the planner.
  kTuning,
  // For reports/calibration.md only: nothing in the planner may be tuned or judged on these, so
  // that the report's figures are not fitted to its seeds.
  kHeldOut,
};
struct EvidenceSeeds {
  uint64_t first = 0;
  int count = 0;  // the most experiments the set holds
};
inline constexpr EvidenceSeeds kTuningSeeds = {3000, 100};
inline constexpr EvidenceSeeds kHeldOutSeeds = {7100, 100};
EvidenceSeeds SeedsOf(EvidenceSeedSet set);
std::string ToString(EvidenceSeedSet set);  // "tuning", "held-out"

// What a seed draws within one experiment.
enum class SeedUse : int {
  kNominal,         // the nominal rig (EvidenceNominal)
  kCandidates,      // the candidates (EvidenceCandidates)
  kUniform,         // the uniform poses and their simulated log
  kSimulation,      // the simulated pixels of the planned and the corners' logs
  kReference,       // the many random poses whose σ the planner is to reach
  kTarget,          // the simulated logs of the plan for a target σ
  kRealSubsets,     // random subsets of the real recording (index: k)
  kRealSimulation,  // the real recording simulated without model error (index: k)
  kTaskDirections,  // the task-optimal criterion's directions and Monte Carlo draws
};
inline constexpr int kSeedUses = 9;
inline constexpr int kSeedIndices = 64;  // index of EvidenceSeed: 0 .. kSeedIndices − 1
// The seed of `use` (with `index`, e.g. a subset size) in experiment `experiment`:
// (experiment · kSeedUses + use) · kSeedIndices + index, one-to-one.
uint64_t EvidenceSeed(uint64_t experiment, SeedUse use, int index = 0);

// The evidence of reports/calibration.md for the planner (docs/method.md, "Planning a
// calibration"), measured by simulation and on the real recording, over the experiments
// `seeds` of `seed_set` (its first `seeds` experiment seeds). Each experiment draws its own
// nominal rig (the truth with each camera turned 3° and moved 3 cm), its own `candidates` in the
// 24 cm cube at the target, and its own noise, glitches and drops (as below):
// - planned against uniform: `poses` poses planned (D-, A-optimal, refined within the box, as
//   plan-calibration --box plans) at the experiment's nominal rig, against `poses` uniform in
//   the same cube and against the box's 8 corners and centre repeated (BoxCornersAndCentre); one
//   simulated log of each, calibrated from the nominal rig; the camera-centre errors, and per
//   experiment their mean over the cameras;
// - the predicted largest centre σ of `reference_random` random poses and the fewest planned poses
//   that reach it (D, A and MV-optimal, refined; the corners repeated), in the first
//   `reach_seeds` experiments (the slow part);
// - the ratios of mean errors (uniform / planned, corners / planned) and the mean reach, each
//   with a percentile bootstrap interval over the experiments (`bootstrap`);
// - a plan for `target_std_m` at the first experiment's nominal rig and candidates (glitch rate
//   as simulated, quantile 0.9), simulated once per experiment: how often calibrate's own σ of
//   every centre coordinate is within the target, and the errors (`plan_for_target`);
// - on the real recording (`real_data_dir`; empty: skipped): the joint calibration of all poses
//   is the reference; the planner chooses k of the recorded poses (candidates = the recording,
//   at the joint solution, its σ̂ as the noise) against `real_subsets` random k-subsets every
//   camera of which sees at least 6 poses (calibrate's minimum); each subset calibrated from the
//   intrinsics alone (as the joint); the mean distance of its camera centres from the joint's.
struct PlanEvidenceOptions {
  // The tuning set by default: the report asks for the held-out set by name.
  EvidenceSeedSet seed_set = EvidenceSeedSet::kTuning;
  int seeds = 20;
  int reach_seeds = 10;  // at most `seeds`
  int poses = 12;
  int candidates = 5000;
  double noise_px = 0.3, outlier_fraction = 0.05, drop_fraction = 0.05;
  int reference_random = 100;
  bool plan_for_target = true;
  double target_std_m = 0.5e-3;
  util::BootstrapOptions bootstrap;  // over the experiments (2000 resamples, seed 1)
  std::string real_data_dir;
  std::vector<int> real_k = {6, 8, 10};
  int real_subsets = 200;
  // The same choice on the recording simulated without model error (0 seeds: skipped): the
  // recorded poses and detections kept, each pixel replaced by the joint solution's projection
  // plus N(0, σ̂²); per seed the simulated joint calibration is the reference, the planner's rows
  // (as chosen on the recording) against `real_simulated_subsets` random k-subsets. It says how
  // often a planner ranks in the best 10 % by one recording's luck when the model is exact.
  int real_simulated_seeds = 20;
  int real_simulated_subsets = 40;
  int threads = 0;  // for the experiments and the simulated seeds (util::ResolveThreads)
  void Check() const;
};

// A ratio of mean errors over the experiments in which both calibrations succeeded, with its
// percentile bootstrap interval (the experiments resampled in pairs).
struct RatioEstimate {
  double value = NAN;
  util::Interval ci;
  int experiments = 0;
};

// What the evidence measured for one criterion. D- and A-optimal are measured throughout;
// MV-optimal (the largest centre variance, the measure itself) only for the reach and the
// largest predicted centre σ of the N-pose plan (its other fields stay NaN and 0).
struct CriterionEvidence {
  PlanCriterion criterion = PlanCriterion::kDOptimal;
  // Planned against uniform: per experiment the mean camera-centre error over the cameras (mm;
  // NaN: the calibration failed); over every camera of every experiment the mean and the max.
  std::vector<double> planned_experiment_mm;
  double planned_mean_mm = NAN, planned_max_mm = NAN;
  int planned_failed = 0;             // calibrations that failed (of seeds)
  double planned_predicted_mm = NAN;  // predicted RMS centre error per camera (mean)
  double planned_path_m = NAN;        // mean over the experiments
  double planned_max_std_mm = NAN;    // largest predicted centre σ of the N-pose plan (mean)
  double planned_coincident = NAN;    // poses within 1 mm of another (mean)
  RatioEstimate uniform_over_planned, corners_over_planned;
  // Reaching the σ of many random poses, per reach experiment: the refined planned poses that
  // reach it (0: not within 100); their mean over the experiments that reached it, its interval,
  // the experiments that did not; the mean largest predicted centre σ of the reaching plans and
  // their poses within 1 mm of another.
  std::vector<int> reach_experiment_poses;
  double reach_mean_poses = NAN;
  util::Interval reach_ci;
  int reach_missed = 0;
  double reach_max_std_mm = NAN, reach_coincident = NAN;
  // The target (the first experiment's plan).
  int target_poses = 0;
  double target_predicted_mm = NAN;  // largest predicted centre σ of the plan
  double target_inflation = NAN;
  // Seeds whose calibrate σ meets it; failed calibrations.
  int target_met = 0, target_failed = 0;
  double target_reported_median_mm = NAN;  // median of calibrate's largest σ
  double target_error_rms_mm = NAN;        // RMS over seeds and centre coordinates
};

// A baseline without planning (uniform poses, the box's corners): per experiment the mean
// camera-centre error over the cameras (mm; NaN: failed), the mean and max over every camera,
// the failed calibrations and the mean predicted RMS centre error.
struct BaselineEvidence {
  std::vector<double> experiment_mm;
  double mean_mm = NAN, max_mm = NAN;
  int failed = 0;
  double predicted_mm = NAN;
};

// The planned criteria of the evidence, in the order of PlanEvidence::criteria; the real
// recording's choice uses the first two (D, A).
inline constexpr std::array<PlanCriterion, 3> kEvidenceCriteria = {
    PlanCriterion::kDOptimal, PlanCriterion::kAOptimal, PlanCriterion::kMvOptimal};

struct PlanEvidence {
  PlanEvidenceOptions options;
  // One per criterion of kEvidenceCriteria, in its order.
  std::vector<CriterionEvidence> criteria;
  const CriterionEvidence& Of(PlanCriterion criterion) const;
  CriterionEvidence& Of(PlanCriterion criterion);
  BaselineEvidence uniform;  // new uniform poses every experiment
  BaselineEvidence corners;  // the box's corners and centre, repeated (BoxCornersAndCentre)
  RatioEstimate uniform_over_corners;
  // The predicted largest centre σ of reference_random poses: per reach experiment, the mean.
  std::vector<double> reference_experiment_mm;
  double reference_max_std_mm = NAN;
  // The corners repeated: per reach experiment the fewest that reach the reference (0: not within
  // 100), their mean over those that did and its interval, and those that did not.
  std::vector<int> corners_reach_experiment_poses;
  double corners_reach_mean_poses = NAN;
  util::Interval corners_reach_ci;
  int corners_reach_missed = 0;
  // The real recording: per k, the planner (D- and A-optimal) against random subsets.
  struct RealPlanner {
    PlanCriterion criterion = PlanCriterion::kDOptimal;
    std::vector<int> planned_rows;  // the chosen poses (0-based rows)
    double planner_mm = NAN;        // distance of the planned subset's solution
    int random_better = 0;          // random subsets closer than the planner's
    // The same comparison on the predicted RMS centre σ (√(Σ var / cameras), mm) at the joint
    // solution: the planner's objective rather than the distance.
    double planner_predicted_mm = NAN;
    int random_predicted_better = 0;
    // The recording simulated without model error (RealSize::sim_seeds): seeds in which the
    // planner's rows rank in the best 10 % of that seed's random subsets, the planner's
    // calibrations that failed (ranked last), seeds in which it ranks as badly as on the
    // recording or worse, the mean over seeds of the fraction of random subsets closer than
    // the planner, and the median of its distances (mm).
    int sim_in_best = 0, sim_planner_failed = 0, sim_as_bad = 0;
    double sim_random_closer = NAN;
    double sim_planner_median_mm = NAN;
  };
  struct RealSize {
    int k = 0;
    std::vector<RealPlanner> planners;  // D- and A-optimal
    int random = 0, random_failed = 0;  // subsets calibrated, and those that failed
    int infeasible_draws = 0;           // draws refused (a camera seeing fewer than 6)
    double random_median_mm = NAN, random_p10_mm = NAN, random_best_mm = NAN;
    double random_predicted_median_mm = NAN;  // of the predicted RMS centre σ
    // The recording simulated without model error (real_simulated_seeds): the seeds whose
    // reference and random subsets calibrated, and the median distance of every random subset
    // (mm).
    int sim_seeds = 0;
    double sim_random_median_mm = NAN;
  };
  std::vector<RealSize> real;
  double real_joint_sigma_px = NAN;
  double seconds = 0;  // wall clock, all of it
};

PlanEvidence MeasurePlanEvidence(const geometry::Rig& truth, const PlanEvidenceOptions& options);

// The recording without model error: its robot poses and its detections (which camera saw which
// pose) kept, each pixel replaced by the projection of the joint solution's tracked point
// (`joint.tool_points[0]` with orientations) plus N(0, joint.sigma_px²) per coordinate (seeded);
// a detection the simulation cannot make (outside the image at the joint solution) is left out.
io::MotionLog SimulatedRecording(const io::MotionLog& log, const CalibrateSummary& joint,
                                 uint64_t seed);

// The baseline a user tries first: the box's 8 corners, then its centre, repeated cyclically to
// `count` poses. Corner j (0..7) is at x = max if bit 0 of j is set (else min), y by bit 1, z by
// bit 2: (min,min,min), (max,min,min), (min,max,min), (max,max,min), (min,min,max), ...
std::vector<PlanPose> BoxCornersAndCentre(const Eigen::Vector3d& box_min,
                                          const Eigen::Vector3d& box_max, int count);

// The wide-baseline rig of the real recording, as a truth for simulation: the joint calibration
// of `real_data_dir` (intrinsics.json, motions.csv; intrinsics-only start, as calibrate), its
// world moved so that the origin is the mean of the tracked point's recorded positions (the
// evidence's box is centred at the origin). Throws InputError when the recording does not
// calibrate.
geometry::Rig RealWideBaselineRig(const std::string& real_data_dir);

// The evidence's nominal rig: the truth with each camera turned 3° and moved 3 cm (seeded).
geometry::Rig EvidenceNominal(const geometry::Rig& truth, uint64_t seed);
// The evidence's candidates, as plan-calibration --box samples them (the default 24 cm cube, its
// lattice, then `count` uniform samples, seeded); `uniform` (when given) gets the same options
// without the lattice, for the evidence's uniform poses.
std::vector<PlanPose> EvidenceCandidates(int count, uint64_t seed,
                                         CandidateOptions* uniform = nullptr);
// The logged positions of a simulated log as poses for PredictPlan, without its pixel columns
// (every camera that sees a position counts, as for planned poses; CandidatesFromLog keeps
// which cameras saw each).
std::vector<PlanPose> EvidencePoses(const io::MotionLog& log);
// The evidence's simulated logs: noise, glitches of 15–40 px and drops, at `plan` (null: `samples`
// uniform poses).
SimulateOptions EvidenceSimulation(double noise_px, double outlier_fraction, double drop_fraction,
                                   const io::MotionLog* plan, int samples, uint64_t seed);

}  // namespace vergence::evidence
