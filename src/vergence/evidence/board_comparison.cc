#include "vergence/evidence/board_comparison.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/version.hpp>
#include <optional>

#include "vergence/board/board.h"
#include "vergence/calibration/board_views.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/handeye_baseline.h"
#include "vergence/geometry/rig_parameter.h"
#include "vergence/util/error.h"
#include "vergence/util/statistics.h"
#include "vergence/util/units.h"

namespace vergence::evidence {
namespace {

using namespace calibration;

geometry::Rig KnownIntrinsics(const geometry::Rig& truth) {
  geometry::Rig r = truth;
  for (geometry::Camera& c : r.cameras) c.has_extrinsics = false;
  return r;
}

struct Collect {
  std::vector<double> centre, rotation, relative, relative_deg, focal, pp, centre_sigma;
  std::vector<double> centre_z, intrinsics_z;     // errors over their σ
  std::vector<Eigen::Vector3d> centre_sigma_cam;  // σ along each camera's axes (mm)
  std::vector<double> axis_focal_correlation;
  int cases = 0, failures = 0;
};

MeanMax Of(const std::vector<double>& v) {
  MeanMax m;
  if (v.empty()) return m;
  m.mean = util::Mean(v);
  m.max = *std::max_element(v.begin(), v.end());
  return m;
}

// The errors of one method's rig (cameras with poses in W when `in_W`, else in the first
// camera's frame) against the truth.
void AddRig(const geometry::Rig& est, const geometry::Rig& truth, bool in_W, bool intrinsics,
            Collect* c) {
  ++c->cases;
  const auto rel_R = [](const geometry::Rig& r) {
    return Eigen::Matrix3d(r.cameras[1].R * r.cameras[0].R.transpose());
  };
  const auto rel_c = [](const geometry::Rig& r) {
    return Eigen::Vector3d(r.cameras[0].R * (r.cameras[1].c - r.cameras[0].c));
  };
  for (size_t i = 0; i < truth.cameras.size(); ++i) {
    if (in_W) {
      c->centre.push_back(1e3 * CentreError(est.cameras[i], truth.cameras[i]));
      c->rotation.push_back(RotationErrorDeg(est.cameras[i], truth.cameras[i]));
    }
    if (intrinsics) {
      const Eigen::Matrix3d& K = est.cameras[i].K;
      const Eigen::Matrix3d& Kt = truth.cameras[i].K;
      c->focal.push_back(100 * std::abs(K(0, 0) / Kt(0, 0) - 1));
      c->pp.push_back(std::hypot(K(0, 2) - Kt(0, 2), K(1, 2) - Kt(1, 2)));
    }
  }
  c->relative.push_back(1e3 * (rel_c(est) - rel_c(truth)).norm());
  c->relative_deg.push_back(Eigen::AngleAxisd(rel_R(est) * rel_R(truth).transpose()).angle() *
                            util::kRadToDeg);
}

// The covariance's correlation between camera i's centre along its optical axis and its fx
// (NaN when the covariance does not name both).
double AxisFocalCorrelation(const CalibrateSummary& s, int i) {
  const std::string& cam = s.rig.cameras[i].name;
  const auto index = [&](geometry::ParameterKind k) {
    const auto it = std::find(s.parameter_names.begin(), s.parameter_names.end(),
                              cam + "." + geometry::Info(k).name);
    return it == s.parameter_names.end() ? -1 : static_cast<int>(it - s.parameter_names.begin());
  };
  const int c = index(geometry::ParameterKind::kCentreX);
  const int f = index(geometry::ParameterKind::kFx);
  if (c < 0 || f < 0) return NAN;
  const Eigen::Vector3d axis = s.rig.cameras[i].R.row(2).transpose();
  const Eigen::Matrix3d cc = s.covariance.block<3, 3>(c, c);
  const Eigen::Vector3d cf = s.covariance.block<3, 1>(c, f);
  return axis.dot(cf) / std::sqrt(axis.dot(cc * axis) * s.covariance(f, f));
}

cv::Mat ToCv(const Eigen::Matrix3d& K) {
  cv::Mat m(3, 3, CV_64F);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m.at<double>(a, b) = K(a, b);
  return m;
}
Eigen::Matrix3d FromCv3(const cv::Mat& m) {
  Eigen::Matrix3d K;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) K(a, b) = m.at<double>(a, b);
  return K;
}
cv::Mat DistortionOf(const geometry::Camera& c) {
  cv::Mat d = cv::Mat::zeros(5, 1, CV_64F);
  for (size_t j = 0; j < std::min<size_t>(5, c.distortion.size()); ++j) {
    d.at<double>(static_cast<int>(j)) = c.distortion[j];
  }
  return d;
}
constexpr int kFixedDistortion =
    cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
const cv::TermCriteria kCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 500, 1e-14);
// The fewest points of a view given to OpenCV (calibrateCamera's DLT start needs some spread).
constexpr size_t kMinViewPoints = 6;

