// The classic hand-eye solvers a user would try first, as a baseline for vergence's
// reprojection model (docs/method.md, "Comparison with hand-eye solvers"; the numbers of the
// hand-eye section of reports/calibration.md).
//
// Eye-to-hand: the cameras are fixed in the robot base W, a square marker of side s rides on the
// gripper. Per image, the marker's pose in the camera, cam_T_marker, comes from
// cv::solvePnP(SOLVEPNP_IPPE_SQUARE) on its four corners; the gripper's pose in the base,
// base_T_gripper, from the robot. With the camera fixed in the base and the marker fixed on the
// gripper, every image i satisfies
//   gripper_T_base⁽ⁱ⁾ · base_T_cam · cam_T_marker⁽ⁱ⁾ = gripper_T_marker (constant),
// and pairs of images give the AX = XB problem (X = base_T_cam) of cv::calibrateHandEye (TSAI,
// PARK, HORAUD, ANDREFF, DANIILIDIS) when it is given the INVERTED robot poses (base→gripper,
// gripper_T_base) in place of gripper→base, as OpenCV documents for eye-to-hand: its output
// "cam2gripper" is then cam→base, base_T_cam.
// cv::calibrateRobotWorldHandEye (SHAH, LI) solves A X = Z B for X = world_T_base and
// Z = cam_T_gripper of an eye-in-hand rig; eye-to-hand maps onto it as
//   cam_T_marker⁽ⁱ⁾ · marker_T_gripper = cam_T_base · base_T_gripper⁽ⁱ⁾,
// so the marker's pose in the camera goes in as "world2cam", the robot pose gripper→base as
// "base2gripper", and the outputs read: "base2world" = marker_T_gripper, "gripper2cam" =
// cam_T_base.
//
// Marker frame and corner order (what SOLVEPNP_IPPE_SQUARE expects, and ArUco's order): origin at
// the marker centre, z out of the printed face (towards the camera that sees it), corners
//   0: (-s/2,  s/2, 0)  top left      1: ( s/2,  s/2, 0)  top right
//   2: ( s/2, -s/2, 0)  bottom right  3: (-s/2, -s/2, 0)  bottom left
// (clockwise in the image, as cv::aruco::detectMarkers returns them). Observation point ids
// 0..3 are these corners.
//
// Units: metres, pixels; camera poses as geometry::Camera (R = cam_from_world, c the centre in W).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/geometry/rig.h"

