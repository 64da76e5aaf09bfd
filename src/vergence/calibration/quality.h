// The quality of a calibration (docs/method.md, "Calibration quality"): how well it predicts
// poses it was not fitted to, how much it varies from resample to resample, and which
// combinations of parameters the motions leave poorly determined.
//
// - Held-out error: each pose (a sample of the log, all its observations) is left out in turn
//   (leave-one-out; k-fold with interleaved folds above `loo_max_poses`), the rest refitted by
//   plain least squares on the full solve's inliers, warm-started from the full solution; the
//   left-out observations' residuals under that refit are the pose's held-out error. A pose is
//   named when its held-out error in a camera exceeds `flag_factor` × the camera's robust
//   held-out RMS (√2 · median / 1.1774, Rayleigh), ≈ 1e-4 false alarms a pose under Gaussian
//   noise.
// - Bootstrap: `bootstrap` resamples of the poses with replacement (seeded), each refitted the
//   same way; the standard deviation of every parameter over the resamples beside its
//   covariance σ. A ratio above `spread_ratio_flag` means the data scatter more than the noise
//   explains: model error.
// - Observability: the information matrix JᵀJ / σ̂² at the solution in scaled units (mm for
//   positions, mrad for rotations, px for intrinsics, 1e-3 for distortion: at a metre, 1 mrad
//   moves a point by 1 mm, so eigenvalues compare); its eigenvalues, the condition number of the
//   scaled Jacobian √(λmax/λmin), the weakest directions named by their dominant parameters, and
//   a grade.
//
// Parameters are those of the covariance (calibrate.h), in that order. Rotation deviations are
// rotation vectors about the camera's own axes, R = Exp(δ) R̂.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/calibration/calibrate.h"

namespace vergence::calibration {

// --holdout: auto (leave-one-out up to QualityOptions::loo_max_poses, k-fold with
// QualityOptions::auto_folds above, none above QualityOptions::holdout_max_poses), loo,
// kfold:K, none.
struct HoldoutSpec {
  enum class Kind { kAuto, kLeaveOneOut, kKFold, kNone };
  Kind kind = Kind::kAuto;
  int folds = 0;  // kKFold
};
HoldoutSpec ParseHoldout(const std::string& text);  // throws InputError naming "holdout"
std::string ToString(const HoldoutSpec& spec);

struct QualityOptions {
  HoldoutSpec holdout;
  int loo_max_poses = 300;        // auto: leave-one-out up to this many poses
  int auto_folds = 10;            // auto: k-fold above
  int holdout_max_poses = 20000;  // auto: none above (too slow to be a default)
  // auto: none above this many observations either (a refit stores each inlier's cost
  // function and passes over them a few dozen times: a board recording's millions would take
  // more memory and time than the calibration itself); an explicit kfold:K still runs.
  int64_t holdout_max_observations = 200000;
  double flag_factor = 3.0;  // a pose is named beyond this × the robust held-out RMS
  // Bootstrap resamples (0: none); none by default above `bootstrap_max_poses` unless
  // `bootstrap_forced`.
  int bootstrap = 200;
  bool bootstrap_forced = false;
  int bootstrap_max_poses = 5000;
  int64_t bootstrap_max_observations = 200000;  // none by default above, as the held-out error
  uint64_t bootstrap_seed = 1;
  double spread_ratio_flag = 2.0;  // bootstrap spread / σ above this: model error
  int max_iterations = 20;         // per refit (warm-started: a few suffice)
  int weakest_directions = 3;      // reported
  bool progress = false;           // one line over the refits (util/progress.h)

