// The message definition parser and the CDR decoder, against payloads the real ROS 2
// writers make during the run (tests/recording/make_cdr.mjs: @foxglove/rosmsg2-serialization
// little-endian, @foxglove/cdr big-endian): every decoded value exact, with the file's
// definition and with the built-in one; messages cut short; definitions that do not parse.
#include "vergence/recording/decode.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "expect_messages.h"
#include "fixtures.h"
#include "testing/input_error.h"
#include "testing/shell.h"
#include "vergence/recording/messages.h"
#include "vergence/recording/msg_definition.h"

namespace vergence::recording {
namespace {

using vergence::testing::ExpectInputError;
using vergence::testing::Quote;
using vergence::testing::Slurp;

class Cdr : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new testing::GeneratedFolder(
        "vergence_cdr_",
        "node " + Quote(std::string(VERGENCE_SOURCE_DIR) + "/tests/recording/make_cdr.mjs"),
        "the CDR writers failed (node and the pinned npm packages: npm ci --prefix "
        "tests/recording/node)",
        "cases.json");
    cases_ = out_->json();
  }
  static void TearDownTestSuite() { delete out_; }
  void SetUp() override { ASSERT_NE(cases_, nullptr) << "no CDR payloads were written"; }

  static std::string Data(const nlohmann::json& c) {
    return Slurp(out_->dir() / (c["name"].get<std::string>() + ".cdr"));
  }
  static Topic TopicOf(const nlohmann::json& c, bool with_definition = true) {
    Topic t;
    t.name = "/" + c["name"].get<std::string>();
    t.type = c["type"];
    t.encoding = Encoding::kCdr;
    if (with_definition) t.definition = c["definition"];
    return t;
  }
  static const nlohmann::json& Case(const std::string& name) {
    for (const nlohmann::json& c : *cases_) {
      if (c["name"] == name) return c;
    }
    throw std::runtime_error("no case " + name);
  }

  static testing::GeneratedFolder* out_;
  static const nlohmann::json* cases_;
};
testing::GeneratedFolder* Cdr::out_ = nullptr;
const nlohmann::json* Cdr::cases_ = nullptr;

TEST_F(Cdr, EveryCaseDecodesToTheWrittenValues) {
  ASSERT_EQ(cases_->size(), 13u);
  for (const nlohmann::json& c : *cases_) {
    SCOPED_TRACE(c["name"].get<std::string>());
    const TopicDecoder decoder(TopicOf(c));
    testing::ExpectMessage(decoder, Data(c), c);
  }
}

TEST_F(Cdr, TheBuiltInDefinitionsReadTopicsWithoutOne) {
  for (const nlohmann::json& c : *cases_) {
    if (c["type"].get<std::string>().rfind("acme_msgs/", 0) == 0) continue;
    SCOPED_TRACE(c["name"].get<std::string>());
    const TopicDecoder decoder(TopicOf(c, false));
    testing::ExpectMessage(decoder, Data(c), c);
  }
  // A custom type has no built-in definition.
  ExpectInputError([&] { TopicDecoder(TopicOf(Case("acme_pose"), false)); },
                   "carries no definition of the type");
}

TEST_F(Cdr, AMessageCutShortNamesTheFieldAndTheOffset) {
  for (const char* name : {"pose", "tf", "image_rgb", "camera_info", "camera_info_be", "acme_tf"}) {
    SCOPED_TRACE(name);
    const nlohmann::json& c = Case(name);
    const std::string data = Data(c);
    const TopicDecoder decoder(TopicOf(c));
    // The last byte of a payload can be padding no field reads; every shorter prefix fails.
    for (size_t n = 0; n + 8 <= data.size(); ++n) {
      const std::string cut = data.substr(0, n);
      ExpectInputError([&] { testing::ExpectMessage(decoder, cut, c); },
                       "topic '/" + std::string(name) + "'");
    }
  }
  const nlohmann::json& c = Case("image_rgb");
  const std::string data = Data(c);
  const TopicDecoder decoder(TopicOf(c));
  ExpectInputError([&] { decoder.DecodeImage(data.substr(0, data.size() - 10)); },
                   "field 'data' at byte ");
  ExpectInputError([&] { decoder.DecodeImage(data.substr(0, data.size() - 10)); },
                   "bytes of array elements, " + std::to_string(33 * 17 * 3 - 10) + " left");
  const nlohmann::json& p = Case("pose");
  ExpectInputError([&] { TopicDecoder(TopicOf(p)).DecodePoseStamped(Data(p).substr(0, 40)); },
                   "field 'pose.position.y' at byte 36: expected 8 bytes of float64, 4 left");
}

