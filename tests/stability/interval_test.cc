// Outward rounding of stability/interval.h, checked against exact arithmetic: __float128
// (113-bit significand) holds sums and products of doubles exactly where the tests use it,
// so "the exact result lies in the interval" is decided without rounding. Each test would
// fail if the bounds were rounded to nearest without widening.
#include "vergence/stability/interval.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "vergence/geometry/matrix3.h"

namespace vergence::stability {
namespace {

using Quad = __float128;

Quad Abs(Quad v) { return v < 0 ? -v : v; }

bool Contains(const Interval& a, Quad exact) { return Quad(a.lo) <= exact && exact <= Quad(a.hi); }

TEST(Interval, NextDownAndUpAreNeighbours) {
  EXPECT_EQ(NextUp(1.0), 1.0 + std::numeric_limits<double>::epsilon());
  EXPECT_EQ(NextDown(1.0), 1.0 - std::numeric_limits<double>::epsilon() / 2);
  EXPECT_EQ(NextDown(-1.0), -1.0 - std::numeric_limits<double>::epsilon());
  EXPECT_EQ(NextUp(0.0), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(NextDown(0.0), -std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(NextUp(-std::numeric_limits<double>::denorm_min()), 0.0);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(NextUp(inf), inf);
  EXPECT_EQ(NextDown(inf), std::numeric_limits<double>::max());
  EXPECT_EQ(NextUp(-inf), -std::numeric_limits<double>::max());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int k = 0; k < 1000; ++k) {
    const double v = u(rng);
    EXPECT_EQ(NextUp(v), std::nextafter(v, inf));
    EXPECT_EQ(NextDown(v), std::nextafter(v, -inf));
  }
  // Every sign and binade, the ends of the range, subnormals and both zeros, against
  // std::nextafter (NaN stays NaN; the bit patterns cover every exponent).
  const double lim = std::numeric_limits<double>::max(), tiny = std::numeric_limits<double>::min(),
               den = std::numeric_limits<double>::denorm_min();
  std::vector<double> values = {0.0,  -0.0,  den,        -den,       2 * den, -2 * den,
                                tiny, -tiny, tiny - den, den - tiny, lim,     -lim,
                                inf,  -inf,  1.0,        -1.0,       0.5,     -0.5};
  std::uniform_int_distribution<uint64_t> bits;
  for (int k = 0; k < 20000; ++k) {
    const double v = std::bit_cast<double>(bits(rng));
    if (!std::isnan(v)) values.push_back(v);
  }
  for (const double v : values) {
    EXPECT_EQ(std::bit_cast<uint64_t>(NextUp(v) + 0.0),
              std::bit_cast<uint64_t>(std::nextafter(v, inf) + 0.0))
        << v;
    EXPECT_EQ(std::bit_cast<uint64_t>(NextDown(v) + 0.0),
              std::bit_cast<uint64_t>(std::nextafter(v, -inf) + 0.0))
        << v;
  }
  EXPECT_TRUE(std::isnan(NextUp(std::nan(""))));
  EXPECT_TRUE(std::isnan(NextDown(std::nan(""))));
}

TEST(Interval, PointOneAndPointTwoEncloseTheirExactSum) {
  const double a = 0.1, b = 0.2;
  const Quad exact = Quad(a) + Quad(b);  // exact: 54 significant bits
  // Round to nearest lands above the exact sum: without outward rounding the lower bound
  // would exclude it.
  ASSERT_GT(Quad(a + b), exact);
  const Interval s = Interval(a) + Interval(b);
  EXPECT_TRUE(Contains(s, exact));
  EXPECT_LT(s.lo, a + b);
  EXPECT_LE(s.Width(), 4 * std::numeric_limits<double>::epsilon());
  // The decimal 3/10 itself is in the interval of the decimals' enclosures.
  const Interval tenth(NextDown(0.1), NextUp(0.1)), fifth(NextDown(0.2), NextUp(0.2));
  const Interval t = tenth + fifth;
  EXPECT_TRUE(Contains(t, Quad(3) / Quad(10)));
  EXPECT_TRUE(Contains(Interval(a) - Interval(b), Quad(a) - Quad(b)));
}

TEST(Interval, AMillionTermsEncloseTheExactSum) {
  // Σ 0.1 (the double) a million times: the exact sum needs 73 bits, round-to-nearest
  // accumulation drifts by 1.3e-6 and misses it.
  Interval s(0.0);
  double naive = 0;
  Quad exact = 0;
  for (int k = 0; k < 1000000; ++k) {
    s += Interval(0.1);
    naive += 0.1;
    exact += Quad(0.1);
  }
  ASSERT_GT(Quad(naive) - exact, Quad(1e-7));  // the naive sum is wrong
  EXPECT_TRUE(Contains(s, exact));
  EXPECT_LT(s.Width(), 1e-4);  // and the enclosure stays useful
}

TEST(Interval, ProductsAndQuotientsEncloseExactValues) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-10, 10);
  int strict = 0;
  for (int k = 0; k < 20000; ++k) {
    const double a = u(rng), b = u(rng);
    const Interval p = Interval(a) * Interval(b);
    ASSERT_TRUE(Contains(p, Quad(a) * Quad(b))) << a << " " << b;  // 106 bits: exact
    strict += Quad(a * b) != Quad(a) * Quad(b);
    // Quotient: q encloses a / b iff q.lo · b <= a <= q.hi · b (b > 0), exactly in Quad.
    const double bb = std::abs(b) + 0.5;
    const Interval q = Interval(a) / Interval(bb);
    ASSERT_LE(Quad(q.lo) * Quad(bb), Quad(a));
    ASSERT_GE(Quad(q.hi) * Quad(bb), Quad(a));
    const Interval sq = Sqr(Interval(a));
    ASSERT_TRUE(Contains(sq, Quad(a) * Quad(a)));
    ASSERT_GE(sq.lo, 0.0);
  }
  EXPECT_GT(strict, 10000);  // most products are inexact: the widening matters
  // 1/3: three times the bounds bracket 1.
  const Interval third = Interval(1.0) / Interval(3.0);
  EXPECT_LT(Quad(third.lo) * 3, Quad(1));
  EXPECT_GT(Quad(third.hi) * 3, Quad(1));
  // Interval operands: every corner product is inside.
  const Interval a(-1.5, 2.25), b(-3.0, 0.5);
  const Interval ab = a * b;
  EXPECT_LE(ab.lo, -6.75);
  EXPECT_GE(ab.hi, 4.5);
  const Interval sa = Sqr(a);
  EXPECT_EQ(sa.lo, 0.0);
  EXPECT_GE(sa.hi, 2.25 * 2.25);
}

TEST(Interval, DivisionByAnIntervalContainingZeroIsEntire) {
  for (const Interval& d :
       {Interval(-1.0, 2.0), Interval(0.0, 2.0), Interval(-3.0, 0.0), Interval(0.0)}) {
    const Interval q = Interval(1.0, 2.0) / d;
    EXPECT_TRUE(q.IsEntire());
    EXPECT_FALSE(q.Positive());
    EXPECT_FALSE(q.Negative());
    // It stays Entire through later arithmetic: no sign can be proved from it.
    const Interval later = q * Interval(2.0) + Interval(5.0);
    EXPECT_FALSE(later.Positive());
    EXPECT_FALSE(later.Negative());
  }
  // 0 · ∞ and ∞ − ∞ are NaN in IEEE: Entire, never a proof.
  const Interval e = Interval::Entire();
  EXPECT_TRUE((e * Interval(0.0)).IsEntire());
  EXPECT_TRUE((e - e).IsEntire());
  EXPECT_TRUE(Interval::Rounded(NAN, 1.0).IsEntire());
}

TEST(Interval, SqrtEnclosesTheExactRoot) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 100);
  int inexact = 0;
  for (int k = 0; k < 20000; ++k) {
    const double a = u(rng);
    const Interval s = Sqrt(Interval(a));
    // lo² <= a <= hi² exactly (106-bit squares).
    ASSERT_LE(Quad(s.lo) * Quad(s.lo), Quad(a));
    ASSERT_GE(Quad(s.hi) * Quad(s.hi), Quad(a));
    const double r = std::sqrt(a);
    inexact += Quad(r) * Quad(r) != Quad(a);
  }
  EXPECT_GT(inexact, 10000);
  const Interval two = Sqrt(Interval(2.0));
  EXPECT_LT(Quad(two.lo) * Quad(two.lo), Quad(2));
  EXPECT_GT(Quad(two.hi) * Quad(two.hi), Quad(2));
  const Interval r = Sqrt(Interval(4.0, 9.0));
  EXPECT_LE(r.lo, 2.0);
  EXPECT_GE(r.hi, 3.0);
  EXPECT_EQ(Sqrt(Interval(-4.0, 1.0)).lo, 0.0);
  EXPECT_TRUE(Sqrt(Interval(-4.0, -1.0)).IsEntire());
}

