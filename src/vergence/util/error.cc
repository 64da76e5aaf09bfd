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

std::string RenderParameters(const std::string& message,
                             const std::function<std::string(const std::string&)>& name_of) {
  std::string out;
  size_t at = 0;
  while (at < message.size()) {
    const size_t open = message.find(kOpen, at);
    const size_t close = open == std::string::npos ? open : message.find(kClose, open + 1);
    if (close == std::string::npos) {
      out.append(message, at, std::string::npos);
      break;
    }
    out.append(message, at, open - at);
    out += name_of(message.substr(open + 1, close - open - 1));
    at = close + 1;
  }
  return out;
}

std::string WithFieldNames(const std::string& message) {
  return RenderParameters(message, FieldName);
}

InputError::InputError(const std::string& message)
    : std::runtime_error(RenderParameters(message, FieldName)), message_(message) {
  // "<ref>: ..." is about that parameter, however it was built.
  const size_t close = message.find(kClose);
  if (!message.empty() && message[0] == kOpen && close != std::string::npos &&
      message.compare(close + 1, 2, ": ") == 0) {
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
