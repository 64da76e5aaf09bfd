// Outward rounding of stability/interval.h, checked against exact arithmetic: __float128
// (113-bit significand) holds sums and products of doubles exactly where the tests use it,
// so "the exact result lies in the interval" is decided without rounding. Each test would
// fail if the bounds were rounded to nearest without widening.
#include "vergence/stability/interval.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace vergence::stability {
namespace {

using Quad = __float128;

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

}  // namespace
}  // namespace vergence::stability
