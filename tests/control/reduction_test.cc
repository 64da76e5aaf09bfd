// Reductions Π (control/reduction.h): names, dropped rows, and the refusal of others.
#include "vergence/control/reduction.h"

#include <gtest/gtest.h>

#include "testing/input_error.h"

namespace vergence::control {
namespace {

TEST(Reduction, NamesRoundTripAndDropTheDocumentedRow) {
  const std::pair<const char*, int> expected[] = {{"drop1", 0}, {"drop2", 1},     {"drop3", 2},
                                                  {"drop4", 3}, {"position", -1}, {"full", -1}};
  for (const auto& [name, row] : expected) {
    const Reduction r = ParseReduction(name);
    EXPECT_EQ(ToString(r), name);
    EXPECT_EQ(DroppedRow(r), row) << name;
    EXPECT_EQ(TriangulationDropRow(r), row) << name;
  }
}

TEST(Reduction, UnknownNamesAreInputErrorsWithoutAFlag) {
  const std::string msg = testing::InputErrorMessage([] { ParseReduction("drop9"); });
  EXPECT_NE(msg.find("expected drop1, drop2, drop3, drop4, position or full, got 'drop9'"),
            std::string::npos)
      << msg;
  EXPECT_EQ(msg.find("--"), std::string::npos) << msg;
}

}  // namespace
}  // namespace vergence::control
