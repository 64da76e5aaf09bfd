// Numeric planar maps against the paper's analytic bounds (circle for inward, lines
// for outward rotation).
#pragma once

#include "vergence/stability/map.h"

namespace vergence::stability {

struct CompareBoundsOptions {
  double baseline = 2.0;  // L (true and estimated)
  double alpha = 0.0;     // radians; > 0 inward, < 0 outward, non-zero
  GridAxis x{-3, 3, 241};
  GridAxis z{0.05, 6, 240};
  MapOptions map;
  void Check() const;  // throws InputError
};

struct CompareBoundsResult {
  StabilityMap map;               // numeric map (true rig rotated by ±α, estimate exact)
  std::vector<uint8_t> analytic;  // analytic stable flag per grid point
  int64_t points = 0;
  int64_t agree = 0;
  double agreement = 0;  // agree / points
  double iou = 0;        // |numeric ∩ analytic| / |numeric ∪ analytic|
  int64_t disagreeing = 0;
  double disagreeing_max_distance = 0;      // in units of L
  int64_t disagreeing_beyond_one_cell = 0;  // disagreeing points farther than one grid cell
  double cell_diagonal = 0;                 // grid cell diagonal, in units of L
};

CompareBoundsResult CompareBounds(const CompareBoundsOptions& options);

}  // namespace vergence::stability
