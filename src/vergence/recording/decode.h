// Message bytes decoded through a parsed definition (msg_definition.h), in either wire format:
//   - ROS 2 CDR (XCDR1, as rosbag2 writes it): a 4-byte encapsulation header (00 01 little-
//     endian, 00 00 big-endian), each primitive aligned to its size (8 for 64-bit values)
//     relative to the end of that header, uint32 sequence and string lengths, strings with
//     their NUL;
//   - ROS 1 serialisation: little-endian, no alignment, uint32 lengths, strings without NUL,
//     time and duration as two 32-bit integers.
//
// Decoding walks the definition once and gives a tree of views (Value): a struct holds its
// fields in definition order, an array of messages or strings its elements, and a primitive or
// an array of primitives only the span of its bytes, read on demand, so an image's uint8[] is
// a string_view into the message, never copied, and skipping a field costs its bounds check.
// Every read is bounds-checked: InputError names the topic, the field path and the byte
// offset within the message.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/recording/msg_definition.h"

namespace vergence::recording {

enum class WireFormat { kCdr, kRos1 };

// One decoded field (or the whole message, or one array element).
struct Value {
  const MessageField* field = nullptr;  // nullptr for the message itself
  Primitive primitive = Primitive::kMessage;
  bool array = false;  // an array field (elements in `children` for messages
                       // and strings, in `bytes` for other primitives)
  bool big_endian = false;
  std::uint32_t count = 0;      // array element count
  std::uint64_t offset = 0;     // byte offset of the value in the message
  std::string_view bytes;       // primitive: its bytes; string: its characters (no
                                // NUL); primitive array: every element's bytes
  std::vector<Value> children;  // struct: one per field; array of messages/strings

  // The named field of a struct, or nullptr.
  const Value* Find(std::string_view name) const;
  // A numeric scalar (or element `i` of a numeric array) as double / signed / unsigned.
  double AsDouble(std::uint32_t i = 0) const;
  std::int64_t AsInt(std::uint32_t i = 0) const;
  std::uint64_t AsUint(std::uint32_t i = 0) const;
  // ROS 1 time / duration: the two 32-bit halves.
  std::int64_t TimeSec() const;
  std::uint32_t TimeNsec() const;
  std::string AsString() const { return std::string(bytes); }
};

// Decodes `data` (CDR: with its encapsulation header) as the main type of `defs`. `topic`
// names the message in errors. Throws InputError for bytes that do not match the definition
// (cut short, a length past the end, an unknown CDR encapsulation).
Value DecodeMessage(const MessageDefinitions& defs, WireFormat format, std::string_view data,
                    const std::string& topic);

}  // namespace vergence::recording
