// Small CSV helpers: fast number formatting for large tables.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace vergence::io {

// Appends a double in the shortest form that round-trips ("nan" never: callers
// leave the field empty for missing values).
void AppendNumber(std::string* out, double v);

// Appends with fixed precision (digits after the point), trailing zeros trimmed.
void AppendFixed(std::string* out, double v, int digits);

// Reading CSV text written by other tools: a UTF-8 byte-order mark, CRLF line ends, blank
// lines (anywhere, trailing ones included), '#' comment lines and spaces around fields are
// all accepted.

// A field of a line, trimmed of spaces, tabs and '\r'.
struct CsvField {
  std::string text;
  int column = 1;  // 1-based character position of the field's first character
};

// `s` without surrounding spaces, tabs and '\r'.
std::string TrimField(const std::string& s);

// The fields of one line, split at commas and trimmed.
std::vector<CsvField> SplitCsvLine(const std::string& line);

// The lines that are neither blank nor comments, with their 1-based numbers (a leading
// byte-order mark removed).
std::vector<std::pair<int, std::string>> CsvContentLines(const std::string& text);
// The same lines one at a time, fn(number, line), without holding them all (a large file).
void ForEachCsvContentLine(const std::string& text,
                           const std::function<void(int, const std::string&)>& fn);

}  // namespace vergence::io