namespace vergence::calibration {

// The OpenCV solvers, in the order of HandEyeCamera::methods.
enum class HandEyeMethod {
  kTsai,        // calibrateHandEye, CALIB_HAND_EYE_TSAI
  kPark,        // CALIB_HAND_EYE_PARK
  kHoraud,      // CALIB_HAND_EYE_HORAUD
  kAndreff,     // CALIB_HAND_EYE_ANDREFF
  kDaniilidis,  // CALIB_HAND_EYE_DANIILIDIS
  kShah,        // calibrateRobotWorldHandEye, CALIB_ROBOT_WORLD_HAND_EYE_SHAH
  kLi,          // CALIB_ROBOT_WORLD_HAND_EYE_LI
};
inline constexpr int kHandEyeMethods = 7;
std::string ToString(HandEyeMethod method);  // "TSAI", "PARK", ..., "SHAH", "LI"

struct HandEyeOptions {
  double marker_side_m = 0.04;  // side of the square marker (corner 0 to corner 1)
  int min_poses = 3;            // per camera: images with all four corners (fewer: InputError)
  void Check() const;           // throws InputError
};

// The marker's four corners in its own frame (the order above), for a side `side_m`.
std::array<Eigen::Vector3d, 4> MarkerCorners(double side_m);

// One solver on one camera.
struct HandEyeEstimate {
  std::optional<geometry::Camera> camera;  // the camera's pose in W (intrinsics copied)
  // The marker's pose in the gripper frame: the solver's own (SHAH, LI), or, for the AX = XB
  // solvers that give none, the chordal mean over the images of
  // gripper_T_base · base_T_cam · cam_T_marker.
  std::optional<Eigen::Isometry3d> gripper_T_marker;
  // The four corners reprojected through the robot poses, gripper_T_marker and the camera,
  // against the observed corners: RMS over the corners in front of the camera; `behind` counts
  // the others. NaN when the solver failed.
  double rms_px = NAN;
  int behind = 0;
  std::string failure;  // why `camera` is empty (an OpenCV exception, a non-finite result)
};

struct HandEyeCamera {
  std::string name;
  int poses = 0;                         // images with four corners and a PnP pose
  int pnp_failures = 0;                  // images with four corners where solvePnP failed
  std::vector<HandEyeEstimate> methods;  // indexed by HandEyeMethod
  // Per pose used: the PnP marker pose, cam_T_marker, and the index of its sample.
  std::vector<Eigen::Isometry3d> cam_T_marker;
  // IPPE's other solution of each (cv::solvePnPGeneric), where it has two.
  std::vector<std::optional<Eigen::Isometry3d>> cam_T_marker_other;
  std::vector<int> samples;
};

struct HandEyeBaseline {
  std::vector<HandEyeCamera> cameras;  // in rig order
};

// Runs every solver on every camera of `intrinsics` (each with intrinsics). `data` carries the
// robot poses (positions, orientations: gripper in W) and the corner observations (point ids
// 0..3; images with fewer than four corners are skipped). Throws InputError without
// orientations, for a camera count mismatch, a point id above 3, or a camera with fewer than
// options.min_poses usable images.
HandEyeBaseline RunHandEyeBaselines(const CalibrationData& data, const geometry::Rig& intrinsics,
                                    const HandEyeOptions& options = {});

// RMS reprojection error (px) of camera `camera` of `data` given its pose `cam` and the
// tracked points in the tool frame (`points_in_tool`, indexed by point id); `behind` (may be
// null) counts the observations whose point is behind the camera (left out of the RMS).
double ReprojectionRmsPx(const CalibrationData& data, int camera, const geometry::Camera& cam,
                         const std::vector<Eigen::Vector3d>& points_in_tool, int* behind = nullptr);

// Synthetic corner observations like `like`: the same samples, robot poses, and (sample,
// camera, point) triples, each the true projection of `points_in_tool[point]` through the pose
// and `truth`'s camera plus N(0, noise_px²) per coordinate (std::mt19937_64 seeded by `seed`).
// Throws InputError where a point falls behind its camera.
CalibrationData SimulateLikeObservations(const CalibrationData& like, const geometry::Rig& truth,
                                         const std::vector<Eigen::Vector3d>& points_in_tool,
                                         double noise_px, uint64_t seed);

// The pieces the hand-eye comparison (evidence/handeye_comparison.h) reuses.
inline constexpr int kMarkerCornerCount = 4;
// base_T_gripper of sample `sample` (the robot's pose: orientation and position).
Eigen::Isometry3d BaseFromGripper(const CalibrationData& data, int sample);
// cam_T_base (R = cam_from_world, t = -R c) of a camera pose.
Eigen::Isometry3d CamFromBase(const geometry::Camera& camera);
// The marker's four corners in the tool frame for the marker pose gripper_T_marker.
std::vector<Eigen::Vector3d> CornersInTool(const Eigen::Isometry3d& gripper_T_marker,
                                           double side_m);
// Per sample, the four corners seen by camera `camera` (samples with all four only).
std::map<int, std::array<Eigen::Vector2d, kMarkerCornerCount>> FullMarkers(
    const CalibrationData& data, int camera);
// Solver `method` on camera `camera` given its PnP marker poses `hc` (cam_T_marker, samples).
HandEyeEstimate EstimateHandEye(HandEyeMethod method, const CalibrationData& data, int camera,
                                const geometry::Camera& intrinsics, const HandEyeCamera& hc,
                                double side_m);

}  // namespace vergence::calibration
