#include "vergence/util/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "vergence/util/error.h"

namespace vergence::util {
namespace {

TEST(Median, OddCountIsTheMiddleElement) {
  EXPECT_EQ(Median({5.0}), 5.0);
  EXPECT_EQ(Median({3.0, -1.0, 7.0}), 3.0);
  EXPECT_EQ(Median({9.0, 1.0, 4.0, 4.0, 2.0}), 4.0);
}

TEST(Median, EvenCountIsTheMeanOfTheTwoMiddleElements) {
  EXPECT_EQ(Median({1.0, 2.0}), 1.5);
  EXPECT_EQ(Median({10.0, -2.0, 4.0, 0.0}), 2.0);  // sorted -2 0 4 10
}

TEST(UpperMedian, IsTheElementOfRankHalfN) {
  EXPECT_EQ(UpperMedian({3.0, -1.0, 7.0}), 3.0);
  EXPECT_EQ(UpperMedian({10.0, -2.0, 4.0, 0.0}), 4.0);  // sorted -2 0 4 10: index 2
  EXPECT_EQ(UpperMedian({2.0, 1.0}), 2.0);
}

TEST(Median, EmptyIsNan) {
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_TRUE(std::isnan(UpperMedian({})));
}

TEST(Median, MatchesSortingOnRandomSamples) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int n = 1; n < 40; ++n) {
    std::vector<double> v(n);
    for (double& x : v) x = u(rng);
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    const double want = n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
    EXPECT_EQ(Median(v), want) << n;
    EXPECT_EQ(UpperMedian(v), s[n / 2]) << n;
  }
}

TEST(MeanMaxQuantile, EmptyIsNaN) {
  EXPECT_TRUE(std::isnan(Mean({})));
  EXPECT_TRUE(std::isnan(Max({})));
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

TEST(MeanMaxQuantile, SmallSamples) {
  EXPECT_EQ(Mean({1.0, 2.0, 6.0}), 3.0);
  EXPECT_EQ(Max({1.0, -2.0, 6.0, 4.0}), 6.0);
  const std::vector<double> v = {4.0, 0.0, 2.0, 10.0, 6.0};  // sorted 0 2 4 6 10
  EXPECT_EQ(Quantile(v, 0.0), 0.0);
  EXPECT_EQ(Quantile(v, 1.0), 10.0);
  EXPECT_EQ(Quantile(v, 0.5), 4.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.1), 0.8);    // rank 0.4: 0 + 0.4 · 2
  EXPECT_DOUBLE_EQ(Quantile(v, 0.875), 8.0);  // rank 3.5: between 6 and 10
  EXPECT_EQ(Quantile({7.0}, 0.3), 7.0);
}

TEST(PercentileBootstrap, ConstantSampleGivesAZeroWidthInterval) {
  const Interval ci = BootstrapMean(std::vector<double>(12, 2.5));
  EXPECT_EQ(ci.lo, 2.5);
  EXPECT_EQ(ci.hi, 2.5);
}

TEST(PercentileBootstrap, EmptySampleOrNoFiniteStatisticIsNaN) {
  const Interval empty = BootstrapMean({});
  EXPECT_TRUE(std::isnan(empty.lo) && std::isnan(empty.hi));
  const Interval none = PercentileBootstrap(5, [](const std::vector<int>&) { return NAN; });
  EXPECT_TRUE(std::isnan(none.lo) && std::isnan(none.hi));
}

TEST(PercentileBootstrap, RefusesBadOptions) {
  BootstrapOptions o;
  o.resamples = 0;
  EXPECT_THROW(BootstrapMean({1.0, 2.0}, o), InputError);
  o = {};
  o.level = 1.0;
  EXPECT_THROW(BootstrapMean({1.0, 2.0}, o), InputError);
}

// The interval of the mean of a normal sample: its half-width near the closed form z σ̂/√n (the
// bootstrap's standard error of the mean is σ̂_ML/√n, σ̂_ML the 1/n standard deviation), and over
// many samples it covers the true mean in about 95 % of them.
TEST(PercentileBootstrap, MeanOfANormalSampleHasTheNormalWidthAndCoverage) {
  constexpr double kMean = 5.0, kSigma = 2.0;
  constexpr int kN = 40, kSamples = 400;
  constexpr double kWidthTol = 0.12;  // relative, for 2000 resamples and the sample's skew
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(kMean, kSigma);
  int covered = 0;
  double width_ratio = 0;
  for (int t = 0; t < kSamples; ++t) {
    std::vector<double> v(kN);
    for (double& x : v) x = normal(rng);
    BootstrapOptions o;
    o.seed = 100 + static_cast<uint64_t>(t);
    const Interval ci = BootstrapMean(v, o);
    const double m = Mean(v);
    double ss = 0;
    for (double x : v) ss += (x - m) * (x - m);
    const double half = 1.959964 * std::sqrt(ss / kN) / std::sqrt(static_cast<double>(kN));
    width_ratio += (ci.hi - ci.lo) / (2 * half);
    EXPECT_NEAR(ci.hi - ci.lo, 2 * half, kWidthTol * 2 * half) << "sample " << t;
    covered += ci.lo <= kMean && kMean <= ci.hi;
  }
  EXPECT_NEAR(width_ratio / kSamples, 1.0, 0.02);
  // 400 samples: the binomial standard error of a 95 % coverage is 1.1 %.
  EXPECT_GE(covered, 0.91 * kSamples);
  EXPECT_LE(covered, 0.98 * kSamples);
}

// A statistic of paired values (a ratio of means, as the planner's evidence forms) resamples the
// pairs together: with y = 2 x exactly, every resample's ratio is 2.
TEST(PercentileBootstrap, PairedRatioOfExactMultiplesIsExact) {
  const std::vector<double> x = {1.0, 3.0, 0.5, 7.0, 2.0};
  const Interval ci = PercentileBootstrap(5, [&](const std::vector<int>& idx) {
    double sx = 0, sy = 0;
    for (int i : idx) sx += x[i], sy += 2 * x[i];
    return sy / sx;
  });
  EXPECT_DOUBLE_EQ(ci.lo, 2.0);
  EXPECT_DOUBLE_EQ(ci.hi, 2.0);
}

}  // namespace
}  // namespace vergence::util
