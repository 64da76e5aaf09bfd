// Outward-rounded interval arithmetic for the certified maps and margins (certify.h).
//
// An Interval [lo, hi] stands for every real number between its bounds. Each operation
// computes its bounds in the default round-to-nearest mode and then moves the lower bound
// one unit in the last place down and the upper bound one up (NextDown / NextUp, on the bit
// pattern). IEEE 754 makes +, −, ×, ÷ and sqrt correctly rounded, so the exact result lies
// within half an ulp of the computed one and the widened interval contains it: the
// enclosure holds without changing the FPU's rounding mode (which compilers may reorder
// around) and under FMA contraction (a fused result is only more accurate). sin and cos of
// glibc are not correctly rounded (errors below 1 ulp); they are enclosed from the
// midpoint value by the mean value theorem (|sin'| ≤ 1) plus an absolute 4 · 2⁻⁵³.
//
// Anything that cannot be bounded gives the whole line [−∞, +∞] (Entire): a division by
// an interval that contains 0, an overflow to NaN (0 · ∞, ∞ − ∞), a NaN input. Such an
// interval proves no sign (Positive() and Negative() are false), so a proof that needs it
// fails instead of being wrong.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace vergence::stability {

// The smallest double above v (v = +∞ and NaN unchanged; NextUp(±0) = denorm_min). Without
// a branch on the sign (the bounds' signs vary from box to box, so one mispredicted often):
// v + 0 turns −0 into +0, and on the bit pattern as a signed integer b, the next double up is
// b + 1 for b >= 0 (+0 .. +max) and b − 1 for b < 0 (−∞ .. −denorm_min; −denorm_min − 1 is −0).
inline double NextUp(double v) {
  const int64_t b = std::bit_cast<int64_t>(v + 0.0);
  const double up = std::bit_cast<double>(b + ((b >> 63) | 1));
  return v < std::numeric_limits<double>::infinity() ? up : v;
}

// The largest double below v (v = −∞ and NaN unchanged; NextDown(±0) = −denorm_min).
inline double NextDown(double v) { return -NextUp(-v); }

struct Interval {
  double lo = 0, hi = 0;

  constexpr Interval() = default;
  // The point v (exact: v is a double).
  constexpr Interval(double v) : lo(v), hi(v) {}  // NOLINT: doubles convert implicitly
  constexpr Interval(double l, double h) : lo(l), hi(h) {}

