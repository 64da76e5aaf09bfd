// Map throughput (points/s) of the stability kernels, without eigenvalue output, on one
// and two threads. Run: build/bin/bench_stability_map (Release build for figures).
// The last argument of BM_PlanarMap and BM_RigVolumeDrop4 turns MapOptions::progress on:
// under a terminal (e.g. `script -qc build/bin/bench_stability_map /dev/null`) that
// measures the cost of the progress line's atomic counting and drawing in the kernels.
// BM_RigVolumeDrop4's fourth argument turns the visibility pass off (0) or on (1): its cost.
// BM_MapSummary: what `stability-map ... --json` does after parsing its flags (the map with the
// default options, its JSON summary, the text), one thread, on the 4001 x 4000 planar grid and
// a 201 x 201 x 200 drop4 volume of the paper rig with both cameras turned inward by 5 degrees.
// BM_AccuracyMap: points/s of the accuracy model (pixel noise, and with a 12-parameter
// covariance).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "testing/rigs.h"
#include "vergence/geometry/camera.h"
#include "vergence/geometry/perturb.h"
#include "vergence/report/map_output.h"
#include "vergence/stability/accuracy.h"
#include "vergence/stability/certify.h"
#include "vergence/stability/map.h"
#include "vergence/stability/margin.h"
#include "vergence/stability/probability.h"
#include "vergence/stability/sampled_kernel.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = M_PI / 180.0;