TEST_F(Cdr, TheEncapsulationHeaderIsChecked) {
  const nlohmann::json& c = Case("pose");
  std::string data = Data(c);
  data[1] = 3;  // PL_CDR_LE
  ExpectInputError([&] { TopicDecoder(TopicOf(c)).DecodePoseStamped(data); },
                   "expected the CDR encapsulation header 00 01 (little-endian) or 00 00");
}

TEST_F(Cdr, ADefinitionWithoutTheKindsFieldsIsRefusedByName) {
  Topic t;
  t.name = "/pose";
  t.type = "acme_msgs/msg/PoseStamped";
  t.encoding = Encoding::kCdr;
  t.definition = "std_msgs/Header header\nfloat64 x\n" + std::string(80, '=') +
                 "\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n" +
                 std::string(80, '=') +
                 "\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
  const TopicDecoder d(t);
  const std::string data = Data(Case("pose"));
  ExpectInputError([&] { d.DecodePoseStamped(data); }, "the definition has no field 'pose'");
}

MessageDefinitions Parse(const std::string& text, const std::string& type = "pkg/Main") {
  return ParseMessageDefinition(type, text, "topic '/x'");
}

TEST(MessageDefinition, ParsesBothRosVersionsSpellings) {
  const std::string sep = std::string(80, '=') + "\n";
  const MessageDefinitions d = Parse(
      "# a comment\nHeader header   # ROS 1's std_msgs/Header\nint32 X=1\nstring S=a # not a "
      "comment\n"
      "Point[3] corners\nfloat64[<=4] weights\nuint8[] data\nstring<=8 name \"default\"\n"
      "int32 count 7\npkg/msg/Other other\n" +
          sep + "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n" + sep +
          "MSG: pkg/Point\nfloat64 x\n" + sep + "MSG: pkg/msg/Other\nduration d\nbool b\n",
      "pkg/msg/Main");
  EXPECT_EQ(d.main, "pkg/Main");
  const MessageType& m = d.Main();
  ASSERT_EQ(m.fields.size(), 7u);
  EXPECT_EQ(m.fields[0].type, "std_msgs/Header");
  EXPECT_EQ(m.fields[1].name, "corners");
  EXPECT_EQ(m.fields[1].type, "pkg/Point");
  EXPECT_EQ(m.fields[1].array, ArrayKind::kFixed);
  EXPECT_EQ(m.fields[1].array_size, 3u);
  EXPECT_EQ(m.fields[2].array, ArrayKind::kBounded);
  EXPECT_EQ(m.fields[2].array_size, 4u);
  EXPECT_EQ(m.fields[3].array, ArrayKind::kUnbounded);
  EXPECT_EQ(m.fields[3].primitive, Primitive::kUint8);
  EXPECT_EQ(m.fields[4].primitive, Primitive::kString);
  EXPECT_EQ(m.fields[4].string_bound, 8u);
  EXPECT_EQ(m.fields[5].name, "count");
  EXPECT_EQ(m.fields[6].type, "pkg/Other");
  EXPECT_EQ(d.Get("std_msgs/Header").fields[1].primitive, Primitive::kTime);
  EXPECT_EQ(d.Get("pkg/Other").fields[0].primitive, Primitive::kDuration);
  EXPECT_EQ(m.fields[1].line, 5);
}

