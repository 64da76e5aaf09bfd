#include "vergence/control/reduction.h"

#include "vergence/util/error.h"

namespace vergence::control {

int DroppedRow(Projection p) {
  switch (p) {
    case Projection::kDrop1:
      return 0;
    case Projection::kDrop2:
      return 1;
    case Projection::kDrop3:
      return 2;
    case Projection::kDrop4:
      return 3;
    default:
      return -1;
  }
}

std::string ToString(Projection p) {
  switch (p) {
    case Projection::kDrop1:
      return "drop1";
    case Projection::kDrop2:
      return "drop2";
    case Projection::kDrop3:
      return "drop3";
    case Projection::kDrop4:
      return "drop4";
    case Projection::kPosition:
      return "position";
    case Projection::kFull:
      return "full";
  }
  return "?";
}

Projection ParseProjection(const std::string& text) {
  for (Projection p : {Projection::kDrop1, Projection::kDrop2, Projection::kDrop3,
                       Projection::kDrop4, Projection::kPosition, Projection::kFull}) {
    if (ToString(p) == text) return p;
  }
  throw InputError("--projection: expected drop1, drop2, drop3, drop4, position or full, got '" +
                   text + "'");
}

}  // namespace vergence::control
