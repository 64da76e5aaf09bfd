// Speed of the quality analysis (calibration/quality.h; target: leave-one-out and 200
// bootstrap resamples of a 300-sample two-camera log in under 2 s on one core, each refit
// warm-started from the full solution). The log: the paper-like rig, 300 samples, 0.3 px noise,
// 5 % glitches of 15–40 px, 5 % dropped (docs/method.md, "Simulated logs"). Results in
// reports/benchmarks.md; timings are never asserted in tests.
#include <benchmark/benchmark.h>

#include "testing/rigs.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/quality.h"
#include "vergence/calibration/simulate.h"
#include "vergence/planning/plan.h"

namespace {

using namespace vergence;

struct Case {
  calibration::CalibrationData data;
  calibration::CalibrateSummary summary;
};

const Case& TheCase() {
  static const Case c = [] {
    Case k;
    const geometry::Rig truth = testing::PaperRig();
    calibration::SimulateOptions o;
    o.samples = 300;
    o.noise_px = 0.3;
    o.outlier_fraction = 0.05;
    o.drop_fraction = 0.05;
    o.seed = 42;
    k.data = calibration::FromMotionLog(calibration::SimulateLog(truth, o).log);
    const geometry::Rig nominal = calibration::PerturbRigRandomly(truth, 3.0, 0.03, 1042);
    k.summary = calibration::Calibrate(k.data, &nominal, {});
    return k;
  }();
  return c;
}

calibration::QualityOptions Options(bool loo, int bootstrap) {
  calibration::QualityOptions q;
  q.holdout.kind =
      loo ? calibration::HoldoutSpec::Kind::kLeaveOneOut : calibration::HoldoutSpec::Kind::kNone;
  q.bootstrap = bootstrap;
  q.bootstrap_forced = true;
  return q;
}

void Run(benchmark::State& state, bool loo, int bootstrap) {
  const Case& c = TheCase();
  const calibration::QualityOptions q = Options(loo, bootstrap);
  int refits = 0;
  for (auto _ : state) {
    const calibration::CalibrationQuality r = calibration::AnalyseQuality(c.data, c.summary, q);
    benchmark::DoNotOptimize(r.observability.condition_number);
    refits = (r.held_out ? r.held_out->folds : 0) + (r.bootstrap ? r.bootstrap->resamples : 0);
  }
  state.counters["observations"] = static_cast<double>(c.data.observations.size());
  state.counters["refits"] = refits;
}

// The target's case: leave-one-out (300 refits) and 200 bootstrap resamples.
void BM_Quality300LooAndBootstrap200(benchmark::State& state) { Run(state, true, 200); }
void BM_Quality300Loo(benchmark::State& state) { Run(state, true, 0); }
void BM_Quality300Bootstrap200(benchmark::State& state) { Run(state, false, 200); }
void BM_Quality300ObservabilityOnly(benchmark::State& state) { Run(state, false, 0); }

BENCHMARK(BM_Quality300LooAndBootstrap200)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Quality300Loo)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quality300Bootstrap200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quality300ObservabilityOnly)->Unit(benchmark::kMillisecond);

// Planning (calibration/plan.h; target: 20 poses from 5000 candidates in under 5 s): the
// candidates sampled in the 24 cm cube at the target, D-optimal, greedy + exchange, one thread;
// with orientations the tool offset (0.02, -0.01, 0.12) m is planned for too (15 parameters).
void Plan(benchmark::State& state, bool orientations, planning::PlanCriterion criterion) {
  const geometry::Rig nominal =
      calibration::PerturbRigRandomly(testing::PaperRig(), 3.0, 0.03, 1042);
  planning::CandidateOptions co;
  co.count = 5000;
  co.orientations = orientations;
  co.tool_offset = Eigen::Vector3d(0.02, -0.01, 0.12);
  const std::vector<planning::PlanPose> candidates = planning::SampleCandidates(co);
  planning::PlanOptions po;
  po.poses = 20;
  po.orientations = orientations;
  po.tool_offset = co.tool_offset;
  po.criterion = criterion;
  po.threads = static_cast<int>(state.range(0));
  int passes = 0;
  for (auto _ : state) {
    const planning::CalibrationPlan plan = planning::PlanCalibration(nominal, candidates, po);
    benchmark::DoNotOptimize(plan.prediction.log_det);
    passes = plan.exchange_passes;
  }
  state.counters["exchange_passes"] = passes;
}
void BM_Plan20Of5000(benchmark::State& state) {
  Plan(state, false, planning::PlanCriterion::kDOptimal);
}
void BM_Plan20Of5000Orientations(benchmark::State& state) {
  Plan(state, true, planning::PlanCriterion::kDOptimal);
}
void BM_Plan20Of5000AOptimal(benchmark::State& state) {
  Plan(state, false, planning::PlanCriterion::kAOptimal);
}
BENCHMARK(BM_Plan20Of5000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plan20Of5000Orientations)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plan20Of5000AOptimal)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
