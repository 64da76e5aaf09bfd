// The numbers of reports/calibration.md: vergence's calibration side by side with OpenCV on the
// same simulated logs, and the real recording in data/real (docs/method.md, "Comparison with
// OpenCV" and "The real recording"). The Markdown is written by report/calibration_report.h.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/quality.h"
#include "vergence/geometry/rig.h"

namespace vergence::evidence {

using calibration::CalibrateSummary;
using calibration::CalibrationQuality;
using calibration::CameraStats;

struct ComparisonOptions {
  int seeds = 20;  // simulated logs per method (seeds first_seed .. first_seed + seeds - 1)
  uint64_t first_seed = 1000;
  int samples = 300;  // docs/method.md "Simulated logs" settings otherwise
  // Folder of the real recording (intrinsics.json, motions.csv, observations.csv); empty: skip.
  std::string real_data_dir;
  bool progress = false;  // a progress line over the simulated logs (util/progress.h)
  void Check() const;
};

// The methods compared on the simulated logs, in the order of SimulatedComparison::methods.
enum class ComparisonMethod {
  kVergenceNominal,     // nominal start (3°, 3 cm off), Cauchy 1 px
  kVergenceIntrinsics,  // intrinsics-only start (solvePnPRansac)
  kVergenceNoLoss,      // plain least squares, nominal start
  kSolvePnP,            // OpenCV solvePnP (ITERATIVE), per camera
  kSolvePnPRansac,      // OpenCV solvePnPRansac (3 px, 100 iterations), per camera
  kCalibrateCamera,     // OpenCV calibrateCamera, intrinsics fixed, per camera
};
inline constexpr int kComparisonMethods = 6;

// One method over all simulated logs; errors per camera. NaN where no camera succeeded.
struct MethodSummary {
  double rotation_mean_deg = 0, rotation_max_deg = 0;
  double centre_mean_mm = 0, centre_max_mm = 0;
  int within_bounds = 0;  // cameras with rotation error <= 0.08° and centre error <= 1 mm
  int cases = 0;          // cameras
  int failures = 0;
  double median_ms = 0;  // per two-camera calibration (wall clock)
};

struct SimulatedComparison {
  std::vector<MethodSummary> methods;  // indexed by ComparisonMethod
  // Honesty of the reported σ (nominal start): pose parameters (3 rotation, 3 centre per
  // camera) within 3σ and 1σ of the truth, of `checked`.
  int within3 = 0, within1 = 0, checked = 0;
};

// Calibrates options.seeds simulated logs of `truth` (two cameras) with every method.
SimulatedComparison CompareOnSimulatedLogs(const geometry::Rig& truth,
                                           const ComparisonOptions& options);

// The 2000-sample two-camera case (also bench_calibration): median of `repeats` runs.
struct CalibrationSpeed {
  size_t observations = 0;
  int repeats = 0;
  int iterations = 0;
  double median_total_ms = 0, median_ceres_ms = 0;
};
CalibrationSpeed MeasureCalibrationSpeed(const geometry::Rig& truth, int repeats = 7);

// The real recording (data/real): the joint calibration, each camera alone, OpenCV solvePnP
// given the joint tool point, vergence track-markers against the shipped detections, and the
// four marker corners as four tracked points.
struct RealRecordingComparison {
  CalibrateSummary joint;
  CalibrationQuality joint_quality;  // AnalyseQuality with the default options
  struct Camera {
    std::string name;
    // Calibrated alone (with its own tool point), against the joint solution.
    double alone_centre_moved_mm = 0, alone_std_centre_norm_mm = 0;
    double alone_rotation_moved_deg = 0, alone_rms_px = 0;
    // solvePnP given the joint tool point; empty where it failed.
    std::optional<double> pnp_centre_moved_mm, pnp_rotation_moved_deg;
  };
  std::vector<Camera> cameras;
  // track-markers on the recorded images.
  int detections = 0;
  int identical = 0;  // shipped corner detections reproduced to 1e-4 px
  size_t shipped = 0;
  double worst_px = 0;      // largest difference to a shipped detection
  int original_common = 0;  // detections in common with the recording's own corner 0
  double original_mean_px = 0, original_max_px = 0;
  double tracked_centre_moved_m = 0;  // calibrating from the tracked log, largest camera move
  CalibrateSummary four;              // observations.csv: the four corners as four tracked points
};
RealRecordingComparison CompareRealRecording(const std::string& dir);

// The σ against the truth and the bootstrap on simulated logs with a tool offset
// (docs/method.md, "Calibration quality"): `seeds` logs from `first_seed`, `samples` samples
// each, orientations tilted up to 30°, the tool point at (20, -10, 120) mm, 0.3 px noise, no
// glitches, started 2° and 2 cm off; per log the 15 parameters' errors against their σ and
// 200 bootstrap resamples.
struct QualityCoverage {
  int seeds = 0, samples = 0, parameters = 0;  // parameters: over all logs
  int within1 = 0, within3 = 0;
  double mean_ratio = NAN, min_ratio = NAN, max_ratio = NAN;  // bootstrap spread / σ
  int logs_with_flags = 0;  // logs where a ratio above 2 was flagged
  int poses_named = 0;      // held-out poses named over all logs (clean logs: ~0)
  int first_seed = 0;
};
QualityCoverage MeasureQualityCoverage(const geometry::Rig& truth, int seeds = 50, int samples = 60,
                                       int first_seed = 2000);

}  // namespace vergence::evidence
