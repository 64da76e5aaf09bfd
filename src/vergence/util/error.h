// Error types shared by every module.
//
// Bad input (a file that is missing or malformed, an impossible option, a degenerate
// rig) throws InputError; the command line maps it to exit code 2. The message names
// the file, line and field where known, and what was expected. A broken internal
// invariant (a bug, whatever the input) is a VERGENCE_CHECK that throws InternalError, a
// std::logic_error; the command line reports it as "internal error: ..." with exit code 1.
// The library never aborts or exits.
#pragma once

#include <stdexcept>
#include <string>

namespace vergence {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// An internal invariant does not hold: a bug in vergence, not in its input.
class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& message) : std::logic_error(message) {}
};

namespace internal {
// Throws InternalError("FILE:LINE: MESSAGE (check 'CONDITION' failed)"), FILE relative to
// the repository where it can tell.
[[noreturn]] void CheckFailed(const char* file, int line, const char* condition,
                              const std::string& message);
}  // namespace internal

// Builds "FILE:LINE: field 'FIELD': MESSAGE", leaving out the parts that are empty
// (line <= 0 means "no line").
std::string Where(const std::string& file, int line = 0, const std::string& field = "");

// Throws InputError(Where(file, line, field) + what) when `ok` is false.
void Require(bool ok, const std::string& what, const std::string& file = "", int line = 0,
             const std::string& field = "");

}  // namespace vergence

// VERGENCE_CHECK(condition, message): throws vergence::InternalError naming this file and
// line when `condition` is false. `message` (a std::string or a string literal) is evaluated
// only then, so it may build an expensive description.
#define VERGENCE_CHECK(condition, message)                                          \
  do {                                                                              \
    if (!(condition)) [[unlikely]] {                                                \
      ::vergence::internal::CheckFailed(__FILE__, __LINE__, #condition, (message)); \
    }                                                                               \
  } while (false)