  static Interval Entire() {
    return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
  // Bounds from round-to-nearest values, widened one ulp each way; NaN gives Entire.
  static Interval Rounded(double l, double h) {
    if (std::isnan(l) || std::isnan(h)) return Entire();
    return {NextDown(l), NextUp(h)};
  }

  bool Positive() const { return lo > 0; }  // every member > 0
  bool Negative() const { return hi < 0; }  // every member < 0
  bool ContainsZero() const { return !(lo > 0) && !(hi < 0); }
  bool IsEntire() const { return std::isinf(lo) && std::isinf(hi); }
  double Width() const { return hi - lo; }
  double Mid() const { return 0.5 * lo + 0.5 * hi; }
};

inline Interval operator-(const Interval& a) { return {-a.hi, -a.lo}; }

inline Interval operator+(const Interval& a, const Interval& b) {
  return Interval::Rounded(a.lo + b.lo, a.hi + b.hi);
}

inline Interval operator-(const Interval& a, const Interval& b) {
  return Interval::Rounded(a.lo - b.hi, a.hi - b.lo);
}

inline Interval operator*(const Interval& a, const Interval& b) {
  const double p0 = a.lo * b.lo, p1 = a.lo * b.hi, p2 = a.hi * b.lo, p3 = a.hi * b.hi;
  if (std::isnan(p0) || std::isnan(p1) || std::isnan(p2) || std::isnan(p3)) {
    return Interval::Entire();
  }
  return Interval::Rounded(std::min({p0, p1, p2, p3}), std::max({p0, p1, p2, p3}));
}

// Entire when b contains 0 (the quotient is unbounded or undefined).
inline Interval operator/(const Interval& a, const Interval& b) {
  if (b.ContainsZero()) return Interval::Entire();
  const double q0 = a.lo / b.lo, q1 = a.lo / b.hi, q2 = a.hi / b.lo, q3 = a.hi / b.hi;
  if (std::isnan(q0) || std::isnan(q1) || std::isnan(q2) || std::isnan(q3)) {
    return Interval::Entire();
  }
  return Interval::Rounded(std::min({q0, q1, q2, q3}), std::max({q0, q1, q2, q3}));
}

inline Interval& operator+=(Interval& a, const Interval& b) { return a = a + b; }
inline Interval& operator-=(Interval& a, const Interval& b) { return a = a - b; }
inline Interval& operator*=(Interval& a, const Interval& b) { return a = a * b; }

// a², tighter than a · a when a contains 0 (never negative).
inline Interval Sqr(const Interval& a) {
  const double l = std::abs(a.lo), h = std::abs(a.hi);
  if (std::isnan(l) || std::isnan(h)) return Interval::Entire();
  const double big = std::max(l, h) * std::max(l, h);
  if (a.lo <= 0 && a.hi >= 0) return {0.0, NextUp(big)};
  const double small = std::min(l, h) * std::min(l, h);
  return {std::max(0.0, NextDown(small)), NextUp(big)};
}

// √a over the non-negative part of a (Entire when a has none or is NaN).
inline Interval Sqrt(const Interval& a) {
  if (!(a.hi >= 0)) return Interval::Entire();
  return {std::max(0.0, NextDown(std::sqrt(std::max(a.lo, 0.0)))), NextUp(std::sqrt(a.hi))};
}

// The hull of two intervals.
inline Interval Hull(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}

namespace internal {
// glibc's sin/cos are within 1 ulp (≤ 2⁻⁵³ for values in [−1, 1]); four times that.
inline constexpr double kTrigAbsError = 4.0 / 9007199254740992.0;
// sin or cos of [m − r, m + r] ⊂ f(m) ± (r + error), clipped to [−1, 1].
inline Interval EncloseLipschitz(double f_mid, double radius) {
  const double r = NextUp(radius + kTrigAbsError);
  return {std::max(-1.0, NextDown(f_mid - r)), std::min(1.0, NextUp(f_mid + r))};
}
// A midpoint m of a and an upper bound of the distance from m to either end.
inline void MidRadius(const Interval& a, double* m, double* r) {
  *m = a.Mid();
  *r = NextUp(NextUp(std::max(*m - a.lo, a.hi - *m)));
}
// A form (Affine, Taylor2) for a constant known only to lie in `range`: all of it is err.
template <class F>
inline F ConstantIn(const Interval& range) {
  F a;
  MidRadius(range, &a.c, &a.err);
  return a;
}
}  // namespace internal

inline Interval Sin(const Interval& a) {
  if (!std::isfinite(a.lo) || !std::isfinite(a.hi)) return {-1.0, 1.0};
  double m, r;
  internal::MidRadius(a, &m, &r);
  return internal::EncloseLipschitz(std::sin(m), r);
}

inline Interval Cos(const Interval& a) {
  if (!std::isfinite(a.lo) || !std::isfinite(a.hi)) return {-1.0, 1.0};
  double m, r;
  internal::MidRadius(a, &m, &r);
  return internal::EncloseLipschitz(std::cos(m), r);
}

// First-order affine forms (affine arithmetic) over N noise symbols t_k ∈ [−1, 1]:
//     v ∈ c + Σ_k g_k t_k + [−err, err].
// A box's coordinates are the symbols (Affine::Symbol), so linear dependencies between the
// intermediate quantities of a long polynomial are tracked exactly and only the nonlinear
// remainder (second order in the box's width) and the rounding go into err; plain interval
// evaluation of the same polynomial overestimates by a factor that grows with its depth.
// Rounding: every computed coefficient is within a relative 2⁻⁵¹ (four unit roundoffs, which
// covers up to three roundings) of the exact one; those amounts, and the sums that make err,
// are bounded upward (a relative 2⁻⁴⁸ on each sum of at most 16 non-negative terms, plus
// 2⁻¹⁰⁶⁰ for underflow), so ToInterval encloses every value the exact form takes. A NaN or
// infinity anywhere gives Entire.
template <int N>
struct Affine {
  double c = 0;
  double g[N] = {};
  double err = 0;

  constexpr Affine() = default;
  constexpr Affine(double v) : c(v) {}  // NOLINT: an exact constant

