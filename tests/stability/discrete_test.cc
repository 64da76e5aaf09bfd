#include "vergence/stability/discrete.h"

#include <gtest/gtest.h>

#include <random>

namespace vergence::stability {
namespace {

constexpr double kT = 0.063;

TEST(Discrete, ExactCalibrationPaperBounds) {
  SampledOptions o;
  o.period = kT;
  o.delay = 1;
  const Complex one(1.0, 0.0);
  const GainBounds g = ComputeGainBounds(o, &one, 1);
  EXPECT_NEAR(g.k_max, 1 / kT, 1e-9);
  EXPECT_NEAR(g.k_max, 15.87, 0.005);
  EXPECT_NEAR(g.k_osc, 1 / (4 * kT), 1e-9);
  EXPECT_NEAR(g.k_osc, 3.97, 0.005);
  // Around the bounds the classification flips.
  o.gain = 3.9;
  EXPECT_EQ(AnalyseEigenvalue(o, one).damping, Damping::kOverdamped);
  o.gain = 4.0;
  EXPECT_EQ(AnalyseEigenvalue(o, one).damping, Damping::kUnderdamped);
  o.gain = 15.8;
  EXPECT_TRUE(AnalyseEigenvalue(o, one).stable);
  o.gain = 15.9;
  EXPECT_FALSE(AnalyseEigenvalue(o, one).stable);
}

TEST(Discrete, BisectionAgreesWithClosedForm) {
  // Force the numeric path with a tiny imaginary part, compare with the real closed form.
  for (int d : {0, 1}) {
    SampledOptions o;
    o.delay = d;
    const Complex real(2.5, 0.0);
    const GainBounds closed = ComputeGainBounds(o, &real, 1);
    const Complex near_real(2.5, 1e-13);
    const GainBounds numeric = ComputeGainBounds(o, &near_real, 1);
    EXPECT_NEAR(numeric.k_max, closed.k_max, 1e-6 * closed.k_max) << "d " << d;
  }
}

TEST(Discrete, ZeroDelayIsOneMinusTkLambda) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  SampledOptions o;
  o.delay = 0;
  o.period = 0.1;
  o.gain = 2.0;
  for (int i = 0; i < 2000; ++i) {
    const Complex l(u(rng) + 3, u(rng) * 3);
    const bool ref = std::abs(1.0 - o.period * o.gain * l) < 1;
    if (std::abs(std::abs(1.0 - o.period * o.gain * l) - 1) < 1e-9) continue;
    EXPECT_EQ(AnalyseEigenvalue(o, l).stable, ref) << l;
    EXPECT_EQ(SchurStable(CharacteristicPolynomial(o, l)), ref) << l;
  }
}

TEST(Discrete, SchurCohnAgreesWithCompanionRoots) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int stable = 0, total = 0;
  for (int d = 0; d <= 4; ++d) {
    for (double k2 : {0.0, 3.0}) {
      for (int i = 0; i < 400; ++i) {
        SampledOptions o;
        o.delay = d;
        o.period = 0.05;
        o.gain = 5 * (1 + u(rng));
        o.integral_gain = k2;
        const Complex l{1.5 + 1.5 * u(rng), 2 * u(rng)};
        const auto p = CharacteristicPolynomial(o, l);
        double maxmod = 0;
        for (const Complex& r : PolynomialRoots(p)) maxmod = std::max(maxmod, std::abs(r));
        if (std::abs(maxmod - 1) < 1e-7) continue;
        EXPECT_EQ(SchurStable(p), maxmod < 1) << "d " << d << " lambda " << l;
        EXPECT_EQ(AnalyseEigenvalue(o, l).stable, maxmod < 1);
        EXPECT_NEAR(AnalyseEigenvalue(o, l).max_modulus, maxmod, 1e-7);
        stable += maxmod < 1;
        ++total;
      }
    }
  }
  EXPECT_GT(stable, total / 10);
  EXPECT_LT(stable, total * 9 / 10);
}