TEST(MessageDefinition, ErrorsNameTheTypeTheLineAndWhatWasExpected) {
  const std::string sep = std::string(80, '=') + "\n";
  ExpectInputError([] { Parse("float64 x\nfoo/Bar y\n"); },
                   "topic '/x': message definition of 'pkg/Main', line 2: field 'y' has type "
                   "'foo/Bar', which the definition does not define");
  ExpectInputError([] { Parse("float64[abc] x\n"); }, "line 1: expected a count in 'float64[abc]'");
  ExpectInputError([] { Parse("float64\n"); }, "line 1: expected 'TYPE NAME', got 'float64'");
  ExpectInputError([&] { Parse("float64 x\n" + sep + "IDL: pkg/Main\n"); },
                   "line 3: expected 'MSG: pkg/Type' after a line of '='");
  ExpectInputError([] { Parse("Main m\n"); }, "field 'm' of type 'pkg/Main' contains itself");
  ExpectInputError([] { Parse("int<=3 x\n"); }, "expected 'string<=N' or 'wstring<=N'");
  ExpectInputError([] { Parse("float64 x-y\n"); }, "expected a field name");
}

TEST(Decode, Ros1AndBoundedArrays) {
  const MessageDefinitions d = Parse("time t\nstring s\nint16[<=2] v\nbool b\n");
  // ROS 1: time as two uint32, string without NUL, uint32 lengths, no alignment.
  const std::string bytes(
      "\x05\x00\x00\x00\x07\x00\x00\x00\x02\x00\x00\x00hi\x02\x00\x00\x00"
      "\xff\xff\x03\x00\x01",
      23);
  const Value v = DecodeMessage(d, WireFormat::kRos1, bytes, "/x");
  EXPECT_EQ(v.Find("t")->TimeSec(), 5);
  EXPECT_EQ(v.Find("t")->TimeNsec(), 7u);
  EXPECT_EQ(v.Find("s")->AsString(), "hi");
  EXPECT_EQ(v.Find("v")->count, 2u);
  EXPECT_EQ(v.Find("v")->AsInt(0), -1);
  EXPECT_EQ(v.Find("v")->AsInt(1), 3);
  EXPECT_EQ(v.Find("b")->AsUint(), 1u);
  EXPECT_EQ(v.Find("b")->offset, 22u);
  std::string over = bytes;
  over[14] = 3;  // three elements of a [<=2] array
  ExpectInputError([&] { DecodeMessage(d, WireFormat::kRos1, over, "/x"); },
                   "field 'v' at byte 14: expected at most 2 elements, got 3");
  std::string huge = bytes;
  huge[11] = '\x7f';  // a string length past the end
  ExpectInputError([&] { DecodeMessage(d, WireFormat::kRos1, huge, "/x"); },
                   "topic '/x' (pkg/Main): field 's' at byte 12: expected");
}

TEST(Decode, HostileDefinitionsAreRefusedBeforeTheyCostMemoryOrStack) {
  const std::string sep = "\n" + std::string(80, '=') + "\nMSG: ";
  // Types nested 150 deep.
  std::string deep = "pkg/T0 t";
  for (int i = 0; i < 150; ++i) {
    deep += sep + "pkg/T" + std::to_string(i) + "\npkg/T" + std::to_string(i + 1) + " t";
  }
  deep += sep + "pkg/T150\nuint8 x";
  ExpectInputError([&] { Parse(deep); }, "types nest 152 deep (expected at most 100)");
  // Fixed arrays of arrays of empty messages: a billion values from 1000 bytes.
  const MessageDefinitions d = Parse("pkg/A[1000] a" + sep + "pkg/A\npkg/B[1000] b" + sep +
                                     "pkg/B\npkg/C[1000] c" + sep + "pkg/C\n");
  ExpectInputError([&] { DecodeMessage(d, WireFormat::kRos1, std::string(1000, '\0'), "/x"); },
                   "values in a message of 1000 bytes");
}

}  // namespace
}  // namespace vergence::recording
