#include "vergence/sim/validate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

#include "vergence/geometry/camera.h"
#include "vergence/util/error.h"
#include "vergence/util/parallel.h"
#include "vergence/util/progress.h"

namespace vergence::sim {

const char* ToString(Observed o) {
  switch (o) {
    case Observed::kConverged:
      return "converged";
    case Observed::kOscillating:
      return "oscillating";
    case Observed::kDiverged:
      return "diverged";
    case Observed::kUndecided:
      return "undecided";
  }
  return "?";
}

void ValidateOptions::Check() const {
  Require(samples > 0, Param("samples") + ": must be > 0");
  Require(offsets > 0 && offsets <= 100, Param("offsets") + ": must be in 1..100");
  Require(std::isfinite(offset_m) && offset_m > 0, Param("offset") + ": must be > 0 m");
  Require(std::isfinite(duration_s) && duration_s > 0, Param("duration") + ": must be > 0 s");
  Require(trajectory_samples == 0 || (trajectory_samples >= 2 && trajectory_samples <= 100000),
          Param("trajectory_samples") + ": must be 0 (none) or in 2..100000");
}

void Confusion::Add(bool predicted_stable, Observed o) {
  ++counts[predicted_stable ? 0 : 1][static_cast<int>(o)];
}

int64_t Confusion::Total() const {
  int64_t n = 0;
  for (const auto& row : counts) n += std::accumulate(row.begin(), row.end(), int64_t{0});
  return n;
}

int64_t Confusion::Agreeing() const {
  return counts[0][static_cast<int>(Observed::kConverged)] +
         counts[1][static_cast<int>(Observed::kOscillating)] +
         counts[1][static_cast<int>(Observed::kDiverged)];
}

double Confusion::Agreement() const {
  const int64_t n = Total();
  return n > 0 ? static_cast<double>(Agreeing()) / n : NAN;
}

namespace {

int Rank(Observed o) {
  switch (o) {
    case Observed::kConverged:
      return 0;
    case Observed::kUndecided:
      return 1;
    case Observed::kOscillating:
      return 2;
    case Observed::kDiverged:
      return 3;
  }
  return 1;
}

// True when a neighbour within one cell is invalid or predicted differently.
bool NearBoundary(const stability::StabilityMap& map, const std::vector<uint8_t>& flag,
                  int64_t idx) {
  const int nx = map.x.n, ny = map.y.n, nz = map.z.n;
  const int ix = static_cast<int>(idx % nx), iy = static_cast<int>((idx / nx) % ny),
            iz = static_cast<int>(idx / (static_cast<int64_t>(nx) * ny));
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int jx = ix + dx, jy = iy + dy, jz = iz + dz;
        if (jx < 0 || jy < 0 || jz < 0 || jx >= nx || jy >= ny || jz >= nz) continue;
        const int64_t j = map.Index(jx, jy, jz);
        if (!map.valid[j] || flag[j] != flag[idx]) return true;
      }
    }
  }
  return false;
}

// A run's record: its summary and up to `samples` frames of its path (first and last kept).
ValidationRun RunOf(const ServoSummary& s, const Eigen::Vector3d& start, Observed observed,
                    int samples) {
  ValidationRun run;
  run.start = start;
  run.observed = observed;
  run.final_error_m = s.final_position_error_m;
  run.settling_time_s = s.settling_time_s;
  run.max_speed_m_s = s.max_speed_m_s;
  run.reversals = s.reversals;
  run.steps = s.steps;
  const int64_t n = static_cast<int64_t>(s.trajectory.size());
  if (samples > 0 && n > 0) {
    const int64_t kept = std::min<int64_t>(n, samples);
    int64_t last = -1;
    for (int64_t i = 0; i < kept; ++i) {
      const int64_t f = kept > 1 ? (i * (n - 1) + (kept - 1) / 2) / (kept - 1) : 0;
      if (f == last) continue;
      last = f;
      run.t.push_back(s.trajectory[f].t);
      run.r.push_back(s.trajectory[f].r);
    }
  }
  return run;
}

}  // namespace

