#include "vergence/calibration/calibrate.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include "vergence/calibration/initialise.h"
#include "vergence/calibration/problem.h"
#include "vergence/calibration/reprojection_error.h"
#include "vergence/calibration/solver_log.h"
#include "vergence/calibration/streaming.h"
#include "vergence/calibration/time_offset.h"
#include "vergence/calibration/trajectory.h"
#include "vergence/geometry/camera.h"
#include "vergence/geometry/rig_parameter.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"
#include "vergence/util/progress.h"
#include "vergence/util/statistics.h"
#include "vergence/util/suggest.h"
#include "vergence/util/units.h"

namespace vergence::calibration {
namespace {

using internal::kRayleighMedian;

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

using internal::CamState;
using internal::ResidualNorms;
using internal::State;
using internal::TrackedPointOf;

// Least-squares tool points given the cameras: for each observation with normalised ray
// direction m (undistorted), m × R (x + Q p - c) = 0 is linear in p.
void SolveToolPoints(const CalibrationData& data, State* s, const std::vector<uint8_t>* use) {
  const int np = data.num_points;
  std::vector<Eigen::Matrix3d> AtA(np, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> Atb(np, Eigen::Vector3d::Zero());
  for (size_t k = 0; k < data.observations.size(); ++k) {
    if (use && !(*use)[k]) continue;
    const CalibrationObservation& o = data.observations[k];
    const geometry::Camera cam = s->cams[o.camera].ToCamera();
    const Eigen::Vector2d xn = geometry::PixelToNormalized(cam, o.uv);
    const Eigen::Vector3d m = Eigen::Vector3d(xn.x(), xn.y(), 1.0).normalized();
    Eigen::Matrix3d mx;
    mx << 0, -m.z(), m.y(), m.z(), 0, -m.x(), -m.y(), m.x(), 0;
    const Eigen::Matrix3d A = mx * cam.R * data.orientations[o.sample].toRotationMatrix();
    const Eigen::Vector3d b = -mx * cam.R * (data.positions[o.sample] - cam.c);
    AtA[o.point] += A.transpose() * A;
    Atb[o.point] += A.transpose() * b;
  }
  for (int p = 0; p < np; ++p) {
    const Eigen::Vector3d sol = AtA[p].completeOrthogonalDecomposition().solve(Atb[p]);
    if (sol.allFinite()) s->tools[p] = {sol.x(), sol.y(), sol.z()};
  }
}

// With a board: the rigid pose (Kabsch, no scale) that carries the board's points onto the
// tool points that SolveToolPoints found, over the points seen at least 3 times; the tool
// points then become the board's.
void FitBoardPose(const CalibrationData& data, State* s) {
  std::vector<int> seen(data.board_points.size(), 0);
  for (const CalibrationObservation& o : data.observations) ++seen[o.point];
  std::vector<int> use;
  for (size_t j = 0; j < seen.size(); ++j) {
    if (seen[j] >= 3) use.push_back(static_cast<int>(j));
  }
  if (use.size() < 3) return;
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  for (int j : use) {
    mx += data.board_points[j];
    my += Eigen::Vector3d(s->tools[j][0], s->tools[j][1], s->tools[j][2]);
  }
  mx /= static_cast<double>(use.size());
  my /= static_cast<double>(use.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int j : use) {
    const Eigen::Vector3d y(s->tools[j][0], s->tools[j][1], s->tools[j][2]);
    H += (y - my) * (data.board_points[j] - mx).transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  if (!R.allFinite()) return;
  s->SetBoardPose(Eigen::Quaterniond(R), my - R * mx);
}

struct Stage {
  std::unique_ptr<ceres::Problem> problem;  // null with the streaming solver
  ceres::Solver::Summary summary;
  Eigen::MatrixXd information;  // the streaming solver's Σ JᵀJ (plain least squares)
};

// Redraws the progress line (elapsed time) at every Ceres iteration.
class ProgressCallback : public ceres::IterationCallback {
 public:
  explicit ProgressCallback(Progress* progress) : progress_(progress) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    progress_->Add(0);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  Progress* progress_;
};

// Builds the problem over the observations marked in `use` and solves it.
Stage Solve(const CalibrationData& data, State* s, const std::vector<uint8_t>& use, Loss loss,
            double scale, const CalibrateOptions& options, Progress* progress) {
  Stage st;
  if (options.solver == Solver::kStreaming) {
    internal::StreamingStage ss =
        internal::SolveStreaming(data, s, use, loss, scale, options.max_iterations, options.threads,
                                 [progress] { progress->Add(0); });
    st.summary.iterations.resize(ss.iterations + 1);
    st.summary.total_time_in_seconds = ss.seconds;
    st.summary.termination_type = ss.converged ? ceres::CONVERGENCE : ceres::NO_CONVERGENCE;
    st.information = std::move(ss.information);
    progress->Add();
    return st;
  }
  st.problem =
      internal::BuildProblem(data, s, std::vector<double>(use.begin(), use.end()), loss, scale);
  ceres::Solver::Options so = internal::SolverOptions(options.max_iterations, options.threads);
  if (loss == Loss::kNone) {
    // The final stage converges to the minimum itself (the streaming solver reaches the same
    // one to 1e-9): its last step is taken, not dropped at the coarser tolerances.
    so.function_tolerance = internal::kFinalFunctionTolerance;
    so.parameter_tolerance = internal::kFinalParameterTolerance;
  }
  ProgressCallback callback(progress);
  so.callbacks.push_back(&callback);
  ceres::Solve(so, st.problem.get(), &st.summary);
  s->SyncBoard();
  progress->Add();
  return st;
}

Eigen::Vector3d SingularValuesOf(const std::vector<Eigen::Vector3d>& pts) {
  if (pts.size() < 2) return Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  C /= static_cast<double>(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();  // ascending
  return Eigen::Vector3d(ev(2), ev(1), ev(0));
}

const char* kAxisName[3] = {"x (image right)", "y (image down)", "z (optical axis)"};

// The pieces of Calibrate, in the order it runs them. One calibration's fixed inputs: the
// data, the options, the log's name for messages and the observations of each camera.
struct Run {
  const CalibrationData& data;
  const CalibrateOptions& options;
  std::string src;                       // the log, for messages
  int nc = 0;                            // cameras
  int np = 0;                            // tracked points (1 without orientations)
  std::vector<std::vector<int>> obs_of;  // per camera: indices into data.observations
  Progress* progress;                    // the steps: poses, solver stages, covariance
};

// The checks that need no camera: the rig's camera count, the units of the positions.
void CheckInput(const CalibrationData& data, const geometry::Rig* init,
                const CalibrateOptions& options, const std::string& init_source,
                const std::string& src) {
  Require(data.num_cameras >= 1, "the log has no cameras (no u1,v1 columns)", src);
  if (init) {
    Require(static_cast<int>(init->cameras.size()) == data.num_cameras,
            "the rig has " + std::to_string(init->cameras.size()) + " camera" +
                (init->cameras.size() == 1 ? "" : "s") + " but the log '" + src + "' has " +
                std::to_string(data.num_cameras) + " (u1,v1 .. u" +
                std::to_string(data.num_cameras) + ",v" + std::to_string(data.num_cameras) +
                "); give a rig with one camera per log camera, in the same order",
            init_source, 0, "cameras");
  }
  Require(!data.has_orientations || data.orientations.size() == data.positions.size(),
          "internal: orientations and positions differ in count", src);
  // Units: a robot workspace in metres is well within a few metres of the base.
  double max_abs = 0;
  for (const Eigen::Vector3d& p : data.positions)
    max_abs = std::max(max_abs, p.cwiseAbs().maxCoeff());
  Require(max_abs <= options.max_position_m,
          "positions look like millimetres: the largest |x|, |y| or |z| is " +
              util::Format("%.6g", max_abs) + " m (more than " +
              util::Format("%g", options.max_position_m) +
              " m from the robot base); vergence.motions/1 positions are in metres (divide by "
              "1000)",
          src);
}

// The estimate against the memory allowed (max_memory, or what the machine has available).
void CheckMemory(const CalibrationEstimate& e, const std::string& src) {
  if (e.limit == 0) return;
  Require(e.bytes <= static_cast<double>(e.limit),
          "the log has " + std::to_string(e.observations) + " observations (" +
              std::to_string(e.samples) + " samples); calibrating it needs about " +
              std::to_string(static_cast<uint64_t>(e.bytes)) + " bytes (" +
              util::Format("%.3g", e.bytes / 1e9) + " GB, " + ToString(e.solver) +
              " solver) but only " + std::to_string(e.limit) + " bytes (" +
              util::Format("%.3g", e.limit / 1e9) + " GB) are allowed: raise the limit with " +
              Param("max_memory") +
              " (bytes) where the machine has the memory, calibrate a subsample of the log "
              "(every k-th row) or use a machine with more memory",
          src);
}

// The tool offset against the tool's rotations (docs/method.md, "Degenerate logs"): with
// S = mean over the poses of (Q_k − Q̄)ᵀ(Q_k − Q̄), √eig(S) is about the RMS tilt (radians)
// about the axes that move the offset's component along the eigenvector (tool frame); a
// direction the tool never turns away from leaves that component of the offset
// indistinguishable from a shift of every camera.
void CheckToolRotation(const CalibrationData& data, const CalibrateOptions& options,
                       const std::string& src, CalibrateSummary* out) {
  if (!data.has_orientations) return;
  std::vector<uint8_t> seen(data.positions.size(), 0);
  for (const CalibrationObservation& o : data.observations) seen[o.sample] = 1;
  std::vector<Eigen::Matrix3d> Q;
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  for (size_t k = 0; k < seen.size(); ++k) {
    if (!seen[k]) continue;
    Q.push_back(data.orientations[k].normalized().toRotationMatrix());
    mean += Q.back();
  }
  if (Q.empty()) return;
  mean /= static_cast<double>(Q.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const Eigen::Matrix3d& q : Q) S += (q - mean).transpose() * (q - mean);
  S /= static_cast<double>(Q.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  const Eigen::Vector3d tilt_deg = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() * util::kRadToDeg;
  const Eigen::Vector3d v = es.eigenvectors().col(0);
  int axis = 0;
  v.cwiseAbs().maxCoeff(&axis);
  const std::string tool = data.num_points > 1 ? "toolN" : "tool";
  const std::string name = std::abs(v[axis]) > 0.9
                               ? tool + "." + "xyz"[axis]
                               : "the offset along (" + util::Format("%.2f", v.x()) + ", " +
                                     util::Format("%.2f", v.y()) + ", " +
                                     util::Format("%.2f", v.z()) + ") in the tool frame";
  const std::string others = axis == 0 ? "y or z" : axis == 1 ? "x or z" : "x or y";
  if (tilt_deg[2] < options.min_tool_tilt_deg) {
    throw InputError(
        Where(src) + "the tool's orientation never changes (it turns by at most " +
        util::Format("%.2f", tilt_deg[2]) + "° RMS over the " + std::to_string(Q.size()) +
        " poses): the tracked point's offset in the tool frame (" + tool + ".x, " + tool + ".y, " +
        tool +
        ".z) cannot be separated from the camera positions; add poses that tilt the tool about "
        "at least two of its axes by 20° or more (or, when the logged position is the tracked "
        "point itself, leave the qw,qx,qy,qz columns out)");
  }
  const std::string what = "the tool turns only about one axis (RMS tilt " +
                           util::Format("%.2f", tilt_deg[0]) + "° about the axes that move " +
                           name + ", " + util::Format("%.1f", tilt_deg[1]) + "° and " +
                           util::Format("%.1f", tilt_deg[2]) + "° about the others): ";
  const std::string fix = "add poses that tilt the tool about its " +
                          (std::abs(v[axis]) > 0.9 ? others : std::string("other")) +
                          " axis by 20° or more";
  if (tilt_deg[0] < options.min_tool_tilt_deg) {
    throw InputError(Where(src) + what + name + " cannot be separated from the camera positions; " +
                     fix);
  }
  if (tilt_deg[0] < options.warn_tool_tilt_deg) {
    out->warnings.push_back("the tool turns little about the axes that move " + name +
                            " (RMS tilt " + util::Format("%.2f", tilt_deg[0]) +
                            "°): it is only weakly separated from the camera positions; " + fix);
  }
}

// A camera whose focal length is estimated needs its points spread in depth: the spread of
// their depths (standard deviation along its optical axis) over their mean distance.
void CheckDepthSpread(const CalibrationData& data, const State& s,
                      const std::vector<std::vector<int>>& obs_of, const CalibrateOptions& options,
                      const std::string& src, CalibrateSummary* out) {
  for (size_t i = 0; i < s.cams.size(); ++i) {
    const CamState& cs = s.cams[i];
    if (!cs.free_k || obs_of[i].empty()) continue;
    const geometry::Camera cam = cs.ToCamera();
    double sum = 0, sum2 = 0;
    for (int k : obs_of[i]) {
      const double z = cam.PointInCam(TrackedPointOf(data, s, data.observations[k])).z();
      sum += z;
      sum2 += z * z;
    }
    const double n = static_cast<double>(obs_of[i].size());
    const double mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    const double ratio = sd / std::abs(mean);
    const std::string what =
        "camera '" + cs.name + "': the points it sees span " + util::Format("%.3g", 1e3 * sd) +
        " mm (standard deviation) along its optical axis at " + util::Format("%.3g", mean) +
        " m (" + util::Format("%.2g", 100 * ratio) + " % of the distance), so its focal length (" +
        cs.name + ".fx, " + cs.name + ".fy) ";
    const std::string fix = "; move the robot toward and away from the camera over at least " +
                            util::Format("%.0f", 100 * options.warn_depth_spread) +
                            " % of its distance, or give " + Param("init") +
                            " with the camera's intrinsics and keep them fixed";
    if (ratio < options.min_depth_spread) {
      throw InputError(Where(src) + what + "cannot be separated from its distance (" + cs.name +
                       ".cz along the optical axis)" + fix);
    }
    if (ratio < options.warn_depth_spread) {
      out->warnings.push_back(
          WithFieldNames(what + "is only weakly separated from its distance" + fix));
    }
  }
}

// Per camera: the observations it made (range-checked).
std::vector<std::vector<int>> ObservationsPerCamera(const CalibrationData& data, int nc, int np,
                                                    const std::string& src) {
  std::vector<std::vector<int>> obs_of(nc);
  for (size_t k = 0; k < data.observations.size(); ++k) {
    const CalibrationObservation& o = data.observations[k];
    Require(o.camera >= 0 && o.camera < nc && o.sample >= 0 &&
                o.sample < static_cast<int>(data.positions.size()) && o.point >= 0 && o.point < np,
            "internal: observation " + std::to_string(k) + " is out of range", src);
    obs_of[o.camera].push_back(static_cast<int>(k));
  }
  return obs_of;
}

// Camera i: its name, the checks on what it saw (count, collinear, coplanar), the starting
// values from `init` and how the rest is initialised. Returns whether its intrinsics are known.
bool SetUpCamera(const Run& run, int i, const geometry::Rig* init, const std::string& init_source,
                 CamState* cs, CalibrateSummary* out) {
  const CalibrateOptions& options = run.options;
  const std::string& src = run.src;
  cs->name =
      init ? init->cameras[i].name
           : (i < static_cast<int>(options.camera_names.size()) ? options.camera_names[i]
                                                                : "cam" + std::to_string(i + 1));
  out->cameras[i].name = cs->name;
  const int n_obs = static_cast<int>(run.obs_of[i].size());
  Require(n_obs >= options.min_observations,
          "too few samples for camera " + std::to_string(i + 1) + " ('" + cs->name +
              "'): " + std::to_string(n_obs) + " usable observation" + (n_obs == 1 ? "" : "s") +
              ", at least " + std::to_string(options.min_observations) +
              " are needed (log more motions where this camera sees the tracked point)",
          src);
  std::vector<int> poses_seen;
  for (int k : run.obs_of[i]) poses_seen.push_back(run.data.observations[k].sample);
  std::sort(poses_seen.begin(), poses_seen.end());
  const int n_poses =
      static_cast<int>(std::unique(poses_seen.begin(), poses_seen.end()) - poses_seen.begin());
  if (n_poses < options.warn_camera_poses) {
    out->warnings.push_back("camera '" + cs->name + "' sees the tracked point in only " +
                            std::to_string(n_poses) + " poses: its six pose parameters rest on " +
                            "them alone; log at least " +
                            std::to_string(options.warn_camera_poses) +
                            " poses this camera sees, spread over its image and in depth");
  }
  std::vector<Eigen::Vector3d> pts;
  for (int k : run.obs_of[i]) pts.push_back(run.data.positions[run.data.observations[k].sample]);
  const Eigen::Vector3d sv = SingularValuesOf(pts);
  out->cameras[i].planarity = sv;
  Require(sv(0) > 0 && (run.data.has_orientations || sv(1) > 1e-3 * sv(0)),
          "the positions seen by camera '" + cs->name + "' are collinear (spread " +
              util::Format("%.3g", sv(0)) + " m along one line, " + util::Format("%.3g", sv(1)) +
              " m across): the camera's rotation about that line cannot be found; move the "
              "robot over an area or a volume, not along a line",
          src);
  const bool has_k = init && init->cameras[i].has_intrinsics;
  if (!has_k) {
    Require(sv(2) > 1e-3 * sv(0),
            "the positions seen by camera '" + cs->name +
                "' are coplanar and the camera's intrinsics are unknown: the DLT needs points "
                "off a plane; move the robot through a volume, or give " +
                Param("init") + " with intrinsics",
            src);
  }
  if (sv(2) < 0.05 * sv(0)) {
    out->warnings.push_back("camera '" + cs->name + "': the positions it saw are nearly " +
                            (sv(1) < 0.05 * sv(0) ? "collinear" : "coplanar") + " (spread " +
                            util::Format("%.3g", sv(0)) + ", " + util::Format("%.3g", sv(1)) +
                            ", " + util::Format("%.3g", sv(2)) +
                            " m): depth and rotation are poorly separated; move the robot "
                            "through a volume, including toward and away from the camera");
  }
  if (init) {
    const geometry::Camera& ic = init->cameras[i];
    if (ic.has_intrinsics) cs->SetIntrinsics(ic);
    if (ic.has_extrinsics) {
      Require(ic.has_intrinsics,
              "camera '" + ic.name +
                  "' has a pose but no K: give its intrinsics too, or "
                  "neither (then they are estimated)",
              init_source, 0, "cameras[" + std::to_string(i) + "]");
      cs->SetPose(ic.R, ic.c);
      cs->initialisation = "init";
    }
  }
  if (cs->initialisation.empty()) cs->initialisation = has_k ? "pnp-ransac" : "dlt-ransac";
  out->cameras[i].initialisation = cs->initialisation;
  return has_k;
}

// Every camera set up; which parameters are free (out->refine); every tracked point seen.
State InitialState(const Run& run, const geometry::Rig* init, const std::string& init_source,
                   CalibrateSummary* out) {
  const CalibrateOptions& options = run.options;
  State s;
  s.cams.resize(run.nc);
  s.tools.assign(run.np, {0.0, 0.0, 0.0});
  out->cameras.resize(run.nc);
  bool all_intrinsics = true;
  for (int i = 0; i < run.nc; ++i) {
    const bool has_k = SetUpCamera(run, i, init, init_source, &s.cams[i], out);
    all_intrinsics = all_intrinsics && has_k;
  }
  out->refine = options.refine ? *options.refine : (all_intrinsics ? Refine::kNone : Refine::kAll);
  for (CamState& cs : s.cams) {
    const bool dlt = cs.initialisation == "dlt-ransac";
    cs.free_k = dlt || out->refine == Refine::kIntrinsics || out->refine == Refine::kAll;
    cs.free_d = (dlt && !options.refine) || out->refine == Refine::kDistortion ||
                out->refine == Refine::kAll;
    // Without --init and without --refine: the radial k1, k2 only; p1, p2, k3 are not
    // determined by a workspace that fills a fraction of the image, and stay zero.
    if (dlt && !options.refine) cs.free_dist = {true, true, false, false, false};
  }
  if (!run.data.board_points.empty()) {
    s.board = true;
    s.board_points = run.data.board_points;
    s.SyncBoard();
    internal::CheckBoardViews(run.data, s.cams, out->refine, run.src);
  } else if (run.data.has_orientations) {
    std::vector<int> seen(run.np, 0);
    for (const auto& o : run.data.observations) ++seen[o.point];
    for (int p = 0; p < run.np; ++p) {
      Require(seen[p] >= 3,
              "tracked point " + std::to_string(p + 1) + " has " + std::to_string(seen[p]) +
                  " observations; at least 3 are needed",
              run.src);
    }
  }
  return s;
}

// Initialisation of the cameras without a pose in `init` (RANSAC PnP or DLT), alternating
// with the tool points when they are unknown.
void InitialisePoses(const Run& run, State* s) {
  const CalibrationData& data = run.data;
  bool any_from_data = false;
  for (const CamState& cs : s->cams) any_from_data = any_from_data || cs.initialisation != "init";
  const int rounds = data.has_orientations && any_from_data ? 4 : 1;
  for (int round = 0; round < rounds; ++round) {
    for (int i = 0; i < run.nc; ++i) {
      CamState& cs = s->cams[i];
      if (cs.initialisation == "init") continue;
      std::vector<Eigen::Vector3d> pts;
      std::vector<Eigen::Vector2d> px;
      for (int k : run.obs_of[i]) {
        pts.push_back(TrackedPointOf(data, *s, data.observations[k]));
        px.push_back(data.observations[k].uv);
      }
      PoseInitOptions pio;
      pio.iterations = run.options.ransac_iterations;
      pio.seed = run.options.seed + i;
      pio.threshold_px = run.options.ransac_threshold_px;
      // With the tool offset still unknown the first rounds see errors of the offset's size.
      if (data.has_orientations && round + 1 < rounds) pio.threshold_px *= 8;
      std::optional<geometry::Camera> cam;
      if (cs.initialisation == "pnp-ransac") {
        cam = InitialisePnp(cs.ToCamera(), pts, px, pio);
      } else {
        cam = InitialiseDlt(pts, px, pio);
        if (cam) {
          const int w = cs.width, h = cs.height;
          cs.SetIntrinsics(*cam);
          cs.width = w;
          cs.height = h;
        }
      }
      Require(cam.has_value(),
              "cannot initialise camera '" + cs.name + "' from the data (" +
                  (cs.initialisation == "pnp-ransac" ? "solvePnPRansac" : "DLT") +
                  " found no consistent pose); give " + Param("init") + " with a nominal pose",
              run.src);
      cs.SetPose(cam->R, cam->c);
    }
    if (data.has_orientations) SolveToolPoints(data, s, nullptr);
    if (s->board) FitBoardPose(data, s);
  }
}

// One solve over the observations in `use`, counted into `out`.
Stage RunStage(const Run& run, State* s, const std::vector<uint8_t>& use, Loss loss, double scale,
               CalibrateSummary* out) {
  Stage st = Solve(run.data, s, use, loss, scale, run.options, run.progress);
  out->iterations += static_cast<int>(st.summary.iterations.size()) - 1;
  out->solve_seconds += st.summary.total_time_in_seconds;
  ++out->stages;
  out->termination = ceres::TerminationTypeToString(st.summary.termination_type);
  out->converged = st.summary.termination_type == ceres::CONVERGENCE;
  return st;
}

// The refinement: with a robust loss, a graduated robust scale, outlier flagging per camera
// and plain least squares on the inliers (marked in *use); without, one plain solve. Returns
// the final stage (its problem gives the covariance).
Stage Refinement(const Run& run, State* s, std::vector<uint8_t>* use, CalibrateSummary* out) {
  const CalibrateOptions& options = run.options;
  const size_t n_obs = run.data.observations.size();
  use->assign(n_obs, 1);
  out->loss = options.loss;
  out->loss_scale_px = options.loss_scale_px;
  if (options.loss == Loss::kNone) {
    run.progress->SetTotal(run.progress->Done() + 1 + options.covariance);
    return RunStage(run, s, *use, Loss::kNone, 1.0, out);
  }
  // Graduated robust scale: from the size of the initial residuals down to loss_scale_px.
  // The coarse stages (scale above loss_scale_px) only have to reach the basin of the
  // solution: they use at most kCoarseObservations per camera (an even subsample).
  constexpr int kCoarseObservations = 300;
  std::vector<uint8_t> coarse(n_obs, 0);
  for (int i = 0; i < run.nc; ++i) {
    const int n_i = static_cast<int>(run.obs_of[i].size());
    const int step = std::max(1, (n_i + kCoarseObservations - 1) / kCoarseObservations);
    for (int j = 0; j < n_i; j += step) coarse[run.obs_of[i][j]] = 1;
  }
  double scale =
      std::max(options.loss_scale_px, 2.0 * util::UpperMedian(ResidualNorms(run.data, *s)));
  // Stages left: the robust ones (the scale falls at least 4 times a stage down to
  // loss_scale_px), the plain one on the inliers, the covariance.
  auto stages_left = [&] {
    const int robust =
        1 +
        static_cast<int>(std::ceil(std::log(scale / options.loss_scale_px) / std::log(4.0) - 1e-9));
    run.progress->SetTotal(run.progress->Done() + robust + 1 + options.covariance);
  };
  for (;;) {
    stages_left();
    if (scale > options.loss_scale_px) *use = coarse;
    RunStage(run, s, *use, options.loss, scale, out);
    use->assign(n_obs, 1);
    if (scale <= options.loss_scale_px) break;
    scale = std::max(options.loss_scale_px,
                     std::min(scale / 4.0, 2.0 * util::UpperMedian(ResidualNorms(run.data, *s))));
  }
  run.progress->SetTotal(run.progress->Done() + 1 + options.covariance);
  // Outlier flagging per camera, then plain least squares on the inliers.
  const std::vector<double> r = ResidualNorms(run.data, *s);
  for (int i = 0; i < run.nc; ++i) {
    std::vector<double> ri;
    for (int k : run.obs_of[i]) ri.push_back(r[k]);
    const double sigma = util::UpperMedian(ri) / kRayleighMedian;
    out->cameras[i].sigma_px = sigma;
    const double thr = std::max(options.outlier_min_px, options.outlier_sigmas * sigma);
    for (int k : run.obs_of[i]) (*use)[k] = r[k] <= thr;
  }
  return RunStage(run, s, *use, Loss::kNone, 1.0, out);
}

// Residuals, inliers and per-camera RMS with their checks and warnings. Returns the
// residual sum of squares over the inliers; *m: the number of inlier residuals (2 per
// observation).
double Statistics(const Run& run, const State& s, const std::vector<uint8_t>& use,
                  CalibrateSummary* out, int* m) {
  const CalibrateOptions& options = run.options;
  out->residual_px = ResidualNorms(run.data, s);
  out->inlier = use;
  double rss = 0;
  *m = 0;
  for (int i = 0; i < run.nc; ++i) {
    CameraStats& cst = out->cameras[i];
    double ss = 0;
    for (int k : run.obs_of[i]) {
      if (use[k]) {
        ++cst.used;
        ss += out->residual_px[k] * out->residual_px[k];
      } else {
        ++cst.rejected;
      }
    }
    cst.rms_px = cst.used ? std::sqrt(ss / cst.used) : NAN;
    if (options.loss == Loss::kNone) cst.sigma_px = cst.rms_px;
    rss += ss;
    *m += 2 * cst.used;
    Require(cst.used >= options.min_observations,
            "too few samples for camera '" + cst.name + "' after rejecting outliers: " +
                std::to_string(cst.used) + " inliers of " + std::to_string(run.obs_of[i].size()) +
                " (at least " + std::to_string(options.min_observations) + " needed)",
            run.src);
    const double frac = static_cast<double>(cst.rejected) / run.obs_of[i].size();
    if (frac > 0.2) {
      out->warnings.push_back("camera '" + cst.name + "': " + util::Format("%.0f", 100 * frac) +
                              "% of its observations were rejected as outliers: check the "
                              "tracker and the log's camera order");
    }
    if (cst.rms_px > 5 * options.loss_scale_px) {
      out->warnings.push_back("camera '" + cst.name + "': RMS reprojection error " +
                              util::Format("%.2f", cst.rms_px) +
                              " px is large: the model does not fit (wrong intrinsics, units, "
                              "timing, or a camera that moved during the log)");
    }
  }
  if (run.data.has_orientations && run.data.board_points.empty()) {
    std::vector<int> inliers_of_point(run.np, 0);
    for (size_t k = 0; k < use.size(); ++k)
      inliers_of_point[run.data.observations[k].point] += use[k];
    for (int p = 0; p < run.np; ++p) {
      Require(inliers_of_point[p] >= 3,
              "tracked point " + std::to_string(p + 1) + " has " +
                  std::to_string(inliers_of_point[p]) +
                  " observations left after rejecting outliers; at least 3 are needed",
              run.src);
    }
  }
  return rss;
}

// The free parameter blocks in covariance order, with their names and units in `out`.
std::vector<const double*> FreeParameters(const Run& run, State* s, CalibrateSummary* out) {
  std::vector<const double*> blocks;
  auto add = [&](const std::string& prefix, std::initializer_list<const char*> names,
                 const char* unit) {
    for (const char* a : names) {
      out->parameter_names.push_back(prefix + "." + a);
      out->parameter_units.push_back(unit);
    }
  };
  // Camera parameters are named and unitised by the one rig-parameter table.
  using K = geometry::ParameterKind;
  auto add_rig = [&](const std::string& camera, std::initializer_list<K> kinds) {
    for (K k : kinds) add(camera, {geometry::Info(k).name}, geometry::Info(k).unit);
  };
  for (CamState& cs : s->cams) {
    blocks.push_back(cs.q);
    add_rig(cs.name, {K::kRotX, K::kRotY, K::kRotZ});
    blocks.push_back(cs.c);
    add_rig(cs.name, {K::kCentreX, K::kCentreY, K::kCentreZ});
    if (cs.free_k) {
      blocks.push_back(cs.k);
      add_rig(cs.name, {K::kFx, K::kFy, K::kU0, K::kV0});
    }
    if (cs.free_d) {
      blocks.push_back(cs.d);
      const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
      for (int j = 0; j < 5; ++j) {
        if (cs.free_dist[j]) add(cs.name, {names[j]}, "1");
      }
    }
  }
  if (s->board) {
    blocks.push_back(s->board_q);
    add("board", {"rx", "ry", "rz"}, "rad");
    blocks.push_back(s->board_t);
    add("board", {"x", "y", "z"}, "m");
  } else if (run.data.has_orientations) {
    for (int p = 0; p < run.np; ++p) {
      blocks.push_back(s->tools[p].data());
      add(run.np == 1 ? "tool" : "tool" + std::to_string(p + 1), {"x", "y", "z"}, "m");
    }
  }
  if (s->time_offset_free) {
    blocks.push_back(s->time_offset);
    out->parameter_names.push_back("time_offset");
    out->parameter_units.push_back("s");
  }
  return blocks;
}

// The covariance of the free parameters, tangent space, at the final solution, scaled by the
// noise estimate (out->sigma_px).
void Covariance(const Run& run, const std::vector<const double*>& blocks, int m, const Stage& stage,
                CalibrateSummary* out) {
  const int n_par = static_cast<int>(out->parameter_names.size());
  ceres::Problem* problem = stage.problem.get();
  if (!problem && m > n_par && stage.information.rows() == n_par &&
      internal::CovarianceOfInformation(stage.information, &out->covariance)) {
    out->covariance *= out->sigma_px * out->sigma_px;
    out->covariance_ok = out->covariance.allFinite();
  }

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.num_threads = run.options.threads;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t a = 0; a < blocks.size(); ++a)
    for (size_t b = a; b < blocks.size(); ++b) pairs.emplace_back(blocks[a], blocks[b]);
  if (problem && m > n_par && cov.Compute(pairs, problem)) {
    out->covariance.resize(n_par, n_par);
    std::vector<double> buf(n_par * n_par);
    if (cov.GetCovarianceMatrixInTangentSpace(blocks, buf.data())) {
      for (int a = 0; a < n_par; ++a)
        for (int b = 0; b < n_par; ++b) out->covariance(a, b) = buf[a * n_par + b];
      out->covariance *= out->sigma_px * out->sigma_px;
      out->covariance_ok = out->covariance.allFinite();
    }
  }
  if (!out->covariance_ok) {
    out->covariance.resize(0, 0);
    out->warnings.push_back(
        "the covariance could not be computed (the problem is rank deficient: some parameter "
        "is not determined by these motions); no standard deviations are reported");
  }
}

// Standard deviations per camera and tool point, read off the covariance (in the order of
// FreeParameters).
void StandardDeviations(const State& s, CalibrateSummary* out) {
  int off = 0;
  for (size_t i = 0; i < s.cams.size(); ++i) {
    const CamState& cs = s.cams[i];
    CameraStats& cst = out->cameras[i];
    const Eigen::Matrix3d Crot = out->covariance.block<3, 3>(off, off);
    const Eigen::Matrix3d Cc = out->covariance.block<3, 3>(off + 3, off + 3);
    cst.std_rotation_deg = Crot.diagonal().cwiseSqrt() * util::kRadToDeg;
    cst.std_centre_mm = Cc.diagonal().cwiseSqrt() * 1e3;
    const Eigen::Matrix3d R = out->rig.cameras[i].R;
    cst.std_centre_cam_mm = (R * Cc * R.transpose()).diagonal().cwiseSqrt() * 1e3;
    off += 6;
    if (cs.free_k) {
      const char* names[4] = {"fx", "fy", "u0", "v0"};
      for (int a = 0; a < 4; ++a)
        cst.std_intrinsics.emplace_back(names[a], std::sqrt(out->covariance(off + a, off + a)));
      off += 4;
    }
    if (cs.free_d) {
      const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
      for (int a = 0; a < 5; ++a) {
        if (!cs.free_dist[a]) continue;
        cst.std_intrinsics.emplace_back(names[a], std::sqrt(out->covariance(off, off)));
        ++off;
      }
    }
  }
  for (int p = 0; p < static_cast<int>(out->tool_points.size()); ++p) {
    out->tool_points_std[p] = out->covariance.block<3, 3>(off, off).diagonal().cwiseSqrt();
    off += 3;
  }
  if (out->has_board) {
    out->board_std_rotation_deg =
        out->covariance.block<3, 3>(off, off).diagonal().cwiseSqrt() * util::kRadToDeg;
    out->board_std_translation_mm =
        out->covariance.block<3, 3>(off + 3, off + 3).diagonal().cwiseSqrt() * 1e3;
  }
  if (s.time_offset_free) {
    const int last = static_cast<int>(out->covariance.rows()) - 1;
    out->time_offset.std_s = std::sqrt(out->covariance(last, last));
  }
}

// Poorly observable parameters, with motions that would help.
void ObservabilityWarnings(const CalibrateOptions& options, const State& s, CalibrateSummary* out) {
  for (size_t i = 0; i < out->cameras.size(); ++i) {
    const CameraStats& cst = out->cameras[i];
    for (int a = 0; a < 3; ++a) {
      if (cst.std_rotation_deg[a] > options.warn_std_deg) {
        out->warnings.push_back(
            "camera '" + cst.name + "': its rotation about its " + kAxisName[a] +
            " axis is poorly observable (σ = " + util::Format("%.3g", cst.std_rotation_deg[a]) +
            "°); " +
            (a == 2 ? "spread the motions over the whole image, out to its corners"
                    : "move the robot over a wider part of the image and over a larger depth "
                      "range (toward and away from the camera)"));
      }
      if (cst.std_centre_cam_mm[a] > options.warn_std_mm) {
        out->warnings.push_back(
            "camera '" + cst.name + "': its position along its " + kAxisName[a] +
            " axis is poorly observable (σ = " + util::Format("%.3g", cst.std_centre_cam_mm[a]) +
            " mm); " +
            (a == 2 ? "move the robot over a larger depth range and out to the image edges "
                      "(a wider field of view of the motions separates depth from focal "
                      "length and rotation)"
                    : "move the robot over a larger depth range, so that the camera's position "
                      "is separated from its rotation"));
      }
    }
    for (const auto& [name, sd] : cst.std_intrinsics) {
      const bool focal = name == "fx" || name == "fy", centre = name == "u0" || name == "v0";
      const bool bad = focal ? sd > 0.01 * s.cams[i].k[0] : centre ? sd > 5.0 : sd > 0.05;
      if (bad) {
        out->warnings.push_back("camera '" + cst.name + "': intrinsic " + name +
                                " is poorly observable (σ = " + util::Format("%.3g", sd) +
                                "); cover the whole image and a larger depth range, or keep "
                                "the intrinsics fixed (refine none) when they were "
                                "calibrated offline");
      }
    }
  }
  for (size_t p = 0; p < out->tool_points.size(); ++p) {
    for (int a = 0; a < 3; ++a) {
      if (1e3 * out->tool_points_std[p][a] > options.warn_std_mm) {
        out->warnings.push_back(
            std::string("the tracked point's offset along the tool's ") + "xyz"[a] +
            " axis is poorly observable (σ = " +
            util::Format("%.3g", 1e3 * out->tool_points_std[p][a]) +
            " mm); rotate the tool more (tilts of 30° or more) about the tool axes "
            "perpendicular to " +
            "xyz"[a]);
      }
    }
  }
}

// The calibrated rig and tool points; with a covariance, their standard deviations and the
// observability warnings; the paper's one-pixel analysis at the centre of the tracked points.
void AssembleResults(const Run& run, const State& s, const std::vector<uint8_t>& use,
                     CalibrateSummary* out) {
  for (int i = 0; i < run.nc; ++i) out->rig.cameras.push_back(s.cams[i].ToCamera());
  out->has_tool_points = run.data.has_orientations && !s.board;
  if (s.board) {
    out->has_board = true;
    out->board_rotation =
        Eigen::Quaterniond(s.board_q[0], s.board_q[1], s.board_q[2], s.board_q[3]).normalized();
    out->board_translation = Eigen::Vector3d(s.board_t[0], s.board_t[1], s.board_t[2]);
    out->board_points = s.board_points;
  } else if (run.data.has_orientations) {
    for (int p = 0; p < run.np; ++p) {
      out->tool_points.emplace_back(s.tools[p][0], s.tools[p][1], s.tools[p][2]);
      out->tool_points_std.push_back(Eigen::Vector3d::Constant(NAN));
    }
  }
  if (out->covariance_ok) {
    StandardDeviations(s, out);
    ObservabilityWarnings(run.options, s, out);
  }
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int nk = 0;
  for (size_t k = 0; k < use.size(); ++k) {
    if (!use[k]) continue;
    centre += TrackedPointOf(run.data, s, run.data.observations[k]);
    ++nk;
  }
  if (nk) out->one_pixel = PredictOnePixelAccuracy(out->rig, centre / nk);
}

// The clock offset's figures and, where it matters, a warning: an assumed offset the data
// contradict by more than three of its σ, or an estimated one whose uncertainty alone moves a
// centre by more than warn_std_mm.
void TimeOffsetResults(const Run& run, const State& s, const std::vector<uint8_t>& use,
                       CalibrateSummary* out) {
  TimeOffsetResult& r = out->time_offset;
  r.present = true;
  r.mode = run.options.time_offset.mode;
  r.seconds = r.mode == TimeOffsetMode::kEstimate ? s.time_offset[0]
              : r.mode == TimeOffsetMode::kFixed  ? run.options.time_offset.seconds
                                                  : 0.0;
  r.speed_m_s = SpeedAtImages(run.data)[0];
  if (r.mode == TimeOffsetMode::kEstimate &&
      std::abs(r.seconds) >= 0.999 * run.options.max_time_offset_s) {
    out->warnings.push_back(
        util::Format("the clock offset stopped at its bound (%.1f ms): the images and the robot "
                     "disagree by more than that, or the motion does not determine it; check "
                     "the stamps' clocks or raise ",
                     1e3 * r.seconds) +
        Param("max_time_offset"));
  }
  if (!internal::TimeOffsetFigures(run.data, s, use, *out, &r) || r.effect_mm.empty()) return;
  const double effect = *std::max_element(r.effect_mm.begin(), r.effect_mm.end());
  if (r.mode != TimeOffsetMode::kEstimate &&
      std::abs(r.indicated_s - r.seconds) > 3 * r.indicated_std_s) {
    out->warnings.push_back(
        util::Format(
            "the images and the robot disagree about the clock: the data point to an offset of "
            "%.1f ± %.1f ms (assumed %.1f ms), which moves the camera centres by up to %.2f mm at "
            "this log's speed (%.3f m/s); calibrate with ",
            1e3 * r.indicated_s, 1e3 * r.indicated_std_s, 1e3 * r.seconds, effect, r.speed_m_s) +
        Param("time_offset") + " estimate");
  }
  if (r.mode == TimeOffsetMode::kEstimate && effect > run.options.warn_std_mm) {
    out->warnings.push_back(util::Format(
        "the clock offset is poorly observable (σ = %.2f ms at an RMS tool speed of %.3f m/s): "
        "its uncertainty alone moves the camera centres by up to %.2f mm; move faster, or "
        "give the offset if it is known",
        1e3 * r.std_s, r.speed_m_s, effect));
  }
}

}  // namespace

CalibrationData FromMotionLog(const io::MotionLog& log) {
  CalibrationData d;
  d.num_cameras = log.num_cameras;
  d.num_points = 1;
  d.has_orientations = log.has_orientations;
  d.source = log.source;
  d.log_source = log.source;
  for (size_t s = 0; s < log.samples.size(); ++s) {
    const io::MotionSample& m = log.samples[s];
    d.positions.push_back(m.position);
    d.sample_times.push_back(m.t);
    d.sample_lines.push_back(m.line);
    if (log.has_orientations) d.orientations.push_back(m.orientation);
    for (int i = 0; i < log.num_cameras && i < static_cast<int>(m.pixels.size()); ++i) {
      if (m.pixels[i]) d.observations.push_back({static_cast<int>(s), i, 0, *m.pixels[i]});
    }
  }
  return d;
}

CalibrationData FromPointObservations(const io::MotionLog& log,
                                      const std::vector<io::PointObservation>& observations,
                                      const std::string& observations_source) {
  Require(log.has_orientations,
          "several tracked points need tool orientations (qw,qx,qy,qz) in the log: without them "
          "every point would be at the logged position",
          log.source);
  CalibrationData d = FromMotionLog(log);
  d.observations.clear();
  d.num_points = 0;
  for (const io::PointObservation& o : observations) {
    d.observations.push_back({o.sample, o.camera, o.point, o.uv});
    d.num_points = std::max(d.num_points, o.point + 1);
  }
  d.source = observations_source;
  return d;
}

CalibrationData FromBoardObservations(const io::MotionLog& log, const board::Board& board,
                                      const std::vector<io::PointObservation>& observations,
                                      const std::string& observations_source,
                                      const std::string& board_source) {
  Require(log.has_orientations,
          "a board on the tool needs the tool's orientations (qw,qx,qy,qz) in the log: the "
          "board's pose on the tool is estimated from how its points turn with the tool",
          log.source);
  CalibrationData d = FromMotionLog(log);
  internal::SetBoardObservations(board, observations, observations_source, board_source, &d);
  return d;
}

CalibrationData SelectCameras(const CalibrationData& data, const std::vector<int>& cameras) {
  CalibrationData out = data;
  out.num_cameras = static_cast<int>(cameras.size());
  out.observations.clear();
  for (const CalibrationObservation& o : data.observations) {
    const auto it = std::find(cameras.begin(), cameras.end(), o.camera);
    if (it == cameras.end()) continue;
    CalibrationObservation n = o;
    n.camera = static_cast<int>(it - cameras.begin());
    out.observations.push_back(n);
  }
  return out;
}

std::vector<int> CameraIndices(const std::vector<std::string>& keys, int num_cameras,
                               const geometry::Rig* init, int first) {
  std::vector<int> out;
  for (const std::string& key : keys) {
    int idx = -1;
    for (size_t i = 0; init != nullptr && i < init->cameras.size(); ++i) {
      if (init->cameras[i].name == key) idx = static_cast<int>(i);
    }
    if (idx < 0 && !key.empty() && key.size() <= 9 &&
        key.find_first_not_of("0123456789") == std::string::npos) {
      idx = std::stoi(key) - first;  // at most 9 digits: fits an int; longer is no camera
    }
    const bool name = key.empty() || key.find_first_not_of("0123456789") != std::string::npos;
    Require(idx >= 0 && idx < num_cameras, Parameter{"cameras"},
            "no camera '" + key + "' (the log has cameras " + std::to_string(first) + ".." +
                std::to_string(num_cameras - 1 + first) +
                (name && init == nullptr ? "; a camera name needs the rig of " + Param("init")
                                         : std::string()) +
                ")");
    out.push_back(idx);
  }
  return out;
}

namespace {
constexpr Refine kAllRefine[] = {Refine::kNone, Refine::kIntrinsics, Refine::kDistortion,
                                 Refine::kAll};
constexpr Loss kAllLoss[] = {Loss::kCauchy, Loss::kHuber, Loss::kNone};
}  // namespace

std::vector<std::string> RefineNames() {
  std::vector<std::string> names;
  for (Refine r : kAllRefine) names.push_back(ToString(r));
  return names;
}

std::vector<std::string> LossNames() {
  std::vector<std::string> names;
  for (Loss l : kAllLoss) names.push_back(ToString(l));
  return names;
}

Refine ParseRefine(const std::string& t) {
  return kAllRefine[util::ParseChoice("refine", t, RefineNames())];
}

Loss ParseLoss(const std::string& t) { return kAllLoss[util::ParseChoice("loss", t, LossNames())]; }

std::string ToString(Refine r) {
  switch (r) {
    case Refine::kNone:
      return "none";
    case Refine::kIntrinsics:
      return "intrinsics";
    case Refine::kDistortion:
      return "distortion";
    case Refine::kAll:
      return "all";
  }
  return "?";
}

std::string ToString(Loss l) {
  switch (l) {
    case Loss::kCauchy:
      return "cauchy";
    case Loss::kHuber:
      return "huber";
    case Loss::kNone:
      return "none";
  }
  return "?";
}

void CalibrateOptions::Check() const {
  Require(std::isfinite(loss_scale_px) && loss_scale_px > 0,
          Param("loss_scale") + ": must be > 0 (pixels)");
  Require(std::isfinite(outlier_sigmas) && outlier_sigmas > 0,
          Param("outlier_sigmas") + ": must be > 0");
  Require(std::isfinite(outlier_min_px) && outlier_min_px >= 0,
          Param("outlier_min_px") + ": must be >= 0");
  Require(max_iterations >= 1, Param("max_iterations") + ": must be >= 1");
  Require(min_observations >= 6,
          Param("min_observations") + ": must be >= 6 (a camera has 6 unknowns)");
  Require(std::isfinite(ransac_threshold_px) && ransac_threshold_px > 0,
          Param("ransac_threshold") + ": must be > 0 (pixels)");
  Require(ransac_iterations >= 1, Param("ransac_iterations") + ": must be >= 1");
  Require(std::isfinite(max_position_m) && max_position_m > 0,
          Param("max_position_m") + ": must be > 0");
  Require(threads >= 1, Param("threads") + ": must be >= 1");
  Require(std::isfinite(min_tool_tilt_deg) && min_tool_tilt_deg >= 0 &&
              warn_tool_tilt_deg >= min_tool_tilt_deg,
          "min/warn_tool_tilt_deg: 0 <= min <= warn");
  Require(std::isfinite(min_depth_spread) && min_depth_spread >= 0 &&
              warn_depth_spread >= min_depth_spread,
          "min/warn_depth_spread: 0 <= min <= warn");
  Require(std::isfinite(bytes_per_observation) && bytes_per_observation > 0,
          Param("bytes_per_observation") + ": must be > 0");
  Require(streaming_min_observations >= 0, Param("streaming_min_observations") + ": must be >= 0");
  Require(solver != Solver::kStreaming || time_offset.mode != TimeOffsetMode::kEstimate,
          Parameter{"solver"},
          "streaming has no clock-offset parameter: with " + Param("time_offset") +
              " estimate use ceres (auto chooses it)");
  Require(std::isfinite(max_time_offset_s) && max_time_offset_s > 0, Parameter{"max_time_offset"},
          "must be > 0 (seconds)");
  Require(std::isfinite(time_offset.seconds), Parameter{"time_offset"}, "must be finite (seconds)");
}

TimeOffsetSpec ParseTimeOffset(const std::string& text) {
  TimeOffsetSpec spec;
  if (text == "none") return spec;
  if (text == "estimate") {
    spec.mode = TimeOffsetMode::kEstimate;
    return spec;
  }
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  Require(!text.empty() && end == text.c_str() + text.size() && std::isfinite(v),
          Parameter{"time_offset"},
          "expected estimate, none or a number of seconds (got '" + text + "')");
  spec.mode = TimeOffsetMode::kFixed;
  spec.seconds = v;
  return spec;
}

std::string ToString(TimeOffsetMode mode) {
  switch (mode) {
    case TimeOffsetMode::kNone:
      return "none";
    case TimeOffsetMode::kFixed:
      return "fixed";
    case TimeOffsetMode::kEstimate:
      return "estimate";
  }
  return "none";
}

OnePixelAccuracy PredictOnePixelAccuracy(const geometry::Rig& rig, const Eigen::Vector3d& at) {
  OnePixelAccuracy out;
  out.at = at;
  const int n = static_cast<int>(rig.cameras.size());
  std::vector<Eigen::Matrix<double, 2, 3>> J(n);
  Eigen::Vector3d depth_axis = Eigen::Vector3d::Zero();
  constexpr double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    const geometry::Camera& cam = rig.cameras[i];
    if (!(cam.PointInCam(at).z() > 0)) return out;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[k] = h;
      const auto a = geometry::ProjectPixel(cam, at + e), b = geometry::ProjectPixel(cam, at - e);
      if (!a || !b) return out;
      J[i].col(k) = (*a - *b) / (2 * h);
    }
    depth_axis += (at - cam.c).normalized();
  }
  depth_axis.normalize();
  // Two lateral axes perpendicular to the depth axis.
  const Eigen::Vector3d any =
      std::abs(depth_axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d l1 = depth_axis.cross(any).normalized(), l2 = depth_axis.cross(l1);
  double lateral = 0;
  for (int i = 0; i < n; ++i) {
    for (const Eigen::Vector3d& a : {l1, l2}) lateral = std::max(lateral, 1.0 / (J[i] * a).norm());
  }
  out.lateral_mm = 1e3 * lateral;
  if (n >= 2) {
    double depth = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        const Eigen::Vector3d w = (at - rig.cameras[j].c).normalized();
        const double s = 1.0 / (J[i] * w).norm();
        depth = std::max(depth, s * std::abs(w.dot(depth_axis)));
      }
    }
    out.depth_mm = 1e3 * depth;
  }
  out.valid = std::isfinite(out.lateral_mm);
  return out;
}

CalibrateSummary Calibrate(const CalibrationData& input, const geometry::Rig* init,
                           const CalibrateOptions& options, const std::string& init_source) {
  const Clock::time_point t_start = Clock::now();
  options.Check();
  const std::string src = input.source.empty() ? "log" : input.source;
  CheckTimeOffsetInput(input, options);
  // A known clock offset: the poses of the trajectory at t + δ, once.
  const bool fixed = options.time_offset.mode == TimeOffsetMode::kFixed;
  const CalibrationData shifted =
      fixed ? WithPosesAt(input, options.time_offset.seconds) : CalibrationData{};
  const CalibrationData& data = fixed ? shifted : input;
  CheckInput(data, init, options, init_source, src);
  const CalibrationEstimate estimate = EstimateCalibration(data, init, options);
  CheckMemory(estimate, src);
  CalibrateOptions resolved = options;  // the solver chosen
  resolved.solver = estimate.solver;
  // What Ceres logs (glog) becomes vergence's warnings, not raw lines on stderr.
  const SolverLogCapture solver_log;

  CalibrateSummary out;
  out.estimate = estimate;
  CheckToolRotation(data, options, src, &out);
  const int nc = data.num_cameras;
  const int np = data.has_orientations ? data.num_points : 1;
  // Steps: the initial poses, then the stages (their count known once the poses are).
  Progress progress("calibrate", 2 + options.covariance, options.progress);
  const Run run{data, resolved, src, nc, np, ObservationsPerCamera(data, nc, np, src), &progress};
  State s = InitialState(run, init, init_source, &out);
  out.max_time_offset_s = options.max_time_offset_s;
  if (options.time_offset.mode == TimeOffsetMode::kEstimate) {
    const SpeedCorrelation start = InitialTimeOffset(data, options.max_time_offset_s);
    s.time_offset_free = true;
    s.time_offset[0] = start.seconds;
    s.max_time_offset = options.max_time_offset_s;
    out.time_offset.initial_s = start.seconds;
    out.time_offset.initial_correlation = start.correlation;
  }
  InitialisePoses(run, &s);
  CheckDepthSpread(data, s, run.obs_of, options, src, &out);
  progress.Add();

  std::vector<uint8_t> use;
  Stage final_stage = Refinement(run, &s, &use, &out);
  if (!out.converged) {
    out.warnings.push_back("the solver did not converge (" + out.termination + " after " +
                           std::to_string(final_stage.summary.iterations.size() - 1) +
                           " iterations): the result may be inaccurate; give a better init or "
                           "raise max_iterations");
  }

  int m = 0;
  const double rss = Statistics(run, s, use, &out, &m);
  const std::vector<const double*> blocks = FreeParameters(run, &s, &out);
  const int n_par = static_cast<int>(out.parameter_names.size());
  out.sigma_px = m > n_par ? std::sqrt(rss / (m - n_par)) : NAN;
  if (options.covariance) {
    Covariance(run, blocks, m, final_stage, &out);
    progress.Add();
  }
  out.information = std::move(final_stage.information);
  progress.Finish();

  AssembleResults(run, s, use, &out);
  if (data.trajectory) TimeOffsetResults(run, s, use, &out);
  for (std::string& w :
       SolverLogWarnings(solver_log.Messages(), options.covariance && !out.covariance_ok)) {
    out.warnings.push_back(std::move(w));
  }
  out.total_seconds = Seconds(t_start, Clock::now());
  return out;
}

namespace {
// The board's pose on the tool, R (rows) and t (m), with its standard deviations when the
// covariance is available (the rig's and the report's "board_in_tool").
nlohmann::json BoardInToolJson(const CalibrateSummary& sm) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  const Eigen::Matrix3d R = sm.board_rotation.toRotationMatrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int a = 0; a < 3; ++a) rows.push_back({R(a, 0), R(a, 1), R(a, 2)});
  const Eigen::Vector3d& t = sm.board_translation;
  nlohmann::json out = {{"R", rows}, {"t", {t.x(), t.y(), t.z()}}};
  if (sm.covariance_ok) {
    const Eigen::Vector3d& r = sm.board_std_rotation_deg;
    const Eigen::Vector3d& m = sm.board_std_translation_mm;
    out["std"] = {{"rx_deg", num(r.x())}, {"ry_deg", num(r.y())}, {"rz_deg", num(r.z())},
                  {"x_mm", num(m.x())},   {"y_mm", num(m.y())},   {"z_mm", num(m.z())}};
  }
  return out;
}

}  // namespace

