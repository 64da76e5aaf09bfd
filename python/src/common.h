// Shared helpers of the Python bindings (python/src/*.cc): NumPy arrays that own a
// library result vector (no per-point copies), JSON documents as Python objects, grid axes
// and the problems the bindings pass to the library.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/stability/map.h"
#include "vergence/util/grid.h"

namespace vergence::python {

namespace py = pybind11;

// A NumPy array over the data of `values`, which it takes over (moved to the heap, freed
// with the array): one allocation, no copy. `shape` must multiply to values.size().
template <typename T>
py::array Own(std::vector<T>&& values, std::vector<py::ssize_t> shape,
              py::dtype dtype = py::dtype::of<T>()) {
  auto* heap = new std::vector<T>(std::move(values));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array(dtype, std::move(shape), heap->data(), owner);
}

// 0/1 bytes as a NumPy bool array (same layout).
inline py::array OwnFlags(std::vector<uint8_t>&& values, std::vector<py::ssize_t> shape) {
  return Own(std::move(values), std::move(shape), py::dtype("bool"));
}

// A JSON document as Python objects (dict, list, float, ...), through the json module so
// that numbers round-trip exactly as the CLI writes them.
py::object ToPython(const nlohmann::json& doc);
nlohmann::json FromPython(const py::handle& obj);

// A grid axis from Python: "MIN:MAX:N" (as the CLI's --x), a (MIN, MAX, N) sequence, or a
// number (a fixed coordinate, one sample). `what` names the argument in messages.
GridAxis AxisFrom(const py::handle& value, const std::string& what);

// The planar problem of the paper (Python class vergence.Planar).
struct Planar {
  stability::PlanarProblem problem;
};

// Rigs as the Python class vergence.Rig holds them: the cameras and the document read
// from a file (its unknown keys survive save()).
struct PyRig {
  geometry::Rig rig;
  nlohmann::json document;
  std::string source = "rig";
};

// Map problem from the Python arguments: `truth` is a Planar or a Rig (then `estimate`, a
// Rig or None for exact calibration; two cameras each, or picked with `cameras`).
stability::MapProblem ProblemFrom(const py::handle& truth, const py::handle& estimate,
                                  const std::string& cameras, const std::string& reduction);

// The stereo pair of a rig (geometry::SelectStereoPair, `cameras` "A,B" or empty).
geometry::Rig StereoPair(const PyRig& rig, const std::string& cameras);

// The `inputs` object of the summary documents (what made the map), as the CLI writes it
// without the file names.
nlohmann::json ProblemInputs(const stability::MapProblem& p, const std::string& model);

// Points in W as an (N, 3) row-major matrix from a (3,) or (N, 3) array (`single`: the
// former).
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using PointArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
Points Points3(const PointArray& a, bool* single);

// The sampled loop's options (SampledOptions::Check()ed).
stability::SampledOptions Sampled(double period, int delay, double gain, double integral_gain);

// The grid of a map problem from x, y, z (planar: x and z; y must be None).
void SetGrid(stability::MapProblem* p, const py::object& x, const py::object& y,
             const py::object& z);

void BindGeometry(py::module_& m);
void BindStability(py::module_& m);
void BindSim(py::module_& m);
void BindCalibration(py::module_& m);

}  // namespace vergence::python
