// The closed-loop matrix M(r, q, q̂) = J(r; q) · J(r̂; q̂)⁻¹ (eq. 19-20).
//
// The true rig q produces the measurement y = g(r; q); the controller triangulates
// r̂ = Π-triangulation of y with its calibration q̂ and inverts its own Jacobian there.
// The returned scaled form N, d has M ~ N / d (similar matrices, same spectrum):
//   drop-k    N = adj(Ĵ₃) J₃, d = det Ĵ₃ (Ĵ₃ = Π J_g(r̂; q̂), J₃ = Π J_g(r; q)),
//             r̂ from the square solve without row k;
//   position  N = dr̂/dy(y; q̂) · J_g(r; q), d = 1 (the controller's Jacobian of the
//             triangulated point is the identity);
//   full      N = adj(ĴᵀĴ) ĴᵀJ, d = det(ĴᵀĴ) (the 3×3 form of the 4-row law), r̂ least
//             squares.
// Validity: r in front of both true cameras (it is seen) and every solve of full rank.
// The estimate r̂ may lie behind an estimated camera: outside the paper's circle the
// estimated lines of sight meet behind the cameras, M is still defined there and its
// eigenvalues (negative real parts) are what make those points unstable.
#pragma once

#include <Eigen/Core>

#include "vergence/control/reduction.h"
#include "vergence/geometry/stereo.h"

namespace vergence::stability {

struct ClosedLoop {
  Eigen::Matrix3d N;
  double d = 1.0;
  Eigen::Vector3d r_hat;
  // M ~ S⁻¹ T with S the controller's matrix and T the true one: drop-k S = Ĵ₃,
  // T = J₃; full S = ĴᵀĴ, T = ĴᵀJ; position S = I, T = dr̂/dy · J_g.
  Eigen::Matrix3d S, T;
  Eigen::Matrix3d M() const { return N / d; }
  // W = T⁻¹ S ~ M⁻¹: its eigenvalues are 1/λ and it stays finite (→ 0) where r̂ runs
  // off to infinity, so min Re eig(W) is a margin that crosses zero continuously at
  // the stability boundary. NaN entries when T is singular.
  Eigen::Matrix3d W() const;
};

// Returns false when M is undefined at r (see validity above).
bool ComputeClosedLoop(const geometry::StereoViews<double>& truth,
                       const geometry::StereoViews<double>& estimate, control::Projection proj,
                       const Eigen::Vector3d& r, ClosedLoop* out);

}  // namespace vergence::stability
