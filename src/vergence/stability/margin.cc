#include "vergence/stability/margin.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <nlopt.hpp>

#include "vergence/geometry/perturb.h"
#include "vergence/stability/certify.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/stability/criteria.h"
#include "vergence/stability/sampled_kernel.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/grid.h"
#include "vergence/util/progress.h"
#include "vergence/util/suggest.h"
#include "vergence/util/units.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = util::kDegToRad;

double ParseScale(const std::string& text, const std::string& what, std::string* unit) {
  std::string t = text;
  if (t.size() > 3 && t.substr(t.size() - 3) == "deg") {
    t = t.substr(0, t.size() - 3);
    *unit = "deg";
  }
  const double v = ParseDouble(t, what);
  Require(v > 0, what + ": the scale must be > 0, got '" + text + "'");
  return v;
}

// The planar family at the scaled perturbation p, applied to `t` (the estimate's calibration):
// each parameter changed by scale × p, degrees to radians by `deg`. A template for the doubles
// of the margin search (ApplyFamily: deg = π/180) and the intervals of its proof (TruthOf: deg
// an enclosure of π/180).
template <class S, class Calibration>
void ApplyPlanarFamily(const PerturbationFamily& f, const std::vector<S>& p, const S& deg,
                       Calibration* t) {
  for (int j = 0; j < f.Dim(); ++j) {
    const S v = S(f.scales[j]) * p[j];
    switch (f.planar[j]) {
      case PlanarParameter::kInward:
        t->theta1 += v * deg;
        t->theta2 -= v * deg;
        break;
      case PlanarParameter::kTheta1:
        t->theta1 += v * deg;
        break;
      case PlanarParameter::kTheta2:
        t->theta2 += v * deg;
        break;
      case PlanarParameter::kBaseline:
        t->baseline += v;
        break;
    }
  }
}

}  // namespace

PerturbationFamily ParseFamily(const std::string& spec, const MapProblem& problem) {
  PerturbationFamily f;
  f.spec = spec;
  Require(!spec.empty(),
          Param("family") + ": expected e.g. inward, rot=1deg,trans=0.01 or CAM.PARAM=S");
  auto add = [&](const std::string& name, double scale, const std::string& unit) {
    Require(std::find(f.names.begin(), f.names.end(), name) == f.names.end(),
            Param("family") + ": parameter '" + name + "' given twice");
    f.names.push_back(name);
    f.scales.push_back(scale);
    f.units.push_back(unit);
    // The typed parameter, once (ApplyFamily only sets its value).
    if (problem.planar) {
      f.planar.push_back(name == "inward"   ? PlanarParameter::kInward
                         : name == "theta1" ? PlanarParameter::kTheta1
                         : name == "theta2" ? PlanarParameter::kTheta2
                                            : PlanarParameter::kBaseline);
    } else {
      f.parameters.push_back(geometry::ParseRigParameter(problem.estimate, name, 0));
    }
  };
  for (const std::string& entry : Split(spec, ',')) {
    const auto eq = entry.find('=');
    const std::string key = entry.substr(0, eq);
    const std::string val = eq == std::string::npos ? "" : entry.substr(eq + 1);
    std::string unit;
    auto scale = [&](const std::string& default_unit) {
      unit = default_unit;
      if (val.empty()) return 1.0;
      std::string u;
      const double s = ParseScale(val, "family " + key, &u);
      if (!u.empty()) unit = u;
      return s;
    };
    if (key == "inward" || key == "inward+") {
      add("inward", scale("deg"), "deg");
      f.one_sided = f.one_sided || key == "inward+";
      continue;
    }
    if (problem.planar) {
      if (key == "theta") {
        const double s = scale("deg");
        add("theta1", s, "deg");
        add("theta2", s, "deg");
      } else if (key == "theta1" || key == "theta2") {
        add(key, scale("deg"), "deg");
      } else if (key == "baseline") {
        add("baseline", scale("m"), "m");
      } else {
        throw InputError(
            Param("family") +
            ": for the planar problem expected inward, theta, theta1, "
            "theta2 or baseline, got '" +
            key + "'" +
            util::DidYouMean(key, {"inward", "inward+", "theta", "theta1", "theta2", "baseline"}));
      }
      continue;
    }
    const auto& cams = problem.estimate.cameras;
    if (key == "rot" || key == "trans" || key == "f") {
      const double s = scale(key == "rot" ? "deg" : key == "trans" ? "m" : "factor");
      Require(key != "rot" || unit == "deg", "family rot: give the scale in degrees (e.g. 1deg)");
      for (const auto& cam : cams) {
        if (key == "rot") {
          for (const char* p : {"yaw", "pitch", "roll"}) add(cam.name + "." + p, s, "deg");
        } else if (key == "trans") {
          for (const char* p : {"x", "y", "z"}) add(cam.name + "." + p, s, "m");
        } else {
          add(cam.name + ".f", s, "factor");
        }
      }
      continue;
    }
    Require(key.find('.') != std::string::npos,
            Param("family") + ": expected inward, rot=S, trans=S, f=S or CAM.PARAM=S, got '" +
                entry + "'" + util::DidYouMean(key, {"inward", "inward+", "rot", "trans", "f"}));
    geometry::RigParameter param;
    try {
      param = geometry::ParseRigParameter(problem.estimate, key, 0);
    } catch (const InputError& e) {
      throw InputError(Parameter{"family"}, e.message());
    }
    const std::string unit_of = geometry::Info(param.kind).unit;
    add(geometry::ParameterName(problem.estimate, param), scale(unit_of), unit_of);
  }
  Require(!f.one_sided || f.Dim() == 1, "family inward+ cannot be combined with other parameters");
  return f;
}

