#include "vergence/report/plot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "vergence/imaging/image_file.h"
#include "vergence/util/error.h"

namespace vergence::report {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// PNG bytes as OpenCV's BGR image (decoded by libpng, imaging/image_file.h).
cv::Mat Decode(const std::vector<uint8_t>& png) {
  imaging::Image rgb = imaging::DecodePng(png, 3);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(rgb.height, rgb.width, CV_8UC3, rgb.pixels.data()), bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

cv::Mat Render(const Plot& plot) {
  cv::Mat img = Decode(plot.RenderPng());
  EXPECT_FALSE(img.empty());
  return img;
}

Rgb At(const cv::Mat& img, int x, int y) {
  const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
  return {p[2], p[1], p[0]};
}

// Pixel at fractional canvas position (fx, fy).
Rgb AtFraction(const cv::Mat& img, double fx, double fy) {
  return At(img, static_cast<int>(fx * img.cols), static_cast<int>(fy * img.rows));
}

bool Near(Rgb a, Rgb b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

bool IsWhite(Rgb c) { return c.r == 255 && c.g == 255 && c.b == 255; }

bool IsRed(Rgb c) { return c.r > 200 && c.g < 60 && c.b < 60; }

std::string Str(Rgb c) {
  return "(" + std::to_string(c.r) + "," + std::to_string(c.g) + "," + std::to_string(c.b) + ")";
}

// Bounding box of all pixels exactly equal to `c`.
cv::Rect BoundingBoxOf(const cv::Mat& img, Rgb c) {
  int x0 = img.cols, y0 = img.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const Rgb p = At(img, x, y);
      if (p.r == c.r && p.g == c.g && p.b == c.b) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
    }
  }
  return x1 < 0 ? cv::Rect() : cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

// Bounding box of the pixels that differ between two renders of the same size.
cv::Rect DiffBox(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff, gray;
  cv::absdiff(a, b, diff);
  cv::transform(diff, gray, cv::Matx13f(1, 1, 1));
  std::vector<cv::Point> nz;
  cv::findNonZero(gray > 0, nz);
  return nz.empty() ? cv::Rect() : cv::boundingRect(nz);
}

// Bounding box (canvas coordinates) of the non-white pixels inside `roi`.
cv::Rect InkBox(const cv::Mat& img, const cv::Rect& roi) {
  cv::Mat white;
  cv::inRange(img(roi), cv::Scalar(250, 250, 250), cv::Scalar(255, 255, 255), white);
  std::vector<cv::Point> nz;
  cv::findNonZero(white == 0, nz);
  if (nz.empty()) return {};
  const cv::Rect box = cv::boundingRect(nz);
  return box + roi.tl();
}

PlotOptions Free() {
  PlotOptions o;
  o.equal_aspect = false;
  return o;
}

// A grid covering [0, 1]^2 with nx x ny cells, value(i, j) given.
template <typename F>
HeatmapLayer Grid(int nx, int ny, F value) {
  HeatmapLayer h;
  h.nx = nx;
  h.ny = ny;
  h.x0 = 0.5 / nx;
  h.x1 = 1 - 0.5 / nx;
  h.y0 = 0.5 / ny;
  h.y1 = 1 - 0.5 / ny;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) h.value.push_back(value(i, j));
  }
  return h;
}

bool IsNiceStep(double step) {
  const double e = std::floor(std::log10(step) + 1e-12);
  const double m = step / std::pow(10.0, e);
  return std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9;
}

// Common properties: >= 2 ticks, uniform 1/2/5 x 10^k step, inside [lo, hi], less than one
// step of the range left uncovered at either end.
void ExpectNiceTicks(double lo, double hi, int target) {
  SCOPED_TRACE(std::to_string(lo) + " .. " + std::to_string(hi));
  const std::vector<double> t = NiceTicks(lo, hi, target);
  ASSERT_GE(t.size(), 2u);
  const double step = t[1] - t[0];
  EXPECT_TRUE(IsNiceStep(step)) << step;
  for (size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], step, 1e-9 * step);
  EXPECT_GE(t.front(), lo - 1e-9 * step);
  EXPECT_LE(t.back(), hi + 1e-9 * step);
  EXPECT_LT(t.front() - lo, step);
  EXPECT_LT(hi - t.back(), step);
  EXPECT_GE(static_cast<int>(t.size()), target / 2);
  EXPECT_LE(static_cast<int>(t.size()), 2 * target + 1);
}