  // The interval [lo, hi] as symbol k: c + g_k t_k covers it.
  static Affine Symbol(const Interval& range, int k) {
    Affine a;
    internal::MidRadius(range, &a.c, &a.g[k]);
    return a;
  }
  // A constant known only to lie in `range` (no symbol: all of it is err).
  static Affine FromInterval(const Interval& range) { return internal::ConstantIn<Affine>(range); }
};

template <int N>
struct Taylor2;

namespace internal {
// The form types (Affine, Taylor2), for the operations they share below.
template <class F>
struct IsForm : std::false_type {};
template <int N>
struct IsForm<Affine<N>> : std::true_type {};
template <int N>
struct IsForm<Taylor2<N>> : std::true_type {};
template <class F>
using IfForm = std::enable_if_t<IsForm<F>::value, int>;
}  // namespace internal

template <class F, internal::IfForm<F> = 0>
inline F operator-(const F& a, const F& b);
template <class F, internal::IfForm<F> = 0>
inline F& operator+=(F& a, const F& b) {
  return a = a + b;
}
template <class F, internal::IfForm<F> = 0>
inline F& operator-=(F& a, const F& b) {
  return a = a - b;
}
template <class F, internal::IfForm<F> = 0>
inline F Sqr(const F& a) {
  return a * a;
}

namespace internal {
inline constexpr double kAffineRel = 0x1p-51;    // per computed coefficient
inline constexpr double kSumUp = 1 + 0x1p-48;    // an RN sum of <= 16 non-negative terms
inline constexpr double kUnderflow = 0x1p-1060;  // absolute, per operation
inline double UpSum(double s) { return s * kSumUp + kUnderflow; }
}  // namespace internal

template <int N>
inline Interval ToInterval(const Affine<N>& a) {
  double r = a.err;
  for (int k = 0; k < N; ++k) r += std::abs(a.g[k]);
  r = internal::UpSum(r);
  if (!std::isfinite(a.c) || !std::isfinite(r)) return Interval::Entire();
  return {NextDown(a.c - r), NextUp(a.c + r)};
}

template <int N>
inline Affine<N> operator-(const Affine<N>& a) {
  Affine<N> o = a;
  o.c = -a.c;
  for (int k = 0; k < N; ++k) o.g[k] = -a.g[k];
  return o;
}

template <int N>
inline Affine<N> operator*(const Affine<N>& a, const Affine<N>& b) {
  Affine<N> o;
  o.c = a.c * b.c;
  double rounding = std::abs(o.c), ra = a.err, rb = b.err;
  for (int k = 0; k < N; ++k) {
    const double x = a.c * b.g[k], y = b.c * a.g[k];
    o.g[k] = x + y;
    rounding += std::abs(x) + std::abs(y);
    ra += std::abs(a.g[k]);
    rb += std::abs(b.g[k]);
  }
  // |a.c| b.err + |b.c| a.err + (Σ|a.g| + a.err)(Σ|b.g| + b.err): the terms beyond the
  // linear part, each product rounded up.
  const double e = NextUp(std::abs(a.c) * b.err) + NextUp(std::abs(b.c) * a.err) +
                   NextUp(internal::UpSum(ra) * internal::UpSum(rb));
  o.err = internal::UpSum(e + internal::kAffineRel * rounding);
  return o;
}

// 1 / a, linearised at a's centre: 1/(c + d) = 1/c − d/c² + d²/(c² (c + d)) with |d| <= r,
// the remainder bounded by r² / (c² (|c| − r)). Entire (err = ∞) when a may be 0.
template <int N>
inline Affine<N> Reciprocal(const Affine<N>& a) {
  Affine<N> o;
  double r = a.err;
  for (int k = 0; k < N; ++k) r += std::abs(a.g[k]);
  r = internal::UpSum(r);
  const double gap = NextDown(std::abs(a.c) - r);
  if (!(gap > 0) || !std::isfinite(a.c)) {
    o.err = std::numeric_limits<double>::infinity();
    return o;
  }
  constexpr double kRel = 0x1p-50;  // 1/c, its square and the product: a few roundings
  const double inv = 1.0 / a.c, inv2 = NextUp(inv * inv * (1 + 0x1p-48));
  o.c = inv;
  double rounding = std::abs(inv);
  for (int k = 0; k < N; ++k) {
    o.g[k] = -a.g[k] * inv * inv;
    rounding += std::abs(o.g[k]);
  }
  const double remainder = NextUp(NextUp(NextUp(r * r) * inv2) / gap);
  o.err = internal::UpSum(NextUp(a.err * inv2) + remainder + kRel * rounding);
  return o;
}

namespace internal {
// a / b as q + (a − q b) / b with q the centres' quotient (an identity for any q), for a form
// type F (Affine, Taylor2) with F(double), +, −, × and Reciprocal.
template <class F>
inline F CentredQuotient(const F& a, const F& b) {
  const double q = a.c / b.c;
  if (!std::isfinite(q)) return Reciprocal(F(0.0));  // err = ∞
  return F(q) + (a - F(q) * b) * Reciprocal(b);
}
}  // namespace internal

// a / b as q + (a − q b) / b with q the centres' quotient (an identity for any q): where a
// and b vary together over the box, a − q b is small and so is the nonlinear remainder of
// its product with 1 / b, which a * Reciprocal(b) takes at the full size of a. Entire
// (err = ∞) when b may be 0.
template <int N>
inline Affine<N> Quotient(const Affine<N>& a, const Affine<N>& b) {
  return internal::CentredQuotient(a, b);
}

// cos and sin of an affine form, linearised at its centre: f(c + d) = f(c) + f'(c) d + R with
// |R| <= d²/2 (|f''| <= 1), plus the libm error of f(c) (internal::kTrigAbsError).
template <int N>
inline Affine<N> TrigLinearised(const Affine<N>& a, double f0, double df0) {
  Affine<N> o;
  double r = a.err;
  for (int k = 0; k < N; ++k) r += std::abs(a.g[k]);
  r = internal::UpSum(r);
  if (!std::isfinite(a.c) || !std::isfinite(r)) {
    o.err = std::numeric_limits<double>::infinity();
    return o;
  }
  o.c = f0;
  double rounding = 0;
  for (int k = 0; k < N; ++k) {
    o.g[k] = df0 * a.g[k];
    rounding += std::abs(o.g[k]);
  }
  // |f'(c)| <= |df0| + libm error on the err part; the remainder; the libm error of f0.
  const double slope = std::abs(df0) + internal::kTrigAbsError;
  o.err = internal::UpSum(NextUp(slope * a.err) + NextUp(NextUp(r * r) * 0.5) +
                          internal::kTrigAbsError + internal::kTrigAbsError * r +
                          internal::kAffineRel * rounding);
  return o;
}
template <int N>
inline Affine<N> Cos(const Affine<N>& a) {
  return TrigLinearised(a, std::cos(a.c), -std::sin(a.c));
}
template <int N>
inline Affine<N> Sin(const Affine<N>& a) {
  return TrigLinearised(a, std::sin(a.c), std::cos(a.c));
}

// Second-order Taylor models over N symbols t_k ∈ [−1, 1]:
//     v ∈ c + Σ_k g_k t_k + Σ_{j<=k} h_jk t_j t_k + [−err, err].
// The same use as Affine (a box's coordinates are the symbols), one order further: the
// quadratic part of a long polynomial is kept exactly (up to rounding), so what goes into err
// is the third order and up (plus rounding), where Affine puts the second order, bounded term
// by term with no cancellation. On the rig's grid cells that is what makes the difference:
// the bound of affine forms' nonlinear part there came out 40 to 80 times the largest
// deviation of the exact function from its linear part.
// Rounding: every computed coefficient is a sum of at most 4 rounded products (at most 6
// roundings, with the reciprocal's), so it is within a relative 2⁻⁵⁰ (8 unit roundoffs) of
// the sum of the terms' magnitudes, which err takes; err and the magnitude sums are bounded
// upward as Affine's are (internal::UpSum, NextUp on each product). This holds under FMA
// contraction too: a fused multiply-add rounds once where the budget allows two. A NaN or
// infinity anywhere gives an infinite or NaN err, which ToInterval turns into Entire.
template <int N>
struct Taylor2 {
  static constexpr int kQuad = N * (N + 1) / 2;  // h, packed: (0,0), (0,1), .., (0,N−1), (1,1), ..
  double c = 0;
  double g[N] = {};
  double h[kQuad] = {};
  double err = 0;

