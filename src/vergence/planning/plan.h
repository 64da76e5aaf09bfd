// Planning a calibration (docs/method.md, "Planning a calibration"): which robot poses to
// record so that `calibrate` determines the rig well.
//
// The information of a pose is Σ over the cameras that see it of Jᵀ J / σ_px², J the 2 × n
// Jacobian of the pixel projection of its tracked point with respect to the calibrated
// parameters at the nominal rig: the parameters of the covariance of calibrate.h, in that
// order (per camera rx, ry, rz (rad, R = Exp(δ) R̂), cx, cy, cz (m); then tool.x, tool.y, tool.z
// (m, in the tool frame) when orientations are planned, i.e. when the tracked point's offset
// from the flange is estimated). J comes from the calibration's own cost functions
// (reprojection_error.h) through the same Ceres problem as the solve (problem.h). An expected
// fraction `lost_fraction` of observations lost to glitches and drops scales it by
// (1 − lost_fraction). The predicted covariance of a set of poses is the inverse of the sum.
//
// Criteria (in scaled units, mm for positions and mrad for rotations):
// - D-optimal: maximise log det of the information;
// - A-optimal: minimise the trace of the covariance of the camera centres (Σ of the variances of
//   every cx, cy, cz);
// - MV-optimal: minimise the largest variance of a camera-centre coordinate, through the power
//   mean Σ_j (v_j / v_max)^64 over the centre variances v_j (within 6^(1/64) = 1.03 of the
//   largest for two cameras; the max itself gives no gain to a pose that helps any other
//   coordinate);
// - task-optimal: maximise a value of the caller's of the predicted covariance (PlanTask, e.g.
//   the loop's expected probability of stability over a region: calibration/task.h). The plan
//   starts as the D- or the A-optimal one, whichever has the larger task value (a task value is
//   flat until the poses determine the rig, so it cannot grow a plan from nothing); exchange
//   passes then maximise the task value (with a target, the growth is D-optimal), each step
//   evaluating exactly the `screen` candidates that lower the task's linear screen tr(W Σ) most
//   (and the pose it would replace).
// Selection: greedy (each step the candidate with the largest gain, by the rank-m update
// formulas with m ≤ 2·cameras rows a pose), then exchange passes (Fedorov): each chosen pose in
// turn is swapped for the candidate that improves the criterion most, until a pass swaps
// nothing. Constraints: every chosen pose is seen (in front, inside the image less
// `image_margin_px`) by at least `min_cameras` cameras, and every camera sees at least
// `min_views_per_camera` chosen poses (calibrate's minimum).
//
// Refinement (PlanOptions::refine; plan-calibration --box, on by default there): the exchange
// can only choose among the candidates, and the optimal poses lie at the extremes of the box,
// which uniform samples only approach. After it (with a target: for every N the search tries),
// each planned pose moves continuously within the box the candidates were sampled in (and the
// tool's tilt range with orientations): compass search, sweeping the poses in turn, each trying a
// step ± along every coordinate of its tracked point (and of its tilt's rotation vector),
// projected into the box (the tilt ball), and taking the trial that improves the criterion most
// (the same gain as the exchange, with the pose removed); a sweep that moves no pose (or the
// `refine_sweeps_per_step`-th at a step) halves the step, from `refine_first_step` to
// `refine_last_step` of the box's side (the tilt range). Every trial keeps the discrete
// planner's constraints: inside the box, seen by enough cameras inside the image less the margin,
// in front of them, every camera keeping its minimum views. Deterministic (no random draws).
// Poses may converge to the same point (replication, how exact optimal designs reach their
// optimum): CalibrationPlan::coincident_poses counts them, since a robot revisiting a pose
// repeats its own positioning error. Not for task-optimal: its value is far costlier than the
// rank-m gain (its exchange already evaluates only `screen` candidates a step) and refinement
// evaluates thousands of trials; its plan stays discrete.
//
// The plan is then ordered as a short open path for the robot (nearest neighbour from every
// start, then 2-opt).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/calibration/simulate.h"
#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"

namespace vergence::planning {

enum class PlanCriterion { kDOptimal, kAOptimal, kTaskOptimal, kMvOptimal };
// d-optimal|a-optimal|task-optimal|mv-optimal
PlanCriterion ParsePlanCriterion(const std::string& text);
std::vector<std::string> PlanCriterionNames();
std::string ToString(PlanCriterion criterion);

// A candidate or planned pose: the logged tool position x in W (m; without orientations the
// tracked point itself) and, with orientations, the tool orientation in W. The tracked point is
// r = x + Q p, p the tool offset.
struct PlanPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  // Per camera, when known from a recording: whether the camera saw the pose (empty: decided
  // by projecting the tracked point at the nominal rig).
  std::vector<uint8_t> observed;
  int line = 0;  // line in the candidates file (0: sampled)
};

