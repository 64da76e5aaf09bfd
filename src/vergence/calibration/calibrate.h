// Calibration of a multi-camera rig from logged robot motions (docs/method.md, "Calibration"): one
// Ceres problem over every camera (and the tracked point's offset in the tool frame when the log
// has orientations), robust loss, outlier flagging, a final least-squares solve on the inliers and
// its covariance.
//
// Parameters and their order (see reprojection_error.h for the model): per camera i, in rig
// order, "NAME.rx", "NAME.ry", "NAME.rz" (rotation perturbation δ in RADIANS about the camera's
// own x, y, z axes, R = Exp(δ) R̂, evaluated at the solution), "NAME.cx", "NAME.cy", "NAME.cz"
// (optical centre in W, metres), then when refined "NAME.fx", "NAME.fy", "NAME.u0", "NAME.v0"
// (pixels) and the free ones of "NAME.k1", "NAME.k2", "NAME.p1", "NAME.p2", "NAME.k3" (all five
// with --refine distortion|all; k1, k2 only for a camera started by the DLT without --refine,
// p1, p2, k3 then stay zero); last, when the log has
// orientations, "tool.x", "tool.y", "tool.z" (metres in the tool frame; "toolJ.x" for point J
// when several points are tracked). The covariance is (JᵀJ)⁻¹ σ̂² at the final inlier solution,
// with σ̂² = Σ residual² / (2·inliers - free parameters): the pixel noise estimated from the
// data itself, so the reported σ stay honest when the noise is not 1 px.
//
// Initialisation per camera: the --init camera's pose when it has one; otherwise, with known
// intrinsics, cv::solvePnPRansac; with nothing known, a RANSAC DLT (Hartley-normalised) on the
// 3D-2D pairs, decomposed into K, R, c. With orientations, the tool offset starts from a linear
// least-squares solve given the cameras, alternated with the pose initialisation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"

