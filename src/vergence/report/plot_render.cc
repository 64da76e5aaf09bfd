// The plot renderer: layout (text measured with OpenCV's Hershey fonts) and drawing with
// OpenCV's anti-aliased primitives, encoded as PNG by libpng (imaging/image_file.h). Built
// into the library render, which plot.cc loads on first use.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string_view>
#include <utility>

#include "vergence/imaging/image_file.h"
#include "vergence/report/plot.h"
#include "vergence/util/error.h"

namespace vergence::report {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kShift = 4;  // sub-pixel bits used for all anti-aliased drawing
constexpr double kFixedOne = 1 << kShift;
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kWhite(255, 255, 255);

Rgb MapColor(const HeatmapLayer& layer, double value) {
  if (!layer.categories.empty()) {
    const long last = static_cast<long>(layer.categories.size()) - 1;
    return layer.categories[std::clamp(std::lround(value), 0L, last)].second;
  }
  const double t = (value - layer.vmin) / (layer.vmax - layer.vmin);
  return layer.colormap == HeatmapLayer::Colormap::kViridis ? Viridis(t) : Diverging(t);
}

cv::Scalar Bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }
cv::Vec3b Bgr3(Rgb c) { return cv::Vec3b(c.b, c.g, c.r); }
// Light colours (white lines over a heatmap) get a grey halo in the white legend box.
constexpr Rgb kHalo{110, 110, 110};
bool IsLight(Rgb c) { return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b > 200; }

Rgb Darker(Rgb c) {
  auto d = [](uint8_t v) { return static_cast<uint8_t>(v * 0.55); };
  return {d(c.r), d(c.g), d(c.b)};
}

// ---------------------------------------------------------------------------------------------
// Drawing primitives

cv::Point Fixed(cv::Point2d p) {
  return cv::Point(static_cast<int>(std::lround(p.x * kFixedOne)),
                   static_cast<int>(std::lround(p.y * kFixedOne)));
}

// Liang-Barsky clipping of segment a-b to `r`; false when nothing is left.
bool ClipSegment(cv::Point2d& a, cv::Point2d& b, const cv::Rect2d& r) {
  const cv::Point2d d = b - a;
  double t0 = 0, t1 = 1;
  auto edge = [&](double p, double q) {
    if (p == 0) return q >= 0;
    const double t = q / p;
    if (p < 0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  if (!edge(-d.x, a.x - r.x) || !edge(d.x, r.x + r.width - a.x) || !edge(-d.y, a.y - r.y) ||
      !edge(d.y, r.y + r.height - a.y)) {
    return false;
  }
  const cv::Point2d a0 = a;
  a = a0 + d * t0;
  b = a0 + d * t1;
  return true;
}

// Draws an open polyline (pixel coordinates of `img`) clipped to `clip`, anti-aliased.
void DrawClippedPolyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, cv::Scalar color,
                         int thickness, const cv::Rect2d& clip) {
  std::vector<cv::Point> piece;
  auto flush = [&]() {
    if (piece.size() >= 2) {
      const cv::Point* p = piece.data();
      const int n = static_cast<int>(piece.size());
      cv::polylines(img, &p, &n, 1, false, color, thickness, cv::LINE_AA, kShift);
    }
    piece.clear();
  };
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    cv::Point2d a = pts[i], b = pts[i + 1];
    if (!ClipSegment(a, b, clip)) {
      flush();
      continue;
    }
    if (a != pts[i]) flush();  // entered the clip rectangle: start a new piece
    if (piece.empty()) piece.push_back(Fixed(a));
    piece.push_back(Fixed(b));
    if (b != pts[i + 1]) flush();  // left the clip rectangle
  }
  flush();
}

// Strokes a continuous path with the given style; dashes and dots follow the path's arc
// length in pixels, so the pattern runs on smoothly around curves. With `halo`, every piece
// is first drawn 2 px wider in that colour.
void StrokePath(cv::Mat& img, const std::vector<cv::Point2d>& pts, Rgb rgb, double thickness,
                LineStyle style, const cv::Rect2d& clip, const Rgb* halo = nullptr) {
  const int th = std::max(1, static_cast<int>(std::lround(thickness)));
  const cv::Scalar color = Bgr(rgb);
  auto draw = [&](const std::vector<cv::Point2d>& piece) {
    if (halo) DrawClippedPolyline(img, piece, Bgr(*halo), th + 2, clip);
    DrawClippedPolyline(img, piece, color, th, clip);
  };
  if (style == LineStyle::kSolid) {
    draw(pts);
    return;
  }
  // Path lengths of the "on" and "off" parts; round caps add `th` to every dash.
  const double on = style == LineStyle::kDashed ? std::max(5.0, 4.0 * th) : 0.01;
  const double off =
      style == LineStyle::kDashed ? std::max(4.0, 2.5 * th) + th : std::max(3.0, 1.5 * th) + th;
  bool drawing = true;
  double left = on;  // path length remaining in the current on/off part
  std::vector<cv::Point2d> dash;
  if (!pts.empty()) dash.push_back(pts[0]);
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const cv::Point2d a = pts[i], b = pts[i + 1];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double pos = 0;
    while (len - pos > left) {
      pos += left;
      const cv::Point2d p = a + (b - a) * (pos / len);
      if (drawing) {
        dash.push_back(p);
        draw(dash);
      }
      dash.assign(1, p);
      drawing = !drawing;
      left = drawing ? on : off;
    }
    left -= len - pos;
    if (drawing) dash.push_back(b);
  }
  if (drawing && dash.size() >= 2) draw(dash);
}

void FillPolygon(cv::Mat& img, const std::vector<cv::Point2d>& pts, cv::Scalar fill) {
  std::vector<cv::Point> p;
  for (const auto& q : pts) p.push_back(Fixed(q));
  cv::fillConvexPoly(img, p.data(), static_cast<int>(p.size()), fill, cv::LINE_AA, kShift);
}

void OutlinePolygon(cv::Mat& img, const std::vector<cv::Point2d>& pts, cv::Scalar color,
                    int thickness) {
  std::vector<cv::Point> p;
  for (const auto& q : pts) p.push_back(Fixed(q));
  const cv::Point* ptr = p.data();
  const int n = static_cast<int>(p.size());
  cv::polylines(img, &ptr, &n, 1, true, color, thickness, cv::LINE_AA, kShift);
}

