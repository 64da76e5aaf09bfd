// The ROS 1 bag reader against bags the real writer makes during the run (Debian
// python3-rosbag: tests/recording/make_ros1_bag.py), uncompressed, bz2 and lz4: topics,
// types, counts, record times and every decoded value (doubles bit-exact, image bytes exact);
// bags cut off while the writer had them open, a closed bag cut short, and corrupt records.
#include "vergence/recording/ros1_bag.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "expect_messages.h"
#include "fixtures.h"
#include "testing/input_error.h"
#include "testing/shell.h"
#include "vergence/recording/messages.h"
#include "vergence/util/error.h"

namespace vergence::recording {
namespace {

using vergence::testing::ExpectInputError;
using vergence::testing::Quote;
using vergence::testing::Slurp;

class Ros1Bag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new testing::GeneratedFolder(
        "vergence_ros1_bag_",
        "/usr/bin/python3 " +
            Quote(std::string(VERGENCE_SOURCE_DIR) + "/tests/recording/make_ros1_bag.py"),
        "the ROS 1 bag writer failed (python3-rosbag, python3-tf2-msgs, python3-sensor-msgs, "
        "python3-geometry-msgs: scripts/setup-deps.sh)",
        "expected.json");
    expected_ = out_->json();
  }
  static void TearDownTestSuite() { delete out_; }
  void SetUp() override { ASSERT_NE(expected_, nullptr) << "no bags were written"; }

  static std::string Path(const std::string& name) { return (out_->dir() / name).string(); }
  static const nlohmann::json& Expected() { return *expected_; }

  // Reads every message, checking each against the expected list in order; returns the count.
  static size_t ReadAll(Container& bag, size_t limit = SIZE_MAX) {
    std::map<int, TopicDecoder> decoders;
    Message m;
    size_t n = 0;
    const nlohmann::json& all = Expected()["messages"];
    while (bag.Next(&m)) {
      EXPECT_LT(n, std::min(limit, all.size()));
      if (n >= all.size()) break;
      const nlohmann::json& e = all[n];
      const Topic& topic = bag.Topics().at(m.topic);
      EXPECT_EQ(topic.name, e["topic"].get<std::string>()) << "message " << n;
      EXPECT_EQ(topic.type, e["type"].get<std::string>());
      EXPECT_EQ(m.log_time_ns, testing::Int(e["time_ns"]));
      if (!decoders.count(m.topic)) decoders.emplace(m.topic, TopicDecoder(topic));
      SCOPED_TRACE("message " + std::to_string(n) + " on " + topic.name);
      testing::ExpectMessage(decoders.at(m.topic), m.data, e);
      ++n;
    }
    return n;
  }

  static testing::GeneratedFolder* out_;
  static const nlohmann::json* expected_;
};
testing::GeneratedFolder* Ros1Bag::out_ = nullptr;
const nlohmann::json* Ros1Bag::expected_ = nullptr;

// The offset of the first record after the bag header (the first chunk).
size_t FirstChunk(const std::string& bag) {
  const size_t header = 13;
  std::uint32_t hlen, dlen;
  std::memcpy(&hlen, bag.data() + header, 4);
  std::memcpy(&dlen, bag.data() + header + 4 + hlen, 4);
  return header + 8 + hlen + dlen;
}

TEST_F(Ros1Bag, ReadsEveryMessageOfEachCompression) {
  for (const char* c : {"none", "bz2", "lz4"}) {
    SCOPED_TRACE(c);
    const std::unique_ptr<Container> bag = OpenRos1Bag(Path(std::string(c) + ".bag"));
    EXPECT_EQ(bag->Kind(), "ros1-bag");
    const nlohmann::json& topics = Expected()["topics"];
    ASSERT_EQ(bag->Topics().size(), topics.size());
    for (const Topic& t : bag->Topics()) {
      ASSERT_TRUE(topics.contains(t.name)) << t.name;
      EXPECT_EQ(t.type, topics[t.name]["type"].get<std::string>());
      EXPECT_EQ(t.message_count, topics[t.name]["count"].get<std::uint64_t>()) << t.name;
      EXPECT_EQ(t.encoding, Encoding::kRos1);
      EXPECT_FALSE(t.definition.empty());
    }
    EXPECT_EQ(ReadAll(*bag), Expected()["messages"].size());
    EXPECT_TRUE(bag->Notices().empty());
  }
}

