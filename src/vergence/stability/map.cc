#include "vergence/stability/map.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>

#include "vergence/geometry/stereo.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/stability/criteria.h"
#include "vergence/stability/rig_kernel.h"
#include "vergence/stability/sampled_kernel.h"
#include "vergence/util/error.h"
#include "vergence/util/memory.h"
#include "vergence/util/parallel.h"
#include "vergence/util/progress.h"

namespace vergence::stability {

void MapOptions::Check() const {
  Require(threads >= 0 && threads <= 1024,
          Param("threads") + ": expected 0 (all cores) .. 1024, got " + std::to_string(threads));
  if (sampled_stability) {
    sampled_stability->Check();
    VERGENCE_CHECK(CoefficientTestCovers(*sampled_stability),
                   "the sampled coefficient test covers P control with whole-sample delays only");
  }
}

void StabilityMap::Position(int64_t idx, double* px, double* py, double* pz) const {
  const int ix = static_cast<int>(idx % x.n);
  const int iy = static_cast<int>((idx / x.n) % y.n);
  const int iz = static_cast<int>(idx / (static_cast<int64_t>(x.n) * y.n));
  *px = x.Value(ix);
  *py = y.Value(iy);
  *pz = z.Value(iz);
}

int64_t StabilityMap::ValidPoints() const {
  return tally ? tally->Valid() : std::count(valid.begin(), valid.end(), 1);
}
int64_t StabilityMap::StablePoints() const {
  return tally ? tally->stable : std::count(stable.begin(), stable.end(), 1);
}
int64_t StabilityMap::VisiblePoints() const {
  return tally && HasVisibility() ? tally->visible : std::count(visible.begin(), visible.end(), 1);
}
int64_t StabilityMap::ValidVisiblePoints() const {
  return tally && HasVisibility() ? tally->valid_visible : VisibleAnd(valid);
}
int64_t StabilityMap::StableVisiblePoints() const {
  return tally && HasVisibility() ? tally->stable_visible : VisibleAnd(stable);
}
int64_t StabilityMap::VisibleAnd(const std::vector<uint8_t>& flag) const {
  VERGENCE_CHECK(flag.size() == visible.size(), "VisibleAnd: a flag per point and visibility");
  int64_t n = 0;
  for (size_t i = 0; i < flag.size(); ++i) n += flag[i] & visible[i];
  return n;
}
std::array<int64_t, control::kPointStatusCount> StabilityMap::ReasonCounts() const {
  std::array<int64_t, control::kPointStatusCount> counts{};
  if (tally) {
    std::copy(std::begin(tally->reasons), std::end(tally->reasons), counts.begin());
    return counts;
  }
  for (uint8_t r : reason) ++counts[r];
  return counts;
}

void CheckImageMargin(const geometry::Rig& rig, double margin) {
  char text[64];
  std::snprintf(text, sizeof(text), "%g", margin);
  Require(std::isfinite(margin) && margin >= 0,
          std::string("image margin: expected a number of pixels >= 0, got ") + text);
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const geometry::Camera& cam = rig.cameras[i];
    if (cam.width <= 0 || cam.height <= 0) continue;
    Require(2 * margin < std::min(cam.width, cam.height),
            std::string("image margin: ") + text + " px leaves nothing of camera " +
                (cam.name.empty() ? std::to_string(i + 1) : cam.name) + "'s " +
                std::to_string(cam.width) + " x " + std::to_string(cam.height) +
                " px image (expected less than half its smaller side)");
  }
}

const char* ToString(VisibilityTest test) {
  switch (test) {
    case VisibilityTest::kNone:
      return "none";
    case VisibilityTest::kInFront:
      return "in_front";
    case VisibilityTest::kImage:
      return "image";
    case VisibilityTest::kImageWhereKnown:
      return "image_where_known";
  }
  return "none";
}

double StabilityMap::MinRealEigenvalue(int64_t idx) const {
  if (eig.empty() || !valid[idx]) return std::numeric_limits<double>::quiet_NaN();
  double m = std::numeric_limits<double>::infinity();
  for (int k = 0; k < dim; ++k) m = std::min(m, eig[idx * dim + k].real());
  return m;
}

namespace {
KernelViews ToKernel(const geometry::StereoViews<double>& v) {
  KernelViews k;
  for (int i = 0; i < 2; ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) k.v[i].P[3 * r + c] = v[i].P(r, c);
      k.v[i].c[r] = v[i].c(r);
    }
  }
  return k;
}

