// The closed-loop matrix M(r, q, q̂) = J(r; q) · J(r̂; q̂)⁻¹ (eq. 19-20), taken from the
// controller's own linearisation (control/controller.h), so the analysis is of the same
// law the simulator runs.
//
// The true rig q produces the measurement y = g(r; q); the controller triangulates
// r̂ from y with its calibration q̂ and inverts its own Jacobian there. The scaled form
// N, d has M ~ N / d (similar matrices, same spectrum):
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

#include "vergence/control/controller.h"
#include "vergence/control/reduction.h"
#include "vergence/geometry/stereo.h"

namespace vergence::stability {

// M ~ S⁻¹ T with S the controller's matrix and T the true one: drop-k S = Ĵ₃,
// T = J₃; full S = ĴᵀĴ, T = ĴᵀJ; position S = I, T = dr̂/dy · J_g.
using ClosedLoop = control::Linearisation;

using control::PointStatus;

// Returns false when M is undefined at r (see validity above); `status` (when given) says why
// (kOk when defined). The same as control::Controller(estimate, {reduction}).Linearise(truth,
// r, out, status).
bool ComputeClosedLoop(const geometry::StereoViews<double>& truth,
                       const geometry::StereoViews<double>& estimate, control::Reduction reduction,
                       const Eigen::Vector3d& r, ClosedLoop* out, PointStatus* status = nullptr);

// The invariants of M = N / d in the scaled form that sampled_kernel.h takes: out[0] = tr N,
// out[1] = the sum of N's principal 2 × 2 minors, out[2] = det N, out[3] = d.
void ScaledInvariants(const ClosedLoop& loop, double out[4]);

}  // namespace vergence::stability
