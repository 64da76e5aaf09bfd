#include "vergence/evidence/handeye_comparison.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/core/version.hpp>

#include "vergence/calibration/simulate.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/points_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"
#include "vergence/util/statistics.h"
#include "vergence/util/units.h"

namespace vergence::evidence {
namespace {

using namespace calibration;
constexpr int kCorners = kMarkerCornerCount;

// The errors of one method over the simulated logs, collected per camera and seed.
struct Errors {
  std::vector<double> centre_mm, rotation_deg;
  int failures = 0;
  void Add(const std::optional<geometry::Camera>& est, const geometry::Camera& truth) {
    if (!est) {
      ++failures;
      return;
    }
    centre_mm.push_back(1e3 * CentreError(*est, truth));
    rotation_deg.push_back(RotationErrorDeg(*est, truth));
  }
  HandEyeSimulatedStats Stats() const {
    HandEyeSimulatedStats s;
    s.cases = static_cast<int>(centre_mm.size()) + failures;
    s.failures = failures;
    if (centre_mm.empty()) return s;
    s.centre_mean_mm = util::Mean(centre_mm);
    s.centre_median_mm = util::Median(centre_mm);
    s.centre_max_mm = *std::max_element(centre_mm.begin(), centre_mm.end());
    s.rotation_mean_deg = util::Mean(rotation_deg);
    s.rotation_median_deg = util::Median(rotation_deg);
    return s;
  }
};

struct PnPErrors {
  std::vector<double> deg, distance_m;
  int other_closer = 0;  // images where IPPE's other solution is closer to the reference
};

// The PnP marker poses of `b` against cam_T_base · base_T_gripper · gripper_T_marker of the
// reference `rig`, appended to `out`; `closer` (may be null): per camera and image, whichever of
// IPPE's two solutions is closer to the reference (the flip resolved by an oracle).
void CollectPnPErrors(const CalibrationData& data, const HandEyeBaseline& b,
                      const geometry::Rig& rig, const Eigen::Isometry3d& gripper_T_marker,
                      PnPErrors* out,
                      std::vector<std::vector<Eigen::Isometry3d>>* closer = nullptr) {
  auto angle_deg = [](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    return Eigen::AngleAxisd(Eigen::Matrix3d(a.linear().transpose() * b.linear())).angle() *
           util::kRadToDeg;
  };
  if (closer) closer->assign(b.cameras.size(), {});
  for (size_t i = 0; i < b.cameras.size(); ++i) {
    const HandEyeCamera& hc = b.cameras[i];
    for (size_t j = 0; j < hc.samples.size(); ++j) {
      const Eigen::Isometry3d ref =
          CamFromBase(rig.cameras[i]) * BaseFromGripper(data, hc.samples[j]) * gripper_T_marker;
      const double chosen = angle_deg(ref, hc.cam_T_marker[j]);
      out->deg.push_back(chosen);
      out->distance_m.push_back(ref.translation().norm());
      const std::optional<Eigen::Isometry3d>& other = hc.cam_T_marker_other[j];
      const bool flip = other && angle_deg(ref, *other) < chosen;
      out->other_closer += flip;
      if (closer) (*closer)[i].push_back(flip ? *other : hc.cam_T_marker[j]);
    }
  }
}

PnPRotationStats SummarisePnP(const PnPErrors& e) {
  const std::vector<double>& deg = e.deg;
  PnPRotationStats s;
  s.images = static_cast<int>(deg.size());
  if (deg.empty()) return s;
  s.mean_deg = util::Mean(deg);
  s.median_deg = util::Median(deg);
  s.flipped_fraction = static_cast<double>(std::count_if(
                           deg.begin(), deg.end(), [](double d) { return d > kPnPFlipDeg; })) /
                       deg.size();
  s.other_closer_fraction = static_cast<double>(e.other_closer) / deg.size();
  s.mean_distance_m = util::Mean(e.distance_m);
  return s;
}

}  // namespace

void HandEyeComparisonOptions::Check() const {
  Require(!real_data_dir.empty(), "hand-eye comparison: the real recording's folder is needed");
  Require(seeds >= 1, "hand-eye comparison: seeds must be >= 1");
  Require(!noise_px.empty(), "hand-eye comparison: at least one noise level");
  for (double n : noise_px) {
    Require(std::isfinite(n) && n >= 0, "hand-eye comparison: noise levels must be >= 0 px");
  }
}

HandEyeComparison CompareHandEyeBaselines(const HandEyeComparisonOptions& options) {
  options.Check();
  const std::string& dir = options.real_data_dir;
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  const geometry::Rig intr = io::ReadVergenceRig(dir + "/intrinsics.json", check).rig;
  const io::MotionLog log = io::ReadMotions(dir + "/motions.csv");
  const std::vector<io::PointObservation> obs = io::ReadPointObservations(
      dir + "/observations.csv", static_cast<int>(log.samples.size()), log.num_cameras);
  const CalibrationData data = FromPointObservations(log, obs, dir + "/observations.csv");
  Require(data.num_points == kCorners,
          "hand-eye comparison: observations.csv must hold the marker's four corners", data.source);

  HandEyeComparison out;
  out.opencv_version = CV_VERSION;
  out.vergence = Calibrate(data, &intr, CalibrateOptions{});
  const std::vector<Eigen::Vector3d>& tp = out.vergence.tool_points;
  double side = 0;
  for (int k = 0; k < kCorners; ++k) side += (tp[(k + 1) % kCorners] - tp[k]).norm() / kCorners;
  out.marker_side_m = side;
  // The ideal square of that side closest to the four calibrated corners (rigid, no scale).
  Eigen::Matrix<double, 3, kCorners> src, dst;
  const std::array<Eigen::Vector3d, 4> ideal = MarkerCorners(side);
  for (int k = 0; k < kCorners; ++k) {
    src.col(k) = ideal[k];
    dst.col(k) = tp[k];
  }
  const Eigen::Isometry3d gripper_T_marker(Eigen::Matrix4d(Eigen::umeyama(src, dst, false)));
  double fit = 0;
  for (int k = 0; k < kCorners; ++k) fit += (gripper_T_marker * ideal[k] - tp[k]).squaredNorm();
  out.square_fit_mm = 1e3 * std::sqrt(fit / kCorners);

  HandEyeOptions ho;
  ho.marker_side_m = side;
  out.real = RunHandEyeBaselines(data, intr, ho);
  double side_px = 0;
  int sides = 0;
  for (int i = 0; i < data.num_cameras; ++i) {
    out.vergence_rms_px.push_back(ReprojectionRmsPx(data, i, out.vergence.rig.cameras[i], tp));
    for (const auto& [sample, uv] : FullMarkers(data, i)) {
      for (int k = 0; k < kCorners; ++k) side_px += (uv[(k + 1) % kCorners] - uv[k]).norm();
      sides += kCorners;
    }
  }
  out.mean_marker_side_px = sides ? side_px / sides : NAN;

  {
    PnPErrors e;
    CollectPnPErrors(data, out.real, out.vergence.rig, gripper_T_marker, &e);
    out.real_pnp = SummarisePnP(e);
  }
  out.sim_truth = out.vergence.rig;
  out.noise_px = options.noise_px;
  out.seeds = options.seeds;
  out.first_seed = options.first_seed;
  const std::vector<Eigen::Vector3d> truth_points = CornersInTool(gripper_T_marker, side);
  for (double noise : options.noise_px) {
    std::vector<Errors> err(kHandEyeMethods + 1), resolved(kHandEyeMethods);
    PnPErrors pnp;
    for (int k = 0; k < options.seeds; ++k) {
      const CalibrationData sim = SimulateLikeObservations(data, out.sim_truth, truth_points, noise,
                                                           options.first_seed + k);
      const HandEyeBaseline b = RunHandEyeBaselines(sim, intr, ho);
      for (int i = 0; i < data.num_cameras; ++i) {
        for (int m = 0; m < kHandEyeMethods; ++m) {
          err[m].Add(b.cameras[i].methods[m].camera, out.sim_truth.cameras[i]);
        }
      }
      std::vector<std::vector<Eigen::Isometry3d>> closer;
      CollectPnPErrors(sim, b, out.sim_truth, gripper_T_marker, &pnp, &closer);
      for (int i = 0; i < data.num_cameras; ++i) {
        HandEyeCamera oracle = b.cameras[i];
        oracle.cam_T_marker = closer[i];
        for (int m = 0; m < kHandEyeMethods; ++m) {
          resolved[m].Add(
              EstimateHandEye(static_cast<HandEyeMethod>(m), sim, i, intr.cameras[i], oracle, side)
                  .camera,
              out.sim_truth.cameras[i]);
        }
      }
      const CalibrateSummary v = Calibrate(sim, &intr, CalibrateOptions{});
      for (int i = 0; i < data.num_cameras; ++i) {
        err[kHandEyeMethods].Add(v.rig.cameras[i], out.sim_truth.cameras[i]);
      }
    }
    std::vector<HandEyeSimulatedStats> row;
    for (const Errors& e : err) row.push_back(e.Stats());
    out.sim.push_back(row);
    row.clear();
    for (const Errors& e : resolved) row.push_back(e.Stats());
    out.sim_flip_resolved.push_back(row);
    out.sim_pnp.push_back(SummarisePnP(pnp));
  }
  return out;
}

}  // namespace vergence::evidence
