#include "vergence/util/error.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace vergence {
namespace {

TEST(VergenceCheck, PassingCheckDoesNotBuildTheMessage) {
  int built = 0;
  auto message = [&] {
    ++built;
    return std::string("expensive");
  };
  for (int i = 0; i < 10; ++i) VERGENCE_CHECK(i < 10, message());
  EXPECT_EQ(built, 0);
}

TEST(VergenceCheck, FailingCheckThrowsALogicErrorWithFileLineAndMessage) {
  int built = 0;
  auto message = [&] {
    ++built;
    return "value " + std::to_string(42) + " is odd";
  };
  const int line = __LINE__ + 2;
  try {
    VERGENCE_CHECK(42 % 2 == 1, message());
    FAIL() << "no exception";
  } catch (const InputError&) {
    FAIL() << "an internal failure must not be an InputError (exit 2)";
  } catch (const std::logic_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what, "tests/util/error_test.cc:" + std::to_string(line) +
                        ": value 42 is odd (check '42 % 2 == 1' failed)");
  }
  EXPECT_EQ(built, 1);
}

TEST(VergenceCheck, ThrowsInternalErrorAndTakesStringLiterals) {
  EXPECT_THROW(VERGENCE_CHECK(false, "literal"), InternalError);
  // Usable as a statement in an unbraced if/else.
  bool reached = false;
  if (reached)
    VERGENCE_CHECK(false, "not evaluated");
  else
    reached = true;
  EXPECT_TRUE(reached);
}

TEST(Require, StillThrowsInputErrorWithItsLocation) {
  try {
    Require(false, "expected a number", "rig.json", 3, "fx");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "rig.json:3: field 'fx': expected a number");
  }
}

}  // namespace
}  // namespace vergence