TEST(Discrete, PolynomialsHaveTheStatedRoots) {
  SampledOptions o;
  o.delay = 2;
  o.period = 0.05;
  o.gain = 3;
  o.integral_gain = 2;
  const Complex l(1.2, 0.4);
  for (const Complex& x : PolynomialRoots(CharacteristicPolynomial(o, l))) {
    // (x - 1)² x^d + T k λ (x - 1) + T² k2 λ = 0
    const Complex v = (x - 1.0) * (x - 1.0) * std::pow(x, 2) + o.period * o.gain * l * (x - 1.0) +
                      o.period * o.period * o.integral_gain * l;
    EXPECT_LT(std::abs(v), 1e-10);
  }
}

TEST(Discrete, LargerEigenvalueLowersGainLimit) {
  // The Figure 7 mechanism: λ scales T k, so a calibration error that makes λ large
  // destabilises a gain that was fine.
  SampledOptions o;
  const Complex small(1.0, 0.0), large(20.0, 0.0);
  o.gain = 1.0;
  EXPECT_TRUE(AnalyseEigenvalue(o, small).stable);
  EXPECT_FALSE(AnalyseEigenvalue(o, large).stable);
  o.gain = 0.5;
  EXPECT_TRUE(AnalyseEigenvalue(o, large).stable);
}

TEST(Discrete, ComplexEigenvalueNeverOverdamped) {
  SampledOptions o;
  const Complex l(1.0, 0.3);
  const GainBounds g = ComputeGainBounds(o, &l, 1);
  EXPECT_GT(g.k_max, 0);
  EXPECT_LT(g.k_osc, 1e-6);
}

// The growth rate of the difference equation itself, e[m+1] = e[m] - a λ (f e[m-d-1] +
// (1 - f) e[m-d]), iterated from a random start: |e| grows like ρ^m, ρ the largest root
// modulus. An independent check of the fractional-delay polynomial.
double SimulatedGrowth(double a, Complex lambda, int d, double f, int steps) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  std::vector<Complex> e(d + 2);
  for (Complex& v : e) v = {n(rng), n(rng)};  // e[m-d-1] .. e[m]
  double log_growth = 0;
  const int skip = steps / 2;
  for (int m = 0; m < steps; ++m) {
    const Complex next = e.back() - a * lambda * (f * e[0] + (1 - f) * e[1]);
    e.erase(e.begin());
    e.push_back(next);
    double norm = 0;
    for (const Complex& v : e) norm = std::max(norm, std::abs(v));
    for (Complex& v : e) v /= norm;
    if (m >= skip) log_growth += std::log(norm);
  }
  return std::exp(log_growth / (steps - skip));
}

TEST(Discrete, FractionalDelayMatchesTheDifferenceEquation) {
  for (int d : {0, 1, 2}) {
    for (double f : {0.1, 0.5, 0.9}) {
      for (const Complex lambda : {Complex(1, 0), Complex(0.8, 0.3), Complex(1.3, -0.2)}) {
        for (double k : {2.0, 6.0, 11.0}) {
          SampledOptions o;
          o.period = kT;
          o.delay = d;
          o.delay_fraction = f;
          o.gain = k;
          const RootSummary s = AnalyseEigenvalue(o, lambda);
          const double rho = SimulatedGrowth(kT * k, lambda, d, f, 4000);
          EXPECT_NEAR(s.max_modulus, rho, 2e-3 * std::max(1.0, rho))
              << "d " << d << " f " << f << " k " << k << " lambda " << lambda;
        }
      }
    }
  }
}

TEST(Discrete, FractionalDelayIsContinuousAtWholeSamples) {
  for (int d : {0, 1, 3}) {
    for (double k : {1.0, 4.0, 9.0}) {
      SampledOptions o;
      o.period = kT;
      o.gain = k;
      o.delay = d;
      const double whole = AnalyseEigenvalue(o, 1.0).max_modulus;
      o.delay_fraction = 1e-9;  // just after d samples
      EXPECT_NEAR(AnalyseEigenvalue(o, 1.0).max_modulus, whole, 1e-6) << d << " " << k;
      SampledOptions next = o;
      next.delay = d + 1;
      next.delay_fraction = 0;
      o.delay_fraction = 1 - 1e-9;  // just before d + 1
      EXPECT_NEAR(AnalyseEigenvalue(o, 1.0).max_modulus, AnalyseEigenvalue(next, 1.0).max_modulus,
                  1e-4)
          << d << " " << k;
    }
  }
  // WithLatency: whole samples and the fraction.
  SampledOptions o;
  o.period = 0.05;
  const SampledOptions w = WithLatency(o, 0.135);
  EXPECT_EQ(w.delay, 2);
  EXPECT_NEAR(w.delay_fraction, 0.7, 1e-12);
  EXPECT_EQ(WithLatency(o, 0.1).delay, 2);
  EXPECT_EQ(WithLatency(o, 0.1).delay_fraction, 0.0);
}

