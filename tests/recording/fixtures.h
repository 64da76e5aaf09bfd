// The test recordings, written by the real writers (make_mcap.mjs: @mcap/core and
// @foxglove/rosmsg2-serialization under Node.js; make_db3.py: Python's sqlite3 with rosbag2's
// schema) into the build folder once, shared by the test processes, and what they hold.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/recording/container.h"

namespace vergence::recording::testing {

// The folder of generated recordings. The first call runs the generators (a failure, such as
// the npm packages not being installed, fails the test with the generator's message).
const std::string& FixtureDir();
std::string Fixture(const std::string& name);  // FixtureDir()/name

// expected.json: topics (name, type, encoding, encoding_name, definition, count), messages
// (topic index, log time, bytes), and per file its size and chunks.
const nlohmann::json& Expected();

struct ReadMessage {
  std::string topic;  // the topic's name
  std::int64_t log_time_ns = 0;
  std::uint64_t offset = 0;
  std::string data;
};

// The messages the writer wrote, first..first+count (all by default), optionally only those of
// CDR topics (what the rosbag2 SQLite files hold).
std::vector<ReadMessage> ExpectedMessages(bool cdr_only = false, std::size_t count = SIZE_MAX);

// Expects `got` to be `want`, message by message: topic, log time and bytes.
void ExpectSameMessages(const std::vector<ReadMessage>& got, const std::vector<ReadMessage>& want);

// Every message of `c`, with its topic's name.
std::vector<ReadMessage> ReadAll(Container& c);

std::string ReadBytes(const std::string& path);
void WriteBytes(const std::string& path, const std::string& bytes);
// A fresh file in a temporary folder of this test, holding `bytes`.
std::string TempFile(const std::string& name, const std::string& bytes);

// A test suite's own generated files: `command FOLDER` run once into a fresh temporary folder
// (removed with the object), and the JSON file it writes there. A failing command fails the
// test with `hint` and the command's standard error, and leaves json() null.
class GeneratedFolder {
 public:
  GeneratedFolder(const std::string& prefix, const std::string& command, const std::string& hint,
                  const std::string& json_name);
  ~GeneratedFolder();
  GeneratedFolder(const GeneratedFolder&) = delete;
  GeneratedFolder& operator=(const GeneratedFolder&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  const nlohmann::json* json() const { return json_.is_null() ? nullptr : &json_; }

 private:
  std::filesystem::path dir_;
  nlohmann::json json_;
};

}  // namespace vergence::recording::testing
