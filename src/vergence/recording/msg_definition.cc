#include "vergence/recording/msg_definition.h"

#include <algorithm>
#include <charconv>
#include <utility>

#include "vergence/util/error.h"

namespace vergence::recording {

namespace {

// How deep message types may nest (real ones: under 10), so that decoding, which recurses
// once per level, has a bounded stack.
constexpr int kMaxNesting = 100;

struct Builtin {
  std::string_view name;
  Primitive primitive;
};

constexpr Builtin kBuiltins[] = {
    {"bool", Primitive::kBool},         {"byte", Primitive::kUint8},
    {"char", Primitive::kUint8},        {"int8", Primitive::kInt8},
    {"uint8", Primitive::kUint8},       {"int16", Primitive::kInt16},
    {"uint16", Primitive::kUint16},     {"int32", Primitive::kInt32},
    {"uint32", Primitive::kUint32},     {"int64", Primitive::kInt64},
    {"uint64", Primitive::kUint64},     {"float32", Primitive::kFloat32},
    {"float64", Primitive::kFloat64},   {"string", Primitive::kString},
    {"wstring", Primitive::kWString},   {"time", Primitive::kTime},
    {"duration", Primitive::kDuration},
};

std::string_view Trim(std::string_view s) {
  const auto not_space = [](char c) { return c != ' ' && c != '\t' && c != '\r'; };
  while (!s.empty() && !not_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && !not_space(s.back())) s.remove_suffix(1);
  return s;
}

bool IsIdentifier(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '/';
    if (!ok) return false;
  }
  return true;
}

// The line-by-line parser of one definition text.
class Parser {
 public:
  Parser(const std::string& main, std::string_view text, const std::string& what)
      : text_(text), what_(what) {
    defs_.main = NormaliseTypeName(main);
    if (defs_.main.empty()) Fail(0, "expected a type name, got an empty one");
  }

  MessageDefinitions Run() {
    MessageType* current = Begin(defs_.main, 0);
    int line_no = 0;
    bool after_separator = false;
    size_t pos = 0;
    while (pos <= text_.size()) {
      const size_t end = std::min(text_.find('\n', pos), text_.size());
      const std::string_view line = Trim(text_.substr(pos, end - pos));
      pos = end + 1;
      ++line_no;
      if (line.empty()) continue;
      if (line.find_first_not_of('=') == std::string_view::npos) {
        after_separator = true;
        continue;
      }
      if (after_separator) {
        after_separator = false;
        current = Section(line, line_no);
        continue;
      }
      if (line.front() == '#') continue;
      if (current != nullptr) ParseField(*current, line, line_no);
    }
    Check();
    return std::move(defs_);
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& text) const {
    std::string where = what_.empty() ? "" : what_ + ": ";
    where += "message definition of '" + current_name_ + "'";
    if (line > 0) where += ", line " + std::to_string(line);
    throw InputError(where + ": " + text);
  }

  // Starts the type `name`; nullptr (its lines are skipped) where it is defined already.
  MessageType* Begin(const std::string& name, int line) {
    current_name_ = name;
    if (!IsIdentifier(name)) Fail(line, "expected a type name 'pkg/Type', got '" + name + "'");
    const auto [it, added] = defs_.types.try_emplace(name);
    if (!added) return nullptr;
    it->second.name = name;
    const size_t slash = name.rfind('/');
    package_ = slash == std::string::npos ? "" : name.substr(0, slash);
    return &it->second;
  }

  MessageType* Section(std::string_view line, int line_no) {
    if (line.substr(0, 4) != "MSG:") {
      Fail(line_no,
           "expected 'MSG: pkg/Type' after a line of '=', got '" + std::string(line) + "'");
    }
    return Begin(NormaliseTypeName(Trim(line.substr(4))), line_no);
  }

  void ParseField(MessageType& type, std::string_view line, int line_no) {
    const size_t type_end = line.find_first_of(" \t");
    if (type_end == std::string_view::npos) {
      Fail(line_no, "expected 'TYPE NAME', got '" + std::string(line) + "'");
    }
    const std::string_view type_token = line.substr(0, type_end);
    std::string_view rest = Trim(line.substr(type_end));
    const size_t name_end = std::min(rest.find_first_of(" \t=#"), rest.size());
    const std::string_view name = rest.substr(0, name_end);
    if (name.empty() || !IsIdentifier(name) || name.find('/') != std::string_view::npos) {
      Fail(line_no, "expected a field name after '" + std::string(type_token) + "', got '" +
                        std::string(rest) + "'");
    }
    rest = Trim(rest.substr(name_end));
    if (!rest.empty() && rest.front() == '=') return;  // a constant: not on the wire
    MessageField field;
    field.name = std::string(name);
    field.line = line_no;
    ParseType(type_token, field);
    type.fields.push_back(std::move(field));
  }

  std::uint32_t Number(std::string_view digits, int line_no, std::string_view token) const {
    std::uint32_t n = 0;
    const auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (digits.empty() || ec != std::errc() || p != digits.data() + digits.size()) {
      Fail(line_no,
           "expected a count in '" + std::string(token) + "', got '" + std::string(digits) + "'");
    }
    return n;
  }

