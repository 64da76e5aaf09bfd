// Error types shared by every module.
//
// Bad input (a file that is missing or malformed, an impossible option, a degenerate
// rig) throws InputError; the command line maps it to exit code 2. The message names
// the file, line and field where known, and what was expected. A broken internal
// invariant (a bug, whatever the input) is a VERGENCE_CHECK that throws InternalError, a
// std::logic_error; the command line reports it as "internal error: ..." with exit code 1.
// The library never aborts or exits.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace vergence {

// Parameters. A library names its options by the field of its options struct ("world",
// "image_margin"), never by a command-line flag: the caller decides how the option is spelled.
// A message refers to a parameter through a reference, Param("world"), embedded in its text
// (a marker around the name); whoever catches the error renders each reference its own way:
//   - what() renders it as the field name itself: "world: no camera 'left'";
//   - the vergence command renders it as its flag: "--world: no camera 'left'" (apps/run.cc,
//     from the command's CLI11 options: image_margin <-> --image-margin, and a table for the
//     few that differ);
//   - the Python module renders it as the keyword argument: "world=: no camera 'left'".
// InputError(Parameter{"world"}, "no camera 'left'") is the error about one parameter: its
// message starts with the reference and parameter() names it (as for any message that starts
// with a reference and ": ", Param("world") + ": no camera 'left'"). An error about no particular
// parameter may still refer to several in its text ("lower " + Param("image_margin") + ").
struct Parameter {
  std::string name;
};

// The reference to parameter `name` inside a message: "\x1e" NAME "\x1f" (two ASCII control
// characters). NAME is letters, digits and "_.-"; the markers around anything else are not a
// reference (input text quoted into a message may hold them) and render escaped, as the four
// characters \x1e and \x1f.
std::string Param(const std::string& name);

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message);
  InputError(const Parameter& parameter, const std::string& message);

  // The parameter the error is about ("world"), or "" when it is about none in particular.
  const std::string& parameter() const { return parameter_; }
  // The message with its parameter references kept (to build another InputError from it).
  const std::string& message() const { return message_; }
  // The message with each reference replaced by name_of(NAME).
  std::string Render(const std::function<std::string(const std::string&)>& name_of) const;

 private:
  std::string message_, parameter_;
};

// Replaces each parameter reference in `message` by name_of(NAME).
std::string RenderParameters(const std::string& message,
                             const std::function<std::string(const std::string&)>& name_of);
// The message with each reference as the field name, as what() renders it: for warnings,
// which are kept in outputs (JSON, reports) and so name fields plainly.
std::string WithFieldNames(const std::string& message);

// Runs `fn`; an InputError it throws that is about no parameter becomes one about
// `parameter` (a parser that does not know which option it reads: ParseReduction for
// "projection"). Returns what `fn` returns.
template <typename F>
auto ForParameter(const std::string& parameter, F&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const InputError& e) {
    if (!e.parameter().empty()) throw;
    throw InputError(Parameter{parameter}, e.message());
  }
}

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
// Throws InputError(parameter, what) when `ok` is false.
void Require(bool ok, const Parameter& parameter, const std::string& what);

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
