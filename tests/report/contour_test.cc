// Marching squares (report/contour.h): straight and circular iso-lines, saddle cells
// resolved by the cell's centre value, NaN cells skipped.
#include "vergence/report/contour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <utility>

namespace vergence::report {
namespace {

using Point = std::array<double, 2>;

// The segments of a NaN-separated polyline, each as an ordered pair of end points.
std::vector<std::pair<Point, Point>> Segments(const std::vector<Point>& line) {
  std::vector<std::pair<Point, Point>> out;
  EXPECT_EQ(line.size() % 3, 0u);
  for (size_t k = 0; k + 2 < line.size(); k += 3) {
    EXPECT_TRUE(std::isnan(line[k + 2][0]) && std::isnan(line[k + 2][1]));
    out.emplace_back(std::min(line[k], line[k + 1]), std::max(line[k], line[k + 1]));
  }
  return out;
}

bool Near(const std::pair<Point, Point>& s, Point a, Point b) {
  if (b < a) std::swap(a, b);
  const auto d = [](const Point& p, const Point& q) {
    return std::hypot(p[0] - q[0], p[1] - q[1]);
  };
  return d(s.first, a) < 1e-12 && d(s.second, b) < 1e-12;
}

TEST(Contour, StraightLineOfALinearField) {
  // f(x, y) = x on a 5 x 4 grid with unit spacing: the 1.5 contour is the line x = 1.5.
  std::vector<double> f;
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 5; ++i) f.push_back(i);
  }
  const auto seg = ContourSegments(f, 5, 4, 0, 1, 0, 1, 1.5);
  int points = 0;
  for (const auto& p : seg) {
    if (std::isnan(p[0])) continue;
    EXPECT_NEAR(p[0], 1.5, 1e-12);
    ++points;
  }
  EXPECT_EQ(points, 6);  // one segment per cell row, 3 rows
}

TEST(Contour, CircleOfARadialField) {
  std::vector<double> f;
  const int n = 81;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) f.push_back(std::hypot(-2 + 0.05 * i, -2 + 0.05 * j));
  }
  const auto seg = ContourSegments(f, n, n, -2, 0.05, -2, 0.05, 1.0);
  ASSERT_GT(seg.size(), 100u);
  for (const auto& p : seg) {
    if (!std::isnan(p[0])) EXPECT_NEAR(std::hypot(p[0], p[1]), 1.0, 2e-3);
  }
}

TEST(Contour, GridOriginAndSpacingPlaceTheLine) {
  // f = y on a 2 x 3 grid at x0 = 10, dx = 0.5, y0 = -1, dy = 2: the level 0 line is
  // y = -1 + 2 * 0.5 = 0 across the first cell row, from x = 10 to 10.5.
  const std::vector<double> f = {0, 0, 1, 1, 2, 2};
  const auto s = Segments(ContourSegments(f, 2, 3, 10, 0.5, -1, 2, 0.5));
  ASSERT_EQ(s.size(), 1u);
  EXPECT_TRUE(Near(s[0], {10, 0}, {10.5, 0}));
}

// One cell, corners (0,0) = 1, (1,0) = 0, (1,1) = 1, (0,1) = c3. The bilinear surface's
// value at the centre decides whether the high corners (0,0) and (1,1) connect through
// it (then the segments cut off the low corners) or not (they cut off the high ones).
TEST(Contour, SaddleCellsFollowTheCentreValue) {
  // Centre 0.55 above the level 0.45: the diagonal (0,0)-(1,1) stays above it (its
  // minimum is the centre), so the contour isolates the low corners (1,0) and (0,1).
  // Crossings: bottom edge x = 0.55, right edge y = 0.45, top edge x = 0.3125 (from
  // 1 -> 0.2), left edge y = 0.6875.
  auto s = Segments(ContourSegments({1, 0, 0.2, 1}, 2, 2, 0, 1, 0, 1, 0.45));
  ASSERT_EQ(s.size(), 2u);
  EXPECT_TRUE(Near(s[0], {0.55, 0}, {1, 0.45}) || Near(s[1], {0.55, 0}, {1, 0.45}));
  EXPECT_TRUE(Near(s[0], {0.3125, 1}, {0, 0.6875}) || Near(s[1], {0.3125, 1}, {0, 0.6875}));
  // Centre 0.5 below the level 0.6: the high corners are cut off on their own.
  s = Segments(ContourSegments({1, 0, 0, 1}, 2, 2, 0, 1, 0, 1, 0.6));
  ASSERT_EQ(s.size(), 2u);
  EXPECT_TRUE(Near(s[0], {0.4, 0}, {0, 0.4}) || Near(s[1], {0.4, 0}, {0, 0.4}));
  EXPECT_TRUE(Near(s[0], {1, 0.6}, {0.6, 1}) || Near(s[1], {1, 0.6}, {0.6, 1}));
}

TEST(Contour, CellsWithANaNCornerAreSkipped) {
  // f = x on 3 x 3, level 0.5: one segment in each of the two left cells, unless a corner
  // of the cell is NaN.
  std::vector<double> f = {0, 1, 2, 0, 1, 2, 0, 1, 2};
  EXPECT_EQ(Segments(ContourSegments(f, 3, 3, 0, 1, 0, 1, 0.5)).size(), 2u);
  f[6] = std::numeric_limits<double>::quiet_NaN();  // (i, j) = (0, 2)
  const auto s = Segments(ContourSegments(f, 3, 3, 0, 1, 0, 1, 0.5));
  ASSERT_EQ(s.size(), 1u);
  EXPECT_TRUE(Near(s[0], {0.5, 0}, {0.5, 1}));
  // Nothing crosses a level outside the field's range.
  EXPECT_TRUE(ContourSegments(f, 3, 3, 0, 1, 0, 1, 5).empty());
}

}  // namespace
}  // namespace vergence::report
