#include "vergence/util/error.h"

#include <string_view>

namespace vergence {

namespace internal {

void CheckFailed(const char* file, int line, const char* condition, const std::string& message) {
  // __FILE__ may be absolute: keep the part from the repository's top folder on.
  std::string_view path(file);
  for (const std::string_view top : {"/src/", "/apps/", "/tests/"}) {
    const size_t at = path.rfind(top);
    if (at != std::string_view::npos) {
      path.remove_prefix(at + 1);
      break;
    }
  }
  throw InternalError(std::string(path) + ":" + std::to_string(line) + ": " + message +
                      " (check '" + condition + "' failed)");
}

}  // namespace internal

std::string Where(const std::string& file, int line, const std::string& field) {
  std::string out;
  if (!file.empty()) out += file;
  if (line > 0) out += (out.empty() ? "line " : ":") + std::to_string(line);
  if (!field.empty()) out += (out.empty() ? "" : ": ") + std::string("field '") + field + "'";
  if (!out.empty()) out += ": ";
  return out;
}

void Require(bool ok, const std::string& what, const std::string& file, int line,
             const std::string& field) {
  if (!ok) throw InputError(Where(file, line, field) + what);
}

void Require(bool ok, const Parameter& parameter, const std::string& what) {
  if (!ok) throw InputError(parameter, what);
}

namespace {
constexpr char kOpen = '\x1e', kClose = '\x1f';
std::string FieldName(const std::string& name) { return name; }
}  // namespace

std::string Param(const std::string& name) { return kOpen + name + kClose; }

namespace {
// A parameter's name: letters, digits and "_.-", never empty. Marker characters around
// anything else are not a reference: they came from quoted input text.
bool IsParameterName(std::string_view name) {
  if (name.empty()) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

// The reference that starts at message[open] (a kOpen): the position of its kClose, or npos
// when the marker does not start a reference.
size_t ReferenceEnd(const std::string& message, size_t open) {
  const size_t close = message.find(kClose, open + 1);
  if (close == std::string::npos) return close;
  return IsParameterName(std::string_view(message).substr(open + 1, close - open - 1))
             ? close
             : std::string::npos;
}
}  // namespace

std::string RenderParameters(const std::string& message,
                             const std::function<std::string(const std::string&)>& name_of) {
  // Input text quoted into a message may hold any byte. A control character other than a
  // newline or a tab is shown escaped (\xNN): a NUL would end what() early, and a marker that
  // starts no reference would swallow the text that follows it.
  std::string out;
  for (size_t at = 0; at < message.size(); ++at) {
    const char c = message[at];
    if (c == kOpen) {
      const size_t close = ReferenceEnd(message, at);
      if (close != std::string::npos) {
        out += name_of(message.substr(at + 1, close - at - 1));
        at = close;
        continue;
      }
    }
    const auto byte = static_cast<unsigned char>(c);
    if ((byte < 0x20 && c != '\n' && c != '\t') || byte == 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    } else {
      out += c;
    }
  }
  return out;
}

std::string WithFieldNames(const std::string& message) {
  return RenderParameters(message, FieldName);
}

InputError::InputError(const std::string& message)
    : std::runtime_error(RenderParameters(message, FieldName)), message_(message) {
  // "<ref>: ..." is about that parameter, however it was built.
  const size_t close =
      message.empty() || message[0] != kOpen ? std::string::npos : ReferenceEnd(message, 0);
  if (close != std::string::npos && message.compare(close + 1, 2, ": ") == 0) {
    parameter_ = message.substr(1, close - 1);
  }
}

InputError::InputError(const Parameter& parameter, const std::string& message)
    : InputError(Param(parameter.name) + ": " + message) {}

std::string InputError::Render(
    const std::function<std::string(const std::string&)>& name_of) const {
  return RenderParameters(message_, name_of);
}

}  // namespace vergence
