// Pieces the report sections share: the claims table rows, sections and number formatting.
#pragma once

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

}  // namespace vergence::paper