TEST(Interval, SinAndCosEncloseDenseSamples) {
  // Reference: long double sin/cos (64-bit significand, far more accurate than the widths).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> centre(-4, 4), width(0, 0.05);
  for (int k = 0; k < 2000; ++k) {
    const double c = centre(rng), w = width(rng);
    const Interval a(c - w, c + w);
    const Interval s = Sin(a), co = Cos(a);
    for (int j = 0; j <= 20; ++j) {
      const long double t = a.lo + (static_cast<long double>(a.hi) - a.lo) * j / 20;
      ASSERT_LE(static_cast<long double>(s.lo), sinl(t));
      ASSERT_GE(static_cast<long double>(s.hi), sinl(t));
      ASSERT_LE(static_cast<long double>(co.lo), cosl(t));
      ASSERT_GE(static_cast<long double>(co.hi), cosl(t));
    }
    EXPECT_LE(s.Width(), 2 * (2 * w) + 1e-14);
  }
  // A point: the enclosure contains the exact value and is a few ulps wide.
  const Interval s = Sin(Interval(0.5));
  EXPECT_LE(static_cast<long double>(s.lo), sinl(0.5L));
  EXPECT_GE(static_cast<long double>(s.hi), sinl(0.5L));
  EXPECT_LT(s.Width(), 1e-14);
}

