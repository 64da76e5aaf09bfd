// printf-style formatting into a std::string: the one formatter of report text, tables and
// messages (numbers in Markdown, "%.2f mm", "%.3g"), checked by the compiler against its
// arguments like printf itself.
#pragma once

#include <string>

namespace vergence::util {

// The text std::printf(format, args...) would print, whatever its length.
std::string Format(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace vergence::util
