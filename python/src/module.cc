// `import vergence`: the toolkit from Python (pybind11). The module `vergence._vergence`;
// python/vergence/__init__.py re-exports it. Errors: vergence::InputError is raised as
// vergence.InputError (a ValueError) with the library's message, the text the CLI prints
// after "vergence: error: " but that a parameter the message names (util/error.h) is the
// keyword argument ("world=") where the CLI names its flag ("--world");
// vergence::InternalError as vergence.InternalError (a RuntimeError).
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>

#include "common.h"
#include "vergence/geometry/perturb.h"
#include "vergence/io/rig_json.h"
#include "vergence/plugins/plugins.h"
#include "vergence/util/error.h"
#include "vergence/util/units.h"

namespace vergence::python {

py::object ToPython(const nlohmann::json& doc) {
  return py::module_::import("json").attr("loads")(doc.dump());
}

nlohmann::json FromPython(const py::handle& obj) {
  const std::string text = py::str(py::module_::import("json").attr("dumps")(obj));
  return nlohmann::json::parse(text);
}

GridAxis AxisFrom(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::str>(value)) return ParseGridAxis(value.cast<std::string>(), what);
  if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value) ||
      py::hasattr(value, "__float__")) {
    if (!py::isinstance<py::tuple>(value) && !py::isinstance<py::list>(value) &&
        !py::hasattr(value, "__len__")) {
      const double v = value.cast<double>();
      Require(std::isfinite(v), what + ": expected a finite number");
      return GridAxis{v, v, 1};
    }
  }
  const auto seq = value.cast<std::vector<double>>();
  Require(seq.size() == 3, what + ": expected MIN:MAX:N, (MIN, MAX, N) or a number");
  Require(seq[2] == std::floor(seq[2]) && seq[2] >= 1 && seq[2] < 2e9,
          what + ": N must be a whole number >= 1");
  // The library's parser checks the axis (the same rules and messages as the CLI's).
  char text[128];
  std::snprintf(text, sizeof(text), "%.17g:%.17g:%d", seq[0], seq[1], static_cast<int>(seq[2]));
  return ParseGridAxis(text, what);
}

Points Points3(const PointArray& a, bool* single) {
  Require((a.ndim() == 1 || a.ndim() == 2) && a.shape(a.ndim() - 1) == 3,
          "points: expected shape (3,) or (N, 3)");
  *single = a.ndim() == 1;
  const py::ssize_t n = *single ? 1 : a.shape(0);
  return Eigen::Map<const Points>(a.data(), n, 3);
}

geometry::Rig StereoPair(const PyRig& rig, const std::string& cameras) {
  return geometry::SelectStereoPair(rig.rig, cameras, rig.source);
}

stability::MapProblem ProblemFrom(const py::handle& truth, const py::handle& estimate,
                                  const std::string& cameras, const std::string& reduction) {
  stability::MapProblem p;
  if (py::isinstance<Planar>(truth)) {
    Require(estimate.is_none(), "the planar problem holds its own estimate: pass no estimate");
    p.planar = true;
    p.planar_problem = truth.cast<const Planar&>().problem;
    return p;
  }
  Require(py::isinstance<PyRig>(truth), "expected a vergence.Rig or a vergence.Planar");
  p.planar = false;
  p.projection = control::ParseReduction(reduction);
  p.truth = StereoPair(truth.cast<const PyRig&>(), cameras);
  if (estimate.is_none()) {
    p.estimate = p.truth;
  } else {
    Require(py::isinstance<PyRig>(estimate), "estimate: expected a vergence.Rig or None");
    const PyRig &t = truth.cast<const PyRig&>(), &e = estimate.cast<const PyRig&>();
    geometry::TruthAndEstimate pair =
        geometry::SelectTruthAndEstimate(t.rig, "the true rig (" + t.source + ")", e.rig,
                                         "the estimate (" + e.source + ")", cameras);
    p.truth = std::move(pair.truth);
    p.estimate = std::move(pair.estimate);
  }
  return p;
}

stability::SampledOptions Sampled(double period, int delay, double gain, double integral_gain) {
  stability::SampledOptions o;
  o.period = period;
  o.delay = delay;
  o.gain = gain;
  o.integral_gain = integral_gain;
  o.Check();
  return o;
}

// The grid of a map problem from x, y, z (planar: x, z; y must be None).
void SetGrid(stability::MapProblem* p, const py::object& x, const py::object& y,
             const py::object& z) {
  Require(!x.is_none() && !z.is_none(), "x and z are required (the map's grid)");
  p->x = AxisFrom(x, "x");
  p->z = AxisFrom(z, "z");
  if (p->planar) {
    Require(y.is_none(), "y: the planar problem has y = 0 (leave y out)");
    p->y = GridAxis{0, 0, 1};
  } else {
    Require(!y.is_none(), "y is required for a rig map (a number fixes the plane's coordinate)");
    p->y = AxisFrom(y, "y");
  }
}

nlohmann::json ProblemInputs(const stability::MapProblem& p, const std::string& model) {
  if (p.planar) {
    const auto cal = [](const stability::PlanarCalibration& c) {
      return nlohmann::json{
          {"baseline", c.baseline},
          {"theta_deg", {c.theta1 / util::kDegToRad, c.theta2 / util::kDegToRad}}};
    };
    return {{"problem", "planar"},
            {"model", model},
            {"truth", cal(p.planar_problem.truth)},
            {"estimate", cal(p.planar_problem.estimate)}};
  }
  return {{"problem", "rig"},
          {"model", model},
          {"projection", control::ToString(p.projection)},
          {"estimate", io::RigToJson(p.estimate)},
          {"truth", io::RigToJson(p.truth)}};
}

}  // namespace vergence::python

PYBIND11_MODULE(_vergence, m) {
  namespace vp = vergence::python;
  namespace py = pybind11;
  vergence::plugins::Install();  // figures and image-mode runs resolve their libraries on use
  m.doc() =
      "vergence: stereo rig calibration and the stability of stereo visual servoing, from "
      "Python.\nLengths in metres, angles in degrees unless a name says otherwise; points in "
      "the robot base frame W.";
  static py::exception<vergence::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<vergence::InternalError> internal_error(m, "InternalError",
                                                               PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const vergence::InputError& e) {
      // A library parameter is named as the keyword argument that sets it ("world=").
      const std::string message = e.Render([](const std::string& name) { return name + "="; });
      PyErr_SetString(input_error.ptr(), message.c_str());
    } catch (const vergence::InternalError& e) {
      PyErr_SetString(internal_error.ptr(), e.what());
    }
  });
  input_error.attr("__doc__") =
      "Bad input (a missing or malformed file, an impossible option, a degenerate rig): the "
      "message names the file, line and field, as the vergence command prints it.";
  vp::BindGeometry(m);
  vp::BindStability(m);
  vp::BindSim(m);
  vp::BindCalibration(m);
}
