// The stereo visual servo controller (docs/method.md, eq. 6, 10, 16-20): one
// implementation of the control law, used by the simulator (Controller::Step) and by the
// stability analysis (Controller::Linearise), so that a map validated by simulation is a
// map of the very law that was simulated.
//
// The controller knows only its calibration q̂ (two estimated views, geometry/stereo.h)
// and works in the estimate's normalised image coordinates. Each frame it receives the
// measured robot point y and the set point y* (both 4-vectors (y1x, y1y, y2x, y2y)):
//   r̂        the robot point triangulated with q̂ from y (eq. 16: the rows the reduction
//            keeps for drop-k, least squares for position and full), or the observer of
//            eq. (17) dr̂/dt = u - k3 Aᵀ(A r̂ - b) started there;
//   drop-k   u = -Ĵ₃⁻¹ (k1 e + k2 z),  Ĵ₃ = Π J_g(r̂; q̂), e = Π (y - y*), z = Σ T e;
//   full     u = -(ĴᵀĴ)⁻¹ Ĵᵀ (k1 e + k2 z), e = y - y* (the 4-row law, eq. 6);
//   position u = -(k1 e + k2 z), e = r̂(y) - r̂(y*) (eq. 18, least-squares points).
// Linearised at the set point (k1 = 1, k2 = 0): -∂u/∂r = S⁻¹T, with S the controller's
// matrix at r̂ (Ĵ₃, ĴᵀĴ or I) and T its image of the true Jacobian (Π J_g(r; q), ĴᵀJ_g
// or dr̂/dy · J_g). M = S⁻¹T is similar to J(r; q) J(r̂; q̂)⁻¹ (eq. 19-20).
// One rank tolerance (geometry::kRankTol) decides for both when S is singular.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <optional>

#include "vergence/control/point_status.h"
#include "vergence/control/reduction.h"
#include "vergence/geometry/stereo.h"

namespace vergence::control {

struct ControllerOptions {
  Reduction reduction = Reduction::kDrop4;
  double gain = 1.0;           // k1 (1/s)
  double integral_gain = 0.0;  // k2 (1/s²)
  bool observer = false;       // eq. (17) instead of triangulating every frame
  double observer_gain = 5.0;  // k3 (1/s)
};

// What the controller carries from one frame to the next.
struct ControllerState {
  Eigen::Vector3d z = Eigen::Vector3d::Zero();       // integral of e (drop-k, position)
  Eigen::Vector4d z_full = Eigen::Vector4d::Zero();  // integral of e (full)
  std::optional<Eigen::Vector3d> observer_r;         // the observer's robot point
  double observer_t = 0;                             // time of its last update
  Eigen::Vector3d last_u = Eigen::Vector3d::Zero();  // the last command issued
};

struct Command {
  bool valid = false;         // false: no command (the caller sends a stop)
  bool triangulated = false;  // r̂ and error are set (y could be triangulated)
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  Eigen::Vector3d r_hat = Eigen::Vector3d::Constant(NAN);
  Eigen::Vector4d error = Eigen::Vector4d::Constant(NAN);  // y - y* (normalised)
  // The error the law acts on, in the estimate's pixels: |Π(y - y*)| for drop-k, |y - y*|
  // for full, |y - y*| (normalised) × f̂x of camera 1 for position. NaN when not valid.
  double image_error_px = NAN;
};

// The controller's linearisation at a true robot point r: M = S⁻¹T ~ N / d.
struct Linearisation {
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();  // the controller's matrix at r̂
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();  // the true Jacobian through the law
  Eigen::Matrix3d N = Eigen::Matrix3d::Identity();  // adj(S) T (T for position)
  double d = 1.0;                                   // det S (1 for position)
  Eigen::Vector3d r_hat = Eigen::Vector3d::Zero();  // the controller's robot point
  Eigen::Matrix3d M() const { return N / d; }
  // W = T⁻¹ S ~ M⁻¹: its eigenvalues are 1/λ and it stays finite (→ 0) where r̂ runs
  // off to infinity, so min Re eig(W) is a margin that crosses zero continuously at
  // the stability boundary. NaN entries when T is singular.
  Eigen::Matrix3d W() const;
};

class Controller {
 public:
  // `estimate`: the controller's views (geometry::MakeViews(q̂)); `pixel_scale`: its focal
  // lengths (f̂x1, f̂y1, f̂x2, f̂y2), used only to report image errors in pixels.
  Controller(const geometry::StereoViews<double>& estimate, const ControllerOptions& options,
             const std::array<double, 4>& pixel_scale = {1, 1, 1, 1});

  // One frame at time t (s), period T (s): the command for measurement y and set point
  // y*. Updates the integral and the observer in `state` only when a command is issued
  // (the observer also when y triangulates).
  Command Step(const Eigen::Vector4d& y, const Eigen::Vector4d& y_star, double t, double period,
               ControllerState* state) const;

  // Linearisation at the true robot point r seen through `truth` (views normalised with
  // the controller's intrinsics, geometry::MakeViews(q, q̂)). False where M is undefined:
  // r not in front of both true views, or a rank-deficient solve; `status` (when given) says
  // which check decided (kOk exactly when it returns true).
  bool Linearise(const geometry::StereoViews<double>& truth, const Eigen::Vector3d& r,
                 Linearisation* out, PointStatus* status = nullptr) const;

  const ControllerOptions& options() const { return options_; }
  const geometry::StereoViews<double>& estimate() const { return estimate_; }

 private:
  // r̂ from y with the reduction's rows; false when rank deficient.
  bool TriangulateRobot(const Eigen::Vector4d& y, Eigen::Vector3d* r_hat) const;
  // S at r̂ and Ĵ = J_g(r̂; q̂) (drop-k and full); kEstimateInFocalPlane or
  // kSingularInteraction when it is not defined.
  PointStatus ControllerMatrix(const Eigen::Vector3d& r_hat, Eigen::Matrix3d* S,
                               Eigen::Matrix<double, 4, 3>* J_hat) const;

  geometry::StereoViews<double> estimate_;
  ControllerOptions options_;
  std::array<double, 4> pixel_scale_;
};

// The rows of a 4×3 matrix a drop reduction keeps (row `drop` deleted).
Eigen::Matrix3d KeepRows(const Eigen::Matrix<double, 4, 3>& m, int drop);

// |det S| above geometry::kRankTol times the product of S's row norms.
bool FullRank(const Eigen::Matrix3d& S);

}  // namespace vergence::control