TEST(Interval, SignsAreProvedOnlyWhenCertain) {
  EXPECT_EQ(Sign(Interval(1e-300, 1.0)), 1);
  EXPECT_EQ(Sign(Interval(-2.0, -1e-300)), -1);
  EXPECT_EQ(Sign(Interval(0.0, 1.0)), 0);
  EXPECT_EQ(Sign(Interval(-1.0, 0.0)), 0);
  // A tiny positive exact value whose rounded product underflows to 0: the enclosure must
  // keep 0 inside rather than prove a sign it cannot see.
  const Interval tiny = Interval(1e-200) * Interval(1e-200);
  EXPECT_LE(tiny.lo, 0.0);
  EXPECT_GT(tiny.hi, 0.0);
}

// Affine forms over a box (two symbols): the quotient of two correlated polynomials encloses
// the exact quotient at dense points of the box (evaluated in Quad), and the centred form
// a / b = q + (a − q b) / b is no wider than a · (1 / b) (tighter where a and b vary together).
TEST(Affine, QuotientEnclosesDenseSamplesAndIsNoWiderThanTheProduct) {
  using A2 = Affine<2>;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> centre(-0.5, 0.5), width(1e-4, 0.2);
  int tighter = 0;
  for (int k = 0; k < 200; ++k) {
    const double cx = centre(rng), cy = centre(rng), wx = width(rng), wy = width(rng);
    const Interval bx(cx - wx, cx + wx), by(cy - wy, cy + wy);
    const A2 x = A2::Symbol(bx, 0), y = A2::Symbol(by, 1);
    const A2 a = (x + A2(2.0)) * (y + A2(3.0)) + x * x;
    const A2 b = (x + A2(1.75)) * (y + A2(2.875));
    const Interval q = ToInterval(Quotient(a, b)), p = ToInterval(a * Reciprocal(b));
    ASSERT_LE(q.Width(), p.Width() * (1 + 1e-12)) << k;
    tighter += q.Width() < 0.9 * p.Width();
    for (int i = 0; i <= 8; ++i) {
      for (int j = 0; j <= 8; ++j) {
        const Quad px = Quad(bx.lo) + (Quad(bx.hi) - Quad(bx.lo)) * i / 8;
        const Quad py = Quad(by.lo) + (Quad(by.hi) - Quad(by.lo)) * j / 8;
        const Quad exact = ((px + 2) * (py + 3) + px * px) / ((px + 1.75) * (py + 2.875));
        ASSERT_TRUE(Contains(q, exact)) << k << " " << i << " " << j;
      }
    }
  }
  EXPECT_GT(tighter, 50);
  // A denominator that may be 0: no bound.
  const A2 z = A2::Symbol(Interval(-0.1, 0.1), 0);
  EXPECT_TRUE(ToInterval(Quotient(A2(1.0), z)).IsEntire());
  EXPECT_TRUE(ToInterval(Quotient(z, z)).IsEntire());
}

