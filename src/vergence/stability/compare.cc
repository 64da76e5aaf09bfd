#include "vergence/stability/compare.h"

#include <cmath>
#include <numbers>

#include "vergence/util/error.h"

namespace vergence::stability {

void CompareBoundsOptions::Check() const {
  Require(std::isfinite(baseline) && baseline > 0, Param("baseline") + ": must be > 0");
  Require(std::isfinite(alpha) && alpha != 0,
          Param("alpha") +
              ": must be non-zero (> 0 inward, < 0 outward); at 0 every point in front of "
              "both cameras is stable and there is no bound to compare");
  Require(std::abs(alpha) < std::numbers::pi / 4,
          Param("alpha") +
              ": must be between -45 and 45 degrees (the circle of eq. 21 needs 2 alpha < 90)");
  map.Check();
}

CompareBoundsResult CompareBounds(const CompareBoundsOptions& o) {
  o.Check();
  PlanarProblem problem;
  problem.truth = {o.baseline, o.alpha, -o.alpha};
  problem.estimate = {o.baseline, 0.0, 0.0};
  CompareBoundsResult res;
  res.map = PlanarMap(problem, o.x, o.z, o.map);
  const StabilityMap& m = res.map;
  res.points = m.Points();
  res.analytic.resize(res.points);
  res.cell_diagonal = std::hypot(o.x.Step(), o.z.Step()) / o.baseline;
  int64_t inter = 0, uni = 0;
  for (int64_t i = 0; i < res.points; ++i) {
    double x, y, z;
    m.Position(i, &x, &y, &z);
    const bool a = AnalyticStable(o.baseline, o.alpha, x, z);
    const bool s = m.stable[i];
    res.analytic[i] = a;
    inter += a && s;
    uni += a || s;
    if (a == s) {
      ++res.agree;
    } else {
      ++res.disagreeing;
      const double dist = DistanceToAnalyticBoundary(o.baseline, o.alpha, x, z) / o.baseline;
      res.disagreeing_max_distance = std::max(res.disagreeing_max_distance, dist);
      if (dist > res.cell_diagonal) ++res.disagreeing_beyond_one_cell;
    }
  }
  res.agreement = res.points ? static_cast<double>(res.agree) / res.points : 0.0;
  res.iou = uni ? static_cast<double>(inter) / uni : 1.0;
  return res;
}

}  // namespace vergence::stability
