#include "vergence/recording/messages.h"

#include <algorithm>

#include "vergence/recording/decode.h"
#include "vergence/recording/msg_definition.h"
#include "vergence/util/error.h"

namespace vergence::recording {

namespace {

// The built-in definitions of the types import reads, for topics whose file carries none:
// each type's fields as ROS 2 (CDR) or ROS 1 define them.
struct BuiltinType {
  const char* name;
  const char* ros2;
  const char* ros1;  // nullptr: as ROS 2
};

constexpr BuiltinType kBuiltinTypes[] = {
    {"tf2_msgs/TFMessage", "geometry_msgs/TransformStamped[] transforms\n", nullptr},
    {"tf/tfMessage", "geometry_msgs/TransformStamped[] transforms\n", nullptr},
    {"geometry_msgs/TransformStamped",
     "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n", nullptr},
    {"geometry_msgs/Transform",
     "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n", nullptr},
    {"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n", nullptr},
    {"geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n", nullptr},
    {"geometry_msgs/Quaternion", "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n", nullptr},
    {"geometry_msgs/Pose", "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
     nullptr},
    {"geometry_msgs/PoseStamped", "std_msgs/Header header\ngeometry_msgs/Pose pose\n", nullptr},
    {"std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n",
     "uint32 seq\ntime stamp\nstring frame_id\n"},
    {"builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n", nullptr},
    {"sensor_msgs/Image",
     "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n"
     "uint32 step\nuint8[] data\n",
     nullptr},
    {"sensor_msgs/CompressedImage", "std_msgs/Header header\nstring format\nuint8[] data\n",
     nullptr},
    {"sensor_msgs/RegionOfInterest",
     "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n", nullptr},
    {"sensor_msgs/CameraInfo",
     "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
     "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
     "uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n",
     "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
     "float64[] D\nfloat64[9] K\nfloat64[9] R\nfloat64[12] P\nuint32 binning_x\n"
     "uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n"},
};

// The definition text of `type` from the built-in table: its fields, then every other
// built-in type after a separator (the parser keeps what it is given; unused types cost
// nothing). Empty where `type` is not built in.
std::string BuiltinDefinition(const std::string& type, bool ros1) {
  const auto fields = [&](const BuiltinType& b) {
    return std::string(ros1 && b.ros1 ? b.ros1 : b.ros2);
  };
  std::string text;
  for (const BuiltinType& b : kBuiltinTypes) {
    if (b.name == type) text = fields(b);
  }
  if (text.empty()) return text;
  for (const BuiltinType& b : kBuiltinTypes) {
    if (b.name != type) text += std::string(80, '=') + "\nMSG: " + b.name + "\n" + fields(b);
  }
  return text;
}

std::string BaseName(const std::string& normalised) {
  const size_t slash = normalised.rfind('/');
  return slash == std::string::npos ? normalised : normalised.substr(slash + 1);
}

}  // namespace

MessageKind KindOfType(const std::string& type) {
  const std::string t = NormaliseTypeName(type);
  const std::string base = BaseName(t);
  // The geometry and tf types by their name in any package (a PoseStamped of the robot's own
  // package reads by its field names); the sensor types only as sensor_msgs defines them.
  if (base == "TFMessage" || base == "tfMessage") return MessageKind::kTfMessage;
  if (base == "PoseStamped") return MessageKind::kPoseStamped;
  if (base == "TransformStamped") return MessageKind::kTransformStamped;
  if (t == "sensor_msgs/Image") return MessageKind::kImage;
  if (t == "sensor_msgs/CompressedImage") return MessageKind::kCompressedImage;
  if (t == "sensor_msgs/CameraInfo") return MessageKind::kCameraInfo;
  return MessageKind::kOther;
}

struct TopicDecoder::Impl {
  std::string topic;
  std::string type;
  WireFormat format = WireFormat::kCdr;
  MessageDefinitions defs;

  std::string Prefix() const { return "topic '" + topic + "' (" + type + "): "; }

  [[noreturn]] void Fail(const std::string& path, const Value* v, const std::string& what) const {
    throw InputError(Prefix() + "field '" + path + "'" +
                     (v ? " at byte " + std::to_string(v->offset) : std::string()) + ": " + what);
  }

  // The field `name` of the struct `v` (the first of `names` that exists).
  const Value& Get(const Value& v, const std::string& path,
                   std::initializer_list<const char*> names) const {
    for (const char* n : names) {
      if (const Value* c = v.Find(n)) return *c;
    }
    std::string expected;
    for (const char* n : names) expected += std::string(expected.empty() ? "'" : " or '") + n + "'";
    Fail(path, &v, "the definition has no field " + expected);
  }

