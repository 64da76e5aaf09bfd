// Grid axes and number lists (util/grid.h) against hand-computed values.
#include "vergence/util/grid.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/input_error.h"

namespace vergence {
namespace {

TEST(Grid, AxisSamplesIncludeBothEnds) {
  const GridAxis a = ParseGridAxis("-3:3:241", "x");
  EXPECT_EQ(a.n, 241);
  EXPECT_DOUBLE_EQ(a.Value(0), -3);
  EXPECT_DOUBLE_EQ(a.Value(240), 3);
  EXPECT_DOUBLE_EQ(a.Value(120), 0);
  EXPECT_DOUBLE_EQ(a.Step(), 0.025);
  const GridAxis one = ParseGridAxis("0.5:0.5:1", "y");
  EXPECT_EQ(one.Value(0), 0.5);
  EXPECT_EQ(one.Step(), 0);
}

TEST(Grid, BadAxesNameTheOptionAndTheProblem) {
  testing::ExpectInputError([] { ParseGridAxis("1:0:3", "x"); }, "MIN must be less");
  testing::ExpectInputError([] { ParseGridAxis("0:1:0", "x"); }, "x");
  testing::ExpectInputError([] { ParseGridAxis("0:1:2.5", "x"); }, "x");
  testing::ExpectInputError([] { ParseGridAxis("0:nan:3", "z"); }, "z");
  testing::ExpectInputError([] { ParseGridAxis("0:1", "x"); }, "x");
  // Found by the grid_spec fuzz target: a finite range whose samples overflow.
  testing::ExpectInputError([] { ParseGridAxis(" 1e-3 :1e+308: 3 ", "x"); }, "too wide");
  testing::ExpectInputError([] { ParseGridAxis("-1e308:1e308:2", "x"); }, "too wide");
  const GridAxis wide = ParseGridAxis("-1e300:1e300:101", "x");
  EXPECT_TRUE(std::isfinite(wide.Value(100)) && std::isfinite(wide.Step()));
}

TEST(Grid, NumbersAndLists) {
  EXPECT_DOUBLE_EQ(ParseDouble("-1.5e-3", "v"), -1.5e-3);
  testing::ExpectInputError([] { ParseDouble("1.5x", "v"); }, "v");
  testing::ExpectInputError([] { ParseDouble("inf", "v"); }, "v");
  EXPECT_EQ(ParseDoubleList("1,2,3", "p", 3), (std::vector<double>{1, 2, 3}));
  testing::ExpectInputError([] { ParseDoubleList("1,2", "p", 3); }, "p");
  EXPECT_EQ(Split("a,,b", ','), (std::vector<std::string>{"a", "", "b"}));
}

}  // namespace
}  // namespace vergence
