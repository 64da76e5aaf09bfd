// Pieces the report sections share: the claims table rows, sections and number formatting.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace vergence::paper {

struct Claim {
  std::string claim, reproduced;
  bool holds;
};

// One section of the report: its Markdown and the rows it adds to the claims table.
struct Section {
  std::string markdown;
  std::vector<Claim> claims;
};

inline std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

}  // namespace vergence::paper
