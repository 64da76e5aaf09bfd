// Recordings as streams of serialised messages: the one interface every container reader
// (MCAP, rosbag2 SQLite, ROS 1 bag 2.0) implements, whatever its on-disk layout. A reader
// knows records, chunks, compression and indexes; it knows nothing of what a message means.
// Decoding a message's bytes (ROS 2 CDR, ROS 1 serialisation) from its type's definition is
// decode.h's job, and turning decoded messages into a motion log is import.h's.
//
// Streaming: a reader holds at most one chunk (decompressed) plus the message it hands out,
// whatever the file's size; Message::data stays valid until the next call to Next().
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vergence::recording {

// How a topic's messages are serialised. kOther: anything else the file names (MCAP json,
// protobuf, flatbuffer, CDR with an IDL schema; a rosbag2 serialization_format other than
// cdr): the topic is listed, its messages are handed out, nothing decodes them.
enum class Encoding { kCdr, kRos1, kOther };

// A topic (an MCAP channel with its schema, a rosbag2 topic row, a ROS 1 connection).
struct Topic {
  std::string name;  // "/left/image_raw"
  std::string type;  // the type as the file names it: "sensor_msgs/msg/Image" (ROS 2)
                     // or "sensor_msgs/Image" (ROS 1)
  Encoding encoding = Encoding::kCdr;
  // The file's own words for the encoding, for messages about kOther topics: an MCAP
  // channel's message_encoding and its schema's encoding ("cdr/ros2msg", "json/jsonschema"),
  // a rosbag2 serialization_format ("cdr"), "ros1".
  std::string encoding_name;
  // The type's definition as the file carries it: ros2msg schema text (an MCAP schema of
  // encoding "ros2msg", with its dependencies after "=====" separator lines), or a ROS 1
  // connection's message_definition (the same layout, "MSG: pkg/Type" headers). Empty where
  // the file carries none (rosbag2 SQLite files before rosbag2 stored definitions): the
  // decoder then falls back to the built-in definitions of the types import needs.
  std::string definition;
  std::uint64_t message_count = 0;  // from the index or metadata; 0 when the file has none
};

// One message. `data` points into the reader's buffer (valid until the next Next()).
struct Message {
  int topic = -1;                // index into Container::Topics()
  std::int64_t log_time_ns = 0;  // the recording time (MCAP log_time, rosbag2 timestamp,
                                 // ROS 1 record time), nanoseconds since the epoch
  std::uint64_t offset = 0;      // byte offset of the record in its file, for messages
                                 // (MCAP: of the Chunk record holding it; rosbag2
                                 // SQLite: the row id in the messages table)
  std::string_view data;         // the serialised message (CDR with its 4-byte encapsulation
                                 // header; ROS 1 without a length prefix)
};

// What a reader found that a user should hear about (a truncated file read up to a point, a
// CRC of zero that could not be checked): said in import.json and on stderr.
struct Notice {
  std::string file;
  std::uint64_t offset = 0;
  std::string text;
};

class Container {
 public:
  virtual ~Container() = default;
  // The container's kind as import.json names it: "mcap", "rosbag2-sqlite", "rosbag2-mcap",
  // "ros1-bag".
  virtual std::string Kind() const = 0;
  // Every topic in the recording, known before the first message.
  virtual const std::vector<Topic>& Topics() const = 0;
  // The next message in file order (which for ROS 2 writers is log-time order within a file),
  // or false at the end. Throws InputError naming the file, the byte offset and what was
  // expected for a corrupt record, a CRC mismatch or an unknown compression.
  virtual bool Next(Message* out) = 0;
  // What the reader noticed so far.
  virtual const std::vector<Notice>& Notices() const = 0;
};

struct OpenOptions {
  // A recording cut off by a crash (an MCAP file without its footer, a bag without its
  // index): false refuses it with InputError naming the byte offset where it stops; true
  // reads every complete chunk and adds a Notice.
  bool allow_truncated = false;
};

// Opens a recording, detecting its kind from the content (magic bytes, the SQLite header, a
// folder's metadata.yaml), not from the name: a .mcap file, a rosbag2 folder (metadata.yaml
// with its .mcap or .db3 files, split files read in the order metadata.yaml lists them), a
// single .db3, or a ROS 1 .bag (format 2.0). Throws InputError for anything else, naming
// what the file starts with and the kinds it could have been.
std::unique_ptr<Container> OpenContainer(const std::string& path, const OpenOptions& options = {});

// The kind OpenContainer would open, or nullopt where `path` is none of them (an image folder
// recording is told apart by import.h).
std::optional<std::string> DetectContainerKind(const std::string& path);

}  // namespace vergence::recording
