#include "vergence/report/servo_figure.h"

#include <algorithm>
#include <cmath>

#include "vergence/util/error.h"

namespace vergence::report {
namespace {

struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void Add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  void Pad(double min_span) {
    if (!(hi >= lo)) lo = hi = 0;
    const double span = std::max(hi - lo, min_span);
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.55 * span;
    hi = mid + 0.55 * span;
  }
};

// One path view: axes a, b of W (0 x, 1 y, 2 z), mm relative to the final set point.
Plot PathView(const std::vector<ServoTrace>& traces, int a, int b, const std::string& title,
              const ServoFigureOptions& o) {
  static const char* kAxis[] = {"x", "y", "z"};
  Range ra, rb;
  for (const ServoTrace& tr : traces) {
    const Eigen::Vector3d ref = tr.run->goal;
    for (const auto& p : tr.run->trajectory) {
      ra.Add(1000 * (p.r(a) - ref(a)));
      rb.Add(1000 * (p.r(b) - ref(b)));
      ra.Add(1000 * (p.set_point(a) - ref(a)));
      rb.Add(1000 * (p.set_point(b) - ref(b)));
    }
  }
  if (o.zoom_mm > 0) {
    ra = {-o.zoom_mm, o.zoom_mm};
    rb = {-o.zoom_mm, o.zoom_mm};
  }
  ra.Pad(1.0);
  rb.Pad(1.0);
  const double span = std::max(ra.hi - ra.lo, rb.hi - rb.lo);  // equal spans: square view
  const double ma = 0.5 * (ra.lo + ra.hi), mb = 0.5 * (rb.lo + rb.hi);
  PlotOptions po;
  po.title = title;
  po.x_label = std::string(kAxis[a]) + " - goal [mm]";
  po.y_label = std::string(kAxis[b]) + " - goal [mm]";
  po.width = 600;
  po.height = 560;
  Plot plot(ma - span / 2, ma + span / 2, mb - span / 2, mb + span / 2, po);
  bool set_point_drawn = false;
  for (const ServoTrace& tr : traces) {
    const Eigen::Vector3d ref = tr.run->goal;
    PolylineLayer sp, path;
    MarkerLayer dots;
    for (const auto& p : tr.run->trajectory) {
      sp.points.push_back({1000 * (p.set_point(a) - ref(a)), 1000 * (p.set_point(b) - ref(b))});
      path.points.push_back({1000 * (p.r(a) - ref(a)), 1000 * (p.r(b) - ref(b))});
    }
    dots.points = path.points;
    path.color = dots.color = tr.color;
    path.thickness = 1.5;
    path.label = tr.label;
    dots.size = 2.5;
    sp.color = {120, 120, 120};
    sp.style = LineStyle::kDashed;
    sp.thickness = 1.0;
    if (!set_point_drawn) sp.label = "set point";
    set_point_drawn = true;
    plot.Add(std::move(sp));
    plot.Add(std::move(path));
    if (o.dots) plot.Add(std::move(dots));
  }
  MarkerLayer goal;
  goal.points = {{0, 0}};
  goal.shape = MarkerLayer::Shape::kCross;
  goal.color = {214, 39, 40};
  goal.size = 9;
  goal.label = "goal (target corner A)";
  plot.Add(std::move(goal));
  return plot;
}

Plot ErrorView(const std::vector<ServoTrace>& traces, const ServoFigureOptions& o) {
  double tmax = 1e-3, dmax = 1e-6, dmin = INFINITY;
  for (const ServoTrace& tr : traces) {
    for (const auto& p : tr.run->trajectory) {
      const double d = 1000 * (p.r - p.set_point).norm();
      tmax = std::max(tmax, p.t);
      dmax = std::max(dmax, d);
      if (d > 0) dmin = std::min(dmin, d);
    }
  }
  PlotOptions po;
  po.title = o.log_error ? "Distance to the set point (log10 mm)" : "Distance to the set point";
  po.x_label = "t [s]";
  po.y_label = o.log_error ? "log10 distance [mm]" : "distance [mm]";
  po.equal_aspect = false;
  po.width = 1200;
  po.height = 380;
  const double lo = o.log_error ? std::floor(std::log10(std::max(dmin, 1e-6))) : 0.0;
  const double hi = o.log_error ? std::ceil(std::log10(dmax) + 1e-9) : dmax * 1.05;
  Plot plot(0, tmax, lo, std::max(hi, lo + 1e-6), po);
  for (const ServoTrace& tr : traces) {
    PolylineLayer line;
    for (const auto& p : tr.run->trajectory) {
      const double d = 1000 * (p.r - p.set_point).norm();
      line.points.push_back({p.t, o.log_error ? std::log10(std::max(d, 1e-6)) : d});
    }
    line.color = tr.color;
    line.label = tr.label;
    plot.Add(std::move(line));
  }
  return plot;
}

void CheckTraces(const std::vector<ServoTrace>& traces, const std::string& title) {
  Require(!traces.empty(), "servo figure '" + title + "': needs at least one run");
  for (const ServoTrace& tr : traces) {
    Require(tr.run && !tr.run->trajectory.empty(),
            "servo figure '" + title + "': run '" + tr.label + "' has no recorded trajectory");
  }
}

}  // namespace

