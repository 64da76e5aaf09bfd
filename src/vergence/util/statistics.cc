#include "vergence/util/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "vergence/util/error.h"

namespace vergence::util {

double UpperMedian(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t n = v.size();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (n % 2 == 1) return *mid;
  // The lower middle element is the largest of the n/2 elements before `mid`.
  return 0.5 * (*std::max_element(v.begin(), mid) + *mid);
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double Max(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN()
                   : *std::max_element(v.begin(), v.end());
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

void BootstrapOptions::Check() const {
  Require(resamples >= 1, Param("resamples") + ": must be >= 1, got " + std::to_string(resamples));
  Require(level > 0 && level < 1, Param("level") + ": must be in (0, 1)");
}

Interval PercentileBootstrap(int n, const std::function<double(const std::vector<int>&)>& statistic,
                             const BootstrapOptions& options) {
  options.Check();
  if (n < 1) return {};
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> idx(static_cast<size_t>(n));
  std::vector<double> values;
  values.reserve(static_cast<size_t>(options.resamples));
  for (int r = 0; r < options.resamples; ++r) {
    for (int& i : idx) i = pick(rng);
    const double v = statistic(idx);
    if (std::isfinite(v)) values.push_back(v);
  }
  if (values.empty()) return {};
  const double tail = 0.5 * (1 - options.level);
  return {Quantile(values, tail), Quantile(values, 1 - tail)};
}

Interval BootstrapMean(const std::vector<double>& v, const BootstrapOptions& options) {
  return PercentileBootstrap(
      static_cast<int>(v.size()),
      [&](const std::vector<int>& idx) {
        double s = 0;
        for (int i : idx) s += v[static_cast<size_t>(i)];
        return s / static_cast<double>(idx.size());
      },
      options);
}

}  // namespace vergence::util
