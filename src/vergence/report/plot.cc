#include "vergence/report/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <utility>

#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/extension.h"

namespace vergence::report {
namespace {

// ---------------------------------------------------------------------------------------------
// Colour maps

// matplotlib's viridis sampled at every 8th of its 256 entries: {t, r, g, b}, r/g/b in [0, 1].
// Linear interpolation between these stays within 2/255 of the full table.
constexpr double kViridis[][4] = {
    {0.000000, 0.267004, 0.004874, 0.329415}, {0.031373, 0.277018, 0.050344, 0.375715},
    {0.062745, 0.282327, 0.094955, 0.417331}, {0.094118, 0.282884, 0.135920, 0.453427},
    {0.125490, 0.278826, 0.175490, 0.483397}, {0.156863, 0.270595, 0.214069, 0.507052},
    {0.188235, 0.258965, 0.251537, 0.524736}, {0.219608, 0.244972, 0.287675, 0.537260},
    {0.250980, 0.229739, 0.322361, 0.545706}, {0.282353, 0.214298, 0.355619, 0.551184},
    {0.313725, 0.199430, 0.387607, 0.554642}, {0.345098, 0.185556, 0.418570, 0.556753},
    {0.376471, 0.172719, 0.448791, 0.557885}, {0.407843, 0.160665, 0.478540, 0.558115},
    {0.439216, 0.149039, 0.508051, 0.557250}, {0.470588, 0.137770, 0.537492, 0.554906},
    {0.501961, 0.127568, 0.566949, 0.550556}, {0.533333, 0.120565, 0.596422, 0.543611},
    {0.564706, 0.120638, 0.625828, 0.533488}, {0.596078, 0.132268, 0.655014, 0.519661},
    {0.627451, 0.157851, 0.683765, 0.501686}, {0.658824, 0.196571, 0.711827, 0.479221},
    {0.690196, 0.246070, 0.738910, 0.452024}, {0.721569, 0.304148, 0.764704, 0.419943},
    {0.752941, 0.369214, 0.788888, 0.382914}, {0.784314, 0.440137, 0.811138, 0.340967},
    {0.815686, 0.515992, 0.831158, 0.294279}, {0.847059, 0.595839, 0.848717, 0.243329},
    {0.878431, 0.678489, 0.863742, 0.189503}, {0.909804, 0.762373, 0.876424, 0.137064},
    {0.941176, 0.845561, 0.887322, 0.099702}, {0.972549, 0.926106, 0.897330, 0.104071},
    {1.000000, 0.993248, 0.906157, 0.143936},
};

// ColorBrewer RdBu (11 classes), reversed so that 0 is blue, with pure white in the middle.
constexpr double kDiverging[][4] = {
    {0.0, 5 / 255.0, 48 / 255.0, 97 / 255.0},     {0.1, 33 / 255.0, 102 / 255.0, 172 / 255.0},
    {0.2, 67 / 255.0, 147 / 255.0, 195 / 255.0},  {0.3, 146 / 255.0, 197 / 255.0, 222 / 255.0},
    {0.4, 209 / 255.0, 229 / 255.0, 240 / 255.0}, {0.5, 1.0, 1.0, 1.0},
    {0.6, 253 / 255.0, 219 / 255.0, 199 / 255.0}, {0.7, 244 / 255.0, 165 / 255.0, 130 / 255.0},
    {0.8, 214 / 255.0, 96 / 255.0, 77 / 255.0},   {0.9, 178 / 255.0, 24 / 255.0, 43 / 255.0},
    {1.0, 103 / 255.0, 0.0, 31 / 255.0},
};

// Piecewise-linear lookup in an anchor table sorted by t; t is clamped to [0, 1] (NaN -> 0).
template <size_t N>
Rgb Interpolate(const double (&table)[N][4], double t) {
  if (!(t > 0)) t = 0;
  if (t > 1) t = 1;
  size_t k = 1;
  while (k + 1 < N && table[k][0] < t) ++k;
  const double* a = table[k - 1];
  const double* b = table[k];
  const double f = (t - a[0]) / (b[0] - a[0]);
  auto mix = [&](int c) {
    return static_cast<uint8_t>(std::lround(std::clamp(a[c] + (b[c] - a[c]) * f, 0.0, 1.0) * 255));
  };
  return {mix(1), mix(2), mix(3)};
}

void RequireFiniteRange(double lo, double hi, const std::string& what) {
  Require(std::isfinite(lo) && std::isfinite(hi) && lo < hi,
          what + " must be finite with min < max (got " + std::to_string(lo) + " .. " +
              std::to_string(hi) + ")");
}

}  // namespace

namespace detail {

std::vector<double> TicksWithStep(double lo, double hi, double raw) {
  if (!std::isnormal(raw) || !std::isnormal(hi - lo)) return {lo, hi};  // degenerate range
  static constexpr int kMantissa[] = {1, 2, 5};
  int e = static_cast<int>(std::floor(std::log10(raw)));
  const double f = raw / std::pow(10.0, e);
  int m = f < std::sqrt(2.0) ? 0 : f < std::sqrt(10.0) ? 1 : f < std::sqrt(50.0) ? 2 : 3;
  if (m == 3) {
    m = 0;
    ++e;
  }
  for (;;) {
    // Values are (k * mantissa) scaled by 10^e in one operation, so that 0.1 steps give 0.3,
    // not 0.30000000000000004.
    const double p = std::pow(10.0, std::abs(e));
    auto value = [&](long long k) {
      const double n = static_cast<double>(k * kMantissa[m]);
      return e >= 0 ? n * p : n / p;
    };
    const double step = value(1);
    const double eps = 1e-9 * step;
    const long long k0 = static_cast<long long>(std::ceil((lo - eps) / step));
    const long long k1 = static_cast<long long>(std::floor((hi + eps) / step));
    if (k1 - k0 >= 1) {
      std::vector<double> ticks;
      for (long long k = k0; k <= k1; ++k) ticks.push_back(value(k));
      return ticks;
    }
    if (--m < 0) {
      m = 2;
      --e;
    }
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Colour maps and ticks

Rgb Viridis(double t) { return Interpolate(kViridis, t); }
Rgb Diverging(double t) { return Interpolate(kDiverging, t); }

std::vector<double> NiceTicks(double lo, double hi, int target) {
  Require(std::isfinite(lo) && std::isfinite(hi), "tick range must be finite");
  if (lo > hi) std::swap(lo, hi);
  if (lo == hi) return {lo};
  Require(std::isfinite(hi - lo), "tick range is too large");
  return detail::TicksWithStep(lo, hi, (hi - lo) / std::max(target, 2));
}

// ---------------------------------------------------------------------------------------------
// Plot

Plot::Plot(double x_min, double x_max, double y_min, double y_max, PlotOptions options)
    : x_min_(x_min), x_max_(x_max), y_min_(y_min), y_max_(y_max), options_(std::move(options)) {
  RequireFiniteRange(x_min, x_max, "plot x range");
  RequireFiniteRange(y_min, y_max, "plot y range");
  Require(options_.width >= 64 && options_.height >= 64 && options_.width <= 16384 &&
              options_.height <= 16384,
          "plot size must be between 64 and 16384 pixels (got " + std::to_string(options_.width) +
              "x" + std::to_string(options_.height) + ")");
}

void Plot::Add(HeatmapLayer layer) {
  Require(layer.nx > 0 && layer.ny > 0, "heatmap: nx and ny must be > 0");
  const size_t n = static_cast<size_t>(layer.nx) * static_cast<size_t>(layer.ny);
  Require(layer.value.size() == n, "heatmap: value must have nx*ny = " + std::to_string(n) +
                                       " entries (got " + std::to_string(layer.value.size()) + ")");
  Require(layer.mask.empty() || layer.mask.size() == n, "heatmap: mask must be empty or nx*ny");
  Require(layer.hatch.empty() || layer.hatch.size() == n, "heatmap: hatch must be empty or nx*ny");
  RequireFiniteRange(layer.vmin, layer.vmax, "heatmap: value range vmin..vmax");
  Require(std::isfinite(layer.x0) && std::isfinite(layer.x1) && std::isfinite(layer.y0) &&
              std::isfinite(layer.y1),
          "heatmap: cell centres must be finite");
  Require(layer.nx == 1 || layer.x0 != layer.x1, "heatmap: x0 == x1 with nx > 1");
  Require(layer.ny == 1 || layer.y0 != layer.y1, "heatmap: y0 == y1 with ny > 1");
  order_.push_back(kHeatmap);
  order_index_.push_back(static_cast<int>(heatmaps_.size()));
  heatmaps_.push_back(std::move(layer));
}

void Plot::Add(PolylineLayer layer) {
  Require(std::isfinite(layer.thickness) && layer.thickness > 0, "polyline: thickness must be > 0");
  order_.push_back(kPolyline);
  order_index_.push_back(static_cast<int>(lines_.size()));
  lines_.push_back(std::move(layer));
}

void Plot::Add(MarkerLayer layer) {
  Require(std::isfinite(layer.size) && layer.size > 0, "markers: size must be > 0");
  order_.push_back(kMarker);
  order_index_.push_back(static_cast<int>(markers_.size()));
  markers_.push_back(std::move(layer));
}

void Plot::Add(ArrowLayer layer) {
  Require(layer.from.size() == layer.to.size(), "arrows: 'from' and 'to' differ in length");
  Require(std::isfinite(layer.thickness) && layer.thickness > 0, "arrows: thickness must be > 0");
  order_.push_back(kArrow);
  order_index_.push_back(static_cast<int>(arrows_.size()));
  arrows_.push_back(std::move(layer));
}

void Plot::Add(TextLayer layer) {
  Require(std::isfinite(layer.scale) && layer.scale > 0, "text: scale must be > 0");
  order_.push_back(kText);
  order_index_.push_back(static_cast<int>(texts_.size()));
  texts_.push_back(std::move(layer));
}

// ---------------------------------------------------------------------------------------------
// Drawing: the library render (report/plot_render.cc: OpenCV's drawing and libpng), resolved
// through the extension point on first use (plugins.h loads it), so that a command that writes no
// figure never loads OpenCV.

util::Extension& RenderExtension() {
  static util::Extension extension("render");
  return extension;
}

namespace {

template <class F>
F* Renderer(const char* symbol) {
  return RenderExtension().Function<F>(symbol);
}

}  // namespace

void LoadRenderer() { Renderer<PlotLayout(const Plot&)>("vergence_plot_layout"); }

PlotLayout Plot::Layout() const {
  static auto* const layout = Renderer<PlotLayout(const Plot&)>("vergence_plot_layout");
  return layout(*this);
}

std::vector<uint8_t> Plot::RenderPng(PlotLayout* layout) const {
  static auto* const render =
      Renderer<std::vector<uint8_t>(const Plot&, PlotLayout*)>("vergence_plot_png");
  return render(*this, layout);
}

void Plot::WritePng(const std::string& path) const { WriteFileAtomic(path, RenderPng()); }

std::vector<uint8_t> ComposePngs(const std::vector<std::vector<uint8_t>>& pngs, bool side_by_side) {
  static auto* const compose =
      Renderer<std::vector<uint8_t>(const std::vector<std::vector<uint8_t>>&, bool)>(
          "vergence_compose_pngs");
  return compose(pngs, side_by_side);
}

}  // namespace vergence::report
