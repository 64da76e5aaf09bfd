// Board detection throughput on one core: 1280 x 720 images of a 7 x 5 ChArUco board (35 mm
// squares, 26 mm 4X4_50 markers) warped into the camera at a few poses, whole and in part.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "vergence/board/draw.h"
#include "vergence/calibration/board_detect.h"

namespace {

using namespace vergence;

std::vector<imaging::Image> Views(const board::Board& b) {
  imaging::Image page = board::BoardImage(b, 90);
  const cv::Mat src(page.height, page.width, CV_8UC1, page.pixels.data());
  std::vector<imaging::Image> views;
  for (const auto& [cx, angle, scale, tilt] :
       std::vector<std::array<double, 4>>{{640, 5, 0.8, 1e-4},
                                          {600, -20, 0.6, -2e-4},
                                          {700, 160, 0.9, 0},
                                          {1100, 10, 1.0, 1e-4}}) {
    const double a = angle * M_PI / 180;
    const cv::Mat H =
        (cv::Mat_<double>(3, 3) << 1, 0, cx, 0, 1, 360, 0, 0, 1) *
        (cv::Mat_<double>(3, 3) << 1, 0, 0, 0, 1, 0, tilt, 0, 1) *
        (cv::Mat_<double>(3, 3) << scale * std::cos(a), -scale * std::sin(a), 0,
         scale * std::sin(a), scale * std::cos(a), 0, 0, 0, 1) *
        (cv::Mat_<double>(3, 3) << 1, 0, -page.width / 2.0, 0, 1, -page.height / 2.0, 0, 0, 1);
    cv::Mat dst;
    cv::warpPerspective(src, dst, H, cv::Size(1280, 720), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                        cv::Scalar(128));
    views.push_back({1280, 720, 1, std::vector<uint8_t>(dst.data, dst.data + dst.total())});
  }
  return views;
}

void BM_DetectCharuco1280x720(benchmark::State& state) {
  cv::setNumThreads(1);  // one core
  board::BoardOptions o;
  o.type = "charuco";
  o.cols = 7;
  o.rows = 5;
  o.square = 0.035;
  o.marker = 0.026;
  const board::Board b = board::MakeBoard(o);
  const std::vector<imaging::Image> views = Views(b);
  size_t i = 0, points = 0;
  for (auto _ : state) {
    const calibration::BoardDetection d =
        calibration::DetectBoard(b, views[i++ % views.size()], {}, "view");
    points += d.ids.size();
    benchmark::DoNotOptimize(d.pixels.data());
  }
  state.SetItemsProcessed(state.iterations());  // images
  state.counters["points_per_image"] =
      static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_DetectCharuco1280x720)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