  constexpr Taylor2() = default;
  constexpr Taylor2(double v) : c(v) {}  // NOLINT: an exact constant

  // The packed index of h_jk, j <= k.
  static constexpr int Index(int j, int k) { return j * N - j * (j - 1) / 2 + (k - j); }
  // The interval [lo, hi] as symbol k: c + g_k t_k covers it.
  static Taylor2 Symbol(const Interval& range, int k) {
    Taylor2 a;
    internal::MidRadius(range, &a.c, &a.g[k]);
    return a;
  }
  // A constant known only to lie in `range` (no symbol: all of it is err).
  static Taylor2 FromInterval(const Interval& range) {
    return internal::ConstantIn<Taylor2>(range);
  }
};

namespace internal {
inline constexpr double kTaylorRel = 0x1p-50;  // per computed coefficient
// Upper bounds of Σ|g| and Σ|h|.
template <int N>
inline double SumAbsG(const Taylor2<N>& a) {
  double s = 0;
  for (int k = 0; k < N; ++k) s += std::abs(a.g[k]);
  return UpSum(s);
}
template <int N>
inline double SumAbsH(const Taylor2<N>& a) {
  double s = 0;
  for (int k = 0; k < Taylor2<N>::kQuad; ++k) s += std::abs(a.h[k]);
  return UpSum(s);
}
}  // namespace internal

// Every value of the model over the box: the linear part by Σ|g|, each square t_k² by [0, 1]
// (h_kk t_k² between min(0, h_kk) and max(0, h_kk)), each cross term by |h_jk|.
template <int N>
inline Interval ToInterval(const Taylor2<N>& a) {
  double below = a.err, above = a.err;
  for (int k = 0; k < N; ++k) {
    below += std::abs(a.g[k]);
    above += std::abs(a.g[k]);
  }
  for (int j = 0; j < N; ++j) {
    for (int k = j; k < N; ++k) {
      const double v = a.h[Taylor2<N>::Index(j, k)];
      if (j != k) {
        below += std::abs(v);
        above += std::abs(v);
      } else if (v > 0) {
        above += v;
      } else {
        below -= v;
      }
    }
  }
  below = internal::UpSum(below);
  above = internal::UpSum(above);
  if (!std::isfinite(a.c) || !std::isfinite(below) || !std::isfinite(above)) {
    return Interval::Entire();
  }
  return {NextDown(a.c - below), NextUp(a.c + above)};
}

// The affine form over the same symbols that encloses the model: t_k² ∈ [0, 1] as its
// midpoint ½ ± ½, t_j t_k (j < k) all error.
template <int N>
inline Affine<N> ToAffine(const Taylor2<N>& a) {
  Affine<N> o;
  double c = a.c, rounding = std::abs(a.c), e = a.err;
  for (int k = 0; k < N; ++k) o.g[k] = a.g[k];
  for (int j = 0; j < N; ++j) {
    for (int k = j; k < N; ++k) {
      const double v = a.h[Taylor2<N>::Index(j, k)];
      if (j == k) {
        c += 0.5 * v;
        rounding += std::abs(0.5 * v);
        e += std::abs(0.5 * v);
      } else {
        e += std::abs(v);
      }
    }
  }
  o.c = c;
  o.err = internal::UpSum(internal::UpSum(e) + internal::kTaylorRel * rounding);
  return o;
}

template <int N>
inline Taylor2<N> operator-(const Taylor2<N>& a) {
  Taylor2<N> o = a;
  o.c = -a.c;
  for (int k = 0; k < N; ++k) o.g[k] = -a.g[k];
  for (int k = 0; k < Taylor2<N>::kQuad; ++k) o.h[k] = -a.h[k];
  return o;
}

// (ca + A1 + A2 + εa)(cb + B1 + B2 + εb), A1, B1 the linear parts, A2, B2 the quadratic ones:
// ca cb, ca B1 + cb A1 and ca B2 + cb A2 + A1 B1 are kept; the rest, A1 B2 + A2 B1 + A2 B2 and
// the terms with εa or εb, is bounded into err.
template <int N>
inline Taylor2<N> operator*(const Taylor2<N>& a, const Taylor2<N>& b) {
  using T = Taylor2<N>;
  T o;
  o.c = a.c * b.c;
  for (int k = 0; k < N; ++k) o.g[k] = a.c * b.g[k] + b.c * a.g[k];
  for (int j = 0; j < N; ++j) {
    for (int k = j; k < N; ++k) {
      const int i = T::Index(j, k);
      const double u = a.g[j] * b.g[k], v = j == k ? 0.0 : a.g[k] * b.g[j];
      o.h[i] = (a.c * b.h[i] + b.c * a.h[i]) + (u + v);
    }
  }
  const double ga = internal::SumAbsG(a), gb = internal::SumAbsG(b);
  const double ha = internal::SumAbsH(a), hb = internal::SumAbsH(b);
  const double ma = internal::UpSum(std::abs(a.c) + ga + ha);  // >= |ca| + |A1| + |A2|
  const double mb = internal::UpSum(std::abs(b.c) + gb + hb);
  // Each kept term is the product of a coefficient of a and one of b, every such pair at most
  // once, so the magnitudes of all of them sum to at most ma mb (the rounding's budget).
  const double rounding = NextUp(ma * mb);
  // |A1 B2| + |A2 (B1 + B2)| + εa (|cb| + |B1 + B2| + εb) + εb (|ca| + |A1 + A2|).
  const double e = NextUp(ga * hb) + NextUp(ha * internal::UpSum(gb + hb)) +
                   NextUp(a.err * internal::UpSum(mb + b.err)) + NextUp(b.err * ma);
  o.err = internal::UpSum(e + internal::kTaylorRel * rounding);
  return o;
}

// 1 / a about a's centre: with a = c + d, d = D1 + D2 + ε (linear, quadratic, error part),
// 1/(c + d) = 1/c − d/c² + d²/c³ − d³/(c³ (c + d)); kept: 1/c − (D1 + D2)/c² + D1²/c³; bounded:
// |ε|/c² + |d² − D1²|/|c|³ with d² − D1² = (D2 + ε)(2 D1 + D2 + ε), and |d|³ / (|c|³ (|c| − |d|)).
// Entire (err = ∞) when a may be 0.
template <int N>
inline Taylor2<N> Reciprocal(const Taylor2<N>& a) {
  using T = Taylor2<N>;
  T o;
  const double sg = internal::SumAbsG(a), sh = internal::SumAbsH(a);
  const double r = internal::UpSum(sg + sh + a.err);  // >= |d|
  const double gap = NextDown(std::abs(a.c) - r);
  if (!(gap > 0) || !std::isfinite(a.c)) {
    o.err = std::numeric_limits<double>::infinity();
    return o;
  }
  const double inv = 1.0 / a.c, inv2 = inv * inv, inv3 = inv2 * inv;
  // Upper bounds of 1/c² and 1/|c|³ (inv within an ulp of 1/c, and two more roundings).
  const double inv2_up = NextUp(inv2 * (1 + 0x1p-48));
  const double inv3_up = NextUp(std::abs(inv3) * (1 + 0x1p-48));
  o.c = inv;
  double rounding = std::abs(inv);
  for (int k = 0; k < N; ++k) {
    o.g[k] = -a.g[k] * inv2;
    rounding += std::abs(o.g[k]);
  }
  for (int j = 0; j < N; ++j) {
    for (int k = j; k < N; ++k) {
      const int i = T::Index(j, k);
      const double x = -a.h[i] * inv2, y = (j == k ? 1.0 : 2.0) * a.g[j] * a.g[k] * inv3;
      o.h[i] = x + y;
      rounding += std::abs(x) + std::abs(y);
    }
  }
  const double cross = NextUp(internal::UpSum(sh + a.err) * internal::UpSum(2 * sg + sh + a.err));
  const double cubic = NextUp(NextUp(NextUp(NextUp(r * r) * r) * inv3_up) / gap);
  const double e = NextUp(a.err * inv2_up) + NextUp(cross * inv3_up) + cubic;
  o.err = internal::UpSum(e + internal::kTaylorRel * rounding);
  return o;
}

// a / b as q + (a − q b) / b (see the Affine Quotient). Entire (err = ∞) when b may be 0.
template <int N>
inline Taylor2<N> Quotient(const Taylor2<N>& a, const Taylor2<N>& b) {
  return internal::CentredQuotient(a, b);
}

// The model on one half of its box: symbol k's range [−1, 1] replaced by its upper half
// (t_k = (1 + u) / 2, u ∈ [−1, 1]) or its lower half (t_k = (−1 + u) / 2), u the new symbol k.
// Exact but for rounding: the halves and quarters are exact (barring underflow, which
// kUnderflow covers), and each coefficient that sums terms is within the type's relative
// budget of their magnitudes, which err takes. err itself is kept: the restricted model
// encloses the function wherever the model did.
template <int N>
inline Taylor2<N> Restrict(const Taylor2<N>& a, int k, bool upper) {
  using T = Taylor2<N>;
  const double s = upper ? 0.5 : -0.5;
  const double hkk = a.h[T::Index(k, k)];
  T o = a;
  // c + g_k t_k + h_kk t_k²: c + s g_k + h_kk / 4, (g_k / 2 + s h_kk) u, (h_kk / 4) u².
  o.c = (a.c + s * a.g[k]) + 0.25 * hkk;
  o.g[k] = 0.5 * a.g[k] + s * hkk;
  o.h[T::Index(k, k)] = 0.25 * hkk;
  double rounding = std::abs(a.c) + std::abs(a.g[k]) + std::abs(hkk);
  // h_jk t_j t_k (j != k): s h_jk t_j + (h_jk / 2) t_j u.
  for (int j = 0; j < N; ++j) {
    if (j == k) continue;
    const int i = j < k ? T::Index(j, k) : T::Index(k, j);
    o.g[j] = a.g[j] + s * a.h[i];
    o.h[i] = 0.5 * a.h[i];
    rounding += std::abs(a.g[j]) + std::abs(a.h[i]);
  }
  o.err = internal::UpSum(a.err + internal::kTaylorRel * rounding);
  return o;
}

namespace internal {
// Σ |o_i| after o_i = f(a_i, b_i), i < n.
template <class Fn>
inline double EachOf(double* o, const double* a, const double* b, int n, Fn f) {
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    o[i] = f(a[i], b[i]);
    sum += std::abs(o[i]);
  }
  return sum;
}
// The same over every coefficient of a form but err.
template <int N, class Fn>
inline double EachCoefficient(Affine<N>& o, const Affine<N>& a, const Affine<N>& b, Fn f) {
  o.c = f(a.c, b.c);
  return std::abs(o.c) + EachOf(o.g, a.g, b.g, N, f);
}
template <int N, class Fn>
inline double EachCoefficient(Taylor2<N>& o, const Taylor2<N>& a, const Taylor2<N>& b, Fn f) {
  o.c = f(a.c, b.c);
  return std::abs(o.c) + EachOf(o.g, a.g, b.g, N, f) + EachOf(o.h, a.h, b.h, Taylor2<N>::kQuad, f);
}
template <int N>
inline constexpr double RelOf(const Affine<N>&) {
  return kAffineRel;
}
template <int N>
inline constexpr double RelOf(const Taylor2<N>&) {
  return kTaylorRel;
}
}  // namespace internal