using View = std::map<int, Eigen::Vector2d>;  // board point id -> pixel
// views[camera][pose].
std::vector<std::vector<View>> ViewsOf(const BoardRecording& rec, int cameras, int poses) {
  std::vector<std::vector<View>> v(cameras, std::vector<View>(poses));
  for (const io::PointObservation& o : rec.board_points) v[o.camera][o.sample][o.point] = o.uv;
  return v;
}

struct OpenCVResult {
  geometry::Rig rig;  // intrinsics from calibrateCamera, poses from stereoCalibrate (frame: cam 1)
  // Per camera, per pose with a view: cam_T_board from solvePnP with calibrateCamera's K.
  std::vector<std::map<int, Eigen::Isometry3d>> pnp;
};

Eigen::Isometry3d PoseOf(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = FromCv3(R);
  for (int a = 0; a < 3; ++a) T.translation()[a] = tvec.at<double>(a);
  return T;
}

OpenCVResult RunOpenCV(const std::vector<std::vector<View>>& views, const board::Board& board,
                       const geometry::Rig& nominal) {
  const int nc = static_cast<int>(views.size());
  const auto object_of = [&](const View& v) {
    std::vector<cv::Point3f> obj;
    for (const auto& [id, uv] : v) {
      const Eigen::Vector3d& X = board.points[board.PointIndex(id)].position;
      obj.emplace_back(static_cast<float>(X.x()), static_cast<float>(X.y()),
                       static_cast<float>(X.z()));
    }
    return obj;
  };
  const auto image_of = [](const View& v) {
    std::vector<cv::Point2f> img;
    for (const auto& [id, uv] : v) {
      img.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    }
    return img;
  };
  OpenCVResult out;
  out.rig = nominal;
  out.pnp.resize(nc);
  std::vector<cv::Mat> K(nc), D(nc);
  for (int i = 0; i < nc; ++i) {
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image;
    std::vector<int> pose_of;
    for (size_t k = 0; k < views[i].size(); ++k) {
      if (views[i][k].size() < kMinViewPoints) continue;
      object.push_back(object_of(views[i][k]));
      image.push_back(image_of(views[i][k]));
      pose_of.push_back(static_cast<int>(k));
    }
    const geometry::Camera& c = nominal.cameras[i];
    K[i] = ToCv(c.K);
    D[i] = DistortionOf(c);
    std::vector<cv::Mat> rv, tv;
    cv::calibrateCamera(object, image, cv::Size(c.width, c.height), K[i], D[i], rv, tv,
                        cv::CALIB_USE_INTRINSIC_GUESS | kFixedDistortion, kCriteria);
    out.rig.cameras[i].K = FromCv3(K[i]);
    for (size_t v = 0; v < pose_of.size(); ++v) {
      cv::Mat rvec, tvec;
      if (cv::solvePnP(object[v], image[v], K[i], D[i], rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
        out.pnp[i][pose_of[v]] = PoseOf(rvec, tvec);
      }
    }
  }
  // stereoCalibrate on the points both cameras see in an image.
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image[2];
  for (size_t k = 0; k < views[0].size(); ++k) {
    View common0, common1;
    for (const auto& [id, uv] : views[0][k]) {
      const auto it = views[1][k].find(id);
      if (it == views[1][k].end()) continue;
      common0[id] = uv;
      common1[id] = it->second;
    }
    if (common0.size() < kMinViewPoints) continue;
    object.push_back(object_of(common0));
    image[0].push_back(image_of(common0));
    image[1].push_back(image_of(common1));
  }
  cv::Mat R, T, E, F;
  const geometry::Camera& c0 = nominal.cameras[0];
  cv::stereoCalibrate(object, image[0], image[1], K[0], D[0], K[1], D[1],
                      cv::Size(c0.width, c0.height), R, T, E, F,
                      cv::CALIB_FIX_INTRINSIC | kFixedDistortion, kCriteria);
  out.rig.cameras[0].R.setIdentity();
  out.rig.cameras[0].c.setZero();
  out.rig.cameras[1].R = FromCv3(R);
  Eigen::Vector3d t(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  out.rig.cameras[1].c = -out.rig.cameras[1].R.transpose() * t;
  for (geometry::Camera& c : out.rig.cameras) c.has_extrinsics = true;
  return out;
}

// calibrateRobotWorldHandEye (SHAH) per camera on the PnP board poses `pnp` and the robot's
// poses; nullopt when a camera has too few poses or the solver fails.
std::optional<geometry::Rig> RunHandEye(const CalibrationData& data,
                                        const std::vector<std::map<int, Eigen::Isometry3d>>& pnp,
                                        const geometry::Rig& intrinsics) {
  geometry::Rig out = intrinsics;
  for (size_t i = 0; i < pnp.size(); ++i) {
    HandEyeCamera hc;
    for (const auto& [k, T] : pnp[i]) {
      hc.cam_T_marker.push_back(T);
      hc.samples.push_back(k);
    }
    if (hc.samples.size() < 3) return std::nullopt;
    const HandEyeEstimate e = EstimateHandEye(HandEyeMethod::kShah, data, static_cast<int>(i),
                                              intrinsics.cameras[i], hc, 0.04);
    if (!e.camera) return std::nullopt;
    out.cameras[i] = *e.camera;
  }
  return out;
}

}  // namespace

void BoardComparisonOptions::Check() const {
  Require(seeds >= 1 && seeds <= SeedsOf(seed_set).count,
          Param("seeds") + ": must be within 1.." + std::to_string(SeedsOf(seed_set).count));
  Require(simulation.design.poses >= 3, Param("poses") + ": at least 3 poses");
}

Eigen::Isometry3d BoardCellBoardInTool() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(-0.03, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.01, -0.02, 0.06);
  return T;
}

