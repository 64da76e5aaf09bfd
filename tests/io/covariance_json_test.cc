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

// Found by the hostile-input table (tests/reliability/hostile_inputs.py): a symmetric matrix with a
// negative eigenvalue was accepted and the draws clipped it to 0 silently; a name of a camera the
// rig does not have ("middle.rx") was carried as if it were a tool point.
TEST(CovarianceJson, RefusesMatricesThatAreNotPositiveSemiDefiniteAndUnknownCameras) {
  auto err = [](const char* text, const geometry::Rig* rig = nullptr) {
    return testing::InputErrorMessage(
        [&] { CovarianceFromJson(nlohmann::json::parse(text), "c.json", rig); });
  };
  EXPECT_EQ(err(R"({"covariance": {"parameters": ["a", "b"], "matrix": [[1, 2], [2, 1]]}})"),
            "c.json: field 'covariance.matrix': the covariance matrix must be positive "
            "semi-definite (smallest eigenvalue -1.000000, largest 3.000000)");
  // Singular (rank 1) and exactly semi-definite: accepted.
  EXPECT_NO_THROW(CovarianceFromJson(
      nlohmann::json::parse(
          R"({"covariance": {"parameters": ["a", "b"], "matrix": [[1, 1], [1, 1]]}})"),
      "c.json"));
  geometry::Rig rig;
  rig.cameras.resize(2);
  rig.cameras[0].name = "left";
  rig.cameras[1].name = "right";
  const char* doc =
      R"({"covariance": {"parameters": ["left.rx", "middle.rx", "tool.x", "tool2.z", "right.k1"],
                          "matrix": [[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 1, 0, 0],
                                     [0, 0, 0, 1, 0], [0, 0, 0, 0, 1]]}})";
  EXPECT_EQ(err(doc, &rig),
            "c.json: field 'covariance.parameters[1]': 'middle.rx' names no camera of the rig");
  EXPECT_NO_THROW(CovarianceFromJson(nlohmann::json::parse(doc), "c.json"));  // no rig: carried
  std::string known = doc;
  known.replace(known.find("middle"), 6, "right");
  EXPECT_NO_THROW(CovarianceFromJson(nlohmann::json::parse(known), "c.json", &rig));
}

}  // namespace
}  // namespace vergence::io