MapProblem ApplyFamily(const PerturbationFamily& f, const std::vector<double>& p,
                       const MapProblem& base) {
  MapProblem out = base;
  if (base.planar) {
    PlanarCalibration& t = out.planar_problem.truth;
    t = base.planar_problem.estimate;
    ApplyPlanarFamily(f, p, kDeg, &t);
    return out;
  }
  // The typed parameters (parsed once by ParseFamily) with this perturbation's values, in
  // user units: scale × p, and for a factor 1 + scale × p (p = 0 must mean "no change").
  std::vector<geometry::RigParameter> params = f.parameters;
  for (int j = 0; j < f.Dim(); ++j) {
    const geometry::ParameterInfo& info = geometry::Info(params[j].kind);
    params[j].value = (info.identity + f.scales[j] * p[j]) * info.to_si;
  }
  out.truth = geometry::Applied(base.estimate, params);
  return out;
}

namespace {

// Every margin evaluation visits every point of the region, so a region of more points than
// this would take days (and a typo like N = 1e8 on three axes asks for 1e24 points): refused
// before anything is allocated.
constexpr double kMaxRegionPoints = 1e6;

void RequireRegionSize(double count, const std::string& spec) {
  if (count <= kMaxRegionPoints) return;
  char n[32];
  std::snprintf(n, sizeof(n), "%.6g", count);
  throw InputError(Param("region") + " '" + spec + "': " + n +
                   " sample points; at most 1000000 are allowed (fewer samples per axis)");
}

}  // namespace