// One marker centred at `c` (pixel coordinates), `size` pixels across.
void DrawMarker(cv::Mat& img, cv::Point2d c, const MarkerLayer& m, double size) {
  const cv::Scalar color = Bgr(m.color);
  const cv::Scalar edge = Bgr(Darker(m.color));
  const double r = size / 2;
  const int width = std::max(1, static_cast<int>(std::lround(size / 6)));  // hollow outline
  std::vector<cv::Point2d> poly;
  switch (m.shape) {
    case MarkerLayer::Shape::kCircle: {
      const int rr = static_cast<int>(std::lround(r * kFixedOne));
      if (m.filled) {
        cv::circle(img, Fixed(c), rr, color, cv::FILLED, cv::LINE_AA, kShift);
        cv::circle(img, Fixed(c), rr, edge, 1, cv::LINE_AA, kShift);
      } else {
        cv::circle(img, Fixed(c), rr, color, width, cv::LINE_AA, kShift);
      }
      return;
    }
    case MarkerLayer::Shape::kSquare: {
      const double h = 0.9 * r;  // similar visual weight as the circle
      poly = {c + cv::Point2d(-h, -h), c + cv::Point2d(h, -h), c + cv::Point2d(h, h),
              c + cv::Point2d(-h, h)};
      break;
    }
    case MarkerLayer::Shape::kTriangle: {
      const double R = 1.2 * r;  // circumradius, pointing up
      poly = {c + cv::Point2d(0, -R), c + cv::Point2d(0.866 * R, 0.5 * R),
              c + cv::Point2d(-0.866 * R, 0.5 * R)};
      break;
    }
    case MarkerLayer::Shape::kCross: {
      const int w = std::max(2, static_cast<int>(std::lround(size / 5)));
      cv::line(img, Fixed(c + cv::Point2d(-r, 0)), Fixed(c + cv::Point2d(r, 0)), color, w,
               cv::LINE_AA, kShift);
      cv::line(img, Fixed(c + cv::Point2d(0, -r)), Fixed(c + cv::Point2d(0, r)), color, w,
               cv::LINE_AA, kShift);
      return;
    }
  }
  if (m.filled) {
    FillPolygon(img, poly, color);
    OutlinePolygon(img, poly, edge, 1);
  } else {
    OutlinePolygon(img, poly, color, width);
  }
}

// An arrow from a to b (pixel coordinates) with a filled head of fixed pixel size.
void DrawArrow(cv::Mat& img, cv::Point2d a, cv::Point2d b, Rgb rgb, double thickness,
               const cv::Rect2d& clip) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  if (!(len > 1e-9)) return;
  const int th = std::max(1, static_cast<int>(std::lround(thickness)));
  const cv::Point2d u = (b - a) / len;
  const cv::Point2d n(-u.y, u.x);
  const double head = std::min(3.0 * th + 8, 0.6 * len);
  const cv::Point2d base = b - u * head;
  // The shaft ends inside the head so that its round cap does not poke out of the tip.
  DrawClippedPolyline(img, {a, b - u * (0.7 * head)}, Bgr(rgb), th, clip);
  if (clip.contains(b) || clip.contains(base)) {
    FillPolygon(img, {b, base + n * (0.42 * head), base - n * (0.42 * head)}, Bgr(rgb));
  }
}

// Diagonal hatch coverage (CV_8U, 255 on the lines) for an area of `size`; `spacing` pixels
// between lines.
cv::Mat HatchPattern(cv::Size size, int spacing, int thickness) {
  cv::Mat pattern(size, CV_8UC1, cv::Scalar(0));
  for (int k = -size.height; k < size.width + spacing; k += spacing) {
    cv::line(pattern, cv::Point(k, size.height), cv::Point(k + size.height, 0), cv::Scalar(255),
             thickness, cv::LINE_AA);
  }
  return pattern;
}

