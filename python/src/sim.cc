// The simulated servo loop (sim/servo_loop.h) and the validation of maps by simulation
// (sim/validate.h). Options mirror the `vergence servo` and `vergence validate` flags.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>

#include "common.h"
#include "vergence/report/summary_json.h"
#include "vergence/sim/servo_loop.h"
#include "vergence/sim/validate.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::python {
namespace {

// Per-sample columns of the trajectory: one pass over the samples.
py::dict TrajectoryArrays(const std::vector<sim::ServoSample>& tr) {
  const py::ssize_t n = static_cast<py::ssize_t>(tr.size());
  std::vector<double> t(n), r(3 * n), r_hat(3 * n), set_point(3 * n), error(4 * n), u(3 * n),
      y(4 * n);
  std::vector<uint8_t> measured(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const sim::ServoSample& s = tr[i];
    t[i] = s.t;
    measured[i] = s.measured;
    for (int k = 0; k < 3; ++k) {
      r[3 * i + k] = s.r(k);
      r_hat[3 * i + k] = s.r_hat(k);
      set_point[3 * i + k] = s.set_point(k);
      u[3 * i + k] = s.command(k);
    }
    for (int k = 0; k < 4; ++k) {
      error[4 * i + k] = s.error_px(k);
      y[4 * i + k] = s.y(k);
    }
  }
  py::dict out;
  out["t"] = Own(std::move(t), {n});
  out["r"] = Own(std::move(r), {n, 3});
  out["r_hat"] = Own(std::move(r_hat), {n, 3});
  out["set_point"] = Own(std::move(set_point), {n, 3});
  out["error_px"] = Own(std::move(error), {n, 4});
  out["command"] = Own(std::move(u), {n, 3});
  out["y"] = Own(std::move(y), {n, 4});
  out["measured"] = OwnFlags(std::move(measured), {n});
  return out;
}

Eigen::Vector3d Vec3(const std::vector<double>& v, const char* what) {
  Require(v.size() == 3, std::string(what) + ": expected x, y, z (m)");
  return {v[0], v[1], v[2]};
}

py::dict ServoPy(const py::object& truth, const py::object& estimate,
                 const std::vector<double>& start, const std::vector<double>& goal,
                 const std::string& mode, double gain, double integral_gain,
                 const std::optional<double>& observer_gain, const std::string& reduction,
                 double rate, double latency, double jitter, double duration,
                 const std::string& robot, double max_speed, double max_accel,
                 const std::string& task, double square_side,
                 const std::optional<double>& image_speed, const std::optional<double>& dwell,
                 double noise_px, double noise_dn, double blur,
                 std::pair<double, double> camera_gain, std::pair<double, double> brightness,
                 const std::vector<std::string>& faults, uint64_t seed, double tolerance,
                 bool record, const std::string& cameras) {
  const stability::MapProblem p = ProblemFrom(truth, estimate, cameras, reduction);
  Require(!p.planar, "servo: the simulated loop needs rigs (vergence.Rig)");
  sim::ServoOptions o;
  o.mode = util::ParseChoice("mode", mode, {"fast", "images"}) == 1 ? sim::Mode::kImages
                                                                    : sim::Mode::kFast;
  o.gain = gain;
  o.integral_gain = integral_gain;
  if (observer_gain) {
    o.observer = true;
    o.observer_gain = *observer_gain;
  }
  o.projection = p.projection;
  o.rate_hz = rate;
  o.latency_s = latency;
  o.jitter_s = jitter;
  o.duration_s = duration;
  o.robot.ideal = util::ParseChoice("robot", robot, {"servo", "ideal"}) == 1;
  o.robot.max_speed_m_s = max_speed;
  o.robot.max_accel_m_s2 = max_accel;
  if (util::ParseChoice("task", task, {"point", "square"}) == 1) {
    const sim::Task defaults = sim::SquareTask();
    o.task = sim::SquareTask(square_side, image_speed.value_or(defaults.image_speed_px_s),
                             dwell.value_or(defaults.dwell_s));
  } else {
    o.task.image_speed_px_s = image_speed.value_or(0.0);
    o.task.dwell_s = dwell.value_or(0.0);
  }
  o.noise_px = noise_px;
  const double gains[2] = {camera_gain.first, camera_gain.second};
  const double offsets[2] = {brightness.first, brightness.second};
  for (int i = 0; i < 2; ++i) {
    o.imaging[i].gain = gains[i];
    o.imaging[i].brightness = offsets[i];
    o.imaging[i].blur_sigma_px = blur;
    o.imaging[i].noise_sigma_dn = noise_dn;
  }
  if (o.mode == sim::Mode::kImages) {
    for (const geometry::Rig* rig : {&p.estimate, &p.truth}) {
      for (const geometry::Camera& c : rig->cameras) {
        Require(c.width > 0 && c.height > 0,
                "mode='images': camera '" + c.name + "' has no image_size in its rig");
      }
    }
  }
  for (const std::string& f : faults) o.faults.push_back(sim::ParseFault(f));
  o.seed = seed;
  o.converge_tol_m = tolerance;
  o.record = record;
  o.Check();
  const Eigen::Vector3d s = Vec3(start, "start"), g = Vec3(goal, "goal");
  sim::ServoSummary r;
  {
    py::gil_scoped_release release;
    r = sim::RunServo(p.truth, p.estimate, s, g, o);
  }
  py::dict out = TrajectoryArrays(r.trajectory);
  out["summary"] = ToPython(report::ServoJson(r, o));
  return out;
}

py::dict ValidatePy(const py::object& truth, const py::object& estimate, const py::object& x,
                    const py::object& y, const py::object& z, const std::string& cameras,
                    const std::string& reduction, double period, int delay, double gain,
                    double integral_gain, int samples, int offsets, double offset, double duration,
                    const std::string& robot, uint64_t seed, int threads) {
  stability::MapProblem p = ProblemFrom(truth, estimate, cameras, reduction);
  Require(!p.planar, "validate: the simulated loop needs rigs (vergence.Rig)");
  SetGrid(&p, x, y, z);
  sim::ValidateOptions v;
  v.samples = samples;
  v.offsets = offsets;
  v.offset_m = offset;
  v.duration_s = duration;
  v.seed = seed;
  v.threads = threads;
  v.servo.projection = p.projection;
  v.servo.robot.ideal = util::ParseChoice("robot", robot, {"ideal", "servo"}) == 0;
  v.Check();
  const stability::SampledOptions so = Sampled(period, delay, gain, integral_gain);
  stability::MapOptions mo;
  mo.threads = threads;
  sim::ValidationResult res;
  {
    py::gil_scoped_release release;
    const stability::StabilityMap map = stability::ComputeSampledMap(p, mo, so);
    res = sim::Validate(p, map, v);
  }
  const report::ValidationSettings settings{so, robot, ProblemInputs(p, "sampled")};
  py::dict out;
  out["summary"] = ToPython(report::ValidationJson(res, v, settings));
  const py::ssize_t n = static_cast<py::ssize_t>(res.points.size());
  std::vector<double> r(3 * n);
  std::vector<uint8_t> cs(n), ss(n), nc(n), ns(n);
  std::vector<int64_t> index(n);
  py::list observed;
  for (py::ssize_t i = 0; i < n; ++i) {
    const sim::ValidationPoint& q = res.points[i];
    for (int k = 0; k < 3; ++k) r[3 * i + k] = q.r(k);
    cs[i] = q.continuous_stable;
    ss[i] = q.sampled_stable;
    nc[i] = q.near_continuous;
    ns[i] = q.near_sampled;
    index[i] = q.index;
    observed.append(sim::ToString(q.observed));
  }
  out["r"] = Own(std::move(r), {n, 3});
  out["index"] = Own(std::move(index), {n});
  out["continuous_stable"] = OwnFlags(std::move(cs), {n});
  out["sampled_stable"] = OwnFlags(std::move(ss), {n});
  out["near_continuous_boundary"] = OwnFlags(std::move(nc), {n});
  out["near_sampled_boundary"] = OwnFlags(std::move(ns), {n});
  out["observed"] = observed;
  return out;
}

}  // namespace