Region ParseRegion(const std::string& spec_in, int samples, bool planar,
                   const PointsReader& read_points) {
  Require(samples >= 1 && samples <= 100000, Param("region_samples") + ": must be in 1..100000");
  Region r;
  r.description = spec_in;
  std::string spec = spec_in;
  std::string kind = "box";
  const auto colon = spec.find(':');
  if (colon != std::string::npos && spec.rfind("x=", 0) != 0 && spec.rfind("y=", 0) != 0 &&
      spec.rfind("z=", 0) != 0) {
    kind = spec.substr(0, colon);
    spec = spec.substr(colon + 1);
  }
  if (kind == "point") {
    const std::vector<double> v = ParseDoubleList(spec, "region point", -1);
    Require(v.size() == 3 || (planar && v.size() == 2),
            "region point: expected x,y,z (planar: x,z), got '" + spec + "'");
    r.points.emplace_back(v[0], v.size() == 3 ? v[1] : 0.0, v.size() == 3 ? v[2] : v[1]);
  } else if (kind == "disc") {
    const std::vector<double> v = ParseDoubleList(spec, Param("region") + " disc", 3);
    Require(v[2] > 0, Param("region") + " disc: the radius must be > 0");
    RequireRegionSize(static_cast<double>(samples) * samples, spec_in);
    for (int i = 0; i < samples; ++i) {
      for (int k = 0; k < samples; ++k) {
        const double u = samples == 1 ? 0 : -1 + 2.0 * i / (samples - 1);
        const double w = samples == 1 ? 0 : -1 + 2.0 * k / (samples - 1);
        if (u * u + w * w <= 1 + 1e-12) r.points.emplace_back(v[0] + v[2] * u, 0, v[1] + v[2] * w);
      }
    }
  } else if (kind == "points") {
    Require(static_cast<bool>(read_points),
            Param("region") + ": points:FILE needs a point-list reader (io::ReadPointsCsv)");
    r.points = read_points(spec, planar);
  } else if (kind == "box") {
    GridAxis axes[3] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    bool seen[3] = {false, false, false};
    for (const std::string& part : Split(spec, ',')) {
      const auto eq = part.find('=');
      Require(eq == 1 && (part[0] == 'x' || part[0] == 'y' || part[0] == 'z'),
              Param("region") + ": expected x=A:B,y=C:D,z=E:F, got '" + part + "'");
      const int a = part[0] - 'x';
      std::vector<std::string> bounds = Split(part.substr(2), ':');
      Require(bounds.size() == 2 || bounds.size() == 3, Param("region") + " " + part.substr(0, 1) +
                                                            ": expected A:B or A:B:N, got '" +
                                                            part + "'");
      const std::string n = bounds.size() == 3 ? bounds[2] : std::to_string(samples);
      const double lo = ParseDouble(bounds[0], Param("region") + " " + part.substr(0, 1));
      const double hi = ParseDouble(bounds[1], Param("region") + " " + part.substr(0, 1));
      axes[a] = ParseGridAxis(bounds[0] + ":" + bounds[1] + ":" + (lo == hi ? "1" : n),
                              "region " + part.substr(0, 1));
      seen[a] = true;
    }
    Require(seen[0] && seen[2] && (seen[1] || planar),
            Param("region") + ": a box needs x, y and z ranges" +
                std::string(planar ? " (planar: x and z)" : ""));
    RequireRegionSize(static_cast<double>(axes[0].n) * axes[1].n * axes[2].n, spec_in);
    r.is_box = true;
    for (int a = 0; a < 3; ++a) {
      r.box_lo(a) = axes[a].min;
      r.box_hi(a) = axes[a].max;
    }
    for (int k = 0; k < axes[2].n; ++k) {
      for (int j = 0; j < axes[1].n; ++j) {
        for (int i = 0; i < axes[0].n; ++i) {
          r.points.emplace_back(axes[0].Value(i), axes[1].Value(j), axes[2].Value(k));
        }
      }
    }
  } else {
    throw InputError(Param("region") + ": unknown kind '" + kind +
                     "' (expected box, point, disc or points)" +
                     util::DidYouMean(kind, {"box", "point", "disc", "points"}));
  }
  // A disc sampled 2 x 2 has only its bounding square's corners, all outside it.
  Require(!r.points.empty(), Param("region") + " " + kind + ": no sample point falls inside '" +
                                 spec + "' with " + std::to_string(samples) +
                                 " region samples (use 1 or at least 3)");
  if (planar) {
    for (const auto& p : r.points) {
      Require(p.y() == 0,
              Param("region") + ": the planar problem lives in the x-z plane (y must be 0)");
    }
  }
  return r;
}

std::vector<std::string> MarginAlgorithms() { return {"direct", "isres", "crs", "mlsl"}; }

void MarginOptions::Check() const {
  util::ParseChoice("algorithm", algorithm, MarginAlgorithms());
  Require(global_evaluations >= 10, Param("evaluations") + ": must be >= 10");
  Require(local_evaluations >= 0, Param("local_evaluations") + ": must be >= 0");
  Require(radius_tolerance > 0 && radius_tolerance < 1, Param("tolerance") + ": must be in (0, 1)");
  Require(max_radius > 0, Param("max_radius") + ": must be > 0");
  Require(initial_radius > 0, "initial radius must be > 0");
  if (model == MarginModel::kSampled) sampled.Check();
}