Plot ValidationPlot(const stability::StabilityMap& map, MapFigureOptions fig,
                    const sim::ValidationResult& res, bool sampled_view) {
  const std::array<int, 2> axes = FigureAxes(map);
  if (sampled_view) {
    VERGENCE_CHECK(map.HasSampled(), "a sampled validation figure needs the sampled model");
    fig.field.values = map.max_root_modulus;
    fig.field.label = "root modulus";
    fig.field.vmin = 0;
    fig.field.vmax = 1.5;
    fig.field.hatch.resize(map.Points());
    for (int64_t i = 0; i < map.Points(); ++i) fig.field.hatch[i] = !map.disc_stable[i];
    fig.field.hatch_label = "unstable (sampled)";
  }
  MarkerLayer agree, disagree, near;
  agree.label = "simulation agrees";
  agree.color = {44, 160, 44};
  disagree.label = "simulation disagrees";
  disagree.color = {214, 39, 40};
  disagree.shape = MarkerLayer::Shape::kCross;
  disagree.size = 8;
  near.label = "within one cell of the boundary";
  near.color = {120, 120, 120};
  near.filled = false;
  for (const sim::ValidationPoint& p : res.points) {
    const std::array<double, 2> at = {p.r(axes[0]), p.r(axes[1])};
    const bool stable = sampled_view ? p.sampled_stable : p.continuous_stable;
    const bool is_near = sampled_view ? p.near_sampled : p.near_continuous;
    const bool ok = stable ? p.observed == sim::Observed::kConverged
                           : (p.observed == sim::Observed::kDiverged ||
                              p.observed == sim::Observed::kOscillating);
    (is_near ? near : ok ? agree : disagree).points.push_back(at);
  }
  for (MarkerLayer* m : {&agree, &disagree, &near}) {
    if (!m->points.empty()) fig.markers.push_back(*m);
  }
  fig.title +=
      sampled_view ? "; validated (sampled prediction)" : "; validated (continuous prediction)";
  return MapPlot(map, fig);
}

std::vector<uint8_t> RenderValidationPng(const stability::StabilityMap& map,
                                         const MapFigureOptions& fig,
                                         const sim::ValidationResult& res, bool sampled_view) {
  return ValidationPlot(map, fig, res, sampled_view).RenderPng();
}

std::vector<uint8_t> StackPngs(const std::vector<std::vector<uint8_t>>& pngs) {
  return ComposePngs(pngs, /*side_by_side=*/false);
}

