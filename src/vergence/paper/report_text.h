// Pieces the report sections share: the claims table rows and number formatting.
#pragma once

#include <cstdio>
#include <string>

namespace vergence::paper {

struct Claim {
  std::string claim, reproduced;
  bool holds;
};

inline std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

}  // namespace vergence::paper
