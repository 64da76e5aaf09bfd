// ROS message definitions as recordings carry them: a ROS 1 connection's message_definition
// and a ROS 2 MCAP "ros2msg" schema. Both are the main type's fields, then each dependent type
// after a line of '=' characters and a line "MSG: pkg/Type" (ROS 2 may write "pkg/msg/Type").
//
// A field line is "TYPE NAME" with TYPE a built-in (bool, byte, char, int8..uint64, float32,
// float64, string, wstring, bounded "string<=N", ROS 1 time and duration) or a message type
// ("pkg/Type", or "Type" in the package of the type that names it; ROS 1 "Header" is
// std_msgs/Header), optionally an array: "T[N]" (fixed), "T[<=N]" (bounded), "T[]". Constants
// ("int32 X=1") are not on the wire and are skipped; ROS 2 default values ("int32 x 0") are
// ignored; '#' starts a comment.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace vergence::recording {

enum class Primitive {
  kBool,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
  kString,
  kWString,
  kTime,      // ROS 1 time: uint32 sec, uint32 nsec
  kDuration,  // ROS 1 duration: int32 sec, int32 nsec
  kMessage,   // a nested message: MessageField::type
};

// The spelling of a primitive in definitions ("float64"; "message" for kMessage).
std::string_view PrimitiveName(Primitive p);
// Bytes of one value on the wire (0 for strings and messages).
int PrimitiveSize(Primitive p);

enum class ArrayKind { kNone, kFixed, kBounded, kUnbounded };

struct MessageField {
  std::string name;
  Primitive primitive = Primitive::kInt32;
  std::string type;  // kMessage: the resolved full name "pkg/Type"
  ArrayKind array = ArrayKind::kNone;
  std::uint32_t array_size = 0;    // kFixed: the count; kBounded: the bound
  std::uint32_t string_bound = 0;  // "string<=N": N (not checked on the wire)
  int line = 0;                    // line in the definition text (1-based)
};

struct MessageType {
  std::string name;  // "geometry_msgs/PoseStamped"
  std::vector<MessageField> fields;
};

// A main type and the types it depends on, every message field resolved to one of them (the
// parser checks every referenced type is defined and that none contains itself).
struct MessageDefinitions {
  std::string main;  // the main type's full name
  std::map<std::string, MessageType> types;
  const MessageType& Main() const { return types.at(main); }
  const MessageType& Get(const std::string& name) const { return types.at(name); }
};

// "pkg/msg/Type" → "pkg/Type"; other names unchanged.
std::string NormaliseTypeName(std::string_view name);

// Parses `text`, the definition of `type` (either ROS version's spelling). `what` names the
// definition in errors (e.g. "topic '/tf'"). Throws InputError naming the type, the line and
// what was expected.
MessageDefinitions ParseMessageDefinition(const std::string& type, std::string_view text,
                                          const std::string& what);

}  // namespace vergence::recording
