// The comparison of vergence with the classic hand-eye solvers (calibration/handeye_baseline.h)
// in reports/calibration.md: on the real recording and on simulated logs of the same geometry.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/handeye_baseline.h"
#include "vergence/geometry/rig.h"

namespace vergence::evidence {

using calibration::CalibrateSummary;
using calibration::HandEyeBaseline;

// The comparison of reports/calibration.md: the solvers and vergence on the real recording
// (data/real) and on simulated logs of the same geometry.
struct HandEyeComparisonOptions {
  std::string real_data_dir;  // intrinsics.json, motions.csv, observations.csv
  int seeds = 10;             // simulated logs per noise level (seeds first_seed ..)
  uint64_t first_seed = 4000;
  std::vector<double> noise_px = {0.0, 0.3};
  void Check() const;
};

// Errors of one method over the simulated logs at one noise level, per camera and seed.
struct HandEyeSimulatedStats {
  double centre_mean_mm = NAN, centre_median_mm = NAN, centre_max_mm = NAN;
  double rotation_mean_deg = NAN, rotation_median_deg = NAN;
  int cases = 0, failures = 0;
};

// The rotation error of per-image PnP marker poses against a reference.
struct PnPRotationStats {
  int images = 0;
  double mean_deg = NAN, median_deg = NAN;
  double flipped_fraction = NAN;  // images off by more than kPnPFlipDeg (IPPE's other solution)
  double mean_distance_m = NAN;   // camera to marker centre
  // Images where IPPE's other solution is closer to the reference than the one solvePnP chose.
  double other_closer_fraction = NAN;
};
inline constexpr double kPnPFlipDeg = 10.0;

struct HandEyeComparison {
  // data/real. The reference is vergence's joint calibration of the four corners as four
  // tracked points (observations.csv, the pixels the solvers get), started from intrinsics.
  CalibrateSummary vergence;
  double marker_side_m = NAN;  // mean side of vergence's four calibrated corners (used for PnP)
  double square_fit_mm = NAN;  // RMS distance of the four corners from the fitted ideal square
  double mean_marker_side_px = NAN;     // the marker's side in the images of data/real
  HandEyeBaseline real;                 // the solvers on data/real
  std::vector<double> vergence_rms_px;  // per camera, through ReprojectionRmsPx
  // The simulated logs: the truth is the vergence solution above with the ideal square of side
  // marker_side_m fitted to its corners; the robot poses and visibility of data/real.
  geometry::Rig sim_truth;
  std::vector<double> noise_px;
  int seeds = 0;
  uint64_t first_seed = 0;
  // [noise level][method]: methods 0..6 the OpenCV solvers, 7 vergence (Calibrate from the
  // intrinsics, the four corners as four tracked points).
  std::vector<std::vector<HandEyeSimulatedStats>> sim;
  // [noise level][method 0..6]: the solvers again with each image's PnP pose replaced by
  // whichever of IPPE's two solutions is closer to the truth (an oracle no user has): what is
  // left is the small-angle PnP error alone.
  std::vector<std::vector<HandEyeSimulatedStats>> sim_flip_resolved;
  // The PnP poses of the marker against the reference (data/real: vergence's solution and the
  // fitted square; simulated: the truth), per noise level for the simulated logs.
  PnPRotationStats real_pnp;
  std::vector<PnPRotationStats> sim_pnp;
  std::string opencv_version;  // CV_VERSION of the build
};

HandEyeComparison CompareHandEyeBaselines(const HandEyeComparisonOptions& options);

}  // namespace vergence::evidence