TEST(Plot, NiceTicksZeroToSix) {
  const std::vector<double> t = NiceTicks(0, 6);
  const std::vector<double> expected = {0, 1, 2, 3, 4, 5, 6};
  ASSERT_EQ(t.size(), expected.size());
  for (size_t i = 0; i < t.size(); ++i) EXPECT_DOUBLE_EQ(t[i], expected[i]);
}

TEST(Plot, NiceTicksSymmetricRangeIncludesZero) {
  const std::vector<double> t = NiceTicks(-3, 3);
  ASSERT_FALSE(t.empty());
  EXPECT_DOUBLE_EQ(t.front(), -3);
  EXPECT_DOUBLE_EQ(t.back(), 3);
  bool zero = false;
  for (double v : t) zero = zero || v == 0.0;  // exactly 0, not 1e-17
  EXPECT_TRUE(zero);
  ExpectNiceTicks(-3, 3, 6);
}

TEST(Plot, NiceTicksSensibleForAwkwardRanges) {
  const std::vector<double> t = NiceTicks(0.05, 6);
  ASSERT_GE(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 1.0);
  EXPECT_DOUBLE_EQ(t.front(), 1.0);
  EXPECT_DOUBLE_EQ(t.back(), 6.0);
  ExpectNiceTicks(0.05, 6, 6);
  ExpectNiceTicks(0, 1, 6);
  ExpectNiceTicks(0, 0.37, 6);
  ExpectNiceTicks(-1e-3, 2e-3, 6);
  ExpectNiceTicks(123, 4567, 6);
  ExpectNiceTicks(-2.5, 2.5, 4);
  ExpectNiceTicks(0.999, 1.001, 5);
  ExpectNiceTicks(1, 2, 2);
  // Decimal steps give exact decimal values.
  const std::vector<double> d = NiceTicks(0, 1, 10);
  ASSERT_EQ(d.size(), 11u);
  EXPECT_EQ(d[3], 0.3);
  EXPECT_EQ(d[7], 0.7);
}

TEST(Plot, NiceTicksRejectsNonFinite) {
  EXPECT_THROW(NiceTicks(kNaN, 1), InputError);
  EXPECT_THROW(NiceTicks(0, std::numeric_limits<double>::infinity()), InputError);
}

TEST(Plot, ViridisMatchesMatplotlib) {
  EXPECT_TRUE(Near(Viridis(0), {68, 1, 84}, 1)) << Str(Viridis(0));
  EXPECT_TRUE(Near(Viridis(1), {253, 231, 37}, 1)) << Str(Viridis(1));
  // matplotlib entries 127/128 of 256: (33, 145, 140) / (33, 144, 141).
  EXPECT_TRUE(Near(Viridis(0.5), {33, 144, 140}, 2)) << Str(Viridis(0.5));
  // Entry 64: (0.229739, 0.322361, 0.545706) at t = 64/255.
  EXPECT_TRUE(Near(Viridis(64 / 255.0), {59, 82, 139}, 1)) << Str(Viridis(64 / 255.0));
  // Clamped outside [0, 1].
  EXPECT_TRUE(Near(Viridis(-3), Viridis(0), 0));
  EXPECT_TRUE(Near(Viridis(7), Viridis(1), 0));
}

TEST(Plot, DivergingIsBlueWhiteRed) {
  const Rgb lo = Diverging(0), mid = Diverging(0.5), hi = Diverging(1);
  EXPECT_GT(lo.b, lo.r + 50) << Str(lo);
  EXPECT_TRUE(Near(mid, {255, 255, 255}, 0)) << Str(mid);
  EXPECT_GT(hi.r, hi.b + 50) << Str(hi);
  EXPECT_GT(Diverging(0.25).b, Diverging(0.25).r);
  EXPECT_GT(Diverging(0.75).r, Diverging(0.75).b);
}

