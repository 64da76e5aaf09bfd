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

// Stability of the points (x0 + k dx, y, z), k < count, for the reduction that drops
// row `drop` (0..3): writes valid[k] and stable[k] (0/1), and the invariants of M when
// `invariants` is not null.
void RigDropRowKernel(const KernelViews& truth, const KernelViews& estimate, int drop, double x0,
                      double dx, int count, double y, double z, uint8_t* valid, uint8_t* stable,
                      const KernelInvariants* invariants = nullptr);

}  // namespace vergence::stability
