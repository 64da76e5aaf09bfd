#include "vergence/util/grid.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "vergence/util/error.h"

namespace vergence {

std::vector<std::string> Split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : text) {
    if (ch == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

double ParseDouble(const std::string& text, const std::string& what) {
  std::string t = text;
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.erase(t.begin());
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  double v = 0.0;
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (!t.empty() && *b == '+') ++b;
  auto [ptr, ec] = std::from_chars(b, e, v);
  if (t.empty() || ec != std::errc() || ptr != e) {
    throw InputError(what + ": expected a number, got '" + text + "'");
  }
  if (!std::isfinite(v)) throw InputError(what + ": expected a finite number, got '" + text + "'");
  return v;
}

std::vector<double> ParseDoubleList(const std::string& text, const std::string& what, int count) {
  std::vector<double> out;
  for (const std::string& part : Split(text, ',')) out.push_back(ParseDouble(part, what));
  if (count >= 0 && static_cast<int>(out.size()) != count) {
    throw InputError(what + ": expected " + std::to_string(count) +
                     " comma-separated numbers, got '" + text + "'");
  }
  return out;
}

GridAxis ParseGridAxis(const std::string& text, const std::string& what) {
  const std::vector<std::string> parts = Split(text, ':');
  if (parts.size() != 3) {
    throw InputError(what + ": expected MIN:MAX:N (N samples from MIN to MAX), got '" + text + "'");
  }
  GridAxis axis;
  axis.min = ParseDouble(parts[0], what + " MIN");
  axis.max = ParseDouble(parts[1], what + " MAX");
  const double n = ParseDouble(parts[2], what + " N");
  if (n != std::floor(n) || n < 1 || n > 1e8) {
    throw InputError(what + ": N must be a whole number of samples >= 1, got '" + parts[2] + "'");
  }
  axis.n = static_cast<int>(n);
  if (axis.n >= 2 && !(axis.min < axis.max)) {
    throw InputError(what + ": MIN must be less than MAX when N >= 2, got '" + text + "'");
  }
  // Value(i) computes min + (max - min) * i / (n - 1): every sample must be a finite number.
  if (axis.n >= 2 && !std::isfinite((axis.max - axis.min) * (axis.n - 1))) {
    throw InputError(what +
                     ": the range MIN:MAX is too wide to sample (its span times N - 1 "
                     "overflows a double), got '" +
                     text + "'");
  }
  if (axis.n == 1 && axis.min != axis.max) {
    throw InputError(what + ": with N = 1 give MIN equal to MAX (one sample), got '" + text + "'");
  }
  return axis;
}

std::string GridAxis::ToString() const {
  // Shortest text that reads back to the same doubles.
  char buf[80];
  char* p = std::to_chars(buf, buf + 32, min).ptr;
  *p++ = ':';
  p = std::to_chars(p, buf + 64, max).ptr;
  *p++ = ':';
  p = std::to_chars(p, buf + sizeof(buf), n).ptr;
  return std::string(buf, p);
}

}  // namespace vergence
