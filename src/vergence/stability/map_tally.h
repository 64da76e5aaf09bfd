// Counts of a map's per-point flags, taken row by row right after a kernel has written the row
// (while it is in cache), so that a map's summary needs no second pass over the grid. Plain
// types only, so the vectorised kernels (compiled with other flags) can include it.
#pragma once

#include <cstdint>

#include "vergence/control/point_status.h"

namespace vergence::stability {

struct MapTally {
  int64_t reasons[control::kPointStatusCount] = {};  // points per control::PointStatus
  int64_t stable = 0;                                // stable points (all valid)
  // With a visible flag (else 0): visible points, and of them the valid and the stable ones.
  int64_t visible = 0, valid_visible = 0, stable_visible = 0;

  int64_t Valid() const { return reasons[static_cast<int>(control::PointStatus::kOk)]; }
  void Add(const MapTally& other);
};

// Adds count points of a row to *tally: their reason (a control::PointStatus each), stable
// (0/1) and visible (0/1; null: the map has no visible flag) bytes.
void TallyRow(const uint8_t* reason, const uint8_t* stable, const uint8_t* visible, int count,
              MapTally* tally);

}  // namespace vergence::stability
