// Checks that a call fails with InputError (bad input, exit code 2) and a message that
// names the problem.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <string_view>

namespace vergence::testing {

// The message of the InputError that `fn` throws, or "(no error)" when it returns. Any
// other exception propagates (and fails the test).
std::string InputErrorMessage(const std::function<void()>& fn);

// Success when `fn` throws InputError whose message contains `part`.
::testing::AssertionResult ThrowsInputError(const std::function<void()>& fn, std::string_view part);

// EXPECT_TRUE(ThrowsInputError(fn, part)), reported at the caller's line. (__builtin_FILE and
// __builtin_LINE rather than std::source_location: clang 14, the sanitized build's compiler,
// cannot build libstdc++ 12's <source_location>.)
inline void ExpectInputError(const std::function<void()>& fn, std::string_view part,
                             const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  const ::testing::AssertionResult r = ThrowsInputError(fn, part);
  if (!r) ADD_FAILURE_AT(file, line) << r.message();
}

}  // namespace vergence::testing
