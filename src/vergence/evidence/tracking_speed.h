// The fastest motion the corner tracker follows (paper: 185 px/s at 18.5 Hz, about
// 17 cm/s perpendicular to the optical axis at 90 cm). The robot's disk moves at a
// constant speed along the camera's image x axis (perpendicular to its optical axis)
// through `through`, rendered at `rate_hz`; the tracker holds at a speed when it stays
// locked for `frames` frames and within 1 px of the true corner. Bisection on the speed.
// The prediction is the search window per frame: search_px × rate px/s, times depth / f
// in m/s.
#pragma once

#include <Eigen/Core>

#include "vergence/geometry/camera.h"
#include "vergence/imaging/render.h"
#include "vergence/imaging/tracker.h"
#include "vergence/sim/scene_layout.h"

namespace vergence::evidence {

struct TrackingSpeed {
  double max_m_s = 0, max_px_s = 0;              // measured
  double predicted_m_s = 0, predicted_px_s = 0;  // search window × rate
  double depth_m = 0;                            // of `through` along the optical axis
};

TrackingSpeed MaxTrackableSpeed(const geometry::Camera& camera, const sim::SceneLayout& layout,
                                const Eigen::Vector3d& through, const imaging::Imaging& imaging,
                                const imaging::TrackerOptions& tracker, double rate_hz,
                                int frames = 20);

}  // namespace vergence::evidence
