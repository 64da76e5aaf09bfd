// The parts of the servo loop (sim/servo_loop.h), each with one job; RunServo wires them
// together frame by frame:
//   FaultSchedule      what the injected faults do at a frame (and their reports);
//   MeasurementFront   the measured features: FastFront (exact projection + noise) or
//                      ImageMeasurementFront (rendered images + corner trackers);
//   SetPointSchedule   the task's set point y* along straight image lines, arrivals,
//                      dwell and legs, and the true 3-D point of the set point;
//   CommandQueue       commands in flight from the controller to the robot;
//   RunMetrics         convergence, settling, overshoot, station keeping, recovery.
// The control law itself is control::Controller.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/geometry/rig_parameter.h"
#include "vergence/geometry/stereo.h"
#include "vergence/sim/faults.h"
#include "vergence/sim/robot.h"
#include "vergence/sim/scene_layout.h"
#include "vergence/sim/servo_loop.h"
#include "vergence/util/extension.h"

namespace vergence::sim::internal {

using Vec4 = Eigen::Vector4d;

// Gaussian noise from a counter-based generator (splitmix64) and polar-method pairs: the
// loop draws several values per frame and std::normal_distribution dominated its cost.
class Noise {
 public:
  explicit Noise(uint64_t seed) : state_(seed) {}
  double Uniform();  // (0, 1)
  double Normal();

 private:
  uint64_t state_;
  double spare_ = 0;
  bool has_spare_ = false;
};

// Normalised measurement of X in view v (nullopt when not in front).
OptVec2 ProjectView(const geometry::View<double>& v, const Eigen::Vector3d& X);

// The target features as seen through two views: [feature][camera].
using TargetProjections = std::array<std::array<OptVec2, 2>, kTargetFeatures>;
TargetProjections ProjectTargets(const geometry::StereoViews<double>& views,
                                 const std::array<Eigen::Vector3d, kTargetFeatures>& points);

// The affine combination Σ w_j y_j of target features (rows[j][camera]) in both cameras.
// Features of zero weight may be missing; false when one of non-zero weight is.
bool Combine(const std::array<OptVec2, 2>* rows, const std::array<double, kTargetFeatures>& w,
             Vec4* y);

// What the faults do at one frame.
struct FaultFrame {
  bool dropped = false;                             // no measurement this frame
  std::array<bool, 2> hide_robot = {false, false};  // the robot's feature lost per camera
  double extra_latency = 0;                         // added to this frame's command delay
  bool rig_changed = false;                         // a move changed the true rig
};

class FaultSchedule {
 public:
  // Resolves each fault against the rig once (perturbations, camera names); a bad spec
  // fails here, before the run. Reports go to *reports (one per fault, in order).
  FaultSchedule(const std::vector<Fault>& faults, const geometry::Rig& truth,
                std::vector<FaultReport>* reports);
  // The faults acting at time t; due moves are applied to *truth.
  FaultFrame At(double t, Noise* rng, geometry::Rig* truth);
  // The distance to the set point at t (after the faults that started).
  void Track(double t, double dist, double tolerance);
  // Recovery: within tolerance at the end (and stayed) after each fault.
  void Finish(bool diverged, double final_dist, double end, double period, double tolerance);

 private:
  const std::vector<Fault>& faults_;
  std::vector<FaultReport>* reports_;
  std::vector<std::vector<geometry::RigParameter>> moves_;
  std::vector<int> lose_camera_;
  std::vector<bool> applied_;
  std::vector<double> last_violation_;
};

// The measured features of one frame, in normalised coordinates of the estimate.
class MeasurementFront {
 public:
  virtual ~MeasurementFront() = default;
  // The true rig changed (a move fault): recompute what depends on it.
  virtual void RigChanged(const geometry::Rig& truth) {}
  // `hide_robot[i]`: the robot's feature is missing in camera i. Adds losses to *losses.
  virtual Measurement Measure(const geometry::Rig& truth, const Eigen::Vector3d& r,
                              const std::array<bool, 2>& hide_robot, int64_t frame,
                              int* losses) = 0;
};

// Fast mode: exact projection through the true rig (with the controller's K̂⁻¹K) plus
// Gaussian pixel noise; a loss counts once, on the first frame without the feature.
class FastFront : public MeasurementFront {
 public:
  FastFront(const geometry::Rig& truth, const geometry::Rig& estimate,
            const std::array<Eigen::Vector3d, kTargetFeatures>& target_points, double noise_px,
            Noise* rng);
  void RigChanged(const geometry::Rig& truth) override;
  Measurement Measure(const geometry::Rig& truth, const Eigen::Vector3d& r,
                      const std::array<bool, 2>& hide_robot, int64_t frame, int* losses) override;

