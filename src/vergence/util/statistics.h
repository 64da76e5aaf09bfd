// Order statistics of a sample (the vector is taken by value and reordered).
#pragma once

#include <vector>

namespace vergence::util {

// The element of rank ⌊n/2⌋ in ascending order: the median for odd n, the upper of the
// two middle elements for even n (always a sample value). NaN when `v` is empty.
double UpperMedian(std::vector<double> v);

// The median: the middle element for odd n, the mean of the two middle elements for
// even n. NaN when `v` is empty.
double Median(std::vector<double> v);

}  // namespace vergence::util
