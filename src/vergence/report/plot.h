// Publication-style 2D figures rendered with OpenCV into PNG files.
//
// A Plot has a data rectangle (x and y ranges in data units) mapped into a pixel
// canvas with margins for the title, axis labels, ticks, a legend and an optional
// colour bar. Layers are drawn in the order they are added. Text uses OpenCV's
// Hershey fonts (ASCII only: write "alpha", "deg").
//
// Layout: every margin is measured from the text actually drawn. The legend always sits
// outside the data area, right of it (and of the colour bar) or below the x label, whichever
// leaves the larger data area. With `equal_aspect` the canvas follows the data's aspect:
// `width` x `height` bound the canvas, the data area is the largest with the data's aspect
// that fits, and the canvas is cut to it (no empty bands). Aspects beyond kMaxAspect are
// stretched so that a 100:1 strip stays legible (PlotLayout::exact_aspect tells).
// Plot::Layout() returns where everything went, for tests and for callers that compose
// figures.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "vergence/util/extension.h"
#include "vergence/util/grid.h"

namespace vergence::report {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

enum class LineStyle { kSolid, kDashed, kDotted };

struct PlotOptions {
  // Canvas pixels; with equal_aspect the largest canvas (it is cut to the data's aspect).
  // The canvas grows beyond these only where its text would not fit otherwise.
  int width = 900;
  int height = 720;
  std::string title;
  std::string x_label;  // e.g. "x [m]"
  std::string y_label;
  bool equal_aspect = true;  // one data unit has the same length on both axes
  // Non-empty: the x axis is categorical, with a tick at 1, 2, ..., n named by these (for an x
  // range of 0.5 .. n + 0.5) instead of numbers.
  std::vector<std::string> x_categories;
};

// A scalar field on a regular grid (cell centres at x0 + i dx, y0 + j dy), drawn as an
// image. Cells with mask 0 are drawn in `masked_color`; others by colour map of value,
// clipped to [vmin, vmax]. Cells flagged in `hatch` (may be empty) get a diagonal
// hatch on top (used for "unstable").
struct HeatmapLayer {
  int nx = 0, ny = 0;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // first and last cell centres
  std::vector<double> value;              // size nx*ny, index j*nx + i (j along y)
  std::vector<uint8_t> mask;              // size nx*ny or empty (all valid)
  std::vector<uint8_t> hatch;             // size nx*ny or empty
  double vmin = 0, vmax = 1;
  enum class Colormap { kViridis, kDiverging } colormap = Colormap::kViridis;
  Rgb masked_color{200, 200, 200};
  std::string colorbar_label;  // non-empty: draw a colour bar with ticks and this label
  std::string hatch_label;     // legend entry for hatched cells (empty: none)
  std::string masked_label;    // legend entry for masked cells (empty: none)
  // Non-empty: the values are category indices (0, 1, ...), each drawn in its colour with a
  // legend entry of its name, instead of a colour map (give no colorbar_label).
  std::vector<std::pair<std::string, Rgb>> categories;

  // A layer whose cell centres are the samples of grid axes x and y (values not set).
  static HeatmapLayer Over(const GridAxis& x, const GridAxis& y) {
    HeatmapLayer h;
    h.nx = x.n;
    h.ny = y.n;
    h.x0 = x.min;
    h.x1 = x.max;
    h.y0 = y.min;
    h.y1 = y.max;
    return h;
  }
};

struct PolylineLayer {
  std::vector<std::array<double, 2>> points;  // data units; NaN breaks the line
  Rgb color{0, 0, 0};
  double thickness = 2.0;
  LineStyle style = LineStyle::kSolid;
  std::string label;  // legend entry (empty: none)
};

struct MarkerLayer {
  std::vector<std::array<double, 2>> points;
  Rgb color{0, 0, 0};
  enum class Shape { kCircle, kSquare, kTriangle, kCross } shape = Shape::kCircle;
  double size = 6.0;  // pixels
  bool filled = true;
  std::string label;  // legend entry (empty: none)
  // Per-point names (empty, or one per point; "" for none), drawn beside the marker and
  // always whole inside the data area: moved to the other side or inwards at an edge.
  std::vector<std::string> names;
  double name_scale = 0.5;
  // Points outside the data range are drawn at the data area's edge, in the direction of
  // their true position from the area's centre, with a short arrow pointing that way
  // (e.g. cameras far behind the plotted workspace). Otherwise they are not drawn.
  bool clamp_to_edge = false;
};

struct ArrowLayer {  // arrows from `from` to `to`, data units
  std::vector<std::array<double, 2>> from, to;
  Rgb color{0, 0, 0};
  double thickness = 2.0;
  std::string label;
};

// A text placed at a data position: its left end there, vertically centred. Not drawn when
// the position is outside the data area; near an edge the text is shifted inwards so that
// its whole box stays inside the data area.
struct TextLayer {
  std::array<double, 2> at{0, 0};
  std::string text;
  Rgb color{0, 0, 0};
  double scale = 0.5;
};

// A rectangle of canvas pixels (x right, y down): [x, x + width) x [y, y + height).
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool Empty() const { return width <= 0 || height <= 0; }
  bool Contains(const PixelRect& r) const {
    return r.x >= x && r.y >= y && r.x + r.width <= x + width && r.y + r.height <= y + height;
  }
  bool Overlaps(const PixelRect& r) const {
    return !Empty() && !r.Empty() && r.x < x + width && x < r.x + r.width && r.y < y + height &&
           y < r.y + r.height;
  }
};

