#include "fixtures.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "testing/shell.h"

namespace vergence::recording::testing {
namespace {

namespace fs = std::filesystem;

// Runs `command`, returning its exit status and output (stdout and stderr).
int Run(const std::string& command, std::string* output) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output->append(buffer, n);
  return ::pclose(pipe);
}

// What the fixtures are made from: a change to a generator or the pinned packages remakes them.
std::string Stamp() {
  std::string stamp;
  for (const char* f : {"tests/recording/make_mcap.mjs", "tests/recording/ros2_messages.mjs",
                        "tests/recording/make_db3.py", "tests/recording/node/package-lock.json"}) {
    stamp += ReadBytes(std::string(VERGENCE_SOURCE_DIR) + "/" + f);
  }
  return std::to_string(std::hash<std::string>{}(stamp));
}

std::string Generate() {
  const fs::path dir = VERGENCE_RECORDING_FIXTURES;
  const std::string stamp = Stamp();
  if (fs::exists(dir / "stamp") && ReadBytes((dir / "stamp").string()) == stamp) {
    return dir.string();
  }
  // Made in a private folder and renamed into place: test processes running at once agree.
  const fs::path tmp = dir.string() + ".tmp" + std::to_string(::getpid());
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::string src = VERGENCE_SOURCE_DIR;
  std::string output;
  const std::string node = VERGENCE_NODE;
  if (node.empty() || node.find("NOTFOUND") != std::string::npos) {
    ADD_FAILURE() << "Node.js was not found when CMake configured the build; the MCAP test "
                     "recordings are written by @mcap/core under Node.js (scripts/setup-deps.sh "
                     "installs it)";
    return "";
  }
  const int rc1 = Run(
      "'" + node + "' '" + src + "/tests/recording/make_mcap.mjs' '" + tmp.string() + "'", &output);
  const int rc2 =
      rc1 != 0
          ? rc1
          : Run("/usr/bin/python3 '" + src + "/tests/recording/make_db3.py' '" + tmp.string() + "'",
                &output);
  if (rc2 != 0) {
    ADD_FAILURE() << "the test recordings could not be written:\n" << output;
    fs::remove_all(tmp);
    return "";
  }
  WriteBytes((tmp / "stamp").string(), stamp);
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::rename(tmp, dir, ec);
  if (ec) fs::remove_all(tmp);  // another process put its copy there first
  return dir.string();
}

}  // namespace

const std::string& FixtureDir() {
  static const std::string dir = Generate();
  if (dir.empty()) throw std::runtime_error("no test recordings (see the failure above)");
  return dir;
}

std::string Fixture(const std::string& name) { return FixtureDir() + "/" + name; }

const nlohmann::json& Expected() {
  static const nlohmann::json e = nlohmann::json::parse(ReadBytes(Fixture("expected.json")));
  return e;
}

namespace {
std::string FromHex(const std::string& hex) {
  std::string out(hex.size() / 2, '\0');
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = static_cast<char>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
  }
  return out;
}
}  // namespace

std::vector<ReadMessage> ExpectedMessages(bool cdr_only, std::size_t count) {
  const auto& e = Expected();
  std::vector<ReadMessage> out;
  for (const auto& m : e["messages"]) {
    const auto& topic = e["topics"][m["topic"].get<int>()];
    if (cdr_only && topic["encoding"] != "cdr") continue;
    if (out.size() == count) break;
    ReadMessage r;
    r.topic = topic["name"];
    r.log_time_ns = std::stoll(m["t"].get<std::string>());
    r.data = FromHex(m["data"]);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<ReadMessage> ReadAll(Container& c) {
  std::vector<ReadMessage> out;
  Message m;
  while (c.Next(&m)) {
    EXPECT_GE(m.topic, 0);
    EXPECT_LT(static_cast<std::size_t>(m.topic), c.Topics().size());
    out.push_back({c.Topics().at(m.topic).name, m.log_time_ns, m.offset, std::string(m.data)});
  }
  return out;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

namespace {
// This process's temporary folder, removed when the test program ends.
struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("vergence-recording-test-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

std::string TempFile(const std::string& name, const std::string& bytes) {
  static const TempDir dir;
  const std::string path = (dir.path / name).string();
  WriteBytes(path, bytes);
  return path;
}

void ExpectSameMessages(const std::vector<ReadMessage>& got, const std::vector<ReadMessage>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].topic, want[i].topic) << "message " << i;
    EXPECT_EQ(got[i].log_time_ns, want[i].log_time_ns) << "message " << i;
    EXPECT_TRUE(got[i].data == want[i].data) << "message " << i << ": bytes differ";
  }
}

GeneratedFolder::GeneratedFolder(const std::string& prefix, const std::string& command,
                                 const std::string& hint, const std::string& json_name)
    : dir_(fs::temp_directory_path() / (prefix + std::to_string(::getpid()))) {
  fs::create_directories(dir_);
  const vergence::testing::Result r =
      vergence::testing::Shell(command + " " + vergence::testing::Quote(dir_.string()), dir_);
  if (r.code != 0) {
    ADD_FAILURE() << hint << ":\n" << r.err;
    return;
  }
  json_ = nlohmann::json::parse(vergence::testing::Slurp(dir_ / json_name));
}

GeneratedFolder::~GeneratedFolder() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

}  // namespace vergence::recording::testing