// The true cameras of a rig for the visibility kernel, and which test that makes.
VisibilityTest ToVisibility(const geometry::Rig& truth, double margin, VisibilityCamera out[2]) {
  CheckImageMargin(truth, margin);
  int sized = 0;
  for (int i = 0; i < 2; ++i) {
    const geometry::Camera& cam = truth.cameras[i];
    VisibilityCamera& v = out[i];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        v.R[3 * r + c] = cam.R(r, c);
        v.K[3 * r + c] = cam.K(r, c);
      }
      v.c[r] = cam.c(r);
    }
    std::fill(std::begin(v.distortion), std::end(v.distortion), 0.0);
    std::copy_n(cam.distortion.begin(), std::min<size_t>(cam.distortion.size(), 8), v.distortion);
    const bool has_size = cam.width > 0 && cam.height > 0;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    v.u_lo = has_size ? margin : -kInf;
    v.v_lo = has_size ? margin : -kInf;
    v.u_hi = has_size ? cam.width - margin : kInf;
    v.v_hi = has_size ? cam.height - margin : kInf;
    sized += has_size;
  }
  return sized == 2   ? VisibilityTest::kImage
         : sized == 1 ? VisibilityTest::kImageWhereKnown
                      : VisibilityTest::kInFront;
}

double Seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

// Refuses, before anything is allocated, a grid whose map cannot fit in memory: per point
// the flags (valid, stable, reason, visible), the eigenvalues, and the sampled model's and gain
// maps' columns (disc_stable, damping, max_root_modulus, k_max, k_osc).
void RequireMapFits(const StabilityMap& map) {
  const double bytes = 4 + 16.0 * map.dim + 2 + 3 * 8.0;
  util::RequireMemory("a grid of " + std::to_string(map.x.n) + " x " + std::to_string(map.y.n) +
                          " x " + std::to_string(map.z.n) + " points",
                      static_cast<double>(map.x.n) * map.y.n * map.z.n, bytes,
                      "use fewer samples (N in MIN:MAX:N)");
}

// M at one point of the planar problem: false where it is undefined; otherwise *stable (when
// given) from the closed form and eig[0..1] (when given) its eigenvalues, sorted by real part.
// `invariants` (when given): tr N, det N, det N, d of M = N / d (sampled_kernel.h's dim 2 form).
bool PlanarPoint(const PlanarFrames& t, const PlanarFrames& e, double x, double z, uint8_t* stable,
                 std::complex<double>* eig, PointStatus* status = nullptr,
                 double* invariants = nullptr) {
  double n[4], d;
  if (!PlanarClosedLoop(t, e, x, z, n, &d, status)) return false;
  if (stable) *stable = StableScaled2(n[0], n[1], n[2], n[3], d);
  if (invariants) {
    invariants[0] = n[0] + n[3];
    invariants[1] = invariants[2] = n[0] * n[3] - n[1] * n[2];
    invariants[3] = d;
  }
  if (eig) {
    Eigen::Matrix2d m;
    m << n[0], n[1], n[2], n[3];
    const auto ev = Eigenvalues2(m / d);
    eig[0] = ev[0];
    eig[1] = ev[1];
  }
  return true;
}

// The same for a rig at r (eig[0..2]).
// `invariants` (when given): tr N, the sum of N's principal 2 × 2 minors, det N, d.
bool RigPoint(const geometry::StereoViews<double>& tv, const geometry::StereoViews<double>& ev,
              control::Reduction projection, const Eigen::Vector3d& r, uint8_t* stable,
              std::complex<double>* eig, PointStatus* status = nullptr,
              double* invariants = nullptr) {
  ClosedLoop cl;
  if (!ComputeClosedLoop(tv, ev, projection, r, &cl, status)) return false;
  if (stable) *stable = StableScaled3(cl.N, cl.d);
  if (invariants) ScaledInvariants(cl, invariants);
  if (eig) {
    const auto e3 = Eigenvalues3(cl.M());
    for (int k = 0; k < 3; ++k) eig[k] = e3[k];
  }
  return true;
}
// A row of the rig map through the Eigen reference (the reductions without a vectorised
// kernel): reason, valid, stable and, when asked, the invariants of the scaled M.
void ReferenceRow(const geometry::StereoViews<double>& tv, const geometry::StereoViews<double>& ev,
                  control::Reduction projection, const GridAxis& x, double py, double pz,
                  const RigRowOutputs& out) {
  for (int ix = 0; ix < x.n; ++ix) {
    ClosedLoop cl;
    PointStatus status;
    const bool ok =
        ComputeClosedLoop(tv, ev, projection, Eigen::Vector3d(x.Value(ix), py, pz), &cl, &status);
    out.reason[ix] = static_cast<uint8_t>(status);
    out.valid[ix] = ok;
    out.stable[ix] = ok && StableScaled3(cl.N, cl.d);
    if (!out.invariants) continue;
    double v[4];
    ScaledInvariants(cl, v);
    out.invariants->tr[ix] = v[0];
    out.invariants->c2[ix] = v[1];
    out.invariants->det[ix] = v[2];
    out.invariants->d[ix] = v[3];
  }
}
}  // namespace