namespace {

// The sampled point margin: its size is 1 − max |root| (a graded objective for the search),
// its sign the verdict, which for P control with a whole-sample delay is the eigenvalue-free
// coefficient test's on the invariants (tr, c2, det, den) of M = N / den, as in maps
// (sampled_kernel.h); the two differ only within rounding of |root| = 1, where the margin is
// then ±0 (stable: the smallest positive double).
double SampledMargin(const MarginOptions& o, const Complex* eig, int dim, const double* inv) {
  const RootSummary s = AnalyseEigenvalues(o.sampled, eig, dim);
  const double m = std::clamp(1.0 - s.max_modulus, -1.0, 1.0);
  if (!CoefficientTestCovers(o.sampled)) return m;
  uint8_t stable = 0;
  SampledStableScaledRow(dim, &inv[0], &inv[1], &inv[2], &inv[3], 1,
                         o.sampled.period * o.sampled.gain, o.sampled.delay, &stable);
  if (stable) return m > 0 ? m : std::numeric_limits<double>::min();
  return std::min(m, 0.0);
}

// Point margin for the planar problem.
double PlanarPointMargin(const PlanarFrames& t, const PlanarFrames& e, const Eigen::Vector3d& r,
                         const MarginOptions& o) {
  double J[4], H[4];
  if (!PlanarJacobians(t, e, r.x(), r.z(), J, H)) return -1.0;
  Eigen::Matrix2d j, h;
  j << J[0], J[1], J[2], J[3];
  h << H[0], H[1], H[2], H[3];
  if (o.model == MarginModel::kContinuous) {
    const double dj = j.determinant();
    if (!(std::abs(dj) > 0)) return -1.0;
    const Eigen::Matrix2d w = j.inverse() * h;  // ~ M⁻¹
    const double tr = w.trace(), det = w.determinant();
    const double disc = tr * tr / 4 - det;
    return disc >= 0 ? tr / 2 - std::sqrt(disc) : tr / 2;
  }
  const double dh = h.determinant();
  if (!(std::abs(dh) > 0)) return -1.0;
  const Eigen::Matrix2d m = j * h.inverse();  // similar to M = Ĵ⁻¹ J
  const auto ev = Eigenvalues2(m);
  const double inv[4] = {m.trace(), m.determinant(), m.determinant(), 1.0};
  return SampledMargin(o, ev.data(), 2, inv);
}

double RigPointMargin(const geometry::StereoViews<double>& tv,
                      const geometry::StereoViews<double>& ev, control::Reduction proj,
                      const Eigen::Vector3d& r, const MarginOptions& o) {
  ClosedLoop cl;
  if (!ComputeClosedLoop(tv, ev, proj, r, &cl)) return -1.0;
  if (o.model == MarginModel::kContinuous) {
    const Eigen::Matrix3d w = cl.W();
    if (!w.allFinite()) return -1.0;
    const auto e = Eigenvalues3(w);
    return e[0].real();
  }
  const auto e = Eigenvalues3(cl.M());
  double inv[4];
  ScaledInvariants(cl, inv);
  return SampledMargin(o, e.data(), 3, inv);
}

// Calls f(k, margin) for every region point k.
template <typename F>
void ForEachPointMargin(const MapProblem& p, const Region& region, const MarginOptions& o, F&& f) {
  if (p.planar) {
    const PlanarFrames t = MakePlanarFrames(p.planar_problem.truth);
    const PlanarFrames e = MakePlanarFrames(p.planar_problem.estimate);
    for (size_t k = 0; k < region.points.size(); ++k) {
      f(k, PlanarPointMargin(t, e, region.points[k], o));
    }
  } else {
    const auto tv = geometry::MakeViews(p.truth, p.estimate);
    const auto ev = geometry::MakeViews(p.estimate);
    for (size_t k = 0; k < region.points.size(); ++k) {
      f(k, RigPointMargin(tv, ev, p.projection, region.points[k], o));
    }
  }
}

}  // namespace

