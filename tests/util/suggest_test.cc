#include "vergence/util/suggest.h"

#include <gtest/gtest.h>

#include "testing/input_error.h"
#include "vergence/util/error.h"

namespace vergence::util {
namespace {

TEST(EditDistance, CountsInsertionsDeletionsSubstitutionsAndTranspositions) {
  EXPECT_EQ(EditDistance("", ""), 0u);
  EXPECT_EQ(EditDistance("abc", ""), 3u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(EditDistance("stabilty-map", "stability-map"), 1u);    // insertion
  EXPECT_EQ(EditDistance("stability-maps", "stability-map"), 1u);  // deletion
  EXPECT_EQ(EditDistance("drop9", "drop4"), 1u);                   // substitution
  EXPECT_EQ(EditDistance("sampeld", "sampled"), 1u);               // transposition
  EXPECT_EQ(EditDistance("inwrad", "inward"), 1u);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("Planar", "planar"), 0u);  // case-insensitive
  // Symmetric.
  EXPECT_EQ(EditDistance("margin", "gain-bounds"), EditDistance("gain-bounds", "margin"));
}

TEST(Suggestions, NearestFirstAndNothingFarAway) {
  const std::vector<std::string> commands = {"stability-map", "compare-bounds", "gain-bounds",
                                             "margin",        "servo",          "validate"};
  EXPECT_EQ(Suggestions("stabilty-map", commands), std::vector<std::string>{"stability-map"});
  EXPECT_EQ(Suggestions("gain-bound", commands), std::vector<std::string>{"gain-bounds"});
  EXPECT_EQ(Suggestions("stab", commands), std::vector<std::string>{"stability-map"});  // prefix
  EXPECT_TRUE(Suggestions("calibrate", commands).empty());
  EXPECT_TRUE(Suggestions("servo", commands).empty());  // a candidate itself
  EXPECT_TRUE(Suggestions("", commands).empty());
  EXPECT_TRUE(Suggestions("x", {"y", "z"}).empty());  // one letter is not a typo of another
  // Nearest first (ties in the candidates' order), at most four.
  const auto drops = Suggestions("drop9", {"full", "drop1", "drop2", "drop3", "drop4", "drops"});
  EXPECT_EQ(drops.size(), 4u);  // drop1..drop4, not "drops" (distance 1 but after them)
  EXPECT_EQ(drops.front(), "drop1");
  EXPECT_EQ(drops.back(), "drop4");
  EXPECT_EQ(Suggestions("rop", {"drop", "rope", "xyz"}),
            (std::vector<std::string>{"drop", "rope"}));
}

TEST(DidYouMean, Phrases) {
  EXPECT_EQ(DidYouMean("sampeld", {"continuous", "sampled"}), "; did you mean 'sampled'?");
  EXPECT_EQ(DidYouMean("rop", {"drop", "rope"}), "; did you mean 'drop' or 'rope'?");
  EXPECT_EQ(DidYouMean("zzzzzz", {"continuous", "sampled"}), "");
  EXPECT_EQ(OneOf({"a"}), "a");
  EXPECT_EQ(OneOf({"a", "b", "c"}), "a, b or c");
}

TEST(ParseChoice, ReturnsTheIndexOrNamesTheFieldTheChoicesAndTheNearest) {
  EXPECT_EQ(ParseChoice("model", "sampled", {"continuous", "sampled"}), 1u);
  EXPECT_EQ(testing::InputErrorMessage([] {
              ParseChoice("model", "sampeld", {"continuous", "sampled"});
            }),
            "model: expected continuous or sampled, got 'sampeld'; did you mean 'sampled'?");
  EXPECT_EQ(testing::InputErrorMessage([] {
              ParseChoice("", "qq", {"continuous", "sampled"});
            }),
            "expected continuous or sampled, got 'qq'");
}

}  // namespace
}  // namespace vergence::util