StabilityMap PlanarMap(const PlanarProblem& problem, const GridAxis& x, const GridAxis& z,
                       const MapOptions& options) {
  options.Check();
  Require(problem.truth.baseline > 0 && problem.estimate.baseline > 0,
          "the baseline must be > 0 (true and estimated)");
  StabilityMap map;
  map.x = x;
  map.y = GridAxis{0, 0, 1};
  map.z = z;
  map.dim = 2;
  RequireMapFits(map);
  const int64_t n = map.Points();
  util::AssignLarge(&map.valid, n, uint8_t{0});
  util::AssignLarge(&map.stable, n, uint8_t{0});
  util::AssignLarge(&map.reason, n, uint8_t{0});
  if (options.visibility) {
    util::AssignLarge(&map.visible, n, uint8_t{0});
    map.visibility = VisibilityTest::kInFront;  // the planar cameras have no image size
  }
  const PlanarFrames t = MakePlanarFrames(problem.truth);
  const PlanarFrames e = MakePlanarFrames(problem.estimate);
  map.threads_used = util::ResolveThreads(options.threads);
  Progress progress("stability map", n, options.progress);
  Progress* stability_progress = options.eigenvalues ? nullptr : &progress;
  const SampledOptions* so = options.sampled_stability;
  if (so) {
    util::AssignLarge(&map.sampled_stable, n, uint8_t{0});
    map.sampled_stability_loop = *so;
  }
  const double a = so ? so->period * so->gain : 0.0;
  const auto start = std::chrono::steady_clock::now();
  MapTally tally;
  std::mutex tally_mutex;
  util::ParallelFor(z.n, map.threads_used, [&](int64_t b, int64_t end) {
    // Per chunk: one row's invariants for the sampled kernel, and the chunk's counts.
    std::vector<double> buf(so ? 3 * static_cast<size_t>(x.n) : 0);
    MapTally chunk;
    for (int64_t iz = b; iz < end; ++iz) {
      const int64_t row = iz * x.n;
      const double pz = z.Value(static_cast<int>(iz));
      PlanarRowOutputs out{map.reason.data() + row, map.valid.data() + row,
                           map.stable.data() + row};
      if (options.visibility) out.visible = map.visible.data() + row;
      if (so) {
        out.tr = buf.data();
        out.det = out.tr + x.n;
        out.den = out.det + x.n;
      }
      PlanarRowKernel(t, e, x.min, x.Step(), x.n, pz, out);
      TallyRow(out.reason, out.stable, out.visible, x.n, &chunk);
      if (!so) continue;
      uint8_t* sampled = map.sampled_stable.data() + row;
      SampledStableScaledRow(2, out.tr, out.det, out.det, out.den, x.n, a, so->delay, sampled);
      for (int ix = 0; ix < x.n; ++ix) sampled[ix] &= out.valid[ix];
    }
    const std::lock_guard<std::mutex> lock(tally_mutex);
    tally.Add(chunk);
    if (stability_progress) stability_progress->Add((end - b) * x.n);
  });
  map.tally = tally;
  map.compute_seconds = Seconds(start);
  if (options.eigenvalues) {
    util::AssignLarge(&map.eig, n * 2, std::complex<double>(std::nan(""), std::nan("")));
    util::ParallelFor(n, map.threads_used, [&](int64_t b, int64_t end) {
      for (int64_t i = b; i < end; ++i) {
        if (!map.valid[i]) continue;
        double px, py, pz;
        map.Position(i, &px, &py, &pz);
        PlanarPoint(t, e, px, pz, nullptr, &map.eig[2 * i]);
      }
      progress.Add(end - b);
    });
  }
  return map;
}