// A model's polynomial c + Σ g t + Σ h t t at the symbols' values t (Quad).
Quad ModelAt(const Taylor2<3>& m, const Quad t[3]) {
  Quad v = m.c;
  for (int j = 0; j < 3; ++j) {
    v += Quad(m.g[j]) * t[j];
    for (int k = j; k < 3; ++k) v += Quad(m.h[Taylor2<3>::Index(j, k)]) * t[j] * t[k];
  }
  return v;
}

// Second-order models over a box (three symbols): at random points t of [−1, 1]³, the exact
// value of a rational function at x = c + g t (in Quad) differs from the model's polynomial
// c + Σ g t + Σ h t t by at most err, and from its affine form's c + Σ g t by at most that
// form's err. Pointwise, not only inside the hull: a wrong quadratic coefficient or a
// remainder term left out shows as a residual above err (both were tried once and failed).
// The affine forms of the same functions enclose them too (constants' products included).
TEST(Taylor2, ModelsEncloseRationalFunctionsPointwise) {
  using T3 = Taylor2<3>;
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> centre(-0.5, 0.5), unit(-1, 1);
  std::uniform_real_distribution<double> log_width(-9, -1.2);
  auto affine_at = [](const Affine<3>& m, const Quad t[3]) {
    Quad v = m.c;
    for (int j = 0; j < 3; ++j) v += Quad(m.g[j]) * t[j];
    return v;
  };
  // f(x, y, z) in any of the scalar types.
  auto functions = [](const auto& x, const auto& y, const auto& z, auto* out) {
    using S = std::decay_t<decltype(x)>;
    const S one(1.0),
        p(1.5 * (((x + S(2.0)) * (y - S(1.5)) + z * z * x) * (z + S(0.75))) - x * y * z);
    // A 3×3 determinant of entries linear in the point, as the rig's adjugates.
    const S m00 = x + S(1.25), m01 = y - z, m02 = 0.5 * x;  // a constant's product
    const S m10 = z - S(0.25), m11 = x + y + S(2.0), m12 = y;
    const S m20 = x * y, m21 = S(0.75) - z, m22 = -2.5 * z + S(1.5);
    const S det = m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20) +
                  m02 * (m10 * m21 - m11 * m20);
    const S den = (x + S(3.0)) * (y + S(2.5)) + z;
    out[0] = p;
    out[1] = det;
    // Of the symbols (no error of their own): only its rounding goes into err, so a budget
    // left out shows here.
    out[5] = x * y;
    if constexpr (std::is_same_v<S, Quad>) {
      out[2] = one / den;
      out[3] = p / den;
      out[4] = det / (den * den);
    } else {
      out[2] = Reciprocal(den);
      out[3] = Quotient(p, den);
      out[4] = Quotient(det, Sqr(den));
    }
  };
  int tighter = 0;
  for (int box = 0; box < 400; ++box) {
    double c[3], w[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = centre(rng);
      w[k] = std::pow(10.0, log_width(rng));
    }
    const T3 x = T3::Symbol({c[0] - w[0], c[0] + w[0]}, 0);
    const T3 y = T3::Symbol({c[1] - w[1], c[1] + w[1]}, 1);
    const T3 z = T3::Symbol({c[2] - w[2], c[2] + w[2]}, 2);
    T3 f[6];
    functions(x, y, z, f);
    using A3 = Affine<3>;
    A3 fa[6];
    functions(A3::Symbol({c[0] - w[0], c[0] + w[0]}, 0), A3::Symbol({c[1] - w[1], c[1] + w[1]}, 1),
              A3::Symbol({c[2] - w[2], c[2] + w[2]}, 2), fa);
    for (int q = 0; q < 6; ++q) {
      ASSERT_TRUE(std::isfinite(f[q].err)) << box << " " << q;
      tighter += ToInterval(f[q]).Width() < ToInterval(fa[q]).Width();
    }
    for (int s = 0; s < 60; ++s) {
      Quad t[3], p[3];
      for (int k = 0; k < 3; ++k) {
        // Corners and faces as well as the inside.
        const double u = s < 8 ? ((s >> k) & 1 ? 1.0 : -1.0) : unit(rng);
        t[k] = u;
      }
      p[0] = Quad(x.c) + Quad(x.g[0]) * t[0];
      p[1] = Quad(y.c) + Quad(y.g[1]) * t[1];
      p[2] = Quad(z.c) + Quad(z.g[2]) * t[2];
      Quad exact[6];
      functions(p[0], p[1], p[2], exact);
      for (int q = 0; q < 6; ++q) {
        const Quad slack = 1e-28 * (Abs(exact[q]) + 1);
        ASSERT_TRUE(Abs(exact[q] - ModelAt(f[q], t)) <= Quad(f[q].err) + slack)
            << "box " << box << " function " << q << " sample " << s << " err " << f[q].err
            << " residual " << static_cast<double>(Abs(exact[q] - ModelAt(f[q], t)));
        const Affine<3> lin = ToAffine(f[q]);
        ASSERT_TRUE(Abs(exact[q] - affine_at(lin, t)) <= Quad(lin.err) + slack)
            << "box " << box << " function " << q << " sample " << s;
        ASSERT_TRUE(Contains(ToInterval(f[q]), exact[q])) << box << " " << q << " " << s;
        ASSERT_TRUE(Contains(ToInterval(lin), exact[q])) << box << " " << q << " " << s;
        ASSERT_TRUE(Contains(ToInterval(fa[q]), exact[q])) << box << " " << q << " " << s;
      }
    }
  }
  // Tighter than the affine forms on most boxes (all but the tiny ones, where both are exact
  // to rounding).
  EXPECT_GT(tighter, 1000);
  // A denominator that may be 0: no bound.
  const T3 zero_in = T3::Symbol(Interval(-0.1, 0.1), 0);
  EXPECT_TRUE(ToInterval(Reciprocal(zero_in)).IsEntire());
  EXPECT_TRUE(ToInterval(Quotient(T3(1.0), zero_in)).IsEntire());
  EXPECT_TRUE(ToInterval(ToAffine(Reciprocal(zero_in))).IsEntire());
  // A NaN input: no bound.
  EXPECT_TRUE(ToInterval(T3(std::nan("")) * zero_in).IsEntire());
}

