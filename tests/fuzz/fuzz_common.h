// Shared by the libFuzzer targets (tests/fuzz/, scripts/fuzz.sh).
//
// Every target feeds the fuzzer's bytes to one parser of user text and checks more than
// "no crash":
//   - a rejection is a vergence::InputError with a non-empty message (RunParser); any other
//     exception escapes, std::terminate aborts, and libFuzzer records the input as a crash;
//   - an accepted input is written back (with the library's writer where it has one) and
//     read again, and must give the same object (FUZZ_CHECK aborts with a message if not).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "vergence/util/error.h"

// Aborts (a libFuzzer crash) with the condition and a description when `cond` is false.
#define FUZZ_CHECK(cond, what)                                                              \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK(%s) failed: %s\n", __FILE__, __LINE__, #cond, \
                   std::string(what).c_str());                                              \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)

namespace vergence::fuzz {

// Runs `parse`; an InputError must carry a message, every other exception is a finding.
template <class F>
void RunParser(F&& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    FUZZ_CHECK(e.what() != nullptr && e.what()[0] != '\0', "InputError without a message");
  }
}

inline std::string Text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Equal, or both NaN, or within `tol` (absolute) plus a relative part of 1e-12.
inline bool Near(double a, double b, double tol = 0.0) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b || std::abs(a - b) <= tol + 1e-12 * std::max(std::abs(a), std::abs(b));
}

// A file of the source tree (the paper rig the spec parsers are checked against).
inline std::string SourceFile(const std::string& relative) {
  std::ifstream in(std::string(VERGENCE_SOURCE_DIR) + "/" + relative, std::ios::binary);
  FUZZ_CHECK(in.good(), "cannot read " + relative);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace vergence::fuzz
