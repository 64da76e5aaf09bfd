#include "vergence/io/rig_json.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "testing/input_error.h"
#include "vergence/geometry/camera.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::io {
namespace {

using nlohmann::json;

json TwoCameraDoc() {
  json doc = ParseJson(R"({
    "format": "vergence.rig/1", "units": "m", "site": "lab 3",
    "cameras": [
      {"name": "left", "image_size": [640, 480],
       "K": [[961.5, 0, 320], [0, 961.5, 240], [0, 0, 1]], "distortion": [-0.1, 0.01, 0, 0, 0],
       "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "c": [-0.15, 0, 0], "serial": "A1"},
      {"name": "right", "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "c": [0.15, 0, 0]}
    ]})",
                       "test");
  return doc;
}

TEST(RigJson, ParsesCamerasInOrder) {
  const geometry::Rig rig = RigFromJson(TwoCameraDoc(), "test");
  ASSERT_EQ(rig.cameras.size(), 2u);
  EXPECT_EQ(rig.cameras[0].name, "left");
  EXPECT_EQ(rig.cameras[0].width, 640);
  EXPECT_DOUBLE_EQ(rig.cameras[0].K(0, 0), 961.5);
  EXPECT_DOUBLE_EQ(rig.cameras[0].distortion[0], -0.1);
  EXPECT_DOUBLE_EQ(rig.cameras[1].c.x(), 0.15);
  EXPECT_TRUE(rig.cameras[1].has_extrinsics);
  EXPECT_FALSE(rig.cameras[1].has_intrinsics);
}

TEST(RigJson, RoundTripKeepsUnknownKeys) {
  const json doc = TwoCameraDoc();
  const geometry::Rig rig = RigFromJson(doc, "test");
  const json out = RigToJson(rig, &doc);
  EXPECT_EQ(out["site"], "lab 3");
  EXPECT_EQ(out["cameras"][0]["serial"], "A1");
  const geometry::Rig back = RigFromJson(out, "test");
  EXPECT_EQ(back.cameras[0].K, rig.cameras[0].K);
  EXPECT_EQ(back.cameras[1].c, rig.cameras[1].c);
}

TEST(RigJson, ErrorsNameTheField) {
  json doc = TwoCameraDoc();
  doc["cameras"][1]["R"][2][2] = "x";
  testing::ExpectInputError([&] { RigFromJson(doc, "rig.json"); }, "cameras[1].R[2][2]");
  doc = TwoCameraDoc();
  doc["format"] = "other/2";
  testing::ExpectInputError([&] { RigFromJson(doc, "rig.json"); }, "format");
  doc = TwoCameraDoc();
  doc["cameras"][0].erase("c");
  testing::ExpectInputError([&] { RigFromJson(doc, "rig.json"); }, "no \"c\"");
}

TEST(RigJson, MalformedJsonNamesFile) {
  const std::string msg =
      testing::InputErrorMessage([] { ParseJson("{\"format\": ", "bad.json"); });
  EXPECT_NE(msg.find("bad.json"), std::string::npos);
  EXPECT_NE(msg.find("not valid JSON"), std::string::npos);
  // A key named twice is refused with its path (nlohmann alone keeps the last silently);
  // comments and unknown keys are accepted.
  testing::ExpectInputError(
      [] { ParseJson(R"({"cameras": [{"name": "a", "K": [], "name": "b"}]})", "dup.json"); },
      "dup.json: field 'cameras[0].name': duplicate key");
  testing::ExpectInputError([] { ParseJson(R"({"a": 1, "a": 1})", "dup.json"); }, "field 'a'");
  // The path names array elements by index (it said 'a.c.d' for this).
  testing::ExpectInputError(
      [] { ParseJson(R"({"a": [1, {"b": [2]}, {"c": [0, {"d": 1, "d": 2}]}]})", "dup.json"); },
      "dup.json: field 'a[2].c[1].d': duplicate key");
  testing::ExpectInputError([] { ParseJson(R"({"c": [1e999, 0, 0]})", "big.json"); },
                            "big.json: not valid JSON (number overflow parsing '1e999'; every "
                            "number must be finite)");
  EXPECT_EQ(ParseJson("{\n  // a comment\n  \"a\": {\"b\": 1}, \"x\": 2\n}", "ok.json")["a"]["b"],
            1);
  EXPECT_NE(testing::InputErrorMessage([] {
              ParseJson("{\n\"a\": 1,\n}", "line.json");
            }).find("line.json:3:"),
            std::string::npos);
}

TEST(RigJson, ValidationRejectsNonOrthonormalAndCoincident) {
  json doc = TwoCameraDoc();
  doc["cameras"][0]["R"][0][0] = 1.1;
  geometry::Rig rig = RigFromJson(doc, "r.json");
  testing::ExpectInputError([&] { geometry::ValidateRig(rig, "r.json"); }, "orthonormal");
  doc = TwoCameraDoc();
  doc["cameras"][1]["c"] = {-0.15, 0, 0};
  rig = RigFromJson(doc, "r.json");
  testing::ExpectInputError([&] { geometry::ValidateRig(rig, "r.json"); }, "coincident");
  doc = TwoCameraDoc();
  doc["cameras"][0]["R"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}};  // reflection
  rig = RigFromJson(doc, "r.json");
  testing::ExpectInputError([&] { geometry::ValidateRig(rig, "r.json"); }, "det R");
}

TEST(RigJson, IntrinsicsOnlyRigIsValidWhenExtrinsicsNotRequired) {
  json doc = TwoCameraDoc();
  for (auto& c : doc["cameras"]) {
    c.erase("R");
    c.erase("c");
  }
  const geometry::Rig rig = RigFromJson(doc, "i.json");
  EXPECT_FALSE(rig.cameras[0].has_extrinsics);
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  EXPECT_NO_THROW(geometry::ValidateRig(rig, "i.json", check));
  EXPECT_THROW(geometry::ValidateRig(rig, "i.json"), InputError);
}

TEST(RigJson, ReadsTheRealRecordingIntrinsics) {
  // data/real is the recording made by others (fairo-eyehandcal-3cam), committed as is.
  const std::string path = std::string(VERGENCE_SOURCE_DIR) + "/data/real/intrinsics.json";
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  const RigFile f = ReadVergenceRig(path, check);
  ASSERT_EQ(f.rig.cameras.size(), 3u);
  EXPECT_EQ(f.rig.cameras[2].name, "cam2");
  EXPECT_NEAR(f.rig.cameras[0].K(0, 0), 601.3736572265625, 1e-9);
}

TEST(AtomicFile, WriteLeavesNoTemporaryAndFailsInMissingFolder) {
  const auto dir = std::filesystem::temp_directory_path() / "vergence_atomic_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WriteFileAtomic((dir / "a.txt").string(), "hello");
  EXPECT_EQ(ReadFile((dir / "a.txt").string()), "hello");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            1);
  EXPECT_THROW(WriteFileAtomic((dir / "nope" / "b.txt").string(), "x"), InputError);
  EXPECT_THROW(ReadFile((dir / "missing.txt").string()), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vergence::io