TEST(Plot, RenderPngHasRequestedSize) {
  PlotOptions o = Free();
  o.title = "t";
  o.x_label = "x";
  o.y_label = "y";
  const std::vector<uint8_t> png = Plot(0, 1, 0, 1, o).RenderPng();
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  EXPECT_EQ(png[3], 'G');
  const cv::Mat img = Decode(png);
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, 720);

  o.width = 640;
  o.height = 480;
  const cv::Mat small = Render(Plot(-5, 5, 0, 2, o));
  EXPECT_EQ(small.cols, 640);
  EXPECT_EQ(small.rows, 480);
  EXPECT_TRUE(IsWhite(At(small, 1, 1)));  // white background
}

TEST(Plot, EqualAspectCanvasIsCutToTheData) {
  PlotOptions o;
  o.title = "t";
  o.x_label = "x";
  o.y_label = "y";
  PlotLayout layout;
  const cv::Mat img = Decode(Plot(-5, 5, 0, 2, o).RenderPng(&layout));
  EXPECT_EQ(img.cols, layout.width);
  EXPECT_EQ(img.rows, layout.height);
  EXPECT_LE(img.cols, 900);
  EXPECT_LT(img.rows, 720 / 2);  // 5:1 data: no empty bands above and below
  EXPECT_TRUE(layout.exact_aspect);
  EXPECT_NEAR(static_cast<double>(layout.data.width) / layout.data.height, 5.0, 0.05);
}

TEST(Plot, HeatmapCellsFillTheDataArea) {
  Plot plot(0, 1, 0, 1, Free());
  plot.Add(Grid(4, 2, [](int i, int) { return i < 2 ? 0.0 : 1.0; }));
  const cv::Mat img = Render(plot);
  EXPECT_TRUE(Near(AtFraction(img, 0.25, 0.5), Viridis(0), 0)) << Str(AtFraction(img, 0.25, 0.5));
  EXPECT_TRUE(Near(AtFraction(img, 0.75, 0.5), Viridis(1), 0)) << Str(AtFraction(img, 0.75, 0.5));
  // The cells cover the whole data area: one box of each colour, side by side, as tall as
  // each other and of equal width (two cells each).
  const cv::Rect left = BoundingBoxOf(img, Viridis(0)), right = BoundingBoxOf(img, Viridis(1));
  EXPECT_EQ(left.y, right.y);
  EXPECT_EQ(left.height, right.height);
  EXPECT_EQ(left.x + left.width, right.x);
  EXPECT_NEAR(left.width, right.width, 1);
  EXPECT_GT(left.width + right.width, img.cols / 2);
  EXPECT_TRUE(IsWhite(At(img, 1, 1)));
}

TEST(Plot, TicksLineUpWithTheData) {
  Plot plot(0, 1, 0, 1, Free());
  // Cells 0.2 wide; the bottom-left 2 x 2 cells (x, y < 0.4) get their own colour.
  HeatmapLayer h = Grid(5, 5, [](int i, int j) { return (i >= 2) + 2.0 * (j >= 2); });
  h.vmax = 3;
  plot.Add(h);
  const cv::Mat img = Render(plot);
  const cv::Rect bottom_left = BoundingBoxOf(img, Viridis(0));
  ASSERT_FALSE(bottom_left.empty());
  const int x_mid = bottom_left.x + bottom_left.width;          // first column with x > 0.4
  const int y_mid = bottom_left.y;                              // first row with y < 0.4
  const int frame_bottom = bottom_left.y + bottom_left.height;  // row below the data area
  const int frame_left = bottom_left.x - 1;
  auto black = [&](int x, int y) {
    const Rgb p = At(img, x, y);
    return p.r < 80 && p.g < 80 && p.b < 80;
  };
  // Outward ticks (steps of 0.1 or 0.2) at 0 (on the frame) and 0.4 (on the cell boundary),
  // within a pixel.
  auto x_tick_near = [&](int x) {
    return black(x - 1, frame_bottom + 3) || black(x, frame_bottom + 3);
  };
  auto y_tick_near = [&](int y) {
    return black(frame_left - 3, y - 1) || black(frame_left - 3, y);
  };
  EXPECT_TRUE(x_tick_near(x_mid));
  EXPECT_TRUE(x_tick_near(frame_left + 1));
  EXPECT_TRUE(y_tick_near(y_mid));
  EXPECT_TRUE(y_tick_near(frame_bottom));
  // No tick at 0.45.
  EXPECT_FALSE(x_tick_near(x_mid + bottom_left.width / 8));
  EXPECT_FALSE(y_tick_near(y_mid - bottom_left.height / 8));
}

