// Error types shared by every module.
//
// Bad input (a file that is missing or malformed, an impossible option, a degenerate
// rig) throws InputError; the command line maps it to exit code 2. The message names
// the file, line and field where known, and what was expected. The library never
// aborts or exits.
#pragma once

#include <stdexcept>
#include <string>

namespace vergence {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// Builds "FILE:LINE: field 'FIELD': MESSAGE", leaving out the parts that are empty
// (line <= 0 means "no line").
std::string Where(const std::string& file, int line = 0, const std::string& field = "");

// Throws InputError(Where(file, line, field) + what) when `ok` is false.
void Require(bool ok, const std::string& what, const std::string& file = "", int line = 0,
             const std::string& field = "");

}  // namespace vergence
