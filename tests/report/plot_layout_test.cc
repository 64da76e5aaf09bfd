// Every figure kind rendered for awkward extents (very wide, very tall, cameras far outside
// the plotted range), checked from its layout record: texts inside the canvas and clear of
// each other, the legend clear of the data area and of every text, marker names and edge
// markers inside the data area, and no empty bands around equal-aspect canvases.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "testing/rigs.h"
#include "vergence/imaging/image_file.h"
#include "vergence/report/map_output.h"
#include "vergence/report/plot.h"
#include "vergence/report/servo_figure.h"
#include "vergence/stability/map.h"

namespace vergence::report {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
// Largest empty band allowed between the drawn content and an equal-aspect canvas's edge.
constexpr int kMaxBandPx = 30;

std::string Str(const PixelRect& r) {
  return "[" + std::to_string(r.x) + "," + std::to_string(r.y) + " " + std::to_string(r.width) +
         "x" + std::to_string(r.height) + "]";
}

bool IsDataText(TextRole role) {
  return role == TextRole::kMarkerName || role == TextRole::kAnnotation;
}

PixelRect Union(const PixelRect& a, const PixelRect& b) {
  if (a.Empty()) return b;
  if (b.Empty()) return a;
  const int x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
  const int x1 = std::max(a.x + a.width, b.x + b.width);
  const int y1 = std::max(a.y + a.height, b.y + b.height);
  return {x0, y0, x1 - x0, y1 - y0};
}

// The checks every figure must pass; `equal_aspect`: the canvas is cut to its content.
void ExpectTidy(const Plot& plot, bool equal_aspect, const std::string& what) {
  SCOPED_TRACE(what);
  PlotLayout l;
  const std::vector<uint8_t> png = plot.RenderPng(&l);
  const imaging::Image img = imaging::DecodePng(png, 3);
  EXPECT_EQ(img.width, l.width);
  EXPECT_EQ(img.height, l.height);
  const PixelRect canvas{0, 0, l.width, l.height};
  EXPECT_TRUE(canvas.Contains(l.data)) << Str(l.data);
  ASSERT_FALSE(l.texts.empty());
  PixelRect content = Union(Union(l.data, l.colorbar), l.legend);
  for (const PlacedText& t : l.texts) {
    content = Union(content, t.box);
    EXPECT_TRUE(canvas.Contains(t.box)) << "'" << t.text << "' " << Str(t.box) << " leaves the "
                                        << l.width << "x" << l.height << " canvas";
    EXPECT_FALSE(t.box.Overlaps(l.legend)) << "'" << t.text << "' covers the legend";
    EXPECT_FALSE(t.box.Overlaps(l.colorbar)) << "'" << t.text << "' covers the colour bar";
    if (IsDataText(t.role)) {
      EXPECT_TRUE(l.data.Contains(t.box)) << "'" << t.text << "' leaves the data area";
    } else {
      EXPECT_FALSE(t.box.Overlaps(l.data)) << "'" << t.text << "' covers the data area";
    }
  }
  for (size_t i = 0; i < l.texts.size(); ++i) {
    for (size_t j = i + 1; j < l.texts.size(); ++j) {
      EXPECT_FALSE(l.texts[i].box.Overlaps(l.texts[j].box))
          << "'" << l.texts[i].text << "' " << Str(l.texts[i].box) << " and '" << l.texts[j].text
          << "' " << Str(l.texts[j].box) << " overlap";
    }
  }
  if (!l.legend.Empty()) {
    EXPECT_TRUE(canvas.Contains(l.legend)) << Str(l.legend);
    EXPECT_FALSE(l.legend.Overlaps(l.data)) << "legend " << Str(l.legend) << " on the data";
    EXPECT_FALSE(l.legend.Overlaps(l.colorbar));
  }
  EXPECT_FALSE(l.colorbar.Overlaps(l.data));
  for (const PixelRect& m : l.edge_markers) EXPECT_TRUE(l.data.Contains(m)) << Str(m);
  if (equal_aspect) {
    // No empty bands: the canvas ends a margin beyond what is drawn.
    EXPECT_LE(content.x, kMaxBandPx);
    EXPECT_LE(content.y, kMaxBandPx);
    EXPECT_GE(content.x + content.width, l.width - kMaxBandPx) << Str(content);
    EXPECT_GE(content.y + content.height, l.height - kMaxBandPx) << Str(content);
    const double aspect = static_cast<double>(l.data.width) / l.data.height;
    EXPECT_LE(std::max(aspect, 1 / aspect), kMaxAspect + 0.05);
  }
}

struct Extent {
  const char* name;
  GridAxis h, v;
};

// Wide and tall strips (100:1) and a square, in metres.
std::vector<Extent> Extents(double cx, double cz) {
  return {{"wide", {cx - 5, cx + 5, 41}, {cz, cz + 0.1, 5}},
          {"tall", {cx - 0.05, cx + 0.05, 5}, {cz, cz + 10, 41}},
          {"square", {cx - 1, cx + 1, 21}, {cz, cz + 2, 21}}};
}

stability::StabilityMap PlanarMap(const GridAxis& x, const GridAxis& z) {
  stability::MapProblem p;
  p.planar_problem.truth = {2.0, 15 * kDeg, -15 * kDeg};
  p.planar_problem.estimate = {2.0, 0, 0};
  p.x = x;
  p.z = z;
  stability::MapOptions o;
  o.eigenvalues = true;
  o.threads = 1;
  return stability::ComputeMap(p, o);
}

// A rig problem on a grid whose extent is 1/100 of the cameras' distance from it.
stability::MapProblem RigProblem(const GridAxis& x, const GridAxis& z) {
  stability::MapProblem p;
  p.planar = false;
  p.truth = p.estimate = testing::PaperLikeRig();
  p.x = x;
  p.z = z;
  return p;
}

stability::StabilityMap RigMap(const stability::MapProblem& p) {
  stability::MapOptions o;
  o.eigenvalues = true;
  o.threads = 1;
  return stability::ComputeMap(p, o);
}

TEST(PlotLayout, PlanarStabilityMaps) {
  for (const Extent& e : Extents(0, 0.05)) {
    const MapFigureOptions fig =
        PlanarFigure(2.0, 15 * kDeg, e.h, e.v, std::string("planar map, ") + e.name);
    ExpectTidy(MapPlot(PlanarMap(e.h, e.v), fig), true, e.name);
  }
}

// The cameras are 100 times the plotted range away: they are drawn at the edge, with their
// names inside, and the map keeps the figure.
TEST(PlotLayout, RigPlaneMapsWithCamerasFarOutside) {
  const double r = 0.009;  // the cameras are 0.9 m from the grid
  const std::vector<Extent> extents = {
      {"wide", {-r / 2, r / 2, 41}, {0.9, 0.9 + r / 100, 3}},
      {"tall", {-r / 200, r / 200, 3}, {0.9, 0.9 + r, 41}},
      {"square", {-r / 2, r / 2, 21}, {0.9, 0.9 + r, 21}},
  };
  for (const Extent& e : extents) {
    const stability::MapProblem p = RigProblem(e.h, e.v);
    MapFigureOptions fig;
    fig.title = std::string("rig map, cameras far outside, ") + e.name;
    fig.cameras = FigureCameras(p.truth, 0, 2);
    const Plot plot = MapPlot(RigMap(p), fig);
    ExpectTidy(plot, true, e.name);
    const PlotLayout l = plot.Layout();
    EXPECT_EQ(l.edge_markers.size(), 2u) << e.name;
    int names = 0;
    for (const PlacedText& t : l.texts) names += t.role == TextRole::kMarkerName;
    EXPECT_EQ(names, 2) << e.name;
    // The grid, not the cameras, sets the data range: a 100:1 grid stays a strip.
    const double aspect = static_cast<double>(l.data.width) / l.data.height;
    // (Stretched to at most kMaxAspect, less where the rotated labels need the height.)
    if (std::string(e.name) == "wide") {
      EXPECT_GE(aspect, 3);
    }
    if (std::string(e.name) == "tall") {
      EXPECT_LE(aspect, 1 / 3.0);
    }
  }
}

TEST(PlotLayout, ProbabilityMapsWithColourBar) {
  const double r = 0.009;
  for (const Extent& e : std::vector<Extent>{{"wide", {-r, r, 41}, {0.9, 0.9 + r / 50, 3}},
                                             {"tall", {-r / 100, r / 100, 3}, {0.9, 0.9 + r, 41}},
                                             {"square", {-0.3, 0.3, 31}, {0.6, 1.2, 31}}}) {
    const stability::MapProblem p = RigProblem(e.h, e.v);
    const stability::StabilityMap map = RigMap(p);
    MapFigureOptions fig;
    fig.title = std::string("P(stable), sampled k = 15, T = 0.063 s, d = 1, ") + e.name;
    fig.field.values.resize(map.Points());
    fig.field.hatch.resize(map.Points());
    for (int64_t i = 0; i < map.Points(); ++i) {
      fig.field.values[i] = 0.5 + 0.5 * std::sin(0.1 * static_cast<double>(i));
      fig.field.hatch[i] = fig.field.values[i] < 0.5;
    }
    fig.field.label = "P(stable), sampled";
    fig.field.hatch_label = "P(stable) < 0.5";
    fig.field.vmin = 0;
    fig.field.vmax = 1;
    fig.cameras = FigureCameras(p.truth, 0, 2);
    const Plot plot = MapPlot(map, fig);
    ExpectTidy(plot, true, e.name);
    EXPECT_FALSE(plot.Layout().colorbar.Empty());
  }
}

TEST(PlotLayout, ValidationMaps) {
  for (const Extent& e : Extents(0, 0.05)) {
    const stability::StabilityMap map = PlanarMap(e.h, e.v);
    sim::ValidationResult res;
    for (int64_t i = 0; i < map.Points(); i += 7) {
      sim::ValidationPoint vp;
      vp.index = i;
      map.Position(i, &vp.r.x(), &vp.r.y(), &vp.r.z());
      vp.continuous_stable = map.stable[i];
      vp.observed = i % 3 ? sim::Observed::kConverged : sim::Observed::kDiverged;
      vp.near_continuous = i % 5 == 0;
      res.points.push_back(vp);
    }
    MapFigureOptions fig = PlanarFigure(2.0, 15 * kDeg, e.h, e.v, "Inward 15 deg");
    ExpectTidy(ValidationPlot(map, fig, res, false), true, e.name);
  }
}

TEST(PlotLayout, MarginFigures) {
  for (const Extent& e : Extents(0, 0.25)) {
    std::vector<double> crit;
    for (int j = 0; j < e.v.n; ++j) {
      for (int i = 0; i < e.h.n; ++i) crit.push_back(40.0 * (i + j) / (e.h.n + e.v.n));
    }
    ExpectTidy(MarginPlot(crit, e.h, e.v, 2.0, {5, 10, 20}, "Critical inward rotation"), true,
               e.name);
  }
}

// Servo runs whose path is very wide (1 m along x, 0.1 mm along z) or very tall.
sim::ServoSummary DecayingRun(const Eigen::Vector3d& span) {
  sim::ServoSummary s;
  s.goal = Eigen::Vector3d(0.1, 0, 0.9);
  for (int k = 0; k <= 200; ++k) {
    sim::ServoSample p;
    p.t = 0.02 * k;
    const double f = std::exp(-0.03 * k);
    p.r = s.goal + f * span;
    p.set_point = s.goal;
    p.y = Eigen::Vector4d(0.01 * f, -0.02 * f, 0.03 * f, 0.001 * f);
    s.trajectory.push_back(p);
  }
  return s;
}

TEST(PlotLayout, ServoFigures) {
  for (const auto& [name, span] : {std::pair("wide", Eigen::Vector3d(1.0, 0, 1e-4)),
                                   std::pair("tall", Eigen::Vector3d(1e-4, 0, 1.0)),
                                   std::pair("far", Eigen::Vector3d(100.0, 50.0, -80.0))}) {
    const sim::ServoSummary a = DecayingRun(span), b = DecayingRun(-0.5 * span);
    const std::vector<ServoTrace> traces = {{"gain 1.0, a long legend label", &a, {214, 39, 40}},
                                            {"gain 0.5", &b, {31, 119, 180}}};
    ServoFigureOptions o;
    o.title = std::string("Servo run, ") + name;
    const std::vector<Plot> plots = ServoFigurePlots(traces, o);
    ASSERT_EQ(plots.size(), 3u);
    ExpectTidy(plots[0], true, std::string(name) + " top view");
    ExpectTidy(plots[1], true, std::string(name) + " side view");
    ExpectTidy(plots[2], false, std::string(name) + " distance over time");
    for (const Plot& p : ImageTrackPlots(traces, {800, 800}, o.title)) {
      ExpectTidy(p, true, std::string(name) + " image track");
    }
  }
}

// Text layers near (and beyond) the edges stay whole inside the data area.
// Categories in a heat map: each cell in its category's colour, a legend entry per category
// and no colour bar.
TEST(PlotLayout, CategoricalHeatmapsHaveALegendNotAColourBar) {
  PlotOptions po;
  po.title = "three labels";
  po.equal_aspect = false;
  Plot plot(-0.5, 2.5, -0.5, 0.5, po);
  HeatmapLayer h = HeatmapLayer::Over({0, 2, 3}, {0, 0, 1});
  h.value = {2, 0, 1};
  h.categories = {{"undecided", {242, 211, 107}},
                  {"proved_stable", {33, 102, 172}},
                  {"proved_unstable", {178, 24, 43}}};
  plot.Add(h);
  ExpectTidy(plot, false, "categories");
  PlotLayout l;
  const imaging::Image img = imaging::DecodePng(plot.RenderPng(&l), 3);
  EXPECT_TRUE(l.colorbar.Empty());
  EXPECT_FALSE(l.legend.Empty());
  for (int i = 0; i < 3; ++i) {
    const int x = l.data.x + l.data.width * (2 * i + 1) / 6, y = l.data.y + l.data.height / 2;
    const uint8_t* px = img.Row(y) + 3 * x;
    const Rgb want = h.categories[static_cast<size_t>(h.value[i])].second;
    EXPECT_EQ(px[0], want.r) << "cell " << i;
    EXPECT_EQ(px[1], want.g) << "cell " << i;
    EXPECT_EQ(px[2], want.b) << "cell " << i;
  }
}

// A certified map's figure: the three labels in the legend, no −1..+1 colour bar.
TEST(PlotLayout, CertifiedMapsShowTheirLabels) {
  const stability::MapProblem p = RigProblem({-0.3, 0.3, 31}, {0.6, 1.2, 31});
  const stability::StabilityMap map = RigMap(p);
  stability::CertifiedMap c;
  c.label.resize(map.Points());
  for (int64_t i = 0; i < map.Points(); ++i) c.label[i] = static_cast<uint8_t>(i % 4);
  MapFigureOptions fig;
  fig.title = "certified";
  fig.field = CertifiedField(c);
  ASSERT_EQ(fig.field.categories.size(), 3u);
  EXPECT_EQ(fig.field.categories[0].first, "undecided");
  EXPECT_EQ(fig.field.categories[1].first, "proved_stable");
  EXPECT_EQ(fig.field.categories[2].first, "proved_unstable");
  const Plot plot = MapPlot(map, fig);
  ExpectTidy(plot, true, "certified");
  EXPECT_TRUE(plot.Layout().colorbar.Empty());
  EXPECT_FALSE(plot.Layout().legend.Empty());
}

// A categorical x axis: one tick per category, labelled with its name, in order.
TEST(PlotLayout, CategoricalAxisNamesItsTicks) {
  PlotOptions po;
  po.title = "predicted sigma per parameter";
  po.equal_aspect = false;
  po.width = 1280;
  po.height = 420;
  po.x_label = "parameter";
  for (const char* cam : {"left", "right"}) {
    for (const char* q : {"rx", "ry", "rz", "cx", "cy", "cz", "fx", "fy", "u0", "v0"}) {
      po.x_categories.push_back(std::string(cam) + "." + q);
    }
  }
  const int n = static_cast<int>(po.x_categories.size());
  Plot plot(0.5, n + 0.5, 0, 1, po);
  MarkerLayer m;
  for (int k = 1; k <= n; ++k) m.points.push_back({k + 0.0, 0.5});
  plot.Add(m);
  ExpectTidy(plot, false, "categorical axis");
  std::vector<std::string> ticks;
  for (const PlacedText& t : plot.Layout().texts) {
    if (t.role == TextRole::kXTick) ticks.push_back(t.text);
  }
  EXPECT_EQ(ticks, po.x_categories);
}

TEST(PlotLayout, TextLayersAreShiftedInside) {
  PlotOptions o;
  o.title = "annotations";
  Plot plot(0, 10, 0, 0.1, o);
  for (const std::array<double, 2>& at :
       std::vector<std::array<double, 2>>{{9.99, 0.05}, {0, 0.0999}, {5, 0}, {10, 0.1}, {0, 0}}) {
    TextLayer t;
    t.at = at;
    t.text = "a long annotation near an edge";
    plot.Add(t);
  }
  ExpectTidy(plot, true, "annotations");
  int drawn = 0;
  for (const PlacedText& t : plot.Layout().texts) drawn += t.role == TextRole::kAnnotation;
  EXPECT_EQ(drawn, 5);
}

}  // namespace
}  // namespace vergence::report
