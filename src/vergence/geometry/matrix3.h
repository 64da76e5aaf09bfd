// 3 × 3 matrix formulas written once for every scalar and storage that uses them: Eigen
// matrices (m(i, j)) and plain arrays or row pointers (m[i][j]) of double, and the interval
// types of stability/interval.h (Interval, Affine<N>, Taylor2<N>). Plain inline templates with
// no branch on the values and no Eigen include, so that the vectorised grid kernels
// (stability/rig_kernel.cc) keep their loops vectorised, and each formula keeps one order of
// operations: the kernels' bits and the interval code's outward rounding are those of the
// code written out by hand.
#pragma once

#include <type_traits>
#include <utility>

namespace vergence::geometry {

// Entry (i, j) of a matrix: m(i, j) where that is a call (an Eigen matrix), else m[i][j] (a
// plain array, or a pointer to its rows).
template <class M>
constexpr decltype(auto) Entry(M&& m, int i, int j) {
  if constexpr (requires { m(i, j); }) {
    return m(i, j);
  } else {
    return m[i][j];
  }
}

// The scalar type of a matrix M (double, Interval, Affine<N>, ...).
template <class M>
using EntryType = std::remove_cvref_t<decltype(Entry(std::declval<M&>(), 0, 0))>;

// Writes the adjugate of m into g (adj m = det m · m⁻¹; g must not alias m) and returns det m
// expanded along row 0 with it: m00 g00 + m01 g10 + m02 g20.
template <class M, class G>
inline EntryType<const M> Adjugate3(const M& m, G&& g) {
  auto a = [&m](int i, int j) -> decltype(auto) { return Entry(m, i, j); };
  Entry(g, 0, 0) = a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1);
  Entry(g, 0, 1) = a(0, 2) * a(2, 1) - a(0, 1) * a(2, 2);
  Entry(g, 0, 2) = a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1);
  Entry(g, 1, 0) = a(1, 2) * a(2, 0) - a(1, 0) * a(2, 2);
  Entry(g, 1, 1) = a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0);
  Entry(g, 1, 2) = a(0, 2) * a(1, 0) - a(0, 0) * a(1, 2);
  Entry(g, 2, 0) = a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0);
  Entry(g, 2, 1) = a(0, 1) * a(2, 0) - a(0, 0) * a(2, 1);
  Entry(g, 2, 2) = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
  return a(0, 0) * Entry(g, 0, 0) + a(0, 1) * Entry(g, 1, 0) + a(0, 2) * Entry(g, 2, 0);
}

// The invariants of m, the coefficients of its characteristic polynomial
// det(s I + m) = s³ + tr s² + c2 s + det: the trace (summed left to right), the sum of the
// principal 2 × 2 minors (01, 02, 12, summed left to right) and the determinant (expanded along
// row 0 in the order of Eigen's 3 × 3 determinant, so that it has Eigen's bits).
template <class M>
inline EntryType<const M> Trace3(const M& m) {
  return Entry(m, 0, 0) + Entry(m, 1, 1) + Entry(m, 2, 2);
}

template <class M>
inline EntryType<const M> PrincipalMinorSum3(const M& m) {
  auto a = [&m](int i, int j) -> decltype(auto) { return Entry(m, i, j); };
  return a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0) + a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0) +
         a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1);
}

template <class M>
inline EntryType<const M> Determinant3(const M& m) {
  auto a = [&m](int i, int j) -> decltype(auto) { return Entry(m, i, j); };
  return a(0, 0) * (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1)) -
         a(0, 1) * (a(1, 0) * a(2, 2) - a(1, 2) * a(2, 0)) +
         a(0, 2) * (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0));
}

template <class S>
struct Invariants3 {
  S tr, c2, det;
};

template <class M>
inline Invariants3<EntryType<const M>> CharacteristicInvariants3(const M& m) {
  return {Trace3(m), PrincipalMinorSum3(m), Determinant3(m)};
}

}  // namespace vergence::geometry
