#include "vergence/io/csv.h"

#include <charconv>
#include <cstdio>

namespace vergence::io {

std::string TrimField(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

std::vector<CsvField> SplitCsvLine(const std::string& line) {
  std::vector<CsvField> out;
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      out.push_back({TrimField(line.substr(start, i - start)), static_cast<int>(start) + 1});
      start = i + 1;
    }
  }
  return out;
}

namespace {

bool IsBlankOrComment(const std::string& line) {
  for (char ch : line) {
    if (ch == ' ' || ch == '\t' || ch == '\r') continue;
    return ch == '#';
  }
  return true;
}

}  // namespace

void ForEachCsvContentLine(const std::string& text,
                           const std::function<void(int, const std::string&)>& fn) {
  // A byte-order mark (spreadsheets write one) is not part of the first header name.
  const size_t begin = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  size_t start = begin;
  int number = 1;
  std::string l;
  for (size_t i = begin; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '\n') {
      l.assign(text, start, i - start);
      if (!l.empty() && l.back() == '\r') l.pop_back();
      if (!IsBlankOrComment(l)) fn(number, l);
      start = i + 1;
      ++number;
    }
  }
}

std::vector<std::pair<int, std::string>> CsvContentLines(const std::string& text) {
  std::vector<std::pair<int, std::string>> lines;
  ForEachCsvContentLine(text,
                        [&](int number, const std::string& l) { lines.emplace_back(number, l); });
  return lines;
}

void AppendNumber(std::string* out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, ptr);
}

void AppendFixed(std::string* out, double v, int digits) {
  char buf[40];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, digits);
  if (ec != std::errc()) {
    // Too long for fixed notation (|v| >= 1e30 or so): the shortest round-trip form instead
    // of whatever is left in the buffer.
    AppendNumber(out, v);
    return;
  }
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