TEST(Plot, HeatmapYIncreasesUpwards) {
  Plot plot(0, 1, 0, 1, Free());
  plot.Add(Grid(1, 4, [](int, int j) { return j < 2 ? 0.0 : 1.0; }));  // j = 0 at the bottom
  const cv::Mat img = Render(plot);
  EXPECT_TRUE(Near(AtFraction(img, 0.5, 0.25), Viridis(1), 0)) << Str(AtFraction(img, 0.5, 0.25));
  EXPECT_TRUE(Near(AtFraction(img, 0.5, 0.75), Viridis(0), 0)) << Str(AtFraction(img, 0.5, 0.75));
}

TEST(Plot, HeatmapIsClippedToTheDataArea) {
  Plot plot(0, 1, 0, 1, Free());
  HeatmapLayer h = Grid(3, 3, [](int, int) { return 0.5; });
  h.x0 = -10;  // cells far beyond the plot range
  h.x1 = 10;
  h.y0 = -10;
  h.y1 = 10;
  plot.Add(h);
  const cv::Mat img = Render(plot);
  const cv::Rect box = BoundingBoxOf(img, Viridis(0.5));
  EXPECT_GT(box.width, img.cols / 2);
  EXPECT_GT(box.x, 5);
  EXPECT_GT(box.y, 5);
  EXPECT_LT(box.x + box.width, img.cols - 5);
  EXPECT_LT(box.y + box.height, img.rows - 5);
}

TEST(Plot, MaskedCellsUseMaskedColor) {
  Plot plot(0, 1, 0, 1, Free());
  HeatmapLayer h = Grid(4, 2, [](int, int) { return 1.0; });
  h.mask = {0, 0, 1, 1, 0, 0, 1, 1};  // left half masked
  h.masked_color = {255, 0, 255};
  plot.Add(h);
  const cv::Mat img = Render(plot);
  EXPECT_TRUE(Near(AtFraction(img, 0.25, 0.5), {255, 0, 255}, 0))
      << Str(AtFraction(img, 0.25, 0.5));
  EXPECT_TRUE(Near(AtFraction(img, 0.75, 0.5), Viridis(1), 0)) << Str(AtFraction(img, 0.75, 0.5));
}

TEST(Plot, HatchDrawsDarkLinesOverTheCells) {
  auto dark_and_plain = [](bool hatched) {
    Plot plot(0, 1, 0, 1, Free());
    HeatmapLayer h = Grid(2, 2, [](int, int) { return 1.0; });
    if (hatched) h.hatch = {1, 1, 1, 1};
    plot.Add(h);
    const cv::Mat img = Render(plot);
    int dark = 0, plain = 0;
    for (int y = img.rows / 2 - 20; y < img.rows / 2 + 20; ++y) {
      for (int x = img.cols / 2 - 20; x < img.cols / 2 + 20; ++x) {
        const Rgb p = At(img, x, y);
        dark += p.r + p.g + p.b < 250;
        plain += Near(p, Viridis(1), 0);
      }
    }
    return std::pair(dark, plain);
  };
  const auto [dark, plain] = dark_and_plain(true);
  EXPECT_GT(dark, 40);    // lines ...
  EXPECT_GT(plain, 400);  // ... over the cell colour
  EXPECT_EQ(dark_and_plain(false).first, 0);
}

TEST(Plot, EqualAspectGivesSquareDataUnits) {
  auto box = [](bool equal) {
    PlotOptions o;
    o.equal_aspect = equal;
    Plot plot(0, 2, 0, 1, o);
    HeatmapLayer h;
    h.nx = h.ny = 1;
    h.value = {1};
    plot.Add(h);
    const cv::Mat img = Render(plot);
    EXPECT_EQ(img.cols, 900);
    EXPECT_EQ(img.rows, equal ? plot.Layout().height : 720);
    return BoundingBoxOf(img, Viridis(1));
  };
  const cv::Rect eq = box(true), free = box(false);
  EXPECT_NEAR(static_cast<double>(eq.width) / eq.height, 2.0, 0.02);
  EXPECT_GT(eq.width, 700);
  EXPECT_LT(static_cast<double>(free.width) / free.height, 1.5);
}

