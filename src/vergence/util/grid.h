// Sampled axes ("MIN:MAX:N": N samples from MIN to MAX inclusive) and number lists.
#pragma once

#include <string>
#include <vector>

namespace vergence {

struct GridAxis {
  double min = 0.0;
  double max = 0.0;
  int n = 1;

  // Sample i of n: min + i (max - min) / (n - 1); min when n == 1.
  double Value(int i) const { return n == 1 ? min : min + (max - min) * i / (n - 1); }
  // Distance between neighbouring samples (0 when n == 1).
  double Step() const { return n == 1 ? 0.0 : (max - min) / (n - 1); }
  std::string ToString() const;
};

// Parses "MIN:MAX:N". `what` names the option for messages (e.g. "--x").
// Requires finite numbers, an integer N >= 1, MIN < MAX when N >= 2 and MIN == MAX when
// N == 1. Throws InputError otherwise.
GridAxis ParseGridAxis(const std::string& text, const std::string& what);

// Parses a finite double; throws InputError naming `what` otherwise.
double ParseDouble(const std::string& text, const std::string& what);

// Parses a comma-separated list of exactly `count` finite doubles (count < 0: any > 0).
std::vector<double> ParseDoubleList(const std::string& text, const std::string& what,
                                    int count = -1);

// Splits on a separator character; keeps empty fields.
std::vector<std::string> Split(const std::string& text, char sep);

}  // namespace vergence
