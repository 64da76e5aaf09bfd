#include "vergence/recording/container.h"

#include <filesystem>

#include "vergence/recording/file_stream.h"
#include "vergence/recording/mcap.h"
#include "vergence/recording/ros1_bag.h"
#include "vergence/recording/rosbag2.h"
#include "vergence/util/error.h"

namespace vergence::recording {
namespace {

// What a file starts with, for a refusal: its first bytes as text where printable, in hex.
std::string DescribeStart(const std::string& prefix) {
  if (prefix.empty()) return "it is empty";
  std::string text, hex;
  for (std::size_t i = 0; i < prefix.size() && i < 8; ++i) {
    const unsigned char c = static_cast<unsigned char>(prefix[i]);
    text += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '.';
    char b[4];
    std::snprintf(b, sizeof b, "%s%02X", i ? " " : "", c);
    hex += b;
  }
  return "it starts with \"" + text + "\" (" + hex + ")";
}

constexpr std::string_view kRos1BagMagic = "#ROSBAG V2.0\n";

// The kind of a regular file, by its first bytes, else "".
std::string FileKind(const std::string& prefix) {
  if (prefix.compare(0, kMcapMagic.size(), kMcapMagic) == 0) return "mcap";
  if (prefix.compare(0, kRos1BagMagic.size(), kRos1BagMagic) == 0) return "ros1-bag";
  if (prefix.compare(0, kSqliteMagic.size(), kSqliteMagic) == 0) return "rosbag2-sqlite";
  return "";
}

constexpr const char* kKinds =
    "an MCAP file, a rosbag2 folder (metadata.yaml with its .db3 or .mcap files), a rosbag2 "
    "SQLite .db3 file or a ROS 1 bag (format 2.0)";

}  // namespace

std::optional<std::string> DetectContainerKind(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Rosbag2FolderKind(path);
  const std::string kind = FileKind(internal::ReadPrefix(path, 16));
  if (kind.empty()) return std::nullopt;
  return kind;
}

std::unique_ptr<Container> OpenContainer(const std::string& path, const OpenOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return OpenRosbag2Folder(path, options);
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file or folder");
  const std::string prefix = internal::ReadPrefix(path, 16);
  const std::string kind = FileKind(prefix);
  if (kind == "mcap") return OpenMcap(path, options, "mcap");
  if (kind == "rosbag2-sqlite") return OpenRosbag2Sqlite(path, options);
  if (kind == "ros1-bag") return OpenRos1Bag(path, options);
  throw InputError(path + ": not a recording: " + DescribeStart(prefix) + "; expected " + kKinds);
}

}  // namespace vergence::recording
