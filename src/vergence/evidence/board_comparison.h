// Calibration with a board, vergence against OpenCV, for reports/calibration.md: simulated
// recordings of a 7×5 ChArUco (35 mm squares) on the tool of the board cell (the --true rig's
// two cameras moved out to 1 m, 1280×720 images, 1000 px focal length), 20 tool poses, 0.3 px
// noise, on the held-out experiment seeds (plan_evidence.h's EvidenceSeedSet). The tool poses are
// calibration::DesignBoardPoses' recording advice, its options chosen on the tuning seeds.
//
// The methods, each on the same pixels of every experiment:
//   - vergence, the board on the tool with the robot's poses (calibrate --board): known
//     intrinsics, and intrinsics refined from a nominal K 3 % and 8 px off;
//   - vergence, the same poses seen as one 4 cm marker's four corners (the single-marker
//     calibration the board replaces), known intrinsics;
//   - vergence without robot poses (calibrate --board --no-robot): intrinsics refined from the
//     nominal K, the second camera relative to the first, one board pose per image;
//   - OpenCV calibrateCamera per camera (from the nominal K, CALIB_USE_INTRINSIC_GUESS) then
//     stereoCalibrate with CALIB_FIX_INTRINSIC on the points both cameras see in an image;
//   - OpenCV calibrateRobotWorldHandEye (SHAH) fed each image's board pose from solvePnP
//     (IPPE) and the robot's poses: with calibrateCamera's intrinsics, and with the true ones.
// Every method keeps the distortion at the truth's (k1 = −0.05), as the flags
// CALIB_FIX_K1..K3 and CALIB_ZERO_TANGENT_DIST do for OpenCV.
// Errors per camera against the truth: the centre and rotation in W (the robot's base; methods
// with robot poses), the second camera's pose relative to the first (centre in the first
// camera's frame, rotation R₂R₁ᵀ; every method), the focal length fx (relative) and the
// principal point (distance in px) where the method estimates the intrinsics.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/calibration/simulate.h"
#include "vergence/evidence/plan_evidence.h"
#include "vergence/geometry/rig.h"

namespace vergence::evidence {

struct BoardComparisonOptions {
  // The report's experiments are the held-out seeds (experiment e draws its recording from
  // EvidenceSeed(e, SeedUse::kSimulation, kBoardSeedIndex)).
  EvidenceSeedSet seed_set = EvidenceSeedSet::kHeldOut;
  int seeds = 20;
  // The recording (seed and board_in_tool are set per experiment and by the comparison).
  calibration::BoardSimulationOptions simulation;
  void Check() const;  // throws InputError
};
inline constexpr int kBoardSeedIndex = 63;

// The board cell's rig: `truth`'s two cameras with 1280×720 images, fx = fy = 1000 px, the
// principal point at the image centre, their distortion kept, moved out to x = 1 m.
geometry::Rig BoardCellRig(const geometry::Rig& truth);
// The board's pose on the tool in these recordings: tilted a little, 6 cm out from the flange.
Eigen::Isometry3d BoardCellBoardInTool();
// The nominal intrinsics a refined calibration starts from: `truth`'s without poses, the focal
// lengths 3 % high, the principal point moved by (+8, −6) px.
geometry::Rig BoardCellNominal(const geometry::Rig& truth);

// Mean and largest value over the cases (NaN when the method does not estimate it).
struct MeanMax {
  double mean = NAN, max = NAN;
};
struct BoardMethodStats {
  std::string name;
  bool robot = false;                         // estimates the cameras in W
  bool intrinsics = false;                    // estimates the intrinsics
  MeanMax centre_mm, rotation_deg;            // in W
  MeanMax relative_mm, relative_deg;          // the second camera relative to the first
  MeanMax focal_percent, principal_point_px;  // per camera
  // vergence with robot poses: per camera the covariance's largest σ of a centre coordinate,
  // and the mean σ of the centre along the camera's own x, y and z (z: the optical axis).
  MeanMax centre_sigma_mm;
  Eigen::Vector3d centre_sigma_cam_mm = Eigen::Vector3d::Constant(NAN);
  // The errors over their own σ: RMS over every camera's centre coordinates (in W) and, with
  // refined intrinsics, over every camera's fx, fy, cx, cy (about 1 when the covariance is
  // right and the solver reaches the minimum).
  double centre_error_over_sigma_rms = NAN, intrinsics_error_over_sigma_rms = NAN;
  // With refined intrinsics: the mean over the cameras of the covariance's correlation between
  // the centre's coordinate along the camera's optical axis and its fx.
  double axis_focal_correlation = NAN;
  int cases = 0, failures = 0;  // experiments (a failure: an exception)
};

struct BoardComparison {
  std::vector<BoardMethodStats> methods;  // in the order above
  uint64_t first_seed = 0;
  int seeds = 0;
  int poses = 0;
  double noise_px = NAN;
  // The refined-intrinsics calibration started from the true intrinsics instead of the
  // nominal ones: the largest distance between the two solutions' camera centres (mm).
  double refined_start_difference_mm = NAN;
  // The design (calibration::DesignBoardPoses): its options, and the poses of every experiment
  // that some camera does not see whole.
  calibration::BoardPoseOptions design;
  int partly_seen = 0;
  std::string opencv_version;
};

// Indices into BoardComparison::methods.
enum BoardMethod {
  kVergenceBoardKnownK,
  kVergenceBoardRefinedK,
  kVergenceMarkerKnownK,
  kVergenceNoRobot,
  kOpenCVStereo,
  kOpenCVHandEyeCalibratedK,
  kOpenCVHandEyeTrueK,
  kBoardMethods,
};

BoardComparison CompareBoardCalibrations(const geometry::Rig& truth,
                                         const BoardComparisonOptions& options);

}  // namespace vergence::evidence
