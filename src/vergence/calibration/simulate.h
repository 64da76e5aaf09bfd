// Synthetic motion logs with ground truth (docs/method.md, "Simulated logs"), for tests, benchmarks
// and the report.
//
// Each sample: the tracked point r uniform in a box in W (or taken from a plan); with
// orientations, a tool rotation Q uniform within `max_tilt_deg` of `base_orientation` about a
// random axis, and the logged position x = r - Q p (p = tool_offset, the tracked point in the
// tool frame). In each camera where r is visible (in front, inside the image): the true pixel
// projection (with the camera's distortion) plus N(0, noise_px²) per coordinate; with
// probability `outlier_fraction` a glitch of uniform length in [outlier_min_px, outlier_max_px]
// in a uniform direction; with probability `drop_fraction` the observation is left out.
// Deterministic for a seed (std::mt19937_64).
//
// With a robot trajectory (trajectory_rate_hz > 0) the robot also has a clock of its own, and
// the simulated log is recorded while it moves (docs/method.md, "Clock offset"):
//   - speed_m_s > 0, continuous motion: the tracked point follows a Lissajous curve filling
//     the box, r(t) = centre + half ⊙ sin(ω ⊙ t + φ) (ω in the ratios 1 : 1.37 : 1.83 with a
//     random jitter, scaled so the mean speed over the log is speed_m_s; φ random), and with
//     orientations the tool turns as Exp(ρ(t)) base, ρ_a = max_tilt / √3 · sin(ν_a t + ψ_a);
//   - speed_m_s = 0, stop-and-go: the random poses above, the robot still from a quarter
//     period before each image to a quarter after it and moving between (quintic smoothstep).
// The image stamped t_k = k · sample_period_s sees the tool at the robot's t_k + time_offset_s;
// the log holds the pose at t_k (what import-recording interpolates at the stamp), and the
// trajectory the pose at every 1 / trajectory_rate_hz from 0.3 s + |δ| before the first image
// to as long after the last.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/trajectory_csv.h"
#include "vergence/util/error.h"

namespace vergence::calibration {

struct SimulateOptions {
  int samples = 300;
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(-0.12);  // m
  Eigen::Vector3d box_max = Eigen::Vector3d::Constant(0.12);   // m
  // Plan: positions (and orientations, when `plan.has_orientations`) to use instead of random
  // ones; `samples` is then ignored. The plan's positions are the tool positions x.
  const io::MotionLog* plan = nullptr;
  double noise_px = 0.3;
  double outlier_fraction = 0.0;
  double outlier_min_px = 15.0, outlier_max_px = 40.0;
  double drop_fraction = 0.0;
  bool orientations = false;
  Eigen::Vector3d tool_offset = Eigen::Vector3d::Zero();  // m, in the tool frame
  double max_tilt_deg = 30.0;
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
  double sample_period_s = 0.054;   // t column (the paper's 18.5 Hz)
  double trajectory_rate_hz = 0.0;  // > 0: simulate the robot's trajectory at this rate
  double speed_m_s = 0.0;           // with a trajectory: > 0 continuous motion, 0 stop-and-go
  double time_offset_s = 0.0;       // δ (needs a trajectory)
  uint64_t seed = 1;

  // Throws InputError naming the option that is out of range.
  void Check() const;
};

struct SimulatedLog {
  io::MotionLog log;
  std::vector<Eigen::Vector3d> tracked_points;  // true r per sample
  // Per sample and camera: 1 when a glitch was added (observations that exist only).
  std::vector<std::vector<uint8_t>> glitch;
  // With trajectory_rate_hz > 0: the tool pose at the robot's rate (robot.csv).
  io::Trajectory trajectory;
};

// A workspace box "x=A:B,y=C:D,z=E:F" (metres, all three axes, A <= B), as the simulated
// log and the calibration plan take it. Throws InputError naming `flag` (a parameter
// reference, util/error.h, or any text).
struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
};
Box ParseBox(const std::string& text, const std::string& flag = Param("box"));

// A rotation by an angle uniform in [0, max_tilt_deg] about a uniform random axis, times `base`
// (the tool orientations of simulated logs and of sampled plan candidates).
Eigen::Quaterniond RandomTilt(std::mt19937_64& rng, double max_tilt_deg,
                              const Eigen::Quaterniond& base);

// Simulates a log from the true rig (every camera needs intrinsics and extrinsics).
SimulatedLog SimulateLog(const geometry::Rig& truth, const SimulateOptions& options);

