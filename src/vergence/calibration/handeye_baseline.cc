#include "vergence/calibration/handeye_baseline.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "vergence/calibration/simulate.h"
#include "vergence/geometry/camera.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"
#include "vergence/util/statistics.h"
#include "vergence/util/units.h"

namespace vergence::calibration {
namespace {

constexpr int kCorners = kMarkerCornerCount;

// A rigid transform as OpenCV's rotation matrix and translation vector.
struct CvPose {
  cv::Mat R, t;
};

CvPose ToCvPose(const Eigen::Isometry3d& T) {
  CvPose p;
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d t = T.translation();
  cv::eigen2cv(R, p.R);
  cv::eigen2cv(t, p.t);
  return p;
}

Eigen::Isometry3d FromCv(const cv::Mat& R, const cv::Mat& t) {
  Eigen::Matrix3d r;
  Eigen::Vector3d v;
  cv::cv2eigen(R, r);
  cv::cv2eigen(t.reshape(1, 3), v);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = r;
  T.translation() = v;
  return T;
}

}  // namespace

Eigen::Isometry3d BaseFromGripper(const CalibrationData& d, int sample) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = d.orientations[sample].normalized().toRotationMatrix();
  T.translation() = d.positions[sample];
  return T;
}

Eigen::Isometry3d CamFromBase(const geometry::Camera& cam) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = cam.R;
  T.translation() = -cam.R * cam.c;
  return T;
}

namespace {

geometry::Camera WithPose(const geometry::Camera& intr, const Eigen::Isometry3d& cam_T_base) {
  geometry::Camera cam = intr;
  cam.R = cam_T_base.linear();
  cam.c = -cam.R.transpose() * cam_T_base.translation();
  cam.has_extrinsics = true;
  return cam;
}

bool Finite(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }

// The closest rotation to the mean of rotation matrices (chordal L2 mean) and the mean translation.
Eigen::Isometry3d MeanPose(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& p : poses) {
    sum += p.linear();
    t += p.translation();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = svd.matrixU() * D * svd.matrixV().transpose();
  out.translation() = t / static_cast<double>(poses.size());
  return out;
}

}  // namespace

std::vector<Eigen::Vector3d> CornersInTool(const Eigen::Isometry3d& gripper_T_marker,
                                           double side_m) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& p : MarkerCorners(side_m)) out.push_back(gripper_T_marker * p);
  return out;
}

std::map<int, std::array<Eigen::Vector2d, kMarkerCornerCount>> FullMarkers(const CalibrationData& d,
                                                                           int camera) {
  std::map<int, std::array<std::optional<Eigen::Vector2d>, kMarkerCornerCount>> seen;
  for (const CalibrationObservation& o : d.observations) {
    if (o.camera == camera) seen[o.sample][o.point] = o.uv;
  }
  std::map<int, std::array<Eigen::Vector2d, kMarkerCornerCount>> out;
  for (const auto& [sample, corners] : seen) {
    bool all = true;
    for (const auto& c : corners) all = all && c.has_value();
    if (!all) continue;
    for (int k = 0; k < kCorners; ++k) out[sample][k] = *corners[k];
  }
  return out;
}

