#include "vergence/recording/decode.h"

#include <array>
#include <bit>
#include <cstring>

#include "vergence/util/error.h"

namespace vergence::recording {

namespace {

// The wire formats: where a value starts (alignment), how a length reads, whether strings
// carry a NUL. Decoder<Wire> walks the definition the same way for both.
struct Ros1Wire {
  static constexpr bool kNulTerminated = false;
  bool big_endian = false;
  std::size_t Begin(std::string_view) { return 0; }
  std::size_t Align(std::size_t pos, int) const { return pos; }
};

struct CdrWire {
  static constexpr bool kNulTerminated = true;
  static constexpr std::size_t kOrigin = 4;  // alignment counts from the end of the header
  bool big_endian = false;
  std::size_t Begin(std::string_view data) {
    if (data.size() < 4 || data[0] != 0 || (data[1] != 0 && data[1] != 1)) {
      std::string got;
      for (std::size_t i = 0; i < std::min<std::size_t>(2, data.size()); ++i) {
        got += (i ? " " : "") + std::to_string(static_cast<unsigned char>(data[i]));
      }
      throw InputError(
          "expected the CDR encapsulation header 00 01 (little-endian) or 00 00 "
          "(big-endian) and 2 option bytes at byte 0, got " +
          (data.size() < 4 ? std::to_string(data.size()) + " bytes" : got));
    }
    big_endian = data[1] == 0;
    return kOrigin;
  }
  std::size_t Align(std::size_t pos, int size) const {
    const std::size_t a = static_cast<std::size_t>(size > 8 ? 8 : size);
    if (a <= 1) return pos;
    const std::size_t rel = pos - kOrigin;
    return kOrigin + (rel + a - 1) / a * a;
  }
};

template <class T>
T Load(const char* p, bool big_endian) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) {
    auto u = std::bit_cast<std::array<unsigned char, sizeof(T)>>(v);
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(u[i], u[sizeof(T) - 1 - i]);
    v = std::bit_cast<T>(u);
  }
  return v;
}

template <class Wire>
class Decoder {
 public:
  Decoder(const MessageDefinitions& defs, std::string_view data, const std::string& topic)
      : defs_(defs), data_(data), topic_(topic) {}

  Value Run() {
    try {
      pos_ = wire_.Begin(data_);
    } catch (const InputError& e) {
      throw InputError(Prefix() + e.what());
    }
    Value root;
    Struct(defs_.Main(), root);
    return root;
  }

 private:
  std::string Prefix() const { return "topic '" + topic_ + "' (" + defs_.main + "): "; }

  std::string Path() const {
    std::string s;
    for (const auto& [field, index] : path_) {
      if (!s.empty() && index < 0) s += '.';
      if (index < 0) {
        s += field->name;
      } else {
        s += "[" + std::to_string(index) + "]";
      }
    }
    return s.empty() ? "(the message)" : s;
  }

  [[noreturn]] void Fail(std::size_t at, const std::string& what) const {
    throw InputError(Prefix() + "field '" + Path() + "' at byte " + std::to_string(at) + ": " +
                     what);
  }

  // `n` bytes at the current position (after alignment to `align`), bounds-checked.
  std::string_view Take(std::uint64_t n, int align, const char* what) {
    const std::size_t start = wire_.Align(pos_, align);
    if (start > data_.size() || n > data_.size() - start) {
      Fail(start, "expected " + std::to_string(n) + " bytes of " + what + ", " +
                      std::to_string(start > data_.size() ? 0 : data_.size() - start) +
                      " left in the message of " + std::to_string(data_.size()) + " bytes");
    }
    pos_ = start + n;
    return data_.substr(start, n);
  }

  std::uint32_t Length(const char* what) {
    return Load<std::uint32_t>(Take(4, 4, what).data(), wire_.big_endian);
  }

  void Struct(const MessageType& type, Value& out) {
    // Every value but an empty message takes a byte at least, and types nest at most 100
    // deep: more values than that bound are arrays of empty messages, refused before they
    // multiply (a fixed array of them inside another).
    values_ += 1 + type.fields.size();
    if (values_ > 128 * (data_.size() + 64)) {
      Fail(pos_, "expected at most " + std::to_string(128 * (data_.size() + 64)) +
                     " values in a message of " + std::to_string(data_.size()) +
                     " bytes (arrays of empty messages?)");
    }
    out.primitive = Primitive::kMessage;
    out.offset = pos_;
    out.children.resize(type.fields.size());
    for (std::size_t i = 0; i < type.fields.size(); ++i) {
      const MessageField& f = type.fields[i];
      path_.push_back({&f, -1});
      Field(f, out.children[i]);
      path_.pop_back();
    }
  }

  void Field(const MessageField& f, Value& out) {
    out.field = &f;
    out.primitive = f.primitive;
    out.big_endian = wire_.big_endian;
    if (f.array == ArrayKind::kNone) {
      Element(f, out);
      return;
    }
    out.array = true;
    out.count = f.array == ArrayKind::kFixed ? f.array_size : Length("an array length");
    if (f.array == ArrayKind::kBounded && out.count > f.array_size) {
      Fail(pos_ - 4, "expected at most " + std::to_string(f.array_size) + " elements, got " +
                         std::to_string(out.count));
    }
    const int size = PrimitiveSize(f.primitive);
    if (size > 0) {
      out.offset = wire_.Align(pos_, size);
      if (out.count > 0) out.bytes = Take(std::uint64_t{out.count} * size, size, "array elements");
      return;
    }
    // Strings and messages take at least one byte each (but an empty message): a count
    // beyond the bytes left is refused before anything is allocated.
    const std::size_t left = pos_ <= data_.size() ? data_.size() - pos_ : 0;
    if (out.count > left) {
      Fail(pos_, "expected at most " + std::to_string(left) + " elements in the " +
                     std::to_string(left) + " bytes left, got a count of " +
                     std::to_string(out.count));
    }
    out.offset = pos_;
    out.children.resize(out.count);
    for (std::uint32_t i = 0; i < out.count; ++i) {
      path_.push_back({&f, static_cast<std::int64_t>(i)});
      out.children[i].field = &f;
      out.children[i].big_endian = wire_.big_endian;
      Element(f, out.children[i]);
      path_.pop_back();
    }
  }

