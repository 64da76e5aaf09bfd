// Fuzz target: the message decoder (recording/decode.h) and the typed decoders
// (recording/messages.h) in both wire formats. The first byte picks the type (its value modulo
// 5: tf2_msgs/TFMessage, sensor_msgs/Image, CompressedImage, CameraInfo,
// geometry_msgs/PoseStamped) and the wire format (bit 7: ROS 1, else CDR); the rest is the
// message. Checks: a rejection is an InputError; an accepted message re-encoded (canonically:
// no stray padding, CDR strings with their NUL, in the input's byte order) decodes to the same
// tree, re-encodes to the same bytes, and its typed decoder accepts both and gives the same
// values. Seeds (tests/fuzz/corpus/cdr_decoder/): the selector byte and payloads written by
// @foxglove/rosmsg2-serialization, @foxglove/cdr (big-endian) and genpy (ROS 1).
#include <cstring>
#include <map>
#include <memory>

#include "fuzz_common.h"
#include "vergence/recording/decode.h"
#include "vergence/recording/messages.h"
#include "vergence/recording/msg_definition.h"

namespace {

using namespace vergence::recording;

const std::string kSep = "\n" + std::string(80, '=') + "\nMSG: ";

std::string HeaderDef(bool ros1) {
  return ros1 ? kSep + "std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id"
              : kSep + "std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id" + kSep +
                    "builtin_interfaces/Time\nint32 sec\nuint32 nanosec";
}

struct Case {
  const char* type;
  std::string body;
};

Case CaseOf(int i, bool ros1) {
  const std::string quat =
      kSep + "geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w";
  const std::string vec = kSep + "geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z";
  switch (i) {
    case 0:
      return {"tf2_msgs/TFMessage",
              "geometry_msgs/TransformStamped[] transforms" + kSep +
                  "geometry_msgs/TransformStamped\nHeader header\nstring child_frame_id\n"
                  "Transform transform" +
                  HeaderDef(ros1) + kSep +
                  "geometry_msgs/Transform\nVector3 translation\nQuaternion rotation" + vec + quat};
    case 1:
      return {"sensor_msgs/Image",
              "Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n"
              "uint32 step\nuint8[] data" +
                  HeaderDef(ros1)};
    case 2:
      return {"sensor_msgs/CompressedImage",
              "Header header\nstring format\nuint8[] data" + HeaderDef(ros1)};
    case 3:
      return {"sensor_msgs/CameraInfo",
              std::string("Header header\nuint32 height\nuint32 width\nstring distortion_model\n") +
                  (ros1 ? "float64[] D\nfloat64[9] K\nfloat64[9] R\nfloat64[12] P\n"
                        : "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\n") +
                  "uint32 binning_x\nuint32 binning_y\nRegionOfInterest roi" + HeaderDef(ros1) +
                  kSep +
                  "sensor_msgs/RegionOfInterest\nuint32 x_offset\nuint32 y_offset\n"
                  "uint32 height\nuint32 width\nbool do_rectify"};
    default:
      return {"geometry_msgs/PoseStamped",
              "Header header\nPose pose" + HeaderDef(ros1) + kSep +
                  "geometry_msgs/Pose\nPoint position\nQuaternion orientation" + kSep +
                  "geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z" + quat};
  }
}

// The canonical encoding of a decoded tree.
class Encoder {
 public:
  Encoder(bool cdr, bool big_endian) : cdr_(cdr), big_endian_(big_endian) {
    if (cdr_) out_ = std::string("\0", 1) + (big_endian_ ? '\0' : '\1') + std::string(2, '\0');
  }
  std::string Run(const Value& root) {
    Struct(root);
    return out_;
  }

