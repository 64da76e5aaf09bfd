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
        const Complex l(1.5 + 1.5 * u(rng), 2 * u(rng));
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

}  // namespace
}  // namespace vergence::stability
