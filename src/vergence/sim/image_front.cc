#include "vergence/sim/image_front.h"

#include <algorithm>
#include <vector>

#include "vergence/geometry/camera.h"
#include "vergence/util/error.h"

namespace vergence::sim {

uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

ImageFront::ImageFront(const std::array<imaging::Imaging, 2>& imaging,
                       const imaging::TrackerOptions& to, double reacquire_px, uint64_t seed,
                       const geometry::Rig& estimate)
    : imaging_(imaging), to_(to), reacquire_px_(reacquire_px), seed_(seed), est_(estimate) {
  Require(reacquire_px > 0, "the reacquisition window must be > 0 px");
  for (auto& row : trackers_) {
    for (auto& t : row) t = imaging::CornerTracker(to);
  }
}

namespace {
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

Measurement ImageFront::Measure(const geometry::Rig& truth, const SceneLayout& layout,
                                const Eigen::Vector3d& r, const std::array<bool, 2>& hide_robot,
                                uint64_t frame, int* losses) {
  Measurement m;
  for (int i = 0; i < 2; ++i) {
    imaging::Scene scene;
    scene.disks.push_back(layout.target);
    if (!hide_robot[i]) scene.disks.push_back(layout.RobotDisk(r));
    const geometry::Camera& cam = truth.cameras[i];
    const imaging::Frame img(cam, scene, imaging_[i], Mix(seed_ ^ Mix(2 * frame + i)));
    std::array<imaging::CornerTracker*, kFeatures> tr;
    std::array<Eigen::Vector2d, kFeatures> last;
    std::array<bool, kFeatures> ok{};
    std::vector<double> dx, dy;
    for (int j = 0; j < kFeatures; ++j) {
      tr[j] = &trackers_[j][i];
      if (!started_) {
        const auto c = imaging::ProjectCorner(cam, layout.FeatureDisk(j, r), kFeatureCorner[j]);
        Require(c.has_value(), "image mode: a feature is behind a camera at the start");
        tr[j]->Init(*c);
      }
      last[j] = tr[j]->corner().uv;
      if (!tr[j]->lost()) {
        ok[j] = tr[j]->Update(img);
        if (!ok[j]) ++*losses;
      }
    }
    // 1. Acquire lost corners in a window around their last positions.
    std::array<std::optional<imaging::Corner>, kFeatures> found;
    for (int j = 0; j < kFeatures; ++j) {
      if (ok[j] || !tr[j]->lost()) continue;
      const int half = static_cast<int>(reacquire_px_);
      const cv::Rect window(static_cast<int>(last[j].x()) - half,
                            static_cast<int>(last[j].y()) - half, 2 * half, 2 * half);
      found[j] = imaging::AcquireCorner(img, window, tr[j]->corner(), to_);
    }
    // 2. The frame's image shift from the target corners found (they are fixed in W, so
    //    they move together when the camera moves); reject target corners that disagree.
    for (int j = 1; j < kFeatures; ++j) {
      const Eigen::Vector2d now = ok[j] ? tr[j]->corner().uv : found[j] ? found[j]->uv : last[j];
      if (ok[j] || found[j]) {
        dx.push_back(now.x() - last[j].x());
        dy.push_back(now.y() - last[j].y());
      }
    }
    const bool have_shift = dx.size() >= 2;
    const Eigen::Vector2d shift =
        have_shift ? Eigen::Vector2d(Median(dx), Median(dy)) : Eigen::Vector2d::Zero();
    for (int j = 0; j < kFeatures; ++j) {
      if (found[j] && have_shift && j > 0 &&
          ((found[j]->uv - last[j]) - shift).norm() > 2.0 * to_.search_px) {
        found[j].reset();
      }
      if (found[j]) {
        tr[j]->Init(*found[j]);
        ok[j] = true;
      }
    }
    // 3. Still lost: measure at the last position moved by the frame's shift.
    for (int j = 0; j < kFeatures; ++j) {
      if (ok[j] || !have_shift) continue;
      imaging::Corner predicted = tr[j]->corner();
      predicted.uv = last[j] + shift;
      const auto c = imaging::MeasureCorner(img, predicted, to_);
      if (c) {
        tr[j]->Init(*c);
        ok[j] = tr[j]->Update(img);  // refine from the measured position
      }
    }
    for (int j = 0; j < kFeatures; ++j) {
      if (ok[j]) m[j][i] = geometry::PixelToNormalized(est_.cameras[i], tr[j]->corner().uv);
    }
  }
  started_ = true;
  return m;
}

}  // namespace vergence::sim