TEST(Plot, ExtremeAspectIsStretchedToStayLegible) {
  for (const auto& [w, h] : {std::pair(100.0, 1.0), std::pair(1.0, 100.0)}) {
    const PlotLayout l = Plot(0, w, 0, h, {}).Layout();
    const double aspect = static_cast<double>(l.data.width) / l.data.height;
    EXPECT_FALSE(l.exact_aspect);
    EXPECT_NEAR(std::max(aspect, 1 / aspect), kMaxAspect, 0.1);
    EXPECT_GT(std::min(l.data.width, l.data.height), 100);
  }
}

TEST(Plot, PolylinesUseRgbAndAreClipped) {
  auto render = [](LineStyle style, bool gap) {
    Plot plot(0, 1, 0, 1, Free());
    PolylineLayer l;
    l.color = {230, 20, 20};
    l.thickness = 3;
    l.style = style;
    if (gap) {
      l.points = {{0.05, 0.5}, {0.3, 0.5}, {kNaN, kNaN}, {0.7, 0.5}, {0.95, 0.5}};
    } else {
      l.points = {{-5, 0.5}, {6, 0.5}};  // far beyond the data area
    }
    plot.Add(l);
    return Render(plot);
  };
  const cv::Mat solid = render(LineStyle::kSolid, false);
  int row = -1;
  for (int y = solid.rows / 4; y < 3 * solid.rows / 4 && row < 0; ++y) {
    if (IsRed(At(solid, solid.cols / 2, y))) row = y;
  }
  ASSERT_GE(row, 0) << "no red pixel in the middle column";
  ++row;  // centre of the 3 px line
  // Clipped to the data area: the margins stay white.
  EXPECT_TRUE(IsWhite(At(solid, 2, row)));
  EXPECT_TRUE(IsWhite(At(solid, solid.cols - 3, row)));
  auto count = [&](const cv::Mat& img, bool (*pred)(Rgb)) {
    int n = 0;
    for (int x = img.cols / 4; x < 3 * img.cols / 4; ++x) n += pred(At(img, x, row));
    return n;
  };
  auto runs = [&](const cv::Mat& img) {  // number of red runs along the row
    int n = 0;
    for (int x = img.cols / 4; x < 3 * img.cols / 4; ++x) {
      n += IsRed(At(img, x, row)) && (x == img.cols / 4 || !IsRed(At(img, x - 1, row)));
    }
    return n;
  };
  EXPECT_EQ(count(solid, IsWhite), 0);
  EXPECT_EQ(runs(solid), 1);
  const cv::Mat dashed = render(LineStyle::kDashed, false);
  EXPECT_GT(count(dashed, IsWhite), 20);
  EXPECT_GT(count(dashed, IsRed), 100);
  EXPECT_GT(runs(dashed), 10);
  const cv::Mat dotted = render(LineStyle::kDotted, false);
  EXPECT_GT(count(dotted, IsWhite), 20);
  EXPECT_LT(count(dotted, IsRed), count(dashed, IsRed));
  EXPECT_GT(runs(dotted), runs(dashed));
  // NaN breaks the line.
  const cv::Mat broken = render(LineStyle::kSolid, true);
  EXPECT_TRUE(IsRed(AtFraction(broken, 0.2, static_cast<double>(row) / broken.rows)));
  EXPECT_TRUE(IsWhite(AtFraction(broken, 0.5, static_cast<double>(row) / broken.rows)));
  EXPECT_TRUE(IsRed(AtFraction(broken, 0.8, static_cast<double>(row) / broken.rows)));
}

TEST(Plot, ExtremeCoordinatesDoNotBreakRendering) {
  PlotOptions o;
  o.title = "extreme";
  Plot plot(0, 1, 0, 1, o);
  PolylineLayer l;
  l.points = {{-1e300, 0.5}, {1e300, 0.5}, {kNaN, 0}, {1e12, -1e12}, {0.5, 0.5}};
  plot.Add(l);
  MarkerLayer m;
  m.points = {{1e200, 1e200}, {kNaN, 0}, {0.5, 0.5}};
  plot.Add(m);
  ArrowLayer a;
  a.from = {{-1e15, 0}};
  a.to = {{0.5, 0.5}};
  plot.Add(a);
  plot.Add(PolylineLayer{});
  const cv::Mat img = Render(plot);
  EXPECT_TRUE(IsWhite(At(img, 1, 1)));
  EXPECT_TRUE(IsWhite(At(img, img.cols - 2, img.rows - 2)));
}

