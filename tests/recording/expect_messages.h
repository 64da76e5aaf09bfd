// Shared by the recording tests: a decoded message checked against the values its writer was
// given (expected.json / cases.json of the generator scripts), doubles bit-exact.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "vergence/recording/messages.h"

namespace vergence::recording::testing {

inline std::int64_t Int(const nlohmann::json& j) {
  return j.is_string() ? std::stoll(j.get<std::string>()) : j.get<std::int64_t>();
}

inline std::string Hex(std::string_view bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (unsigned char c : bytes) {
    s += digits[c >> 4];
    s += digits[c & 15];
  }
  return s;
}

inline void ExpectHeader(const Header& h, const nlohmann::json& e) {
  EXPECT_EQ(h.stamp.Nanoseconds(), Int(e["stamp_ns"]));
  EXPECT_EQ(h.frame_id, e["frame_id"].get<std::string>());
}

template <class A>
void ExpectDoubles(const A& got, const nlohmann::json& e, const std::string& what) {
  ASSERT_EQ(got.size(), e.size()) << what;
  for (size_t i = 0; i < got.size(); ++i)
    EXPECT_EQ(got[i], e[i].get<double>()) << what << "[" << i << "]";
}

// Decodes `data` with `decoder` as the expected kind and compares every value.
inline void ExpectMessage(const TopicDecoder& decoder, std::string_view data,
                          const nlohmann::json& e) {
  const std::string kind = e["kind"];
  if (kind == "tf") {
    ASSERT_EQ(decoder.kind(), MessageKind::kTfMessage);
    const std::vector<TransformStamped> ts = decoder.DecodeTfMessage(data);
    ASSERT_EQ(ts.size(), e["transforms"].size());
    for (size_t i = 0; i < ts.size(); ++i) {
      const nlohmann::json& t = e["transforms"][i];
      EXPECT_EQ(ts[i].header.frame_id, t["parent"].get<std::string>());
      EXPECT_EQ(ts[i].child_frame_id, t["child"].get<std::string>());
      EXPECT_EQ(ts[i].header.stamp.Nanoseconds(), Int(t["stamp_ns"]));
      ExpectDoubles(ts[i].transform.translation, t["translation"], "translation");
      ExpectDoubles(ts[i].transform.rotation, t["rotation"], "rotation (w, x, y, z)");
    }
  } else if (kind == "transform") {
    ASSERT_EQ(decoder.kind(), MessageKind::kTransformStamped);
    const TransformStamped t = decoder.DecodeTransformStamped(data);
    EXPECT_EQ(t.header.frame_id, e["parent"].get<std::string>());
    EXPECT_EQ(t.child_frame_id, e["child"].get<std::string>());
    EXPECT_EQ(t.header.stamp.Nanoseconds(), Int(e["stamp_ns"]));
    ExpectDoubles(t.transform.translation, e["translation"], "translation");
    ExpectDoubles(t.transform.rotation, e["rotation"], "rotation (w, x, y, z)");
  } else if (kind == "image") {
    ASSERT_EQ(decoder.kind(), MessageKind::kImage);
    const Image im = decoder.DecodeImage(data);
    ExpectHeader(im.header, e);
    EXPECT_EQ(im.height, e["height"].get<std::uint32_t>());
    EXPECT_EQ(im.width, e["width"].get<std::uint32_t>());
    EXPECT_EQ(im.encoding, e["encoding"].get<std::string>());
    EXPECT_EQ(im.step, e["step"].get<std::uint32_t>());
    EXPECT_FALSE(im.big_endian);
    EXPECT_EQ(Hex(im.data), e["data"].get<std::string>());
    // A view into the message's bytes, not a copy.
    EXPECT_GE(im.data.data(), data.data());
    EXPECT_LE(im.data.data() + im.data.size(), data.data() + data.size());
  } else if (kind == "compressed") {
    ASSERT_EQ(decoder.kind(), MessageKind::kCompressedImage);
    const CompressedImage c = decoder.DecodeCompressedImage(data);
    ExpectHeader(c.header, e);
    EXPECT_EQ(c.format, e["format"].get<std::string>());
    EXPECT_EQ(Hex(c.data), e["data"].get<std::string>());
  } else if (kind == "camera_info") {
    ASSERT_EQ(decoder.kind(), MessageKind::kCameraInfo);
    const CameraInfo c = decoder.DecodeCameraInfo(data);
    ExpectHeader(c.header, e);
    EXPECT_EQ(c.height, e["height"].get<std::uint32_t>());
    EXPECT_EQ(c.width, e["width"].get<std::uint32_t>());
    EXPECT_EQ(c.distortion_model, e["distortion_model"].get<std::string>());
    ExpectDoubles(c.d, e["d"], "d");
    ExpectDoubles(c.k, e["k"], "k");
    ExpectDoubles(c.r, e["r"], "r");
    ExpectDoubles(c.p, e["p"], "p");
  } else if (kind == "pose") {
    ASSERT_EQ(decoder.kind(), MessageKind::kPoseStamped);
    const PoseStamped p = decoder.DecodePoseStamped(data);
    ExpectHeader(p.header, e);
    ExpectDoubles(p.pose.translation, e["translation"], "position");
    ExpectDoubles(p.pose.rotation, e["rotation"], "orientation (w, x, y, z)");
  } else {
    ADD_FAILURE() << "unknown kind " << kind;
  }
}

}  // namespace vergence::recording::testing
