#include "vergence/evidence/tracking_speed.h"

#include <cmath>

#include "vergence/util/error.h"

namespace vergence::evidence {

TrackingSpeed MaxTrackableSpeed(const geometry::Camera& cam, const sim::SceneLayout& layout,
                                const Eigen::Vector3d& through, const imaging::Imaging& im,
                                const imaging::TrackerOptions& to, double rate_hz, int frames) {
  Require(rate_hz > 0 && frames >= 2, "tracking speed: rate must be > 0 and frames >= 2");
  im.Check();
  to.Check();
  const Eigen::Vector3d dir = cam.R.row(0).transpose();  // image +x, perpendicular to the axis
  TrackingSpeed out;
  out.depth_m = cam.PointInCam(through).z();
  Require(out.depth_m > 0, "tracking speed: the point is behind the camera");
  const double T = 1 / rate_hz;
  auto holds = [&](double v, double* px_per_frame) {
    imaging::CornerTracker tracker(to);
    double moved = 0;
    Eigen::Vector2d last;
    for (int n = 0; n <= frames; ++n) {
      const Eigen::Vector3d r = through + v * (n - frames / 2) * T * dir;
      imaging::Scene scene;
      scene.disks.push_back(layout.RobotDisk(r));
      const imaging::Frame frame(cam, scene, im, 1000003ULL * n + 17);
      const auto truth = imaging::ProjectCorner(cam, scene.disks[0], 0);
      if (!truth) return false;
      if (n == 0) {
        tracker.Init(*truth);
      } else {
        moved += (truth->uv - last).norm();
      }
      last = truth->uv;
      if (!tracker.Update(frame)) return false;
      if ((tracker.corner().uv - truth->uv).norm() > 1.0) return false;
    }
    *px_per_frame = moved / frames;
    return true;
  };
  double lo = 0, hi = 1.0, px = 0;
  Require(holds(0, &px), "tracking speed: the tracker does not hold a still corner");
  while (holds(hi, &px) && hi < 100) hi *= 2;
  Require(!holds(hi, &px), "tracking speed: the tracker still holds at " + std::to_string(hi) +
                               " m/s (no limit found)");
  for (int it = 0; it < 25; ++it) {
    const double mid = 0.5 * (lo + hi);
    (holds(mid, &px) ? lo : hi) = mid;
  }
  holds(lo, &px);
  out.max_m_s = lo;
  out.max_px_s = px * rate_hz;
  out.predicted_px_s = to.search_px * rate_hz;
  out.predicted_m_s = out.predicted_px_s * out.depth_m / cam.K(0, 0);
  return out;
}

}  // namespace vergence::evidence
