#include "vergence/report/contour.h"

#include <cmath>
#include <limits>

namespace vergence::report {

std::vector<std::array<double, 2>> ContourSegments(const std::vector<double>& v, int nx, int ny,
                                                   double x0, double dx, double y0, double dy,
                                                   double level) {
  std::vector<std::array<double, 2>> out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto at = [&](int i, int j) { return v[static_cast<size_t>(j) * nx + i]; };
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      // Corners counter-clockwise: (i,j), (i+1,j), (i+1,j+1), (i,j+1).
      const double c[4] = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
      const double px[4] = {x0 + i * dx, x0 + (i + 1) * dx, x0 + (i + 1) * dx, x0 + i * dx};
      const double py[4] = {y0 + j * dy, y0 + j * dy, y0 + (j + 1) * dy, y0 + (j + 1) * dy};
      bool finite = true;
      for (double w : c) finite = finite && std::isfinite(w);
      if (!finite) continue;
      // Crossing points on the four edges.
      std::array<double, 2> cross[4];
      int n = 0;
      for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) % 4;
        const bool sa = c[a] >= level, sb = c[b] >= level;
        if (sa == sb) continue;
        const double t = (level - c[a]) / (c[b] - c[a]);
        cross[n++] = {px[a] + t * (px[b] - px[a]), py[a] + t * (py[b] - py[a])};
      }
      if (n == 2) {
        out.push_back(cross[0]);
        out.push_back(cross[1]);
        out.push_back({nan, nan});
      } else if (n == 4) {  // saddle: pair by the centre value
        // Crossing e lies on the edge from corner e to corner e + 1. When corner 0 is on
        // the centre's side, corners 0 and 2 connect through the centre and the segments
        // cut off corners 1 (crossings 0, 1) and 3 (crossings 2, 3); otherwise they cut
        // off corners 0 (crossings 3, 0) and 2 (crossings 1, 2).
        const double centre = 0.25 * (c[0] + c[1] + c[2] + c[3]);
        const bool joined = (centre >= level) == (c[0] >= level);
        const int order[4] = {0, joined ? 1 : 3, joined ? 2 : 1, joined ? 3 : 2};
        out.push_back(cross[order[0]]);
        out.push_back(cross[order[1]]);
        out.push_back({nan, nan});
        out.push_back(cross[order[2]]);
        out.push_back(cross[order[3]]);
        out.push_back({nan, nan});
      }
    }
  }
  return out;
}

}  // namespace vergence::report