namespace {

// The marker's pose from cv::solvePnP(SOLVEPNP_IPPE_SQUARE) and, for the diagnosis, IPPE's other
// solution (cv::solvePnPGeneric returns both, best first; solvePnP returns the best).
struct MarkerPnP {
  Eigen::Isometry3d cam_T_marker;
  std::optional<Eigen::Isometry3d> other;
};

std::optional<MarkerPnP> SolveMarkerPnP(const geometry::Camera& intr,
                                        const std::array<Eigen::Vector2d, kCorners>& uv,
                                        double side_m) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  const std::array<Eigen::Vector3d, 4> corners = MarkerCorners(side_m);
  for (int k = 0; k < kCorners; ++k) {
    obj.emplace_back(corners[k].x(), corners[k].y(), corners[k].z());
    img.emplace_back(uv[k].x(), uv[k].y());
  }
  cv::Mat K, dist = cv::Mat::zeros(1, 5, CV_64F), rvec, tvec;
  cv::eigen2cv(intr.K, K);
  for (size_t k = 0; k < intr.distortion.size() && k < 5; ++k) {
    dist.at<double>(0, static_cast<int>(k)) = intr.distortion[k];
  }
  auto pose = [](const cv::Mat& r, const cv::Mat& t) {
    cv::Mat R;
    cv::Rodrigues(r, R);
    return FromCv(R, t);
  };
  MarkerPnP out;
  try {
    if (!cv::solvePnP(obj, img, K, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE)) {
      return std::nullopt;
    }
    out.cam_T_marker = pose(rvec, tvec);
    std::vector<cv::Mat> rvecs, tvecs;
    cv::solvePnPGeneric(obj, img, K, dist, rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE);
    for (size_t k = 0; k < rvecs.size(); ++k) {
      const Eigen::Isometry3d T = pose(rvecs[k], tvecs[k]);
      const Eigen::AngleAxisd d(
          Eigen::Matrix3d(T.linear().transpose() * out.cam_T_marker.linear()));
      if (Finite(T) && d.angle() > 1e-6) out.other = T;
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (!Finite(out.cam_T_marker)) return std::nullopt;
  return out;
}

// One OpenCV solver on one camera's images: the camera's cam_T_base and, for the robot-world
// solvers, the marker's gripper_T_marker.
struct Solved {
  Eigen::Isometry3d cam_T_base;
  std::optional<Eigen::Isometry3d> gripper_T_marker;
};

Solved RunSolver(HandEyeMethod m, const std::vector<Eigen::Isometry3d>& base_T_gripper,
                 const std::vector<Eigen::Isometry3d>& cam_T_marker) {
  std::vector<cv::Mat> R_robot, t_robot, R_target, t_target;
  const bool robot_world = m == HandEyeMethod::kShah || m == HandEyeMethod::kLi;
  for (size_t i = 0; i < base_T_gripper.size(); ++i) {
    // calibrateHandEye, eye-to-hand: base→gripper; calibrateRobotWorldHandEye: gripper→base.
    const CvPose robot =
        ToCvPose(robot_world ? base_T_gripper[i] : Eigen::Isometry3d(base_T_gripper[i].inverse()));
    const CvPose target = ToCvPose(cam_T_marker[i]);
    R_robot.push_back(robot.R);
    t_robot.push_back(robot.t);
    R_target.push_back(target.R);
    t_target.push_back(target.t);
  }
  Solved out;
  if (robot_world) {
    cv::Mat R_mg, t_mg, R_cb, t_cb;
    cv::calibrateRobotWorldHandEye(R_target, t_target, R_robot, t_robot, R_mg, t_mg, R_cb, t_cb,
                                   m == HandEyeMethod::kShah ? cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH
                                                             : cv::CALIB_ROBOT_WORLD_HAND_EYE_LI);
    out.cam_T_base = FromCv(R_cb, t_cb);
    out.gripper_T_marker = FromCv(R_mg, t_mg).inverse();
    return out;
  }
  static constexpr cv::HandEyeCalibrationMethod kCv[] = {
      cv::CALIB_HAND_EYE_TSAI, cv::CALIB_HAND_EYE_PARK, cv::CALIB_HAND_EYE_HORAUD,
      cv::CALIB_HAND_EYE_ANDREFF, cv::CALIB_HAND_EYE_DANIILIDIS};
  cv::Mat R_cb, t_cb;
  cv::calibrateHandEye(R_robot, t_robot, R_target, t_target, R_cb, t_cb, kCv[static_cast<int>(m)]);
  out.cam_T_base = FromCv(R_cb, t_cb).inverse();  // the output is base_T_cam
  return out;
}

}  // namespace

HandEyeEstimate EstimateHandEye(HandEyeMethod m, const CalibrationData& data, int camera,
                                const geometry::Camera& intr, const HandEyeCamera& hc,
                                double side_m) {
  std::vector<Eigen::Isometry3d> base_T_gripper;
  for (int s : hc.samples) base_T_gripper.push_back(BaseFromGripper(data, s));
  HandEyeEstimate e;
  Solved solved;
  try {
    solved = RunSolver(m, base_T_gripper, hc.cam_T_marker);
  } catch (const cv::Exception& ex) {
    e.failure = std::string("OpenCV: ") + ex.what();
    return e;
  }
  if (!Finite(solved.cam_T_base) ||
      (solved.gripper_T_marker && !Finite(*solved.gripper_T_marker))) {
    e.failure = "non-finite result";
    return e;
  }
  e.camera = WithPose(intr, solved.cam_T_base);
  if (solved.gripper_T_marker) {
    e.gripper_T_marker = solved.gripper_T_marker;
  } else {
    const Eigen::Isometry3d base_T_cam = solved.cam_T_base.inverse();
    std::vector<Eigen::Isometry3d> per_image;
    for (size_t i = 0; i < hc.samples.size(); ++i) {
      per_image.push_back(base_T_gripper[i].inverse() * base_T_cam * hc.cam_T_marker[i]);
    }
    e.gripper_T_marker = MeanPose(per_image);
  }
  e.rms_px = ReprojectionRmsPx(data, camera, *e.camera, CornersInTool(*e.gripper_T_marker, side_m),
                               &e.behind);
  return e;
}

std::string ToString(HandEyeMethod method) {
  static const char* const kNames[kHandEyeMethods] = {"TSAI",       "PARK", "HORAUD", "ANDREFF",
                                                      "DANIILIDIS", "SHAH", "LI"};
  return kNames[static_cast<int>(method)];
}

void HandEyeOptions::Check() const {
  Require(std::isfinite(marker_side_m) && marker_side_m > 0,
          "hand-eye baseline: the marker side must be a positive length in metres, got " +
              std::to_string(marker_side_m));
  Require(min_poses >= 3, "hand-eye baseline: min_poses must be >= 3 (AX = XB needs two motions)");
}

std::array<Eigen::Vector3d, 4> MarkerCorners(double side_m) {
  const double h = 0.5 * side_m;
  return {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0),
          Eigen::Vector3d(-h, -h, 0)};
}