void BindSim(py::module_& m) {
  m.def("servo", &ServoPy, py::arg("truth"), py::arg("estimate") = py::none(), py::kw_only(),
        py::arg("start"), py::arg("goal"), py::arg("mode") = "fast", py::arg("gain") = 1.0,
        py::arg("integral_gain") = 0.0, py::arg("observer_gain") = py::none(),
        py::arg("reduction") = "drop4", py::arg("rate") = 18.5, py::arg("latency") = 0.063,
        py::arg("jitter") = 0.0, py::arg("duration") = 10.0, py::arg("robot") = "servo",
        py::arg("max_speed") = 0.5, py::arg("max_accel") = 5.0, py::arg("task") = "point",
        py::arg("square_side") = 0.04445, py::arg("image_speed") = py::none(),
        py::arg("dwell") = py::none(), py::arg("noise_px") = 0.0, py::arg("noise_dn") = 1.5,
        py::arg("blur") = 0.7, py::arg("camera_gain") = std::pair<double, double>{1, 1},
        py::arg("brightness") = std::pair<double, double>{0, 0},
        py::arg("faults") = std::vector<std::string>{}, py::arg("seed") = 1,
        py::arg("tolerance") = 1e-3, py::arg("record") = true, py::arg("cameras") = "",
        R"doc(The servo loop on a simulated rig, as `vergence servo`.

truth: the true rig (makes the measurements; e.g. estimate.perturb("inward=5")); estimate:
the controller's rig (None: exact). start: the robot point (x, y, z) in W (m); goal: the
target corner A. mode: "fast" (exact projection + noise_px pixel noise) or "images"
(rendered 8-bit images and corner trackers; rigs need image_size). gain k1 (1/s),
integral_gain k2 (1/s^2), observer_gain k3 (eq. 17 observer; None: triangulate), rate (Hz),
latency and jitter (s), duration (s), robot "servo" (140 Hz inner servo with max_speed m/s,
max_accel m/s^2) or "ideal", task "point" or "square" (square_side m, image_speed px/s,
dwell s), faults: the CLI's --fault specs (move@T:SPEC, drop@T+D[:P], lose@T+D:CAM,
spike@T+D:EXTRA), seed, tolerance (m). Releases the GIL.

Returns a dict: t (N,) s, r (N, 3) true robot point, r_hat (N, 3) the controller's point,
set_point (N, 3), error_px (N, 4) y - y* in the estimate's pixels (NaN: not measured),
command (N, 3) m/s, y (N, 4) normalised measurement, measured (N,) bool (empty when
record=False), and summary: the CLI's vergence.servo/1 JSON as a dict.)doc");
  m.def("validate", &ValidatePy, py::arg("truth"), py::arg("estimate") = py::none(), py::kw_only(),
        py::arg("x"), py::arg("y"), py::arg("z"), py::arg("cameras") = "",
        py::arg("reduction") = "drop4", py::arg("period") = 0.063, py::arg("delay") = 1,
        py::arg("gain") = 1.0, py::arg("integral_gain") = 0.0, py::arg("samples") = 200,
        py::arg("offsets") = 2, py::arg("offset") = 0.002, py::arg("duration") = 30.0,
        py::arg("robot") = "ideal", py::arg("seed") = 1, py::arg("threads") = 0,
        R"doc(Validates a rig's stability map by simulation, as `vergence validate`: the servo loop
(fast mode, sampled every `period` s, `delay` samples late, `gain`) runs from `offset` m
around `samples` random valid points of the grid x, y, z (as stability_map; a number fixes a
plane), `offsets` runs each, for `duration` s, and the outcomes (converged, oscillating,
diverged, undecided) are compared with the continuous and the sampled prediction.
Returns a dict: summary (the CLI's vergence.validate/1 JSON: confusion matrices and
agreements), r (N, 3), index (grid index), continuous_stable, sampled_stable,
near_continuous_boundary, near_sampled_boundary (bool) and observed (strings).)doc");
}

}  // namespace vergence::python
