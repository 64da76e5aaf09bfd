#include "vergence/report/accuracy_output.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vergence/io/csv.h"
#include "vergence/report/contour.h"
#include "vergence/report/plot.h"
#include "vergence/util/statistics.h"

namespace vergence::report {
namespace {

// The per-point columns, in CSV order, with their values.
struct Column {
  const char* name;
  double stability::PointAccuracy::*value;
};
constexpr Column kColumns[] = {
    {"depth_px_mm", &stability::PointAccuracy::depth_px_mm},
    {"lateral_px_mm", &stability::PointAccuracy::lateral_px_mm},
    {"depth_cal_mm", &stability::PointAccuracy::depth_cal_mm},
    {"lateral_cal_mm", &stability::PointAccuracy::lateral_cal_mm},
    {"depth_total_mm", &stability::PointAccuracy::depth_total_mm},
    {"lateral_total_mm", &stability::PointAccuracy::lateral_total_mm},
    {"servo_precision_mm", &stability::PointAccuracy::servo_precision_mm},
};

nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

}  // namespace

std::string AccuracyCsv(const stability::AccuracyMap& map) {
  std::string out = "x,y,z,valid,visible,reason";
  for (const Column& c : kColumns) out += std::string(",") + c.name;
  out += '\n';
  out.reserve(static_cast<size_t>(map.Points()) * 160 + out.size());
  for (int64_t i = 0; i < map.Points(); ++i) {
    const stability::PointAccuracy& p = map.points[i];
    double x, y, z;
    map.Position(i, &x, &y, &z);
    AppendPosition(&out, x, y, z);
    out += p.valid ? ",1" : ",0";
    out += p.visible ? ",1," : ",0,";
    out += control::ToString(p.reason);
    for (const Column& c : kColumns) {
      out += ',';
      if (p.valid && std::isfinite(p.*c.value)) io::AppendNumber(&out, p.*c.value);
    }
    out += '\n';
  }
  return out;
}

nlohmann::json AccuracyMapJson(const stability::AccuracyMap& map,
                               const stability::AccuracyModel& model, const nlohmann::json& inputs,
                               const std::string& covariance_file) {
  nlohmann::json j;
  j["format"] = "vergence.accuracy-map/1";
  int64_t valid = 0, visible = 0, both = 0;
  std::array<int64_t, control::kPointStatusCount> reasons{};
  for (const stability::PointAccuracy& p : map.points) {
    valid += p.valid;
    visible += p.visible;
    both += p.valid && p.visible;
    ++reasons[static_cast<int>(p.reason)];
  }
  j["points"] = map.Points();
  j["valid_points"] = valid;
  j["visible_points"] = visible;
  j["valid_visible_points"] = both;
  nlohmann::json by_reason = nlohmann::json::object();
  for (int k = 0; k < control::kPointStatusCount; ++k) {
    by_reason[control::ToString(static_cast<control::PointStatus>(k))] = reasons[k];
  }
  j["reasons"] = by_reason;
  j["grid"] = {{"x", map.x.ToString()}, {"y", map.y.ToString()}, {"z", map.z.ToString()}};
  const stability::AccuracyOptions& o = model.options();
  j["noise_px"] = o.noise_px;
  j["projection"] = control::ToString(o.projection);
  j["visibility"] = {{"image_margin_px", o.image_margin_px}};
  j["depth_axis"] = "the mean of the unit viewing directions from the camera centres";
  if (model.has_covariance()) {
    j["covariance"] = {{"file", covariance_file},
                       {"parameters_used", model.used_parameters()},
                       {"parameters_ignored", model.ignored_parameters()}};
  } else {
    j["covariance"] = nullptr;
  }
  // Statistics over the valid points the cameras see.
  nlohmann::json stats = nlohmann::json::object();
  for (const Column& c : kColumns) {
    std::vector<double> v;
    for (const stability::PointAccuracy& p : map.points) {
      if (p.valid && p.visible && std::isfinite(p.*c.value)) v.push_back(p.*c.value);
    }
    if (v.empty()) {
      stats[c.name] = {{"min", nullptr}, {"median", nullptr}, {"max", nullptr}};
      continue;
    }
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    const double min = *lo, max = *hi;
    stats[c.name] = {{"min", min}, {"median", NumberOrNull(util::Median(v))}, {"max", max}};
  }
  j["of_visible"] = stats;
  j["compute_seconds"] = map.compute_seconds;
  j["points_per_second"] = map.PointsPerSecond();
  j["threads"] = map.threads_used;
  j["inputs"] = inputs;
  return j;
}

std::vector<uint8_t> RenderAccuracyPng(const stability::AccuracyMap& map,
                                       const MapFigureOptions& figure) {
  // The figure of a map: the grid and which points are defined, with the field to colour.
  stability::StabilityMap grid;
  grid.x = map.x;
  grid.y = map.y;
  grid.z = map.z;
  grid.dim = 3;
  const int64_t n = map.Points();
  grid.valid.resize(n);
  MapFigureOptions o = figure;
  FigureField& f = o.field;
  f.values.resize(n);
  f.hatch.assign(n, 0);
  std::vector<double> finite;
  for (int64_t i = 0; i < n; ++i) {
    const stability::PointAccuracy& p = map.points[i];
    grid.valid[i] = p.valid;
    f.values[i] = p.valid ? p.depth_total_mm : NAN;
    if (p.valid && std::isfinite(p.depth_total_mm)) finite.push_back(p.depth_total_mm);
  }
  f.label = "depth error, 1 sigma [mm]";
  f.hatch_label.clear();
  f.masked_label = "not defined (behind a camera, singular)";
  f.diverging = false;
  // Colours from the 2nd to the 95th percentile (the error grows without bound toward the
  // baseline and far away); contour lines at round levels inside that range.
  if (!finite.empty()) {
    std::sort(finite.begin(), finite.end());
    f.vmin = finite[static_cast<size_t>(0.02 * (finite.size() - 1))];
    f.vmax = finite[static_cast<size_t>(0.95 * (finite.size() - 1))];
    if (!(f.vmax > f.vmin)) f.vmax = f.vmin + 1;
  }
  const std::array<int, 2> ax = FigureAxes(grid);
  const GridAxis* axes[3] = {&map.x, &map.y, &map.z};
  const GridAxis& h = *axes[ax[0]];
  const GridAxis& v = *axes[ax[1]];
  std::vector<double> plane(static_cast<size_t>(h.n) * v.n);
  for (int jv = 0; jv < v.n; ++jv) {
    for (int ih = 0; ih < h.n; ++ih) {
      int idx3[3] = {0, 0, 0};
      idx3[ax[0]] = ih;
      idx3[ax[1]] = jv;
      const int64_t idx = grid.Index(idx3[0], idx3[1], idx3[2]);
      plane[static_cast<size_t>(jv) * h.n + ih] = f.values[idx];
    }
  }
  std::string levels_text;
  if (!finite.empty()) {
    for (double level : NiceTicks(f.vmin, f.vmax, 6)) {
      if (level <= f.vmin || level >= f.vmax) continue;
      std::vector<std::array<double, 2>> line =
          ContourSegments(plane, h.n, v.n, h.min, h.Step(), v.min, v.Step(), level);
      if (line.empty()) continue;
      o.bound.push_back(std::move(line));
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%s%g", levels_text.empty() ? "" : ", ", level);
      levels_text += buf;
    }
  }
  o.bound_label = "depth error contours: " + levels_text + " mm";
  return RenderMapPng(grid, o);
}

}  // namespace vergence::report
