#include "vergence/io/csv.h"

#include <charconv>
#include <cstdio>

namespace vergence::io {

void AppendNumber(std::string* out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, ptr);
}

void AppendFixed(std::string* out, double v, int digits) {
  char buf[40];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, digits);
  char* end = ptr;
  const char* dot = nullptr;
  for (char* p = buf; p < end; ++p) {
    if (*p == '.') dot = p;
  }
  if (dot) {
    while (end > dot + 1 && end[-1] == '0') --end;
    if (end == dot + 1) --end;
  }
  if (end - buf == 2 && buf[0] == '-' && buf[1] == '0') {
    out->push_back('0');
    return;
  }
  out->append(buf, end);
}

}  // namespace vergence::io