  void ParseType(std::string_view token, MessageField& field) {
    std::string_view base = token;
    const size_t bracket = token.find('[');
    if (bracket != std::string_view::npos) {
      if (token.back() != ']')
        Fail(field.line, "expected ']' at the end of '" + std::string(token) + "'");
      std::string_view inside = token.substr(bracket + 1, token.size() - bracket - 2);
      base = token.substr(0, bracket);
      if (inside.empty()) {
        field.array = ArrayKind::kUnbounded;
      } else if (inside.substr(0, 2) == "<=") {
        field.array = ArrayKind::kBounded;
        field.array_size = Number(inside.substr(2), field.line, token);
      } else {
        field.array = ArrayKind::kFixed;
        field.array_size = Number(inside, field.line, token);
      }
    }
    const size_t bound = base.find("<=");
    if (bound != std::string_view::npos) {
      const std::string_view s = base.substr(0, bound);
      if (s != "string" && s != "wstring") {
        Fail(field.line, "expected 'string<=N' or 'wstring<=N', got '" + std::string(base) + "'");
      }
      field.string_bound = Number(base.substr(bound + 2), field.line, token);
      base = s;
    }
    for (const Builtin& b : kBuiltins) {
      if (b.name == base) {
        field.primitive = b.primitive;
        return;
      }
    }
    if (!IsIdentifier(base)) Fail(field.line, "expected a type, got '" + std::string(base) + "'");
    field.primitive = Primitive::kMessage;
    if (base.find('/') != std::string_view::npos) {
      field.type = NormaliseTypeName(base);
    } else if (base == "Header") {
      field.type = "std_msgs/Header";
    } else {
      field.type = package_.empty() ? std::string(base) : package_ + "/" + std::string(base);
    }
  }

  // Every message field names a defined type; no type contains itself.
  void Check() {
    for (const auto& [name, type] : defs_.types) {
      current_name_ = name;
      for (const MessageField& f : type.fields) {
        if (f.primitive == Primitive::kMessage && !defs_.types.count(f.type)) {
          Fail(f.line, "field '" + f.name + "' has type '" + f.type +
                           "', which the definition does not define (expected a section 'MSG: " +
                           f.type + "')");
        }
      }
    }
    std::map<std::string, int> depth;  // 0: on the path; else the type's nesting depth
    if (Depth(defs_.main, depth) > kMaxNesting) {
      current_name_ = defs_.main;
      Fail(0, "types nest " + std::to_string(depth[defs_.main]) + " deep (expected at most " +
                  std::to_string(kMaxNesting) + ")");
    }
  }

  // The nesting depth of `name` (1: no message fields); fails on a type that contains itself.
  int Depth(const std::string& name, std::map<std::string, int>& depth) {
    depth[name] = 0;
    int deepest = 0;
    for (const MessageField& f : defs_.types.at(name).fields) {
      if (f.primitive != Primitive::kMessage) continue;
      const auto it = depth.find(f.type);
      if (it != depth.end() && it->second == 0) {
        current_name_ = name;
        Fail(f.line, "field '" + f.name + "' of type '" + f.type +
                         "' contains itself (expected a type without cycles)");
      }
      // Past the limit the depth is not needed exactly: stop descending.
      const int d =
          it != depth.end() ? it->second : (deepest > kMaxNesting ? 0 : Depth(f.type, depth));
      deepest = std::max(deepest, d);
    }
    return depth[name] = deepest + 1;
  }

  std::string_view text_;
  const std::string& what_;
  MessageDefinitions defs_;
  std::string current_name_;
  std::string package_;
};

}  // namespace

std::string_view PrimitiveName(Primitive p) {
  if (p == Primitive::kMessage) return "message";
  for (const Builtin& b : kBuiltins) {
    if (b.primitive == p && b.name != "byte" && b.name != "char") return b.name;
  }
  return "?";
}

int PrimitiveSize(Primitive p) {
  switch (p) {
    case Primitive::kBool:
    case Primitive::kInt8:
    case Primitive::kUint8:
      return 1;
    case Primitive::kInt16:
    case Primitive::kUint16:
      return 2;
    case Primitive::kInt32:
    case Primitive::kUint32:
    case Primitive::kFloat32:
      return 4;
    case Primitive::kInt64:
    case Primitive::kUint64:
    case Primitive::kFloat64:
    case Primitive::kTime:
    case Primitive::kDuration:
      return 8;
    case Primitive::kString:
    case Primitive::kWString:
    case Primitive::kMessage:
      return 0;
  }
  return 0;
}

std::string NormaliseTypeName(std::string_view name) {
  std::string s(Trim(name));
  const size_t first = s.find('/');
  if (first != std::string::npos && s.compare(first, 5, "/msg/") == 0) s.erase(first, 4);
  return s;
}

MessageDefinitions ParseMessageDefinition(const std::string& type, std::string_view text,
                                          const std::string& what) {
  return Parser(type, text, what).Run();
}

}  // namespace vergence::recording
