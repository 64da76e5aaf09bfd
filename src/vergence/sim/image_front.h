// Image mode of the servo loop: each frame both cameras render the scene (imaging/
// render.h) and a corner tracker per feature and camera follows it (imaging/tracker.h).
//
// Reacquisition of lost corners, per camera and frame:
//   1. AcquireCorner in a window of ± reacquire_px around the last position;
//   2. the image shift of this frame is the median displacement of the target corners
//      found (tracked or acquired: they are fixed in W and move together when the camera
//      moves); an acquired target corner that disagrees with it by more than
//      2 × search_px is rejected (it is another disk corner with the same edge
//      directions); the robot's corner moves on its own and is not judged by it;
//   3. a corner still lost is measured at its last position plus that shift (the
//      touching corners at the goal merge in a threshold, but their edges do not);
//   4. a reacquired corner must lie within 2 × search_px of the epipolar line (estimated
//      calibration) of the same feature in the other camera, when that one is known.
// Trackers start at the exact projections of the features (the operator's selection).
//
// Built into the library sim_images (with imaging: OpenCV), which the servo loop loads the
// first time a run uses image mode (MakeImageFront, servo_parts.h): fast-mode runs, maps and
// validation never load OpenCV.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "vergence/geometry/rig.h"
#include "vergence/imaging/render.h"
#include "vergence/imaging/tracker.h"
#include "vergence/sim/scene_layout.h"
#include "vergence/sim/servo_parts.h"

namespace vergence::sim {

class ImageFront {
 public:
  ImageFront(const std::array<imaging::Imaging, 2>& imaging, const imaging::TrackerOptions& to,
             double reacquire_px, uint64_t seed, const geometry::Rig& estimate);

  // Renders and tracks one frame; returns the features in normalised coordinates of the
  // estimate (undistorted with its model). `hide_robot[i]`: the robot's disk is not in
  // camera i's image. Adds the tracks lost this frame to *losses.
  Measurement Measure(const geometry::Rig& truth, const SceneLayout& layout,
                      const Eigen::Vector3d& r, const std::array<bool, 2>& hide_robot,
                      uint64_t frame, int* losses);

 private:
  // Pixel distance of uv_i (camera i) from the epipolar line of uv_other (the other
  // camera), with the controller's calibration.
  double EpipolarDistancePx(int i, const Eigen::Vector2d& uv_i,
                            const Eigen::Vector2d& uv_other) const;

  std::array<imaging::Imaging, 2> imaging_;
  imaging::TrackerOptions to_;
  double reacquire_px_;
  uint64_t seed_;
  const geometry::Rig& est_;
  std::array<std::array<imaging::CornerTracker, 2>, kFeatures> trackers_;
  bool started_ = false;
};

namespace internal {

// The servo loop's front for image mode (MakeImageFront).
class ImageMeasurementFront : public MeasurementFront {
 public:
  ImageMeasurementFront(const ServoOptions& o, const geometry::Rig& estimate,
                        const SceneLayout& layout);
  Measurement Measure(const geometry::Rig& truth, const Eigen::Vector3d& r,
                      const std::array<bool, 2>& hide_robot, int64_t frame, int* losses) override;

 private:
  ImageFront images_;
  const SceneLayout& layout_;
};

}  // namespace internal

}  // namespace vergence::sim