TEST(Plot, ColorbarShowsTheColorMap) {
  const Rgb magenta{255, 0, 255};
  auto render = [&](const std::string& label) {
    Plot plot(0, 1, 0, 1, Free());
    HeatmapLayer h = Grid(2, 2, [](int, int) { return 0.2; });
    h.mask = {0, 0, 0, 0};  // the data area in a colour the bar does not have
    h.masked_color = magenta;
    h.colorbar_label = label;
    plot.Add(h);
    return Render(plot);
  };
  const cv::Mat with = render("value [1]"), without = render("");
  const cv::Rect data = BoundingBoxOf(with, magenta);
  EXPECT_LT(data.width, BoundingBoxOf(without, magenta).width);  // room for the bar
  const int mid = data.y + data.height / 2;
  int bar_x = -1;
  for (int x = data.x + data.width; x < with.cols && bar_x < 0; ++x) {
    if (Near(At(with, x, mid), Viridis(0.5), 3)) bar_x = x;
  }
  ASSERT_GE(bar_x, 0) << "no colour bar right of the data area";
  // High values at the top, low at the bottom.
  EXPECT_TRUE(Near(At(with, bar_x + 2, data.y + 1), Viridis(1), 4));
  EXPECT_TRUE(Near(At(with, bar_x + 2, data.y + data.height - 2), Viridis(0), 4));
  for (int x = data.x + data.width; x < without.cols; ++x) {
    EXPECT_FALSE(Near(At(without, x, mid), Viridis(0.5), 3));
  }
}

TEST(Plot, YLabelIsRotated) {
  PlotOptions o = Free();
  o.y_label = "vertical label";
  o.x_label = "horizontal label";
  const cv::Mat img = Render(Plot(0, 1, 0, 1, o));
  // Ink near the left edge (left of the tick labels) is the y label: tall and narrow.
  const cv::Rect y = InkBox(img, cv::Rect(0, 0, 30, img.rows));
  EXPECT_GT(y.height, 80);
  EXPECT_LT(y.height, 300);  // the label alone, not the tick labels
  EXPECT_GT(y.height, 4 * y.width);
  EXPECT_NEAR(y.y + y.height / 2, img.rows / 2, 60);
  // Ink near the bottom (below the tick labels) is the x label: wide and flat.
  const cv::Rect x = InkBox(img, cv::Rect(0, img.rows - 25, img.cols, 25));
  EXPECT_GT(x.width, 80);
  EXPECT_GT(x.width, 4 * x.height);
}

TEST(Plot, LegendMovesOutsideTheDataArea) {
  auto layout = [](const std::string& label) {
    Plot plot(0, 1, 0, 1, Free());
    HeatmapLayer h = Grid(2, 2, [](int, int) { return 0.7; });
    h.hatch_label = label;
    plot.Add(h);
    PolylineLayer l;
    l.points = {{0.1, 0.1}, {0.9, 0.9}};
    l.label = label;
    plot.Add(l);
    return plot.Layout();
  };
  const PlotLayout with = layout("a legend entry"), without = layout("");
  EXPECT_TRUE(without.legend.Empty());
  ASSERT_FALSE(with.legend.Empty());
  EXPECT_FALSE(with.legend.Overlaps(with.data));
  EXPECT_LT(with.data.width * with.data.height, without.data.width * without.data.height);
}

