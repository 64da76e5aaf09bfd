// Speed of a 2000-sample, two-camera calibration of the paper-like rig (docs/method.md, "Speed":
// ≤ 50 ms of compute), from a nominal rig 3° and 3 cm off, with the noise, glitches and drops of
// docs/method.md "Simulated logs".
#include <benchmark/benchmark.h>

#include <string>

#include "testing/rigs.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"

namespace {

using namespace vergence;

struct Case {
  geometry::Rig truth, nominal, intrinsics;
  calibration::CalibrationData data;
};

const Case& TheCase() {
  static const Case c = [] {
    Case k;
    k.truth = testing::PaperRig();
    calibration::SimulateOptions o;
    o.samples = 2000;
    o.noise_px = 0.3;
    o.outlier_fraction = 0.05;
    o.drop_fraction = 0.05;
    o.seed = 2000;
    k.data = calibration::FromMotionLog(calibration::SimulateLog(k.truth, o).log);
    k.nominal = calibration::PerturbRigRandomly(k.truth, 3.0, 0.03, 3000);
    k.intrinsics = k.truth;
    for (geometry::Camera& cam : k.intrinsics.cameras) cam.has_extrinsics = false;
    return k;
  }();
  return c;
}

void Run(benchmark::State& state, const geometry::Rig& init, bool covariance) {
  const Case& c = TheCase();
  calibration::CalibrateOptions o;
  o.covariance = covariance;
  double solve = 0;
  int iterations = 0;
  for (auto _ : state) {
    const calibration::CalibrateSummary s = calibration::Calibrate(c.data, &init, o);
    benchmark::DoNotOptimize(s.rig.cameras[0].c);
    solve += s.solve_seconds;
    iterations = s.iterations;
  }
  state.counters["observations"] = static_cast<double>(c.data.observations.size());
  state.counters["ceres_ms"] = 1e3 * solve / state.iterations();
  state.counters["iterations"] = iterations;
}

void BM_Calibrate2000FromNominal(benchmark::State& state) { Run(state, TheCase().nominal, true); }
void BM_Calibrate2000FromNominalNoCovariance(benchmark::State& state) {
  Run(state, TheCase().nominal, false);
}
void BM_Calibrate2000FromIntrinsicsOnly(benchmark::State& state) {
  Run(state, TheCase().intrinsics, true);
}

BENCHMARK(BM_Calibrate2000FromNominal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Calibrate2000FromNominalNoCovariance)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Calibrate2000FromIntrinsicsOnly)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
