// Number formatting of the CSV writers: shortest round-trip form and trimmed fixed form.
#include "vergence/io/csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace vergence::io {
namespace {

std::string Number(double v) {
  std::string s;
  AppendNumber(&s, v);
  return s;
}

std::string Fixed(double v, int digits) {
  std::string s;
  AppendFixed(&s, v, digits);
  return s;
}

TEST(Csv, NumberIsTheShortestFormThatRoundTrips) {
  EXPECT_EQ(Number(0.1), "0.1");  // not 0.1000000000000000055511151231257827
  EXPECT_EQ(Number(100), "100");
  EXPECT_EQ(Number(-2.5), "-2.5");
  EXPECT_EQ(Number(0), "0");
  EXPECT_EQ(Number(1e-300), "1e-300");
  EXPECT_EQ(Number(1.0 / 3), "0.3333333333333333");  // 16 digits are needed, and enough
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> mantissa(-10, 10);
  std::uniform_int_distribution<int> exponent(-200, 200);
  for (int i = 0; i < 1000; ++i) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    const std::string s = Number(v);
    EXPECT_EQ(std::stod(s), v) << s;
    EXPECT_EQ(s.find(' '), std::string::npos) << s;
  }
}

TEST(Csv, FixedTrimsTrailingZerosAndThePoint) {
  EXPECT_EQ(Fixed(1.23, 4), "1.23");
  EXPECT_EQ(Fixed(2.0, 3), "2");
  EXPECT_EQ(Fixed(12345.678, 1), "12345.7");
  EXPECT_EQ(Fixed(0.0005, 3), "0.001");  // 0.0005 is 5.000000000000000104e-4: rounds up
  EXPECT_EQ(Fixed(-1.5, 0), "-2");       // round half to even
  EXPECT_EQ(Fixed(2.5, 0), "2");
  EXPECT_EQ(Fixed(100, 2), "100");  // zeros before the point stay
  EXPECT_EQ(Fixed(1e20, 2), "100000000000000000000");
}

// Found by fuzzing (motions_csv): a value too long for fixed notation in the buffer (|v| about
// 1e30 and up with 9 digits) was written as whatever the buffer held; it is now written in the
// shortest round-trip form, which reads back to the same double.
TEST(Csv, FixedFallsBackToShortestFormForHugeValues) {
  EXPECT_EQ(Fixed(8.888e89, 9), "8.888e+89");
  EXPECT_EQ(Fixed(-1e300, 4), "-1e+300");
  EXPECT_EQ(std::stod(Fixed(1.2345678901234567e35, 9)), 1.2345678901234567e35);
}

TEST(Csv, FixedNeverWritesNegativeZero) {
  EXPECT_EQ(Fixed(-0.0001, 2), "0");
  EXPECT_EQ(Fixed(-0.0, 3), "0");
  EXPECT_EQ(Fixed(-0.4, 0), "0");
  EXPECT_EQ(Fixed(-0.006, 2), "-0.01");  // a real negative value keeps its sign
}

TEST(Csv, AppendsToWhatIsThere) {
  std::string s = "x,";
  AppendNumber(&s, 1.5);
  s += ',';
  AppendFixed(&s, 0.25, 1);
  EXPECT_EQ(s, "x,1.5,0.2");  // 0.25 is exact: half to even
}

}  // namespace
}  // namespace vergence::io
