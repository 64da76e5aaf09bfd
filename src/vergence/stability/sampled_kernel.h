// Sampled-time stability of the loop with delay without eigenvalues, on plain scalars for
// the vectorised grid kernels (see discrete.h for the loop and the eigenvalue path).
//
// P control, e[n+1] = e[n] − T k M e[n−d]: with w = z^d (z − 1) and a = T k the
// characteristic polynomial is det(w I + a M) = w³ + a c1 w² + a² c2 w + a³ c3 (3×3 M:
// c1 = tr M, c2 = the sum of its principal 2×2 minors, c3 = det M) or w² + a c1 w + a² c2
// (2×2 M: c2 = det M), a real polynomial in z of degree dim (d + 1). The loop is stable iff
// every root lies strictly inside the unit circle, which the real Schur–Cohn recursion
// decides on the coefficients: for the monic p(z) = z^n + … + a_0, p is stable iff
// |a_0| < 1 and q(z) = (p(z) − a_0 zⁿ p(1/z)) / (z (1 − a_0²)), monic of degree n − 1, is
// (the reflection coefficients a_0 of the step-down recursion all lie in (−1, 1)).
// Points within rounding of |z| = 1 may be classified differently from the eigenvalue
// path (AnalyseEigenvalues, which compares max |z|² < 1 on computed roots).
// PI control is not covered: use AnalyseEigenvalues.
#pragma once

#include <cstdint>

#include "vergence/stability/discrete.h"

namespace vergence::stability {

// Adds det(w I + a M) − w^dim, w = z^d (z − 1), to the n = dim (d + 1) low-order
// coefficients p of the monic loop polynomial (p zeroed by the caller; z^n is implicit), with
// A = a c1, B = a² c2, C = a³ c3 (dim 3; C unused for dim 2). A template for the kernel's
// doubles and the certified maps' affine forms (certify.cc); each coefficient gets the same
// operations in the same order in both.
template <class S>
inline void AddLoopPolynomial(int dim, int d, const S& A, const S& B, const S& C, S* p) {
  if (dim == 3) {  // (z−1)³ z^3d + A (z−1)² z^2d + B (z−1) z^d + C
    p[0] += C;
    p[d] -= B;
    p[d + 1] += B;
    p[2 * d] += A;
    p[2 * d + 1] -= S(2.0) * A;
    p[2 * d + 2] += A;
    p[3 * d] -= S(1.0);
    p[3 * d + 1] += S(3.0);
    p[3 * d + 2] -= S(3.0);
  } else {  // (z−1)² z^2d + A (z−1) z^d + B
    p[0] += B;
    p[d] -= A;
    p[d + 1] += A;
    p[2 * d] += S(1.0);
    p[2 * d + 1] -= S(2.0);
  }
}

// Whether the coefficient test below decides this loop: P control with a whole-sample delay
// and an ideal robot (integral_gain = 0, delay_fraction = 0, robot.Ideal()). Other loops are
// classified on the eigenvalues.
inline bool CoefficientTestCovers(const SampledOptions& o) {
  return o.integral_gain == 0 && o.delay_fraction == 0 && o.robot.Ideal();
}

// Every root of the monic real polynomial z^n + a[n-1] z^(n-1) + … + a[0] strictly inside
// the unit circle (a: n low-order coefficients; n >= 0).
bool SchurStableMonic(const double* a_low_first, int n);

// The sampled loop with delay `delay` and a = T k for M with invariants (c1, c2, c3)
// (3×3; c3 ignored and c2 = det M for dim = 2): stable iff every root of
// det(z^d (z − 1) I + a M) lies strictly inside the unit circle.
bool SampledStableInvariants(int dim, double c1, double c2, double c3, double a, int delay);

// Row form for the scaled matrices M = N / den: tr, c2, det are tr N, the principal minors'
// sum and det N (dim = 3; for dim = 2 det is ignored and c2 = det N). Writes out[k] (0/1)
// for every k < count, valid or not (the caller masks invalid points).
void SampledStableScaledRow(int dim, const double* tr, const double* c2, const double* det,
                            const double* den, int count, double a, int delay, uint8_t* out);

}  // namespace vergence::stability
