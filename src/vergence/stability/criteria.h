// Continuous-time stability of ė = -M e: every eigenvalue of M has a positive real part.
//
// The closed-loop matrix is carried in scaled form M = N / d (d ≠ 0), which avoids a
// division in the hot loop: for M = Ĵ⁻¹J (similar to J Ĵ⁻¹), N = adj(Ĵ) J, d = det Ĵ.
// With det(sI + M) = s³ + a2 s² + a1 s + a0, a2 = tr M, a1 = Σ principal 2×2 minors,
// a0 = det M, Routh–Hurwitz says Re λ > 0 for all λ iff a2 > 0, a0 > 0, a2 a1 > a0.
// In terms of N: a2 = tr N / d, a1 = c2(N) / d², a0 = det N / d³, so the signs follow
// from tr N · d, det N · d and (tr N · c2(N) - det N) · d. For 2×2: tr M > 0 and
// det M > 0, i.e. tr N · d > 0 and det N > 0.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <complex>

#include "vergence/geometry/matrix3.h"
#include "vergence/stability/hurwitz.h"

namespace vergence::stability {

// All eigenvalues of N/d have positive real part (3×3, Routh–Hurwitz).
inline bool StableScaled3(const Eigen::Matrix3d& n, double d) {
  const geometry::Invariants3<double> c = geometry::CharacteristicInvariants3(n);
  return StableScaled3Coefficients(c.tr, c.c2, c.det, d);
}

// Eigenvalues of a 2×2 or 3×3 matrix, sorted by real part (then imaginary part).
std::array<std::complex<double>, 2> Eigenvalues2(const Eigen::Matrix2d& m);
std::array<std::complex<double>, 3> Eigenvalues3(const Eigen::Matrix3d& m);

}  // namespace vergence::stability