 private:
  const geometry::Rig& estimate_;
  std::array<Eigen::Vector3d, kTargetFeatures> target_points_;
  double noise_px_;
  Noise* rng_;
  geometry::StereoViews<double> views_;  // the true rig as the controller's pixels see it
  TargetProjections targets_;
  std::array<bool, 2> was_hidden_ = {false, false};
};

// The extension point of the library sim_images (image_front.cc: rendered images and corner
// trackers, with OpenCV), which links this module and so is not linked by it: plugins::Install
// fills it.
util::Extension& ImageFrontExtension();

// Image mode (sim/image_front.h): rendered images and corner trackers, from the library
// sim_images, resolved through ImageFrontExtension on first use. Throws InputError for bad imaging
// or tracker options.
std::unique_ptr<MeasurementFront> MakeImageFront(const ServoOptions& o,
                                                 const geometry::Rig& estimate,
                                                 const SceneLayout& layout);

// The true scene for bookkeeping: exact views of the true rig and the target features.
struct TrueScene {
  geometry::StereoViews<double> views;
  TargetProjections targets;
  void Update(const geometry::Rig& truth, const std::array<Eigen::Vector3d, kTargetFeatures>& pts);
};

// The task (sim/servo_loop.h Task): the set point of each frame.
class SetPointSchedule {
 public:
  SetPointSchedule(const Task& task, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                   const std::array<double, 2>& f_est_camera1);
  // Position along the current leg at t: 0 until the leg's start is known, then
  // v (t - leg_start) / L up to 1, measured frame or not.
  double Ramp(double t) const;
  // The controller's set point y* from this frame's measurement (false when a feature
  // it needs is missing); starts the leg's ramp when its ends are first known.
  bool ControllerSetPoint(double t, const Measurement& m, const std::optional<Vec4>& robot_y,
                          double* ramp, Vec4* y_star);
  // The true 3-D point of the set point (exact projections through the true rig),
  // recomputed only when the set point or the rig changed.
  Eigen::Vector3d TrueSetPoint(double ramp, const TrueScene& scene, int rig_version);
  // After the ramp, arrival (image error) and the dwell, the next leg. `r`: the robot now.
  void Advance(double t, bool measured, double image_error_px, const Eigen::Vector3d& r);

  bool final_leg() const { return final_leg_; }
  bool ramp_done() const { return ramp_done_ >= 0; }
  int legs_completed() const { return legs_completed_; }
  // Where the final approach started (overshoot is measured along it).
  const Eigen::Vector3d& approach_from() const { return approach_from_; }

 private:
  const Task& task_;
  Eigen::Vector3d start_, goal_;
  std::array<double, 2> f1_;  // camera 1's focal lengths (image speed in its pixels)
  size_t leg_target_ = 0;
  double leg_start_ = 0, leg_length_px_ = -1;
  bool leg_from_frozen_;
  std::optional<Vec4> from_y_;
  std::array<double, kTargetFeatures> from_w_;
  double ramp_done_;  // time the ramp ended (-1: not yet)
  bool final_leg_;
  double arrived_ = -1;  // when the controller saw the set point reached (this leg)
  int legs_completed_ = 0;
  Eigen::Vector3d approach_from_;
  std::pair<size_t, int> cache_key_ = {SIZE_MAX, -1};
  Eigen::Vector3d cached_ = Eigen::Vector3d::Zero();
};

// Commands on their way to the robot, sorted by arrival; stale ones are discarded.
class CommandQueue {
 public:
  // Commands that have arrived by t act from their arrival.
  void Deliver(double t, Robot* robot);
  void Push(int64_t seq, double arrival, const Eigen::Vector3d& u);

 private:
  struct Pending {
    int64_t seq;
    double arrival;
    Eigen::Vector3d u;
  };
  std::deque<Pending> pending_;
  int64_t last_applied_ = -1;
};

// Convergence, settling, overshoot and station keeping from the distance to the set point.
class RunMetrics {
 public:
  RunMetrics(int64_t frames, double tolerance);
  // Every frame: r - set point.
  void Record(double t, const Eigen::Vector3d& err);
  // A frame of the final approach (finite task, final set point's ramp done): settling and
  // overshoot along the line from `from` to the set point.
  void Approach(double t, const Eigen::Vector3d& err, const Eigen::Vector3d& set_point,
                const Eigen::Vector3d& from);
  // Fills the summary's verdicts (s->diverged and s->legs_completed must be set).
  void Finish(bool final_leg, int set_points, ServoSummary* s) const;
  double end() const { return times_.empty() ? 0 : times_.back(); }
  const std::vector<Eigen::Vector3d>& errors() const { return errors_; }

 private:
  double tolerance_;
  std::vector<Eigen::Vector3d> errors_;  // r - set point, every frame
  std::vector<double> times_;
  double final_ramp_end_ = -1;  // the last set point change of a finite task
  double settle_ = -1;
  double overshoot_ = 0;
  int reversals_ = 0;
  double along_sign_ = 0;  // sign of the last along-track error beyond the band (0: none yet)
};

}  // namespace vergence::sim::internal
