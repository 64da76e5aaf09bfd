#include "vergence/util/error.h"

namespace vergence {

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