TEST_F(Ros1Bag, MessageOffsetsPointAtTheirRecordsInAnUncompressedBag) {
  const std::string bytes = Slurp(Path("none.bag"));
  const std::unique_ptr<Container> bag = OpenRos1Bag(Path("none.bag"));
  Message m;
  size_t n = 0;
  while (bag->Next(&m)) {
    // The record: header length, header, data length, then the data the message views.
    std::uint32_t hlen, dlen;
    ASSERT_LT(m.offset + 4, bytes.size());
    std::memcpy(&hlen, bytes.data() + m.offset, 4);
    std::memcpy(&dlen, bytes.data() + m.offset + 4 + hlen, 4);
    EXPECT_EQ(dlen, m.data.size());
    EXPECT_EQ(bytes.compare(m.offset + 8 + hlen, dlen, m.data), 0) << "message " << n;
    ++n;
  }
  EXPECT_EQ(n, Expected()["messages"].size());
}

TEST_F(Ros1Bag, ABagCutOffWhileOpenIsRefusedOrReadToItsLastCompleteChunk) {
  for (const char* name : {"live-none.bag", "live-bz2.bag"}) {
    SCOPED_TRACE(name);
    ExpectInputError([&] { OpenRos1Bag(Path(name)); }, "the bag has no index");
    ExpectInputError([&] { OpenRos1Bag(Path(name)); }, "allow_truncated");
    ExpectInputError([&] { OpenRos1Bag(Path(name)); }, Path(name) + ": byte ");
    OpenOptions o;
    o.allow_truncated = true;
    const std::unique_ptr<Container> bag = OpenRos1Bag(Path(name), o);
    const size_t complete = Expected()["live"][name].get<size_t>();
    ASSERT_GT(complete, 0u);
    size_t counted = 0;
    for (const Topic& t : bag->Topics()) counted += t.message_count;
    EXPECT_EQ(counted, complete);
    EXPECT_EQ(ReadAll(*bag), complete);
    ASSERT_EQ(bag->Notices().size(), 1u);
    EXPECT_NE(bag->Notices()[0].text.find("no index"), std::string::npos) << bag->Notices()[0].text;
    EXPECT_GT(bag->Notices()[0].offset, 0u);
    // The refusal names the same offset as the notice: where the complete chunks end.
    ExpectInputError([&] { OpenRos1Bag(Path(name)); },
                     "complete records end at byte " + std::to_string(bag->Notices()[0].offset));
  }
}

TEST_F(Ros1Bag, AClosedBagCutShortIsRefusedOrReadToItsLastCompleteChunk) {
  const std::string bytes = Slurp(Path("bz2.bag"));
  const size_t field = bytes.find("index_pos=");
  ASSERT_NE(field, std::string::npos);
  std::uint64_t index_pos;
  std::memcpy(&index_pos, bytes.data() + field + 10, 8);
  ASSERT_GT(index_pos, 1000u);
  OpenOptions o;
  o.allow_truncated = true;
  const std::string cut = Path("cut.bag");
  // Cut in the chunks: the index position lies past the end.
  vergence::testing::Spit(cut, bytes.substr(0, index_pos / 2));
  ExpectInputError([&] { OpenRos1Bag(cut); },
                   cut + ": record at byte 13: bag header field 'index_pos'");
  const std::unique_ptr<Container> bag = OpenRos1Bag(cut, o);
  const size_t n = ReadAll(*bag);
  EXPECT_GT(n, 0u);
  EXPECT_LT(n, Expected()["messages"].size());
  ASSERT_EQ(bag->Notices().size(), 1u);
  EXPECT_NE(bag->Notices()[0].text.find("index is unreadable"), std::string::npos);
  // Cut in the index section: every chunk is complete.
  vergence::testing::Spit(cut, bytes.substr(0, index_pos + 100));
  ExpectInputError([&] { OpenRos1Bag(cut); },
                   cut + ": record at byte " + std::to_string(index_pos));
  EXPECT_EQ(ReadAll(*OpenRos1Bag(cut, o)), Expected()["messages"].size());
}

