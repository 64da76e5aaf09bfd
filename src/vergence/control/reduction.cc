#include "vergence/control/reduction.h"

#include "vergence/util/error.h"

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

Reduction ParseReduction(const std::string& text) {
  for (Reduction p : {Reduction::kDrop1, Reduction::kDrop2, Reduction::kDrop3, Reduction::kDrop4,
                      Reduction::kPosition, Reduction::kFull}) {
    if (ToString(p) == text) return p;
  }
  throw InputError("expected drop1, drop2, drop3, drop4, position or full, got '" + text + "'");
}

}  // namespace vergence::control