// a + b, coefficient by coefficient (one rounding each, within the type's budget).
template <class F, internal::IfForm<F> = 0>
inline F operator+(const F& a, const F& b) {
  F o;
  const double rounding =
      internal::EachCoefficient(o, a, b, [](double x, double y) { return x + y; });
  o.err = internal::UpSum(a.err + b.err + internal::RelOf(a) * rounding);
  return o;
}

// a − b, coefficient by coefficient: a + (−b) in one pass (the same roundings, so the same
// values; negation is exact).
template <class F, internal::IfForm<F>>
inline F operator-(const F& a, const F& b) {
  F o;
  const double rounding =
      internal::EachCoefficient(o, a, b, [](double x, double y) { return x - y; });
  o.err = internal::UpSum(a.err + b.err + internal::RelOf(a) * rounding);
  return o;
}

// v a for an exact constant v: a · F(v) without the terms of v's zero coefficients (each
// coefficient one rounding, within its type's budget).
template <class F, internal::IfForm<F> = 0>
inline F operator*(double v, const F& a) {
  F o;
  const double rounding =
      internal::EachCoefficient(o, a, a, [v](double x, double) { return v * x; });
  o.err = internal::UpSum(NextUp(std::abs(v) * a.err) + internal::RelOf(a) * rounding);
  return o;
}

// The sign (+1 or −1) every member shares; 0 when a contains 0.
inline int Sign(const Interval& a) { return a.Positive() ? 1 : a.Negative() ? -1 : 0; }

}  // namespace vergence::stability