  // One value of the field's element type.
  void Element(const MessageField& f, Value& out) {
    out.primitive = f.primitive;
    switch (f.primitive) {
      case Primitive::kMessage:
        Struct(defs_.Get(f.type), out);
        return;
      case Primitive::kString:
        out.bytes = String(1, "string");
        return;
      case Primitive::kWString:
        out.bytes = String(4, "wstring");
        return;
      case Primitive::kTime:
      case Primitive::kDuration:
        out.offset = wire_.Align(pos_, 4);
        out.bytes = Take(8, 4, PrimitiveName(f.primitive).data());
        return;
      default: {
        const int size = PrimitiveSize(f.primitive);
        out.offset = wire_.Align(pos_, size);
        out.bytes = Take(size, size, PrimitiveName(f.primitive).data());
      }
    }
  }

  // A string: its characters without the CDR NUL (CDR: a length of 0 is read as empty).
  std::string_view String(int char_size, const char* what) {
    const std::uint32_t n = Length("a string length");
    const std::size_t at = pos_;
    const std::string_view s = Take(std::uint64_t{n} * char_size, 1, what);
    if (!Wire::kNulTerminated || n == 0 || char_size != 1) return s;
    if (s.back() != '\0') {
      Fail(at, "expected the string's terminating NUL at byte " + std::to_string(at + n - 1));
    }
    return s.substr(0, s.size() - 1);
  }

  const MessageDefinitions& defs_;
  std::string_view data_;
  const std::string& topic_;
  Wire wire_;
  std::size_t pos_ = 0;
  std::uint64_t values_ = 0;
  std::vector<std::pair<const MessageField*, std::int64_t>> path_;
};

template <class T>
T Element(const Value& v, std::uint32_t i) {
  VERGENCE_CHECK(std::uint64_t{i} * sizeof(T) + sizeof(T) <= v.bytes.size(),
                 "element " + std::to_string(i) + " of a value of " +
                     std::to_string(v.bytes.size()) + " bytes");
  return Load<T>(v.bytes.data() + std::size_t{i} * sizeof(T), v.big_endian);
}

}  // namespace

const Value* Value::Find(std::string_view name) const {
  if (primitive != Primitive::kMessage || array) return nullptr;
  for (const Value& c : children) {
    if (c.field != nullptr && c.field->name == name) return &c;
  }
  return nullptr;
}

double Value::AsDouble(std::uint32_t i) const {
  switch (primitive) {
    case Primitive::kFloat32:
      return Element<float>(*this, i);
    case Primitive::kFloat64:
      return Element<double>(*this, i);
    case Primitive::kInt8:
    case Primitive::kInt16:
    case Primitive::kInt32:
    case Primitive::kInt64:
      return static_cast<double>(AsInt(i));
    default:
      return static_cast<double>(AsUint(i));
  }
}

std::int64_t Value::AsInt(std::uint32_t i) const {
  switch (primitive) {
    case Primitive::kInt8:
      return Element<std::int8_t>(*this, i);
    case Primitive::kInt16:
      return Element<std::int16_t>(*this, i);
    case Primitive::kInt32:
      return Element<std::int32_t>(*this, i);
    case Primitive::kInt64:
      return Element<std::int64_t>(*this, i);
    case Primitive::kFloat32:
    case Primitive::kFloat64:
      return static_cast<std::int64_t>(AsDouble(i));
    default:
      return static_cast<std::int64_t>(AsUint(i));
  }
}

std::uint64_t Value::AsUint(std::uint32_t i) const {
  switch (primitive) {
    case Primitive::kBool:
    case Primitive::kUint8:
      return Element<std::uint8_t>(*this, i);
    case Primitive::kUint16:
      return Element<std::uint16_t>(*this, i);
    case Primitive::kUint32:
      return Element<std::uint32_t>(*this, i);
    case Primitive::kUint64:
      return Element<std::uint64_t>(*this, i);
    case Primitive::kInt8:
    case Primitive::kInt16:
    case Primitive::kInt32:
    case Primitive::kInt64:
      return static_cast<std::uint64_t>(AsInt(i));
    default:
      VERGENCE_CHECK(false, "a " + std::string(PrimitiveName(primitive)) + " read as a number");
  }
}

std::int64_t Value::TimeSec() const {
  VERGENCE_CHECK(primitive == Primitive::kTime || primitive == Primitive::kDuration,
                 "TimeSec of a " + std::string(PrimitiveName(primitive)));
  return primitive == Primitive::kTime ? std::int64_t{Element<std::uint32_t>(*this, 0)}
                                       : std::int64_t{Element<std::int32_t>(*this, 0)};
}

std::uint32_t Value::TimeNsec() const {
  VERGENCE_CHECK(primitive == Primitive::kTime || primitive == Primitive::kDuration,
                 "TimeNsec of a " + std::string(PrimitiveName(primitive)));
  return Element<std::uint32_t>(*this, 1);
}

Value DecodeMessage(const MessageDefinitions& defs, WireFormat format, std::string_view data,
                    const std::string& topic) {
  if (format == WireFormat::kCdr) return Decoder<CdrWire>(defs, data, topic).Run();
  return Decoder<Ros1Wire>(defs, data, topic).Run();
}

}  // namespace vergence::recording
