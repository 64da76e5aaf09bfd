#include "vergence/evidence/comparison.h"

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
#include "vergence/calibration/initialise.h"
#include "vergence/calibration/simulate.h"
#include "vergence/calibration/track_markers.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"
#include "vergence/util/progress.h"
#include "vergence/util/statistics.h"

namespace vergence::evidence {
namespace {

using namespace calibration;

using Clock = std::chrono::steady_clock;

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
  return CameraFromOpenCvPose(intr, rvec, tvec);
}

struct MethodStats {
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

MethodSummary Summarise(const MethodStats& m) {
  MethodSummary s;
  s.rotation_mean_deg = util::Mean(m.rot_deg);
  s.rotation_max_deg = util::Max(m.rot_deg);
  s.centre_mean_mm = util::Mean(m.centre_mm);
  s.centre_max_mm = util::Max(m.centre_mm);
  s.within_bounds = m.within_bounds;
  s.cases = m.cases;
  s.failures = m.failures;
  s.median_ms = util::UpperMedian(m.ms);
  return s;
}

// One simulated log: every method on it, appended to `st`; the σ honesty counts to `out`.
void CompareOnOneLog(const geometry::Rig& truth, const geometry::Rig& intrinsics_only,
                     const ComparisonOptions& options, int seed, std::vector<MethodStats>* st,
                     SimulatedComparison* out) {
  SimulateOptions so;
  so.samples = options.samples;
  so.noise_px = 0.3;
  so.outlier_fraction = 0.05;
  so.drop_fraction = 0.05;
  so.seed = options.first_seed + seed;
  const SimulatedLog sim = SimulateLog(truth, so);
  const geometry::Rig nominal = PerturbRigRandomly(truth, 3.0, 0.03, so.seed + 1000);
  const CalibrationData data = FromMotionLog(sim.log);
  auto timed_vergence = [&](ComparisonMethod method, const geometry::Rig* init, Loss loss) {
    const int idx = static_cast<int>(method);
    CalibrateOptions co;
    co.loss = loss;
    const Clock::time_point t0 = Clock::now();
    const CalibrateSummary s = Calibrate(data, init, co);
    (*st)[idx].ms.push_back(1e3 * std::chrono::duration<double>(Clock::now() - t0).count());
    for (int i = 0; i < 2; ++i) (*st)[idx].Add(&s.rig.cameras[i], truth.cameras[i]);
    if (method != ComparisonMethod::kVergenceNominal || !s.covariance_ok) return;
    // Honesty of the reported σ: the true error in the covariance's parameterisation.
    for (int i = 0; i < 2; ++i) {
      const geometry::Camera& e = s.rig.cameras[i];
      const Eigen::AngleAxisd aa(Eigen::Matrix3d(truth.cameras[i].R * e.R.transpose()));
      Eigen::Matrix<double, 6, 1> err;
      err << aa.angle() * aa.axis(), truth.cameras[i].c - e.c;
      for (int k = 0; k < 6; ++k) {
        const double sd = std::sqrt(s.covariance(6 * i + k, 6 * i + k));
        out->within3 += std::abs(err[k]) <= 3 * sd;
        out->within1 += std::abs(err[k]) <= sd;
        ++out->checked;
      }
    }
  };
  timed_vergence(ComparisonMethod::kVergenceNominal, &nominal, Loss::kCauchy);
  timed_vergence(ComparisonMethod::kVergenceIntrinsics, &intrinsics_only, Loss::kCauchy);
  timed_vergence(ComparisonMethod::kVergenceNoLoss, &nominal, Loss::kNone);
  for (int m = 0; m < 3; ++m) {
    MethodStats& stats = (*st)[static_cast<int>(ComparisonMethod::kSolvePnP) + m];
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
      stats.Add(cam ? &*cam : nullptr, truth.cameras[i]);
    }
    stats.ms.push_back(ms);
  }
}

// track-markers on the recording's images against its shipped detections; the calibration
// from the tracked log against the joint solution.
void CompareTrackedMarkers(const std::string& dir, const io::MotionLog& log,
                           const geometry::Rig& intr, RealRecordingComparison* out) {
  io::MotionReadOptions ro;
  ro.require_pixels = false;
  const io::MotionLog poses = io::ReadMotions(dir + "/poses.csv", ro);
  TrackMarkersOptions to;
  to.marker_id = 9;
  to.num_cameras = log.num_cameras;
  const TrackedMarkers tm = TrackMarkers(poses, dir + "/images", to);
  out->detections = tm.detections;
  const std::vector<io::PointObservation> shipped = io::ReadPointObservations(
      dir + "/observations.csv", static_cast<int>(log.samples.size()), log.num_cameras);
  out->shipped = shipped.size();
  for (const io::PointObservation& a : shipped) {
    for (const io::PointObservation& b : tm.corners) {
      if (a.sample != b.sample || a.camera != b.camera || a.point != b.point) continue;
      const double d = (a.uv - b.uv).norm();
      out->identical += d < 1e-4;
      out->worst_px = std::max(out->worst_px, d);
    }
  }
  const std::vector<io::PointObservation> original =
      io::ReadPointObservations(dir + "/observations_original_corner0.csv",
                                static_cast<int>(log.samples.size()), log.num_cameras);
  double sum = 0;
  for (const io::PointObservation& a : original) {
    const auto& px = tm.log.samples[a.sample].pixels[a.camera];
    if (!px) continue;
    const double d = (*px - a.uv).norm();
    sum += d;
    out->original_max_px = std::max(out->original_max_px, d);
    ++out->original_common;
  }
  out->original_mean_px = out->original_common ? sum / out->original_common : NAN;
  const CalibrateSummary from_tracked = Calibrate(FromMotionLog(tm.log), &intr, CalibrateOptions{});
  for (size_t i = 0; i < out->joint.rig.cameras.size(); ++i) {
    out->tracked_centre_moved_m =
        std::max(out->tracked_centre_moved_m,
                 CentreError(from_tracked.rig.cameras[i], out->joint.rig.cameras[i]));
  }
}

}  // namespace