// Candidates sampled in a box: the tracked point uniform in the box; with orientations, the tool
// turned from `base_orientation` by an angle uniform in [0, max_tilt_deg] about a uniform random
// axis, and x = r − Q p (as simulate.h draws its samples). Deterministic for the seed.
// With `lattice`, the box's 3 × 3 × 3 lattice (its 8 corners, 12 edge midpoints, 6 face centres
// and centre) comes first, each in as many orientations as there are random samples per lattice
// point, at most 8 (the tilts drawn as above; without orientations, once): the extremes where the
// information of a pose is largest, which uniform samples only approach (the nearest of 5000 to a
// corner of a cube lies about a 14th of its side inside).
struct CandidateOptions {
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(-0.12);  // m
  Eigen::Vector3d box_max = Eigen::Vector3d::Constant(0.12);   // m
  int count = 5000;  // uniform samples (after the lattice)
  bool lattice = false;
  bool orientations = false;
  double max_tilt_deg = 30.0;
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d tool_offset = Eigen::Vector3d::Zero();  // m, in the tool frame
  uint64_t seed = 1;
  void Check() const;  // throws InputError naming the field
};
std::vector<PlanPose> SampleCandidates(const CandidateOptions& options);

// The poses of a motions log (recorded or planned) as candidates; with pixel columns, which
// cameras saw each.
std::vector<PlanPose> CandidatesFromLog(const io::MotionLog& log);

// The predicted covariance of a set of poses at the nominal rig.
struct PlanPrediction {
  std::vector<std::string> parameter_names, parameter_units;  // as calibrate.h (SI units)
  Eigen::MatrixXd covariance;                                 // SI; empty when singular
  bool determined = false;                                    // the information has full rank
  double log_det = NAN;               // log det of the information, scaled units (mm, mrad)
  double centre_trace_mm2 = NAN;      // Σ variances of every camera centre coordinate
  double max_centre_std_m = NAN;      // the largest σ of a camera centre coordinate
  double max_rotation_std_rad = NAN;  // the largest σ of a camera rotation component (rad)
  int observations = 0;               // camera observations of the poses
  std::vector<int> views;             // per camera: poses it sees
  double Sigma(int j) const { return std::sqrt(covariance(j, j)); }
};

// The parameters of the prediction (PlanPrediction::parameter_names and units) for a rig: per
// camera rx, ry, rz, cx, cy, cz; then tool.x, tool.y, tool.z with orientations.
void PlanParameters(const geometry::Rig& nominal, bool orientations,
                    std::vector<std::string>* names, std::vector<std::string>* units);

// A task criterion of the caller's (PlanCriterion::kTaskOptimal), built by a layer that knows
// the task (calibration/task.h: the loop's stability over a region).
struct PlanTask {
  // The value to maximise of a predicted covariance (SI, the order of PlanParameters); called
  // from several threads at once.
  std::function<double(const Eigen::MatrixXd& covariance)> value;
  // The screen: a PSD n × n weight (SI); the candidates whose pose lowers tr(W Σ) most are the
  // ones evaluated exactly.
  Eigen::MatrixXd weight;
  int screen = 32;  // candidates evaluated exactly per exchange step
};

