#include "vergence/util/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

}  // namespace vergence::util
