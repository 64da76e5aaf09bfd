// Contour lines of a scalar field on a regular grid (marching squares).
#pragma once

#include <array>
#include <vector>

namespace vergence::report {

// Segments of the iso-line value == level of a field sampled at (x0 + i dx, y0 + j dy),
// index j * nx + i. Returned as one polyline with NaN separators between segments
// (the form PolylineLayer draws). NaN cells are skipped.
std::vector<std::array<double, 2>> ContourSegments(const std::vector<double>& values, int nx,
                                                   int ny, double x0, double dx, double y0,
                                                   double dy, double level);

}  // namespace vergence::report