StabilityMap RigMap(const geometry::Rig& truth, const geometry::Rig& estimate,
                    control::Reduction projection, const GridAxis& x, const GridAxis& y,
                    const GridAxis& z, const MapOptions& options) {
  options.Check();
  StabilityMap map;
  map.x = x;
  map.y = y;
  map.z = z;
  map.dim = 3;
  RequireMapFits(map);
  const int64_t n = map.Points();
  util::AssignLarge(&map.valid, n, uint8_t{0});
  util::AssignLarge(&map.stable, n, uint8_t{0});
  util::AssignLarge(&map.reason, n, uint8_t{0});
  VisibilityCamera cams[2];
  if (options.visibility) {
    map.visibility = ToVisibility(truth, options.image_margin_px, cams);
    map.image_margin_px = options.image_margin_px;
    util::AssignLarge(&map.visible, n, uint8_t{0});
  }
  const geometry::StereoViews<double> tv = geometry::MakeViews(truth, estimate);
  const geometry::StereoViews<double> ev = geometry::MakeViews(estimate);
  map.threads_used = util::ResolveThreads(options.threads);
  const int64_t rows = static_cast<int64_t>(y.n) * z.n;
  const int drop = control::DroppedRow(projection);
  const KernelViews tk = ToKernel(tv), ek = ToKernel(ev);
  Progress progress("stability map", n, options.progress);
  Progress* stability_progress = options.eigenvalues ? nullptr : &progress;
  const auto start = std::chrono::steady_clock::now();
  const SampledOptions* so = options.sampled_stability;
  if (so) {
    util::AssignLarge(&map.sampled_stable, n, uint8_t{0});
    map.sampled_stability_loop = *so;
  }
  const double a = so ? so->period * so->gain : 0.0;
  MapTally tally;
  std::mutex tally_mutex;
  util::ParallelFor(rows, map.threads_used, [&](int64_t b, int64_t end) {
    // Per chunk: the invariants of one row for the sampled kernel, and the chunk's counts.
    // (No pointer arithmetic on the empty buffer's null data() without the sampled model.)
    std::vector<double> buf(so ? 4 * static_cast<size_t>(x.n) : 0);
    double* const p = buf.data();
    const KernelInvariants inv =
        so ? KernelInvariants{p, p + x.n, p + 2 * x.n, p + 3 * x.n} : KernelInvariants{};
    MapTally chunk;
    for (int64_t row = b; row < end; ++row) {
      const double py = y.Value(static_cast<int>(row % y.n));
      const double pz = z.Value(static_cast<int>(row / y.n));
      RigRowOutputs out{map.reason.data() + row * x.n, map.valid.data() + row * x.n,
                        map.stable.data() + row * x.n};
      if (options.visibility) {
        out.visible = map.visible.data() + row * x.n;
        out.cameras = cams;
      }
      if (so) out.invariants = &inv;
      if (drop >= 0) {  // the vectorised kernel, every output in one pass
        RigDropRowKernel(tk, ek, drop, x.min, x.Step(), x.n, py, pz, out);
      } else {
        if (out.visible) VisibleRowKernel(cams, x.min, x.Step(), x.n, py, pz, out.visible);
        ReferenceRow(tv, ev, projection, x, py, pz, out);
      }
      TallyRow(out.reason, out.stable, out.visible, x.n, &chunk);
      if (so) {
        uint8_t* sampled = map.sampled_stable.data() + row * x.n;
        SampledStableScaledRow(3, inv.tr, inv.c2, inv.det, inv.d, x.n, a, so->delay, sampled);
        for (int ix = 0; ix < x.n; ++ix) sampled[ix] &= out.valid[ix];
      }
    }
    const std::lock_guard<std::mutex> lock(tally_mutex);
    tally.Add(chunk);
    if (stability_progress) stability_progress->Add((end - b) * x.n);
  });
  map.tally = tally;
  map.compute_seconds = Seconds(start);
  if (options.eigenvalues) {
    util::AssignLarge(&map.eig, n * 3, std::complex<double>(std::nan(""), std::nan("")));
    util::ParallelFor(n, map.threads_used, [&](int64_t b, int64_t end) {
      for (int64_t i = b; i < end; ++i) {
        if (!map.valid[i]) continue;
        double px, py, pz;
        map.Position(i, &px, &py, &pz);
        RigPoint(tv, ev, projection, Eigen::Vector3d(px, py, pz), nullptr, &map.eig[3 * i]);
      }
      progress.Add(end - b);
    });
  }
  return map;
}

}  // namespace vergence::stability

