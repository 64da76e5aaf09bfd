// The MCAP reader against files written by @mcap/core's McapWriter (make_mcap.mjs): every
// message's topic, log time and bytes as the writer wrote them, the topics with their types,
// definitions and counts, the three chunk compressions, files with and without summary,
// and damaged copies (a flipped byte, an unknown compression, a cut-off file, not MCAP).
#include "vergence/recording/mcap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "fixtures.h"
#include "testing/input_error.h"
#include "vergence/recording/container.h"
#include "vergence/util/error.h"

namespace vergence::recording {
namespace {

using testing::Expected;
using testing::ExpectedMessages;
using testing::ExpectSameMessages;
using testing::Fixture;
using testing::ReadAll;
using testing::ReadBytes;
using testing::ReadMessage;
using testing::TempFile;
using vergence::testing::ExpectInputError;
using vergence::testing::InputErrorMessage;

const Topic* FindTopic(const Container& c, const std::string& name) {
  for (const Topic& t : c.Topics()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

// The topics as the writer registered them, with their message counts.
void ExpectTopics(const Container& c) {
  const auto& topics = Expected()["topics"];
  ASSERT_EQ(c.Topics().size(), topics.size());
  for (const auto& want : topics) {
    const Topic* t = FindTopic(c, want["name"]);
    ASSERT_NE(t, nullptr) << want["name"];
    EXPECT_EQ(t->type, want["type"]);
    EXPECT_EQ(t->encoding, want["encoding"] == "cdr" ? Encoding::kCdr : Encoding::kOther);
    EXPECT_EQ(t->encoding_name, want["encoding_name"]);
    EXPECT_EQ(t->definition, want["definition"]);
    EXPECT_EQ(t->message_count, want["count"].get<std::uint64_t>()) << t->name;
  }
}

class WriterLayouts : public ::testing::TestWithParam<std::string> {};

TEST_P(WriterLayouts, EveryMessageTopicAndCountAsWritten) {
  const std::string path = Fixture(GetParam());
  auto c = OpenContainer(path);
  EXPECT_EQ(c->Kind(), "mcap");
  ExpectTopics(*c);  // before the first message
  const auto got = ReadAll(*c);
  ExpectSameMessages(got, ExpectedMessages());
  const auto& file = Expected()["files"][GetParam()];
  for (const auto& m : got) EXPECT_LT(m.offset, file["size"].get<std::uint64_t>());
  if (file.contains("chunks")) {  // a message's offset is its chunk's
    for (const auto& m : got) {
      const auto& chunks = file["chunks"];
      EXPECT_TRUE(std::any_of(chunks.begin(), chunks.end(), [&](const auto& ch) {
        return ch["offset"] == m.offset;
      })) << m.offset;
    }
  }
  // The JSON topic is listed and said to be undecoded; nothing else is noticed.
  ASSERT_EQ(c->Notices().size(), 1u);
  EXPECT_NE(c->Notices()[0].text.find("'/diagnostics'"), std::string::npos);
  EXPECT_NE(c->Notices()[0].text.find("json/jsonschema"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Mcap, WriterLayouts,
                         ::testing::Values("chunked_none.mcap", "chunked_zstd.mcap",
                                           "chunked_lz4.mcap", "unchunked.mcap",
                                           "big_chunks_zstd.mcap", "no_summary_zstd.mcap",
                                           "summary_without_channels.mcap",
                                           "unchunked_no_summary.mcap"),
                         [](const auto& info) {
                           std::string n = info.param.substr(0, info.param.find('.'));
                           n.erase(std::remove(n.begin(), n.end(), '_'), n.end());
                           return n;
                         });

TEST(Mcap, ChunksAreCompressedAsNamed) {
  for (const char* kind : {"none", "zstd", "lz4"}) {
    const auto& chunks = Expected()["files"][std::string("chunked_") + kind + ".mcap"]["chunks"];
    ASSERT_GT(chunks.size(), 3u) << kind;
    for (const auto& ch : chunks) {
      EXPECT_EQ(ch["compression"], std::string(kind) == "none" ? "" : kind);
    }
  }
}

TEST(Mcap, DetectedByContent) {
  const std::string copy = TempFile("recording.bin", ReadBytes(Fixture("chunked_lz4.mcap")));
  EXPECT_EQ(DetectContainerKind(copy), "mcap");
  EXPECT_EQ(OpenContainer(copy)->Kind(), "mcap");
  const std::string text = TempFile("notes.mcap", "not a recording at all\n");
  EXPECT_EQ(DetectContainerKind(text), std::nullopt);
  ExpectInputError([&] { OpenContainer(text); }, "not a recording: it starts with \"not a re\"");
  ExpectInputError([&] { OpenMcap(text, {}); }, "byte 0: not an MCAP file");
  const std::string empty = TempFile("empty.mcap", "");
  ExpectInputError([&] { OpenContainer(empty); }, "it is empty");
  const std::string magic = TempFile("magic.mcap", std::string(kMcapMagic) + "\x01");
  ExpectInputError([&] { OpenContainer(magic); }, "byte 8: the file ends before its Header");
}

// A byte of a chunk's records flipped: the chunk's CRC (or its decompression) refuses it,
// naming the chunk's offset.
TEST(Mcap, FlippedByteInAChunkNamesItsOffset) {
  for (const char* name : {"chunked_none.mcap", "chunked_zstd.mcap", "chunked_lz4.mcap"}) {
    std::string bytes = ReadBytes(Fixture(name));
    const auto& chunk = Expected()["files"][name]["chunks"][2];
    const std::uint64_t at = chunk["offset"];
    bytes[at + chunk["length"].get<std::uint64_t>() - 40] ^= 0x10;
    const std::string path = TempFile(std::string("flipped_") + name, bytes);
    auto c = OpenContainer(path);
    const std::string message = InputErrorMessage([&] { ReadAll(*c); });
    EXPECT_NE(message.find(path + ": byte " + std::to_string(at) + ": Chunk record"),
              std::string::npos)
        << message;
    if (std::string(name) == "chunked_none.mcap") {
      EXPECT_NE(message.find("uncompressed_crc mismatch"), std::string::npos) << message;
    }
  }
}

// A byte outside every chunk, in a MessageIndex record (no CRC of its own): the data
// section's CRC in DataEnd refuses it.
TEST(Mcap, FlippedByteInTheDataSectionFailsItsCrc) {
  std::string bytes = ReadBytes(Fixture("chunked_none.mcap"));
  const auto& chunk = Expected()["files"]["chunked_none.mcap"]["chunks"][0];
  const std::uint64_t index =
      chunk["offset"].get<std::uint64_t>() + chunk["length"].get<std::uint64_t>();
  ASSERT_EQ(bytes[index], '\x07');       // a MessageIndex follows the chunk
  bytes[index + 9 + 2 + 4 + 3] ^= 0x01;  // a byte of its first log time
  auto c = OpenContainer(TempFile("data_crc.mcap", bytes));
  ExpectInputError([&] { ReadAll(*c); }, "DataEnd record: data_section_crc mismatch");
}

TEST(Mcap, FlippedByteInTheSummaryFailsItsCrc) {
  std::string bytes = ReadBytes(Fixture("chunked_zstd.mcap"));
  std::uint64_t summary_start = 0;
  std::memcpy(&summary_start, bytes.data() + bytes.size() - 8 - 20 + 0, 8);
  const std::size_t at = bytes.find("float64 x", summary_start);
  ASSERT_NE(at, std::string::npos);
  bytes[at] ^= 0x20;
  ExpectInputError([&] { OpenContainer(TempFile("summary_crc.mcap", bytes)); },
                   "Footer record: summary_crc mismatch");
}

TEST(Mcap, FlippedByteInAnAttachmentFailsItsCrc) {
  std::string bytes = ReadBytes(Fixture("chunked_none.mcap"));
  const std::size_t at = bytes.find("camera_name: left");
  ASSERT_NE(at, std::string::npos);
  bytes[at] ^= 0x20;
  auto c = OpenContainer(TempFile("attachment_crc.mcap", bytes));
  ExpectInputError([&] { ReadAll(*c); }, "Attachment record: CRC mismatch");
}

TEST(Mcap, UnknownCompressionIsNamedWithItsOffset) {
  std::string bytes = ReadBytes(Fixture("chunked_zstd.mcap"));
  const std::uint64_t at = Expected()["files"]["chunked_zstd.mcap"]["chunks"][1]["offset"];
  const std::size_t name = at + 9 + 8 + 8 + 8 + 4 + 4;  // the compression string's bytes
  ASSERT_EQ(bytes.substr(name, 4), "zstd");
  bytes[name + 3] = 'x';
  const std::string path = TempFile("zstx.mcap", bytes);
  auto c = OpenContainer(path);
  ExpectInputError([&] { ReadAll(*c); }, path + ": byte " + std::to_string(at) +
                                             ": Chunk record: unknown compression 'zstx'");
}

TEST(Mcap, Ros1TopicsInMcap) {
  auto c = OpenContainer(Fixture("ros1.mcap"));
  ASSERT_EQ(c->Topics().size(), 1u);
  const Topic& t = c->Topics()[0];
  EXPECT_EQ(t.name, "/chatter");
  EXPECT_EQ(t.type, "std_msgs/String");
  EXPECT_EQ(t.encoding, Encoding::kRos1);
  EXPECT_EQ(t.encoding_name, "ros1/ros1msg");
  EXPECT_EQ(t.definition, "string data\n");
  EXPECT_EQ(t.message_count, 5u);
  const auto got = ReadAll(*c);
  const auto& want = Expected()["files"]["ros1.mcap"]["messages"];
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].log_time_ns, std::stoll(want[i]["t"].get<std::string>()));
    EXPECT_EQ(got[i].data.size() * 2, want[i]["data"].get<std::string>().size());
    EXPECT_EQ(got[i].data.substr(4), "hello " + std::to_string(i));
  }
  EXPECT_TRUE(c->Notices().empty());
}

// Records of opcodes the reader does not know (private records 0x80-0xFF, records of later
// versions) are skipped, as the specification says. The copy gets one after its Header, with
// the footer's offsets moved past it and the CRCs that covered those bytes set to 0 (unknown).
TEST(Mcap, UnknownOpcodesAreSkipped) {
  std::string bytes = ReadBytes(Fixture("chunked_zstd.mcap"));
  std::uint64_t header_length = 0;
  std::memcpy(&header_length, &bytes[9], 8);
  const std::size_t header_end = 8 + 9 + header_length;
  ASSERT_EQ(bytes[header_end], '\x06');
  const std::string unknown = std::string("\x80") + std::string("\x05\0\0\0\0\0\0\0", 8) + "abcde";
  bytes.insert(header_end, unknown);
  const std::size_t footer = bytes.size() - 8 - 29;
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  std::memcpy(&summary_start, &bytes[footer + 9], 8);
  std::memcpy(&summary_offset_start, &bytes[footer + 17], 8);
  summary_start += unknown.size();
  summary_offset_start += unknown.size();
  std::memcpy(&bytes[footer + 9], &summary_start, 8);
  std::memcpy(&bytes[footer + 17], &summary_offset_start, 8);
  std::memset(&bytes[footer + 25], 0, 4);        // summary_crc
  ASSERT_EQ(bytes[summary_start - 13], '\x0f');  // DataEnd
  std::memset(&bytes[summary_start - 4], 0, 4);  // data_section_crc
  auto c = OpenContainer(TempFile("unknown_opcode.mcap", bytes));
  ExpectTopics(*c);
  ExpectSameMessages(ReadAll(*c), ExpectedMessages());
}

// Cut off inside a chunk: refused without allow_truncated, naming where it stops; with it,
// the messages of the complete chunks (those @mcap/core's stream reader reads) and a Notice.
TEST(Mcap, TruncatedFile) {
  const auto& file = Expected()["files"]["truncated_zstd.mcap"];
  const std::string path = Fixture("truncated_zstd.mcap");
  const std::string stop = std::to_string(file["stop_offset"].get<std::uint64_t>());
  ExpectInputError([&] { OpenContainer(path); },
                   path + ": byte " + stop + ": the file ends inside a Chunk record");
  ExpectInputError([&] { OpenContainer(path); }, "allow_truncated");
  OpenOptions options;
  options.allow_truncated = true;
  auto c = OpenContainer(path, options);
  for (const auto& t : Expected()["topics"]) EXPECT_NE(FindTopic(*c, t["name"]), nullptr);
  const std::size_t n = file["messages"];
  ASSERT_GT(n, 10u);
  ExpectSameMessages(ReadAll(*c), ExpectedMessages(false, n));
  bool noticed = false;
  for (const Notice& notice : c->Notices()) {
    if (notice.offset == file["stop_offset"].get<std::uint64_t>()) {
      noticed = true;
      EXPECT_NE(notice.text.find("cut off"), std::string::npos) << notice.text;
      EXPECT_EQ(notice.file, path);
    }
  }
  EXPECT_TRUE(noticed);
}

// Cut off by a crash that left the file's tail zero-filled: the same as cut off where the
// zeros start.
TEST(Mcap, ZeroFilledTailIsWhereTheFileWasCut) {
  const auto& file = Expected()["files"]["truncated_zstd.mcap"];
  const std::string bytes = ReadBytes(Fixture("truncated_zstd.mcap"));
  const std::uint64_t stop = file["stop_offset"];
  const std::string path =
      TempFile("zero_tail.mcap", bytes.substr(0, stop) + std::string(8192, '\0'));
  ExpectInputError([&] { OpenContainer(path); },
                   ": byte " + std::to_string(stop) + ": the file is zero-filled from here");
  OpenOptions options;
  options.allow_truncated = true;
  auto c = OpenContainer(path, options);
  ExpectSameMessages(ReadAll(*c), ExpectedMessages(false, file["messages"]));
  // Zeros followed by anything else are damage, not a cut.
  const std::string damaged = TempFile(
      "zero_then_data.mcap", bytes.substr(0, stop) + std::string(100, '\0') + bytes.substr(stop));
  ExpectInputError(
      [&] { OpenContainer(damaged, options); },
      ": byte " + std::to_string(stop) + ": opcode 0x00 record: opcode 0x00 is reserved");
}

// Cut off after the last chunk (no DataEnd, summary or footer): every message is there.
TEST(Mcap, FileEndingAfterItsLastChunk) {
  const auto& file = Expected()["files"]["no_data_end_zstd.mcap"];
  const std::string path = Fixture("no_data_end_zstd.mcap");
  ExpectInputError([&] { OpenContainer(path); },
                   ": byte " + std::to_string(file["stop_offset"].get<std::uint64_t>()) +
                       ": the file ends without a DataEnd record");
  OpenOptions options;
  options.allow_truncated = true;
  auto c = OpenContainer(path, options);
  ExpectTopics(*c);
  ExpectSameMessages(ReadAll(*c), ExpectedMessages());
}

// Every prefix of a small file: an InputError or (allowed) a prefix of the messages.
TEST(Mcap, EveryCutOfAFileIsRefusedOrReadAsAPrefix) {
  const std::string bytes = ReadBytes(Fixture("chunked_lz4.mcap"));
  const auto all = ExpectedMessages();
  OpenOptions options;
  options.allow_truncated = true;
  for (std::size_t cut = 0; cut < bytes.size(); cut += 97) {
    const std::string path = TempFile("cut.mcap", bytes.substr(0, cut));
    try {
      auto c = OpenContainer(path, options);
      const auto got = ReadAll(*c);
      ASSERT_LE(got.size(), all.size());
      ExpectSameMessages(got, std::vector<ReadMessage>(all.begin(), all.begin() + got.size()));
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace vergence::recording