TEST(Plot, LegendStaysOutsideEvenWithAFreeCorner) {
  auto render = [](const std::string& label, PlotLayout* layout) {
    Plot plot(0, 1, 0, 1, Free());
    PolylineLayer l;
    l.points = {{0.1, 0.1}, {0.5, 0.5}};  // leaves the top right free
    l.color = {230, 20, 20};
    l.label = label;
    plot.Add(l);
    MarkerLayer m;
    m.points = {{0.2, 0.8}};
    m.label = label;
    plot.Add(m);
    return Decode(plot.RenderPng(layout));
  };
  PlotLayout layout;
  const cv::Mat with = render("a line", &layout);
  ASSERT_FALSE(layout.legend.Empty());
  EXPECT_FALSE(layout.legend.Overlaps(layout.data));
  // The legend is drawn where the layout says.
  const cv::Rect legend(layout.legend.x, layout.legend.y, layout.legend.width,
                        layout.legend.height);
  const cv::Rect ink = InkBox(with, legend);
  EXPECT_EQ(ink, legend);  // its frame
}

TEST(Plot, MarkersOutsideTheRangeAreDrawnAtTheEdgeWithTheirNames) {
  Plot plot(0, 1, 0, 1, Free());
  MarkerLayer m;
  m.points = {{50, 0.5}, {0.5, -80}, {0.5, 0.5}};
  m.names = {"far right", "far below", "inside"};
  m.clamp_to_edge = true;
  plot.Add(m);
  MarkerLayer dropped = m;
  dropped.clamp_to_edge = false;
  dropped.names = {"a", "b", ""};
  plot.Add(dropped);
  const PlotLayout l = plot.Layout();
  ASSERT_EQ(l.edge_markers.size(), 2u);
  for (const PixelRect& r : l.edge_markers) EXPECT_TRUE(l.data.Contains(r));
  // The right one at the right edge, the lower one at the bottom edge, both centred.
  EXPECT_GT(l.edge_markers[0].x, l.data.x + l.data.width * 9 / 10);
  EXPECT_NEAR(l.edge_markers[0].y + l.edge_markers[0].height / 2, l.data.y + l.data.height / 2, 3);
  EXPECT_GT(l.edge_markers[1].y, l.data.y + l.data.height * 9 / 10);
  int names = 0;
  for (const PlacedText& t : l.texts) {
    if (t.role != TextRole::kMarkerName) continue;
    ++names;
    EXPECT_TRUE(l.data.Contains(t.box)) << t.text;
    EXPECT_NE(t.text, "a");  // names of markers not drawn are not drawn either
  }
  EXPECT_EQ(names, 3);
}

TEST(Plot, InvalidRangesThrow) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Plot(1, 1, 0, 1, {}), InputError);
  EXPECT_THROW(Plot(2, 1, 0, 1, {}), InputError);
  EXPECT_THROW(Plot(0, 1, 1, 0, {}), InputError);
  EXPECT_THROW(Plot(kNaN, 1, 0, 1, {}), InputError);
  EXPECT_THROW(Plot(0, 1, 0, kNaN, {}), InputError);
  EXPECT_THROW(Plot(0, inf, 0, 1, {}), InputError);
  EXPECT_NO_THROW(Plot(0, 1, 0, 1, {}));

  Plot plot(0, 1, 0, 1, {});
  HeatmapLayer h = Grid(2, 2, [](int, int) { return 0.0; });
  h.value.pop_back();
  EXPECT_THROW(plot.Add(h), InputError);
  h = Grid(2, 2, [](int, int) { return 0.0; });
  h.vmin = h.vmax = 1;
  EXPECT_THROW(plot.Add(h), InputError);
  ArrowLayer a;
  a.from = {{0, 0}};
  EXPECT_THROW(plot.Add(a), InputError);
}

class PlotFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vergence_plot_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PlotFiles, WritePngWritesADecodableFile) {
  PlotOptions o = Free();
  o.width = 400;
  o.height = 300;
  o.title = "file";
  const fs::path path = dir_ / "plot.png";
  Plot(0, 1, 0, 1, o).WritePng(path.string());
  ASSERT_TRUE(fs::exists(path));
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  const cv::Mat img = Decode(bytes);
  EXPECT_EQ(img.cols, 400);
  EXPECT_EQ(img.rows, 300);
  // Only the file itself: no temporary left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(PlotFiles, WritePngIntoMissingFolderThrowsAndLeavesNothing) {
  const fs::path path = dir_ / "missing" / "plot.png";
  EXPECT_THROW(Plot(0, 1, 0, 1, {}).WritePng(path.string()), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 0);
}

}  // namespace
}  // namespace vergence::report