// The tool poses of a board calibration recording, designed the way a user should record one
// (docs/method.md, "Recording a board"; the README's board cell gives the same advice). A
// covering design, not an optimisation, stated as rules:
//   1. Every pose is seen whole by every camera: each board point in front of the camera, on
//      the face it sees and inside its image less `image_margin_px`.
//   2. The board's centre covers the cameras' common field of view across and a range of
//      distances: pose k takes the k-th point (u_a, u_b, u_d, u_t, u_φ) of a five-dimensional
//      Kronecker sequence (the additive recurrence with the generalised golden ratio, whose
//      points spread evenly for every N), shifted by a random offset drawn from the seed. In the
//      view frame (C̄ the cameras' mean centre, z̄ their mean optical axis, x̄ their mean image
//      right axis made orthogonal to it, ȳ = z̄ × x̄), the centre is
//        C̄ + d (z̄ + s (a t_x x̄ + b t_y ȳ)),   a = 2 u_a − 1, b = 2 u_b − 1,
//      d = D (near + (far − near) u_d) with D the working distance (below), t_x, t_y the tangents
//      of the widest camera's half field of view, and s ∈ [0, 1] the largest that keeps rule 1
//      (bisection), so that a centre beyond the common field of view lands at its edge. With a
//      `reach` box (the robot's reach) the centre is moved to the nearest point of the box first.
//   3. The board faces the cameras (its z towards C̄ from its centre, its y up in the images,
//      against their mean image-down axis), then is tilted by max_tilt_deg · (1 + u_t) / 2
//      about the axis in its plane at the angle 2π u_φ from its x axis, then turned about its
//      normal by an angle uniform in ±spin_deg.
//   4. Where even s = 0 breaks rule 1 (the board too large for the view at that distance, or a
//      reach box outside the common view) the tilt is halved, up to three times; a pose still
//      not seen whole is kept at s = 0 (as near the view's axis as the reach allows) with its
//      first tilt, and counted in BoardPoses::partly_seen.
// The working distance D: distance_m when > 0, else the reach box's centre's distance along
// z̄, else that of the point nearest every camera's optical axis (least squares; the cameras
// must verge). Deterministic for the seed. Samples are stamped t = k · sample_period_s.
struct BoardPoseOptions {
  int poses = 20;
  double max_tilt_deg = 45.0;    // the largest tilt from facing the cameras
  double near = 0.6, far = 1.4;  // the board's distance range, fractions of the working distance
  double distance_m = 0;         // the working distance D (0: from the reach box or the rig)
  double image_margin_px = 20.0;
  double spin_deg = 0;           // in-plane turn about the board's normal, uniform in ±spin
  std::optional<Box> reach;      // the board's centre stays in this box of W (nullopt: free)
  double sample_period_s = 0.1;  // the t column
  uint64_t seed = 1;
  void Check() const;  // throws InputError naming the field
};
struct BoardPoses {
  SimulatedLog poses;                               // positions and orientations, no pixels
  std::vector<Eigen::Isometry3d> world_from_board;  // per sample
  int partly_seen = 0;  // poses where some board point is outside some camera's image
};
// The poses for `rig` (every camera needs intrinsics and extrinsics: the nominal rig a user
// plans with, or the truth of a simulation) and the board at `board_in_tool` on the tool.
BoardPoses DesignBoardPoses(const geometry::Rig& rig, const board::Board& board,
                            const Eigen::Isometry3d& board_in_tool,
                            const BoardPoseOptions& options);

// A calibration board on the tool at the tool poses of DesignBoardPoses (the recordings of
// calibrate --board and of reports/calibration.md's board comparison). Each board point and
// each corner of a square marker of side `marker_side_m` at the board's centre (the
// single-marker calibration the board replaces) is observed in every camera where it lies in
// front, inside the image and on the face the camera sees, at its true projection plus
// N(0, noise_px²) per coordinate. Deterministic for the seed.
struct BoardSimulationOptions {
  BoardPoseOptions design;  // poses, tilt, distances, seed
  double noise_px = 0.3;
  Eigen::Isometry3d board_in_tool = Eigen::Isometry3d::Identity();
  double marker_side_m = 0.04;
};
struct BoardRecording {
  io::MotionLog log;                                 // robot poses, no pixels
  std::vector<io::PointObservation> board_points;    // point = the board point's id
  std::vector<io::PointObservation> marker_corners;  // point = corner 0..3
  std::vector<Eigen::Vector3d> marker_corners_in_tool;
  std::vector<Eigen::Isometry3d> board_in_W;  // per pose: W_from_board
  int partly_seen = 0;                        // as BoardPoses
};
BoardRecording SimulateBoardOnTool(const geometry::Rig& truth, const board::Board& board,
                                   const BoardSimulationOptions& options);

// A nominal rig for tests: each camera's centre moved by `shift_m` and its orientation turned by
// `angle_deg`, both in uniformly random directions (deterministic for the seed).
geometry::Rig PerturbRigRandomly(const geometry::Rig& rig, double angle_deg, double shift_m,
                                 uint64_t seed);

// Rotation error (degrees) and centre error (metres) of one camera against the truth.
double RotationErrorDeg(const geometry::Camera& estimate, const geometry::Camera& truth);
double CentreError(const geometry::Camera& estimate, const geometry::Camera& truth);

}  // namespace vergence::calibration