double RegionMargin(const MapProblem& p, const Region& region, const MarginOptions& o,
                    int64_t* unstable_points) {
  double m = std::numeric_limits<double>::infinity();
  int64_t unstable = 0;
  ForEachPointMargin(p, region, o, [&](size_t, double v) {
    m = std::min(m, v);
    unstable += !(v > 0);
  });
  if (unstable_points) *unstable_points = unstable;
  return m;
}

std::vector<double> PointMargins(const MapProblem& p, const Region& region,
                                 const MarginOptions& o) {
  std::vector<double> out(region.points.size());
  ForEachPointMargin(p, region, o, [&](size_t k, double v) { out[k] = v; });
  return out;
}

namespace {

// The worst case on the sphere |p| = radius; each evaluation is counted into `progress`
// (when given).
WorstCase SearchSphere(const MapProblem& base, const Region& region,
                       const PerturbationFamily& family, double radius, const MarginOptions& o,
                       Progress* progress) {
  const int m = family.Dim();
  WorstCase w;
  w.radius = radius;
  auto to_p = [&](const double* u) {
    std::vector<double> p(m);
    double n = 0;
    for (int j = 0; j < m; ++j) n += u[j] * u[j];
    n = std::sqrt(n);
    for (int j = 0; j < m; ++j) p[j] = n > 1e-12 ? radius * u[j] / n : (j == 0 ? radius : 0.0);
    return p;
  };
  auto evaluate = [&](const std::vector<double>& p) {
    ++w.evaluations;
    if (progress) progress->Add();
    return RegionMargin(ApplyFamily(family, p, base), region, o);
  };
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_p;
  auto consider = [&](const std::vector<double>& p, double v) {
    if (v < best) {
      best = v;
      best_p = p;
    }
  };
  if (m == 1) {
    for (double s : family.one_sided ? std::vector<double>{1.0} : std::vector<double>{1.0, -1.0}) {
      const std::vector<double> p{s * radius};
      consider(p, evaluate(p));
    }
  } else {
    auto objective = [](unsigned n, const double* u, double*, void* data) {
      auto* f = static_cast<std::function<double(const double*)>*>(data);
      return (*f)(u);
    };
    std::function<double(const double*)> fn = [&](const double* u) {
      const std::vector<double> p = to_p(u);
      const double v = evaluate(p);
      consider(p, v);
      return v;
    };
    nlopt::srand(o.seed);
    nlopt::algorithm alg = o.algorithm == "isres"  ? nlopt::GN_ISRES
                           : o.algorithm == "crs"  ? nlopt::GN_CRS2_LM
                           : o.algorithm == "mlsl" ? nlopt::G_MLSL_LDS
                                                   : nlopt::GN_DIRECT_L;
    nlopt::opt global(alg, m);
    global.set_lower_bounds(std::vector<double>(m, -1.0));
    global.set_upper_bounds(std::vector<double>(m, 1.0));
    global.set_min_objective(objective, &fn);
    global.set_maxeval(o.global_evaluations);
    global.set_stopval(-1.0);  // nothing is worse than an unseen point
    if (alg == nlopt::G_MLSL_LDS) {
      nlopt::opt local(nlopt::LN_BOBYQA, m);
      local.set_maxeval(std::max(20, o.local_evaluations / 10));
      local.set_xtol_rel(1e-6);
      global.set_local_optimizer(local);
    }
    std::vector<double> u(m, 0.0);
    u[0] = 0.5;  // start off the centre (the centre maps to e1)
    double fmin = 0;
    try {
      global.optimize(u, fmin);
    } catch (const std::exception&) {
      // NLopt signals budget exhaustion or a stop value as results, other failures as
      // exceptions; the best point seen so far is kept either way.
    }
    if (o.local_evaluations > 0 && !best_p.empty()) {
      nlopt::opt local(nlopt::LN_BOBYQA, m);
      local.set_lower_bounds(std::vector<double>(m, -1.0));
      local.set_upper_bounds(std::vector<double>(m, 1.0));
      local.set_min_objective(objective, &fn);
      local.set_maxeval(o.local_evaluations);
      local.set_xtol_rel(1e-8);
      local.set_stopval(-1.0);
      std::vector<double> u0(m);
      for (int j = 0; j < m; ++j) u0[j] = best_p[j] / radius;
      try {
        local.optimize(u0, fmin);
      } catch (const std::exception&) {
      }
    }
  }
  w.p = best_p;
  int64_t unstable = 0;
  w.margin = RegionMargin(ApplyFamily(family, best_p, base), region, o, &unstable);
  w.unstable_fraction =
      region.points.empty() ? 0.0 : static_cast<double>(unstable) / region.points.size();
  return w;
}

}  // namespace