geometry::Rig BoardCellNominal(const geometry::Rig& truth) {
  geometry::Rig r = truth;
  for (geometry::Camera& c : r.cameras) {
    c.has_extrinsics = false;
    c.K(0, 0) *= 1.03;
    c.K(1, 1) *= 1.03;
    c.K(0, 2) += 8;
    c.K(1, 2) -= 6;
  }
  return r;
}

geometry::Rig BoardCellRig(const geometry::Rig& truth) {
  geometry::Rig rig = truth;
  for (geometry::Camera& c : rig.cameras) {
    c.K << 1000, 0, 640, 0, 1000, 360, 0, 0, 1;
    c.width = 1280;
    c.height = 720;
    c.c.x() = 1.0;
  }
  return rig;
}

BoardComparison CompareBoardCalibrations(const geometry::Rig& truth_in,
                                         const BoardComparisonOptions& options) {
  options.Check();
  Require(truth_in.cameras.size() == 2, "the board comparison needs a rig of two cameras");
  const geometry::Rig truth = BoardCellRig(truth_in);
  board::BoardOptions bo;
  bo.type = "charuco";
  bo.cols = 7;
  bo.rows = 5;
  bo.square = 0.035;
  const board::Board board = board::MakeBoard(bo);
  const geometry::Rig known = KnownIntrinsics(truth);
  const geometry::Rig nominal = BoardCellNominal(truth);
  const EvidenceSeeds set = SeedsOf(options.seed_set);
  std::vector<Collect> c(kBoardMethods);
  double start_difference_mm = 0;
  int partly_seen = 0;
  for (int e = 0; e < options.seeds; ++e) {
    BoardSimulationOptions so = options.simulation;
    so.board_in_tool = BoardCellBoardInTool();
    so.design.seed = EvidenceSeed(set.first + e, SeedUse::kSimulation, kBoardSeedIndex);
    const BoardRecording rec = SimulateBoardOnTool(truth, board, so);
    partly_seen += rec.partly_seen;
    const CalibrationData on_tool =
        FromBoardObservations(rec.log, board, rec.board_points, "board points", "board");
    const auto run = [&](int method, bool in_W, bool intrinsics, auto&& fn) {
      try {
        const std::optional<geometry::Rig> r = fn();
        if (r) {
          AddRig(*r, truth, in_W, intrinsics, &c[method]);
          return;
        }
      } catch (const std::exception&) {
      }
      ++c[method].cases;
      ++c[method].failures;
    };
    // vergence's own σ of the centre (per camera its largest coordinate's, and along the
    // camera's axes), and the errors over their σ.
    const auto with_sigma = [&](int method, const CalibrateSummary& s) {
      if (!s.covariance_ok) return std::optional<geometry::Rig>(s.rig);
      for (size_t i = 0; i < s.cameras.size(); ++i) {
        const CameraStats& st = s.cameras[i];
        Collect& m = c[method];
        m.centre_sigma.push_back(st.std_centre_mm.maxCoeff());
        m.centre_sigma_cam.push_back(st.std_centre_cam_mm);
        const Eigen::Vector3d dc = 1e3 * (s.rig.cameras[i].c - truth.cameras[i].c);
        for (int a = 0; a < 3; ++a) m.centre_z.push_back(dc[a] / st.std_centre_mm[a]);
        if (st.std_intrinsics.size() >= 4) {
          const Eigen::Matrix3d& K = s.rig.cameras[i].K;
          const Eigen::Matrix3d& Kt = truth.cameras[i].K;
          const double err[4] = {K(0, 0) - Kt(0, 0), K(1, 1) - Kt(1, 1), K(0, 2) - Kt(0, 2),
                                 K(1, 2) - Kt(1, 2)};
          for (int a = 0; a < 4; ++a)
            m.intrinsics_z.push_back(err[a] / st.std_intrinsics[a].second);
          const double r = AxisFocalCorrelation(s, static_cast<int>(i));
          if (std::isfinite(r)) m.axis_focal_correlation.push_back(r);
        }
      }
      return std::optional<geometry::Rig>(s.rig);
    };
    CalibrateOptions known_o;
    run(kVergenceBoardKnownK, true, false,
        [&] { return with_sigma(kVergenceBoardKnownK, Calibrate(on_tool, &known, known_o)); });
    CalibrateOptions refine_o;
    refine_o.refine = Refine::kIntrinsics;
    run(kVergenceBoardRefinedK, true, true, [&] {
      const CalibrateSummary from_nominal = Calibrate(on_tool, &nominal, refine_o);
      const CalibrateSummary from_truth = Calibrate(on_tool, &known, refine_o);
      for (size_t i = 0; i < truth.cameras.size(); ++i) {
        start_difference_mm =
            std::max(start_difference_mm,
                     1e3 * (from_nominal.rig.cameras[i].c - from_truth.rig.cameras[i].c).norm());
      }
      return with_sigma(kVergenceBoardRefinedK, from_nominal);
    });
    run(kVergenceMarkerKnownK, true, false, [&] {
      return with_sigma(kVergenceMarkerKnownK,
                        Calibrate(FromPointObservations(rec.log, rec.marker_corners, "corners"),
                                  &known, known_o));
    });
    run(kVergenceNoRobot, false, true, [&] {
      const CalibrationData views =
          FromBoardViews(board, rec.board_points, "board points", "board", 2, so.design.poses);
      return std::optional<geometry::Rig>(
          CalibrateBoardViews(views, nominal, CalibrateOptions{}, "nominal").calibration.rig);
    });
    const std::vector<std::vector<View>> views = ViewsOf(rec, 2, so.design.poses);
    std::optional<OpenCVResult> cv_result;
    run(kOpenCVStereo, false, true, [&] {
      cv_result = RunOpenCV(views, board, nominal);
      return std::optional<geometry::Rig>(cv_result->rig);
    });
    run(kOpenCVHandEyeCalibratedK, true, false, [&]() -> std::optional<geometry::Rig> {
      if (!cv_result) return std::nullopt;
      return RunHandEye(on_tool, cv_result->pnp, cv_result->rig);
    });
    run(kOpenCVHandEyeTrueK, true, false, [&]() -> std::optional<geometry::Rig> {
      // The PnP poses again, with the true intrinsics.
      std::vector<std::map<int, Eigen::Isometry3d>> pnp(2);
      for (int i = 0; i < 2; ++i) {
        for (int k = 0; k < so.design.poses; ++k) {
          const View& v = views[i][k];
          if (v.size() < kMinViewPoints) continue;
          std::vector<cv::Point3d> obj;
          std::vector<cv::Point2d> img;
          for (const auto& [id, uv] : v) {
            const Eigen::Vector3d& X = board.points[board.PointIndex(id)].position;
            obj.emplace_back(X.x(), X.y(), X.z());
            img.emplace_back(uv.x(), uv.y());
          }
          cv::Mat rvec, tvec;
          if (cv::solvePnP(obj, img, ToCv(truth.cameras[i].K), DistortionOf(truth.cameras[i]), rvec,
                           tvec, false, cv::SOLVEPNP_IPPE)) {
            pnp[i][k] = PoseOf(rvec, tvec);
          }
        }
      }
      return RunHandEye(on_tool, pnp, known);
    });
  }
  BoardComparison out;
  out.first_seed = set.first;
  out.seeds = options.seeds;
  out.poses = options.simulation.design.poses;
  out.noise_px = options.simulation.noise_px;
  out.opencv_version = CV_VERSION;
  out.refined_start_difference_mm = start_difference_mm;
  out.design = options.simulation.design;
  out.partly_seen = partly_seen;
  const char* names[kBoardMethods] = {
      "vergence, the board on the tool, known intrinsics",
      "vergence, the board on the tool, intrinsics refined",
      "vergence, one 4 cm marker's four corners, known intrinsics",
      "vergence, the board without robot poses",
      "OpenCV `calibrateCamera` + `stereoCalibrate` (`CALIB_FIX_INTRINSIC`)",
      "OpenCV `solvePnP` + `calibrateRobotWorldHandEye` (SHAH), `calibrateCamera`'s intrinsics",
      "OpenCV `solvePnP` + `calibrateRobotWorldHandEye` (SHAH), true intrinsics"};
  const bool robot[kBoardMethods] = {true, true, true, false, false, true, true};
  const bool intr[kBoardMethods] = {false, true, false, true, true, false, false};
  for (int m = 0; m < kBoardMethods; ++m) {
    BoardMethodStats s;
    s.name = names[m];
    s.robot = robot[m];
    s.intrinsics = intr[m];
    s.centre_mm = Of(c[m].centre);
    s.rotation_deg = Of(c[m].rotation);
    s.relative_mm = Of(c[m].relative);
    s.relative_deg = Of(c[m].relative_deg);
    s.focal_percent = Of(c[m].focal);
    s.principal_point_px = Of(c[m].pp);
    s.centre_sigma_mm = Of(c[m].centre_sigma);
    const auto rms = [](const std::vector<double>& v) {
      double sum = 0;
      for (double z : v) sum += z * z;
      return v.empty() ? NAN : std::sqrt(sum / v.size());
    };
    s.centre_error_over_sigma_rms = rms(c[m].centre_z);
    s.intrinsics_error_over_sigma_rms = rms(c[m].intrinsics_z);
    if (!c[m].axis_focal_correlation.empty()) {
      s.axis_focal_correlation = util::Mean(c[m].axis_focal_correlation);
    }
    if (!c[m].centre_sigma_cam.empty()) {
      s.centre_sigma_cam_mm.setZero();
      for (const Eigen::Vector3d& v : c[m].centre_sigma_cam) {
        s.centre_sigma_cam_mm += v / c[m].centre_sigma_cam.size();
      }
    }
    s.cases = c[m].cases;
    s.failures = c[m].failures;
    out.methods.push_back(s);
  }
  return out;
}

}  // namespace vergence::evidence
