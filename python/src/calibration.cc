// Calibration from logged motions (calibration/calibrate.h), from NumPy arrays or a
// vergence.motions/1 log, as `vergence calibrate`.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>

#include "common.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/points_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/plugins/rig_loader.h"
#include "vergence/util/error.h"

namespace vergence::python {
namespace {

using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Rows RowsOf(const py::handle& obj, const std::string& what, int cols) {
  const Array a = obj.cast<Array>();
  Require(
      a.ndim() == 2 && (cols < 0 || a.shape(1) == cols),
      what + ": expected shape (N, " + (cols < 0 ? std::string("K") : std::to_string(cols)) + ")");
  return Eigen::Map<const Rows>(a.data(), a.shape(0), a.shape(1));
}

// A motion log from arrays: positions (S, 3) in W (m); orientations (S, 4) qw, qx, qy, qz of
// the tool in W or None; pixels (S, 2C) u1, v1, u2, v2, ... (NaN: not tracked), or None
// (observations of several points given separately).
io::MotionLog LogFromArrays(const py::handle& positions, const py::handle& orientations,
                            const Rows* pixels) {
  const Rows pos = RowsOf(positions, "positions", 3);
  io::MotionLog log;
  log.source = "positions";
  log.has_orientations = !orientations.is_none();
  Rows q;
  if (log.has_orientations) {
    q = RowsOf(orientations, "orientations", 4);
    Require(q.rows() == pos.rows(), "orientations: one row (qw, qx, qy, qz) per position");
  }
  if (pixels) {
    Require(pixels->rows() == pos.rows() && pixels->cols() % 2 == 0 && pixels->cols() >= 2,
            "observations: expected shape (S, 2C): u1, v1, ..., uC, vC per position");
    log.num_cameras = static_cast<int>(pixels->cols() / 2);
  }
  for (Eigen::Index s = 0; s < pos.rows(); ++s) {
    io::MotionSample m;
    m.t = static_cast<double>(s);
    m.position = pos.row(s).transpose();
    Require(m.position.allFinite(), "positions: row " + std::to_string(s) + " is not finite");
    if (log.has_orientations) {
      const Eigen::Quaterniond qq(q(s, 0), q(s, 1), q(s, 2), q(s, 3));
      // The log reader's rule (io/motions_csv.h): unit norm within 1e-3, then normalised.
      Require(std::abs(qq.norm() - 1.0) <= 1e-3,
              "orientations: row " + std::to_string(s) +
                  ": the quaternion (qw, qx, qy, qz) must have unit norm");
      m.orientation = qq.normalized();
    }
    if (pixels) {
      for (int i = 0; i < log.num_cameras; ++i) {
        const double u = (*pixels)(s, 2 * i), v = (*pixels)(s, 2 * i + 1);
        if (std::isfinite(u) && std::isfinite(v)) {
          m.pixels.push_back(Eigen::Vector2d(u, v));
        } else {
          m.pixels.push_back(std::nullopt);
        }
      }
    }
    log.samples.push_back(std::move(m));
  }
  return log;
}

py::dict CalibratePy(const py::object& positions, const py::object& orientations,
                     const py::object& observations, const py::object& log_file,
                     const py::object& points_file, const py::object& init,
                     const py::object& refine, const std::string& loss, double loss_scale,
                     int max_iterations, int threads, uint64_t seed, const py::object& cameras) {
  calibration::CalibrateOptions o;
  if (!refine.is_none()) o.refine = calibration::ParseRefine(refine.cast<std::string>());
  o.loss = calibration::ParseLoss(loss);
  o.loss_scale_px = loss_scale;
  o.max_iterations = max_iterations;
  o.threads = threads;
  o.seed = seed;
  o.Check();
  calibration::CalibrationData data;
  std::string log_name;
  if (!log_file.is_none()) {
    Require(positions.is_none() && orientations.is_none() && observations.is_none(),
            "give either log (a vergence.motions/1 file) or the arrays positions, ...");
    log_name = log_file.cast<std::string>();
    const io::MotionLog log = io::ReadMotions(log_name);
    if (points_file.is_none()) {
      data = calibration::FromMotionLog(log);
    } else {
      const std::string pf = points_file.cast<std::string>();
      data = calibration::FromPointObservations(
          log, io::ReadPointObservations(pf, static_cast<int>(log.samples.size()), log.num_cameras),
          pf);
    }
  } else {
    Require(!positions.is_none() && !observations.is_none(),
            "give log=FILE, or positions and observations (arrays)");
    Require(points_file.is_none(), "points: a file of observations goes with log=FILE");
    log_name = "(arrays)";
    const Rows obs = RowsOf(observations, "observations", -1);
    const bool per_point = obs.cols() == 5;  // pixel columns come in pairs
    if (!per_point) {
      data = calibration::FromMotionLog(LogFromArrays(positions, orientations, &obs));
    } else {
      // (K, 5) rows sample, camera, point, u, v (0-based), several tracked points.
      io::MotionLog log = LogFromArrays(positions, orientations, nullptr);
      std::vector<io::PointObservation> po;
      for (Eigen::Index k = 0; k < obs.rows(); ++k) {
        io::PointObservation p;
        p.sample = static_cast<int>(obs(k, 0));
        p.camera = static_cast<int>(obs(k, 1));
        p.point = static_cast<int>(obs(k, 2));
        p.uv = {obs(k, 3), obs(k, 4)};
        Require(p.sample >= 0 && p.sample < static_cast<int>(log.samples.size()) && p.camera >= 0 &&
                    p.point >= 0 && p.uv.allFinite(),
                "observations: row " + std::to_string(k) +
                    ": expected sample, camera, point (0-based), u, v");
        log.num_cameras = std::max(log.num_cameras, p.camera + 1);
        po.push_back(p);
      }
      data = calibration::FromPointObservations(log, po, "observations");
    }
  }
  geometry::Rig init_rig;
  std::string init_name;
  const bool has_init = !init.is_none();
  nlohmann::json base;
  if (has_init) {
    if (py::isinstance<py::str>(init)) {
      init_name = init.cast<std::string>();
      geometry::RigCheckOptions check;
      check.require_extrinsics = false;
      io::RigFile f = plugins::ReadRig(init_name, check);
      init_rig = f.rig;
      base = f.document;
    } else {
      const PyRig& r = init.cast<const PyRig&>();
      init_rig = r.rig;
      init_name = r.source;
      base = r.document;
    }
  }
  if (!cameras.is_none()) {
    std::vector<std::string> keys;  // names, or 0-based numbers
    for (const py::handle& c : cameras) {
      keys.push_back(py::isinstance<py::str>(c) ? c.cast<std::string>()
                                                : std::to_string(c.cast<int>()));
    }
    const std::vector<int> pick =
        calibration::CameraIndices(keys, data.num_cameras, has_init ? &init_rig : nullptr, 0);
    data = calibration::SelectCameras(data, pick);
    if (has_init) {
      geometry::Rig sub;
      for (int i : pick) sub.cameras.push_back(init_rig.cameras[i]);
      init_rig = sub;
    }
    base = nlohmann::json();
  }
  calibration::CalibrateSummary s;
  {
    py::gil_scoped_release release;
    s = calibration::Calibrate(data, has_init ? &init_rig : nullptr, o, init_name);
  }
  py::dict out;
  const nlohmann::json rig_doc =
      calibration::CalibratedRigJson(s, base.is_null() ? nullptr : &base);
  out["rig"] = PyRig{s.rig, rig_doc, "calibrate(" + log_name + ")"};
  out["rig_document"] = ToPython(rig_doc);
  out["parameters"] = s.parameter_names;
  out["units"] = s.parameter_units;
  out["covariance"] = s.covariance;
  out["covariance_ok"] = s.covariance_ok;
  out["sigma_px"] = s.sigma_px;
  const py::ssize_t n = static_cast<py::ssize_t>(s.residual_px.size());
  out["residual_px"] = Own(std::vector<double>(s.residual_px), {n});
  out["inlier"] = OwnFlags(std::vector<uint8_t>(s.inlier), {n});
  out["report"] = ToPython(calibration::CalibrationReportJson(s, log_name, init_name));
  out["warnings"] = s.warnings;
  return out;
}

}  // namespace

void BindCalibration(py::module_& m) {
  m.def(
      "calibrate", &CalibratePy, py::arg("positions") = py::none(),
      py::arg("orientations") = py::none(), py::arg("observations") = py::none(), py::kw_only(),
      py::arg("log") = py::none(), py::arg("points") = py::none(), py::arg("init") = py::none(),
      py::arg("refine") = py::none(), py::arg("loss") = "cauchy", py::arg("loss_scale") = 1.0,
      py::arg("max_iterations") = 100, py::arg("threads") = 1, py::arg("seed") = 1,
      py::arg("cameras") = py::none(),
      R"doc(Calibrates a rig from logged robot motions, as `vergence calibrate` (one Ceres problem over
every camera and, with orientations, the tracked point's offset in the tool frame; robust
loss, outlier flagging, a final least-squares solve on the inliers, its covariance).

Data, either log="motions.csv" (vergence.motions/1; points="obs.csv": observations of
several tracked points, idx,cam,point_id,u,v) or arrays: positions (S, 3) in W (m, the tracked
point, or the tool origin with orientations), orientations (S, 4) qw, qx, qy, qz of the tool
in W or None, observations (S, 2C) pixels u1, v1, ..., uC, vC per sample (raw, distorted;
NaN: not tracked) or (K, 5) rows sample, camera, point, u, v (0-based; several points, needs
orientations). init: a vergence.Rig or a rig file (poses to start from, or intrinsics only);
None: DLT and everything refined. refine: none|intrinsics|distortion|all; loss:
cauchy|huber|none; loss_scale (px); cameras: a subset (0-based numbers or init names).
Releases the GIL; threads: Ceres threads.

Returns a dict: rig (vergence.Rig; save() writes what calibrate --output writes),
rig_document (that JSON: std, covariance, calibration blocks), parameters (names in matrix
order, e.g. 'cam0.rx') and units, covariance (array, SI units squared), covariance_ok,
sigma_px, residual_px and inlier per observation, report (the vergence.calibration-report/1
document of calibrate --report: per camera RMS, sigmas, initialisation, solver, the one-pixel
accuracy, warnings) and warnings. That report has no "quality" section: the quality analysis
(held-out errors, bootstrap spread, observability: calibration/quality.h, which vergence
calibrate --report adds to its report) is not run here.)doc");
}

}  // namespace vergence::python