WorstCase WorstCaseAtRadius(const MapProblem& base, const Region& region,
                            const PerturbationFamily& family, double radius,
                            const MarginOptions& o) {
  o.Check();
  Require(family.Dim() >= 1, Param("family") + ": no parameters");
  const int64_t budget =
      family.Dim() == 1 ? (family.one_sided ? 1 : 2) : o.global_evaluations + o.local_evaluations;
  Progress progress("margin evaluations", budget, o.progress);
  WorstCase w = SearchSphere(base, region, family, radius, o, &progress);
  progress.SetTotal(progress.Done());  // a search may stop before its budget
  return w;
}

MarginResult LargestStableRadius(const MapProblem& base, const Region& region,
                                 const PerturbationFamily& family, const MarginOptions& o) {
  o.Check();
  Require(!region.points.empty(), Param("region") + ": no points");
  const auto start = std::chrono::steady_clock::now();
  MarginResult res;
  res.nominal_margin =
      RegionMargin(ApplyFamily(family, std::vector<double>(family.Dim(), 0.0), base), region, o);
  res.evaluations = 1;
  // The progress counts the radii searched. Bisecting [lo, hi] to the tolerance takes
  // about log2((hi - lo) / (tol lo)) steps (a bracket [r, 1.5 r] while lo is not known).
  Progress progress("margin radii", 1, o.progress);
  auto done = [&] {
    progress.SetTotal(progress.Done());
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return res;
  };
  if (!(res.nominal_margin > 0)) {
    res.message = "the region is not stable even with exact calibration: margin 0";
    return done();
  }
  // Bracket with geometric steps of 1.5 (fine enough not to step over a narrow window
  // of instability), then bisect.
  double lo = 0, hi = std::min(o.initial_radius, o.max_radius);
  bool bracketed = false;
  auto search = [&](double radius) {
    const WorstCase w = SearchSphere(base, region, family, radius, o, nullptr);
    res.evaluations += w.evaluations;
    progress.Add();
    // Relative width of the interval left after this step.
    const double width = bracketed && lo > 0 ? 0.5 * (hi - lo) / lo : 0.5;
    const int64_t bisection =
        static_cast<int64_t>(std::ceil(std::log2(std::max(1.0, width / o.radius_tolerance))));
    progress.SetTotal(progress.Done() + (bracketed ? 0 : 1) + bisection);
    return w;
  };
  WorstCase at_hi = search(hi);
  while (at_hi.margin > 0) {
    lo = hi;
    hi *= 1.5;
    if (hi > o.max_radius) {
      res.unbounded = true;
      res.largest_radius = o.max_radius;
      res.worst = at_hi;
      res.message = "stable up to the search limit max_radius";
      return done();
    }
    at_hi = search(hi);
  }
  bracketed = true;
  while (hi - lo > o.radius_tolerance * hi) {
    const double mid = 0.5 * (lo + hi);
    const WorstCase w = search(mid);
    ++res.bisection_steps;
    if (w.margin > 0) {
      lo = mid;
    } else {
      hi = mid;
      at_hi = w;
    }
  }
  res.largest_radius = lo;
  res.worst = at_hi;
  res.message = "converged: radius within a relative " + std::to_string(o.radius_tolerance);
  return done();
}

