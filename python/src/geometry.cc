// Rigs, cameras, the typed rig parameters, stereo projection g, J_g and triangulation
// (geometry/, io/rig_json.h).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>

#include "common.h"
#include "vergence/geometry/camera.h"
#include "vergence/geometry/perturb.h"
#include "vergence/geometry/rig_parameter.h"
#include "vergence/geometry/stereo.h"
#include "vergence/io/rig_json.h"
#include "vergence/plugins/rig_loader.h"
#include "vergence/util/error.h"

namespace vergence::python {
namespace {

using geometry::Camera;

PyRig LoadRig(const std::string& path, bool require_extrinsics) {
  geometry::RigCheckOptions check;
  check.require_extrinsics = require_extrinsics;
  io::RigFile f = plugins::ReadRig(path, check);
  return PyRig{std::move(f.rig), std::move(f.document), path};
}

geometry::StereoViews<double> Views(const PyRig& rig, const py::object& normalising,
                                    const std::string& cameras) {
  const geometry::Rig pair = StereoPair(rig, cameras);
  if (normalising.is_none()) return geometry::MakeViews(pair);
  return geometry::MakeViews(pair, StereoPair(normalising.cast<const PyRig&>(), cameras));
}

// g (jacobian false: (4,) per point) or J_g ((4, 3) per point, row-major) at every point,
// NaN where the point is not in front of both views.
py::array Project(const PyRig& rig, const PointArray& r, const py::object& normalising,
                  const std::string& cameras, bool jacobian) {
  bool single = false;
  const Points pts = Points3(r, &single);
  const geometry::StereoViews<double> v = Views(rig, normalising, cameras);
  const int width = jacobian ? 12 : 4;
  std::vector<double> out(width * pts.rows(), NAN);
  {
    py::gil_scoped_release release;
    for (Eigen::Index i = 0; i < pts.rows(); ++i) {
      Eigen::Vector4d y;
      Eigen::Matrix<double, 4, 3> J;
      if (!geometry::StereoProject(v, Eigen::Vector3d(pts.row(i).transpose()), &y,
                                   jacobian ? &J : nullptr)) {
        continue;
      }
      double* dst = out.data() + width * i;
      if (jacobian) {
        Eigen::Map<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> row_major(dst);
        row_major = J;
      } else {
        std::copy(y.data(), y.data() + 4, dst);
      }
    }
  }
  std::vector<py::ssize_t> shape = {4};
  if (jacobian) shape.push_back(3);
  if (!single) shape.insert(shape.begin(), pts.rows());
  return Own(std::move(out), shape);
}

}  // namespace

void BindGeometry(py::module_& m) {
  py::class_<Camera>(m, "Camera",
                     "A pinhole camera with the OpenCV distortion model.\n\n"
                     "R (3x3) is camera-from-world: its rows are the camera's x (image right), "
                     "y (image down) and z (optical axis) axes in the robot base frame W; c (3,) "
                     "is the optical centre in W (metres). A point r has camera coordinates "
                     "R (r - c). K (3x3, pixels), distortion (OpenCV order k1, k2, p1, p2[, k3"
                     "[, k4, k5, k6]]), image_size (width, height) in pixels or None.")
      .def(py::init([](std::string name, const Eigen::Matrix3d& K, std::vector<double> distortion,
                       const Eigen::Matrix3d& R, const Eigen::Vector3d& c,
                       std::optional<std::pair<int, int>> image_size) {
             Camera cam;
             cam.name = std::move(name);
             cam.K = K;
             cam.distortion = std::move(distortion);
             cam.R = R;
             cam.c = c;
             cam.has_intrinsics = true;
             cam.has_extrinsics = true;
             if (image_size) std::tie(cam.width, cam.height) = *image_size;
             return cam;
           }),
           py::arg("name"), py::arg("K") = Eigen::Matrix3d::Identity(),
           py::arg("distortion") = std::vector<double>{},
           py::arg("R") = Eigen::Matrix3d::Identity(), py::arg("c") = Eigen::Vector3d::Zero(),
           py::arg("image_size") = py::none())
      .def_readwrite("name", &Camera::name)
      .def_readwrite("K", &Camera::K, "intrinsic matrix (3x3, pixels)")
      .def_readwrite("distortion", &Camera::distortion, "OpenCV order; empty: none")
      .def_readwrite("R", &Camera::R, "camera-from-world rotation (rows: camera axes in W)")
      .def_readwrite("c", &Camera::c, "optical centre in W (m)")
      .def_readwrite("has_intrinsics", &Camera::has_intrinsics)
      .def_readwrite("has_extrinsics", &Camera::has_extrinsics,
                     "False for an intrinsics-only camera (no R, c in its file)")
      .def_property(
          "image_size",
          [](const Camera& c) -> py::object {
            if (c.width <= 0 || c.height <= 0) return py::none();
            return py::make_tuple(c.width, c.height);
          },
          [](Camera& c, std::optional<std::pair<int, int>> s) {
            c.width = s ? s->first : 0;
            c.height = s ? s->second : 0;
          },
          "(width, height) in pixels, or None when unknown")
      .def(
          "project",
          [](const Camera& c, const Eigen::Vector3d& r) -> py::object {
            const auto uv = geometry::ProjectPixel(c, r);
            if (!uv) return py::none();
            return py::cast(Eigen::Vector2d(*uv));
          },
          py::arg("r"),
          "Pixel (u, v) of the point r in W (distortion, then K); None when behind the camera.")
      .def(
          "visible",
          [](const Camera& c, const Eigen::Vector3d& r) { return geometry::IsVisible(c, r); },
          py::arg("r"), "In front of the camera and, when the image size is known, inside it.")
      .def("__repr__", [](const Camera& c) { return "<vergence.Camera '" + c.name + "'>"; });

  py::class_<geometry::RigParameter>(
      m, "RigParameter",
      "One change to a camera: {camera (0-based index, -1 for the rig-level 'inward'), kind, "
      "value in SI units (radians, metres, pixels or a factor)}. The vocabulary of perturbation "
      "specs, margin families, covariance names and servo faults (docs/formats.md, \"Rig "
      "parameters\").")
      .def_readwrite("camera", &geometry::RigParameter::camera)
      .def_property(
          "kind", [](const geometry::RigParameter& p) { return geometry::Info(p.kind).name; },
          [](geometry::RigParameter& p, const std::string& name) {
            const geometry::ParameterInfo* info = geometry::FindParameter(name);
            Require(info != nullptr,
                    "unknown rig parameter '" + name + "' (" + geometry::ParameterNames() + ")");
            p.kind = info->kind;
          },
          "the parameter's name: yaw, pitch, roll, x, y, z, f, rx, ry, rz, cx, cy, cz, fx, fy, "
          "u0, v0, inward")
      .def_readwrite("value", &geometry::RigParameter::value, "SI units")
      .def_property_readonly(
          "user_value", [](const geometry::RigParameter& p) { return geometry::UserValue(p); },
          "the value in the name's user unit (degrees for yaw/pitch/roll/inward)")
      .def("__repr__", [](const geometry::RigParameter& p) {
        return "<vergence.RigParameter camera=" + std::to_string(p.camera) + " " +
               geometry::Info(p.kind).name + "=" + std::to_string(p.value) + " (SI)>";
      });

  m.def(
      "parameter_table",
      [] {
        py::list out;
        for (const geometry::ParameterInfo& i : geometry::ParameterTable()) {
          out.append(py::dict(py::arg("name") = i.name, py::arg("unit") = i.unit,
                              py::arg("to_si") = i.to_si, py::arg("identity") = i.identity));
        }
        return out;
      },
      "The rig parameters: name, user unit, factor to SI, the SI value that changes nothing.");

  py::class_<PyRig>(m, "Rig",
                    "A rig: an ordered list of cameras (camera 1 is rig[0]), read from "
                    "vergence.rig/1 JSON or another tool's rig file (OpenCV, ROS camera_info, "
                    "Kalibr, easy_handeye2, MoveIt, tf, URDF: docs/formats.md) and written as "
                    "vergence.rig/1. Keys vergence does not know survive load() then save().")
      .def(py::init([](std::vector<Camera> cameras) {
             PyRig r;
             r.rig.cameras = std::move(cameras);
             return r;
           }),
           py::arg("cameras"))
      .def_static("load", &LoadRig, py::arg("path"), py::arg("require_extrinsics") = true,
                  "Reads and validates a rig file: vergence.rig/1, or another tool's format "
                  "detected from its content (InputError naming the file and field). "
                  "require_extrinsics=False accepts intrinsics-only rigs.")
      .def_static(
          "from_json",
          [](const py::object& doc, const std::string& source, bool require_extrinsics) {
            nlohmann::json j = py::isinstance<py::str>(doc)
                                   ? io::ParseJson(doc.cast<std::string>(), source)
                                   : FromPython(doc);
            PyRig r{io::RigFromJson(j, source), j, source};
            geometry::RigCheckOptions check;
            check.require_extrinsics = require_extrinsics;
            geometry::ValidateRig(r.rig, source, check);
            return r;
          },
          py::arg("document"), py::arg("source") = "rig", py::arg("require_extrinsics") = true,
          "A rig from a vergence.rig/1 document: JSON text or a dict.")
      .def(
          "to_json",
          [](const PyRig& r) {
            return ToPython(io::RigToJson(r.rig, r.document.is_null() ? nullptr : &r.document));
          },
          "The vergence.rig/1 document as a dict.")
      .def(
          "save",
          [](const PyRig& r, const std::string& path) {
            io::WriteRig(path, r.rig, r.document.is_null() ? nullptr : &r.document);
          },
          py::arg("path"), "Writes the rig atomically (pretty-printed vergence.rig/1).")
      .def(
          "validate",
          [](const PyRig& r, bool require_extrinsics) {
            geometry::RigCheckOptions check;
            check.require_extrinsics = require_extrinsics;
            geometry::ValidateRig(r.rig, r.source, check);
          },
          py::arg("require_extrinsics") = true,
          "Finite numbers, orthonormal right-handed R, distinct centres, positive focal "
          "lengths; InputError otherwise.")
      .def(
          "perturb",
          [](const PyRig& r, const std::string& spec) {
            PyRig out{geometry::ApplyPerturbation(r.rig, spec), r.document,
                      "perturb(" + spec + ")"};
            geometry::ValidateRig(out.rig, "perturb result");
            return out;
          },
          py::arg("spec"),
          "The rig changed by a perturbation spec, the CLI's --perturb syntax: "
          "CAM.PARAM=VALUE,... (CAM a name or 1-based number; yaw|pitch|roll degrees about the "
          "camera's own y|x|z, x|y|z metres along its own axes, f focal factor, rx|ry|rz "
          "radians, cx|cy|cz metres along W, fx|fy|u0|v0 pixels) or inward=DEG.")
      .def(
          "parameter",
          [](const PyRig& r, const std::string& key, double value) {
            return geometry::ParseRigParameter(r.rig, key, value);
          },
          py::arg("key"), py::arg("value") = 0.0,
          "The typed parameter 'CAM.NAME' (or 'inward') with `value` in the name's user unit.")
      .def(
          "parameter_name",
          [](const PyRig& r, const geometry::RigParameter& p) {
            return geometry::ParameterName(r.rig, p);
          },
          py::arg("parameter"), "'left.yaw', 'inward', ...")
      .def(
          "apply",
          [](const PyRig& r, const std::vector<geometry::RigParameter>& ps) {
            return PyRig{geometry::Applied(r.rig, ps), r.document, r.source};
          },
          py::arg("parameters"), "The rig with the typed parameters applied in order.")
      .def(
          "select",
          [](const PyRig& r, const std::string& cameras) {
            return PyRig{StereoPair(r, cameras), nlohmann::json(), r.source};
          },
          py::arg("cameras"), "The stereo pair 'A,B' (names or 1-based numbers) of a larger rig.")
      .def_property(
          "cameras", [](PyRig& r) -> std::vector<Camera>& { return r.rig.cameras; },
          [](PyRig& r, std::vector<Camera> c) { r.rig.cameras = std::move(c); },
          py::return_value_policy::reference_internal,
          "The cameras (changes to an element change the rig).")
      .def_property_readonly("names",
                             [](const PyRig& r) {
                               std::vector<std::string> n;
                               for (const Camera& c : r.rig.cameras) n.push_back(c.name);
                               return n;
                             })
      .def_readonly("source", &PyRig::source, "the file it was read from (used in messages)")
      .def("__len__", [](const PyRig& r) { return r.rig.cameras.size(); })
      .def(
          "__getitem__",
          [](PyRig& r, const py::object& key) -> Camera& {
            int i = -1;
            if (py::isinstance<py::str>(key)) {
              i = geometry::FindCamera(r.rig, key.cast<std::string>());
            } else {
              i = key.cast<int>();
              if (i < 0) i += static_cast<int>(r.rig.cameras.size());
            }
            if (i < 0 || i >= static_cast<int>(r.rig.cameras.size())) {
              throw py::index_error("no camera " + py::str(key).cast<std::string>());
            }
            return r.rig.cameras[i];
          },
          py::return_value_policy::reference_internal, "A camera by 0-based index or by name.")
      .def("__repr__", [](const PyRig& r) {
        std::string s = "<vergence.Rig";
        for (const Camera& c : r.rig.cameras) s += " '" + c.name + "'";
        return s + ">";
      });

  m.def(
      "g",
      [](const PyRig& rig, const PointArray& r, const py::object& normalising,
         const std::string& cameras) { return Project(rig, r, normalising, cameras, false); },
      py::arg("rig"), py::arg("r"), py::arg("normalising") = py::none(), py::arg("cameras") = "",
      "Stereo projection g(r) (eq. 1) of points r in W (shape (3,) or (N, 3), metres): the "
      "normalised measurement (y1x, y1y, y2x, y2y), shape (4,) or (N, 4); NaN where a point is "
      "not strictly in front of both cameras. With `normalising` (a rig), pixels are normalised "
      "with its intrinsics K_hat, i.e. views P = K_hat^-1 K R (how a controller with that "
      "calibration sees the true cameras).");
  m.def(
      "J_g",
      [](const PyRig& rig, const PointArray& r, const py::object& normalising,
         const std::string& cameras) { return Project(rig, r, normalising, cameras, true); },
      py::arg("rig"), py::arg("r"), py::arg("normalising") = py::none(), py::arg("cameras") = "",
      "The Jacobian J_g(r) = dg/dr (eq. 5), shape (4, 3) or (N, 4, 3), 1/m; NaN where g is "
      "undefined. Arguments as for g.");
  m.def(
      "triangulate",
      [](const PyRig& rig, const Eigen::Vector4d& y, int drop_row, const py::object& normalising,
         const std::string& cameras) -> py::object {
        const auto v = Views(rig, normalising, cameras);
        Require(drop_row >= -1 && drop_row <= 3, "drop_row: expected -1 (least squares) or 0..3");
        Eigen::Vector3d r;
        if (!geometry::Triangulate(v, y, drop_row, &r)) return py::none();
        return py::cast(r);
      },
      py::arg("rig"), py::arg("y"), py::arg("drop_row") = -1, py::arg("normalising") = py::none(),
      py::arg("cameras") = "",
      "The point r in W (3,) from a normalised measurement y (4,) (eq. 13-16): least squares "
      "over all four rows (drop_row=-1, the 'position' reduction) or the square solve without "
      "row drop_row (0..3; drop4 is 3). None when the system is rank deficient.");
}

}  // namespace vergence::python
