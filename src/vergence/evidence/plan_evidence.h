// The planner's evidence for reports/calibration.md (docs/method.md, "Planning a calibration"):
// planned against uniform poses in simulation, the poses that reach the σ of many random ones, a
// plan for a target σ, and the choice of k recorded poses on the real recording.
#pragma once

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

namespace vergence::evidence {

using calibration::CalibrateSummary;
using calibration::SimulateOptions;
using planning::CandidateOptions;
using planning::PlanCriterion;
using planning::PlanPose;

// The evidence of reports/calibration.md for the planner (docs/method.md, "Planning a
// calibration"), measured by simulation and on the real recording:
// - planned against uniform: `seeds` simulated logs of `truth` (noise, glitches and drops as
//   below), `poses` poses planned (D-optimal, `candidates` sampled in the 24 cm cube at the
//   target, at the nominal rig: the truth with each camera turned 3° and moved 3 cm) against
//   `poses` uniform in the same cube (new poses every seed); each calibrated from the nominal
//   rig; the camera-centre errors;
// - the predicted largest centre σ of `reference_random` random poses (mean over `seeds` draws)
//   and the fewest planned poses that reach it (D, A and MV-optimal; refined within the box, as
//   plan-calibration --box plans, and without refinement);
// - a plan for `target_std_m` (glitch rate as simulated, quantile 0.9), simulated over the seeds:
//   how often calibrate's own σ of every centre coordinate is within the target, and the errors;
// - on the real recording (`real_data_dir`; empty: skipped): the joint calibration of all poses
//   is the reference; the planner chooses k of the recorded poses (candidates = the recording,
//   at the joint solution, its σ̂ as the noise) against `real_subsets` random k-subsets every
//   camera of which sees at least 6 poses (calibrate's minimum); each subset calibrated from the
//   intrinsics alone (as the joint); the mean distance of its camera centres from the joint's.
struct PlanEvidenceOptions {
  int seeds = 20;
  uint64_t first_seed = 3000;
  int poses = 12;
  int candidates = 5000;
  double noise_px = 0.3, outlier_fraction = 0.05, drop_fraction = 0.05;
  int reference_random = 100;
  double target_std_m = 0.5e-3;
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
  int threads = 0;  // for the simulated seeds (util::ResolveThreads)
  void Check() const;
};

struct PlanEvidence {
  PlanEvidenceOptions options;
  // Every array: by criterion, [0] D-optimal, [1] A-optimal (static_cast<int>(PlanCriterion)).
  using PerCriterion = std::array<double, 2>;
  // Planned against uniform (errors in mm; per camera, over seeds).
  PerCriterion planned_mean_mm = {NAN, NAN}, planned_max_mm = {NAN, NAN};
  std::array<int, 2> planned_failed = {0, 0};      // calibrations that failed (of seeds)
  PerCriterion planned_predicted_mm = {NAN, NAN};  // predicted RMS centre error per camera
  PerCriterion planned_path_m = {NAN, NAN};
  double uniform_mean_mm = NAN, uniform_max_mm = NAN;
  int uniform_failed = 0;
  double uniform_predicted_mm = NAN;  // mean over the uniform draws that determine it
  // Reaching the σ of many random poses.
  double reference_max_std_mm = NAN;        // predicted largest centre σ of reference_random poses
  std::array<int, 2> reach_poses = {0, 0};  // planned poses that reach it (0: not within 100)
  PerCriterion reach_max_std_mm = {NAN, NAN};
  // The same for MV-optimal (the largest centre variance); and the largest predicted centre σ
  // of the N-pose plans (D, A; MV).
  int reach_poses_mv = 0;
  double reach_max_std_mm_mv = NAN;
  PerCriterion planned_max_std_mm = {NAN, NAN};
  double planned_max_std_mm_mv = NAN;
  // The planned plans are refined within the box (PlanOptions::refine, as plan-calibration --box
  // by default): the reach without refinement (--no-refine; D, A; MV), and the poses of the
  // planned and the reaching plans that coincide with another within 1 mm (D, A; MV).
  std::array<int, 2> reach_poses_unrefined = {0, 0};
  int reach_poses_mv_unrefined = 0;
  std::array<int, 2> planned_coincident = {0, 0}, reach_coincident = {0, 0};
  int reach_coincident_mv = 0;
  // The target.
  std::array<int, 2> target_poses = {0, 0};
  PerCriterion target_predicted_mm = {NAN, NAN};  // largest predicted centre σ of the plan
  PerCriterion target_inflation = {NAN, NAN};
  // Seeds whose calibrate σ meets it; failed calibrations.
  std::array<int, 2> target_met = {0, 0}, target_failed = {0, 0};
  PerCriterion target_reported_median_mm = {NAN, NAN};  // median of calibrate's largest σ
  PerCriterion target_error_rms_mm = {NAN, NAN};        // RMS over seeds and centre coordinates
  // The real recording.
  struct RealSize {
    int k = 0;
    PerCriterion planner_mm = {NAN, NAN};          // distance of the planned subset's solution
    std::array<int, 2> random_better = {0, 0};     // random subsets closer than the planner's
    std::array<std::vector<int>, 2> planned_rows;  // the chosen poses (0-based rows)
    int random = 0, random_failed = 0;             // subsets calibrated, and those that failed
    int infeasible_draws = 0;                      // draws refused (a camera seeing fewer than 6)
    double random_median_mm = NAN, random_p10_mm = NAN, random_best_mm = NAN;
    // The same comparison on the predicted RMS centre σ (√(Σ var / cameras), mm) at the joint
    // solution: the planner's objective rather than the distance.
    PerCriterion planner_predicted_mm = {NAN, NAN};
    std::array<int, 2> random_predicted_better = {0, 0};
    double random_predicted_median_mm = NAN;
    // The recording simulated without model error (real_simulated_seeds; the seeds whose
    // reference and random subsets calibrated): seeds in which the planner's rows rank in the
    // best 10 % of that seed's random subsets, the mean over seeds of the fraction of random
    // subsets closer than the planner (a planner's calibration that failed ranks last and is
    // counted in sim_planner_failed), and the median distances (mm; random: of every subset).
    int sim_seeds = 0;
    // sim_as_bad: seeds in which the planner ranks as badly as on the recording or worse.
    std::array<int, 2> sim_in_best = {0, 0}, sim_planner_failed = {0, 0}, sim_as_bad = {0, 0};
    PerCriterion sim_random_closer = {NAN, NAN};
    PerCriterion sim_planner_median_mm = {NAN, NAN};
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