  double Number(const Value& s, const std::string& path, const char* name) const {
    const Value& v = Get(s, path, {name});
    const bool numeric = v.primitive != Primitive::kMessage && v.primitive != Primitive::kString &&
                         v.primitive != Primitive::kWString && v.primitive != Primitive::kTime &&
                         v.primitive != Primitive::kDuration;
    if (!numeric || v.array) Fail(path + "." + name, &v, "expected a number");
    return v.AsDouble();
  }

  const Value& Struct(const Value& s, const std::string& path, const char* name) const {
    const Value& v = Get(s, path, {name});
    if (v.primitive != Primitive::kMessage || v.array)
      Fail(path + "." + name, &v, "expected a message");
    return v;
  }

  std::string String(const Value& s, const std::string& path, const char* name) const {
    const Value& v = Get(s, path, {name});
    if (v.primitive != Primitive::kString || v.array)
      Fail(path + "." + name, &v, "expected a string");
    return v.AsString();
  }

  std::string_view Bytes(const Value& s, const std::string& path, const char* name) const {
    const Value& v = Get(s, path, {name});
    if ((v.primitive != Primitive::kUint8 && v.primitive != Primitive::kInt8) || !v.array) {
      Fail(path + "." + name, &v, "expected a uint8[] array");
    }
    return v.bytes;
  }

  Stamp ReadStamp(const Value& v, const std::string& path) const {
    if (v.primitive == Primitive::kTime && !v.array) return {v.TimeSec(), v.TimeNsec()};
    if (v.primitive != Primitive::kMessage || v.array) Fail(path, &v, "expected a time");
    const Value& sec = Get(v, path, {"sec", "secs"});
    const Value& nsec = Get(v, path, {"nanosec", "nsec", "nsecs"});
    if (sec.array || nsec.array || sec.primitive == Primitive::kMessage ||
        nsec.primitive == Primitive::kMessage || sec.primitive == Primitive::kString ||
        nsec.primitive == Primitive::kString) {
      Fail(path, &v, "expected integer seconds and nanoseconds");
    }
    return {sec.AsInt(), static_cast<std::uint32_t>(nsec.AsUint())};
  }

  Header ReadHeader(const Value& s, const std::string& path) const {
    const Value& h = Struct(s, path, "header");
    const std::string p = Join(path, "header");
    return {ReadStamp(Get(h, p, {"stamp"}), p + ".stamp"), String(h, p, "frame_id")};
  }

  // Two fields of `s`: a vector (x, y, z) and a quaternion (x, y, z, w → w, x, y, z).
  Transform ReadTransform(const Value& s, const std::string& path, const char* position,
                          const char* orientation) const {
    Transform t;
    const Value& a = Struct(s, path, position);
    const Value& q = Struct(s, path, orientation);
    const std::string pa = Join(path, position), pq = Join(path, orientation);
    t.translation = {Number(a, pa, "x"), Number(a, pa, "y"), Number(a, pa, "z")};
    t.rotation = {Number(q, pq, "w"), Number(q, pq, "x"), Number(q, pq, "y"), Number(q, pq, "z")};
    return t;
  }

  TransformStamped ReadTransformStamped(const Value& s, const std::string& path) const {
    TransformStamped t;
    t.header = ReadHeader(s, path);
    t.child_frame_id = String(s, path, "child_frame_id");
    const Value& tr = Struct(s, path, "transform");
    t.transform = ReadTransform(tr, Join(path, "transform"), "translation", "rotation");
    return t;
  }

  // A float64 array of `n` elements (0: any), the first of `names` that exists.
  std::vector<double> Doubles(const Value& s, const std::string& path,
                              std::initializer_list<const char*> names, std::uint32_t n) const {
    const Value& v = Get(s, path, names);
    const std::string p = Join(path, v.field->name);
    if (!v.array || (v.primitive != Primitive::kFloat64 && v.primitive != Primitive::kFloat32)) {
      Fail(p, &v, "expected a float64 array");
    }
    if (n != 0 && v.count != n) {
      Fail(p, &v, "expected " + std::to_string(n) + " elements, got " + std::to_string(v.count));
    }
    std::vector<double> out(v.count);
    for (std::uint32_t i = 0; i < v.count; ++i) out[i] = v.AsDouble(i);
    return out;
  }

  static std::string Join(const std::string& path, const std::string& name) {
    return path.empty() ? name : path + "." + name;
  }