// Blends `color` into `img` with the coverage `mask` (CV_8U) placed at (x0, y0).
void BlendMask(cv::Mat& img, const cv::Mat& mask, int x0, int y0, cv::Scalar color,
               double opacity = 1.0) {
  const cv::Rect dst = cv::Rect(x0, y0, mask.cols, mask.rows) & cv::Rect(0, 0, img.cols, img.rows);
  for (int y = dst.y; y < dst.y + dst.height; ++y) {
    auto* out = img.ptr<cv::Vec3b>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y - y0);
    for (int x = dst.x; x < dst.x + dst.width; ++x) {
      const double a = opacity * m[x - x0] / 255.0;
      if (a <= 0) continue;
      for (int c = 0; c < 3; ++c) {
        out[x][c] = cv::saturate_cast<uint8_t>(out[x][c] * (1 - a) + color[c] * a);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Text

struct TextBox {
  int w = 0, h = 0, base = 0;  // width, height above the baseline, depth below it
};

TextBox Measure(const std::string& text, double scale, int thickness) {
  if (text.empty()) return {};
  int base = 0;
  const cv::Size s = cv::getTextSize(text, kFont, scale, thickness, &base);
  return {s.width, s.height, base};
}

// The box of `text` aligned at `at`: ha/va are the fractions of its width / height above the
// baseline left of / above the anchor (0 = left/top, 0.5 = centre, 1 = right/bottom). The box
// runs from the top of the tallest glyph to the bottom of the descenders.
cv::Rect TextRect(const std::string& text, cv::Point2d at, double ha, double va, double scale,
                  int thickness) {
  if (text.empty()) return {};
  const TextBox b = Measure(text, scale, thickness);
  const int x = static_cast<int>(std::lround(at.x - ha * b.w));
  const int baseline = static_cast<int>(std::lround(at.y + (1 - va) * b.h));
  return {x, baseline - b.h, b.w, b.h + b.base};
}

// Draws `text` into its box from TextRect.
void DrawTextIn(cv::Mat& img, const std::string& text, const cv::Rect& box, double scale,
                cv::Scalar color, int thickness) {
  if (text.empty()) return;
  const TextBox b = Measure(text, scale, thickness);
  cv::putText(img, text, cv::Point(box.x, box.y + b.h), kFont, scale, color, thickness,
              cv::LINE_AA);
}

// Text rotated 90 degrees counter-clockwise (read bottom to top) is rendered into a coverage
// image with this padding, rotated and blended in.
constexpr int kVerticalPad = 2;

// Width of a rotated text's box (its full height including descenders, and the padding).
int VerticalWidth(const std::string& text, double scale, int thickness) {
  const TextBox b = Measure(text, scale, thickness);
  return text.empty() ? 0 : b.h + b.base + 2 * kVerticalPad;
}

// Height of a rotated text's box (its length).
int VerticalLength(const std::string& text, double scale, int thickness) {
  return text.empty() ? 0 : Measure(text, scale, thickness).w + 2 * kVerticalPad;
}

// The box of a rotated text centred at `at`.
cv::Rect VerticalRect(const std::string& text, cv::Point2d at, double scale, int thickness) {
  if (text.empty()) return {};
  const int w = VerticalWidth(text, scale, thickness), h = VerticalLength(text, scale, thickness);
  return {static_cast<int>(std::lround(at.x - w / 2.0)),
          static_cast<int>(std::lround(at.y - h / 2.0)), w, h};
}

// Draws a rotated `text` into its box from VerticalRect.
void DrawTextVerticalIn(cv::Mat& img, const std::string& text, const cv::Rect& box, double scale,
                        cv::Scalar color, int thickness) {
  if (text.empty()) return;
  const TextBox b = Measure(text, scale, thickness);
  cv::Mat mask(b.h + b.base + 2 * kVerticalPad, b.w + 2 * kVerticalPad, CV_8UC1, cv::Scalar(0));
  cv::putText(mask, text, cv::Point(kVerticalPad, kVerticalPad + b.h), kFont, scale,
              cv::Scalar(255), thickness, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(mask, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  BlendMask(img, rotated, box.x, box.y, color);
}

// `box` moved (not resized) so that it lies inside `area` where it fits; a box larger than the
// area keeps its top-left corner at the area's.
cv::Rect ShiftInside(cv::Rect box, const cv::Rect& area) {
  box.x = std::max(area.x, std::min(box.x, area.x + area.width - box.width));
  box.y = std::max(area.y, std::min(box.y, area.y + area.height - box.height));
  return box;
}

// Tick label with as many decimals as the tick step needs.
std::string FormatTick(double v, double step) {
  if (std::abs(v) < 1e-9 * step) v = 0;  // no "-0"
  char buf[64];
  const double mag = std::abs(v);
  if (mag >= 1e7 || (step < 1e-5 && step > 0)) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  } else {
    const int decimals =
        step > 0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 8) : 3;
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  }
  return buf;
}

double TickStep(const std::vector<double>& ticks) {
  return ticks.size() >= 2 ? ticks[1] - ticks[0] : 0.0;
}

// The step whose decimals the labels need: the largest 1/2/5 x 10^e that all ticks are
// multiples of (a thinned set such as -0.00005, 0.00005 needs the decimals of 0.00005, not of
// its spacing 0.0001).
double FormatStep(const std::vector<double>& ticks) {
  const double step = TickStep(ticks);
  if (!(step > 0)) return step;
  for (int e = static_cast<int>(std::floor(std::log10(step))); e > std::log10(step) - 4; --e) {
    for (int m : {5, 2, 1}) {
      const double f = m * std::pow(10.0, e);
      bool all = true;
      for (double v : ticks) all = all && std::abs(v / f - std::round(v / f)) < 1e-6;
      if (all) return f;
    }
  }
  return step;
}

// Sizes relative to the reference 900x720 canvas.
struct Style {
  double s = 1;       // for lengths
  double font_s = 1;  // for text
  double tick_font = 0.45, label_font = 0.55, title_font = 0.65, legend_font = 0.45;
  int text_thickness = 1;
  int tick_len = 5, gap = 5, pad = 10;
  int bar_gap = 16, bar_width = 18;
  int legend_pad = 8, legend_row = 22, legend_sample = 36, legend_margin = 10;
  int hatch_spacing = 8;
  int edge_arrow = 14;  // arrow of a marker drawn at the data area's edge
  int legend_col_gap = 15;

  Style(int width, int height) {
    s = std::clamp(std::min(width / 900.0, height / 720.0), 0.5, 4.0);
    auto px = [&](double v) { return std::max(1, static_cast<int>(std::lround(v * s))); };
    font_s = std::max(s, 0.85);  // Hershey text gets hard to read below that
    tick_font *= font_s;
    label_font *= font_s;
    title_font *= font_s;
    legend_font *= font_s;
    text_thickness = std::max(1, static_cast<int>(std::lround(s * 0.8)));
    tick_len = px(5);
    gap = px(5);
    pad = px(10);
    bar_gap = px(16);
    bar_width = px(18);
    legend_pad = px(8);
    legend_row = px(22);
    legend_sample = px(36);
    legend_margin = px(10);
    hatch_spacing = std::max(4, px(8));
    edge_arrow = px(14);
    legend_col_gap = px(15);
  }
};

enum class Swatch { kLine, kMarker, kArrow, kHatch, kMasked, kCategory };

struct LegendEntry {
  Swatch swatch;
  size_t index;  // into the layer vector of its kind
  std::string label;
  size_t category = 0;  // kCategory: which of the heatmap's categories
};

struct TickSet {
  std::vector<double> x, y, c;  // axes and colour bar
  bool operator==(const TickSet&) const = default;
  size_t Count() const { return x.size() + y.size() + c.size(); }
};

// Ticks k * step inside [lo, hi] (lo < hi, finite) for the 1/2/5 x 10^e step nearest to `raw`
// on a log scale; smaller steps are tried until there are at least two ticks.
}  // namespace

// The renderer: layout (margins, data area, colour bar, legend, texts) and drawing.
struct Plot::Impl {
  explicit Impl(const Plot& plot);
  const PlotLayout& Result() const { return out_; }
  cv::Mat Render() const;

 private:
  enum class LegendAt { kRight, kBelow };
  // One candidate layout: where the legend goes and what follows from that.
  struct Areas {
    LegendAt legend_at = LegendAt::kRight;
    TickSet ticks;
    cv::Rect data, bar, legend;
    cv::Size canvas;
    int legend_rows = 0;
    bool exact_aspect = true;
  };
  // A marker point as drawn: centre in data-area pixels; `dir` points to the true position
  // of a point clamped to the edge.
  struct MarkerSpot {
    bool drawn = false, clamped = false;
    cv::Point2d at, dir;
  };
  struct DrawnText {
    PlacedText placed;
    double scale;
    cv::Scalar color;
    bool vertical;
  };

  Areas Fit(LegendAt at) const;
  void PlaceAreas(Areas& a) const;
  cv::Size LegendSize(int columns, int* rows) const;
  void PlaceTexts();
  cv::Rect ClearOfTexts(const cv::Rect& box) const;
  void AddText(TextRole role, const std::string& text, const cv::Rect& box, double scale,
               cv::Scalar color = kBlack, bool vertical = false);
  TickSet NextTicks(const cv::Rect& data) const;
  std::vector<double> TicksFor(double lo, double hi, int length_px, bool horizontal) const;
  int MaxTickWidth(const std::vector<double>& ticks) const;
  // The x ticks for a data area `width` px wide: 1..n on a categorical axis, else TicksFor.
  std::vector<double> XTicks(int width) const;
  // An x tick's text: its category's name on a categorical axis, else the number.
  std::string XTickText(double v, const std::vector<double>& ticks) const;
  MarkerSpot PlaceMarker(const MarkerLayer& m, const std::array<double, 2>& q) const;
  cv::Rect NameRect(const MarkerLayer& m, const MarkerSpot& spot, const std::string& name) const;
  int XTickOffset() const;
  int XTickColumn(double v) const;
  int YTickRow(double v) const;
  int BarTickRow(double v) const;
  void DrawLayers(cv::Mat& img) const;
  void DrawHeatmap(cv::Mat& roi, const HeatmapLayer& layer) const;
  void DrawAxes(cv::Mat& img) const;
  void DrawColorbar(cv::Mat& img) const;
  void DrawLegend(cv::Mat& img) const;

  // Data coordinates to pixel coordinates relative to the data area (pixel centres at
  // integers, so the area spans -0.5 .. width-0.5).
  cv::Point2d ToPixel(double x, double y) const {
    return {(x - p_.x_min_) / (p_.x_max_ - p_.x_min_) * data_.width - 0.5,
            (p_.y_max_ - y) / (p_.y_max_ - p_.y_min_) * data_.height - 0.5};
  }
  // Clip rectangle for strokes in data-area coordinates (a margin so that line caps at the
  // border are cut by the area's edge, not by the clipping).
  cv::Rect2d StrokeClip(double margin) const {
    return {-margin, -margin, data_.width + 2 * margin, data_.height + 2 * margin};
  }

  const Plot& p_;
  Style st_;
  double title_font_;                  // shrunk so that the title fits the widest canvas
  const HeatmapLayer* bar_ = nullptr;  // heatmap that owns the colour bar
  std::vector<LegendEntry> legend_;
  int legend_text_w_ = 0;
  // Layout results.
  Areas areas_;
  cv::Rect data_, bar_rect_;  // copies of areas_.data and areas_.bar
  TickSet ticks_;
  std::vector<DrawnText> texts_;
  PlotLayout out_;
};

Plot::Impl::Impl(const Plot& plot)
    : p_(plot), st_(plot.options_.width, plot.options_.height), title_font_(st_.title_font) {
  const int th = st_.text_thickness;
  const int room = p_.options_.width - 2 * st_.pad;
  while (title_font_ > 0.3 && Measure(p_.options_.title, title_font_, th).w > room) {
    title_font_ *= 0.92;
  }
  for (const auto& h : p_.heatmaps_) {
    if (!h.colorbar_label.empty()) {
      bar_ = &h;
      break;
    }
  }
  for (size_t k = 0; k < p_.order_.size(); ++k) {
    const size_t i = static_cast<size_t>(p_.order_index_[k]);
    switch (p_.order_[k]) {
      case kHeatmap:
        for (size_t c = 0; c < p_.heatmaps_[i].categories.size(); ++c) {
          legend_.push_back({Swatch::kCategory, i, p_.heatmaps_[i].categories[c].first, c});
        }
        if (!p_.heatmaps_[i].hatch_label.empty()) {
          legend_.push_back({Swatch::kHatch, i, p_.heatmaps_[i].hatch_label});
        }
        if (!p_.heatmaps_[i].masked_label.empty()) {
          legend_.push_back({Swatch::kMasked, i, p_.heatmaps_[i].masked_label});
        }
        break;
      case kPolyline:
        if (!p_.lines_[i].label.empty()) legend_.push_back({Swatch::kLine, i, p_.lines_[i].label});
        break;
      case kMarker:
        if (!p_.markers_[i].label.empty()) {
          legend_.push_back({Swatch::kMarker, i, p_.markers_[i].label});
        }
        break;
      case kArrow:
        if (!p_.arrows_[i].label.empty()) {
          legend_.push_back({Swatch::kArrow, i, p_.arrows_[i].label});
        }
        break;
      default:
        break;
    }
  }
  for (const auto& e : legend_) {
    legend_text_w_ = std::max(legend_text_w_, Measure(e.label, st_.legend_font, th).w);
  }
  areas_ = Fit(LegendAt::kRight);
  if (!legend_.empty()) {
    // The legend goes where the figure is both large and full: the score is the data
    // area times the fraction of the canvas it fills, so a long legend beside a square
    // map (which leaves a white column under it) loses to the legend below, and a tall
    // legend below a wide strip loses to the legend beside it.
    auto score = [](const Areas& a) {
      const double data = a.data.area(), canvas = a.canvas.area();
      return canvas > 0 ? data * data / canvas : 0.0;
    };
    Areas below = Fit(LegendAt::kBelow);
    if (score(below) > score(areas_)) areas_ = std::move(below);
  }
  data_ = areas_.data;
  bar_rect_ = areas_.bar;
  ticks_ = areas_.ticks;
  PlaceTexts();
}

// The legend's box with `columns` columns (entries run down the columns).
cv::Size Plot::Impl::LegendSize(int columns, int* rows) const {
  if (legend_.empty()) return {};
  const int n = static_cast<int>(legend_.size());
  columns = std::clamp(columns, 1, n);
  *rows = (n + columns - 1) / columns;
  const int column_w = st_.legend_sample + 2 * st_.gap + legend_text_w_;
  return {2 * st_.legend_pad + columns * column_w + (columns - 1) * st_.legend_col_gap,
          st_.legend_pad + *rows * st_.legend_row};
}

int Plot::Impl::MaxTickWidth(const std::vector<double>& ticks) const {
  int w = 0;
  for (double v : ticks) {
    w = std::max(w, Measure(FormatTick(v, FormatStep(ticks)), st_.tick_font, st_.text_thickness).w);
  }
  return w;
}

// About one tick per 100 px, chosen from the pixel length of a data unit so that equal-aspect
// plots get the same step on both axes; coarser where horizontal labels would collide.
std::vector<double> Plot::Impl::TicksFor(double lo, double hi, int length_px,
                                         bool horizontal) const {
  const double spacing_px = 100.0 * st_.s;
  double raw = (hi - lo) * std::min(1.0, spacing_px / std::max(length_px, 1));
  const int label_h = Measure("0", st_.tick_font, st_.text_thickness).h;
  auto fits = [&](const std::vector<double>& ticks) {
    const double spacing = length_px * TickStep(ticks) / (hi - lo);
    return ticks.size() < 2 ||
           spacing >= (horizontal ? MaxTickWidth(ticks) + 3 * st_.gap : 3 * label_h);
  };
  std::vector<double> previous;
  for (int attempt = 0;; ++attempt) {
    std::vector<double> ticks = detail::TicksWithStep(lo, hi, raw);
    if (fits(ticks) || attempt == 20) return ticks;
    if (ticks == previous) {
      // No coarser step has two ticks in the range (a narrow axis): keep every other tick
      // until the labels are apart.
      while (!fits(ticks)) {
        std::vector<double> thinned;
        for (size_t i = 0; i < ticks.size(); i += 2) thinned.push_back(ticks[i]);
        if (thinned.size() == ticks.size()) break;
        ticks = std::move(thinned);
      }
      return ticks;
    }
    previous = ticks;
    raw = TickStep(ticks) * 2.2;  // the next coarser nice step
  }
}

std::vector<double> Plot::Impl::XTicks(int width) const {
  const std::vector<std::string>& names = p_.options_.x_categories;
  if (names.empty()) return TicksFor(p_.x_min_, p_.x_max_, width, true);
  std::vector<double> ticks;
  for (size_t k = 1; k <= names.size(); ++k) ticks.push_back(static_cast<double>(k));
  return ticks;
}

std::string Plot::Impl::XTickText(double v, const std::vector<double>& ticks) const {
  const std::vector<std::string>& names = p_.options_.x_categories;
  if (names.empty()) return FormatTick(v, FormatStep(ticks));
  const long k = std::lround(v) - 1;
  return k >= 0 && k < static_cast<long>(names.size()) ? names[k] : std::string();
}

TickSet Plot::Impl::NextTicks(const cv::Rect& data) const {
  return TickSet{
      XTicks(data.width), TicksFor(p_.y_min_, p_.y_max_, data.height, false),
      bar_ ? TicksFor(bar_->vmin, bar_->vmax, data.height, false) : std::vector<double>{}};
}

Plot::Impl::Areas Plot::Impl::Fit(LegendAt at) const {
  // Margins depend on the tick labels and the ticks on the data area's size: iterate until
  // the ticks are stable, so that the margins always fit the ticks drawn.
  Areas a;
  a.legend_at = at;
  a.ticks = {p_.options_.x_categories.empty() ? NiceTicks(p_.x_min_, p_.x_max_, 6) : XTicks(0),
             NiceTicks(p_.y_min_, p_.y_max_, 6),
             bar_ ? NiceTicks(bar_->vmin, bar_->vmax, 6) : std::vector<double>{}};
  TickSet previous;
  for (int iter = 0; iter < 5; ++iter) {
    PlaceAreas(a);
    TickSet candidate = NextTicks(a.data);
    if (candidate == a.ticks) return a;
    if (candidate == previous) {
      // Flipping between two choices (finer ticks -> wider labels -> smaller area -> coarser
      // ticks): keep the finer one.
      if (candidate.Count() > a.ticks.Count()) {
        a.ticks = std::move(candidate);
        PlaceAreas(a);
      }
      return a;
    }
    previous = std::move(a.ticks);
    a.ticks = std::move(candidate);
  }
  PlaceAreas(a);
  return a;
}

// Places the data area, colour bar and legend for the ticks of `a`, and sizes the canvas.
void Plot::Impl::PlaceAreas(Areas& a) const {
  const PlotOptions& o = p_.options_;
  const int th = st_.text_thickness;
  const TextBox tick = Measure("0", st_.tick_font, th);
  const int tick_box_h = tick.h + tick.base;
  const TextBox xlabel = Measure(o.x_label, st_.label_font, th);
  const TextBox title = Measure(o.title, title_font_, th);
  const TickSet& t = a.ticks;
  auto half_tick = [&](double v, const std::vector<double>& ticks) {
    return (Measure(XTickText(v, ticks), st_.tick_font, th).w + 1) / 2;
  };
  const int half_first_x = half_tick(t.x.front(), t.x);
  const int half_last_x = half_tick(t.x.back(), t.x);

  int left = st_.pad + MaxTickWidth(t.y) + st_.tick_len + st_.gap;
  if (!o.y_label.empty()) left += VerticalWidth(o.y_label, st_.label_font, th) + 2 * st_.gap;
  left = std::max(left, st_.pad + half_first_x);
  int bottom_axis = XTickOffset() + tick_box_h;  // below the frame: ticks, x label
  if (!o.x_label.empty()) bottom_axis += 2 * st_.gap + xlabel.h + xlabel.base;
  const int top = st_.pad + (o.title.empty() ? tick_box_h : title.h + title.base + 2 * st_.gap);
  const int bar_block = bar_ ? st_.bar_gap + st_.bar_width + st_.tick_len + st_.gap +
                                   MaxTickWidth(t.c) + 2 * st_.gap +
                                   VerticalWidth(bar_->colorbar_label, st_.label_font, th)
                             : 0;
  // Right of the data area: the colour bar block, or at least the last x tick label's half.
  const int beside = std::max(bar_block, half_last_x);
  int right = st_.pad + beside;
  int bottom = bottom_axis + st_.pad;
  cv::Size legend;
  if (!legend_.empty()) {
    if (a.legend_at == LegendAt::kRight) {
      legend = LegendSize(1, &a.legend_rows);
      right += 2 * st_.gap + legend.width;
    } else {
      // As many columns as fit under the widest canvas.
      int columns = static_cast<int>(legend_.size());
      while (columns > 1 && LegendSize(columns, &a.legend_rows).width > o.width - left - st_.pad) {
        --columns;
      }
      legend = LegendSize(columns, &a.legend_rows);
      // Balance the columns: as few as the rows need.
      legend = LegendSize((static_cast<int>(legend_.size()) + a.legend_rows - 1) / a.legend_rows,
                          &a.legend_rows);
      bottom += 2 * st_.gap + legend.height;
    }
  }
  const int avail_w = o.width - left - right, avail_h = o.height - top - bottom;
  // Rotated labels beside the data area must fit along it, the x label under it.
  const int min_w = std::max(32, xlabel.w);
  const int min_h = std::max({32, VerticalLength(o.y_label, st_.label_font, th),
                              bar_ ? VerticalLength(bar_->colorbar_label, st_.label_font, th) : 0});
  double w = std::max(avail_w, 1), h = std::max(avail_h, 1);
  const double xr = p_.x_max_ - p_.x_min_, yr = p_.y_max_ - p_.y_min_;
  if (o.equal_aspect) {
    // Same pixels per data unit on both axes, as large as fits; beyond kMaxAspect the short
    // side is stretched (within the available room) so that it stays readable.
    const double scale = std::min(w / xr, h / yr);
    double fw = xr * scale, fh = yr * scale;
    if (fw > kMaxAspect * fh) fh = std::min(h, fw / kMaxAspect);
    if (fh > kMaxAspect * fw) fw = std::min(w, fh / kMaxAspect);
    w = fw;
    h = fh;
  }
  const int dw = std::max(min_w, static_cast<int>(std::lround(w)));
  const int dh = std::max(min_h, static_cast<int>(std::lround(h)));
  a.exact_aspect = !o.equal_aspect || std::abs(static_cast<double>(dw) / dh / (xr / yr) - 1) < 0.02;
  a.data = cv::Rect(left, top, dw, dh);
  a.bar = bar_ ? cv::Rect(left + dw + st_.bar_gap, top, st_.bar_width, dh) : cv::Rect();
  // The canvas: cut to the content with equal aspect, else as asked; never smaller than
  // what is drawn.
  int cw = left + dw + right, ch = top + dh + bottom;
  if (!o.equal_aspect) {
    cw = std::max(cw, o.width);
    ch = std::max(ch, o.height);
  }
  cw = std::max(cw, title.w + 2 * st_.pad);
  if (!legend_.empty()) {
    if (a.legend_at == LegendAt::kRight) {
      a.legend = cv::Rect(cv::Point(left + dw + beside + 2 * st_.gap, top), legend);
      ch = std::max(ch, top + legend.height + st_.pad);
    } else {
      a.legend = cv::Rect(cv::Point(left, top + dh + bottom_axis + 2 * st_.gap), legend);
      cw = std::max(cw, left + legend.width + st_.pad);
    }
  }
  a.canvas = cv::Size(cw, ch);
}

// Pixels from the frame's bottom row to the top of the x tick labels: below the tick marks,
// and below the lowest y tick label (centred on the frame row) that the first x label could
// otherwise touch at the corner.
int Plot::Impl::XTickOffset() const {
  const TextBox tick = Measure("0", st_.tick_font, st_.text_thickness);
  return std::max(st_.tick_len + st_.gap, (tick.h + 1) / 2 + tick.base + 2);
}

int Plot::Impl::XTickColumn(double v) const {
  return std::clamp(static_cast<int>(std::lround(data_.x + ToPixel(v, 0).x)), data_.x - 1,
                    data_.x + data_.width);
}

int Plot::Impl::YTickRow(double v) const {
  return std::clamp(static_cast<int>(std::lround(data_.y + ToPixel(0, v).y)), data_.y - 1,
                    data_.y + data_.height);
}

int Plot::Impl::BarTickRow(double v) const {
  const cv::Rect& r = bar_rect_;
  const double f = (bar_->vmax - v) / (bar_->vmax - bar_->vmin);
  return std::clamp(static_cast<int>(std::lround(r.y - 0.5 + f * r.height)), r.y - 1,
                    r.y + r.height);
}

Plot::Impl::MarkerSpot Plot::Impl::PlaceMarker(const MarkerLayer& m,
                                               const std::array<double, 2>& q) const {
  if (!std::isfinite(q[0]) || !std::isfinite(q[1])) return {};
  const cv::Point2d c = ToPixel(q[0], q[1]);
  if (StrokeClip(m.size).contains(c)) return {true, false, c, {}};
  if (!m.clamp_to_edge) return {};
  // Along the ray from the area's centre towards the point, onto a rectangle inset by the
  // marker and its arrow. Scaled by the larger component first: far points overflow.
  const cv::Point2d mid((data_.width - 1) / 2.0, (data_.height - 1) / 2.0);
  const double dx = (q[0] - p_.x_min_) / (p_.x_max_ - p_.x_min_) - 0.5;
  const double dy = (p_.y_max_ - q[1]) / (p_.y_max_ - p_.y_min_) - 0.5;
  cv::Point2d d(dx * data_.width, dy * data_.height);
  const double big = std::max(std::abs(d.x), std::abs(d.y));
  if (!(big > 0) || !std::isfinite(big)) return {};
  d /= big;
  const cv::Point2d u = d / std::hypot(d.x, d.y);
  const double inset = m.size / 2 + st_.edge_arrow + 5;  // the arrow head stays inside
  const double hx = std::max(0.0, mid.x - inset), hy = std::max(0.0, mid.y - inset);
  const double tx = std::abs(u.x) > 1e-12 ? hx / std::abs(u.x) : INFINITY;
  const double ty = std::abs(u.y) > 1e-12 ? hy / std::abs(u.y) : INFINITY;
  return {true, true, mid + u * std::min(tx, ty), u};
}

// A marker's name beside it (right, or left where the right has no room or an edge arrow
// points right), moved inwards until its whole box is inside the data area. Canvas pixels.
cv::Rect Plot::Impl::NameRect(const MarkerLayer& m, const MarkerSpot& spot,
                              const std::string& name) const {
  const double scale = m.name_scale * st_.font_s;
  const double off = m.size / 2 + st_.gap;
  const cv::Point2d c = spot.at + cv::Point2d(data_.x + 0.5, data_.y + 0.5);
  const cv::Rect right = TextRect(name, c + cv::Point2d(off, 0), 0, 0.5, scale, st_.text_thickness);
  const cv::Rect left = TextRect(name, c - cv::Point2d(off, 0), 1, 0.5, scale, st_.text_thickness);
  const bool use_left = (spot.clamped && spot.dir.x > 0.3) || right.br().x > data_.br().x;
  cv::Rect box = use_left && left.x >= data_.x ? left : right;
  return ShiftInside(box, data_);
}

// `box` (inside the data area) moved up or down in steps of its height, staying inside the
// data area, to the nearest place where it overlaps no text placed before it (e.g. the names
// of two cameras clamped to the same edge point); unchanged where there is none.
cv::Rect Plot::Impl::ClearOfTexts(const cv::Rect& box) const {
  auto clear = [&](const cv::Rect& b) {
    for (const DrawnText& t : texts_) {
      const PixelRect& r = t.placed.box;
      if ((b & cv::Rect(r.x, r.y, r.width, r.height)).area() > 0) return false;
    }
    return true;
  };
  const int step = box.height + 1;
  for (int k = 0; k <= data_.height / std::max(step, 1); ++k) {
    for (int sign : {1, -1}) {
      const cv::Rect b = box + cv::Point(0, sign * k * step);
      if (data_.contains(b.tl()) && data_.contains(b.br() - cv::Point(1, 1)) && clear(b)) return b;
    }
  }
  return box;
}

void Plot::Impl::AddText(TextRole role, const std::string& text, const cv::Rect& box, double scale,
                         cv::Scalar color, bool vertical) {
  if (text.empty()) return;
  const PlacedText placed{role, text, {box.x, box.y, box.width, box.height}};
  texts_.push_back({placed, scale, color, vertical});
  out_.texts.push_back(placed);
}

// Every text's box, the layout record and the canvas.
void Plot::Impl::PlaceTexts() {
  const PlotOptions& o = p_.options_;
  const int th = st_.text_thickness;
  auto pr = [](const cv::Rect& r) { return PixelRect{r.x, r.y, r.width, r.height}; };
  out_.width = areas_.canvas.width;
  out_.height = areas_.canvas.height;
  out_.data = pr(data_);
  out_.colorbar = pr(bar_rect_);
  out_.legend = pr(areas_.legend);
  out_.exact_aspect = areas_.exact_aspect;

  const int x0 = data_.x - 1, y1 = data_.y + data_.height;  // frame column / row
  const TextBox tick = Measure("0", st_.tick_font, th);
  for (double v : ticks_.x) {
    const std::string s = XTickText(v, ticks_.x);
    AddText(TextRole::kXTick, s,
            TextRect(s, cv::Point2d(XTickColumn(v), y1 + XTickOffset()), 0.5, 0, st_.tick_font, th),
            st_.tick_font);
  }
  for (double v : ticks_.y) {
    const std::string s = FormatTick(v, FormatStep(ticks_.y));
    AddText(TextRole::kYTick, s,
            TextRect(s, cv::Point2d(x0 - st_.tick_len - st_.gap, YTickRow(v)), 1, 0.5,
                     st_.tick_font, th),
            st_.tick_font);
  }
  const double cx = data_.x + data_.width / 2.0, cy = data_.y + data_.height / 2.0;
  AddText(
      TextRole::kXLabel, o.x_label,
      TextRect(o.x_label, cv::Point2d(cx, y1 + XTickOffset() + tick.h + tick.base + 2 * st_.gap),
               0.5, 0, st_.label_font, th),
      st_.label_font);
  if (!o.y_label.empty()) {
    const int vw = VerticalWidth(o.y_label, st_.label_font, th);
    const double x = x0 - st_.tick_len - st_.gap - MaxTickWidth(ticks_.y) - 2 * st_.gap - vw / 2.0;
    AddText(TextRole::kYLabel, o.y_label,
            VerticalRect(o.y_label, cv::Point2d(x, cy), st_.label_font, th), st_.label_font, kBlack,
            true);
  }
  // The title is centred over the data area and shifted to stay inside the canvas.
  if (!o.title.empty()) {
    const TextBox title = Measure(o.title, title_font_, th);
    cv::Rect box = TextRect(o.title, cv::Point2d(cx, data_.y - 1 - 2 * st_.gap - title.base), 0.5,
                            1, title_font_, th);
    box = ShiftInside(box, cv::Rect(st_.pad, 0, out_.width - 2 * st_.pad, out_.height));
    AddText(TextRole::kTitle, o.title, box, title_font_);
  }
  if (bar_) {
    const int x1 = bar_rect_.x + bar_rect_.width;
    for (double v : ticks_.c) {
      const std::string s = FormatTick(v, FormatStep(ticks_.c));
      AddText(TextRole::kColorbarTick, s,
              TextRect(s, cv::Point2d(x1 + st_.tick_len + st_.gap, BarTickRow(v)), 0, 0.5,
                       st_.tick_font, th),
              st_.tick_font);
    }
    const int vw = VerticalWidth(bar_->colorbar_label, st_.label_font, th);
    const double x = x1 + st_.tick_len + st_.gap + MaxTickWidth(ticks_.c) + 2 * st_.gap + vw / 2.0;
    AddText(TextRole::kColorbarLabel, bar_->colorbar_label,
            VerticalRect(bar_->colorbar_label, cv::Point2d(x, bar_rect_.y + bar_rect_.height / 2.0),
                         st_.label_font, th),
            st_.label_font, kBlack, true);
  }
  // Data-area texts: marker names and text layers, in layer order.
  for (size_t k = 0; k < p_.order_.size(); ++k) {
    const size_t i = static_cast<size_t>(p_.order_index_[k]);
    if (p_.order_[k] == kMarker) {
      const MarkerLayer& m = p_.markers_[i];
      for (size_t j = 0; j < m.points.size(); ++j) {
        const MarkerSpot spot = PlaceMarker(m, m.points[j]);
        if (!spot.drawn) continue;
        if (spot.clamped) {
          const cv::Point2d c = spot.at + cv::Point2d(data_.x, data_.y);
          const cv::Point2d tip = c + spot.dir * (m.size / 2 + st_.edge_arrow);
          const double r = m.size / 2 + 1;
          const cv::Rect box(cv::Point(static_cast<int>(std::floor(std::min(c.x - r, tip.x - 4))),
                                       static_cast<int>(std::floor(std::min(c.y - r, tip.y - 4)))),
                             cv::Point(static_cast<int>(std::ceil(std::max(c.x + r, tip.x + 4))),
                                       static_cast<int>(std::ceil(std::max(c.y + r, tip.y + 4)))));
          out_.edge_markers.push_back(pr(box));
        }
        if (j < m.names.size() && !m.names[j].empty()) {
          AddText(TextRole::kMarkerName, m.names[j], ClearOfTexts(NameRect(m, spot, m.names[j])),
                  m.name_scale * st_.font_s, Bgr(m.color));
        }
      }
    } else if (p_.order_[k] == kText) {
      const TextLayer& t = p_.texts_[i];
      if (!std::isfinite(t.at[0]) || !std::isfinite(t.at[1])) continue;
      const cv::Point2d c = ToPixel(t.at[0], t.at[1]);
      if (!StrokeClip(0.5).contains(c)) continue;  // on the range's border counts as inside
      const double scale = t.scale * st_.font_s;
      const cv::Rect box =
          TextRect(t.text, c + cv::Point2d(data_.x + 0.5, data_.y + 0.5), 0, 0.5, scale, th);
      AddText(TextRole::kAnnotation, t.text, ClearOfTexts(ShiftInside(box, data_)), scale,
              Bgr(t.color));
    }
  }
}

void Plot::Impl::DrawHeatmap(cv::Mat& roi, const HeatmapLayer& layer) const {
  // Nearest cell per pixel: cell i covers x0 + (i - 0.5) dx .. x0 + (i + 0.5) dx. A single
  // cell along an axis covers the whole plot range.
  auto cells = [](int n, double c0, double c1, int pixels, auto pixel_to_data) {
    std::vector<int> index(static_cast<size_t>(pixels), -1);
    const double d = n > 1 ? (c1 - c0) / (n - 1) : 0.0;
    for (int k = 0; k < pixels; ++k) {
      if (n == 1) {
        index[k] = 0;
        continue;
      }
      const double i = std::floor((pixel_to_data(k) - c0) / d + 0.5);
      if (i >= 0 && i < n) index[k] = static_cast<int>(i);
    }
    return index;
  };
  const double xr = p_.x_max_ - p_.x_min_, yr = p_.y_max_ - p_.y_min_;
  const std::vector<int> col = cells(layer.nx, layer.x0, layer.x1, roi.cols,
                                     [&](int c) { return p_.x_min_ + (c + 0.5) / roi.cols * xr; });
  const std::vector<int> row = cells(layer.ny, layer.y0, layer.y1, roi.rows,
                                     [&](int r) { return p_.y_max_ - (r + 0.5) / roi.rows * yr; });
  cv::Mat hatched;
  if (!layer.hatch.empty()) hatched = cv::Mat::zeros(roi.size(), CV_8UC1);
  const cv::Vec3b masked = Bgr3(layer.masked_color);
  for (int r = 0; r < roi.rows; ++r) {
    if (row[r] < 0) continue;
    auto* out = roi.ptr<cv::Vec3b>(r);
    for (int c = 0; c < roi.cols; ++c) {
      if (col[c] < 0) continue;
      const size_t k = static_cast<size_t>(row[r]) * layer.nx + col[c];
      const double v = layer.value[k];
      const bool valid = (layer.mask.empty() || layer.mask[k] != 0) && std::isfinite(v);
      out[c] = valid ? Bgr3(MapColor(layer, v)) : masked;
      if (!hatched.empty() && layer.hatch[k] != 0) hatched.at<uint8_t>(r, c) = 255;
    }
  }
  if (!hatched.empty()) {
    cv::Mat coverage = HatchPattern(roi.size(), st_.hatch_spacing, st_.text_thickness);
    cv::min(coverage, hatched, coverage);
    BlendMask(roi, coverage, 0, 0, cv::Scalar(25, 25, 25), 0.85);
  }
}

void Plot::Impl::DrawLayers(cv::Mat& img) const {
  cv::Mat roi = img(data_);  // drawing into the sub-image clips to the data area
  for (size_t k = 0; k < p_.order_.size(); ++k) {
    const size_t i = static_cast<size_t>(p_.order_index_[k]);
    switch (p_.order_[k]) {
      case kHeatmap:
        DrawHeatmap(roi, p_.heatmaps_[i]);
        break;
      case kPolyline: {
        const PolylineLayer& l = p_.lines_[i];
        std::vector<cv::Point2d> run;  // a run of finite points; non-finite ones break the line
        auto flush = [&]() {
          StrokePath(roi, run, l.color, l.thickness, l.style, StrokeClip(l.thickness + 2));
          run.clear();
        };
        for (const auto& q : l.points) {
          if (std::isfinite(q[0]) && std::isfinite(q[1])) {
            run.push_back(ToPixel(q[0], q[1]));
          } else {
            flush();
          }
        }
        flush();
        break;
      }
      case kMarker: {
        const MarkerLayer& m = p_.markers_[i];
        for (const auto& q : m.points) {
          const MarkerSpot spot = PlaceMarker(m, q);
          if (!spot.drawn) continue;
          DrawMarker(roi, spot.at, m, m.size);
          if (spot.clamped) {
            const cv::Point2d from = spot.at + spot.dir * (m.size / 2 + 1);
            DrawArrow(roi, from, spot.at + spot.dir * (m.size / 2 + st_.edge_arrow), m.color,
                      std::max(1.0, 1.5 * st_.s), StrokeClip(2));
          }
        }
        break;
      }
      case kArrow: {
        const ArrowLayer& a = p_.arrows_[i];
        for (size_t j = 0; j < a.from.size(); ++j) {
          const auto& f = a.from[j];
          const auto& t = a.to[j];
          if (!std::isfinite(f[0]) || !std::isfinite(f[1]) || !std::isfinite(t[0]) ||
              !std::isfinite(t[1])) {
            continue;
          }
          DrawArrow(roi, ToPixel(f[0], f[1]), ToPixel(t[0], t[1]), a.color, a.thickness,
                    StrokeClip(a.thickness + 2));
        }
        break;
      }
      case kText:  // placed in PlaceTexts, drawn with the other texts
        break;
    }
  }
}

// The frame and the tick marks; their labels are texts.
void Plot::Impl::DrawAxes(cv::Mat& img) const {
  const int x0 = data_.x - 1, x1 = data_.x + data_.width;   // frame columns
  const int y0 = data_.y - 1, y1 = data_.y + data_.height;  // frame rows
  cv::rectangle(img, cv::Point(x0, y0), cv::Point(x1, y1), kBlack, 1);
  for (double v : ticks_.x) {
    const int c = XTickColumn(v);
    cv::line(img, cv::Point(c, y1), cv::Point(c, y1 + st_.tick_len), kBlack, 1);
  }
  for (double v : ticks_.y) {
    const int r = YTickRow(v);
    cv::line(img, cv::Point(x0, r), cv::Point(x0 - st_.tick_len, r), kBlack, 1);
  }
}

void Plot::Impl::DrawColorbar(cv::Mat& img) const {
  if (!bar_) return;
  const cv::Rect& r = bar_rect_;
  for (int y = 0; y < r.height; ++y) {
    const double t = 1 - (y + 0.5) / r.height;
    const Rgb c = MapColor(*bar_, bar_->vmin + t * (bar_->vmax - bar_->vmin));
    img(cv::Rect(r.x, r.y + y, r.width, 1)).setTo(Bgr(c));
  }
  const int x1 = r.x + r.width, y0 = r.y - 1, y1 = r.y + r.height;
  cv::rectangle(img, cv::Point(r.x - 1, y0), cv::Point(x1, y1), kBlack, 1);
  for (double v : ticks_.c) {
    const int y = BarTickRow(v);
    cv::line(img, cv::Point(x1, y), cv::Point(x1 + st_.tick_len, y), kBlack, 1);
  }
}

void Plot::Impl::DrawLegend(cv::Mat& img) const {
  const cv::Rect& box = areas_.legend;
  img(box & cv::Rect(0, 0, img.cols, img.rows)).setTo(kWhite);
  cv::rectangle(img, box, cv::Scalar(120, 120, 120), 1);
  const cv::Rect2d clip(0, 0, img.cols, img.rows);
  const int th = st_.text_thickness;
  const int sw = st_.legend_sample;
  const int column_w = sw + 2 * st_.gap + legend_text_w_ + st_.legend_col_gap;
  for (size_t k = 0; k < legend_.size(); ++k) {
    const LegendEntry& e = legend_[k];
    const int column = static_cast<int>(k) / areas_.legend_rows;
    const int row = static_cast<int>(k) % areas_.legend_rows;
    const int sx = box.x + st_.legend_pad + column * column_w;
    const double yc = box.y + st_.legend_pad / 2.0 + (row + 0.5) * st_.legend_row;
    const cv::Rect patch(sx, static_cast<int>(std::lround(yc - 0.3 * st_.legend_row)), sw,
                         static_cast<int>(std::lround(0.6 * st_.legend_row)));
    switch (e.swatch) {
      case Swatch::kLine: {
        const PolylineLayer& l = p_.lines_[e.index];
        const std::vector<cv::Point2d> sample = {{sx + 1.0, yc}, {sx + sw - 1.0, yc}};
        StrokePath(img, sample, l.color, l.thickness, l.style, clip,
                   IsLight(l.color) ? &kHalo : nullptr);
        break;
      }
      case Swatch::kMarker: {
        const MarkerLayer& m = p_.markers_[e.index];
        DrawMarker(img, {sx + sw / 2.0, yc}, m, std::min(m.size, 0.8 * st_.legend_row));
        break;
      }
      case Swatch::kArrow: {
        const ArrowLayer& a = p_.arrows_[e.index];
        if (IsLight(a.color)) {
          DrawArrow(img, {sx + 0.0, yc}, {sx + sw + 0.0, yc}, kHalo, a.thickness + 2, clip);
        }
        DrawArrow(img, {sx + 1.0, yc}, {sx + sw - 1.0, yc}, a.color, a.thickness, clip);
        break;
      }
      case Swatch::kHatch: {
        img(patch).setTo(kWhite);
        BlendMask(img, HatchPattern(patch.size(), st_.hatch_spacing, th), patch.x, patch.y,
                  cv::Scalar(25, 25, 25), 0.85);
        cv::rectangle(img, patch, cv::Scalar(60, 60, 60), 1);
        break;
      }
      case Swatch::kMasked: {
        img(patch).setTo(Bgr(p_.heatmaps_[e.index].masked_color));
        cv::rectangle(img, patch, cv::Scalar(60, 60, 60), 1);
        break;
      }
      case Swatch::kCategory: {
        img(patch).setTo(Bgr(p_.heatmaps_[e.index].categories[e.category].second));
        cv::rectangle(img, patch, cv::Scalar(60, 60, 60), 1);
        break;
      }
    }
    DrawTextIn(
        img, e.label,
        TextRect(e.label, cv::Point2d(sx + sw + 2 * st_.gap, yc), 0, 0.5, st_.legend_font, th),
        st_.legend_font, kBlack, th);
  }
}

cv::Mat Plot::Impl::Render() const {
  cv::Mat img(out_.height, out_.width, CV_8UC3, kWhite);
  DrawLayers(img);
  DrawColorbar(img);
  DrawAxes(img);
  for (const DrawnText& t : texts_) {
    const cv::Rect box(t.placed.box.x, t.placed.box.y, t.placed.box.width, t.placed.box.height);
    if (t.vertical) {
      DrawTextVerticalIn(img, t.placed.text, box, t.scale, t.color, st_.text_thickness);
    } else {
      DrawTextIn(img, t.placed.text, box, t.scale, t.color, st_.text_thickness);
    }
  }
  if (!legend_.empty()) DrawLegend(img);
  return img;
}

// The entries plot.cc loads (Plot is a friend of PlotRenderer).
struct PlotRenderer {
  static PlotLayout Layout(const Plot& plot) { return Plot::Impl(plot).Result(); }
  static std::vector<uint8_t> Png(const Plot& plot, PlotLayout* layout) {
    const Plot::Impl impl(plot);
    if (layout) *layout = impl.Result();
    const cv::Mat img = impl.Render();
    return imaging::EncodePng(img.data, img.cols, img.rows, 3, img.step, /*bgr=*/true);
  }
};

}  // namespace vergence::report

extern "C" vergence::report::PlotLayout vergence_plot_layout(const vergence::report::Plot& plot) {
  return vergence::report::PlotRenderer::Layout(plot);
}

extern "C" std::vector<uint8_t> vergence_plot_png(const vergence::report::Plot& plot,
                                                  vergence::report::PlotLayout* layout) {
  return vergence::report::PlotRenderer::Png(plot, layout);
}

extern "C" std::vector<uint8_t> vergence_compose_pngs(const std::vector<std::vector<uint8_t>>& pngs,
                                                      bool side_by_side) {
  std::vector<vergence::imaging::Image> panels;
  for (const std::vector<uint8_t>& p : pngs) {
    panels.push_back(vergence::imaging::DecodePng(p, 3, "figure panel"));
  }
  return vergence::imaging::EncodePng(vergence::imaging::Compose(panels, side_by_side));
}
