// The message types import reads, as plain data, decoded from a message's bytes through its
// type's definition (decode.h), so that a TFMessage with extra fields or a PoseStamped from a
// custom package still reads: fields are found by name, not by byte offset. ROS 1 and ROS 2
// spellings are both accepted (tf/tfMessage and tf2_msgs/TFMessage, sensor_msgs/Image and
// sensor_msgs/msg/Image, ROS 1 Header's seq, CameraInfo's D/K/R/P versus d/k/r/p).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/recording/container.h"

namespace vergence::recording {

struct Stamp {
  std::int64_t sec = 0;
  std::uint32_t nanosec = 0;
  std::int64_t Nanoseconds() const { return sec * 1000000000LL + nanosec; }
};

struct Header {
  Stamp stamp;
  std::string frame_id;
};

struct Transform {
  std::array<double, 3> translation{};         // x, y, z (m)
  std::array<double, 4> rotation{1, 0, 0, 0};  // w, x, y, z (the message's x,y,z,w reordered)
};

struct TransformStamped {
  Header header;               // header.frame_id: the parent
  std::string child_frame_id;  // the child
  Transform transform;
};

// sensor_msgs Image. `data` points into the message bytes (valid as Message::data is).
struct Image {
  Header header;
  std::uint32_t height = 0, width = 0;
  std::string encoding;  // "mono8", "rgb8", "bayer_rggb8", ...
  bool big_endian = false;
  std::uint32_t step = 0;
  std::string_view data;
};

// sensor_msgs CompressedImage: `format` ("jpeg", "png", "rgb8; jpeg compressed bgr8"), the
// file bytes in `data`.
struct CompressedImage {
  Header header;
  std::string format;
  std::string_view data;
};

struct CameraInfo {
  Header header;
  std::uint32_t height = 0, width = 0;
  std::string distortion_model;  // "plumb_bob", "rational_polynomial", "equidistant", ...
  std::vector<double> d;
  std::array<double, 9> k{};
  std::array<double, 9> r{};
  std::array<double, 12> p{};
};

// geometry_msgs PoseStamped (pose as a Transform: position → translation).
struct PoseStamped {
  Header header;
  Transform pose;
};

// The kinds import tells apart by the topic's type (either ROS version's spelling).
enum class MessageKind {
  kOther,
  kTfMessage,         // tf2_msgs/TFMessage, tf/tfMessage
  kImage,             // sensor_msgs/Image
  kCompressedImage,   // sensor_msgs/CompressedImage
  kCameraInfo,        // sensor_msgs/CameraInfo
  kPoseStamped,       // geometry_msgs/PoseStamped
  kTransformStamped,  // geometry_msgs/TransformStamped
};
MessageKind KindOfType(const std::string& type);

// A topic's decoder, built once from its definition (or the built-in one where the file
// carries none); each Decode* throws InputError naming the topic, the byte offset within the
// message and what was expected when the bytes do not match the definition, or when the
// definition lacks a field the kind needs.
class TopicDecoder {
 public:
  explicit TopicDecoder(const Topic& topic);
  ~TopicDecoder();
  TopicDecoder(TopicDecoder&&) noexcept;
  TopicDecoder& operator=(TopicDecoder&&) noexcept;

  MessageKind kind() const { return kind_; }
  std::vector<TransformStamped> DecodeTfMessage(std::string_view data) const;
  Image DecodeImage(std::string_view data) const;
  CompressedImage DecodeCompressedImage(std::string_view data) const;
  CameraInfo DecodeCameraInfo(std::string_view data) const;
  PoseStamped DecodePoseStamped(std::string_view data) const;
  TransformStamped DecodeTransformStamped(std::string_view data) const;

 private:
  struct Impl;
  MessageKind kind_ = MessageKind::kOther;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::recording