void ComparisonOptions::Check() const {
  Require(seeds >= 1, "comparison: seeds must be >= 1");
  Require(samples >= 10, "comparison: samples must be >= 10");
}

SimulatedComparison CompareOnSimulatedLogs(const geometry::Rig& truth,
                                           const ComparisonOptions& options) {
  options.Check();
  Require(truth.cameras.size() == 2, "comparison: the true rig needs two cameras");
  std::vector<MethodStats> st(kComparisonMethods);
  geometry::Rig intrinsics_only = truth;
  for (geometry::Camera& c : intrinsics_only.cameras) c.has_extrinsics = false;
  SimulatedComparison out;
  Progress progress("compare-calibration", options.seeds, options.progress);
  for (int seed = 0; seed < options.seeds; ++seed) {
    CompareOnOneLog(truth, intrinsics_only, options, seed, &st, &out);
    progress.Add();
  }
  progress.Finish();
  for (const MethodStats& m : st) out.methods.push_back(Summarise(m));
  return out;
}

CalibrationSpeed MeasureCalibrationSpeed(const geometry::Rig& truth, int repeats) {
  SimulateOptions so;
  so.samples = 2000;
  so.noise_px = 0.3;
  so.outlier_fraction = 0.05;
  so.drop_fraction = 0.05;
  so.seed = 2000;
  const CalibrationData big = FromMotionLog(SimulateLog(truth, so).log);
  const geometry::Rig nominal = PerturbRigRandomly(truth, 3.0, 0.03, 3000);
  std::vector<double> total, ceres;
  CalibrationSpeed out;
  out.observations = big.observations.size();
  out.repeats = repeats;
  for (int rep = 0; rep < repeats; ++rep) {
    const CalibrateSummary s = Calibrate(big, &nominal, CalibrateOptions{});
    total.push_back(1e3 * s.total_seconds);
    ceres.push_back(1e3 * s.solve_seconds);
    out.iterations = s.iterations;
  }
  out.median_total_ms = util::UpperMedian(total);
  out.median_ceres_ms = util::UpperMedian(ceres);
  return out;
}

