// The grid kernel of the stereo-rig map for the drop-row reductions: plain scalars,
// no branches, vectorised along a row of x (see closed_loop.h for the math; this is
// the same computation specialised for speed and tested against it).
#pragma once

#include <cstdint>

namespace vergence::stability {

// One view as the kernel sees it: projection rows P (row-major a, b, z) and centre c.
struct KernelView {
  double P[9];
  double c[3];
};

struct KernelViews {
  KernelView v[2];
};

// Per-point outputs of the scaled matrix M = N / d: tr N, the sum of its principal 2×2
// minors, det N and d (count entries each; the sampled kernel's input).
struct KernelInvariants {
  double* tr;
  double* c2;
  double* det;
  double* d;
};

// A camera for the visibility test, as geometry::IsVisible sees it: R (row-major), c, K
// (row-major), the eight OpenCV distortion coefficients, and the window of pixels that count
// as seen, [u_lo, u_hi] x [v_lo, v_hi] (the image less the margin; ±infinity when the image
// size is unknown, leaving "in front of the camera").
struct VisibilityCamera {
  double R[9];
  double c[3];
  double K[9];
  double distortion[8];
  double u_lo, u_hi, v_lo, v_hi;
};

// visible[k] = 1 when (x0 + k dx, y, z) is strictly in front of both cameras and its pixel
// (distortion, then K) lies in each camera's window; the same test as geometry::IsVisible with
// a margin, vectorised.
void VisibleRowKernel(const VisibilityCamera cameras[2], double x0, double dx, int count, double y,
                      double z, uint8_t* visible);

// Where a rig row kernel writes, count entries each: reason[k] (a control::PointStatus: the
// first of the checks of control::Controller::Linearise that fails, 0 = kOk), valid[k]
// (reason == kOk) and stable[k] (0/1) always; visible[k] (VisibleRowKernel's test with
// `cameras`, the two true cameras) when visible is not null, and the invariants of M when
// `invariants` is not null.
struct RigRowOutputs {
  uint8_t* reason;
  uint8_t* valid;
  uint8_t* stable;
  uint8_t* visible = nullptr;
  const VisibilityCamera* cameras = nullptr;  // two, with visible
  const KernelInvariants* invariants = nullptr;
};

// Stability of the points (x0 + k dx, y, z), k < count, for the reduction that drops
// row `drop` (0..3), every output in one vectorised pass.
void RigDropRowKernel(const KernelViews& truth, const KernelViews& estimate, int drop, double x0,
                      double dx, int count, double y, double z, const RigRowOutputs& out);

}  // namespace vergence::stability
