// Board options for the tests: a type, its size and its square, the rest at their defaults.
#pragma once

#include "vergence/board/board.h"

namespace vergence::board::testing {

inline BoardOptions Options(const char* type, int cols, int rows, double square) {
  BoardOptions o;
  o.type = type;
  o.cols = cols;
  o.rows = rows;
  o.square = square;
  return o;
}

}  // namespace vergence::board::testing