ValidationResult Validate(const stability::MapProblem& problem, const stability::StabilityMap& map,
                          const ValidateOptions& o) {
  o.Check();
  Require(!problem.planar, "validate runs the servo loop on a stereo rig (use a rig map)");
  Require(map.HasSampled(), "validate needs the map's sampled model");
  const stability::SampledOptions& sm = map.sampled;
  ServoOptions so = o.servo;
  so.mode = Mode::kFast;
  so.rate_hz = 1 / sm.period;
  so.latency_s = sm.Latency();  // whole samples and the fraction
  so.gain = sm.gain;
  so.integral_gain = sm.integral_gain;
  so.projection = problem.projection;
  so.duration_s = o.duration_s;
  so.converge_tol_m = o.offset_m / 20;
  so.diverge_m = 20 * o.offset_m;
  so.record = o.trajectory_samples > 0;
  so.faults.clear();
  so.task = Task{};
  so.Check();

  // Random valid points, without repetition.
  // Points a run can reach: M defined and the point inside both true images.
  std::vector<int64_t> valid;
  int64_t out_of_view = 0;
  for (int64_t i = 0; i < map.Points(); ++i) {
    if (!map.valid[i]) continue;
    double x, y, z;
    map.Position(i, &x, &y, &z);
    const Eigen::Vector3d r(x, y, z);
    if (geometry::IsVisible(problem.truth.cameras[0], r) &&
        geometry::IsVisible(problem.truth.cameras[1], r)) {
      valid.push_back(i);
    } else {
      ++out_of_view;
    }
  }
  Require(!valid.empty(), "the map has no valid point inside both cameras' images to validate");
  std::mt19937_64 rng(o.seed);
  std::shuffle(valid.begin(), valid.end(), rng);
  if (static_cast<int64_t>(valid.size()) > o.samples) valid.resize(o.samples);
  std::sort(valid.begin(), valid.end());

  ValidationResult res;
  res.out_of_view = out_of_view;
  res.sampled_from_coefficients = map.SampledFromCoefficients();
  res.sampled_root_disagreements = map.sampled_disagreements;
  res.points.resize(valid.size());
  std::vector<int64_t> steps(valid.size(), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const int64_t total = static_cast<int64_t>(valid.size());
  Progress progress("validate", total, o.progress);
  // Batches of points so that the progress line moves (updated from this thread only).
  const int64_t batch = 64;
  for (int64_t b0 = 0; b0 < total; b0 += batch) {
    const int64_t b1 = std::min(total, b0 + batch);
    util::ParallelFor(b1 - b0, o.threads, [&](int64_t begin, int64_t end) {
      for (int64_t k = b0 + begin; k < b0 + end; ++k) {
        ValidationPoint& p = res.points[k];
        p.index = valid[k];
        double x, y, z;
        map.Position(p.index, &x, &y, &z);
        p.r = Eigen::Vector3d(x, y, z);
        p.continuous_stable = map.stable[p.index] != 0;
        p.sampled_stable = map.disc_stable[p.index] != 0;
        p.near_continuous = NearBoundary(map, map.stable, p.index);
        p.near_sampled = NearBoundary(map, map.disc_stable, p.index);
        // Offsets: deterministic per point (seed, grid index).
        std::mt19937_64 prng(o.seed * 0x9e3779b97f4a7c15ULL + static_cast<uint64_t>(p.index));
        std::normal_distribution<double> g(0, 1);
        int worst = 0;
        for (int run = 0; run < o.offsets; ++run) {
          Eigen::Vector3d dir(g(prng), g(prng), g(prng));
          dir.normalize();
          const Eigen::Vector3d start = p.r + o.offset_m * dir;
          const ServoSummary s = RunServo(problem.truth, problem.estimate, start, p.r, so);
          steps[k] += s.steps;
          const Observed ob = s.diverged      ? Observed::kDiverged
                              : s.oscillating ? Observed::kOscillating
                              : s.converged   ? Observed::kConverged
                                              : Observed::kUndecided;
          worst = std::max(worst, Rank(ob));
          p.runs.push_back(RunOf(s, start, ob, o.trajectory_samples));
        }
        static constexpr Observed kByRank[] = {Observed::kConverged, Observed::kUndecided,
                                               Observed::kOscillating, Observed::kDiverged};
        p.observed = kByRank[worst];
      }
    });
    progress.Update(b1);
  }
  progress.Finish();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (size_t k = 0; k < res.points.size(); ++k) {
    const ValidationPoint& p = res.points[k];
    res.steps += steps[k];
    res.continuous_all.Add(p.continuous_stable, p.observed);
    res.sampled_all.Add(p.sampled_stable, p.observed);
    if (!p.near_continuous) res.continuous_away.Add(p.continuous_stable, p.observed);
    if (!p.near_sampled) res.sampled_away.Add(p.sampled_stable, p.observed);
  }
  res.runs = static_cast<int64_t>(res.points.size()) * o.offsets;
  return res;
}

}  // namespace vergence::sim