nlohmann::json TimeOffsetJson(const TimeOffsetResult& r, double max_time_offset_s) {
  if (!r.present) return nullptr;
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  auto list = [&](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(num(x));
    return a;
  };
  return {{"mode", ToString(r.mode)},
          {"seconds", r.seconds},
          {"std_s", num(r.std_s)},
          {"max_s", max_time_offset_s},
          {"initial_s", num(r.initial_s)},
          {"initial_correlation", num(r.initial_correlation)},
          {"indicated_s", num(r.indicated_s)},
          {"indicated_std_s", num(r.indicated_std_s)},
          {"speed_m_s", num(r.speed_m_s)},
          {"centre_sensitivity_mm_per_ms", list(r.sensitivity_mm_per_ms)},
          {"centre_effect_mm", list(r.effect_mm)}};
}

nlohmann::json CalibratedRigJson(const CalibrateSummary& sm, const nlohmann::json* base) {
  nlohmann::json doc = io::RigToJson(sm.rig, base);
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  for (size_t i = 0; i < sm.cameras.size(); ++i) {
    const CameraStats& c = sm.cameras[i];
    nlohmann::json& jc = doc["cameras"][i];
    if (sm.covariance_ok) {
      nlohmann::json sd = {
          {"rx_deg", num(c.std_rotation_deg[0])}, {"ry_deg", num(c.std_rotation_deg[1])},
          {"rz_deg", num(c.std_rotation_deg[2])}, {"cx_mm", num(c.std_centre_mm[0])},
          {"cy_mm", num(c.std_centre_mm[1])},     {"cz_mm", num(c.std_centre_mm[2])}};
      for (const auto& [name, v] : c.std_intrinsics) {
        sd[name + (name[0] == 'k' || name[0] == 'p' ? "" : "_px")] = num(v);
      }
      jc["std"] = sd;
    } else {
      jc.erase("std");
    }
    jc["calibration"] = {{"rms_px", num(c.rms_px)},
                         {"observations_used", c.used},
                         {"observations_rejected", c.rejected}};
  }
  if (sm.covariance_ok) {
    nlohmann::json rows = nlohmann::json::array();
    for (int a = 0; a < sm.covariance.rows(); ++a) {
      nlohmann::json row = nlohmann::json::array();
      for (int b = 0; b < sm.covariance.cols(); ++b) row.push_back(sm.covariance(a, b));
      rows.push_back(row);
    }
    doc["covariance"] = {
        {"parameters", sm.parameter_names},
        {"units", sm.parameter_units},
        {"rotation",
         "rx, ry, rz: rotation vector (radians) about the camera's own x, y, z axes, "
         "R = Exp([rx, ry, rz]) R_estimated"},
        {"matrix", rows}};
  } else {
    doc.erase("covariance");
  }
  if (sm.has_tool_points) {
    const Eigen::Vector3d& p = sm.tool_points[0];
    doc["tool_point"] = {p.x(), p.y(), p.z()};
    if (sm.covariance_ok) {
      const Eigen::Vector3d& s = sm.tool_points_std[0];
      doc["tool_point_std"] = {s.x(), s.y(), s.z()};
    }
    if (sm.tool_points.size() > 1) {
      nlohmann::json all = nlohmann::json::array();
      for (const Eigen::Vector3d& q : sm.tool_points) all.push_back({q.x(), q.y(), q.z()});
      doc["tool_points"] = all;
    }
  } else {
    doc.erase("tool_point");
    doc.erase("tool_point_std");
  }
  if (sm.has_board) {
    doc["board_in_tool"] = BoardInToolJson(sm);
  } else {
    doc.erase("board_in_tool");
  }
  // The clock offset the rig was calibrated with: δ such that an image stamped t saw the tool
  // at the robot's t + δ, and its σ when it was estimated.
  if (sm.time_offset.present && sm.time_offset.mode != TimeOffsetMode::kNone) {
    doc["time_offset"] = sm.time_offset.seconds;
    doc["time_offset_std"] = std::isfinite(sm.time_offset.std_s)
                                 ? nlohmann::json(sm.time_offset.std_s)
                                 : nlohmann::json();
  } else {
    doc.erase("time_offset");
    doc.erase("time_offset_std");
  }
  return doc;
}