namespace vergence::calibration {

class TrajectoryInterpolant;  // trajectory.h

struct CalibrationObservation {
  int sample = 0;  // index into positions/orientations
  int camera = 0;  // 0-based
  int point = 0;   // tracked point, 0-based (several: e.g. the four corners of a marker)
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // raw (distorted) pixels
};

struct CalibrationData {
  int num_cameras = 0;
  int num_points = 1;
  bool has_orientations = false;
  std::vector<Eigen::Vector3d> positions;        // per sample, W (m)
  std::vector<Eigen::Quaterniond> orientations;  // per sample when has_orientations
  std::vector<CalibrationObservation> observations;
  std::string source;  // file name for messages
  // A calibration board on the tool (non-empty: the board mode): point j of the observations
  // is at board_points[j] in the board frame (m), and the unknown is the board's pose on the
  // tool (6 parameters) instead of one offset per point.
  std::vector<Eigen::Vector3d> board_points;
  // Per sample: the log's stamp `t` (s) and its line in `log_source` (0: none).
  std::vector<double> sample_times;
  std::vector<int> sample_lines;
  std::string log_source;
  // The robot's tool trajectory at its own rate (robot.csv), for the clock offset δ between the
  // images and the robot (CalibrateOptions::time_offset): the pose of sample k is then the
  // trajectory at sample_times[k] + δ. Null: the logged poses are used as they are.
  std::shared_ptr<const TrajectoryInterpolant> trajectory;
};

// The observations of a vergence.motions/1 log (one tracked point).
CalibrationData FromMotionLog(const io::MotionLog& log);

// The log's positions and orientations with the observations of several tracked points
// (e.g. a marker's four corners, each with its own offset in the tool frame) instead of the
// log's u/v columns. Throws InputError when the log has no orientations.
CalibrationData FromPointObservations(const io::MotionLog& log,
                                      const std::vector<io::PointObservation>& observations,
                                      const std::string& observations_source);

// The log's positions and orientations with the observations of a board's points
// (`observations`' point = the board point's id, as track-markers --board writes them):
// point j of the result is board.points[j]. Throws InputError naming `observations_source`,
// the line and the board's ids for an id that is not the board's, and when the log has no
// orientations.
CalibrationData FromBoardObservations(const io::MotionLog& log, const board::Board& board,
                                      const std::vector<io::PointObservation>& observations,
                                      const std::string& observations_source,
                                      const std::string& board_source);

// Keeps only the observations of the given cameras (renumbered 0..n-1 in the given order).
CalibrationData SelectCameras(const CalibrationData& data, const std::vector<int>& cameras);

// The cameras of data with `num_cameras` cameras that `keys` name, as SelectCameras takes
// them: each key a camera name of `init` (the rig that names them; nullptr: numbers only) or
// a camera number counted from `first` (1 on the command line, 0 in Python). InputError
// about the parameter `cameras`.
std::vector<int> CameraIndices(const std::vector<std::string>& keys, int num_cameras,
                               const geometry::Rig* init, int first = 1);

enum class Refine { kNone, kIntrinsics, kDistortion, kAll };

// The clock offset δ between the images and the robot (docs/method.md, "Clock offset"): kNone
// takes the logged poses as they are (δ = 0), kFixed a known δ (the trajectory at t + δ),
// kEstimate makes δ a parameter of the problem.
enum class TimeOffsetMode { kNone, kFixed, kEstimate };
struct TimeOffsetSpec {
  TimeOffsetMode mode = TimeOffsetMode::kNone;
  double seconds = 0.0;  // kFixed: δ
};
// "estimate", "none" or a number of seconds; InputError about the parameter `time_offset`.
TimeOffsetSpec ParseTimeOffset(const std::string& text);
std::string ToString(TimeOffsetMode mode);  // none|fixed|estimate
enum class Loss { kCauchy, kHuber, kNone };
Refine ParseRefine(const std::string& text);  // none|intrinsics|distortion|all
Loss ParseLoss(const std::string& text);      // cauchy|huber|none
std::vector<std::string> RefineNames();       // what ParseRefine accepts
std::vector<std::string> LossNames();         // what ParseLoss accepts
std::string ToString(Refine refine);
std::string ToString(Loss loss);

enum class Solver { kAuto, kCeres, kStreaming };
Solver ParseSolver(const std::string& text);  // auto|ceres|streaming
std::string ToString(Solver solver);

struct CalibrateOptions {
  // What to free besides the poses. Default: none when every camera's intrinsics are known
  // (from --init), all when they are not (no --init: DLT, then refinement of everything).
  std::optional<Refine> refine;
  // Robust loss on the pixel residual; kNone is plain least squares on every observation,
  // without outlier flagging (the classic approach, for comparison).
  Loss loss = Loss::kCauchy;
  double loss_scale_px = 1.0;
  // An observation is an outlier when its residual exceeds
  // max(outlier_min_px, outlier_sigmas · σ̂_camera), σ̂ = median |residual| / 1.1774 (Rayleigh).
  double outlier_sigmas = 5.0;
  double outlier_min_px = 1.0;
  int max_iterations = 100;  // per solver stage
  int min_observations = 6;  // per camera (fewer: InputError)
  double ransac_threshold_px = 8.0;
  int ransac_iterations = 300;
  uint64_t seed = 1;  // RANSAC sampling
  bool covariance = true;
  // Diagnostics: σ above these is reported as poorly observable.
  double warn_std_deg = 0.5;
  double warn_std_mm = 10.0;
  // Positions beyond this (m) look like millimetres: InputError.
  double max_position_m = 10.0;
  // Degenerate motions, refused before solving (InputError naming the parameter and the
  // motion that would determine it) or warned about (docs/method.md, "Degenerate logs"):
  // - the tool offset (estimated when the log has orientations) needs the tool to turn: the
  //   RMS tilt about the axes that move each tool-frame direction, below
  //   `min_tool_tilt_deg` refused, below `warn_tool_tilt_deg` a warning;
  // - a camera whose focal length is estimated needs depth: the spread (standard deviation)
  //   of its points along its optical axis over their mean distance, below
  //   `min_depth_spread` refused, below `warn_depth_spread` a warning;
  // - a camera seeing fewer than `warn_camera_poses` poses: a warning (fewer than
  //   min_observations: refused).
  double min_tool_tilt_deg = 1.0;
  double warn_tool_tilt_deg = 5.0;
  double min_depth_spread = 0.01;
  double warn_depth_spread = 0.03;
  int warn_camera_poses = 10;
  // The memory check before solving: a log whose estimated need (bytes_per_observation ×
  // observations, measured: reports/reliability.md §6) exceeds the available memory is
  // refused. `memory_available_bytes`: 0 reads MemAvailable from /proc/meminfo (no check where
  // it cannot be read); any other value replaces it (for tests).
  double bytes_per_observation = 1300;
  uint64_t memory_available_bytes = 0;
  // The most memory the calibration may take (bytes; 0: what the machine has available). A
  // log whose estimate (EstimateCalibration) exceeds it is refused before solving.
  uint64_t max_memory = 0;
  // The solver: Ceres' problem (the reference), or the streaming normal equations
  // (streaming.h: nothing stored per observation, the same minimum); kAuto takes the streaming
  // one from `streaming_min_observations` observations on.
  Solver solver = Solver::kAuto;
  int64_t streaming_min_observations = 100000;
  int threads = 1;
  // A progress line on a terminal (util/progress.h) over the steps: the initial poses,
  // each solver stage (the count of robust stages is bounded by the graduated scales and
  // refined as they go; the line moves with Ceres' iterations) and the covariance.
  bool progress = false;
  // Camera names when there is no --init rig (default cam1, cam2, ...).
  std::vector<std::string> camera_names;
  // The clock offset; anything but kNone needs CalibrationData::trajectory. kEstimate bounds
  // |δ| by max_time_offset_s, starts it from the cross-correlation of the speed profiles
  // (time_offset.h), and refuses a log where the robot is still at every image: the RMS tool
  // speed at the image stamps below min_time_offset_speed_m_s and its RMS angular speed below
  // min_time_offset_angular_speed (rad/s). Not with a board.
  TimeOffsetSpec time_offset;
  double max_time_offset_s = 0.2;
  double min_time_offset_speed_m_s = 0.002;
  double min_time_offset_angular_speed = 0.02;