// A model restricted to a piece of its box (Restrict, halvings along random axes, down to 1/2⁸
// of a side) encloses the function on the piece pointwise: at random points u of the piece's
// own symbols, and its corners, the exact value at the point (Quad) differs from the restricted
// polynomial by at most its err, and lies in its interval. (Tried once each and caught: the
// halves' signs swapped, the cross terms' shift into g_j left out.)
TEST(Taylor2, RestrictedModelsEncloseTheFunctionOnThePiece) {
  using T3 = Taylor2<3>;
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> centre(-0.5, 0.5), unit(-1, 1);
  std::uniform_real_distribution<double> log_width(-4, -0.7);
  std::uniform_int_distribution<int> axis(0, 2), coin(0, 1), levels(1, 8);
  // A polynomial of degree 4 and a quotient of correlated polynomials.
  auto functions = [](const auto& x, const auto& y, const auto& z, auto* out) {
    using S = std::decay_t<decltype(x)>;
    const S p = ((x + S(2.0)) * (y - S(1.5)) + z * z * x) * (z + S(0.75)) * (x - y);
    const S den = (x + S(3.0)) * (y + S(2.5)) + z;
    out[0] = p;
    if constexpr (std::is_same_v<S, Quad>) {
      out[1] = p / den;
    } else {
      out[1] = Quotient(p, den);
    }
  };
  for (int box = 0; box < 300; ++box) {
    double c[3], w[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = centre(rng);
      w[k] = std::pow(10.0, log_width(rng));
    }
    T3 v[3];
    for (int k = 0; k < 3; ++k) v[k] = T3::Symbol({c[k] - w[k], c[k] + w[k]}, k);
    T3 f[2];
    functions(v[0], v[1], v[2], f);
    // The piece in the box's symbols: t_k = mid[k] + rad[k] u_k (halves: exact in doubles).
    double mid[3] = {0, 0, 0}, rad[3] = {1, 1, 1};
    const int n = levels(rng);
    for (int l = 0; l < n; ++l) {
      const int k = axis(rng);
      const bool upper = coin(rng) != 0;
      for (T3& m : f) m = Restrict(m, k, upper);
      rad[k] *= 0.5;
      mid[k] += upper ? rad[k] : -rad[k];
    }
    for (int s = 0; s < 40; ++s) {
      Quad u[3], p[3];
      for (int k = 0; k < 3; ++k) {
        u[k] = s < 8 ? ((s >> k) & 1 ? 1.0 : -1.0) : unit(rng);
        p[k] = Quad(v[k].c) + Quad(v[k].g[k]) * (Quad(mid[k]) + Quad(rad[k]) * u[k]);
      }
      Quad exact[2];
      functions(p[0], p[1], p[2], exact);
      for (int q = 0; q < 2; ++q) {
        const Quad slack = 1e-28 * (Abs(exact[q]) + 1);
        ASSERT_TRUE(Abs(exact[q] - ModelAt(f[q], u)) <= Quad(f[q].err) + slack)
            << "box " << box << " function " << q << " sample " << s << " err " << f[q].err
            << " residual " << static_cast<double>(Abs(exact[q] - ModelAt(f[q], u)));
        ASSERT_TRUE(Contains(ToInterval(f[q]), exact[q])) << box << " " << q << " " << s;
      }
    }
  }
}

