// Calibration from a board moved by hand in front of the cameras, without robot poses
// (calibrate --board --no-robot): the cameras' intrinsics and their poses relative to the first
// camera, as OpenCV's calibrateCamera (one camera) and stereoCalibrate (two) estimate them, in
// one Ceres problem over every image and camera.
//
// Frames: W is the first camera's frame (its R = I, c = 0, fixed). Unknowns: per camera i > 0
// its pose (R_i = cam_from_W on RotationManifold, c_i its centre in W [m]); per camera the
// intrinsics fx, fy, u0, v0 [px] and the distortion k1, k2, p1, p2, k3 as `refine` frees them;
// per image k the board's pose in W, W_from_board_k (unit quaternion on RotationManifold and the
// board origin in W [m]): the board's single pose in that image for all cameras, which is
// what ties the cameras together. Residual of board point X_j seen in image k by camera i,
// BoardReprojectionError with the tool at the origin of W:
//   u = π(K_i, d_i, R_i (W_from_board_k X_j − c_i)) − observed   [px]
// The board's 6 degrees of freedom per image take the place of the robot's known poses, so
// the scale of the scene comes from the board's known geometry alone.
//
// Initialisation: the intrinsics from `init` (nominal values; required, as OpenCV's
// CALIB_USE_INTRINSIC_GUESS needs them), each view's board pose by solvePnP (IPPE on the
// planar board), each camera's pose relative to the first by the chordal mean over the
// images both see. Then a robust solve (the options' loss), outlier flagging as in Calibrate
// and a final least-squares solve on the inliers, its covariance scaled by σ̂².
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"

namespace vergence::calibration {

// The observations of a board in `num_images` images by `num_cameras` cameras
// (`observations`' sample = the image, point = the board point's id, as track-markers --board
// writes them), with no robot poses: point j of the result is board.points[j]. Throws
// InputError naming `observations_source`, the line and the board's ids for an id that is not
// the board's.
CalibrationData FromBoardViews(const board::Board& board,
                               const std::vector<io::PointObservation>& observations,
                               const std::string& observations_source,
                               const std::string& board_source, int num_cameras, int num_images);

struct BoardViewsSummary {
  // The rig in the first camera's frame, the per-camera statistics, the covariance of the
  // cameras' parameters (named as Calibrate names them; the first camera's pose is fixed and
  // absent, its pose σ zero) with the board poses marginalised.
  CalibrateSummary calibration;
  // Per image: W_from_board (W = the first camera), empty where no camera could place it.
  std::vector<std::optional<Eigen::Isometry3d>> board_in_W;
};

// Calibrates `data` (FromBoardViews). `init` gives every camera's image size and nominal
// intrinsics (InputError naming `init_source` otherwise). options.refine defaults to
// kIntrinsics; kNone keeps the intrinsics (the extrinsics of a rig calibrated before).
// Throws InputError for a camera that sees the board in fewer images than the freed
// intrinsics need (kMinBoardPosesForIntrinsics) and for a camera that never sees the board in
// an image the first camera sees too.
BoardViewsSummary CalibrateBoardViews(const CalibrationData& data, const geometry::Rig& init,
                                      const CalibrateOptions& options,
                                      const std::string& init_source);

// Every observation of `data` at the solution of `summary` (from CalibrateBoardViews(data,
// ...)), in the order of data.observations: the board point in W (the first camera's frame) in
// its image's board pose, and its pixel residual; NaN in an image whose board was not placed.
std::vector<ObservationResidual> ObservationResiduals(const CalibrationData& data,
                                                      const BoardViewsSummary& summary);

}  // namespace vergence::calibration
