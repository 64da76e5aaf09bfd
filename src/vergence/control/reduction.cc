#include "vergence/control/reduction.h"

#include <string>
#include <vector>

#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::control {

int DroppedRow(Reduction p) {
  switch (p) {
    case Reduction::kDrop1:
      return 0;
    case Reduction::kDrop2:
      return 1;
    case Reduction::kDrop3:
      return 2;
    case Reduction::kDrop4:
      return 3;
    default:
      return -1;
  }
}

std::string ToString(Reduction p) {
  switch (p) {
    case Reduction::kDrop1:
      return "drop1";
    case Reduction::kDrop2:
      return "drop2";
    case Reduction::kDrop3:
      return "drop3";
    case Reduction::kDrop4:
      return "drop4";
    case Reduction::kPosition:
      return "position";
    case Reduction::kFull:
      return "full";
  }
  return "?";
}

namespace {
constexpr Reduction kAllReductions[] = {Reduction::kDrop1, Reduction::kDrop2,    Reduction::kDrop3,
                                        Reduction::kDrop4, Reduction::kPosition, Reduction::kFull};
}  // namespace

Reduction ParseReduction(const std::string& text) {
  return kAllReductions[util::ParseChoice("", text, ReductionNames())];
}

std::vector<std::string> ReductionNames() {
  std::vector<std::string> names;
  for (Reduction p : kAllReductions) names.push_back(ToString(p));
  return names;
}

}  // namespace vergence::control
