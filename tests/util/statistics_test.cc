#include "vergence/util/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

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

}  // namespace
}  // namespace vergence::util