void CertifiedMarginOptions::Check() const {
  Require(relative_gap > 0 && relative_gap < 1, "certify gap: expected a fraction in (0, 1)");
  Require(max_boxes >= 1, "certify boxes: expected at least 1");
}

namespace {

// A box of the branch and bound: the region part (x, z) and the perturbation part.
struct MarginBox {
  Interval r[3];  // the region part: x, y, z
  std::vector<Interval> p;
};

// Planar problems, or rigs with a drop-row reduction and a family of the parameters
// Certifier::RigTruthBox takes.
void RequireCertifiable(const MapProblem& base, const PerturbationFamily& family) {
  if (base.planar) return;
  std::string why;
  const bool reduction = CanCertify(base, &why);
  Require(reduction, why);
  const bool kinds = Certifier::SupportsRigParameters(family.parameters, &why);
  Require(kinds, why);
}

// The smallest |p| over a perturbation box (its point nearest the origin), rounded down.
double MinNorm(const std::vector<Interval>& p) {
  double s = 0;
  for (const Interval& v : p) {
    const double d = v.lo > 0 ? v.lo : v.hi < 0 ? -v.hi : 0.0;
    s += d * d;
  }
  return std::sqrt(s) * (1 - 1e-15);
}

// The true planar calibration of a perturbation box (family applied in interval arithmetic:
// degrees times an enclosure of π/180).
Certifier::PlanarIntervalCalibration TruthOf(const PerturbationFamily& f,
                                             const std::vector<Interval>& p,
                                             const PlanarCalibration& est) {
  const Interval deg(NextDown(kDeg), NextUp(kDeg));
  Certifier::PlanarIntervalCalibration t{est.baseline, est.theta1, est.theta2};
  ApplyPlanarFamily(f, p, deg, &t);
  return t;
}

CertifyOptions CertifyOptionsOf(const MarginOptions& o) {
  CertifyOptions c;
  c.threads = 1;
  if (o.model == MarginModel::kSampled) {
    c.sampled = true;
    c.sampled_options = o.sampled;
  }
  return c;
}

}  // namespace

bool ProveStableBall(const MapProblem& base, const Region& region, const PerturbationFamily& family,
                     double radius, const MarginOptions& o, int64_t max_boxes, int64_t* boxes) {
  RequireCertifiable(base, family);
  const Certifier certifier(base, CertifyOptionsOf(o));
  const int m = family.Dim();
  const Interval ball_axis(family.one_sided ? 0.0 : -radius, radius);
  std::vector<MarginBox> stack;
  if (region.is_box) {
    stack.push_back({{Interval(region.box_lo.x(), region.box_hi.x()),
                      Interval(region.box_lo.y(), region.box_hi.y()),
                      Interval(region.box_lo.z(), region.box_hi.z())},
                     std::vector<Interval>(m, ball_axis)});
  } else {
    for (const Eigen::Vector3d& r : region.points) {
      stack.push_back({{Interval(r.x()), Interval(r.y()), Interval(r.z())},
                       std::vector<Interval>(m, ball_axis)});
    }
  }
  double region_scale = 1e-300;
  for (int a = 0; a < 3; ++a) {
    region_scale = std::max(region_scale, region.box_hi(a) - region.box_lo(a));
  }
  // SI units per scaled unit of each rig parameter (degrees: an enclosure of π/180).
  std::vector<Interval> to_si(m, Interval(1.0));
  for (int j = 0; j < m && !base.planar; ++j) {
    const double f = geometry::Info(family.parameters[j].kind).to_si;
    to_si[j] =
        Interval(family.scales[j]) * (f == 1.0 ? Interval(1.0) : Interval(NextDown(f), NextUp(f)));
  }
  int64_t count = 0;
  bool proved = true;
  std::vector<Interval> values(m);
  while (!stack.empty()) {
    MarginBox b = std::move(stack.back());
    stack.pop_back();
    if (m > 1 && MinNorm(b.p) > radius) continue;  // outside the ball
    if (++count > max_boxes) {
      proved = false;
      break;
    }
    CellLabel l;
    if (base.planar) {
      l = certifier.PlanarBox(TruthOf(family, b.p, base.planar_problem.estimate), b.r[0], b.r[2]);
    } else {
      for (int j = 0; j < m; ++j) values[j] = to_si[j] * b.p[j];
      l = certifier.RigTruthBox(family.parameters, values, b.r[0], b.r[1], b.r[2]);
    }
    if (l == CellLabel::kProvedStable) continue;
    if (l != CellLabel::kUndecided) {
      proved = false;  // a part proved unstable or unseen: not provable at this radius
      break;
    }
    // Split the widest side: the region's relative to its size, the perturbation's in the
    // family's scaled units (so that a small ball splits the region first).
    int which = 0;  // 0..2: the region's x, y, z; 3 + j: p_j
    double widest = -1;
    for (int a = 0; a < 3; ++a) {
      const double w = region.is_box ? b.r[a].Width() / region_scale : 0.0;
      if (w > widest) {
        widest = w;
        which = a;
      }
    }
    for (int j = 0; j < m; ++j) {
      const double w = b.p[j].Width();
      if (w > widest) {
        widest = w;
        which = 3 + j;
      }
    }
    if (!(widest > 1e-12)) {  // nothing left to split: cannot be proved
      proved = false;
      break;
    }
    MarginBox lo = b, hi = std::move(b);
    Interval& side_lo = which < 3 ? lo.r[which] : lo.p[which - 3];
    Interval& side_hi = which < 3 ? hi.r[which] : hi.p[which - 3];
    const double mid = side_lo.Mid();
    side_lo.hi = mid;
    side_hi.lo = mid;
    stack.push_back(std::move(lo));
    stack.push_back(std::move(hi));
  }
  if (boxes) *boxes += count;
  return proved;
}