TEST_F(Ros1Bag, CorruptRecordsNameTheirOffset) {
  const std::string good = Slurp(Path("none.bag"));
  const size_t chunk = FirstChunk(good);
  std::uint32_t hlen;
  std::memcpy(&hlen, good.data() + chunk, 4);
  const std::string bad_path = Path("bad.bag");
  const auto drain = [&](const std::string& bytes) {
    vergence::testing::Spit(bad_path, bytes);
    const std::unique_ptr<Container> bag = OpenRos1Bag(bad_path);
    Message m;
    while (bag->Next(&m)) {
    }
  };
  // The chunk's data length flipped to past the end of the file.
  std::string b = good;
  b[chunk + 4 + hlen + 3] = '\x7f';
  ExpectInputError([&] { drain(b); }, "record at byte " + std::to_string(chunk) + ": data length");
  // The chunk's header length flipped: refused before it is allocated.
  b = good;
  b[chunk + 3] = '\x7f';
  ExpectInputError([&] { drain(b); },
                   "record at byte " + std::to_string(chunk) + ": header length 2130706");
  ExpectInputError([&] { drain(b); }, "(expected a record header of at most 1048576 bytes)");
  // The first record inside the chunk: its header length past the chunk's end.
  b = good;
  b[chunk + 8 + hlen + 3] = '\x40';
  ExpectInputError([&] { drain(b); }, "record at byte 0 of the chunk at byte " +
                                          std::to_string(chunk) + ": header length");
  // An unknown compression.
  b = good;
  const size_t c = b.find("compression=none", chunk);
  ASSERT_NE(c, std::string::npos);
  b.replace(c, 16, "compression=zzzz");
  ExpectInputError([&] { drain(b); },
                   "unknown chunk compression 'zzzz' (expected none, bz2 or lz4)");
  // An unknown op at the top level.
  b = good;
  const size_t op = b.find(std::string("op=\x05"), chunk);
  ASSERT_NE(op, std::string::npos);
  b[op + 3] = '\x09';
  ExpectInputError([&] { drain(b); },
                   "expected a chunk (op 0x05) or index data (op 0x04) record, got op 0x09");
  // An encrypted bag: the bag header names its encryptor (the padding gives the field room).
  b = good;
  std::uint32_t bag_hlen, bag_dlen;
  std::memcpy(&bag_hlen, b.data() + 13, 4);
  std::memcpy(&bag_dlen, b.data() + 17 + bag_hlen, 4);
  const std::string value = "encryptor=rosbag/AesCbcEncryptor";
  const std::uint32_t field_len = value.size(), new_hlen = bag_hlen + 4 + value.size(),
                      new_dlen = bag_dlen - 4 - value.size();
  std::string header = b.substr(17, bag_hlen);
  header.append(reinterpret_cast<const char*>(&field_len), 4).append(value);
  std::string record(reinterpret_cast<const char*>(&new_hlen), 4);
  record.append(header).append(reinterpret_cast<const char*>(&new_dlen), 4).append(new_dlen, ' ');
  b.replace(13, 8 + bag_hlen + bag_dlen, record);
  ASSERT_EQ(b.size(), good.size());
  ExpectInputError([&] { drain(b); },
                   "record at byte 13: the bag is encrypted (encryptor 'rosbag/AesCbcEncryptor')");
  // Not a bag.
  ExpectInputError([&] { drain("#ROSBAG V1.2\n"); }, "byte 0: expected the ROS bag 2.0 magic");
  ExpectInputError([&] { OpenRos1Bag(Path("missing.bag")); }, "cannot open");
}

TEST_F(Ros1Bag, EveryPrefixOfABagIsRefusedWithInputErrorOrReadsCompleteChunks) {
  const std::string good = Slurp(Path("lz4.bag"));
  OpenOptions o;
  o.allow_truncated = true;
  for (size_t n = 0; n < good.size(); n += 97) {
    const std::string_view prefix(good.data(), n);
    try {
      const std::unique_ptr<Container> bag = OpenRos1BagBytes(prefix, "prefix.bag", o);
      Message m;
      while (bag->Next(&m)) {
        ASSERT_GE(m.topic, 0);
        ASSERT_LT(m.topic, static_cast<int>(bag->Topics().size()));
      }
    } catch (const vergence::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("prefix.bag: "), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace vergence::recording
