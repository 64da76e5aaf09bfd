#include "vergence/sim/image_front.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "vergence/geometry/camera.h"
#include "vergence/util/error.h"
#include "vergence/util/hash.h"
#include "vergence/util/statistics.h"

namespace vergence::sim {

ImageFront::ImageFront(const std::array<imaging::Imaging, 2>& imaging,
                       const imaging::TrackerOptions& to, double reacquire_px, uint64_t seed,
                       const geometry::Rig& estimate)
    : imaging_(imaging), to_(to), reacquire_px_(reacquire_px), seed_(seed), est_(estimate) {
  Require(std::isfinite(reacquire_px) && reacquire_px >= 1 && reacquire_px <= 1e4,
          "the reacquisition window must be in 1..10000 px");
  for (auto& row : trackers_) {
    for (auto& t : row) t = imaging::CornerTracker(to);
  }
}

double ImageFront::EpipolarDistancePx(int i, const Eigen::Vector2d& uv_i,
                                      const Eigen::Vector2d& uv_other) const {
  // The epipolar line of the other camera's point in camera i, with the estimated rig.
  const geometry::Camera& ci = est_.cameras[i];
  const geometry::Camera& co = est_.cameras[1 - i];
  const Eigen::Vector2d xo = geometry::PixelToNormalized(co, uv_other);
  const Eigen::Vector3d ray = co.R.transpose() * Eigen::Vector3d(xo.x(), xo.y(), 1);
  const Eigen::Vector3d line = ci.R * (co.c - ci.c).cross(ray);  // plane normal, camera i
  const Eigen::Vector2d xi = geometry::PixelToNormalized(ci, uv_i);
  const double den = std::hypot(line.x(), line.y());
  if (!(den > 0)) return 0;
  return std::abs(line.dot(Eigen::Vector3d(xi.x(), xi.y(), 1))) / den * ci.K(0, 0);
}

Measurement ImageFront::Measure(const geometry::Rig& truth, const SceneLayout& layout,
                                const Eigen::Vector3d& r, const std::array<bool, 2>& hide_robot,
                                uint64_t frame, int* losses) {
  std::vector<imaging::Frame> frames;
  std::array<std::array<Eigen::Vector2d, 2>, kFeatures> last;
  std::array<std::array<bool, 2>, kFeatures> ok{};
  std::array<std::array<std::optional<imaging::Corner>, 2>, kFeatures> found;
  std::array<Eigen::Vector2d, 2> shift;
  std::array<bool, 2> have_shift{};
  // 1. Track, and look for lost corners near their last positions.
  for (int i = 0; i < 2; ++i) {
    imaging::Scene scene;
    scene.disks.push_back(layout.target);
    if (!hide_robot[i]) scene.disks.push_back(layout.RobotDisk(r));
    const geometry::Camera& cam = truth.cameras[i];
    frames.emplace_back(cam, scene, imaging_[i], SplitMix64(seed_ ^ SplitMix64(2 * frame + i)));
    const imaging::Frame& img = frames.back();
    for (int j = 0; j < kFeatures; ++j) {
      imaging::CornerTracker& tr = trackers_[j][i];
      if (!started_) {
        const auto c = imaging::ProjectCorner(cam, layout.FeatureDisk(j, r), kFeatureCorner[j]);
        Require(c.has_value(), "image mode: a feature is behind a camera at the start");
        tr.Init(*c);
      }
      last[j][i] = tr.corner().uv;
      if (!tr.lost()) {
        ok[j][i] = tr.Update(img);
        if (!ok[j][i]) ++*losses;
      }
      if (!ok[j][i]) {
        const int half = static_cast<int>(reacquire_px_);
        const cv::Rect window(static_cast<int>(last[j][i].x()) - half,
                              static_cast<int>(last[j][i].y()) - half, 2 * half, 2 * half);
        found[j][i] = imaging::AcquireCorner(img, window, tr.corner(), to_);
      }
    }
    // 2. The frame's image shift from the target corners (fixed in W: they move together
    //    when the camera moves); target corners acquired against it are rejected.
    std::vector<double> dx, dy;
    for (int j = 1; j < kFeatures; ++j) {
      if (!ok[j][i] && !found[j][i]) continue;
      const Eigen::Vector2d now = ok[j][i] ? trackers_[j][i].corner().uv : found[j][i]->uv;
      dx.push_back(now.x() - last[j][i].x());
      dy.push_back(now.y() - last[j][i].y());
    }
    have_shift[i] = dx.size() >= 2;
    shift[i] = have_shift[i] ? Eigen::Vector2d(util::Median(dx), util::Median(dy))
                             : Eigen::Vector2d::Zero();
    for (int j = 1; j < kFeatures; ++j) {
      if (found[j][i] && have_shift[i] &&
          ((found[j][i]->uv - last[j][i]) - shift[i]).norm() > 2.0 * to_.search_px) {
        found[j][i].reset();
      }
    }
  }
  // 3. Still lost: measure at the last position moved by the frame's shift.
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < kFeatures; ++j) {
      if (ok[j][i] || found[j][i] || !have_shift[i]) continue;
      imaging::Corner predicted = trackers_[j][i].corner();
      predicted.uv = last[j][i] + shift[i];
      found[j][i] = imaging::MeasureCorner(frames[i], predicted, to_);
    }
  }
  // 4. Stereo consistency: a reacquired corner must lie near the epipolar line of the same
  //    feature in the other camera (another disk corner with the same edge directions
  //    does not).
  for (int j = 0; j < kFeatures; ++j) {
    for (int i = 0; i < 2; ++i) {
      if (!found[j][i]) continue;
      const int o = 1 - i;
      const bool other_known = ok[j][o] || found[j][o];
      if (!other_known) continue;
      const Eigen::Vector2d other = ok[j][o] ? trackers_[j][o].corner().uv : found[j][o]->uv;
      if (EpipolarDistancePx(i, found[j][i]->uv, other) > 2.0 * to_.search_px) {
        found[j][i].reset();
      }
    }
  }
  Measurement m;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < kFeatures; ++j) {
      imaging::CornerTracker& tr = trackers_[j][i];
      if (found[j][i]) {
        tr.Init(*found[j][i]);
        ok[j][i] = tr.Update(frames[i]);  // refine from the acquired position
      }
      if (ok[j][i]) m[j][i] = geometry::PixelToNormalized(est_.cameras[i], tr.corner().uv);
    }
  }
  started_ = true;
  return m;
}

namespace internal {

ImageMeasurementFront::ImageMeasurementFront(const ServoOptions& o, const geometry::Rig& estimate,
                                             const SceneLayout& layout)
    : images_(o.imaging, o.tracker, o.reacquire_px, o.seed, estimate), layout_(layout) {}

Measurement ImageMeasurementFront::Measure(const geometry::Rig& truth, const Eigen::Vector3d& r,
                                           const std::array<bool, 2>& hide_robot, int64_t frame,
                                           int* losses) {
  return images_.Measure(truth, layout_, r, hide_robot, static_cast<uint64_t>(frame), losses);
}

}  // namespace internal

}  // namespace vergence::sim

// The entry the servo loop loads (sim/servo_parts.h MakeImageFront).
extern "C" std::unique_ptr<vergence::sim::internal::MeasurementFront> vergence_make_image_front(
    const vergence::sim::ServoOptions& o, const vergence::geometry::Rig& estimate,
    const vergence::sim::SceneLayout& layout) {
  return std::make_unique<vergence::sim::internal::ImageMeasurementFront>(o, estimate, layout);
}
