// The servo loop on a simulated stereo rig (paper section 5, and what a real rig adds).
//
// Scene: the target is a 3.5-inch floppy disk facing the cameras whose corner A is the
// goal; the robot holds a second disk whose corner is the robot point r. The disks sit
// diagonally, so the two corners meet without the disks overlapping (imaging/scene.h).
// Tracked features: the robot corner and the target corners A, B (along the target's
// top edge) and D (along its side edge), in both cameras.
//
// Each frame (every T = 1 / rate s, exact clock, no wall-clock sleeps):
//   measure    fast mode: exact projection through the true rig (the controller's
//              K̂⁻¹K included, geometry/stereo.h) plus Gaussian pixel noise; image mode:
//              both cameras render 8-bit images (imaging/render.h) and corner trackers
//              (imaging/tracker.h) follow every feature, reacquiring lost ones;
//   set point  y* = Σ w_j y_j, an affine combination of the target features (the paper's
//              y*(s) = y1 + s (y2 - y1)); a task is a list of such set points visited
//              along straight image lines at a given image speed;
//   control    eq. (10): u = -Ĵ⁻¹(k1 e + k2 z), z the sampled integral of e, with any
//              reduction Π (drop1..4, position, full); Ĵ at the robot point r̂ from
//              triangulation with the controller's calibration (eq. 16) or from the
//              observer of eq. (17), dr̂/dt = u - k3 Aᵀ(A r̂ - b);
//   deliver    the command reaches the robot latency (+ jitter) s after its image and
//              acts when it arrives (stale commands are discarded); no measurement means
//              a stop command;
//   robot      sim/robot.h (ideal, or the inner servo with limits).
// For the ideal robot, P control, a whole number d of samples of latency and small
// errors, the image error follows e[n+1] = e[n] - T k M e[n-d] (stability/discrete.h).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/control/controller.h"
#include "vergence/control/reduction.h"
#include "vergence/geometry/rig.h"
#include "vergence/imaging/options.h"
#include "vergence/sim/faults.h"
#include "vergence/sim/robot.h"
#include "vergence/sim/scene_layout.h"

