#include "vergence/report/plot_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace vergence::report {

using nlohmann::json;

namespace {

json Num(double v) {
  if (!std::isfinite(v)) return json();
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return std::strtod(buf, nullptr);
}

json Colour(const Rgb& c) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

json Points(const std::vector<std::array<double, 2>>& pts) {
  json xs = json::array(), ys = json::array();
  for (const auto& p : pts) {
    xs.push_back(Num(p[0]));
    ys.push_back(Num(p[1]));
  }
  return {{"x", xs}, {"y", ys}};
}

const char* StyleName(LineStyle s) {
  return s == LineStyle::kDashed ? "dashed" : s == LineStyle::kDotted ? "dotted" : "solid";
}

json HeatmapJson(const HeatmapLayer& h, int64_t max_cells) {
  int s = 1;
  while (static_cast<int64_t>((h.nx + s - 1) / s) * ((h.ny + s - 1) / s) > max_cells) ++s;
  const int nx = (h.nx + s - 1) / s, ny = (h.ny + s - 1) / s;
  const double dx = h.nx > 1 ? (h.x1 - h.x0) / (h.nx - 1) : 0;
  const double dy = h.ny > 1 ? (h.y1 - h.y0) / (h.ny - 1) : 0;
  json value = json::array(), mask = json::array(), hatch = json::array();
  for (int j = 0; j < h.ny; j += s) {
    for (int i = 0; i < h.nx; i += s) {
      const size_t k = static_cast<size_t>(j) * h.nx + i;
      value.push_back(Num(h.value[k]));
      if (!h.mask.empty()) mask.push_back(h.mask[k] ? 1 : 0);
      if (!h.hatch.empty()) hatch.push_back(h.hatch[k] ? 1 : 0);
    }
  }
  json out = {
      {"kind", "heatmap"},
      {"nx", nx},
      {"ny", ny},
      {"x0", Num(h.x0)},
      {"x1", Num(h.x0 + (nx - 1) * s * dx)},
      {"y0", Num(h.y0)},
      {"y1", Num(h.y0 + (ny - 1) * s * dy)},
      {"stride", s},
      {"full_nx", h.nx},
      {"full_ny", h.ny},
      {"value", value},
      {"vmin", Num(h.vmin)},
      {"vmax", Num(h.vmax)},
      {"colormap", h.colormap == HeatmapLayer::Colormap::kViridis ? "viridis" : "diverging"},
      {"masked_color", Colour(h.masked_color)},
      {"colorbar_label", h.colorbar_label},
      {"hatch_label", h.hatch_label},
      {"masked_label", h.masked_label}};
  if (!h.mask.empty()) out["mask"] = mask;
  if (!h.hatch.empty()) out["hatch"] = hatch;
  if (!h.categories.empty()) {
    json cats = json::array();
    for (const auto& [name, c] : h.categories)
      cats.push_back({{"name", name}, {"color", Colour(c)}});
    out["categories"] = cats;
  }
  return out;
}

}  // namespace

// Plot's layers are private; this friend reads them (plot.h).
struct PlotJsonWriter {
  static json Write(const Plot& p, int64_t max_cells) {
    const PlotOptions& o = p.options_;
    json layers = json::array();
    for (size_t k = 0; k < p.order_.size(); ++k) {
      const int i = p.order_index_[k];
      switch (p.order_[k]) {
        case Plot::kHeatmap:
          layers.push_back(HeatmapJson(p.heatmaps_[i], max_cells));
          break;
        case Plot::kPolyline: {
          const PolylineLayer& l = p.lines_[i];
          json j = Points(l.points);
          j.update({{"kind", "polyline"},
                    {"color", Colour(l.color)},
                    {"thickness", l.thickness},
                    {"style", StyleName(l.style)},
                    {"label", l.label}});
          layers.push_back(j);
          break;
        }
        case Plot::kMarker: {
          const MarkerLayer& m = p.markers_[i];
          static const char* kShapes[] = {"circle", "square", "triangle", "cross"};
          json j = Points(m.points);
          j.update({{"kind", "marker"},
                    {"color", Colour(m.color)},
                    {"shape", kShapes[static_cast<int>(m.shape)]},
                    {"size", m.size},
                    {"filled", m.filled},
                    {"label", m.label},
                    {"names", m.names}});
          layers.push_back(j);
          break;
        }
        case Plot::kArrow: {
          const ArrowLayer& a = p.arrows_[i];
          json j = {{"kind", "arrow"},          {"from", Points(a.from)},   {"to", Points(a.to)},
                    {"color", Colour(a.color)}, {"thickness", a.thickness}, {"label", a.label}};
          layers.push_back(j);
          break;
        }
        case Plot::kText: {
          const TextLayer& t = p.texts_[i];
          layers.push_back({{"kind", "text"},
                            {"x", Num(t.at[0])},
                            {"y", Num(t.at[1])},
                            {"text", t.text},
                            {"color", Colour(t.color)}});
          break;
        }
      }
    }
    return {{"title", o.title},
            {"x_label", o.x_label},
            {"y_label", o.y_label},
            {"x_range", {Num(p.x_min_), Num(p.x_max_)}},
            {"y_range", {Num(p.y_min_), Num(p.y_max_)}},
            {"equal_aspect", o.equal_aspect},
            {"x_categories", o.x_categories},
            {"layers", layers}};
  }
};

json PlotJson(const Plot& plot, int64_t max_cells) {
  return PlotJsonWriter::Write(plot, std::max<int64_t>(1, max_cells));
}

json FigureJson(const std::vector<Plot>& panels, int64_t max_cells) {
  json p = json::array();
  for (const Plot& plot : panels) p.push_back(PlotJson(plot, max_cells));
  return {{"format", "vergence.figure/1"}, {"panels", p}};
}

}  // namespace vergence::report