  void Check() const;  // throws InputError
};

struct CameraStats {
  std::string name;
  std::string initialisation;  // "init", "pnp-ransac", "dlt-ransac"
  int used = 0, rejected = 0;  // observations
  double rms_px = 0.0;         // over the inliers, final solution
  double sigma_px = 0.0;       // robust noise estimate before flagging
  // Standard deviations (NaN when the covariance is not available).
  Eigen::Vector3d std_rotation_deg = Eigen::Vector3d::Constant(NAN);   // about camera x, y, z
  Eigen::Vector3d std_centre_mm = Eigen::Vector3d::Constant(NAN);      // along W x, y, z
  Eigen::Vector3d std_centre_cam_mm = Eigen::Vector3d::Constant(NAN);  // along camera x, y, z
  std::vector<std::pair<std::string, double>> std_intrinsics;          // "fx" [px] ... "k3"
  Eigen::Vector3d planarity = Eigen::Vector3d::Zero();  // singular values of the points (m)
};

// The paper's one-pixel analysis from a calibrated rig at a point: `lateral_mm` the largest
// displacement perpendicular to the viewing direction that moves one camera's image by 1 px;
// `depth_mm` the largest depth component of a displacement along camera j's line of sight
// that moves camera i's image by 1 px (a one-pixel disparity error), over ordered pairs.
// The depth axis is the mean of the unit viewing directions. (Paper rig: ≈0.94 and ≈2.8 mm.)
struct OnePixelAccuracy {
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  double lateral_mm = NAN;
  double depth_mm = NAN;  // NaN with a single camera
  bool valid = false;     // false when the point is behind a camera
};
OnePixelAccuracy PredictOnePixelAccuracy(const geometry::Rig& rig, const Eigen::Vector3d& at);

// The clock offset of a calibration with a trajectory (time_offset.h computes the figures).
// `sensitivity_mm_per_ms`: per camera, |dc/dδ|, how far its centre moves per millisecond of δ
// held wrong (the other parameters refitted, to first order). With kEstimate, `std_s` is δ's
// σ from the covariance and `effect_mm` = sensitivity · σ_δ, the centre error δ's uncertainty
// leaves. With kNone or kFixed, `indicated_s` ± `indicated_std_s` is the offset the data point
// to (one Gauss-Newton step of the problem with δ free, from this solution) and `effect_mm` =
// sensitivity · |indicated − seconds|, the centre bias the assumed offset causes.
struct TimeOffsetResult {
  bool present = false;  // a trajectory was given
  TimeOffsetMode mode = TimeOffsetMode::kNone;
  double seconds = 0.0;
  double std_s = NAN;
  double initial_s = NAN;  // kEstimate: the cross-correlation's start
  double initial_correlation = NAN;
  double indicated_s = NAN, indicated_std_s = NAN;
  double speed_m_s = NAN;  // RMS tool speed at the image stamps
  std::vector<double> sensitivity_mm_per_ms;
  std::vector<double> effect_mm;
};
// What a calibration will take, from the log's size alone (before solving): the solver
// kAuto resolves to, the peak memory of the whole command (reading the files included) and the
// time, from the figures measured on the development machine (reports/benchmarks.md,
// "Calibration of whole recordings").
struct CalibrationEstimate {
  Solver solver = Solver::kCeres;
  int64_t observations = 0, samples = 0;
  int parameters = 0;  // free parameters (an upper bound before initialisation)
  double bytes = 0;    // peak resident memory
  double seconds = 0;  // wall time on options.threads threads of an idle core each
  uint64_t limit = 0;  // the memory allowed (max_memory or the machine's available; 0: none)
  std::string Describe() const;  // one line in words
};
CalibrationEstimate EstimateCalibration(const CalibrationData& data, const geometry::Rig* init,
                                        const CalibrateOptions& options);

struct CalibrateSummary {
  geometry::Rig rig;
  CalibrationEstimate estimate;  // made before solving
  // With the streaming solver: Σ JᵀJ over the inliers at the solution (tangent space, SI, in
  // parameter_names order; the observability analysis reads it instead of a Ceres problem).
  Eigen::MatrixXd information;
  std::vector<CameraStats> cameras;
  Refine refine = Refine::kNone;
  Loss loss = Loss::kCauchy;
  double loss_scale_px = 1.0;
  bool has_tool_points = false;
  std::vector<Eigen::Vector3d> tool_points;      // in the tool frame (m)
  std::vector<Eigen::Vector3d> tool_points_std;  // m (NaN without covariance)
  // With a board (data.board_points): its pose on the tool, p_in_tool = R p_in_board + t,
  // and its standard deviations (rotation about the tool's axes, translation along them;
  // NaN without covariance). The covariance names them "board.rx" .. "board.rz" (rad),
  // "board.x" .. "board.z" (m). tool_points stays empty.
  bool has_board = false;
  Eigen::Quaterniond board_rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d board_translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d board_std_rotation_deg = Eigen::Vector3d::Constant(NAN);
  Eigen::Vector3d board_std_translation_mm = Eigen::Vector3d::Constant(NAN);
  std::vector<Eigen::Vector3d> board_points;  // board frame (m), as data.board_points
  bool covariance_ok = false;
  std::vector<std::string> parameter_names, parameter_units;
  Eigen::MatrixXd covariance;       // SI units (rad, m, px), in parameter_names order
  double sigma_px = 0.0;            // σ̂ from the final residuals (scales the covariance)
  std::vector<double> residual_px;  // |residual| per observation, final solution
  std::vector<uint8_t> inlier;      // per observation
  std::string termination;          // of the final solver stage
  bool converged = true;
  int iterations = 0;          // all stages
  int stages = 0;              // solver runs
  double solve_seconds = 0.0;  // Ceres alone
  double total_seconds = 0.0;  // initialisation, solves and covariance
  OnePixelAccuracy one_pixel;  // at the centre of the tracked points
  // The clock offset (with a trajectory); the covariance names δ "time_offset" (s), last.
  TimeOffsetResult time_offset;
  double max_time_offset_s = 0.2;  // its bound when estimated
  std::vector<std::string> warnings;
};

// Calibrates. `init` may be null (nothing known); otherwise it must have the data's camera
// count. `init_source` names the init file in messages. Throws InputError for unusable input
// (too few observations, collinear points, millimetres, a camera count mismatch).
CalibrateSummary Calibrate(const CalibrationData& data, const geometry::Rig* init,
                           const CalibrateOptions& options, const std::string& init_source = "");

// One observation at a calibration's solution: the tracked point (or board point) in W (m) and
// the pixel residual, projected − observed (its norm is CalibrateSummary::residual_px). NaN
// where the point cannot be placed or projected.
struct ObservationResidual {
  Eigen::Vector3d point_in_W = Eigen::Vector3d::Constant(NAN);
  Eigen::Vector2d residual_px = Eigen::Vector2d::Constant(NAN);
};
// Every observation of `data` at the solution of `summary` (which must come from
// Calibrate(data, ...)), in the order of data.observations.
std::vector<ObservationResidual> ObservationResiduals(const CalibrationData& data,
                                                      const CalibrateSummary& summary);

// The calibrated rig as vergence.rig/1 with "std", "covariance", "tool_point" (or, with a
// board, "board_in_tool") and "calibration" (keeps unknown keys of `base`).
nlohmann::json CalibratedRigJson(const CalibrateSummary& summary,
                                 const nlohmann::json* base = nullptr);

// The clock offset as the report's quality section holds it ("time_offset"; null when
// !result.present): mode, seconds, std_s, max_s (the bound), initial_s and
// initial_correlation, indicated_s and indicated_std_s, speed_m_s,
// centre_sensitivity_mm_per_ms and centre_effect_mm (per camera).
nlohmann::json TimeOffsetJson(const TimeOffsetResult& result, double max_time_offset_s);

// The --report document ("format": "vergence.calibration-report/1") of a calibration of
// `log_file` started from `init_file` (empty: none).
nlohmann::json CalibrationReportJson(const CalibrateSummary& summary, const std::string& log_file,
                                     const std::string& init_file = "");

}  // namespace vergence::calibration
