#include "input_error.h"

#include "vergence/util/error.h"

namespace vergence::testing {

std::string InputErrorMessage(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

::testing::AssertionResult ThrowsInputError(const std::function<void()>& fn,
                                            std::string_view part) {
  try {
    fn();
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find(part) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "InputError \"" << what << "\" does not contain \"" << part << "\"";
  }
  return ::testing::AssertionFailure()
         << "no InputError (expected one containing \"" << part << "\")";
}

}  // namespace vergence::testing