// The 3 × 3 formulas of geometry/matrix3.h (the adjugate, trace, principal-minor sum and
// determinant the certified maps take in intervals, affine forms and Taylor models) over boxes
// of matrices: at random points of the box (and its centre) the exact values (Quad: products
// of doubles exact, sums rounded at 2⁻¹¹³) lie in every enclosure, and at a point box the
// doubles' result (the kernels' formula in round to nearest, same order) lies in the
// intervals' too.
TEST(Matrix3, IntervalsAffineFormsAndTaylorModelsEncloseTheAdjugateAndInvariants) {
  using A9 = Affine<9>;
  using T9 = Taylor2<9>;
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> entry(-2.0, 2.0), half_width(0.0, 1e-3), t(-1.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    double m[3][3], w[3][3];
    Interval mi[3][3], pi[3][3];
    A9 ma[3][3];
    T9 mt[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        m[i][j] = entry(rng);
        w[i][j] = half_width(rng);
        const Interval box(m[i][j] - w[i][j], m[i][j] + w[i][j]);
        mi[i][j] = box;
        pi[i][j] = Interval(m[i][j]);
        ma[i][j] = A9::Symbol(box, 3 * i + j);
        mt[i][j] = T9::Symbol(box, 3 * i + j);
      }
    }
    Interval gi[3][3], gp[3][3];
    A9 ga[3][3];
    T9 gt[3][3];
    double gd[3][3];
    const Interval det_i = geometry::Adjugate3(mi, gi);
    const Interval det_p = geometry::Adjugate3(pi, gp);
    const Interval det_a = ToInterval(geometry::Adjugate3(ma, ga));
    const Interval det_t = ToInterval(geometry::Adjugate3(mt, gt));
    const double det_d = geometry::Adjugate3(m, gd);
    const Interval inv_i[3] = {geometry::Trace3(mi), geometry::PrincipalMinorSum3(mi),
                               geometry::Determinant3(mi)};
    const Interval inv_p[3] = {geometry::Trace3(pi), geometry::PrincipalMinorSum3(pi),
                               geometry::Determinant3(pi)};
    const Interval inv_a[3] = {ToInterval(geometry::Trace3(ma)),
                               ToInterval(geometry::PrincipalMinorSum3(ma)),
                               ToInterval(geometry::Determinant3(ma))};
    const Interval inv_t[3] = {ToInterval(geometry::Trace3(mt)),
                               ToInterval(geometry::PrincipalMinorSum3(mt)),
                               ToInterval(geometry::Determinant3(mt))};
    const double inv_d[3] = {geometry::Trace3(m), geometry::PrincipalMinorSum3(m),
                             geometry::Determinant3(m)};
    // The point box encloses the doubles' result and the exact value at the centre.
    ASSERT_TRUE(Contains(det_p, Quad(det_d))) << k;
    for (int q = 0; q < 3; ++q) ASSERT_TRUE(Contains(inv_p[q], Quad(inv_d[q]))) << k << " " << q;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) ASSERT_TRUE(Contains(gp[i][j], Quad(gd[i][j]))) << k;
    for (int sample = 0; sample <= 20; ++sample) {
      Quad x[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          x[i][j] = Quad(m[i][j]) + (sample == 0 ? Quad(0) : Quad(t(rng)) * Quad(w[i][j]));
      Quad g[3][3];
      const Quad det = geometry::Adjugate3(x, g);
      const Quad inv[3] = {geometry::Trace3(x), geometry::PrincipalMinorSum3(x),
                           geometry::Determinant3(x)};
      for (const Interval& e : {det_i, det_a, det_t}) ASSERT_TRUE(Contains(e, det)) << k;
      if (sample == 0) {
        ASSERT_TRUE(Contains(det_p, det)) << k;
        for (int q = 0; q < 3; ++q) ASSERT_TRUE(Contains(inv_p[q], inv[q])) << k << " " << q;
      }
      for (int q = 0; q < 3; ++q) {
        ASSERT_TRUE(Contains(inv_i[q], inv[q])) << k << " " << q;
        ASSERT_TRUE(Contains(inv_a[q], inv[q])) << k << " " << q;
        ASSERT_TRUE(Contains(inv_t[q], inv[q])) << k << " " << q;
      }
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          ASSERT_TRUE(Contains(gi[i][j], g[i][j])) << k << " " << i << j;
          ASSERT_TRUE(Contains(ToInterval(ga[i][j]), g[i][j])) << k << " " << i << j;
          ASSERT_TRUE(Contains(ToInterval(gt[i][j]), g[i][j])) << k << " " << i << j;
        }
      }
    }
  }
}

}  // namespace
}  // namespace vergence::stability
