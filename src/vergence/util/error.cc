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

}  // namespace vergence
