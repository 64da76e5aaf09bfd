// The covariance document (io/covariance_json.h): what calibrate writes is read back, and
// malformed documents name the field.
#include "vergence/io/covariance_json.h"

#include <gtest/gtest.h>

#include "testing/input_error.h"

namespace vergence::io {
namespace {

TEST(CovarianceJson, ReadsNamesAndMatrix) {
  const auto doc = nlohmann::json::parse(
      R"({"covariance": {"parameters": ["left.rx", "tool.x"], "matrix": [[4, 1], [1, 9]]}})");
  const geometry::RigCovariance c = CovarianceFromJson(doc, "c.json");
  ASSERT_EQ(c.parameters.size(), 2u);
  EXPECT_EQ(c.parameters[1], "tool.x");
  EXPECT_EQ(c.matrix(0, 1), 1);
  EXPECT_EQ(c.matrix(1, 1), 9);
}

TEST(CovarianceJson, MalformedDocumentsNameTheField) {
  auto err = [](const char* text) {
    return testing::InputErrorMessage(
        [&] { CovarianceFromJson(nlohmann::json::parse(text), "c.json"); });
  };
  EXPECT_NE(err(R"({"cameras": []})").find("c.json: field 'covariance'"), std::string::npos);
  EXPECT_NE(err(R"({"covariance": {"parameters": ["a"], "matrix": [[1], [2]]}})")
                .find("covariance.matrix"),
            std::string::npos);
  EXPECT_NE(err(R"({"covariance": {"parameters": ["a", "b"], "matrix": [[1, 2], [3, 1]]}})")
                .find("symmetric"),
            std::string::npos);
  EXPECT_NE(err(R"({"covariance": {"parameters": ["a"], "matrix": [["x"]]}})")
                .find("covariance.matrix[0][0]"),
            std::string::npos);
  EXPECT_NE(
      err(R"({"covariance": {"parameters": [1], "matrix": [[1]]}})").find("covariance.parameters"),
      std::string::npos);
}

}  // namespace
}  // namespace vergence::io
