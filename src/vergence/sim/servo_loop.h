// The servo loop in "fast mode" (no images): exact projection through the true rig plus
// pixel noise, the controller of eq. (10) with its own (estimated) calibration, and an
// ideal Cartesian robot that integrates the commanded velocity. The clock is exact: the
// loop runs every T = 1 / rate seconds and a command computed at sample n reaches the
// robot `latency_s` later (d T + f T, 0 <= f < 1) and acts until the next one arrives. For
// a whole number of samples (f = 0) and small errors the image error follows
// e[n+1] = e[n] - T k M e[n-d], the sampled model of stability/discrete.h.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "vergence/control/reduction.h"
#include "vergence/geometry/rig.h"

namespace vergence::sim {

struct ServoOptions {
  double rate_hz = 18.5;        // vision + control loop
  double latency_s = 1 / 18.5;  // image to robot (one sample at 18.5 Hz)
  double gain = 1.0;            // k (1/s)
  double duration_s = 10.0;
  double noise_px = 0.0;         // pixel noise (sigma per coordinate)
  double pixel_focal = 961.5;    // converts pixel noise to normalised coordinates
  double max_speed_m_s = 1.0;    // robot velocity limit
  double converge_tol_m = 1e-4;  // "converged": within this of the goal until the end
  double diverge_m = 1.0;        // "diverged": farther than this from the goal
  control::Projection projection = control::Projection::kDrop4;
  uint64_t seed = 1;
  void Check() const;  // throws InputError
};

struct ServoSample {
  double t = 0;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();      // true robot point
  Eigen::Vector3d r_hat = Eigen::Vector3d::Zero();  // the controller's triangulated point
  Eigen::Vector3d command = Eigen::Vector3d::Zero();
  double image_error = 0;  // |e| in normalised units
};

struct ServoSummary {
  bool converged = false;
  bool diverged = false;
  bool oscillating = false;  // the error towards the goal changed sign repeatedly
  double final_position_error_m = 0;
  double settling_time_s = 0;  // first time after which the error stays below tolerance
  double overshoot_m = 0;      // largest excursion past the goal along the start-goal line
  double max_speed_m_s = 0;
  int lost_samples = 0;  // samples where the point was not seen or M undefined
  std::vector<ServoSample> trajectory;
};

// Servos the robot point from `start` to `goal` (both in W). `truth` makes the images,
// `estimate` is the controller's calibration (two posed cameras each).
ServoSummary RunServo(const geometry::Rig& truth, const geometry::Rig& estimate,
                      const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                      const ServoOptions& options);

}  // namespace vergence::sim
