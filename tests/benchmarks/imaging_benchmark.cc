// Speed of image-mode measurement (imaging/render.h, imaging/tracker.h): one servo iteration
// renders both 640x480 cameras of the paper rig and tracks 4 disk corners in each (2 per disk,
// two disks; the robot's disk moves ~0.5 px per frame). Target: well under 1 ms, so that the
// image-mode servo loop reaches >= 500 iterations/s per core with two cameras.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "testing/rigs.h"
#include "vergence/imaging/render.h"
#include "vergence/imaging/tracker.h"

namespace {

using namespace vergence;

imaging::Disk FacingDisk(const Eigen::Vector3d& centre) {
  imaging::Disk d;
  d.corner0 = centre - 0.5 * (d.edge_u + d.edge_v);
  return d;
}

const geometry::Rig& Rig() {
  static const geometry::Rig rig = testing::PaperRig();
  return rig;
}

// Goal disk fixed below the origin; robot disk on a 10 mm circle above it.
imaging::Scene SceneAt(int64_t k) {
  const double a = 0.05 * static_cast<double>(k);
  imaging::Scene s;
  s.disks.push_back(FacingDisk(Eigen::Vector3d(0, 0.01 * std::cos(a), 0.03 + 0.01 * std::sin(a))));
  s.disks.push_back(FacingDisk(Eigen::Vector3d(0, 0, -0.09)));
  return s;
}

constexpr int kCornersPerDisk[] = {0, 2};

void BM_RenderAndTrack4CornersIn2Cameras(benchmark::State& state) {
  const imaging::Imaging im;
  std::vector<imaging::CornerTracker> trackers;
  const imaging::Scene s0 = SceneAt(0);
  for (const geometry::Camera& cam : Rig().cameras) {
    for (const imaging::Disk& d : s0.disks) {
      for (int i : kCornersPerDisk) {
        trackers.emplace_back();
        trackers.back().Init(*imaging::ProjectCorner(cam, d, i));
      }
    }
  }
  int64_t k = 0, lost = 0;
  for (auto _ : state) {
    const imaging::Scene scene = SceneAt(++k);
    size_t t = 0;
    for (const geometry::Camera& cam : Rig().cameras) {
      const imaging::Frame frame(cam, scene, im, static_cast<uint64_t>(k));
      for (const imaging::Disk& d : scene.disks) {
        for (int i : kCornersPerDisk) {
          if (!trackers[t].Update(frame)) {
            ++lost;
            trackers[t].Init(*imaging::ProjectCorner(cam, d, i));
          }
          benchmark::DoNotOptimize(trackers[t].corner().uv);
          ++t;
        }
      }
    }
  }
  state.counters["iterations_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["lost"] = static_cast<double>(lost);
}

// Rendering alone: the regions the trackers read, without tracking.
void BM_RenderTrackerRegions(benchmark::State& state) {
  const imaging::Imaging im;
  const imaging::TrackerOptions o;
  int64_t k = 0;
  for (auto _ : state) {
    const imaging::Scene scene = SceneAt(++k);
    for (const geometry::Camera& cam : Rig().cameras) {
      const imaging::Frame frame(cam, scene, im, static_cast<uint64_t>(k));
      for (const imaging::Disk& d : scene.disks) {
        for (int i : kCornersPerDisk) {
          const cv::Mat m =
              frame.Region(imaging::MeasurementWindow(*imaging::ProjectCorner(cam, d, i), o));
          benchmark::DoNotOptimize(m.data);
        }
      }
    }
  }
  state.counters["iterations_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_FullImage640x480(benchmark::State& state) {
  const imaging::Imaging im;
  const imaging::Scene scene = SceneAt(0);
  for (auto _ : state) {
    const cv::Mat m = imaging::Frame(Rig().cameras[0], scene, im, 1).Full();
    benchmark::DoNotOptimize(m.data);
  }
}

void BM_AcquireCorner80x80(benchmark::State& state) {
  const imaging::Scene scene = SceneAt(0);
  const geometry::Camera& cam = Rig().cameras[0];
  const imaging::Frame frame(cam, scene, imaging::Imaging{}, 1);
  const imaging::Corner c = *imaging::ProjectCorner(cam, scene.disks[0], 0);
  const cv::Rect window(static_cast<int>(c.uv.x()) - 40, static_cast<int>(c.uv.y()) - 40, 80, 80);
  int64_t found = 0;
  for (auto _ : state) found += imaging::AcquireCorner(frame, window, c, {}).has_value();
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}

BENCHMARK(BM_RenderAndTrack4CornersIn2Cameras)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RenderTrackerRegions)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullImage640x480)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AcquireCorner80x80)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