nlohmann::json CalibrationReportJson(const CalibrateSummary& sm, const std::string& log_file,
                                     const std::string& init_file) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  auto vec = [&](const Eigen::Vector3d& v) {
    return nlohmann::json{{"x", num(v.x())}, {"y", num(v.y())}, {"z", num(v.z())}};
  };
  nlohmann::json cams = nlohmann::json::array();
  for (size_t i = 0; i < sm.cameras.size(); ++i) {
    const CameraStats& c = sm.cameras[i];
    const geometry::Camera& cam = sm.rig.cameras[i];
    nlohmann::json jc = {{"name", c.name},
                         {"initialisation", c.initialisation},
                         {"samples_used", c.used},
                         {"samples_rejected", c.rejected},
                         {"rms_px", num(c.rms_px)},
                         {"noise_estimate_px", num(c.sigma_px)},
                         {"c", {cam.c.x(), cam.c.y(), cam.c.z()}},
                         {"std_rotation_deg", vec(c.std_rotation_deg)},
                         {"std_centre_mm", vec(c.std_centre_mm)},
                         {"std_centre_camera_axes_mm", vec(c.std_centre_cam_mm)},
                         {"points_spread_m", {c.planarity.x(), c.planarity.y(), c.planarity.z()}}};
    nlohmann::json si = nlohmann::json::object();
    for (const auto& [name, v] : c.std_intrinsics) si[name] = num(v);
    if (!si.empty()) jc["std_intrinsics"] = si;
    cams.push_back(jc);
  }
  nlohmann::json tools = nlohmann::json::array();
  for (size_t p = 0; p < sm.tool_points.size(); ++p) {
    tools.push_back(
        {{"p_in_tool_m", {sm.tool_points[p].x(), sm.tool_points[p].y(), sm.tool_points[p].z()}},
         {"std_mm", vec(1e3 * sm.tool_points_std[p])}});
  }
  nlohmann::json rep = {
      {"format", "vergence.calibration-report/1"},
      {"cameras", cams},
      {"tool_points", tools},
      {"noise_estimate_px", num(sm.sigma_px)},
      {"solver",
       {{"termination", sm.termination},
        {"converged", sm.converged},
        {"iterations", sm.iterations},
        {"stages", sm.stages},
        {"solve_seconds", sm.solve_seconds},
        {"total_seconds", sm.total_seconds},
        {"loss", ToString(sm.loss)},
        {"loss_scale_px", sm.loss_scale_px},
        {"refine", ToString(sm.refine)},
        {"method", ToString(sm.estimate.solver)},
        {"estimate",
         {{"solver", ToString(sm.estimate.solver)},
          {"observations", sm.estimate.observations},
          {"samples", sm.estimate.samples},
          {"parameters", sm.estimate.parameters},
          {"bytes", sm.estimate.bytes},
          {"seconds", sm.estimate.seconds},
          {"limit_bytes",
           sm.estimate.limit ? nlohmann::json(sm.estimate.limit) : nlohmann::json()}}}}},
      {"one_pixel_accuracy",
       {{"at", {sm.one_pixel.at.x(), sm.one_pixel.at.y(), sm.one_pixel.at.z()}},
        {"lateral_mm", num(sm.one_pixel.lateral_mm)},
        {"depth_mm", num(sm.one_pixel.depth_mm)},
        {"definition",
         "lateral: largest displacement perpendicular to the mean viewing direction that moves "
         "one camera's image by 1 px; depth: largest depth component of a displacement along "
         "one camera's line of sight that moves another camera's image by 1 px (one pixel of "
         "disparity), at the centre of the tracked points"}}},
      {"warnings", sm.warnings},
      {"log", log_file}};
  if (!init_file.empty()) rep["init"] = init_file;
  if (sm.has_board) rep["board_in_tool"] = BoardInToolJson(sm);
  return rep;
}

std::vector<ObservationResidual> ObservationResiduals(const CalibrationData& data,
                                                      const CalibrateSummary& summary) {
  const State s = internal::StateOfSummary(summary);
  std::vector<ObservationResidual> out(data.observations.size());
  for (size_t k = 0; k < out.size(); ++k) {
    const CalibrationObservation& o = data.observations[k];
    out[k].point_in_W = TrackedPointOf(data, s, o);
    out[k].residual_px = internal::Residual(data, s, o);
  }
  return out;
}

}  // namespace vergence::calibration