  void Check() const;  // throws InputError
};

// The held-out (cross-validated) reprojection error.
struct HeldOutCamera {
  std::string name;
  double training_rms_px = NAN;  // the full solve, inliers
  double held_out_rms_px = NAN;  // the same observations, each predicted by a refit without it
  double robust_rms_px = NAN;    // √2 · median held-out error / 1.1774 (the flagging scale)
  double threshold_px = NAN;     // flag_factor × robust_rms_px: poses beyond it are named
  int poses = 0;                 // poses with an inlier observation in this camera
};
struct FlaggedPose {
  int pose = 0;    // 1-based sample number (line pose + 1 of the CSV)
  int camera = 0;  // 0-based
  double error_px = 0;
  double threshold_px = 0;
  bool rejected = false;  // every observation of it was an outlier of the full solve
  std::string message;
};
struct HeldOutResult {
  std::string method;  // "leave-one-out", "k-fold" or "none"
  int folds = 0;       // refits made (poses for leave-one-out)
  int failed = 0;      // refits that could not be made (a camera left with < 6 observations)
  std::vector<HeldOutCamera> cameras;
  // Per camera, per sample: the RMS held-out error of the sample's observations in that camera
  // (inliers and outliers; NaN where the camera did not see it or its fold failed).
  std::vector<std::vector<double>> pose_error_px;
  std::vector<FlaggedPose> flagged;  // largest error first
};

struct SpreadParameter {
  std::string name;     // as in the covariance, e.g. "left.cz"
  std::string unit;     // of sigma and spread: "deg", "mm", "px" or "1"
  double sigma = NAN;   // covariance
  double spread = NAN;  // bootstrap standard deviation
  double ratio = NAN;   // spread / sigma
  bool flagged = false;
};
struct BootstrapResult {
  int resamples = 0;  // made
  int failed = 0;     // drawn but not usable (a camera with < 6 distinct observations)
  uint64_t seed = 1;
  std::vector<SpreadParameter> parameters;
  double mean_ratio = NAN;    // over the parameters
  double median_ratio = NAN;  // over the parameters
};

struct WeakDirection {
  double sigma = NAN;  // along the unit eigenvector, in the scaled units (mm ≈ mrad)
  std::string unit;    // "mm", "mrad", "px" or "1e-3" (of its largest component)
  // The dominant components (|v| ≥ 0.25, at most 4, largest first): name and coefficient.
  std::vector<std::pair<std::string, double>> components;
  std::string description;  // "tool.z and cam2.cz move together, σ 4.1 mm"
  std::string advice;       // the motions that would determine it
};
struct ObservabilityResult {
  bool valid = false;  // false without free parameters or residuals
  std::vector<std::string> names;
  std::vector<std::string> units;      // scaled units per parameter
  Eigen::VectorXd eigenvalues;         // of the scaled information matrix, ascending
  double condition_number = NAN;       // √(λmax / λmin) (∞ when rank deficient)
  double weakest_sigma = NAN;          // 1/√λmin, scaled units
  bool rank_deficient = false;         // λmin ≤ 1e-12 λmax
  std::vector<WeakDirection> weakest;  // weakest first
  std::string grade;                   // A, B, C, D or F (docs/method.md)
  std::string grade_reason;            // in words
};

struct CalibrationQuality {
  ObservabilityResult observability;
  std::optional<HeldOutResult> held_out;
  std::optional<BootstrapResult> bootstrap;
  std::string held_out_skipped, bootstrap_skipped;  // why not run, when not
  std::vector<std::string> warnings;  // bad poses, model error, weak directions, in words
  // The clock offset (calibrate.h): δ's σ and the centre error it leaves when estimated, the
  // offset the data point to and the bias it causes when assumed (present with a trajectory).
  TimeOffsetResult time_offset;
  double max_time_offset_s = 0.0;
  double seconds = 0;
};

// Each of the three analyses alone (the refits use `options.max_iterations` and one thread).
ObservabilityResult AnalyseObservability(const CalibrationData& data,
                                         const CalibrateSummary& summary,
                                         int weakest_directions = 3);
HeldOutResult HeldOutErrors(const CalibrationData& data, const CalibrateSummary& summary,
                            const QualityOptions& options);
BootstrapResult BootstrapSpread(const CalibrationData& data, const CalibrateSummary& summary,
                                const QualityOptions& options);

// All three (held-out and bootstrap as the options say) and the warnings in words. `summary`
// must come from Calibrate(data, ...).
CalibrationQuality AnalyseQuality(const CalibrationData& data, const CalibrateSummary& summary,
                                  const QualityOptions& options);

// The "quality" section of the calibration report (docs/schemas/calibration-report.schema.json).
nlohmann::json QualityJson(const CalibrationQuality& quality);

}  // namespace vergence::calibration
