// The rosbag2 readers against SQLite files written with rosbag2's schema by Python's sqlite3
// (make_db3.py, the CDR bytes from @foxglove/rosmsg2-serialization) and folders with
// metadata.yaml holding .db3 or MCAP (@mcap/core) split files.
#include "vergence/recording/rosbag2.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "fixtures.h"
#include "testing/input_error.h"
#include "vergence/recording/container.h"

namespace vergence::recording {
namespace {

namespace fs = std::filesystem;
using testing::Expected;
using testing::ExpectedMessages;
using testing::ExpectSameMessages;
using testing::Fixture;
using testing::ReadAll;
using testing::ReadBytes;
using testing::ReadMessage;
using testing::TempFile;
using vergence::testing::ExpectInputError;

// The CDR topics, with definitions where the file has them, and every count.
void ExpectCdrTopics(const Container& c, bool definitions) {
  std::size_t cdr = 0;
  for (const auto& want : Expected()["topics"]) {
    if (want["encoding"] != "cdr") continue;
    ++cdr;
    const Topic* t = nullptr;
    for (const Topic& x : c.Topics()) t = x.name == want["name"] ? &x : t;
    ASSERT_NE(t, nullptr) << want["name"];
    EXPECT_EQ(t->type, want["type"]);
    EXPECT_EQ(t->encoding, Encoding::kCdr);
    EXPECT_EQ(t->encoding_name.substr(0, 3), "cdr");
    EXPECT_EQ(t->definition, definitions ? want["definition"].get<std::string>() : "");
    EXPECT_EQ(t->message_count, want["count"].get<std::uint64_t>()) << t->name;
  }
  EXPECT_GE(c.Topics().size(), cdr);
}

TEST(Rosbag2Sqlite, SchemaVersion4WithDefinitionsInTimeOrder) {
  const std::string path = Fixture("v4.db3");
  EXPECT_EQ(DetectContainerKind(path), "rosbag2-sqlite");
  auto c = OpenContainer(path);
  EXPECT_EQ(c->Kind(), "rosbag2-sqlite");
  ASSERT_EQ(c->Topics().size(), 4u);
  ExpectCdrTopics(*c, true);
  // Rows were inserted with neighbours swapped: the reader gives (timestamp, id) order.
  const auto got = ReadAll(*c);
  ExpectSameMessages(got, ExpectedMessages(true));
  EXPECT_EQ(got[0].offset, 2u);  // the row id of the first message (inserted second)
  EXPECT_EQ(got[1].offset, 1u);
  EXPECT_TRUE(c->Notices().empty());
}

TEST(Rosbag2Sqlite, OlderSchemaWithoutDefinitions) {
  auto c = OpenContainer(Fixture("old_schema.db3"));
  ExpectCdrTopics(*c, false);
  ExpectSameMessages(ReadAll(*c), ExpectedMessages(true));
}

TEST(Rosbag2Sqlite, WithoutTheTimestampIndexReadsInIdOrder) {
  auto c = OpenContainer(Fixture("no_index.db3"));
  ExpectSameMessages(ReadAll(*c), ExpectedMessages(true));
  ASSERT_EQ(c->Notices().size(), 1u);
  EXPECT_NE(c->Notices()[0].text.find("no timestamp index"), std::string::npos);
}

TEST(Rosbag2Sqlite, DamagedOrForeignDatabases) {
  const std::string bytes = ReadBytes(Fixture("v4.db3"));
  const std::string cut = TempFile("cut.db3", bytes.substr(0, bytes.size() / 2));
  ExpectInputError(
      [&] {
        auto c = OpenContainer(cut);
        ReadAll(*c);
      },
      cut + ": ");
  // A SQLite database that is not rosbag2's.
  const std::string other = TempFile("other.db3", "");
  fs::remove(other);
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"import sqlite3; d = sqlite3.connect('" + other +
                         "'); d.execute('CREATE TABLE topics(id INTEGER)'); d.commit()\"")
                            .c_str()),
            0);
  ExpectInputError([&] { OpenContainer(other); }, "it has no table 'messages'");
}

TEST(Rosbag2Folder, SqliteSplitFilesInOrder) {
  const std::string folder = Fixture("rosbag2_sqlite");
  EXPECT_EQ(DetectContainerKind(folder), "rosbag2-sqlite");
  auto c = OpenContainer(folder);
  EXPECT_EQ(c->Kind(), "rosbag2-sqlite");
  ASSERT_EQ(c->Topics().size(), 4u);  // merged across the split files
  ExpectCdrTopics(*c, true);
  ExpectSameMessages(ReadAll(*c), ExpectedMessages(true));
}