// What a drawn text is.
enum class TextRole {
  kTitle,
  kXLabel,
  kYLabel,  // rotated: its box is tall
  kXTick,
  kYTick,
  kColorbarTick,
  kColorbarLabel,  // rotated
  kMarkerName,     // MarkerLayer::names
  kAnnotation,     // TextLayer
};

struct PlacedText {
  TextRole role;
  std::string text;
  PixelRect box;  // the text's full box (ascenders to descenders)
};

// Where a rendered plot put things, in canvas pixels.
struct PlotLayout {
  int width = 0, height = 0;            // the canvas
  PixelRect data;                       // the data area (inside the frame)
  PixelRect colorbar;                   // empty: none
  PixelRect legend;                     // empty: no legend; its entries are inside it
  std::vector<PlacedText> texts;        // every other text drawn
  std::vector<PixelRect> edge_markers;  // markers drawn at the edge, each with its arrow
  bool exact_aspect = true;             // with equal_aspect: false where the aspect was stretched
};

// Data aspects (long side over short side) beyond this are stretched in equal-aspect plots.
constexpr double kMaxAspect = 5.0;

class Plot {
 public:
  // Data ranges must be finite with min < max (throws InputError otherwise).
  Plot(double x_min, double x_max, double y_min, double y_max, PlotOptions options);

  void Add(HeatmapLayer layer);
  void Add(PolylineLayer layer);
  void Add(MarkerLayer layer);
  void Add(ArrowLayer layer);
  void Add(TextLayer layer);

  // Where rendering puts the canvas, data area, colour bar, legend and texts.
  PlotLayout Layout() const;
  // Renders and returns PNG bytes; `layout` (optional) receives Layout().
  std::vector<uint8_t> RenderPng(PlotLayout* layout = nullptr) const;
  // Renders and writes atomically (temporary file + rename); throws InputError.
  void WritePng(const std::string& path) const;

 private:
  friend struct PlotRenderer;    // plot_render.cc
  friend struct PlotJsonWriter;  // plot_json.cc
  struct Impl;
  enum LayerKind { kHeatmap = 0, kPolyline = 1, kMarker = 2, kArrow = 3, kText = 4 };
  double x_min_, x_max_, y_min_, y_max_;
  PlotOptions options_;
  std::vector<HeatmapLayer> heatmaps_;
  std::vector<PolylineLayer> lines_;
  std::vector<MarkerLayer> markers_;
  std::vector<ArrowLayer> arrows_;
  std::vector<TextLayer> texts_;
  std::vector<int> order_;  // layer kind (0..4) in insertion order, index into its vector
  std::vector<int> order_index_;
};

// The extension point of the drawing library render (plot_render.cc: OpenCV's drawing, libpng),
// which links this module and so is not linked by it: plugins::Install fills it.
util::Extension& RenderExtension();

// Loads the drawing library now (the first figure drawn loads it otherwise), e.g. on a thread
// of its own while other work goes on. Thread-safe; throws std::runtime_error when the
// library is missing.
void LoadRenderer();

// Colour maps, t in [0, 1].
Rgb Viridis(double t);
Rgb Diverging(double t);  // blue (0) - white (0.5) - red (1)

// "Nice" tick positions covering [lo, hi] with about `target` ticks.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

// PNG figures (from Plot::RenderPng) composed into one: side by side, each padded with white at
// the bottom to the tallest, or stacked, each padded on the right to the widest.
std::vector<uint8_t> ComposePngs(const std::vector<std::vector<uint8_t>>& pngs, bool side_by_side);

namespace detail {
// Ticks at the 1-2-5 step nearest `raw_step` covering lo..hi (NiceTicks; the renderer).
std::vector<double> TicksWithStep(double lo, double hi, double raw_step);
}  // namespace detail

}  // namespace vergence::report