namespace vergence::stability {

StabilityMap ComputeMap(const MapProblem& p, const MapOptions& options) {
  if (p.planar) return PlanarMap(p.planar_problem, p.x, p.z, options);
  return RigMap(p.truth, p.estimate, p.projection, p.x, p.y, p.z, options);
}

StabilityMap PointsMap(const MapProblem& p, const std::vector<Eigen::Vector3d>& pts,
                       const MapOptions& o) {
  o.Check();
  const int64_t n = static_cast<int64_t>(pts.size());
  Require(n >= 1, Param("points") + ": expected at least one point");
  for (int64_t i = 0; i < n; ++i) {
    Require(pts[i].allFinite(),
            Param("points") + ": point " + std::to_string(i) + " is not finite");
    Require(!p.planar || pts[i].y() == 0,
            Param("points") + ": the planar problem has y = 0 (point " + std::to_string(i) + ")");
  }
  StabilityMap map;
  map.x = GridAxis{0, static_cast<double>(n - 1), static_cast<int>(n)};
  map.y = GridAxis{0, 0, 1};
  map.z = GridAxis{0, 0, 1};
  map.dim = p.planar ? 2 : 3;
  map.valid.assign(n, 0);
  map.stable.assign(n, 0);
  map.reason.assign(n, 0);
  VisibilityCamera cams[2];
  if (o.visibility) {
    map.visible.assign(n, 0);
    map.visibility =
        p.planar ? VisibilityTest::kInFront : ToVisibility(p.truth, o.image_margin_px, cams);
    map.image_margin_px = p.planar ? 0.0 : o.image_margin_px;
  }
  if (o.eigenvalues)
    map.eig.assign(static_cast<size_t>(n) * map.dim, {std::numeric_limits<double>::quiet_NaN(),
                                                      std::numeric_limits<double>::quiet_NaN()});
  map.threads_used = util::ResolveThreads(o.threads);
  const SampledOptions* so = o.sampled_stability;
  if (so) {
    map.sampled_stable.assign(n, 0);
    map.sampled_stability_loop = *so;
  }
  const PlanarFrames tf = MakePlanarFrames(p.planar_problem.truth);
  const PlanarFrames ef = MakePlanarFrames(p.planar_problem.estimate);
  geometry::StereoViews<double> tv, ev;
  if (!p.planar) {
    tv = geometry::MakeViews(p.truth, p.estimate);
    ev = geometry::MakeViews(p.estimate);
  }
  Progress progress("stability map", n, o.progress);
  const auto start = std::chrono::steady_clock::now();
  util::ParallelFor(n, map.threads_used, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      std::complex<double>* eig = o.eigenvalues ? &map.eig[map.dim * i] : nullptr;
      PointStatus status;
      double inv[4];  // tr N, c2 N, det N, den of M = N / den
      map.valid[i] = p.planar ? PlanarPoint(tf, ef, pts[i].x(), pts[i].z(), &map.stable[i], eig,
                                            &status, so ? inv : nullptr)
                              : RigPoint(tv, ev, p.projection, pts[i], &map.stable[i], eig, &status,
                                         so ? inv : nullptr);
      map.reason[i] = static_cast<uint8_t>(status);
      if (so && map.valid[i]) {
        SampledStableScaledRow(map.dim, &inv[0], &inv[1], &inv[2], &inv[3], 1,
                               so->period * so->gain, so->delay, &map.sampled_stable[i]);
      }
      if (!o.visibility) continue;
      if (p.planar) {
        map.visible[i] = status != PointStatus::kBehindCamera;
      } else {
        VisibleRowKernel(cams, pts[i].x(), 0.0, 1, pts[i].y(), pts[i].z(), &map.visible[i]);
      }
    }
    progress.Add(e - b);
  });
  progress.Finish();
  map.compute_seconds = Seconds(start);
  return map;
}

