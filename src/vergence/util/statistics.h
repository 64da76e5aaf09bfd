// Summary statistics of a sample (order statistics take the vector by value and reorder it).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace vergence::util {

// The element of rank ⌊n/2⌋ in ascending order: the median for odd n, the upper of the
// two middle elements for even n (always a sample value). NaN when `v` is empty.
double UpperMedian(std::vector<double> v);

// The median: the middle element for odd n, the mean of the two middle elements for
// even n. NaN when `v` is empty.
double Median(std::vector<double> v);

// The arithmetic mean, summed in order. NaN when `v` is empty.
double Mean(const std::vector<double>& v);

// The largest element. NaN when `v` is empty.
double Max(const std::vector<double>& v);

// The q quantile (0 <= q <= 1), linear between the order statistics of ranks ⌊q(n−1)⌋ and
// the next one. NaN when `v` is empty.
double Quantile(std::vector<double> v, double q);

// A confidence interval [lo, hi]; NaN when it could not be formed.
struct Interval {
  double lo = std::numeric_limits<double>::quiet_NaN(),
         hi = std::numeric_limits<double>::quiet_NaN();
};

// The percentile bootstrap (Efron): `resamples` resamples of the n sample indices, drawn with
// replacement (std::mt19937_64 seeded with `seed`), the statistic of each, and the (1 − level)/2
// and (1 + level)/2 quantiles (Quantile) of those values as the interval.
struct BootstrapOptions {
  int resamples = 2000;
  double level = 0.95;
  uint64_t seed = 1;
  void Check() const;  // throws InputError naming the field
};

// The percentile bootstrap interval of `statistic`, a function of the indices of one resample
// (n of them, each in 0..n−1, repeats allowed). Resamples whose statistic is not finite are left
// out; NaN bounds when n < 1 or none is finite.
Interval PercentileBootstrap(int n, const std::function<double(const std::vector<int>&)>& statistic,
                             const BootstrapOptions& options = {});

// The percentile bootstrap interval of the mean of `v`.
Interval BootstrapMean(const std::vector<double>& v, const BootstrapOptions& options = {});

}  // namespace vergence::util