  Value Decode(std::string_view data) const {
    if (defs.main.empty()) {
      throw InputError(Prefix() +
                       "expected a type import reads (tf2_msgs/TFMessage, "
                       "sensor_msgs/Image, CompressedImage, CameraInfo, geometry_msgs/PoseStamped, "
                       "TransformStamped)");
    }
    return DecodeMessage(defs, format, data, topic);
  }
};

TopicDecoder::TopicDecoder(const Topic& topic) : kind_(KindOfType(topic.type)) {
  impl_ = std::make_unique<Impl>();
  impl_->topic = topic.name;
  impl_->type = topic.type;
  if (kind_ == MessageKind::kOther) return;
  if (topic.encoding != Encoding::kCdr && topic.encoding != Encoding::kRos1) {
    throw InputError(impl_->Prefix() +
                     "its messages are neither CDR nor ROS 1 serialised "
                     "(expected one of them to decode the type)");
  }
  impl_->format = topic.encoding == Encoding::kCdr ? WireFormat::kCdr : WireFormat::kRos1;
  std::string text = topic.definition;
  const std::string type = NormaliseTypeName(topic.type);
  if (text.empty()) text = BuiltinDefinition(type, topic.encoding == Encoding::kRos1);
  if (text.empty()) {
    throw InputError(impl_->Prefix() +
                     "the file carries no definition of the type, and it is "
                     "not one of the built-in types (expected a definition)");
  }
  impl_->defs = ParseMessageDefinition(type, text, "topic '" + topic.name + "'");
}

TopicDecoder::~TopicDecoder() = default;
TopicDecoder::TopicDecoder(TopicDecoder&&) noexcept = default;
TopicDecoder& TopicDecoder::operator=(TopicDecoder&&) noexcept = default;

std::vector<TransformStamped> TopicDecoder::DecodeTfMessage(std::string_view data) const {
  const Value m = impl_->Decode(data);
  const Value& list = impl_->Get(m, "", {"transforms"});
  if (!list.array || list.primitive != Primitive::kMessage) {
    impl_->Fail("transforms", &list, "expected an array of geometry_msgs/TransformStamped");
  }
  std::vector<TransformStamped> out;
  out.reserve(list.count);
  for (std::uint32_t i = 0; i < list.count; ++i) {
    out.push_back(
        impl_->ReadTransformStamped(list.children[i], "transforms[" + std::to_string(i) + "]"));
  }
  return out;
}

Image TopicDecoder::DecodeImage(std::string_view data) const {
  const Value m = impl_->Decode(data);
  Image im;
  im.header = impl_->ReadHeader(m, "");
  im.height = static_cast<std::uint32_t>(impl_->Number(m, "", "height"));
  im.width = static_cast<std::uint32_t>(impl_->Number(m, "", "width"));
  im.encoding = impl_->String(m, "", "encoding");
  im.big_endian = impl_->Number(m, "", "is_bigendian") != 0;
  im.step = static_cast<std::uint32_t>(impl_->Number(m, "", "step"));
  im.data = impl_->Bytes(m, "", "data");
  return im;
}

CompressedImage TopicDecoder::DecodeCompressedImage(std::string_view data) const {
  const Value m = impl_->Decode(data);
  return {impl_->ReadHeader(m, ""), impl_->String(m, "", "format"), impl_->Bytes(m, "", "data")};
}

CameraInfo TopicDecoder::DecodeCameraInfo(std::string_view data) const {
  const Value m = impl_->Decode(data);
  CameraInfo c;
  c.header = impl_->ReadHeader(m, "");
  c.height = static_cast<std::uint32_t>(impl_->Number(m, "", "height"));
  c.width = static_cast<std::uint32_t>(impl_->Number(m, "", "width"));
  c.distortion_model = impl_->String(m, "", "distortion_model");
  c.d = impl_->Doubles(m, "", {"d", "D"}, 0);
  const std::vector<double> k = impl_->Doubles(m, "", {"k", "K"}, 9);
  const std::vector<double> r = impl_->Doubles(m, "", {"r", "R"}, 9);
  const std::vector<double> p = impl_->Doubles(m, "", {"p", "P"}, 12);
  std::copy(k.begin(), k.end(), c.k.begin());
  std::copy(r.begin(), r.end(), c.r.begin());
  std::copy(p.begin(), p.end(), c.p.begin());
  return c;
}

PoseStamped TopicDecoder::DecodePoseStamped(std::string_view data) const {
  const Value m = impl_->Decode(data);
  PoseStamped p;
  p.header = impl_->ReadHeader(m, "");
  p.pose = impl_->ReadTransform(impl_->Struct(m, "", "pose"), "pose", "position", "orientation");
  return p;
}

TransformStamped TopicDecoder::DecodeTransformStamped(std::string_view data) const {
  return impl_->ReadTransformStamped(impl_->Decode(data), "");
}

}  // namespace vergence::recording