TEST(Discrete, DelayMarginsAgainstClosedForms) {
  // Exact calibration, from zero latency, d = 0 regime: x² - (1 - c (1 - f)) x + c f with
  // c = Tk. For 1 < c < 2 the loop is stable at L = 0 and goes unstable when c f = 1, so the
  // delay margin is exactly L = f T = 1/k.
  const Complex one(1, 0);
  for (double c : {1.2, 1.5, 1.9}) {
    SampledOptions o;
    o.period = kT;
    o.delay = 0;
    o.gain = c / kT;
    const DelayMargins m = ComputeDelayMargins(o, &one, 1, 1.0);
    EXPECT_TRUE(m.stable_now);
    EXPECT_FALSE(m.overdamped_now);  // root 1 - c < 0 at L = 0
    EXPECT_NEAR(m.stable_s, 1 / o.gain, 1e-8) << c;
    EXPECT_FALSE(m.stable_unbounded);
  }
  // c < 1: overdamped at L = 0 (roots 0 and 1 - c); the oscillation limit is where the
  // quadratic's roots meet, (1 - c (1 - f))² = 4 c f, solved here by bisection on f.
  for (double c : {0.3, 0.5, 0.8}) {  // c > 1/4: the limit is within one sample
    double lo = 0, hi = 1;
    auto disc = [c](double f) { return std::pow(1 - c * (1 - f), 2) - 4 * c * f; };
    ASSERT_GT(disc(lo), 0);
    ASSERT_LT(disc(hi), 0);
    for (int i = 0; i < 200; ++i) (disc(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
    SampledOptions o;
    o.period = kT;
    o.delay = 0;
    o.gain = c / kT;
    const DelayMargins m = ComputeDelayMargins(o, &one, 1, 1.0);
    EXPECT_TRUE(m.overdamped_now);
    EXPECT_NEAR(m.overdamped_s, lo * kT, 1e-8) << c;
    EXPECT_GT(m.stable_s, m.overdamped_s);
  }
  // The whole-sample bounds are points of the latency limits: at k = 1/T - ε the d = 1 loop
  // (L = T) is stable, so the margin from L = 0 exceeds T; at k = 1/T + ε it is below T.
  SampledOptions o;
  o.period = kT;
  o.delay = 0;
  o.gain = 1 / kT * (1 - 1e-6);
  EXPECT_GT(ComputeDelayMargins(o, &one, 1, 1.0).stable_s, kT);
  o.gain = 1 / kT * (1 + 1e-6);
  EXPECT_LT(ComputeDelayMargins(o, &one, 1, 1.0).stable_s, kT);
}

TEST(Discrete, GainLatencyMapCellsAgreeWithTheMargins) {
  SampledOptions o;
  o.period = kT;
  const Complex lambdas[3] = {{1.1, 0.0}, {0.9, 0.2}, {0.9, -0.2}};
  const GainLatencyMap m = ComputeGainLatencyMap(o, lambdas, 3, 1, 20, 20, 0, 0.3, 31);
  ASSERT_EQ(m.stable.size(), 20u * 31u);
  for (size_t i = 0; i < m.gains.size(); ++i) {
    for (size_t j = 0; j < m.latencies.size(); ++j) {
      const size_t k = j * m.gains.size() + i;
      const double lim = m.stable_latency_limit[i];
      if (std::isnan(lim)) continue;
      // Below the limit every cell is stable; just above it, unstable.
      if (m.latencies[j] < lim - 1e-9) EXPECT_TRUE(m.stable[k]) << i << " " << j;
      if (m.latencies[j] > lim + 1e-6 && m.latencies[j] < lim + kT / 64) {
        EXPECT_FALSE(m.stable[k]) << i << " " << j;
      }
      EXPECT_EQ(m.stable[k], m.max_root_modulus[k] < 1.0);
    }
  }
}

}  // namespace
}  // namespace vergence::stability