 private:
  void Align(int size) {
    if (!cdr_ || size <= 1) return;
    while ((out_.size() - 4) % static_cast<size_t>(size) != 0) out_ += '\0';
  }
  void U32(std::uint32_t v) {
    Align(4);
    unsigned char b[4];
    for (int i = 0; i < 4; ++i)
      b[big_endian_ ? 3 - i : i] = static_cast<unsigned char>(v >> (8 * i));
    out_.append(reinterpret_cast<const char*>(b), 4);
  }
  void Struct(const Value& v) {
    for (const Value& c : v.children) Field(c);
  }
  void Field(const Value& v) {
    if (!v.array) return Element(v);
    if (v.field->array != ArrayKind::kFixed) U32(v.count);
    const int size = PrimitiveSize(v.primitive);
    if (size > 0) {
      if (v.count > 0) Align(size);
      out_ += v.bytes;
      return;
    }
    for (const Value& c : v.children) Element(c);
  }
  void Element(const Value& v) {
    switch (v.primitive) {
      case Primitive::kMessage:
        return Struct(v);
      case Primitive::kString:
        U32(static_cast<std::uint32_t>(v.bytes.size() + (cdr_ ? 1 : 0)));
        out_ += v.bytes;
        if (cdr_) out_ += '\0';
        return;
      case Primitive::kWString:
        U32(static_cast<std::uint32_t>(v.bytes.size() / 4));
        out_ += v.bytes;
        return;
      case Primitive::kTime:
      case Primitive::kDuration:
        Align(4);
        out_ += v.bytes;
        return;
      default:
        Align(PrimitiveSize(v.primitive));
        out_ += v.bytes;
    }
  }
  bool cdr_, big_endian_;
  std::string out_;
};

bool Same(const Value& a, const Value& b) {
  if (a.primitive != b.primitive || a.array != b.array || a.count != b.count ||
      a.bytes != b.bytes || a.children.size() != b.children.size()) {
    return false;
  }
  for (size_t i = 0; i < a.children.size(); ++i) {
    if (!Same(a.children[i], b.children[i])) return false;
  }
  return true;
}

// The typed decoder's values, as text (doubles by their bits), for comparing two decodes.
std::string Typed(const TopicDecoder& d, int i, std::string_view data) {
  std::ostringstream s;
  const auto bits = [&](double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, 8);
    s << u << ' ';
  };
  const auto header = [&](const Header& h) {
    s << h.stamp.Nanoseconds() << ' ' << h.frame_id << ' ';
  };
  const auto transform = [&](const Transform& t) {
    for (double x : t.translation) bits(x);
    for (double x : t.rotation) bits(x);
  };
  switch (i) {
    case 0:
      for (const TransformStamped& t : d.DecodeTfMessage(data)) {
        header(t.header);
        s << t.child_frame_id << ' ';
        transform(t.transform);
      }
      break;
    case 1: {
      const Image im = d.DecodeImage(data);
      header(im.header);
      s << im.height << ' ' << im.width << ' ' << im.encoding << ' ' << im.big_endian << ' '
        << im.step << ' ' << im.data;
      break;
    }
    case 2: {
      const CompressedImage c = d.DecodeCompressedImage(data);
      header(c.header);
      s << c.format << ' ' << c.data;
      break;
    }
    case 3: {
      const CameraInfo c = d.DecodeCameraInfo(data);
      header(c.header);
      s << c.height << ' ' << c.width << ' ' << c.distortion_model << ' ';
      for (double x : c.d) bits(x);
      for (double x : c.k) bits(x);
      for (double x : c.r) bits(x);
      for (double x : c.p) bits(x);
      break;
    }
    default: {
      const PoseStamped p = d.DecodePoseStamped(data);
      header(p.header);
      transform(p.pose);
    }
  }
  return s.str();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const int which = data[0] % 5;
  const bool ros1 = (data[0] & 0x80) != 0;
  const std::string_view message(reinterpret_cast<const char*>(data) + 1, size - 1);
  // The ten definitions and decoders, parsed once.
  struct Parsed {
    MessageDefinitions defs;
    std::unique_ptr<TopicDecoder> typed;
  };
  static std::map<int, Parsed> parsed;
  Parsed& p = parsed[which * 2 + ros1];
  if (!p.typed) {
    const Case c = CaseOf(which, ros1);
    p.defs = ParseMessageDefinition(c.type, c.body, "fuzz");
    Topic topic;
    topic.name = "/fuzz";
    topic.type = c.type;
    topic.encoding = ros1 ? Encoding::kRos1 : Encoding::kCdr;
    topic.definition = c.body;
    p.typed = std::make_unique<TopicDecoder>(topic);
  }
  const MessageDefinitions& defs = p.defs;
  const TopicDecoder& typed = *p.typed;
  const WireFormat wire = ros1 ? WireFormat::kRos1 : WireFormat::kCdr;
  vergence::fuzz::RunParser([&] {
    const Value v = DecodeMessage(defs, wire, message, "/fuzz");
    const bool big_endian = !ros1 && message[1] == 0;
    const std::string again = Encoder(!ros1, big_endian).Run(v);
    Value w;
    std::string typed_first;
    try {
      w = DecodeMessage(defs, wire, again, "/fuzz");
      typed_first = Typed(typed, which, message);
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false,
                 std::string("a decoded message is rejected re-encoded or typed: ") + e.what());
    }
    FUZZ_CHECK(Same(v, w), "the re-encoded message decodes to another tree");
    FUZZ_CHECK(Encoder(!ros1, big_endian).Run(w) == again, "the canonical encoding is not stable");
    FUZZ_CHECK(Typed(typed, which, again) == typed_first, "typed values changed in the round trip");
  });
  return 0;
}
