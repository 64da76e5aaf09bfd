// Servo loop throughput (targets: fast mode >= 1 M control steps/s per core; image
// mode >= 500 loop iterations/s per core with two 640x480 cameras, render + track +
// control). Single-threaded; items/s is frames (control steps) per second.
#include <benchmark/benchmark.h>

#include "testing/rigs.h"
#include "vergence/sim/servo_loop.h"

namespace {

using vergence::sim::ServoOptions;

const vergence::geometry::Rig& Rig() {
  static const vergence::geometry::Rig rig = vergence::testing::PaperRig();
  return rig;
}

void Run(benchmark::State& state, ServoOptions o) {
  o.record = false;
  int64_t frames = 0;
  for (auto _ : state) {
    const auto s = vergence::sim::RunServo(Rig(), Rig(), Eigen::Vector3d(0.03, 0.02, 0.02),
                                           Eigen::Vector3d::Zero(), o);
    frames += s.steps;
    benchmark::DoNotOptimize(s.final_position_error_m);
  }
  state.SetItemsProcessed(frames);
}

void BM_FastModeIdealRobot(benchmark::State& state) {
  ServoOptions o;
  o.robot.ideal = true;
  o.duration_s = 1000;
  o.noise_px = 0.5;
  Run(state, o);
}
BENCHMARK(BM_FastModeIdealRobot)->Unit(benchmark::kMillisecond);

void BM_FastModeInnerServo(benchmark::State& state) {
  ServoOptions o;  // 140 Hz inner servo: ~7.6 robot ticks per frame
  o.duration_s = 1000;
  o.noise_px = 0.5;
  Run(state, o);
}
BENCHMARK(BM_FastModeInnerServo)->Unit(benchmark::kMillisecond);

void BM_ImageMode(benchmark::State& state) {
  ServoOptions o;
  o.mode = vergence::sim::Mode::kImages;
  o.duration_s = 10;
  Run(state, o);
}
BENCHMARK(BM_ImageMode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
