#include "vergence/calibration/comparison.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/calibration/track_markers.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"
#include "vergence/util/statistics.h"

namespace vergence::calibration {
namespace {

using Clock = std::chrono::steady_clock;

std::string F(const char* fmt, double a) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, a);
  return buf;
}

struct CvInput {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  cv::Mat K, dist;
};

CvInput ToCv(const geometry::Camera& cam, const std::vector<Eigen::Vector3d>& pts,
             const std::vector<Eigen::Vector2d>& px) {
  CvInput in;
  for (size_t k = 0; k < pts.size(); ++k) {
    in.obj.emplace_back(pts[k].x(), pts[k].y(), pts[k].z());
    in.img.emplace_back(px[k].x(), px[k].y());
  }
  in.K = cv::Mat(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in.K.at<double>(r, c) = cam.K(r, c);
  in.dist = cv::Mat::zeros(1, 5, CV_64F);
  for (size_t k = 0; k < cam.distortion.size() && k < 5; ++k) {
    in.dist.at<double>(0, static_cast<int>(k)) = cam.distortion[k];
  }
  return in;
}

geometry::Camera FromRt(const geometry::Camera& intr, const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat Rm;
  cv::Rodrigues(rvec, Rm);
  geometry::Camera cam = intr;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cam.R(r, c) = Rm.at<double>(r, c);
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  cam.c = -cam.R.transpose() * t;
  cam.has_extrinsics = true;
  return cam;
}

enum class CvMethod { kSolvePnP, kSolvePnPRansac, kCalibrateCamera };

std::optional<geometry::Camera> RunOpenCv(CvMethod m, const geometry::Camera& intr,
                                          const std::vector<Eigen::Vector3d>& pts,
                                          const std::vector<Eigen::Vector2d>& px) {
  CvInput in = ToCv(intr, pts, px);
  cv::Mat rvec, tvec;
  try {
    if (m == CvMethod::kSolvePnP) {
      if (!cv::solvePnP(in.obj, in.img, in.K, in.dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE))
        return std::nullopt;
    } else if (m == CvMethod::kSolvePnPRansac) {
      std::vector<int> inl;
      cv::setRNGSeed(1);
      if (!cv::solvePnPRansac(in.obj, in.img, in.K, in.dist, rvec, tvec, false, 100, 3.0f, 0.99,
                              inl, cv::SOLVEPNP_ITERATIVE))
        return std::nullopt;
    } else {
      std::vector<std::vector<cv::Point3f>> obj(1);
      std::vector<std::vector<cv::Point2f>> img(1);
      for (size_t k = 0; k < in.obj.size(); ++k) {
        obj[0].emplace_back(static_cast<float>(in.obj[k].x), static_cast<float>(in.obj[k].y),
                            static_cast<float>(in.obj[k].z));
        img[0].emplace_back(static_cast<float>(in.img[k].x), static_cast<float>(in.img[k].y));
      }
      std::vector<cv::Mat> rvecs, tvecs;
      const int flags = cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_FOCAL_LENGTH |
                        cv::CALIB_FIX_PRINCIPAL_POINT | cv::CALIB_FIX_ASPECT_RATIO |
                        cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 |
                        cv::CALIB_FIX_TANGENT_DIST;
      cv::Mat K = in.K.clone(), dist = in.dist.clone();
      cv::calibrateCamera(obj, img, cv::Size(intr.width, intr.height), K, dist, rvecs, tvecs,
                          flags);
      rvec = rvecs[0];
      tvec = tvecs[0];
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  return FromRt(intr, rvec, tvec);
}

struct MethodStats {
  std::string name;
  std::vector<double> rot_deg, centre_mm, ms;
  int failures = 0;
  int within_bounds = 0, cases = 0;
  void Add(const geometry::Camera* est, const geometry::Camera& truth) {
    ++cases;
    if (!est) {
      ++failures;
      return;
    }
    const double r = RotationErrorDeg(*est, truth), c = 1e3 * CentreError(*est, truth);
    rot_deg.push_back(r);
    centre_mm.push_back(c);
    within_bounds += r <= 0.08 && c <= 1.0;
  }
};

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}
double Max(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

}  // namespace

std::string CalibrationResultMarkdown(const CalibrateSummary& s, const geometry::Rig* truth) {
  Require(!truth || truth->cameras.size() == s.rig.cameras.size(),
          "calibration table: the true rig has another camera count");
  auto v3 = [](const Eigen::Vector3d& v, const char* fmt, double scale) {
    return "(" + F(fmt, scale * v.x()) + ", " + F(fmt, scale * v.y()) + ", " +
           F(fmt, scale * v.z()) + ")";
  };
  std::string md =
      "| camera | used / rejected | RMS (px) | estimated c (m) | σ(c) (mm) | σ(rot) (°) |";
  if (truth) md += " true c (m) | rotation error (°) | centre error (mm) | centre error / σ |";
  md += "\n|---|---|---|---|---|---|";
  if (truth) md += "---|---|---|---|";
  md += "\n";
  for (size_t i = 0; i < s.rig.cameras.size(); ++i) {
    const CameraStats& c = s.cameras[i];
    const geometry::Camera& e = s.rig.cameras[i];
    md += "| " + c.name + " | " + std::to_string(c.used) + " / " + std::to_string(c.rejected) +
          " | " + F("%.3f", c.rms_px) + " | " + v3(e.c, "%.4f", 1) + " | " +
          v3(c.std_centre_mm, "%.3f", 1) + " | " + v3(c.std_rotation_deg, "%.4f", 1) + " |";
    if (truth) {
      const geometry::Camera& t = truth->cameras[i];
      const Eigen::Vector3d err = 1e3 * (e.c - t.c);
      md += " " + v3(t.c, "%.4f", 1) + " | " + F("%.4f", RotationErrorDeg(e, t)) + " | " +
            F("%.3f", err.norm()) + " | " + v3(err.cwiseQuotient(c.std_centre_mm), "%.2f", 1) +
            " |";
    }
    md += "\n";
  }
  for (size_t p = 0; p < s.tool_points.size(); ++p) {
    md += "\nTracked point " + std::to_string(p + 1) +
          " in the tool frame: " + v3(s.tool_points[p], "%.2f", 1e3) + " mm, σ " +
          v3(s.tool_points_std[p], "%.2f", 1e3) + " mm.";
  }
  if (s.one_pixel.valid) {
    md += "\nOne pixel at the workspace centre " + v3(s.one_pixel.at, "%.3f", 1) +
          " m: " + F("%.2f", s.one_pixel.lateral_mm) + " mm lateral, " +
          F("%.2f", s.one_pixel.depth_mm) + " mm in depth.";
  }
  md += "\nSolver: " + s.termination + ", " + std::to_string(s.iterations) + " iterations in " +
        std::to_string(s.stages) + " stages; noise estimate " + F("%.3f", s.sigma_px) + " px.\n";
  for (const std::string& w : s.warnings) md += "\n- warning: " + w;
  if (!s.warnings.empty()) md += "\n";
  return md;
}

void ComparisonOptions::Check() const {
  Require(seeds >= 1, "comparison: seeds must be >= 1");
  Require(samples >= 10, "comparison: samples must be >= 10");
}

std::string CalibrationComparisonMarkdown(const geometry::Rig& truth, const std::string& truth_name,
                                          const ComparisonOptions& options) {
  options.Check();
  Require(truth.cameras.size() == 2, "comparison: the true rig needs two cameras", truth_name);
  std::vector<MethodStats> st(6);
  st[0].name = "vergence, nominal start (3°, 3 cm off), Cauchy 1 px";
  st[1].name = "vergence, intrinsics-only `--init` (solvePnPRansac start)";
  st[2].name = "vergence, `--loss none` (plain least squares, nominal start)";
  st[3].name = "OpenCV `solvePnP` (ITERATIVE), per camera";
  st[4].name = "OpenCV `solvePnPRansac` (3 px, 100 it.), per camera";
  st[5].name = "OpenCV `calibrateCamera`, intrinsics fixed, per camera";
  geometry::Rig intrinsics_only = truth;
  for (geometry::Camera& c : intrinsics_only.cameras) c.has_extrinsics = false;
  int within3 = 0, within1 = 0, checked = 0;
  for (int seed = 0; seed < options.seeds; ++seed) {
    SimulateOptions so;
    so.samples = options.samples;
    so.noise_px = 0.3;
    so.outlier_fraction = 0.05;
    so.drop_fraction = 0.05;
    so.seed = options.first_seed + seed;
    const SimulatedLog sim = SimulateLog(truth, so);
    const geometry::Rig nominal = PerturbRigRandomly(truth, 3.0, 0.03, so.seed + 1000);
    const CalibrationData data = FromMotionLog(sim.log);
    auto timed_vergence = [&](int idx, const geometry::Rig* init, Loss loss) {
      CalibrateOptions co;
      co.loss = loss;
      const Clock::time_point t0 = Clock::now();
      const CalibrateSummary s = Calibrate(data, init, co);
      st[idx].ms.push_back(1e3 * std::chrono::duration<double>(Clock::now() - t0).count());
      for (int i = 0; i < 2; ++i) st[idx].Add(&s.rig.cameras[i], truth.cameras[i]);
      if (idx != 0 || !s.covariance_ok) return;
      // Honesty of the reported σ: the true error in the covariance's parameterisation.
      for (int i = 0; i < 2; ++i) {
        const geometry::Camera& e = s.rig.cameras[i];
        const Eigen::AngleAxisd aa(Eigen::Matrix3d(truth.cameras[i].R * e.R.transpose()));
        Eigen::Matrix<double, 6, 1> err;
        err << aa.angle() * aa.axis(), truth.cameras[i].c - e.c;
        for (int k = 0; k < 6; ++k) {
          const double sd = std::sqrt(s.covariance(6 * i + k, 6 * i + k));
          within3 += std::abs(err[k]) <= 3 * sd;
          within1 += std::abs(err[k]) <= sd;
          ++checked;
        }
      }
    };
    timed_vergence(0, &nominal, Loss::kCauchy);
    timed_vergence(1, &intrinsics_only, Loss::kCauchy);
    timed_vergence(2, &nominal, Loss::kNone);
    for (int m = 0; m < 3; ++m) {
      double ms = 0;
      for (int i = 0; i < 2; ++i) {
        std::vector<Eigen::Vector3d> pts;
        std::vector<Eigen::Vector2d> px;
        for (const CalibrationObservation& o : data.observations) {
          if (o.camera != i) continue;
          pts.push_back(data.positions[o.sample]);
          px.push_back(o.uv);
        }
        const Clock::time_point t0 = Clock::now();
        const std::optional<geometry::Camera> cam =
            RunOpenCv(static_cast<CvMethod>(m), truth.cameras[i], pts, px);
        ms += 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
        st[3 + m].Add(cam ? &*cam : nullptr, truth.cameras[i]);
      }
      st[3 + m].ms.push_back(ms);
    }
  }

  std::string md;
  md += "# Calibration: vergence against OpenCV\n\n";
  md +=
      "Generated by `vergence compare-calibration` (library: "
      "`vergence::calibration::CalibrationComparisonMarkdown`). Every timing is on the last "
      "line, the only line that changes from run to run.\n\n";
  md += "## Simulated logs of the paper-like rig\n\n";
  md += "True rig `" + truth_name +
        "` (two cameras 0.9 m from the target, 0.3 m apart, f = 961.5 px, "
        "640×480, k1 = -0.05, distortion known). " +
        std::to_string(options.seeds) + " logs (seeds " + std::to_string(options.first_seed) +
        ".." + std::to_string(options.first_seed + options.seeds - 1) + "), each " +
        std::to_string(options.samples) +
        " samples uniform in a 24 cm cube around the target, 0.3 px noise, 5 % glitches of "
        "15–40 px, 5 % dropped (docs/method.md, calibration). Errors are per camera (" +
        std::to_string(2 * options.seeds) +
        " cameras per method); \"in bounds\" counts cameras with rotation error ≤ 0.08° and "
        "centre error ≤ 1.0 mm. OpenCV gets the true intrinsics and distortion; its methods "
        "need no starting pose.\n\n";
  md +=
      "| method | rotation error mean / max (°) | centre error mean / max (mm) | in bounds | "
      "failures |\n|---|---|---|---|---|\n";
  // Timings: collected here, written as the document's last line.
  std::string timings =
      "Timings (wall-clock, one thread, on the machine that generated the file; they change on "
      "every run and are not part of the results): median per two-camera calibration of a "
      "simulated log, including initialisation and, for vergence, outlier flagging and the "
      "covariance:";
  for (const MethodStats& m : st) {
    timings += std::string(&m == st.data() ? " " : "; ") + m.name + ": " +
               F("%.2f", util::UpperMedian(m.ms)) + " ms";
    md += "| " + m.name + " | " + F("%.4f", Mean(m.rot_deg)) + " / " + F("%.4f", Max(m.rot_deg)) +
          " | " + F("%.3f", Mean(m.centre_mm)) + " / " + F("%.3f", Max(m.centre_mm)) + " | " +
          std::to_string(m.within_bounds) + "/" + std::to_string(m.cases) + " | " +
          std::to_string(m.failures) + " |\n";
  }
  md +=
      "\nReading: without a robust loss every glitch pulls the solution, and plain least "
      "squares gives the same (wrong) answer whoever computes it: OpenCV's `solvePnP`, "
      "`calibrateCamera` and vergence's `--loss none` agree to the digits shown. With the "
      "intrinsics known and no tool offset the two cameras share no parameter, so the joint "
      "problem splits into one pose problem per camera; vergence's robust solve with outlier "
      "flagging and OpenCV's RANSAC (3 px) followed by its refinement on the inliers both end "
      "in a least-squares pose on the glitch-free observations, and they agree to the digits "
      "shown. OpenCV is faster (a few hundred "
      "residuals, hand-written Jacobians, no covariance). What vergence adds: the start "
      "from a rough nominal rig or from nothing, one problem when the cameras do share "
      "unknowns (a tool-point offset, several tracked points, free intrinsics), and "
      "standard deviations that hold: on these " +
      std::to_string(options.seeds) + " logs " +
      F("%.1f", checked ? 100.0 * within3 / checked : NAN) + " % of the " +
      std::to_string(checked) +
      " pose parameters (3 rotation, 3 centre per camera) lie within "
      "3σ of the truth and " +
      F("%.1f", checked ? 100.0 * within1 / checked : NAN) +
      " % within 1σ (a Gaussian: 99.7 % and 68.3 %).\n";

  {
    // Speed: a 2000-sample two-camera log (also bench_calibration; reports/benchmarks.md).
    SimulateOptions so;
    so.samples = 2000;
    so.noise_px = 0.3;
    so.outlier_fraction = 0.05;
    so.drop_fraction = 0.05;
    so.seed = 2000;
    const CalibrationData big = FromMotionLog(SimulateLog(truth, so).log);
    const geometry::Rig nominal = PerturbRigRandomly(truth, 3.0, 0.03, 3000);
    std::vector<double> total, ceres;
    int iterations = 0;
    for (int rep = 0; rep < 7; ++rep) {
      const CalibrateSummary s = Calibrate(big, &nominal, CalibrateOptions{});
      total.push_back(1e3 * s.total_seconds);
      ceres.push_back(1e3 * s.solve_seconds);
      iterations = s.iterations;
    }
    md += "\n## Speed\n\nA 2000-sample two-camera log (" + std::to_string(big.observations.size()) +
          " observations, the noise, glitches and drops above) from the 3°/3 cm nominal start, "
          "calibrated 7 times: " +
          std::to_string(iterations) +
          " solver iterations over the graduated robust stages, then outlier flagging, the final "
          "solve and the covariance; the median time is on the timing line at the end. Google "
          "Benchmark: `build/bin/bench_calibration`.\n";
    timings += "; the 2000-sample log " + F("%.1f", util::UpperMedian(total)) +
               " ms in all, of which Ceres " + F("%.1f", util::UpperMedian(ceres)) + " ms";
  }

  if (!options.real_data_dir.empty()) {
    const std::string dir = options.real_data_dir;
    geometry::RigCheckOptions check;
    check.require_extrinsics = false;
    const geometry::Rig intr = io::ReadRig(dir + "/intrinsics.json", check).rig;
    const io::MotionLog log = io::ReadMotions(dir + "/motions.csv");
    const CalibrationData all = FromMotionLog(log);
    const CalibrateSummary joint = Calibrate(all, &intr, CalibrateOptions{});
    md += "\n## The real recording (`data/real`, facebookresearch/fairo eyehandcal, MIT)\n\n";
    md +=
        "Three fixed RealSense cameras, an ArUco marker (4x4_50, id 9, about 4 cm) on a Franka "
        "arm, 20 poses with tool orientations; the tracked point (marker corner 0) has an "
        "unknown offset in the tool frame. Intrinsics as recorded, fixed. Joint calibration "
        "from `motions.csv`, intrinsics-only start (solvePnPRansac), Cauchy 1 px: " +
        joint.termination + " after " + std::to_string(joint.iterations) + " iterations.\n\n";
    timings +=
        "; the real recording's joint calibration " + F("%.1f", 1e3 * joint.total_seconds) + " ms";
    md +=
        "| camera | observations used / rejected | RMS (px) | centre c (m) | σ(c) (mm) | "
        "σ(rotation) (°) |\n|---|---|---|---|---|---|\n";
    for (size_t i = 0; i < joint.cameras.size(); ++i) {
      const CameraStats& c = joint.cameras[i];
      const Eigen::Vector3d& p = joint.rig.cameras[i].c;
      md += "| " + c.name + " | " + std::to_string(c.used) + " / " + std::to_string(c.rejected) +
            " | " + F("%.3f", c.rms_px) + " | (" + F("%.4f", p.x()) + ", " + F("%.4f", p.y()) +
            ", " + F("%.4f", p.z()) + ") | " + F("%.2f", c.std_centre_mm.x()) + ", " +
            F("%.2f", c.std_centre_mm.y()) + ", " + F("%.2f", c.std_centre_mm.z()) + " | " +
            F("%.3f", c.std_rotation_deg.x()) + ", " + F("%.3f", c.std_rotation_deg.y()) + ", " +
            F("%.3f", c.std_rotation_deg.z()) + " |\n";
    }
    const Eigen::Vector3d& tp = joint.tool_points[0];
    const Eigen::Vector3d tps = 1e3 * joint.tool_points_std[0];
    md += "\nTracked point in the tool frame: (" + F("%.2f", 1e3 * tp.x()) + ", " +
          F("%.2f", 1e3 * tp.y()) + ", " + F("%.2f", 1e3 * tp.z()) + ") mm, σ (" +
          F("%.2f", tps.x()) + ", " + F("%.2f", tps.y()) + ", " + F("%.2f", tps.z()) + ") mm.\n\n";
    md +=
        "Each camera calibrated alone (with its own tool point) against the joint solution; "
        "and, as a cross-check, OpenCV `solvePnP` per camera given the joint solution's tool "
        "point (OpenCV has no unknown tool offset; with the tool point fixed the cameras "
        "decouple, so it must land on the joint solution):\n\n";
    md +=
        "| camera | alone: centre moved (mm) | alone: σ(c) norm (mm) | alone: rotation moved (°) "
        "| alone: RMS (px) | solvePnP: centre moved (mm) | solvePnP: rotation moved (°) |\n"
        "|---|---|---|---|---|---|---|\n";
    for (int i = 0; i < static_cast<int>(intr.cameras.size()); ++i) {
      geometry::Rig one;
      one.cameras.push_back(intr.cameras[i]);
      const CalibrateSummary alone = Calibrate(SelectCameras(all, {i}), &one, CalibrateOptions{});
      std::vector<Eigen::Vector3d> pts;
      std::vector<Eigen::Vector2d> px;
      for (const CalibrationObservation& o : all.observations) {
        if (o.camera != i) continue;
        pts.push_back(all.positions[o.sample] + all.orientations[o.sample] * tp);
        px.push_back(o.uv);
      }
      const std::optional<geometry::Camera> cv_cam =
          RunOpenCv(CvMethod::kSolvePnP, intr.cameras[i], pts, px);
      const geometry::Camera& j = joint.rig.cameras[i];
      md += "| " + intr.cameras[i].name + " | " +
            F("%.2f", 1e3 * CentreError(alone.rig.cameras[0], j)) + " | " +
            F("%.2f", alone.cameras[0].std_centre_mm.norm()) + " | " +
            F("%.3f", RotationErrorDeg(alone.rig.cameras[0], j)) + " | " +
            F("%.3f", alone.cameras[0].rms_px) + " | " +
            (cv_cam ? F("%.2f", 1e3 * CentreError(*cv_cam, j)) : std::string("failed")) + " | " +
            (cv_cam ? F("%.3f", RotationErrorDeg(*cv_cam, j)) : std::string("failed")) + " |\n";
    }
    const std::vector<io::PointObservation> obs = io::ReadPointObservations(
        dir + "/observations.csv", static_cast<int>(log.samples.size()), log.num_cameras);
    const CalibrateSummary four =
        Calibrate(FromPointObservations(log, obs, "observations.csv"), &intr, CalibrateOptions{});
    {
      // vergence track-markers against the shipped detections.
      io::MotionReadOptions ro;
      ro.require_pixels = false;
      const io::MotionLog poses = io::ReadMotions(dir + "/poses.csv", ro);
      TrackMarkersOptions to;
      to.marker_id = 9;
      to.num_cameras = log.num_cameras;
      const TrackedMarkers tm = TrackMarkers(poses, dir + "/images", to);
      const std::vector<io::PointObservation> shipped = io::ReadPointObservations(
          dir + "/observations.csv", static_cast<int>(log.samples.size()), log.num_cameras);
      int identical = 0;
      double worst = 0;
      for (const io::PointObservation& a : shipped) {
        for (const io::PointObservation& b : tm.corners) {
          if (a.sample != b.sample || a.camera != b.camera || a.point != b.point) continue;
          const double d = (a.uv - b.uv).norm();
          identical += d < 1e-4;
          worst = std::max(worst, d);
        }
      }
      const std::vector<io::PointObservation> original =
          io::ReadPointObservations(dir + "/observations_original_corner0.csv",
                                    static_cast<int>(log.samples.size()), log.num_cameras);
      double sum = 0, max_d = 0;
      int n = 0;
      for (const io::PointObservation& a : original) {
        const auto& px = tm.log.samples[a.sample].pixels[a.camera];
        if (!px) continue;
        const double d = (*px - a.uv).norm();
        sum += d;
        max_d = std::max(max_d, d);
        ++n;
      }
      const CalibrateSummary from_tracked =
          Calibrate(FromMotionLog(tm.log), &intr, CalibrateOptions{});
      double moved = 0;
      for (size_t i = 0; i < joint.rig.cameras.size(); ++i) {
        moved = std::max(moved, CentreError(from_tracked.rig.cameras[i], joint.rig.cameras[i]));
      }
      md +=
          "\n`vergence track-markers` (OpenCV aruco, DICT_4X4_50, id 9, sub-pixel corners) on the "
          "60 recorded images: the marker is found in " +
          std::to_string(tm.detections) + " of them; " + std::to_string(identical) + " of the " +
          std::to_string(shipped.size()) +
          " shipped corner detections are reproduced to the file's 4 decimals, the largest "
          "difference is " +
          F("%.3f", worst) +
          " px. Against the recording's own corner-0 "
          "detections (" +
          std::to_string(n) + " in common): mean " + F("%.3f", n ? sum / n : NAN) + " px, max " +
          F("%.3f", max_d) +
          " px. Calibrating from the tracked log moves no camera "
          "centre by more than " +
          F("%.3f", 1e3 * moved) + " mm from the joint solution above.\n";
    }
    md +=
        "\nThe four marker corners (`observations.csv`) calibrated as four tracked points "
        "(one joint problem, " +
        std::to_string(four.tool_points.size()) + " tool offsets): sides ";
    for (int k = 0; k < 4; ++k) {
      md += F("%.2f", 1e3 * (four.tool_points[(k + 1) % 4] - four.tool_points[k]).norm()) +
            (k < 3 ? ", " : " mm");
    }
    md += "; diagonals " + F("%.2f", 1e3 * (four.tool_points[2] - four.tool_points[0]).norm()) +
          ", " + F("%.2f", 1e3 * (four.tool_points[3] - four.tool_points[1]).norm()) +
          " mm (a 40 mm square has 56.57 mm); per-camera RMS ";
    for (size_t i = 0; i < four.cameras.size(); ++i) {
      md += F("%.3f", four.cameras[i].rms_px) + (i + 1 < four.cameras.size() ? ", " : " px.\n");
    }
  }
  md += "\n" + timings + ".\n";
  return md;
}

}  // namespace vergence::calibration