HandEyeBaseline RunHandEyeBaselines(const CalibrationData& data, const geometry::Rig& intrinsics,
                                    const HandEyeOptions& options) {
  options.Check();
  Require(data.has_orientations,
          "hand-eye baseline: the log needs the gripper's orientations (qw,qx,qy,qz)", data.source);
  Require(data.num_cameras == static_cast<int>(intrinsics.cameras.size()),
          "hand-eye baseline: the observations have " + std::to_string(data.num_cameras) +
              " cameras, the intrinsics " + std::to_string(intrinsics.cameras.size()),
          data.source);
  for (const CalibrationObservation& o : data.observations) {
    Require(o.point >= 0 && o.point < kCorners,
            "hand-eye baseline: point_id " + std::to_string(o.point) +
                " is not a marker corner (0..3, ArUco order)",
            data.source, 0, "point_id");
  }
  HandEyeBaseline out;
  for (int i = 0; i < data.num_cameras; ++i) {
    const geometry::Camera& intr = intrinsics.cameras[i];
    Require(intr.has_intrinsics, "hand-eye baseline: camera '" + intr.name + "' has no intrinsics");
    HandEyeCamera hc;
    hc.name = intr.name;
    for (const auto& [sample, uv] : FullMarkers(data, i)) {
      const std::optional<MarkerPnP> pnp = SolveMarkerPnP(intr, uv, options.marker_side_m);
      if (!pnp) {
        ++hc.pnp_failures;
        continue;
      }
      hc.cam_T_marker.push_back(pnp->cam_T_marker);
      hc.cam_T_marker_other.push_back(pnp->other);
      hc.samples.push_back(sample);
    }
    hc.poses = static_cast<int>(hc.samples.size());
    Require(hc.poses >= options.min_poses,
            "hand-eye baseline: camera '" + intr.name + "' has " + std::to_string(hc.poses) +
                " images with all four marker corners and a PnP pose; the hand-eye solvers need "
                "at least " +
                std::to_string(options.min_poses),
            data.source, 0, "cam");
    for (int m = 0; m < kHandEyeMethods; ++m) {
      hc.methods.push_back(
          EstimateHandEye(static_cast<HandEyeMethod>(m), data, i, intr, hc, options.marker_side_m));
    }
    out.cameras.push_back(std::move(hc));
  }
  return out;
}

double ReprojectionRmsPx(const CalibrationData& data, int camera, const geometry::Camera& cam,
                         const std::vector<Eigen::Vector3d>& points_in_tool, int* behind) {
  double sum = 0;
  int n = 0, back = 0;
  for (const CalibrationObservation& o : data.observations) {
    if (o.camera != camera || o.point >= static_cast<int>(points_in_tool.size())) continue;
    const Eigen::Vector3d r = data.positions[o.sample] +
                              data.orientations[o.sample].normalized() * points_in_tool[o.point];
    const std::optional<Eigen::Vector2d> uv = geometry::ProjectPixel(cam, r);
    if (!uv) {
      ++back;
      continue;
    }
    sum += (*uv - o.uv).squaredNorm();
    ++n;
  }
  if (behind) *behind = back;
  return n ? std::sqrt(sum / n) : NAN;
}

CalibrationData SimulateLikeObservations(const CalibrationData& like, const geometry::Rig& truth,
                                         const std::vector<Eigen::Vector3d>& points_in_tool,
                                         double noise_px, uint64_t seed) {
  Require(like.has_orientations, "simulated corners: the log needs orientations", like.source);
  Require(static_cast<int>(truth.cameras.size()) == like.num_cameras,
          "simulated corners: the true rig has another camera count", like.source);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  CalibrationData out = like;
  out.source = like.source + " (simulated)";
  for (CalibrationObservation& o : out.observations) {
    Require(o.point >= 0 && o.point < static_cast<int>(points_in_tool.size()),
            "simulated corners: no tool point for point_id " + std::to_string(o.point),
            like.source);
    const Eigen::Vector3d r = like.positions[o.sample] +
                              like.orientations[o.sample].normalized() * points_in_tool[o.point];
    const std::optional<Eigen::Vector2d> uv = geometry::ProjectPixel(truth.cameras[o.camera], r);
    Require(uv.has_value(),
            "simulated corners: point " + std::to_string(o.point) + " of sample " +
                std::to_string(o.sample) + " is behind camera '" + truth.cameras[o.camera].name +
                "'",
            like.source);
    const double du = noise(rng), dv = noise(rng);
    o.uv = *uv + noise_px * Eigen::Vector2d(du, dv);
  }
  return out;
}

}  // namespace vergence::calibration
