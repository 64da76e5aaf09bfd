// Closed-form continuous-time stability tests on plain scalars (no Eigen), for the
// vectorised grid kernels. See criteria.h for the math.
#pragma once

namespace vergence::stability {

// All eigenvalues of N/d have positive real part, N 2×2 (row-major n00 n01 n10 n11).
inline bool StableScaled2(double n00, double n01, double n10, double n11, double d) {
  const double tr = n00 + n11;
  const double det = n00 * n11 - n01 * n10;
  return (tr * d > 0) & (det > 0);
}

// All eigenvalues of N/d have positive real part, N 3×3 given by tr N, the sum of its
// principal 2×2 minors c2 and det N (Routh–Hurwitz).
inline bool StableScaled3Coefficients(double tr, double c2, double det, double d) {
  return (tr * d > 0) & (det * d > 0) & ((tr * c2 - det) * d > 0);
}

}  // namespace vergence::stability
