// The paper's planar problem (section 4): two cameras in the x–z plane.
//
// Camera i sits at (∓L/2, 0) (camera 1 at x = -L/2), its optical axis along +z when
// unrotated. A rotation θ > 0 turns the optical axis toward +x:
//     z_i = (sin θ_i, cos θ_i),  x_i = (cos θ_i, -sin θ_i),
// and its 1-D image coordinate is y_i = x_i·(r - c_i) / z_i·(r - c_i). The true
// calibration q = (L, θ1, θ2) makes the measurement; the controller triangulates with
// q̂ = (L̂, θ̂1, θ̂2) and inverts its own 2×2 Jacobian: M = J(r; q) J(r̂; q̂)⁻¹.
// An inward rotation by α is θ = (+α, -α). Angles here are radians.
//
// Analytic bounds, scaled to baseline L (the paper uses L = 2, eq. 21):
//   inward  (α > 0): stable inside (r_z - (L/2) cot 2α)² + r_x² = (L/2)² csc² 2α;
//   outward (α < 0): stable above both lines r_z = tan(-α)(r_x + L/2) and
//                    r_z = tan(α)(r_x - L/2).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "vergence/control/point_status.h"

namespace vergence::stability {

struct PlanarCalibration {
  double baseline = 2.0;  // L, camera centres at x = -L/2 and +L/2
  double theta1 = 0.0;    // radians
  double theta2 = 0.0;
};

struct PlanarProblem {
  PlanarCalibration truth;     // q
  PlanarCalibration estimate;  // q̂
};

// Precomputed camera frames of a planar problem for the kernel.
struct PlanarFrames {
  // per camera: centre x, axis x_i = (ax, az), optical axis z_i = (bx, bz)
  double cx[2], ax[2], az[2], bx[2], bz[2];
};
PlanarFrames MakePlanarFrames(const PlanarCalibration& cal);

// Scaled closed-loop matrix at (x, z): M ~ N / d. Returns validity; `status` (when given)
// the first check that failed (kOk when valid; the rig's vocabulary, control/point_status.h).
bool PlanarClosedLoop(const PlanarFrames& truth, const PlanarFrames& est, double x, double z,
                      double n[4], double* d, control::PointStatus* status = nullptr);

// The true Jacobian J(r; q) and the controller's Ĵ(r̂; q̂) (row-major 2×2) at (x, z):
// M = J Ĵ⁻¹. Returns validity.
bool PlanarJacobians(const PlanarFrames& truth, const PlanarFrames& est, double x, double z,
                     double J[4], double J_hat[4]);

// Where a planar row kernel writes, count entries each: reason[k] (a control::PointStatus),
// valid[k] (reason == kOk) and stable[k] (0/1) always; when not null, visible[k] (in front of
// both true cameras: reason != kBehindCamera) and the invariants of the scaled closed loop
// M = N / den at every point (valid or not; the caller masks): tr[k] = tr N, det[k] = det N,
// den[k] (the sampled coefficient test, sampled_kernel.h; all three or none).
struct PlanarRowOutputs {
  uint8_t* reason;
  uint8_t* valid;
  uint8_t* stable;
  uint8_t* visible = nullptr;
  double* tr = nullptr;
  double* det = nullptr;
  double* den = nullptr;
};

// Stability of a whole row of points at fixed z, x_k = x0 + k dx (k < count), every output
// in one pass. The hot kernel: branch-free, vectorised.
void PlanarRowKernel(const PlanarFrames& truth, const PlanarFrames& est, double x0, double dx,
                     int count, double z, const PlanarRowOutputs& out);
// The same with reason, valid and stable only.
void PlanarRowKernel(const PlanarFrames& truth, const PlanarFrames& est, double x0, double dx,
                     int count, double z, uint8_t* reason, uint8_t* valid, uint8_t* stable);

// The analytic region for symmetric rotation α (radians, > 0 inward, < 0 outward,
// non-zero) with baseline L.
bool AnalyticStable(double baseline, double alpha, double x, double z);

// Euclidean distance from (x, z) to the analytic boundary.
double DistanceToAnalyticBoundary(double baseline, double alpha, double x, double z);

// The analytic boundary as polylines (for figures) inside the box.
std::vector<std::vector<std::array<double, 2>>> AnalyticBoundary(double baseline, double alpha,
                                                                 double x_min, double x_max,
                                                                 double z_min, double z_max);

}  // namespace vergence::stability