namespace vergence::sim {

struct SetPoint {
  std::array<double, kTargetFeatures> w = {1, 0, 0};  // weights on A, B, D (sum 1)
  std::string label;
};

// A task: set points visited in order; each leg moves the set point along the straight
// image line from the previous one at `image_speed_px_s` (0: jumps); once the controller's
// image error is below `arrive_px` it holds the set point for `dwell_s`, then the next leg
// starts. The first set point is reached from wherever the robot starts (the set point
// starts at the robot's own image position when image_speed_px_s > 0). `repeat` cycles
// through the list (after the first) until the run ends.
struct Task {
  std::vector<SetPoint> set_points = {SetPoint{}};
  double image_speed_px_s = 0;
  double dwell_s = 0;
  double arrive_px = 1.0;
  bool repeat = false;
};

// The paper's square task (touch corner A, rise `side_m`, cross away from the target,
// descend, then the same in reverse, repeated), as set points in the target's plane.
Task SquareTask(double side_m = 0.04445, double image_speed_px_s = 20, double dwell_s = 0.5);

enum class Mode { kFast, kImages };

struct ServoOptions {
  Mode mode = Mode::kFast;
  // Timing
  double rate_hz = 18.5;     // vision + control
  double latency_s = 0.063;  // image to robot: computing 54 ms + transmitting 5 ms + 4 ms
  double jitter_s = 0;       // each command arrives up to this much later (uniform)
  double duration_s = 10.0;
  // Controller
  control::Reduction projection = control::Reduction::kDrop4;
  double gain = 1.0;           // k1 (1/s)
  double integral_gain = 0.0;  // k2 (1/s²)
  bool observer = false;       // eq. (17) instead of triangulating every frame
  double observer_gain = 5.0;  // k3
  Task task;
  // Robot and measurements
  RobotOptions robot;
  double noise_px = 0.0;                    // fast mode: pixel noise (sigma per coordinate)
  std::array<imaging::Imaging, 2> imaging;  // image mode, per camera
  imaging::TrackerOptions tracker;
  double reacquire_px = 100;  // image mode: half-size of the window searched for a lost corner
  std::vector<Fault> faults;
  // Verdicts
  double converge_tol_m = 1e-3;  // converged: within this of the set point until the end
  double diverge_m = 1.0;        // diverged: farther than this from the set point
  bool record = true;            // keep the trajectory (off for sweeps)
  bool progress = false;         // a progress line over the frames on a terminal
  uint64_t seed = 1;
  void Check() const;  // throws InputError
  // The controller's part of these options (control/controller.h).
  control::ControllerOptions Controller() const;
};

struct ServoSample {
  double t = 0;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();                // true robot point
  Eigen::Vector3d r_hat = Eigen::Vector3d::Constant(NAN);     // the controller's robot point
  Eigen::Vector3d set_point = Eigen::Vector3d::Zero();        // true 3D point of the set point
  Eigen::Vector4d error_px = Eigen::Vector4d::Constant(NAN);  // y - y* (estimate's pixels)
  Eigen::Vector3d command = Eigen::Vector3d::Zero();          // issued at this frame
  bool measured = false;                                      // a command was computed
  // The measured robot point in normalised coordinates of the estimate (NaN if missing).
  Eigen::Vector4d y = Eigen::Vector4d::Constant(NAN);
};

struct FaultReport {
  Fault fault;
  int frames_affected = 0;       // dropped / without the feature / delayed
  double max_error_m = 0;        // largest distance to the set point from the fault on
  bool recovered = false;        // back within tolerance (and stayed) before the end
  double recovery_time_s = NAN;  // from the fault (its end, for a window) to recovery
};

struct ServoSummary {
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  // the target corner A
  // Finite task: the last set point reached and held within tolerance to the end.
  // Repeating task: one full round of legs completed.
  bool converged = false;
  int legs_completed = 0;
  bool diverged = false;
  bool oscillating = false;  // persistent oscillation on the final leg (finite tasks)
  double final_position_error_m = 0;
  Eigen::Vector3d final_error_m = Eigen::Vector3d::Zero();  // r - set point at the end
  double final_image_error_px = NAN;  // |Π(y - y*)| at the last measured frame
  double settling_time_s = NAN;       // after the last set point change
  double overshoot_m = 0;             // past the final set point along the approach line
  // Sign changes of the along-track error beyond 2 % of the final approach's length: 1 is
  // one overshoot that comes back, 2 or more is gyration about the set point.
  int reversals = 0;
  double max_speed_m_s = 0;
  int track_losses = 0;  // image mode: tracker losses; fast mode: lost measurements
  int lost_frames = 0;   // frames without a command
  Eigen::Vector3d station_rms_m = Eigen::Vector3d::Constant(NAN);  // error after settling
  std::vector<FaultReport> faults;
  std::vector<ServoSample> trajectory;  // when ServoOptions::record
  int64_t steps = 0;                    // frames processed
};

// Servos the robot point from `start` to the task's set points around the target corner
// A at `goal` (both in W). `truth` makes the images, `estimate` is the controller's
// calibration (two posed cameras each).
ServoSummary RunServo(const geometry::Rig& truth, const geometry::Rig& estimate,
                      const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                      const ServoOptions& options);

// Persistent oscillation in a sampled 3D error signal: over the last 40 % of the samples
// the error about its mean, along its principal direction, has an RMS amplitude above
// `floor_m`, does not decay (second half at least half the first) and is narrow-band
// (one DFT peak, at least two periods in the window, holds half the power). Decaying
// ringing and broadband noise do not count.
bool PersistentOscillation(const std::vector<Eigen::Vector3d>& error, double floor_m);

}  // namespace vergence::sim