void BM_PlanarMap(benchmark::State& state) {
  PlanarProblem p;
  p.truth = {2.0, 15 * kDeg, -15 * kDeg};
  p.estimate = {2.0, 0, 0};
  const GridAxis x{-3, 3, 1201}, z{0.05, 6, 1200};
  MapOptions o;
  o.threads = static_cast<int>(state.range(0));
  o.progress = state.range(1) != 0;
  double seconds = 0;
  for (auto _ : state) {
    StabilityMap m = PlanarMap(p, x, z, o);
    seconds += m.compute_seconds;
    benchmark::DoNotOptimize(m.stable.data());
  }
  state.SetItemsProcessed(state.iterations() * x.n * z.n);
  state.counters["kernel_points_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * x.n * z.n / seconds);
}
BENCHMARK(BM_PlanarMap)
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RigVolumeDrop4(benchmark::State& state) {
  const geometry::Rig est = testing::PaperLikeRig();
  geometry::Rig truth = est;
  truth.cameras[0].R = geometry::RotY(-3 * kDeg) * truth.cameras[0].R;
  truth.cameras[1].R = geometry::RotX(2 * kDeg) * truth.cameras[1].R;
  const GridAxis x{-0.3, 0.3, 101}, y{-0.3, 0.3, 101}, z{0.5, 1.5, 100};
  MapOptions o;
  o.threads = static_cast<int>(state.range(0));
  const auto proj = static_cast<control::Reduction>(state.range(1));
  o.progress = state.range(2) != 0;
  o.visibility = state.range(3) != 0;
  double seconds = 0;
  for (auto _ : state) {
    StabilityMap m = RigMap(truth, est, proj, x, y, z, o);
    seconds += m.compute_seconds;
    benchmark::DoNotOptimize(m.stable.data());
  }
  const double n = static_cast<double>(x.n) * y.n * z.n;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.counters["kernel_points_per_s"] = benchmark::Counter(state.iterations() * n / seconds);
}
BENCHMARK(BM_RigVolumeDrop4)
    ->Args({1, static_cast<int>(control::Reduction::kDrop4), 0, 0})
    ->Args({1, static_cast<int>(control::Reduction::kDrop4), 0, 1})
    ->Args({2, static_cast<int>(control::Reduction::kDrop4), 0, 1})
    ->Args({2, static_cast<int>(control::Reduction::kDrop4), 1, 1})
    ->Args({1, static_cast<int>(control::Reduction::kPosition), 0, 1})
    ->Args({1, static_cast<int>(control::Reduction::kFull), 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_MapSummary(benchmark::State& state) {
  MapProblem p;
  if (state.range(0) == 0) {
    p.planar_problem.truth = {2.0, 15 * kDeg, -15 * kDeg};
    p.planar_problem.estimate = {2.0, 0, 0};
    p.x = GridAxis{-3, 3, 4001};
    p.z = GridAxis{0.05, 6, 4000};
  } else {
    p.planar = false;
    p.estimate = testing::PaperRig();
    p.truth = geometry::ApplyPerturbation(p.estimate, "inward=5");
    p.x = GridAxis{-0.3, 0.3, 201};
    p.y = GridAxis{-0.3, 0.3, 201};
    p.z = GridAxis{-0.3, 0.3, 200};
  }
  MapOptions o;
  o.threads = 1;
  double seconds = 0;
  for (auto _ : state) {
    const StabilityMap m = ComputeMap(p, o);
    const std::string text = report::StabilityMapJson(m, {}, {}, {}).dump(2);
    seconds += m.compute_seconds;
    benchmark::DoNotOptimize(text.data());
  }
  const double n = static_cast<double>(p.x.n) * p.y.n * p.z.n;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.counters["kernel_points_per_s"] = benchmark::Counter(state.iterations() * n / seconds);
}
BENCHMARK(BM_MapSummary)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AccuracyMap(benchmark::State& state) {
  const geometry::Rig rig = testing::PaperRig();
  RigCovariance cov;
  for (const char* cam : {"left", "right"}) {
    for (const char* p : {"rx", "ry", "rz", "cx", "cy", "cz"}) {
      cov.parameters.push_back(std::string(cam) + "." + p);
    }
  }
  cov.matrix = Eigen::MatrixXd::Identity(12, 12) * 1e-6;
  AccuracyOptions o;
  o.threads = 1;
  const AccuracyModel model(rig, state.range(0) ? &cov : nullptr, o);
  const GridAxis x{-0.3, 0.3, 61}, y{-0.3, 0.3, 61}, z{0, 0, 1};
  double seconds = 0;
  for (auto _ : state) {
    const AccuracyMap m = ComputeAccuracyMap(model, x, y, z);
    seconds += m.compute_seconds;
    benchmark::DoNotOptimize(m.points.data());
  }
  const double n = static_cast<double>(x.n) * y.n;
  state.counters["points_per_s"] = benchmark::Counter(state.iterations() * n / seconds);
}
BENCHMARK(BM_AccuracyMap)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PlanarMapWithEigenvalues(benchmark::State& state) {
  PlanarProblem p;
  p.truth = {2.0, 15 * kDeg, -15 * kDeg};
  p.estimate = {2.0, 0, 0};
  const GridAxis x{-3, 3, 601}, z{0.05, 6, 600};
  MapOptions o;
  o.threads = 1;
  o.eigenvalues = true;
  for (auto _ : state) {
    StabilityMap m = PlanarMap(p, x, z, o);
    benchmark::DoNotOptimize(m.eig.data());
  }
  state.SetItemsProcessed(state.iterations() * x.n * z.n);
}
BENCHMARK(BM_PlanarMapWithEigenvalues)->Unit(benchmark::kMillisecond)->UseRealTime();

// Sampled-time classification (d = 1, closed form) of every point of a planar map whose
// eigenvalues are already known: the per-point cost of --model sampled.
void BM_SampledClassification(benchmark::State& state) {
  PlanarProblem p;
  p.truth = {2.0, 10 * kDeg, -10 * kDeg};
  p.estimate = {2.0, 0, 0};
  const GridAxis x{-3, 3, 601}, z{0.05, 6, 600};
  MapOptions o;
  o.threads = 1;
  o.eigenvalues = true;
  StabilityMap m = PlanarMap(p, x, z, o);
  SampledOptions so;
  so.period = 0.063;
  so.delay = static_cast<int>(state.range(0));
  double seconds = 0;
  for (auto _ : state) {
    ApplySampledModel(&m, so, 1);
    seconds += m.sampled_seconds;
    benchmark::DoNotOptimize(m.disc_stable.data());
  }
  state.SetItemsProcessed(state.iterations() * m.ValidPoints());
  state.counters["classify_points_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * m.ValidPoints() / seconds);
}
BENCHMARK(BM_SampledClassification)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// A whole sampled map (planar 601 x 600, d = 1, gain 8): arg 0 the roots' verdict (ComputeMap
// with eigenvalues, then ApplySampledModel), arg 1 ComputeSampledMap (the coefficient verdict
// in the stability pass, the roots for the moduli and damping, the two compared): what the
// verdict costs a `stability-map --model sampled`.
void BM_SampledMap(benchmark::State& state) {
  MapProblem p;
  p.planar = true;
  p.planar_problem.truth = {2.0, 10 * kDeg, -10 * kDeg};
  p.planar_problem.estimate = {2.0, 0, 0};
  p.x = GridAxis{-3, 3, 601};
  p.z = GridAxis{0.05, 6, 600};
  MapOptions o;
  o.threads = 1;
  SampledOptions so;
  so.gain = 8;
  int64_t stable = 0;
  for (auto _ : state) {
    StabilityMap m;
    if (state.range(0) == 0) {
      MapOptions e = o;
      e.eigenvalues = true;
      m = ComputeMap(p, e);
      ApplySampledModel(&m, so, 1);
    } else {
      m = ComputeSampledMap(p, o, so);
    }
    stable = std::count(m.disc_stable.begin(), m.disc_stable.end(), 1);
    benchmark::DoNotOptimize(stable);
  }
  state.counters["stable_points"] = static_cast<double>(stable);
  state.SetItemsProcessed(state.iterations() * p.x.n * p.z.n);
}
BENCHMARK(BM_SampledMap)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// A planar margin (inward family) over a 100 x 100 region.
void BM_PlanarMargin100x100(benchmark::State& state) {
  MapProblem base;
  base.planar = true;
  base.planar_problem.truth = base.planar_problem.estimate = {2.0, 0, 0};
  const PerturbationFamily f = ParseFamily("inward", base);
  const Region region = ParseRegion("x=-1:1:100,z=2:5:100", 100, true);
  for (auto _ : state) {
    const MarginResult r = LargestStableRadius(base, region, f, MarginOptions{});
    benchmark::DoNotOptimize(r.largest_radius);
  }
}
BENCHMARK(BM_PlanarMargin100x100)->Unit(benchmark::kMillisecond)->UseRealTime();

// A sampled probability map (P control, delay d = first argument) on the paper-like rig,
// one thread: the eigenvalue path (second argument 1) against the coefficient test of
// sampled_kernel.h (0), and the continuous criterion alone (2) as the ceiling. Reports
// point-draws per second.
void BM_SampledProbabilityMap(benchmark::State& state) {
  MapProblem p;
  p.planar = false;
  p.estimate = p.truth = testing::PaperLikeRig();
  p.x = {-0.3, 0.3, 61};
  p.y = {-0.2, 0.2, 11};
  p.z = {0.4, 1.6, 40};
  RigCovariance cov;
  cov.parameters = {"left.ry", "right.ry", "left.rx", "right.cz"};
  cov.matrix = Eigen::Vector4d(4, 4, 1, 1e-2).asDiagonal();
  cov.matrix *= kDeg * kDeg;
  SampledOptions so;
  so.delay = static_cast<int>(state.range(0));
  so.gain = so.delay == 1 ? 12 : 7;
  ProbabilityOptions o;
  o.samples = 20;
  o.threads = 1;
  o.sampled_eigenvalues = state.range(1) == 1;
  const SampledOptions* sampled = state.range(1) == 2 ? nullptr : &so;
  double seconds = 0;
  for (auto _ : state) {
    const ProbabilityMap m = StabilityProbability(p, cov, o, sampled);
    seconds += m.seconds;
    benchmark::DoNotOptimize(m.p_disc_stable.data());
  }
  const double draws = static_cast<double>(p.x.n) * p.y.n * p.z.n * o.samples;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * draws));
  state.counters["point_draws_per_s"] = benchmark::Counter(state.iterations() * draws / seconds);
}
BENCHMARK(BM_SampledProbabilityMap)
    ->Args({1, 2})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({2, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The coefficient test alone on rows of 1000 scaled 3×3 invariants near M = I (delay d =
// argument, a = 0.5): points per second.
void BM_SampledKernelRow(benchmark::State& state) {
  const int n = 1000;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::vector<double> tr(n), c2(n), det(n), den(n, 2.0);
  for (int k = 0; k < n; ++k) {  // N = 2 (I + E): tr 2(3 + ..), c2 4(3 + ..), det 8(1 + ..)
    tr[k] = 2 * (3 + u(rng));
    c2[k] = 4 * (3 + 2 * u(rng));
    det[k] = 8 * (1 + u(rng));
  }
  std::vector<uint8_t> out(n);
  const int delay = static_cast<int>(state.range(0));
  for (auto _ : state) {
    SampledStableScaledRow(3, tr.data(), c2.data(), det.data(), den.data(), n, 0.5, delay,
                           out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_SampledKernelRow)->Arg(1)->Arg(2);

// Certified maps (targets: a 600 x 600 planar map in under 10 s and a 64³ rig volume in
// under 60 s on one core): CertifyMap on one thread, its minimum cell below.
// Counters: the boxes evaluated, the undecided and proved-stable fractions of the measure.
void CertifiedCounters(benchmark::State& state, const CertifiedMap& m) {
  state.counters["boxes"] = static_cast<double>(m.boxes);
  state.counters["skipped"] = static_cast<double>(m.boxes_skipped);
  state.counters["undecided_fraction"] =
      m.measure[static_cast<int>(CellLabel::kUndecided)] / m.total_measure;
  state.counters["proved_stable_fraction"] =
      m.measure[static_cast<int>(CellLabel::kProvedStable)] / m.total_measure;
}

// One thread, the minimum cell 1/32 of the x step in a plane, 1/8 in a volume, or with
// `finest` the command's default, 1/32 or 1/8 of the finest step (the same on the square planar
// grid, but z's step, 2.75x finer than x's, on the rig volume below); range(0) != 0: the
// sampled loop (T = 0.063 s, d = 1, k = 1).
CertifiedMap RunCertified(benchmark::State& state, const MapProblem& p, bool finest = false) {
  CertifyOptions o;
  o.threads = 1;
  double step = p.x.Step();
  if (finest) {
    for (const GridAxis* a : {&p.y, &p.z}) {
      if (a->n > 1) step = std::min(step, a->Step());
    }
  }
  o.min_cell = step / (p.y.n > 1 ? 8 : 32);
  o.sampled = state.range(0) != 0;
  o.sampled_options.period = 0.063;
  o.sampled_options.gain = 1.0;
  o.sampled_options.delay = 1;
  CertifiedMap m;
  for (auto _ : state) {
    m = CertifyMap(p, o);
    benchmark::DoNotOptimize(m.label.data());
  }
  return m;
}

void BM_CertifiedPlanarMap(benchmark::State& state) {
  MapProblem p;
  p.planar = true;
  p.planar_problem.truth = {2.0, 15 * kDeg, -15 * kDeg};
  p.planar_problem.estimate = {2.0, 0, 0};
  p.x = GridAxis{-3, 3, 600};
  p.z = GridAxis{0.05, 6, 600};
  const CertifiedMap m = RunCertified(state, p);
  state.SetItemsProcessed(state.iterations() * p.x.n * p.z.n);
  CertifiedCounters(state, m);
}
BENCHMARK(BM_CertifiedPlanarMap)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The certified rig volume's problem: the paper rig, drop4, 64 samples along x.
MapProblem CertifiedRig() {
  MapProblem p;
  p.planar = false;
  p.estimate = testing::PaperRig();
  // The boundary of the stable region (inward 8 deg) crosses the volume.
  p.truth = geometry::ApplyPerturbation(p.estimate, "inward=8,left.pitch=1");
  p.projection = control::Reduction::kDrop4;
  p.x = GridAxis{-0.5, 0.6, 64};
  return p;
}

void BM_CertifiedRigVolume(benchmark::State& state) {
  MapProblem p = CertifiedRig();
  p.y = GridAxis{-0.4, 0.4, 64};
  p.z = GridAxis{-0.2, 0.2, 64};
  const CertifiedMap m = RunCertified(state, p);
  state.SetItemsProcessed(state.iterations() * p.x.n * p.y.n * p.z.n);
  CertifiedCounters(state, m);
}
BENCHMARK(BM_CertifiedRigVolume)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same volume with the command's default minimum cell (1/8 of z's step, 0.79 mm), as
// `stability-map rig ... --volume --certify` runs it without --certify-min-cell.
void BM_CertifiedRigVolumeDefaultCell(benchmark::State& state) {
  MapProblem p = CertifiedRig();
  p.y = GridAxis{-0.4, 0.4, 64};
  p.z = GridAxis{-0.2, 0.2, 64};
  const CertifiedMap m = RunCertified(state, p, true);
  state.SetItemsProcessed(state.iterations() * p.x.n * p.y.n * p.z.n);
  CertifiedCounters(state, m);
}
BENCHMARK(BM_CertifiedRigVolumeDefaultCell)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A shortened BM_CertifiedRigVolume for profiling: the same grid steps and minimum cell, the
// middle range(1) of the 64 samples along y and z (x whole), so each cell sees the same
// subdivision as in the full volume: samples (64 − n) / 2 .. (64 + n) / 2 − 1 of y and z.
// range(2) != 0: the minimum cell of BM_CertifiedRigVolumeDefaultCell (the slab's steps are
// the volume's).
void BM_CertifiedRigSlab(benchmark::State& state) {
  MapProblem p = CertifiedRig();
  const int n = static_cast<int>(state.range(1));
  const GridAxis y{-0.4, 0.4, 64}, z{-0.2, 0.2, 64};
  const int first = (64 - n) / 2;
  p.y = GridAxis{y.Value(first), y.Value(first + n - 1), n};
  p.z = GridAxis{z.Value(first), z.Value(first + n - 1), n};
  const CertifiedMap m = RunCertified(state, p, state.range(2) != 0);
  state.SetItemsProcessed(state.iterations() * p.x.n * p.y.n * p.z.n);
  CertifiedCounters(state, m);
}
BENCHMARK(BM_CertifiedRigSlab)
    ->Args({0, 16, 0})
    ->Args({1, 16, 0})
    ->Args({0, 16, 1})
    ->Args({1, 16, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace vergence::stability

BENCHMARK_MAIN();