struct PlanOptions {
  int poses = 12;  // N (with a target: the most poses tried)
  // > 0: plan for a target instead of N: the smallest N whose predicted σ of every camera
  // centre coordinate (cx, cy, cz of every camera), inflated by `target_quantile` (below), is at
  // most this (m).
  double target_std_m = 0;
  // > 0: also (or instead) every camera rotation σ (rx, ry, rz) at most this (rad), inflated
  // the same way.
  double target_rot_rad = 0;
  // With a target: calibrate's σ scales with the pixel noise it estimates from the residuals,
  // σ̂² ~ σ² χ²_ν / ν (ν = 2 · observations − parameters); the predicted σ is multiplied by the
  // `target_quantile` quantile of σ̂ / σ (Wilson–Hilferty), so that calibrate's σ meets the
  // target with about this probability (0: no inflation).
  double target_quantile = 0.9;
  double noise_px = 0.3;       // pixel noise σ per coordinate
  double lost_fraction = 0.0;  // expected fraction of observations lost (glitches, drops)
  PlanCriterion criterion = PlanCriterion::kDOptimal;
  double image_margin_px = 0.0;
  int min_cameras = 0;           // cameras that must see a pose (0: all)
  int min_views_per_camera = 6;  // chosen poses each camera must see (calibrate's minimum)
  bool orientations = false;     // the tool offset is estimated (needs orientations)
  Eigen::Vector3d tool_offset = Eigen::Vector3d::Zero();  // nominal, m, in the tool frame
  // A target of the caller's, e.g. the loop's expected probability of stability over a region
  // from the predicted covariance (plan-calibration --target-p-stable; computed by the stability
  // module, which this one does not know): with it, the smallest N whose prediction it accepts
  // (and that meets target_std_m when that is set too).
  std::function<bool(const PlanPrediction&)> target_accepts;
  // The task of PlanCriterion::kTaskOptimal (required by it).
  std::shared_ptr<const PlanTask> task;
  int max_exchange_passes = 20;
  // Continuous refinement within `refine_region` (its box, and with orientations its tilt range
  // about its base orientation; the rest of it unused): off by default in the library (the
  // caller's candidates may be all the robot can reach), on for plan-calibration --box.
  bool refine = false;
  CandidateOptions refine_region;
  double refine_first_step = 0.125;  // the first compass step, a fraction of the box side
  double refine_last_step = 1e-3;    // the step below which it stops, the same fraction
  int refine_sweeps_per_step = 8;    // then the step halves even if poses still move
  int refine_max_sweeps = 200;
  int threads = 0;     // 0: all cores (util/parallel.h)
  void Check() const;  // throws InputError naming the field
};

struct CalibrationPlan {
  std::vector<PlanPose> poses;  // in path order
  std::vector<int> chosen;      // candidate index of each pose, path order
  PlanPrediction prediction;
  // log det (D), centre trace in mm² (A), the task value (task), the largest centre σ in mm (MV)
  double criterion_value = NAN;
  double path_length_m = 0;          // the path through the poses in order
  double path_length_nearest_m = 0;  // the nearest-neighbour path before 2-opt
  int candidates = 0, usable = 0;    // usable: seen by enough cameras
  int greedy_swaps = 0;              // swaps made by the exchange passes
  int exchange_passes = 0;
  // With a target: met (false: not even with `poses` poses; the plan is then the largest).
  bool target = false, target_met = false;
  double target_inflation = 1.0;  // the factor applied to the predicted σ
  // Refinement (PlanOptions::refine): whether it ran, its sweeps and accepted moves, the poses
  // it moved off their candidates (`chosen` is then the candidate a pose started from), and the
  // criterion of the unrefined plan of the same N.
  bool refined = false;
  int refine_sweeps = 0, refine_moves = 0, moved_poses = 0;
  double criterion_value_unrefined = NAN;
  // Poses within 1 mm (tracked point and logged position) and 1° of another planned pose.
  int coincident_poses = 0;
  std::vector<std::string> warnings;
  double seconds = 0;
};

// Plans. `candidates` from SampleCandidates or CandidatesFromLog. Throws InputError when the
// nominal rig lacks intrinsics or extrinsics, when too few candidates are usable, when N is below
// what calibrate needs, or when the candidates cannot determine a parameter.
CalibrationPlan PlanCalibration(const geometry::Rig& nominal,
                                const std::vector<PlanPose>& candidates,
                                const PlanOptions& options);

// The prediction for given poses (e.g. a random subset) under the same model.
PlanPrediction PredictPlan(const geometry::Rig& nominal, const std::vector<PlanPose>& poses,
                           const PlanOptions& options);

// A short open path through the points: nearest neighbour from every start (the shortest kept),
// then 2-opt until no reversal shortens it. Returns the order; lengths in the points' unit.
std::vector<int> ShortPath(const std::vector<Eigen::Vector3d>& points, double* length,
                           double* nearest_neighbour_length = nullptr);
double PathLength(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& order);

// plan.csv (docs/formats.md): '#' comment lines, a header x,y,z[,qw,qx,qy,qz] and one pose a row
// (9 digits after the point): a vergence.motions/1 file without pixel columns, read back by
// io::ReadMotions with require_pixels = false (simulate-log --plan).
std::string PlanToCsv(const CalibrationPlan& plan, bool orientations,
                      const std::vector<std::string>& comments = {});

// The poses as a motions log without pixel columns (t = 0, 1, ...), as simulate-log --plan reads.
io::MotionLog PlanMotionLog(const std::vector<PlanPose>& poses, bool orientations);

// The --json document (docs/schemas/calibration-plan.schema.json).
nlohmann::json PlanJson(const CalibrationPlan& plan, const PlanOptions& options);

}  // namespace vergence::planning
