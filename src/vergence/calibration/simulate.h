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

// A calibration board on the tool, seen at `poses` tool poses (the recordings of
// calibrate --board and of reports/calibration.md's board comparison). Per pose: the board's
// centre uniform in the box centre ± (depth_half_m, box_half_m, box_half_m) of W (depth along
// W x, toward the cameras), the board facing +x of W (its z to +x, its y to +z, upright) turned
// by RandomTilt(max_tilt_deg); the tool position that puts it there through board_in_tool
// (p_in_tool = board_in_tool · p_in_board). Each board point and each corner of a square
// marker of side `marker_side_m` at the board's centre (the single-marker calibration the
// board replaces) is observed in every camera where it lies in front, inside the image and on
// the face the camera sees, at its true projection plus N(0, noise_px²) per coordinate.
// Deterministic for the seed.
struct BoardSimulationOptions {
  int poses = 20;
  double noise_px = 0.3;
  double max_tilt_deg = 45.0;
  double box_half_m = 0.25;
  double depth_half_m = 0.15;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // of the box, in W (m)
  Eigen::Isometry3d board_in_tool = Eigen::Isometry3d::Identity();
  double marker_side_m = 0.04;
  uint64_t seed = 1;
};
struct BoardRecording {
  io::MotionLog log;                                 // robot poses, no pixels
  std::vector<io::PointObservation> board_points;    // point = the board point's id
  std::vector<io::PointObservation> marker_corners;  // point = corner 0..3
  std::vector<Eigen::Vector3d> marker_corners_in_tool;
  std::vector<Eigen::Isometry3d> board_in_W;  // per pose: W_from_board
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
