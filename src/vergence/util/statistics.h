// Summary statistics of a sample (order statistics take the vector by value and reorder it).
#pragma once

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

}  // namespace vergence::util