CertifiedMargin CertifyMargin(const MapProblem& base, const Region& region,
                              const PerturbationFamily& family, const MarginOptions& o,
                              const CertifiedMarginOptions& c) {
  o.Check();
  c.Check();
  RequireCertifiable(base, family);
  if (o.model == MarginModel::kSampled) {
    Require(CoefficientTestCovers(o.sampled),
            Param("certify") +
                " with the sampled model: P control with a whole-sample delay and an ideal robot");
  }
  Require(!region.points.empty(), Param("region") + ": no points");
  const auto start = std::chrono::steady_clock::now();
  CertifiedMargin out;
  out.search = LargestStableRadius(base, region, family, o);
  out.rho_hi_found = !out.search.unbounded && out.search.nominal_margin > 0;
  out.rho_hi = out.search.unbounded ? o.max_radius : out.search.worst.radius;
  out.worst_p = out.search.worst.p;
  const auto proofs = std::chrono::steady_clock::now();
  if (!(out.search.nominal_margin > 0)) {
    out.rho_hi = 0;
    out.message = "the region is not stable even with exact calibration: margin 0";
  } else {
    double lo = 0, hi = out.rho_hi;
    ++out.proofs;
    if (!ProveStableBall(base, region, family, 0.0, o, c.max_boxes, &out.boxes)) {
      out.message = "the exact calibration could not be proved stable over the region";
    } else {
      // Nothing proved above a millionth of ρ_hi counts as ρ_lo = 0 (the box budget is too
      // small for the region and the family's dimension).
      const double floor = 1e-6 * out.rho_hi;
      while (hi - lo > c.relative_gap * hi && hi > floor) {
        const double mid = 0.5 * (lo + hi);
        ++out.proofs;
        if (ProveStableBall(base, region, family, mid, o, c.max_boxes, &out.boxes)) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      out.message = hi > floor ? "bisection on the proved radius to a relative " +
                                     std::to_string(c.relative_gap)
                               : "no radius above 1e-6 of rho_hi proved within certify_boxes";
    }
    out.rho_lo = lo;
  }
  out.gap = out.rho_hi - out.rho_lo;
  out.relative_gap = out.rho_hi > 0 ? out.gap / out.rho_hi : 0.0;
  const auto end = std::chrono::steady_clock::now();
  out.proof_seconds = std::chrono::duration<double>(end - proofs).count();
  out.seconds = std::chrono::duration<double>(end - start).count();
  return out;
}

}  // namespace vergence::stability