bool PointEigenvalues(const MapProblem& p, double x, double y, double z,
                      std::array<std::complex<double>, 3>* eig, int* dim) {
  *dim = p.planar ? 2 : 3;
  if (p.planar) {
    return PlanarPoint(MakePlanarFrames(p.planar_problem.truth),
                       MakePlanarFrames(p.planar_problem.estimate), x, z, nullptr, eig->data());
  }
  return RigPoint(geometry::MakeViews(p.truth, p.estimate), geometry::MakeViews(p.estimate),
                  p.projection, Eigen::Vector3d(x, y, z), nullptr, eig->data());
}

void ApplySampledModel(StabilityMap* map, const SampledOptions& options, int threads) {
  options.Check();
  VERGENCE_CHECK(!map->eig.empty(), "the sampled model needs the map's eigenvalues");
  const bool coefficients = !map->sampled_stable.empty();
  if (coefficients) {
    const SampledOptions& c = map->sampled_stability_loop;
    VERGENCE_CHECK(c.period == options.period && c.gain == options.gain &&
                       c.delay == options.delay && CoefficientTestCovers(options),
                   "sampled_stable was classified for another loop than ApplySampledModel's");
  }
  const int64_t n = map->Points();
  map->sampled = options;
  util::AssignLarge(&map->disc_stable, n, uint8_t{0});
  util::AssignLarge(&map->damping, n, static_cast<uint8_t>(Damping::kUnstable));
  util::AssignLarge(&map->max_root_modulus, n, std::numeric_limits<double>::quiet_NaN());
  const auto start = std::chrono::steady_clock::now();
  std::atomic<int64_t> disagreements{0};
  util::ParallelFor(n, util::ResolveThreads(threads), [&](int64_t b, int64_t e) {
    int64_t differ = 0;
    for (int64_t i = b; i < e; ++i) {
      if (!map->valid[i]) continue;
      const RootSummary s = AnalyseEigenvalues(options, &map->eig[i * map->dim], map->dim);
      const bool stable = coefficients ? map->sampled_stable[i] != 0 : s.stable;
      differ += stable != s.stable;
      map->disc_stable[i] = stable;
      map->damping[i] = static_cast<uint8_t>(stable ? s.shape : Damping::kUnstable);
      map->max_root_modulus[i] = s.max_modulus;
    }
    disagreements += differ;
  });
  map->sampled_disagreements = coefficients ? disagreements.load() : -1;
  map->sampled_seconds = Seconds(start);
}

namespace {
// The sampled map of ComputeSampledMap and ComputeSampledPoints: `compute` makes the map
// (a grid or points) with the options set here.
template <class Compute>
StabilityMap SampledMap(MapOptions options, const SampledOptions& loop, Compute compute) {
  loop.Check();
  options.eigenvalues = true;
  options.sampled_stability = CoefficientTestCovers(loop) ? &loop : nullptr;
  StabilityMap map = compute(options);
  ApplySampledModel(&map, loop, options.threads);
  return map;
}
}  // namespace

StabilityMap ComputeSampledMap(const MapProblem& problem, MapOptions options,
                               const SampledOptions& loop) {
  return SampledMap(options, loop, [&](const MapOptions& o) { return ComputeMap(problem, o); });
}

StabilityMap ComputeSampledPoints(const MapProblem& problem,
                                  const std::vector<Eigen::Vector3d>& points, MapOptions options,
                                  const SampledOptions& loop) {
  return SampledMap(options, loop,
                    [&](const MapOptions& o) { return PointsMap(problem, points, o); });
}

void ComputeGainMaps(const StabilityMap& map, const SampledOptions& options,
                     std::vector<double>* k_max, std::vector<double>* k_osc, int threads,
                     const GainBoundsOptions& bounds) {
  options.Check();
  VERGENCE_CHECK(!map.eig.empty(), "gain maps need the map's eigenvalues");
  const int64_t n = map.Points();
  k_max->assign(n, std::numeric_limits<double>::quiet_NaN());
  k_osc->assign(n, std::numeric_limits<double>::quiet_NaN());
  util::ParallelFor(n, util::ResolveThreads(threads), [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      if (!map.valid[i] || !map.stable[i]) {
        if (map.valid[i]) (*k_max)[i] = (*k_osc)[i] = 0.0;  // unstable for every gain > 0
        continue;
      }
      const GainBounds g = ComputeGainBounds(options, &map.eig[i * map.dim], map.dim, bounds);
      (*k_max)[i] = g.k_max;
      (*k_osc)[i] = g.k_osc;
    }
  });
}

}  // namespace vergence::stability
