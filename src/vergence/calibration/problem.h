// The pieces of the calibration's Ceres problem shared by Calibrate (calibrate.cc) and the
// quality analysis that refits resamples of the same data (quality.cc): the parameter blocks
// of each camera and tracked point, the residual of one observation, and one problem over a
// weighted set of observations. Internal to the calibration library (namespace internal);
// the model is in reprojection_error.h and docs/method.md, "Calibration".
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/geometry/camera.h"
#include "vergence/io/motions_csv.h"

namespace vergence::calibration::internal {

// The median of a Rayleigh distribution over its scale, sqrt(2 ln 2): a robust pixel-noise
// scale is median |residual| / this (outlier flagging in calibrate.cc, held-out flagging in
// quality.cc).
inline constexpr double kRayleighMedian = 1.1774100225154747;

// One camera's parameter blocks.
struct CamState {
  std::string name;
  std::string initialisation;
  double q[4] = {1, 0, 0, 0};  // cam_from_world (w, x, y, z)
  double c[3] = {0, 0, 0};
  double k[4] = {1, 1, 0, 0};  // fx, fy, u0, v0
  double d[5] = {0, 0, 0, 0, 0};
  std::array<double, 3> k456 = {0, 0, 0};
  double skew = 0;
  int width = 0, height = 0;
  bool free_k = false, free_d = false;
  // With free_d: which of k1, k2, p1, p2, k3 are free (the others stay at their values).
  std::array<bool, 5> free_dist = {true, true, true, true, true};

  std::array<double, 8> Dist8() const;
  Eigen::Matrix3d K() const;
  void SetIntrinsics(const geometry::Camera& cam);
  void SetPose(const Eigen::Matrix3d& R, const Eigen::Vector3d& centre);
  geometry::Camera ToCamera() const;
  // The number of free parameters (6 pose, 4 intrinsics, the free distortion terms).
  int FreeCount() const;
};

struct State {
  std::vector<CamState> cams;
  // The tracked points in the tool frame. With a board (`board`), derived: point j is
  // R(board_q) board_points[j] + board_t, kept so by SyncBoard after every change of the pose.
  std::vector<std::array<double, 3>> tools;
  bool board = false;
  double board_q[4] = {1, 0, 0, 0};           // tool_from_board rotation (w, x, y, z)
  double board_t[3] = {0, 0, 0};              // the board origin in the tool frame (m)
  std::vector<Eigen::Vector3d> board_points;  // board frame (m), indexed like `tools`
  // The clock offset δ (s) as a parameter (CalibrationData::trajectory needed), bounded by
  // |δ| <= max_time_offset in the solver. Not free: the logged poses are used.
  bool time_offset_free = false;
  double time_offset[1] = {0.0};
  double max_time_offset = 0.0;

  // tools[j] = R(board_q) board_points[j] + board_t (with a board; nothing without).
  void SyncBoard();
  // Sets the board pose and the tools from it.
  void SetBoardPose(const Eigen::Quaterniond& tool_from_board, const Eigen::Vector3d& t);
};

// The board's points (d->board_points, d->num_points) and its observations (point = the index
// of the board point whose id the observation names), replacing d->observations; d->source
// becomes `observations_source`. InputError naming the file, the line and the board's ids for
// an id that is not the board's.
void SetBoardObservations(const board::Board& board,
                          const std::vector<io::PointObservation>& observations,
                          const std::string& observations_source, const std::string& board_source,
                          CalibrationData* d);

// With a board, a camera whose intrinsics are refined needs the board in several poses: a plane
// pins the focal lengths and principal point only from 3 views or more at different
// orientations (Zhang's method).
inline constexpr int kMinBoardPosesForIntrinsics = 3;
// InputError naming `src` for the first camera with free intrinsics or distortion that sees the
// board in fewer poses (samples).
void CheckBoardViews(const CalibrationData& data, const std::vector<CamState>& cams, Refine refine,
                     const std::string& src);

// The state of a finished calibration (its rig, tool points or board pose and which parameters
// were free, read from summary.parameter_names), to warm-start refits from.
State StateOfSummary(const CalibrateSummary& summary);

// The tracked point of observation `o` in W under `s`.
Eigen::Vector3d TrackedPointOf(const CalibrationData& data, const State& s,
                               const CalibrationObservation& o);
// Pixel residual (projected − observed) of observation `o` under `s`.
Eigen::Vector2d Residual(const CalibrationData& data, const State& s,
                         const CalibrationObservation& o);
// |residual| of every observation.
std::vector<double> ResidualNorms(const CalibrationData& data, const State& s);

ceres::LossFunction* MakeLoss(Loss loss, double scale);

// The cost function of observation `o` under `s` (not owned) and its parameter blocks, the
// one choice of functor that BuildProblem and the quality's refits share: with a board
// BoardReprojectionError; with δ free TimedReprojectionError (time_offset.h); with free
// intrinsics FullReprojectionError; else PoseReprojectionErrorAnalytic.
struct ObservationCost {
  ceres::CostFunction* cost = nullptr;
  std::vector<double*> blocks;
};
ObservationCost MakeObservationCost(const CalibrationData& data, State* s,
                                    const CalibrationObservation& o);

// A problem over the observations with weight > 0 (weight w multiplies the squared residual,
// a bootstrap multiplicity), each with `loss` (owned by the problem), blocks held in `s`.
// Manifolds: the rotation on RotationManifold, fixed intrinsics and distortion terms
// constant, the tool points constant without orientations. With a board (s->board) every
// observation is a BoardReprojectionError on the board pose instead of a tool point.
std::unique_ptr<ceres::Problem> BuildProblem(const CalibrationData& data, State* s,
                                             const std::vector<double>& weight, Loss loss,
                                             double scale);

// The solver settings of every stage (dense normal Cholesky, tight tolerances, silent).
ceres::Solver::Options SolverOptions(int max_iterations, int threads);
// The final plain least-squares stage's tolerances (tighter than SolverOptions').
inline constexpr double kFinalFunctionTolerance = 1e-16, kFinalParameterTolerance = 1e-14;

// The free parameter blocks of `s` in the covariance order of calibrate.h (δ last when free).
std::vector<double*> FreeBlocks(State* s, bool has_orientations);

// The Jacobian of the problem's residuals (no loss) with respect to the free blocks of `s` in
// that order (the planner's information, the quality report's observability). nullopt when the
// evaluation fails or, with `require_all_blocks`, a free block is not in the problem (else such
// blocks are left out).
std::optional<ceres::CRSMatrix> FreeBlockJacobian(ceres::Problem* problem, State* s,
                                                  bool has_orientations, bool require_all_blocks);

}  // namespace vergence::calibration::internal
