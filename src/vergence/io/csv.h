// Small CSV helpers: fast number formatting for large tables.
#pragma once

#include <string>

namespace vergence::io {

// Appends a double in the shortest form that round-trips ("nan" never: callers
// leave the field empty for missing values).
void AppendNumber(std::string* out, double v);

// Appends with fixed precision (digits after the point), trailing zeros trimmed.
void AppendFixed(std::string* out, double v, int digits);

}  // namespace vergence::io
