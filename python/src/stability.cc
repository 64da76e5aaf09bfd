// The stability analysis (stability/): the planar problem, the closed-loop matrix M, maps
// over grids and point arrays (continuous, sampled, probability of stability), the analytic
// bounds, gain bounds and margins. Results are NumPy arrays that own the library's result
// vectors (common.h: Own), built once per column.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common.h"
#include "vergence/io/covariance_json.h"
#include "vergence/io/json_text.h"
#include "vergence/io/points_csv.h"
#include "vergence/report/map_output.h"
#include "vergence/report/summary_json.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/stability/compare.h"
#include "vergence/stability/criteria.h"
#include "vergence/stability/margin.h"
#include "vergence/stability/probability.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/parallel.h"
#include "vergence/util/statistics.h"
#include "vergence/util/suggest.h"
#include "vergence/util/units.h"

namespace vergence::python {
namespace {

using stability::MapProblem;
using stability::StabilityMap;
using util::kDegToRad;

bool SampledModel(const std::string& model) {
  return util::ParseChoice("model", model, {"continuous", "sampled"}) == 1;
}

geometry::RigCovariance CovarianceFrom(const py::handle& obj) {
  if (py::isinstance<py::str>(obj)) {
    const std::string path = obj.cast<std::string>();
    return io::ReadCovariance(path);
  }
  return obj.cast<geometry::RigCovariance>();
}

// The library's map at arbitrary points (stability::PointsMap, or ComputeSampledPoints under
// a sampled loop) from an (N, 3) array.
StabilityMap PointsMap(const MapProblem& p, const Points& pts, const stability::MapOptions& o,
                       const stability::SampledOptions* sampled) {
  std::vector<Eigen::Vector3d> points(static_cast<size_t>(pts.rows()));
  for (Eigen::Index i = 0; i < pts.rows(); ++i) points[i] = pts.row(i).transpose();
  return sampled ? stability::ComputeSampledPoints(p, points, o, *sampled)
                 : stability::PointsMap(p, points, o);
}

// The arrays of a map (moved out of `map`), shaped `shape` (grid: (nz, ny, nx); points: (N,)).
void AddMapArrays(StabilityMap* map, const std::vector<py::ssize_t>& shape, py::dict* out) {
  auto with = [&](py::ssize_t last) {
    std::vector<py::ssize_t> s = shape;
    s.push_back(last);
    return s;
  };
  const int dim = map->dim;
  (*out)["valid"] = OwnFlags(std::move(map->valid), shape);
  (*out)["stable"] = OwnFlags(std::move(map->stable), shape);
  if (!map->eig.empty()) (*out)["eigenvalues"] = Own(std::move(map->eig), with(dim));
  if (map->HasSampled()) {
    (*out)["disc_stable"] = OwnFlags(std::move(map->disc_stable), shape);
    (*out)["damping"] = Own(std::move(map->damping), shape);
    (*out)["max_root_modulus"] = Own(std::move(map->max_root_modulus), shape);
  }
}

std::vector<double> AxisValues(const GridAxis& a) {
  std::vector<double> v(a.n);
  for (int i = 0; i < a.n; ++i) v[i] = a.Value(i);
  return v;
}

py::dict StabilityMapPy(const py::object& truth, const py::object& estimate, const py::object& x,
                        const py::object& y, const py::object& z, const py::object& points,
                        const std::string& cameras, const std::string& reduction,
                        const std::string& model, double period, int delay, double gain,
                        double integral_gain, const py::object& covariance, int samples,
                        uint64_t seed, bool eigenvalues, int threads) {
  MapProblem p = ProblemFrom(truth, estimate, cameras, reduction);
  const bool sampled = SampledModel(model);
  stability::SampledOptions so;
  if (sampled) so = Sampled(period, delay, gain, integral_gain);
  const bool on_points = !points.is_none();
  Points pts;
  if (on_points) {
    Require(x.is_none() && y.is_none() && z.is_none(), "give either points or the grid x, y, z");
    bool single = false;
    pts = Points3(points.cast<PointArray>(), &single);
  } else {
    SetGrid(&p, x, y, z);
  }
  geometry::RigCovariance cov;
  const bool with_cov = !covariance.is_none();
  if (with_cov) {
    Require(!p.planar, "covariance: probability maps are for rigs");
    Require(!on_points, "covariance: probability maps need a grid (x, y, z), not points");
    cov = CovarianceFrom(covariance);
    Require(estimate.is_none() || estimate.is(truth),
            "covariance draws the true rigs around the estimate: pass the estimate only");
  }
  stability::MapOptions mo;
  mo.threads = threads;
  mo.eigenvalues = eigenvalues;
  StabilityMap map;
  stability::ProbabilityMap prob;
  {
    py::gil_scoped_release release;
    const stability::SampledOptions* loop = sampled ? &so : nullptr;
    map = on_points ? PointsMap(p, pts, mo, loop)
          : loop    ? stability::ComputeSampledMap(p, mo, so)
                    : stability::ComputeMap(p, mo);
    if (with_cov) {
      stability::ProbabilityOptions po;
      po.samples = samples;
      po.seed = seed;
      po.threads = threads;
      prob = stability::StabilityProbability(p, cov, po, sampled ? &so : nullptr);
      // As the CLI writes p_stable: NaN where M is undefined at the estimate.
      for (size_t i = 0; i < prob.p_stable.size(); ++i) {
        if (!map.valid[i]) prob.p_stable[i] = NAN;
      }
    }
  }
  const nlohmann::json probability =
      with_cov ? report::ProbabilityJson(prob,
                                         py::isinstance<py::str>(covariance)
                                             ? covariance.cast<std::string>()
                                             : std::string("(array)"),
                                         cov.parameters, seed)
               : nlohmann::json();
  nlohmann::json summary = report::StabilityMapJson(map, ProblemInputs(p, model), probability);
  if (on_points) summary["grid"] = {{"points", pts.rows()}};  // not a grid: the point count
  py::dict out;
  out["summary"] = ToPython(summary);
  std::vector<py::ssize_t> shape;
  if (on_points) {
    shape = {static_cast<py::ssize_t>(pts.rows())};
    out["points"] = points;
  } else {
    shape = {p.z.n, p.y.n, p.x.n};
    out["x"] = Own(AxisValues(p.x), {p.x.n});
    out["y"] = Own(AxisValues(p.y), {p.y.n});
    out["z"] = Own(AxisValues(p.z), {p.z.n});
  }
  out["shape"] = py::tuple(py::cast(shape));
  out["compute_seconds"] = map.compute_seconds;
  out["threads_used"] = map.threads_used;
  AddMapArrays(&map, shape, &out);
  if (with_cov) {
    out["p_stable"] = Own(std::move(prob.p_stable), shape);
    if (sampled) out["p_disc_stable"] = Own(std::move(prob.p_disc_stable), shape);
    out["samples"] = prob.samples;
    out["max_standard_error"] = prob.max_standard_error;
  }
  return out;
}

const char* const kMapDoc = R"doc(Stability map of the servo loop over a grid or at points.

truth: a vergence.Planar (the paper's planar problem; then no estimate) or the true rig
  (vergence.Rig, the cameras that measure); estimate: the controller's rig (None: exact
  calibration, truth itself). Rigs with more cameras: cameras="A,B".
Grid: x, y, z each "MIN:MAX:N" (as the CLI's --x), (MIN, MAX, N) or a number (a fixed
  coordinate: the CLI's --plane/--at); planar maps take x and z only (y = 0). Or points: an
  (N, 3) array of set points in W (metres). Grid order as the CLI's CSV: arrays are shaped
  (nz, ny, nx) (index (iz * ny + iy) * nx + ix), point arrays (N,).
reduction: drop1..drop4, position, full. model: "continuous" or "sampled" (also the loop
  sampled every `period` s with `delay` samples of delay, gain k = `gain` 1/s, integral gain
  k2; as --model sampled). covariance: a rig file written by calibrate (path) or a
  vergence.Covariance: draws `samples` true rigs around the estimate (seed `seed`) and
  returns p_stable (and p_disc_stable with model="sampled") as the CLI's CSV has them:
  p_stable NaN where M is undefined at the estimate, p_disc_stable 0 there.
eigenvalues: also the eigenvalues of M (complex, sorted by real part; NaN where not valid;
  always with model="sampled"). threads: 0 = all cores. The GIL is released while it runs.

Returns a dict: valid, stable (bool), eigenvalues (complex, shape + (dim,)), disc_stable,
damping (0 overdamped, 1 underdamped, 2 unstable), max_root_modulus (sampled), p_stable,
p_disc_stable (covariance), x, y, z (axis samples) or points, shape, compute_seconds (the
stability pass alone), threads_used, and summary: the CLI's vergence.stability-map/1 JSON
summary as a dict (inputs without file names).)doc";

py::dict ClosedLoopPy(const py::object& truth, const py::object& estimate, const Eigen::Vector3d& r,
                      const std::string& reduction, const std::string& cameras) {
  const MapProblem p = ProblemFrom(truth, estimate, cameras, reduction);
  py::dict out;
  if (p.planar) {
    Require(r.y() == 0, "r: the planar problem has y = 0");
    double nn[4], d;
    const bool ok = stability::PlanarClosedLoop(
        stability::MakePlanarFrames(p.planar_problem.truth),
        stability::MakePlanarFrames(p.planar_problem.estimate), r.x(), r.z(), nn, &d);
    out["valid"] = ok;
    if (!ok) return out;
    Eigen::Matrix2d n;
    n << nn[0], nn[1], nn[2], nn[3];
    const Eigen::Matrix2d m = n / d;
    const auto e = stability::Eigenvalues2(m);
    out["M"] = m;
    out["N"] = n;
    out["d"] = d;
    out["eigenvalues"] = std::vector<std::complex<double>>(e.begin(), e.end());
    out["stable"] = stability::StableScaled2(nn[0], nn[1], nn[2], nn[3], d);
    return out;
  }
  stability::ClosedLoop cl;
  const bool ok =
      stability::ComputeClosedLoop(geometry::MakeViews(p.truth, p.estimate),
                                   geometry::MakeViews(p.estimate), p.projection, r, &cl);
  out["valid"] = ok;
  if (!ok) return out;
  const auto e = stability::Eigenvalues3(cl.M());
  out["M"] = Eigen::Matrix3d(cl.M());
  out["S"] = cl.S;
  out["T"] = cl.T;
  out["N"] = cl.N;
  out["d"] = cl.d;
  out["r_hat"] = cl.r_hat;
  out["eigenvalues"] = std::vector<std::complex<double>>(e.begin(), e.end());
  out["stable"] = stability::StableScaled3(cl.N, cl.d);
  return out;
}

py::dict CompareBoundsPy(double baseline, double alpha_deg, const py::object& x,
                         const py::object& z, bool eigenvalues, int threads) {
  stability::CompareBoundsOptions o;
  o.baseline = baseline;
  o.alpha = alpha_deg * kDegToRad;
  o.x = AxisFrom(x, "x");
  o.z = AxisFrom(z, "z");
  o.map.threads = threads;
  o.map.eigenvalues = eigenvalues;
  o.Check();
  stability::CompareBoundsResult r;
  {
    py::gil_scoped_release release;
    r = stability::CompareBounds(o);
  }
  py::dict out;
  out["summary"] = ToPython(report::CompareBoundsJson(r, o));
  const std::vector<py::ssize_t> shape = {o.z.n, 1, o.x.n};
  out["analytic"] = OwnFlags(std::move(r.analytic), shape);
  out["x"] = Own(AxisValues(o.x), {o.x.n});
  out["z"] = Own(AxisValues(o.z), {o.z.n});
  out["shape"] = py::tuple(py::cast(shape));
  AddMapArrays(&r.map, shape, &out);
  return out;
}

py::dict GainBoundsPy(const py::object& truth, const py::object& estimate, const py::object& point,
                      const py::object& x, const py::object& y, const py::object& z,
                      const std::string& cameras, const std::string& reduction, double period,
                      int delay, double integral_gain, int threads) {
  MapProblem p = ProblemFrom(truth, estimate, cameras, reduction);
  const stability::SampledOptions so = Sampled(period, delay, 1.0, integral_gain);
  py::dict out;
  if (!point.is_none()) {
    Require(x.is_none() && y.is_none() && z.is_none(), "give either point or the grid x, y, z");
    const auto r = point.cast<std::vector<double>>();
    Require(r.size() == 3, "point: expected x, y, z (m)");
    Require(!p.planar || r[1] == 0, "point: the planar problem has y = 0");
    std::array<std::complex<double>, 3> eig;
    int dim = 0;
    const bool valid = stability::PointEigenvalues(p, r[0], r[1], r[2], &eig, &dim);
    Require(valid,
            "point: M is undefined there (behind a camera or a rank-deficient "
            "triangulation)");
    bool cont_stable = true;
    for (int k = 0; k < dim; ++k) cont_stable = cont_stable && eig[k].real() > 0;
    stability::GainBounds g;
    if (cont_stable) g = stability::ComputeGainBounds(so, eig.data(), dim);
    const std::vector<std::complex<double>> e(eig.begin(), eig.begin() + dim);
    out["summary"] = ToPython(report::GainBoundsPointJson({r[0], r[1], r[2]}, so, e, cont_stable, g,
                                                          ProblemInputs(p, "sampled")));
    out["k_max"] = g.k_max;
    out["k_osc"] = g.k_osc;
    out["k_max_unbounded"] = g.k_max_unbounded;
    out["continuous_stable"] = cont_stable;
    out["eigenvalues"] = e;
    return out;
  }
  SetGrid(&p, x, y, z);
  stability::MapOptions mo;
  mo.threads = threads;
  mo.eigenvalues = true;
  StabilityMap map;
  std::vector<double> k_max, k_osc;
  double secs = 0;
  {
    py::gil_scoped_release release;
    map = stability::ComputeMap(p, mo);
    const auto start = std::chrono::steady_clock::now();
    stability::ComputeGainMaps(map, so, &k_max, &k_osc, threads);
    secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::vector<double> finite;
  for (double v : k_max) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  const double kmin = finite.empty() ? NAN : *std::min_element(finite.begin(), finite.end());
  const double kmed = util::UpperMedian(finite);
  out["summary"] =
      ToPython(report::GainBoundsMapJson(map, so, kmin, kmed, secs, ProblemInputs(p, "sampled")));
  const std::vector<py::ssize_t> shape = {p.z.n, p.y.n, p.x.n};
  out["x"] = Own(AxisValues(p.x), {p.x.n});
  out["y"] = Own(AxisValues(p.y), {p.y.n});
  out["z"] = Own(AxisValues(p.z), {p.z.n});
  out["shape"] = py::tuple(py::cast(shape));
  out["k_max"] = Own(std::move(k_max), shape);
  out["k_osc"] = Own(std::move(k_osc), shape);
  AddMapArrays(&map, shape, &out);
  return out;
}

py::dict MarginPy(const py::object& estimate, const std::string& family_spec,
                  const py::object& region_spec, int region_samples, const py::object& radius,
                  const std::string& cameras, const std::string& reduction,
                  const std::string& model, double period, int delay, double gain,
                  double integral_gain, const std::string& algorithm, int evaluations,
                  int local_evaluations, double tolerance, double max_radius, uint64_t seed) {
  stability::MapProblem base;
  if (py::isinstance<Planar>(estimate)) {
    base.planar = true;
    // The margin perturbs the truth away from the estimate: start at exact calibration.
    base.planar_problem = estimate.cast<const Planar&>().problem;
    base.planar_problem.truth = base.planar_problem.estimate;
  } else {
    base = ProblemFrom(estimate, py::none(), cameras, reduction);
  }
  stability::MarginOptions o;
  o.model =
      SampledModel(model) ? stability::MarginModel::kSampled : stability::MarginModel::kContinuous;
  if (o.model == stability::MarginModel::kSampled) {
    o.sampled = Sampled(period, delay, gain, integral_gain);
  }
  o.algorithm = algorithm;
  o.global_evaluations = evaluations;
  o.local_evaluations = local_evaluations;
  o.radius_tolerance = tolerance;
  o.max_radius = max_radius;
  o.seed = seed;
  o.Check();
  const stability::PerturbationFamily family = stability::ParseFamily(family_spec, base);
  stability::Region region;
  if (py::isinstance<py::str>(region_spec)) {
    region = stability::ParseRegion(region_spec.cast<std::string>(), region_samples, base.planar,
                                    io::ReadPointsCsv);
  } else {
    bool single = false;
    const Points pts = Points3(region_spec.cast<PointArray>(), &single);
    for (Eigen::Index i = 0; i < pts.rows(); ++i) {
      Require(!base.planar || pts(i, 1) == 0, "region: the planar problem has y = 0");
      region.points.push_back(pts.row(i).transpose());
    }
    region.description = "points (array, " + std::to_string(pts.rows()) + ")";
  }
  nlohmann::json j = report::MarginJson(base.planar, family, region, o);
  py::dict out;
  std::vector<double> worst_p;
  if (!radius.is_none()) {
    const double rad = radius.cast<double>();
    Require(rad >= 0 && std::isfinite(rad), "radius: must be >= 0");
    stability::WorstCase w;
    double secs = 0;
    {
      py::gil_scoped_release release;
      const auto start = std::chrono::steady_clock::now();
      w = stability::WorstCaseAtRadius(base, region, family, rad, o);
      secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    report::AddWorstCase(&j, family, rad, w, secs);
    worst_p = w.p;
  } else {
    stability::MarginResult r;
    {
      py::gil_scoped_release release;
      r = stability::LargestStableRadius(base, region, family, o);
    }
    report::AddMarginResult(&j, family, r);
    worst_p = r.worst.p;
  }
  out["summary"] = ToPython(j);
  out["parameters"] = family.names;
  out["scales"] = family.scales;
  out["units"] = family.units;
  out["worst_scaled"] =
      Own(std::vector<double>(worst_p), {static_cast<py::ssize_t>(worst_p.size())});
  std::vector<double> phys(worst_p.size());
  for (size_t k = 0; k < worst_p.size(); ++k) phys[k] = family.scales[k] * worst_p[k];
  out["worst_value"] = Own(std::move(phys), {static_cast<py::ssize_t>(worst_p.size())});
  out["region_points"] = region.points.size();
  return out;
}

}  // namespace

void BindStability(py::module_& m) {
  py::class_<Planar>(m, "Planar",
                     "The paper's planar problem: cameras at x = -L/2 and +L/2 (y = 0), optical "
                     "axes along +z; theta > 0 turns an axis toward +x (inward rotation alpha is "
                     "theta = (alpha, -alpha)). The true calibration (baseline, theta_deg) makes "
                     "the measurements, the estimate (est_baseline, default the baseline; "
                     "est_theta_deg, default (0, 0)) is the controller's. Metres and degrees.")
      .def(
          py::init([](double baseline, std::pair<double, double> theta_deg,
                      std::optional<double> est_baseline, std::pair<double, double> est_theta_deg) {
            Planar p;
            p.problem.truth = {baseline, theta_deg.first * kDegToRad, theta_deg.second * kDegToRad};
            p.problem.estimate = {est_baseline.value_or(baseline), est_theta_deg.first * kDegToRad,
                                  est_theta_deg.second * kDegToRad};
            return p;
          }),
          py::arg("baseline"), py::arg("theta_deg") = std::pair<double, double>{0, 0},
          py::arg("est_baseline") = py::none(),
          py::arg("est_theta_deg") = std::pair<double, double>{0, 0})
      .def_property_readonly("baseline", [](const Planar& p) { return p.problem.truth.baseline; })
      .def_property_readonly("theta_deg",
                             [](const Planar& p) {
                               return std::pair<double, double>{p.problem.truth.theta1 / kDegToRad,
                                                                p.problem.truth.theta2 / kDegToRad};
                             })
      .def_property_readonly("est_baseline",
                             [](const Planar& p) { return p.problem.estimate.baseline; })
      .def_property_readonly("est_theta_deg", [](const Planar& p) {
        return std::pair<double, double>{p.problem.estimate.theta1 / kDegToRad,
                                         p.problem.estimate.theta2 / kDegToRad};
      });

  py::class_<geometry::RigCovariance>(
      m, "Covariance",
      "A covariance over named rig parameters, as calibrate writes it: parameters (names in "
      "matrix order, e.g. 'cam0.rx' in radians, 'cam0.cx' in metres, 'cam0.fx' in pixels) and "
      "matrix (SI units squared).")
      .def(py::init([](std::vector<std::string> names, const Eigen::MatrixXd& matrix) {
             Require(matrix.rows() == matrix.cols() &&
                         matrix.rows() == static_cast<Eigen::Index>(names.size()),
                     "covariance: the matrix must be square with one row per parameter name");
             return geometry::RigCovariance{std::move(names), matrix};
           }),
           py::arg("parameters"), py::arg("matrix"))
      .def_static(
          "load", [](const std::string& path) { return io::ReadCovariance(path); }, py::arg("path"),
          "The covariance of a rig file written by calibrate.")
      .def_readonly("parameters", &geometry::RigCovariance::parameters)
      .def_readonly("matrix", &geometry::RigCovariance::matrix);

  m.def("closed_loop", &ClosedLoopPy, py::arg("true_rig"), py::arg("estimate") = py::none(),
        py::arg("r") = Eigen::Vector3d::Zero(), py::arg("reduction") = "drop4",
        py::arg("cameras") = "",
        R"doc(The closed-loop matrix M(r, q, q_hat) = J(r; q) J(r_hat; q_hat)^-1 (eq. 19-20) at the
set point r (3,) in W (metres), from the controller's own linearisation.

true_rig: the true rig (or a vergence.Planar, then r = (x, 0, z) and no estimate); estimate:
the controller's rig (None: exact calibration, M = I). Returns a dict: valid (False where M is
undefined: r behind a camera or a rank-deficient solve; nothing else then), M, eigenvalues
(complex, sorted by real part), stable (every eigenvalue has a positive real part), the scaled
form N, d (M = N / d), and for rigs S, T (M ~ S^-1 T) and r_hat (the controller's point).)doc");
  m.def("stability_map", &StabilityMapPy, kMapDoc, py::arg("truth"),
        py::arg("estimate") = py::none(), py::kw_only(), py::arg("x") = py::none(),
        py::arg("y") = py::none(), py::arg("z") = py::none(), py::arg("points") = py::none(),
        py::arg("cameras") = "", py::arg("reduction") = "drop4", py::arg("model") = "continuous",
        py::arg("period") = 0.063, py::arg("delay") = 1, py::arg("gain") = 1.0,
        py::arg("integral_gain") = 0.0, py::arg("covariance") = py::none(),
        py::arg("samples") = 200, py::arg("seed") = 1, py::arg("eigenvalues") = false,
        py::arg("threads") = 0);
  m.def(
      "compare_bounds", &CompareBoundsPy, py::arg("baseline") = 2.0, py::arg("alpha_deg"),
      py::kw_only(), py::arg("x"), py::arg("z"), py::arg("eigenvalues") = false,
      py::arg("threads") = 0,
      R"doc(The numeric planar map (true cameras rotated by alpha, > 0 inward; exact estimate) against
the paper's analytic region: the eq. 21 circle (alpha > 0) or the two lines (alpha < 0), as
`vergence compare-bounds`. x, z: grids as for stability_map (units of metres, baseline L).
Returns a dict: summary (the CLI's vergence.compare-bounds/1 JSON: agreement, iou, ...),
analytic (bool, the analytic stable flags), valid, stable (numeric), x, z, shape (nz, 1, nx).)doc");
  m.def("gain_bounds", &GainBoundsPy, py::arg("truth"), py::arg("estimate") = py::none(),
        py::kw_only(), py::arg("point") = py::none(), py::arg("x") = py::none(),
        py::arg("y") = py::none(), py::arg("z") = py::none(), py::arg("cameras") = "",
        py::arg("reduction") = "drop4", py::arg("period") = 0.063, py::arg("delay") = 1,
        py::arg("integral_gain") = 0.0, py::arg("threads") = 0,
        R"doc(Largest stable gain k_max and largest gain without oscillation k_osc (1/s) of the loop
sampled every `period` s with `delay` samples of delay, as `vergence gain-bounds`.

truth/estimate as for stability_map. point=(x, y, z): one point (returns k_max, k_osc,
k_max_unbounded, continuous_stable, eigenvalues and the CLI's vergence.gain-bounds/1
summary; InputError where M is undefined); or a grid x, y, z: arrays k_max, k_osc (NaN where
not valid, 0 where unstable for every gain), valid, stable, eigenvalues and the
vergence.gain-bounds-map/1 summary. Exact calibration, T = 0.063, d = 1: k_max = 1/T.)doc");
  m.def("margin", &MarginPy, py::arg("estimate"), py::arg("family"), py::arg("region"),
        py::kw_only(), py::arg("region_samples") = 5, py::arg("radius") = py::none(),
        py::arg("cameras") = "", py::arg("reduction") = "drop4", py::arg("model") = "continuous",
        py::arg("period") = 0.063, py::arg("delay") = 1, py::arg("gain") = 1.0,
        py::arg("integral_gain") = 0.0, py::arg("algorithm") = "direct",
        py::arg("evaluations") = 600, py::arg("local_evaluations") = 200,
        py::arg("tolerance") = 1e-5, py::arg("max_radius") = 1000.0, py::arg("seed") = 1,
        R"doc(Worst-case calibration margin of a region of set points, as `vergence margin`.

estimate: the controller's rig, or a vergence.Planar (its estimate is used; the truth starts
there). family: the CLI's --family spec (inward[=Sdeg], inward+, rot=Sdeg,trans=S, f=S,
CAM.PARAM=S,...; planar theta=S, theta1=S, theta2=S, baseline=S). region: the --region spec
(box:x=A:B[:N],..., point:x,y,z, disc:CX,CZ,R, points:FILE.csv) or an (N, 3) array of points.
Without radius: the largest stable radius (scaled units of the family); with radius: the
worst case at that size. Returns a dict: summary (the CLI's vergence.margin/1 JSON), and the
worst perturbation: parameters, scales, units, worst_scaled (p), worst_value (scale * p, in
the units). Releases the GIL.)doc");
}

}  // namespace vergence::python