TEST(Rosbag2Folder, McapSplitFilesInOrder) {
  const std::string folder = Fixture("rosbag2_mcap");
  EXPECT_EQ(DetectContainerKind(folder), "rosbag2-mcap");
  auto c = OpenContainer(folder);
  EXPECT_EQ(c->Kind(), "rosbag2-mcap");
  ASSERT_EQ(c->Topics().size(), 5u);
  ExpectCdrTopics(*c, true);
  ExpectSameMessages(ReadAll(*c), ExpectedMessages());
}

// A recording that crashed: its last MCAP split file has no footer (and rosbag2 had not written
// metadata.yaml yet). Refused as cut off, naming the file; read up to the cut when allowed.
TEST(Rosbag2Folder, CutOffLastMcapSplitFile) {
  const fs::path folder = fs::path(TempFile("x", "")).parent_path() / "crashed_mcap";
  fs::create_directories(folder);
  const std::string first = Fixture("rosbag2_mcap/rosbag2_mcap_0.mcap");
  const std::string last = ReadBytes(Fixture("rosbag2_mcap/rosbag2_mcap_1.mcap"));
  fs::copy_file(first, folder / "crashed_mcap_0.mcap", fs::copy_options::overwrite_existing);
  testing::WriteBytes((folder / "crashed_mcap_1.mcap").string(), last.substr(0, last.size() / 2));
  ExpectInputError([&] { OpenContainer(folder.string()); },
                   (folder / "crashed_mcap_1.mcap").string() + ": byte ");
  OpenOptions options;
  options.allow_truncated = true;
  auto c = OpenContainer(folder.string(), options);
  EXPECT_EQ(c->Kind(), "rosbag2-mcap");
  const auto got = ReadAll(*c);
  const auto all = ExpectedMessages();
  ASSERT_GT(got.size(), all.size() / 2);  // the whole first file and part of the second
  ASSERT_LT(got.size(), all.size());
  ExpectSameMessages(got, std::vector<ReadMessage>(all.begin(), all.begin() + got.size()));
  bool cut = false, no_metadata = false;
  for (const Notice& n : c->Notices()) {
    cut |= n.file == (folder / "crashed_mcap_1.mcap").string() &&
           n.text.find("cut off") != std::string::npos;
    no_metadata |= n.text.find("no metadata.yaml") != std::string::npos;
  }
  EXPECT_TRUE(cut);
  EXPECT_TRUE(no_metadata);
}

TEST(Rosbag2Folder, MissingSplitFileIsNamed) {
  const std::string folder = Fixture("rosbag2_missing");
  ExpectInputError([&] { OpenContainer(folder); },
                   "relative_file_paths[1]': split file 'rosbag2_missing_1.db3' is missing");
}

TEST(Rosbag2Folder, WithoutMetadataSplitFilesInTheirIndexOrder) {
  const std::string folder = Fixture("rosbag2_no_metadata");
  EXPECT_EQ(DetectContainerKind(folder), "rosbag2-sqlite");
  auto c = OpenContainer(folder);
  ExpectCdrTopics(*c, true);
  ExpectSameMessages(ReadAll(*c), ExpectedMessages(true));  // "_10" after "_9"
  bool noticed = false;
  for (const Notice& n : c->Notices())
    noticed |= n.text.find("no metadata.yaml") != std::string::npos;
  EXPECT_TRUE(noticed);
}

TEST(Rosbag2Folder, MetadataFieldsAreChecked) {
  const fs::path folder = fs::path(TempFile("x", "")).parent_path() / "bad_bag";
  fs::create_directories(folder);
  const std::string yaml = (folder / "metadata.yaml").string();
  testing::WriteBytes(yaml,
                      "rosbag2_bagfile_information:\n  storage_identifier: hdf5\n"
                      "  relative_file_paths:\n    - a.h5\n");
  fs::copy_file(Fixture("v4.db3"), folder / "a.h5", fs::copy_options::overwrite_existing);
  ExpectInputError([&] { OpenContainer(folder.string()); },
                   "storage_identifier': 'hdf5': the storage plugins read are sqlite3 and mcap");
  testing::WriteBytes(yaml,
                      "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n"
                      "  compression_format: zstd\n  compression_mode: FILE\n"
                      "  relative_file_paths:\n    - a.h5\n");
  ExpectInputError([&] { OpenContainer(folder.string()); }, "compression_format': 'zstd'");
  testing::WriteBytes(yaml,
                      "rosbag2_bagfile_information:\n  storage_identifier: mcap\n"
                      "  relative_file_paths:\n    - a.h5\n");
  ExpectInputError([&] { OpenContainer(folder.string()); }, "a.h5: byte 0: not an MCAP file");
  testing::WriteBytes(yaml, "rosbag2_bagfile_information: [unclosed\n");
  ExpectInputError([&] { OpenContainer(folder.string()); }, yaml + ":");
}

}  // namespace
}  // namespace vergence::recording