RealRecordingComparison CompareRealRecording(const std::string& dir) {
  RealRecordingComparison out;
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  const geometry::Rig intr = io::ReadVergenceRig(dir + "/intrinsics.json", check).rig;
  const io::MotionLog log = io::ReadMotions(dir + "/motions.csv");
  const CalibrationData all = FromMotionLog(log);
  out.joint = Calibrate(all, &intr, CalibrateOptions{});
  out.joint_quality = AnalyseQuality(all, out.joint, QualityOptions{});
  const Eigen::Vector3d& tp = out.joint.tool_points[0];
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
    const geometry::Camera& j = out.joint.rig.cameras[i];
    RealRecordingComparison::Camera c;
    c.name = intr.cameras[i].name;
    c.alone_centre_moved_mm = 1e3 * CentreError(alone.rig.cameras[0], j);
    c.alone_std_centre_norm_mm = alone.cameras[0].std_centre_mm.norm();
    c.alone_rotation_moved_deg = RotationErrorDeg(alone.rig.cameras[0], j);
    c.alone_rms_px = alone.cameras[0].rms_px;
    if (cv_cam) {
      c.pnp_centre_moved_mm = 1e3 * CentreError(*cv_cam, j);
      c.pnp_rotation_moved_deg = RotationErrorDeg(*cv_cam, j);
    }
    out.cameras.push_back(c);
  }
  const std::vector<io::PointObservation> obs = io::ReadPointObservations(
      dir + "/observations.csv", static_cast<int>(log.samples.size()), log.num_cameras);
  out.four =
      Calibrate(FromPointObservations(log, obs, "observations.csv"), &intr, CalibrateOptions{});
  CompareTrackedMarkers(dir, log, intr, &out);
  return out;
}

QualityCoverage MeasureQualityCoverage(const geometry::Rig& truth, int seeds, int samples,
                                       int first_seed) {
  QualityCoverage out;
  out.seeds = seeds;
  out.samples = samples;
  out.first_seed = first_seed;
  const Eigen::Vector3d tool(0.02, -0.01, 0.12);
  double ratio_sum = 0;
  int ratios = 0;
  out.min_ratio = INFINITY;
  out.max_ratio = 0;
  for (int k = 0; k < seeds; ++k) {
    SimulateOptions o;
    o.samples = samples;
    o.noise_px = 0.3;
    o.seed = first_seed + k;
    o.orientations = true;
    o.tool_offset = tool;
    const geometry::Rig nominal = PerturbRigRandomly(truth, 2.0, 0.02, o.seed + 500);
    const CalibrationData data = FromMotionLog(SimulateLog(truth, o).log);
    const CalibrateSummary s = Calibrate(data, &nominal, CalibrateOptions{});
    if (!s.covariance_ok) continue;
    Eigen::VectorXd err(s.covariance.rows());
    for (size_t i = 0; i < truth.cameras.size(); ++i) {
      const Eigen::AngleAxisd aa(
          Eigen::Matrix3d(truth.cameras[i].R * s.rig.cameras[i].R.transpose()));
      err.segment<3>(6 * i) = aa.angle() * aa.axis();
      err.segment<3>(6 * i + 3) = s.rig.cameras[i].c - truth.cameras[i].c;
    }
    err.tail<3>() = s.tool_points[0] - tool;
    for (int j = 0; j < err.size(); ++j) {
      const double z = std::abs(err[j]) / std::sqrt(s.covariance(j, j));
      out.within1 += z <= 1;
      out.within3 += z <= 3;
      ++out.parameters;
    }
    QualityOptions qo;
    qo.holdout.kind = HoldoutSpec::Kind::kLeaveOneOut;
    qo.bootstrap_seed = o.seed;
    const CalibrationQuality q = AnalyseQuality(data, s, qo);
    bool flagged = false;
    for (const SpreadParameter& p : q.bootstrap->parameters) {
      ratio_sum += p.ratio;
      ++ratios;
      out.min_ratio = std::min(out.min_ratio, p.ratio);
      out.max_ratio = std::max(out.max_ratio, p.ratio);
      flagged = flagged || p.flagged;
    }
    out.logs_with_flags += flagged;
    out.poses_named += static_cast<int>(q.held_out->flagged.size());
  }
  out.mean_ratio = ratios ? ratio_sum / ratios : NAN;
  return out;
}

}  // namespace vergence::evidence