std::vector<Plot> ServoFigurePlots(const std::vector<ServoTrace>& traces,
                                   const ServoFigureOptions& o) {
  CheckTraces(traces, o.title);
  static const char* kPlane[] = {"x", "y", "z"};
  auto name = [&](const std::array<int, 2>& v) {
    if (v == std::array<int, 2>{0, 1}) return std::string("top view");
    if (v == std::array<int, 2>{0, 2}) return std::string("side view");
    return std::string(kPlane[v[0]]) + "-" + kPlane[v[1]] + " view";
  };
  for (const auto& v : o.views) {
    VERGENCE_CHECK(v[0] >= 0 && v[0] < 3 && v[1] >= 0 && v[1] < 3 && v[0] != v[1],
                   "a servo figure view needs two different axes");
  }
  std::vector<Plot> plots;
  for (const auto& v : o.views)
    plots.push_back(PathView(traces, v[0], v[1], o.title + ": " + name(v), o));
  plots.push_back(ErrorView(traces, o));
  return plots;
}

std::vector<uint8_t> RenderServoFigure(const std::vector<ServoTrace>& traces,
                                       const ServoFigureOptions& o) {
  const std::vector<Plot> plots = ServoFigurePlots(traces, o);
  const std::vector<uint8_t> row =
      ComposePngs({plots[0].RenderPng(), plots[1].RenderPng()}, /*side_by_side=*/true);
  return StackPngs({row, plots[2].RenderPng()});
}

std::vector<Plot> ImageTrackPlots(const std::vector<ServoTrace>& traces,
                                  const std::array<double, 2>& focal_px, const std::string& title) {
  CheckTraces(traces, title);
  std::vector<Plot> plots;
  for (int cam = 0; cam < 2; ++cam) {
    Range ru, rv;
    for (const ServoTrace& tr : traces) {
      for (const auto& p : tr.run->trajectory) {
        ru.Add(focal_px[cam] * p.y(2 * cam));
        rv.Add(focal_px[cam] * p.y(2 * cam + 1));
      }
    }
    ru.Pad(2.0);
    rv.Pad(2.0);
    const double span = std::max(ru.hi - ru.lo, rv.hi - rv.lo);
    const double mu = 0.5 * (ru.lo + ru.hi), mv = 0.5 * (rv.lo + rv.hi);
    PlotOptions po;
    po.title = title + ": camera " + std::to_string(cam + 1);
    po.x_label = "u - u0 [px]";
    po.y_label = "v0 - v [px] (up)";
    po.width = 600;
    po.height = 560;
    // Image v grows downwards: plot -v so the picture is upright.
    Plot plot(mu - span / 2, mu + span / 2, -(mv + span / 2), -(mv - span / 2), po);
    for (const ServoTrace& tr : traces) {
      PolylineLayer track, chord;
      for (const auto& p : tr.run->trajectory) {
        track.points.push_back({focal_px[cam] * p.y(2 * cam), -focal_px[cam] * p.y(2 * cam + 1)});
      }
      std::array<double, 2> first{NAN, NAN}, last{NAN, NAN};
      for (const auto& q : track.points) {
        if (!std::isfinite(q[0])) continue;
        if (!std::isfinite(first[0])) first = q;
        last = q;
      }
      chord.points = {first, last};
      chord.style = LineStyle::kDashed;
      chord.color = {120, 120, 120};
      chord.thickness = 1.0;
      if (&tr == &traces.front()) chord.label = "straight line, start to end";
      track.color = tr.color;
      track.label = tr.label;
      plot.Add(std::move(chord));
      plot.Add(std::move(track));
    }
    plots.push_back(std::move(plot));
  }
  return plots;
}

std::vector<uint8_t> RenderImageTrackFigure(const std::vector<ServoTrace>& traces,
                                            const std::array<double, 2>& focal_px,
                                            const std::string& title) {
  std::vector<std::vector<uint8_t>> views;
  for (const Plot& p : ImageTrackPlots(traces, focal_px, title)) views.push_back(p.RenderPng());
  return ComposePngs(views, /*side_by_side=*/true);
}

}  // namespace vergence::report
