// Predicted accuracy over the workspace: how far the triangulated point and the servo's set
// point move, at 1σ, under pixel noise and under the calibration's uncertainty (first order).
//
// Frames and units: points in W (metres), pixels in each camera's raw (distorted) image,
// covariance parameters in the units of docs/formats.md (rad, m, px). Results in millimetres.
//
//   r̂(u; q)  the least-squares point (eq. 16, all four rows) of the pixels u = (u1, v1, u2, v2),
//            undistorted and normalised with the rig q (geometry::PixelToNormalized, Triangulate).
//   pixels   C_px  = σ² J_u J_uᵀ,  J_u = ∂r̂/∂u = ∂r̂/∂y · blockdiag(∂u_i/∂y_i)⁻¹ (∂r̂/∂y from
//            geometry::TriangulationJacobian, ∂u/∂y by central differences of the camera model);
//            σ the noise of each image coordinate (independent);
//   calib.   C_cal = J_q Σ J_qᵀ,  J_q = ∂r̂(u(r; q); q + δ)/∂δ at δ = 0: the pixels of the true
//   point
//            fixed, the rig that triangulates them in error (central differences, step 1e-3 σ_k of
//            each parameter). Σ is the calibration's covariance restricted to the rig parameters
//            (geometry/rig_parameter.h: rx..rz, cx..cz, fx, fy, u0, v0): the marginal of the others
//            (the tool point; distortion, which has no rig parameter) is left out, so the
//            uncertainty of freed distortion coefficients is not propagated;
//   total    C = C_px + C_cal (independent sources).
// Depth axis d: the mean of the unit viewing directions (r − c_i)/|r − c_i|, as
// calibration::PredictOnePixelAccuracy; depth 1σ = √(dᵀ C d); lateral 1σ = √λ_max of C projected
// on the plane ⟂ d (the largest 1σ across the viewing direction).
// Servo set-point precision (pixel noise only, exact calibration: the paper's one-pixel analysis
// at every point): image-based servoing settles where the reduction of the measured error
// vanishes, Π(u(r + δr) + n − u*) = 0, so δr = −G n with G the reduction's left inverse of
// J = ∂u/∂r (drop-k: (ΠJ)⁻¹Π; full: (JᵀJ)⁻¹Jᵀ; position: J_u), and the precision is √λ_max of
// σ² G Gᵀ (the largest 1σ of the set point's position, σ the noise of each coordinate of the
// image error e = y − y*).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/control/point_status.h"
#include "vergence/control/reduction.h"
#include "vergence/geometry/rig.h"
#include "vergence/geometry/rig_parameter.h"
#include "vergence/geometry/stereo.h"
#include "vergence/util/grid.h"

namespace vergence::stability {

struct AccuracyOptions {
  double noise_px = 1.0;  // σ of each image coordinate (px, > 0)
  control::Reduction projection = control::Reduction::kDrop4;  // for the servo precision
  double image_margin_px = 0;                                  // visibility (MapOptions)
  int threads = 0;                                             // 0: all hardware threads
  bool progress = false;  // a progress line over the points on a terminal
  void Check() const;     // throws InputError
};

// The accuracy at one point. Lengths in mm; NaN where not valid (and the _cal values NaN
// without a covariance, when total = pixels).
struct PointAccuracy {
  bool valid = false;
  control::PointStatus reason = control::PointStatus::kBehindCamera;
  bool visible = false;
  double depth_px_mm = NAN, lateral_px_mm = NAN;
  double depth_cal_mm = NAN, lateral_cal_mm = NAN;
  double depth_total_mm = NAN, lateral_total_mm = NAN;
  double servo_precision_mm = NAN;
  Eigen::Matrix3d cov_px = Eigen::Matrix3d::Constant(NAN);   // m², W
  Eigen::Matrix3d cov_cal = Eigen::Matrix3d::Constant(NAN);  // m², W (NaN: no covariance)
  Eigen::Vector3d depth_axis = Eigen::Vector3d::Constant(NAN);
};

// The rig and what is precomputed from it (the perturbed rigs of the parameter derivatives).
class AccuracyModel {
 public:
  // `rig`: two posed cameras with intrinsics (pixels need K); `covariance` may be null.
  // Throws InputError (a camera without K, a covariance that is not square or names no rig
  // parameter, options out of range).
  AccuracyModel(const geometry::Rig& rig, const geometry::RigCovariance* covariance,
                const AccuracyOptions& options);

  PointAccuracy At(const Eigen::Vector3d& r) const;

  bool has_covariance() const { return !used_.empty(); }
  // Covariance parameters propagated (rig parameters with σ > 0) and left out.
  const std::vector<std::string>& used_parameters() const { return used_; }
  const std::vector<std::string>& ignored_parameters() const { return ignored_; }
  const AccuracyOptions& options() const { return options_; }
  const geometry::Rig& rig() const { return rig_; }

 private:
  geometry::Rig rig_;
  AccuracyOptions options_;
  std::vector<std::string> used_, ignored_;
  Eigen::MatrixXd sigma_;                    // Σ over the used parameters
  std::vector<geometry::Rig> plus_, minus_;  // the rig ± h_k along each used parameter
  std::vector<geometry::StereoViews<double>> plus_views_, minus_views_;
  std::vector<double> step_;  // h_k
};

// The triangulated point r̂(u; rig) of pixels u = (u1, v1, u2, v2) (least squares, eq. 16);
// false where it is rank deficient.
bool TriangulatePixels(const geometry::Rig& rig, const Eigen::Vector4d& u, Eigen::Vector3d* r);

struct AccuracyMap {
  GridAxis x, y{0, 0, 1}, z;
  std::vector<PointAccuracy> points;  // grid order: x fastest, then y, then z
  double compute_seconds = 0;
  int threads_used = 1;
  int64_t Points() const { return static_cast<int64_t>(points.size()); }
  double PointsPerSecond() const { return compute_seconds > 0 ? Points() / compute_seconds : 0.0; }
  void Position(int64_t idx, double* px, double* py, double* pz) const;
};

// The accuracy at every point of the grid.
AccuracyMap ComputeAccuracyMap(const AccuracyModel& model, const GridAxis& x, const GridAxis& y,
                               const GridAxis& z);

}  // namespace vergence::stability
