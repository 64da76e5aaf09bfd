// The calibration's least-squares problem solved without a Ceres problem, for logs too large to
// hold one (docs/method.md, "Calibration"). Every unknown is per camera (pose, intrinsics,
// distortion) or shared (the tool points, the board's pose on the tool): the robot's poses are
// known, so the normal equations have the size of the free parameters (a few dozen) whatever
// the log's length. Each solver iteration is one pass over the observations that accumulates
//   H = Σ w_k J_kᵀ J_k,   g = Σ w_k J_kᵀ r_k,   cost = ½ Σ ρ(|r_k|²)
// in fixed chunks (in parallel; partial sums added in chunk order, so the result does not
// depend on the thread count), with w_k = ρ'(|r_k|²) of the robust loss (iteratively
// reweighted least squares: the stationary points are those of Ceres' robust cost) and the
// Levenberg-Marquardt step of Ceres' trust-region strategy on the small system. Nothing is
// stored per observation. The covariance is H⁻¹ at the final plain least-squares solution.
//
// J_k is in the tangent spaces Ceres uses (reprojection_error.h): with P = R (r − c) the point
// in the camera, r = x + Q p the tracked point, res = π(P; k, d) − observed,
//   ∂res/∂δ = −∂π/∂P [P]×    (δ: RotationManifold's rotation vector about the camera axes)
//   ∂res/∂c = −∂π/∂P R,      ∂res/∂p = ∂π/∂P R Q,
//   board: p = R_b X + t_b,  ∂res/∂δ_b = −∂π/∂P R Q [R_b X]×,  ∂res/∂t_b = ∂π/∂P R Q,
// and ∂π/∂(P, k, d) by automatic differentiation of the one projection (ProjectToPixel's
// arithmetic from P on). Internal to the calibration library.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/problem.h"

namespace vergence::calibration::internal {

// The free tangent columns of a State, in the covariance order (FreeBlocks).
struct TangentLayout {
  std::vector<int> camera_offset;  // per camera: its first column (rx), then c, k, free d
  std::vector<int> camera_size;    // 6 + 4 (free_k) + the free distortion terms
  std::vector<int> tool_offset;    // per tracked point: its 3 columns, -1 when constant
  int board_offset = -1;           // the board's rotation (3) then translation (3)
  int size = 0;
};
TangentLayout LayoutOf(const State& s, bool has_orientations);

struct NormalEquations {
  Eigen::MatrixXd H;  // Σ w JᵀJ (tangent space, SI units)
  Eigen::VectorXd g;  // Σ w Jᵀr
  double cost = 0;    // ½ Σ ρ(|r|²), Ceres' cost
  bool finite = true;
};

// One pass over the observations marked in `use` at `s` (with_jacobian false: the cost only).
NormalEquations Accumulate(const CalibrationData& data, const State& s, const TangentLayout& layout,
                           const std::vector<uint8_t>& use, const ceres::LossFunction* loss,
                           bool with_jacobian, int threads);

// s ⊞ step: the rotation manifold for the rotations, plain addition elsewhere.
void ApplyStep(const Eigen::VectorXd& step, const TangentLayout& layout, State* s);

struct StreamingStage {
  int iterations = 0;  // accepted and rejected steps, as Ceres counts them
  bool converged = false;
  std::string termination;  // "CONVERGENCE" or "NO_CONVERGENCE"
  double seconds = 0;
  double cost = 0;
  // With Loss::kNone: Σ JᵀJ over `use` at the final point (the covariance's information);
  // empty after a robust stage.
  Eigen::MatrixXd information;
};

// Minimises the stage's cost over the observations in `use` from `s` with Ceres' tolerances
// (SolverOptions: function 1e-12, gradient 1e-12, parameter 1e-10; the final plain stage,
// Loss::kNone, kFinalFunctionTolerance and kFinalParameterTolerance). `on_iteration` runs after
// each iteration (the progress line).
StreamingStage SolveStreaming(const CalibrationData& data, State* s,
                              const std::vector<uint8_t>& use, Loss loss, double scale,
                              int max_iterations, int threads,
                              const std::function<void()>& on_iteration);

// (information)⁻¹ when its reciprocal condition number is above Ceres' covariance threshold
// (1e-14); false otherwise.
bool CovarianceOfInformation(const Eigen::MatrixXd& information, Eigen::MatrixXd* covariance);

}  // namespace vergence::calibration::internal
