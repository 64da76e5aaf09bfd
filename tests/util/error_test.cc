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

TEST(InputErrorParameter, WhatRendersTheFieldNameAndCatchersTheirOwnSpelling) {
  const InputError e(Parameter{"image_margin"}, "must be >= 0, got -3");
  EXPECT_EQ(e.parameter(), "image_margin");
  EXPECT_STREQ(e.what(), "image_margin: must be >= 0, got -3");
  const auto flag = [](const std::string& name) {
    std::string f = "--" + name;
    for (char& c : f) c = c == '_' ? '-' : c;
    return f;
  };
  EXPECT_EQ(e.Render(flag), "--image-margin: must be >= 0, got -3");
  EXPECT_EQ(e.Render([](const std::string& n) { return n + "="; }),
            "image_margin=: must be >= 0, got -3");
}

TEST(InputErrorParameter, AMessageMayReferToSeveralParametersAndNeedNotBeAboutOne) {
  const InputError e("no pose in the box; lower " + Param("image_margin") + " or " +
                     Param("min_cameras"));
  EXPECT_EQ(e.parameter(), "");
  EXPECT_STREQ(e.what(), "no pose in the box; lower image_margin or min_cameras");
  EXPECT_EQ(InputError(Param("rate") + ": must be > 0").parameter(), "rate");
  EXPECT_EQ(InputError(Param("rate") + " must be > 0").parameter(), "");
  EXPECT_EQ(e.Render([](const std::string& n) { return "<" + n + ">"; }),
            "no pose in the box; lower <image_margin> or <min_cameras>");
  // Text without references is kept as it is; a stray marker is shown escaped.
  EXPECT_STREQ(InputError("a {b} c").what(), "a {b} c");
  EXPECT_STREQ(InputError("odd \x1e tail").what(), "odd \\x1e tail");
}

TEST(InputErrorParameter, MarkerCharactersInQuotedInputAreNoReference) {
  // Input text quoted into a message may hold the marker characters: they must not swallow
  // the message, name a parameter, or leave the message empty.
  const std::string input = std::string("\x1e") + "=1,\x1f";
  const InputError whole(input);
  EXPECT_EQ(whole.parameter(), "");
  EXPECT_STREQ(whole.what(), "\\x1e=1,\\x1f");
  const InputError quoted("expected CAM.PARAM=VALUE, got '" + input + "'");
  EXPECT_STREQ(quoted.what(), "expected CAM.PARAM=VALUE, got '\\x1e=1,\\x1f'");
  // A stray marker before a real reference leaves the reference intact.
  const InputError mixed(Param("rate") + ": bad '\x1e' for " + Param("world") + " \x1f");
  EXPECT_EQ(mixed.parameter(), "rate");
  EXPECT_STREQ(mixed.what(), "rate: bad '\\x1e' for world \\x1f");
  EXPECT_STREQ(InputError(std::string("\x1e\x1f: x")).what(), "\\x1e\\x1f: x");
  // Other control characters from the input render escaped too: a NUL would end what().
  const InputError nul(std::string("\0\0left.f", 8) + ": expected a number\n\tgot \x7f\r");
  EXPECT_STREQ(nul.what(), "\\x00\\x00left.f: expected a number\n\tgot \\x7f\\x0d");
}

TEST(InputErrorParameter, ForParameterNamesTheParameterOfAnErrorAboutNone) {
  try {
    ForParameter("projection", []() -> int { throw InputError("unknown reduction 'x'"); });
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "projection");
    EXPECT_STREQ(e.what(), "projection: unknown reduction 'x'");
  }
  // An error that already names its parameter keeps it.
  try {
    ForParameter("projection", [] { Require(false, Parameter{"rows"}, "expected 4"); });
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "rows");
    EXPECT_STREQ(e.what(), "rows: expected 4");
  }
  EXPECT_EQ(ForParameter("projection", [] { return 7; }), 7);
}

}  // namespace
}  // namespace vergence
