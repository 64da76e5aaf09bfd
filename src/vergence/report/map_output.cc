#include "vergence/report/map_output.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "vergence/io/csv.h"
#include "vergence/report/contour.h"
#include "vergence/report/html_page.h"
#include "vergence/report/plot.h"
#include "vergence/util/error.h"

namespace vergence::report {

void AppendPosition(std::string* out, double x, double y, double z) {
  io::AppendNumber(out, x);
  *out += ',';
  io::AppendNumber(out, y);
  *out += ',';
  io::AppendNumber(out, z);
}

std::string MapCsv(const stability::StabilityMap& map, const std::vector<ExtraColumn>& extra,
                   const std::vector<uint8_t>* certified) {
  VERGENCE_CHECK(!map.eig.empty() || map.Points() == 0, "CSV output needs eigenvalues");
  VERGENCE_CHECK(!certified || static_cast<int64_t>(certified->size()) == map.Points(),
                 "a certified label per point");
  std::string out;
  out.reserve(static_cast<size_t>(map.Points()) * (map.dim == 3 ? 110 : 70) + 100);
  out += "x,y,z,valid,stable,eig1_re,eig1_im,eig2_re,eig2_im";
  if (map.dim == 3) out += ",eig3_re,eig3_im";
  if (map.HasSampled()) out += ",disc_stable,damping,max_root_modulus";
  for (const ExtraColumn& c : extra) out += "," + c.name;
  if (certified) out += ",certified";
  const bool visibility = map.HasVisibility(), reasons = !map.reason.empty();
  if (visibility) out += ",visible";
  if (reasons) out += ",reason";
  out += '\n';
  for (int64_t i = 0; i < map.Points(); ++i) {
    double x, y, z;
    map.Position(i, &x, &y, &z);
    AppendPosition(&out, x, y, z);
    out += map.valid[i] ? ",1" : ",0";
    out += map.stable[i] ? ",1" : ",0";
    for (int k = 0; k < map.dim; ++k) {
      out += ',';
      if (map.valid[i]) io::AppendNumber(&out, map.eig[i * map.dim + k].real());
      out += ',';
      if (map.valid[i]) io::AppendNumber(&out, map.eig[i * map.dim + k].imag());
    }
    if (map.HasSampled()) {
      out += map.disc_stable[i] ? ",1," : ",0,";
      if (map.valid[i]) {
        out += stability::ToString(static_cast<stability::Damping>(map.damping[i]));
        out += ',';
        io::AppendNumber(&out, map.max_root_modulus[i]);
      } else {
        out += ',';
      }
    }
    for (const ExtraColumn& c : extra) {
      out += ',';
      if (std::isfinite(c.values[i])) io::AppendNumber(&out, c.values[i]);
    }
    if (certified) {
      out += ',';
      out += stability::ToString(static_cast<stability::CellLabel>((*certified)[i]));
    }
    if (visibility) out += map.visible[i] ? ",1" : ",0";
    if (reasons) {
      out += ',';
      out += control::ToString(static_cast<control::PointStatus>(map.reason[i]));
    }
    out += '\n';
  }
  return out;
}

namespace {

// One <DataArray> in VTK's "binary" format: base64 of a UInt64 byte count, then of the data
// (two separate base64 runs, as VTK writes them with header_type="UInt64").
template <class T>
void AppendDataArray(std::string* out, const char* type, const std::string& name,
                     const std::vector<T>& values) {
  static_assert(std::endian::native == std::endian::little, "the .vti says LittleEndian");
  *out += "        <DataArray type=\"" + std::string(type) + "\" Name=\"" + name +
          "\" format=\"binary\">\n          ";
  const uint64_t bytes = values.size() * sizeof(T);
  AppendBase64(out, reinterpret_cast<const uint8_t*>(&bytes), sizeof(bytes));
  AppendBase64(out, reinterpret_cast<const uint8_t*>(values.data()), bytes);
  *out += "\n        </DataArray>\n";
}

std::string VtiNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

}  // namespace

std::string MapVti(const stability::StabilityMap& map, const std::vector<ExtraColumn>& extra) {
  const int64_t n = map.Points();
  for (const ExtraColumn& c : extra) {
    VERGENCE_CHECK(static_cast<int64_t>(c.values.size()) == n, "extra column size");
  }
  const std::string extent = "0 " + std::to_string(map.x.n - 1) + " 0 " +
                             std::to_string(map.y.n - 1) + " 0 " + std::to_string(map.z.n - 1);
  auto spacing = [](const GridAxis& a) { return a.n > 1 ? a.Step() : 1.0; };
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<!-- vergence stability map: " + std::to_string(n) + " points -->\n";
  out +=
      "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n";
  out += "  <ImageData WholeExtent=\"" + extent + "\" Origin=\"" + VtiNumber(map.x.min) + " " +
         VtiNumber(map.y.min) + " " + VtiNumber(map.z.min) + "\" Spacing=\"" +
         VtiNumber(spacing(map.x)) + " " + VtiNumber(spacing(map.y)) + " " +
         VtiNumber(spacing(map.z)) + "\" Direction=\"1 0 0 0 1 0 0 0 1\">\n";
  out += "    <Piece Extent=\"" + extent + "\">\n";
  out += "      <PointData Scalars=\"stable\">\n";
  AppendDataArray(&out, "UInt8", "valid", map.valid);
  AppendDataArray(&out, "UInt8", "stable", map.stable);
  if (!map.eig.empty()) {
    std::vector<double> min_re(n, std::numeric_limits<double>::quiet_NaN());
    for (int64_t i = 0; i < n; ++i) {
      if (map.valid[i]) min_re[i] = map.MinRealEigenvalue(i);
    }
    AppendDataArray(&out, "Float64", "min_real_eig", min_re);
  }
  if (map.HasSampled()) {
    AppendDataArray(&out, "UInt8", "disc_stable", map.disc_stable);
    AppendDataArray(&out, "Float64", "max_root_modulus", map.max_root_modulus);
  }
  for (const ExtraColumn& c : extra) AppendDataArray(&out, "Float64", c.name, c.values);
  if (map.HasVisibility()) AppendDataArray(&out, "UInt8", "visible", map.visible);
  if (!map.reason.empty()) AppendDataArray(&out, "UInt8", "reason_code", map.reason);
  out += "      </PointData>\n      <CellData>\n      </CellData>\n    </Piece>\n";
  out += "  </ImageData>\n</VTKFile>\n";
  return out;
}

nlohmann::json MapSummary(const stability::StabilityMap& map) {
  nlohmann::json j;
  const int64_t valid = map.ValidPoints(), stable = map.StablePoints();
  j["points"] = map.Points();
  j["valid_points"] = valid;
  j["stable_points"] = stable;
  j["stable_fraction"] = map.Points() ? static_cast<double>(stable) / map.Points() : 0.0;
  j["stable_fraction_of_valid"] = valid ? static_cast<double>(stable) / valid : 0.0;
  j["grid"] = {{"x", map.x.ToString()}, {"y", map.y.ToString()}, {"z", map.z.ToString()}};
  j["criterion"] = "continuous: every eigenvalue of M has a positive real part";
  if (!map.reason.empty()) {
    const auto counts = map.ReasonCounts();
    nlohmann::json by_reason = nlohmann::json::object();
    for (int k = 0; k < control::kPointStatusCount; ++k) {
      by_reason[control::ToString(static_cast<control::PointStatus>(k))] = counts[k];
    }
    j["reasons"] = by_reason;
  }
  const int64_t visible = map.HasVisibility() ? map.VisiblePoints() : 0;
  auto of_visible = [&](int64_t k) { return visible ? static_cast<double>(k) / visible : 0.0; };
  if (map.HasVisibility()) {
    j["visibility"] = {{"test", stability::ToString(map.visibility)},
                       {"image_margin_px", map.image_margin_px}};
    const int64_t stable_visible = map.StableVisiblePoints();
    j["visible_points"] = visible;
    j["valid_visible_points"] = map.ValidVisiblePoints();
    j["stable_visible_points"] = stable_visible;
    j["stable_fraction_of_visible"] = of_visible(stable_visible);
  }
  if (map.HasSampled()) {
    int64_t ds = 0, over = 0, under = 0;
    for (int64_t i = 0; i < map.Points(); ++i) {
      ds += map.disc_stable[i];
      if (!map.valid[i]) continue;
      over += map.damping[i] == static_cast<uint8_t>(stability::Damping::kOverdamped);
      under += map.damping[i] == static_cast<uint8_t>(stability::Damping::kUnderdamped);
    }
    j["sampled"] = {
        {"criterion", "every root of the sampled loop strictly inside the unit circle"},
        {"period", map.sampled.period},
        {"delay", map.sampled.delay},
        {"delay_fraction", map.sampled.delay_fraction},
        {"gain", map.sampled.gain},
        {"integral_gain", map.sampled.integral_gain},
        {"stable_points", ds},
        {"stable_fraction", map.Points() ? static_cast<double>(ds) / map.Points() : 0.0},
        {"overdamped_points", over},
        {"underdamped_points", under},
        {"verdict", map.SampledFromCoefficients() ? "coefficients" : "roots"},
        {"classify_seconds", map.sampled_seconds},
        {"classify_points_per_second",
         map.sampled_seconds > 0 ? map.ValidPoints() / map.sampled_seconds : 0.0}};
    if (map.SampledFromCoefficients()) {
      j["sampled"]["root_disagreements"] = map.sampled_disagreements;
    }
    if (map.HasVisibility()) {
      const int64_t ds_visible = map.VisibleAnd(map.disc_stable);
      j["sampled"]["stable_visible_points"] = ds_visible;
      j["sampled"]["stable_fraction_of_visible"] = of_visible(ds_visible);
    }
  }
  j["compute_seconds"] = map.compute_seconds;
  j["points_per_second"] = map.PointsPerSecond();
  j["threads"] = map.threads_used;
  return j;
}

nlohmann::json ProbabilityJson(const stability::ProbabilityMap& prob,
                               const std::string& covariance_file,
                               const std::vector<std::string>& parameters, uint64_t seed,
                               const std::vector<uint8_t>& visible) {
  double mean = 0, mean_visible = 0;
  int64_t visible_points = 0;
  for (size_t i = 0; i < prob.p_stable.size(); ++i) {
    mean += prob.p_stable[i];
    if (i < visible.size() && visible[i]) {
      mean_visible += prob.p_stable[i];
      ++visible_points;
    }
  }
  nlohmann::json j = {{"covariance_file", covariance_file},
                      {"parameters", parameters},
                      {"samples", prob.samples},
                      {"seed", seed},
                      {"mean_p_stable", prob.p_stable.empty() ? 0.0 : mean / prob.p_stable.size()},
                      {"max_standard_error", prob.max_standard_error},
                      {"seconds", prob.seconds}};
  if (!visible.empty()) {
    j["mean_p_stable_of_visible"] = visible_points ? mean_visible / visible_points : 0.0;
  }
  return j;
}

nlohmann::json StabilityMapJson(const stability::StabilityMap& map, const nlohmann::json& inputs,
                                const nlohmann::json& probability,
                                const nlohmann::json& certified) {
  nlohmann::json j = MapSummary(map);
  j["format"] = "vergence.stability-map/1";
  j["inputs"] = inputs;
  if (!probability.is_null()) j["probability"] = probability;
  if (!certified.is_null()) j["certified"] = certified;
  return j;
}

nlohmann::json CertifiedJson(const stability::CertifiedMap& c) {
  nlohmann::json cells = nlohmann::json::object(), measure = nlohmann::json::object(),
                 fraction = nlohmann::json::object();
  for (int k = 0; k < stability::kCellLabelCount; ++k) {
    const char* name = stability::ToString(static_cast<stability::CellLabel>(k));
    cells[name] = c.cells[k];
    measure[name] = c.measure[k];
    fraction[name] = c.total_measure > 0 ? c.measure[k] / c.total_measure : 0.0;
  }
  nlohmann::json j = {
      {"model", c.options.sampled ? "sampled" : "continuous"},
      {"criterion", c.options.sampled
                        ? "Schur-Cohn on interval coefficients of the sampled loop with delay"
                        : "Routh-Hurwitz on interval bounds of the closed-loop matrix"},
      {"cell",
       "the box around each sample: midpoints to its neighbours, half a step beyond "
       "the first and last samples; the fixed coordinate of a plane"},
      {"measure_dimension", c.measure_dim},
      {"measure_unit", c.measure_dim == 3   ? "m^3"
                       : c.measure_dim == 2 ? "m^2"
                                            : "m"},
      {"min_cell", c.options.min_cell},
      {"cells", cells},
      {"measure", measure},
      {"measure_fraction", fraction},
      {"total_measure", c.total_measure},
      {"boxes", c.boxes},
      {"max_depth", c.max_depth},
      {"finest_cell", std::isfinite(c.finest_cell) ? c.finest_cell : 0.0},
      {"seconds", c.seconds},
      {"threads", c.threads_used}};
  if (c.options.sampled) {
    j["sampled"] = {{"period", c.options.sampled_options.period},
                    {"delay", c.options.sampled_options.delay},
                    {"gain", c.options.sampled_options.gain}};
  }
  return j;
}

nlohmann::json CertifiedMarginJson(const stability::CertifiedMargin& c, bool region_continuous) {
  return {{"rho_lo", c.rho_lo},
          {"rho_hi", c.rho_hi},
          {"rho_hi_found", c.rho_hi_found},
          {"gap", c.gap},
          {"relative_gap", c.relative_gap},
          {"region_continuous", region_continuous},
          {"boxes", c.boxes},
          {"proofs", c.proofs},
          {"seconds", c.seconds},
          {"proof_seconds", c.proof_seconds},
          {"message", c.message}};
}

FigureField CertifiedField(const stability::CertifiedMap& c) {
  FigureField f;
  f.values.resize(c.label.size());
  f.hatch.assign(c.label.size(), 0);
  using stability::CellLabel;
  const CellLabel shown[] = {CellLabel::kUndecided, CellLabel::kProvedStable,
                             CellLabel::kProvedUnstable};
  const Rgb colour[] = {{242, 211, 107}, {33, 102, 172}, {178, 24, 43}};
  for (int k = 0; k < 3; ++k) f.categories.push_back({stability::ToString(shown[k]), colour[k]});
  for (size_t i = 0; i < c.label.size(); ++i) {
    const auto l = static_cast<CellLabel>(c.label[i]);
    f.values[i] = l == CellLabel::kUndecided        ? 0.0
                  : l == CellLabel::kProvedStable   ? 1.0
                  : l == CellLabel::kProvedUnstable ? 2.0
                                                    : NAN;
  }
  f.label = "certified cell";
  f.hatch_label.clear();
  f.masked_label = "invalid (or M undefined at the sample)";
  return f;
}

nlohmann::json GainBoundsMapJson(const stability::StabilityMap& map,
                                 const stability::SampledOptions& so, double k_max_min,
                                 double k_max_median, double gain_seconds,
                                 const nlohmann::json& inputs) {
  nlohmann::json j = MapSummary(map);
  j["format"] = "vergence.gain-bounds-map/1";
  j["period"] = so.period;
  j["delay"] = so.delay;
  j["delay_fraction"] = so.delay_fraction;
  j["k_max_min"] = k_max_min;
  j["k_max_median"] = k_max_median;
  j["gain_seconds"] = gain_seconds;
  j["inputs"] = inputs;
  return j;
}

nlohmann::json GainBoundsPointJson(const std::array<double, 3>& point,
                                   const stability::SampledOptions& so,
                                   const std::vector<stability::Complex>& eigenvalues,
                                   bool continuous_stable, const stability::GainBounds& g,
                                   const nlohmann::json& inputs) {
  nlohmann::json j = {{"format", "vergence.gain-bounds/1"},
                      {"point", point},
                      {"period", so.period},
                      {"delay", so.delay},
                      {"delay_fraction", so.delay_fraction},
                      {"integral_gain_ratio", so.gain > 0 ? so.integral_gain / so.gain : 0.0},
                      {"continuous_stable", continuous_stable},
                      {"k_max", g.k_max},
                      {"k_osc", g.k_osc},
                      {"k_max_unbounded", g.k_max_unbounded},
                      {"inputs", inputs}};
  nlohmann::json ev = nlohmann::json::array();
  for (const stability::Complex& e : eigenvalues) ev.push_back({e.real(), e.imag()});
  j["eigenvalues"] = ev;
  return j;
}

std::vector<FigureCamera> FigureCameras(const geometry::Rig& rig, int h, int v) {
  std::vector<FigureCamera> out;
  for (const geometry::Camera& cam : rig.cameras) {
    const Eigen::Vector3d ax = cam.OpticalAxis();
    const double n = std::hypot(ax(h), ax(v));
    out.push_back(
        {cam.name, {cam.c(h), cam.c(v)}, {n > 0 ? ax(h) / n : 0.0, n > 0 ? ax(v) / n : 0.0}});
  }
  return out;
}

std::array<int, 2> FigureAxes(const stability::StabilityMap& map) {
  const int n[3] = {map.x.n, map.y.n, map.z.n};
  std::vector<int> axes;
  for (int a = 0; a < 3; ++a) {
    if (n[a] > 1) axes.push_back(a);
  }
  Require(axes.size() == 2, "png needs a two-dimensional map (a plane); this grid has " +
                                std::to_string(axes.size()) + " axes with more than one sample");
  return {axes[0], axes[1]};
}

Plot MapPlot(const stability::StabilityMap& map, const MapFigureOptions& options) {
  const std::array<int, 2> ax = FigureAxes(map);
  const GridAxis* axes[3] = {&map.x, &map.y, &map.z};
  const GridAxis& h = *axes[ax[0]];
  const GridAxis& v = *axes[ax[1]];
  HeatmapLayer heat = HeatmapLayer::Over(h, v);
  heat.value.resize(static_cast<size_t>(h.n) * v.n);
  heat.mask.resize(heat.value.size());
  heat.hatch.resize(heat.value.size());
  std::vector<double> finite;
  // Grid index of (i along h, j along v); the third axis has one sample.
  for (int j = 0; j < v.n; ++j) {
    for (int i = 0; i < h.n; ++i) {
      int idx3[3] = {0, 0, 0};
      idx3[ax[0]] = i;
      idx3[ax[1]] = j;
      const int64_t idx = map.Index(idx3[0], idx3[1], idx3[2]);
      const size_t k = static_cast<size_t>(j) * h.n + i;
      const bool custom = !options.field.values.empty();
      const double m = custom ? options.field.values[idx] : map.MinRealEigenvalue(idx);
      heat.value[k] = m;
      heat.mask[k] = map.valid[idx] && std::isfinite(m);
      heat.hatch[k] = map.valid[idx] && (custom ? options.field.hatch[idx] : !map.stable[idx]);
      if (heat.mask[k]) finite.push_back(m);
    }
  }
  // Symmetric colour range about 0 (white marks Re = 0) from the 10th and 90th
  // percentiles: M blows up where r̂ runs off to infinity (on the paper's circle), and a
  // range set by those extremes would wash out everything else. Values beyond are
  // clipped to the end colours.
  const FigureField& f = options.field;
  const bool diverging = f.values.empty() || f.diverging;
  double lo = 0, hi = 1;
  if (!finite.empty()) {
    std::sort(finite.begin(), finite.end());
    lo = finite[static_cast<size_t>(0.10 * (finite.size() - 1))];
    hi = finite[static_cast<size_t>(0.90 * (finite.size() - 1))];
  }
  if (diverging) {
    const double range = std::max({std::abs(lo), std::abs(hi), 1e-12});
    lo = -range;
    hi = range;
  }
  if (std::isfinite(f.vmin)) lo = f.vmin;
  if (std::isfinite(f.vmax)) hi = f.vmax;
  if (!(hi > lo)) hi = lo + 1;
  heat.vmin = lo;
  heat.vmax = hi;
  heat.colormap = diverging ? HeatmapLayer::Colormap::kDiverging : HeatmapLayer::Colormap::kViridis;
  heat.colorbar_label = f.values.empty() ? "min Re(eig M), clipped" : f.label;
  heat.hatch_label = f.values.empty() ? "unstable" : f.hatch_label;
  heat.masked_label = f.masked_label;
  if (!f.categories.empty()) {  // a legend of the categories instead of a colour bar
    heat.categories = f.categories;
    heat.colorbar_label.clear();
  }
  PlotOptions po;
  po.title = options.title;
  po.x_label = options.h_label;
  po.y_label = options.v_label;
  // The data range covers the grid cells, and the cameras that are near them (cameras just
  // in front of a workspace that starts a little beyond them). Cameras further out are drawn
  // at the edge pointing towards where they are: taking them in would leave most of the
  // figure empty.
  double h_lo = h.min - 0.5 * h.Step(), h_hi = h.max + 0.5 * h.Step();
  double v_lo = v.min - 0.5 * v.Step(), v_hi = v.max + 0.5 * v.Step();
  const double h_span = h_hi - h_lo, v_span = v_hi - v_lo;
  constexpr double kNear = 0.25;       // of the grid's extent, beyond it
  constexpr double kCamMargin = 0.03;  // room around a camera taken in
  for (const FigureCamera& c : options.cameras) {
    const bool near = c.centre[0] > h.min - kNear * h_span &&
                      c.centre[0] < h.max + kNear * h_span &&
                      c.centre[1] > v.min - kNear * v_span && c.centre[1] < v.max + kNear * v_span;
    if (!near) continue;
    h_lo = std::min(h_lo, c.centre[0] - kCamMargin * h_span);
    h_hi = std::max(h_hi, c.centre[0] + kCamMargin * h_span);
    v_lo = std::min(v_lo, c.centre[1] - kCamMargin * v_span);
    v_hi = std::max(v_hi, c.centre[1] + kCamMargin * v_span);
  }
  Plot plot(h_lo, h_hi, v_lo, v_hi, po);
  plot.Add(std::move(heat));
  bool first = true;
  for (const auto& line : options.bound) {
    PolylineLayer pl;
    pl.points = line;
    pl.color = {0, 0, 0};
    pl.thickness = 2.0;
    pl.style = LineStyle::kDashed;
    pl.label = first ? options.bound_label : "";
    first = false;
    plot.Add(std::move(pl));
  }
  if (!options.cameras.empty()) {
    MarkerLayer cams;
    ArrowLayer arrows;
    const double len = 0.08 * std::max(h.max - h.min, v.max - v.min);
    for (const FigureCamera& c : options.cameras) {
      cams.points.push_back(c.centre);
      cams.names.push_back(c.name);
      arrows.from.push_back(c.centre);
      arrows.to.push_back({c.centre[0] + len * c.axis[0], c.centre[1] + len * c.axis[1]});
    }
    cams.shape = MarkerLayer::Shape::kSquare;
    cams.size = 8;
    cams.color = {20, 20, 20};
    cams.label = "camera";
    cams.clamp_to_edge = true;
    arrows.color = {20, 20, 20};
    arrows.label = "optical axis";
    plot.Add(std::move(cams));
    plot.Add(std::move(arrows));
  }
  if (!options.highlight.empty()) {
    MarkerLayer hl;
    hl.points = options.highlight;
    hl.shape = MarkerLayer::Shape::kCross;
    hl.color = {230, 120, 0};
    hl.size = 5;
    hl.label = options.highlight_label;
    plot.Add(std::move(hl));
  }
  for (const MarkerLayer& m : options.markers) plot.Add(m);
  return plot;
}

nlohmann::json DelayMarginJson(const stability::SampledOptions& at_gain,
                               const stability::DelayMargins& m, double max_extra_s) {
  return {{"gain", at_gain.gain},
          {"latency", at_gain.Latency()},
          {"stable_at_latency", m.stable_now},
          {"overdamped_at_latency", m.overdamped_now},
          {"extra_latency_stable", m.stable_s},
          {"extra_latency_overdamped", m.overdamped_s},
          {"stable_unbounded", m.stable_unbounded},
          {"overdamped_unbounded", m.overdamped_unbounded},
          {"search_limit", max_extra_s}};
}

std::string GainLatencyCsv(const stability::GainLatencyMap& m) {
  std::string out = "gain,latency,stable,overdamped,max_root_modulus\n";
  char buf[160];
  for (size_t j = 0; j < m.latencies.size(); ++j) {
    for (size_t i = 0; i < m.gains.size(); ++i) {
      const size_t k = j * m.gains.size() + i;
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%d,%d,%.17g\n", m.gains[i], m.latencies[j],
                    m.stable[k], m.overdamped[k], m.max_root_modulus[k]);
      out += buf;
    }
  }
  return out;
}

std::vector<uint8_t> RenderGainLatencyPng(const stability::GainLatencyMap& m,
                                          const std::string& title) {
  const int nx = static_cast<int>(m.gains.size()), ny = static_cast<int>(m.latencies.size());
  PlotOptions po;
  po.title = title;
  po.width = 1100;
  po.x_label = "gain k [1/s]";
  po.y_label = "latency [s]";
  po.equal_aspect = false;
  const double dx = nx > 1 ? (m.gains.back() - m.gains.front()) / (nx - 1) : 1.0;
  const double dy = ny > 1 ? (m.latencies.back() - m.latencies.front()) / (ny - 1) : 1.0;
  Plot plot(m.gains.front() - dx / 2, m.gains.back() + dx / 2, m.latencies.front() - dy / 2,
            m.latencies.back() + dy / 2, po);
  HeatmapLayer heat;
  heat.nx = nx;
  heat.ny = ny;
  heat.x0 = m.gains.front();
  heat.x1 = m.gains.back();
  heat.y0 = m.latencies.front();
  heat.y1 = m.latencies.back();
  heat.value = m.max_root_modulus;
  heat.vmin = 0;
  heat.vmax = 1.5;
  heat.colorbar_label = "largest root modulus";
  heat.hatch.resize(m.stable.size());
  for (size_t k = 0; k < m.stable.size(); ++k) heat.hatch[k] = !m.stable[k];
  heat.hatch_label = "unstable";
  plot.Add(std::move(heat));
  for (int which = 0; which < 2; ++which) {
    PolylineLayer line;
    const std::vector<double>& limit =
        which == 0 ? m.stable_latency_limit : m.overdamped_latency_limit;
    for (int i = 0; i < nx; ++i) {
      const double v = limit[i];
      line.points.push_back({m.gains[i], std::isfinite(v) && v <= m.latencies.back() ? v : NAN});
    }
    line.color = which == 0 ? Rgb{220, 30, 30} : Rgb{255, 150, 0};
    line.style = which == 0 ? LineStyle::kSolid : LineStyle::kDashed;
    line.thickness = 2.5;
    line.label = which == 0 ? "stability limit (delay margin)" : "oscillation limit";
    plot.Add(std::move(line));
  }
  return plot.RenderPng();
}

std::vector<uint8_t> RenderMapPng(const stability::StabilityMap& map,
                                  const MapFigureOptions& options) {
  return MapPlot(map, options).RenderPng();
}

}  // namespace vergence::report

namespace vergence::report {

MapFigureOptions PlanarFigure(double baseline, double alpha, const GridAxis& x, const GridAxis& z,
                              const std::string& title) {
  MapFigureOptions fig;
  fig.title = title;
  const double th[2] = {alpha, -alpha};
  for (int i = 0; i < 2; ++i) {
    fig.cameras.push_back({i == 0 ? "1" : "2",
                           {(i == 0 ? -0.5 : 0.5) * baseline, 0.0},
                           {std::sin(th[i]), std::cos(th[i])}});
  }
  fig.bound = stability::AnalyticBoundary(baseline, alpha, x.min, x.max, z.min, z.max);
  fig.bound_label = alpha > 0 ? "analytic circle (eq. 21)" : "analytic lines";
  return fig;
}

Plot MarginPlot(const std::vector<double>& crit, const GridAxis& mx, const GridAxis& mz,
                double baseline, const std::vector<double>& levels, const std::string& title) {
  PlotOptions po;
  po.title = title;
  po.width = 1150;
  po.x_label = "x [m]";
  po.y_label = "z [m]";
  Plot plot(mx.min - 0.025, mx.max + 0.025, 0, mz.max + 0.025, po);
  HeatmapLayer heat = HeatmapLayer::Over(mx, mz);
  heat.value = crit;
  heat.vmin = 0;
  heat.vmax = 40;
  heat.colorbar_label = "critical inward alpha [deg]";
  plot.Add(std::move(heat));
  std::string level_list;
  for (double level : levels) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%g", level_list.empty() ? "" : ", ", level);
    level_list += buf;
  }
  bool first = true;
  for (double level : levels) {
    PolylineLayer numeric;
    numeric.points = ContourSegments(crit, mx.n, mz.n, mx.min, mx.Step(), mz.min, mz.Step(), level);
    numeric.color = {255, 255, 255};
    numeric.thickness = 3;
    numeric.label = first ? "numeric margin contours " + level_list + " deg" : "";
    plot.Add(std::move(numeric));
    for (auto& line : stability::AnalyticBoundary(baseline, level * std::numbers::pi / 180, mx.min,
                                                  mx.max, 0, mz.max)) {
      PolylineLayer pl;
      pl.points = line;
      pl.color = {0, 0, 0};
      pl.style = LineStyle::kDashed;
      pl.thickness = 1.5;
      pl.label = first ? "analytic circles (eq. 21)" : "";
      first = false;
      plot.Add(std::move(pl));
    }
  }
  MarkerLayer cams;
  cams.points = {{-baseline / 2, 0}, {baseline / 2, 0}};
  cams.shape = MarkerLayer::Shape::kSquare;
  cams.label = "camera";
  cams.clamp_to_edge = true;
  plot.Add(std::move(cams));
  return plot;
}

nlohmann::json CompareBoundsJson(const stability::CompareBoundsResult& r,
                                 const stability::CompareBoundsOptions& o) {
  nlohmann::json j;
  j["format"] = "vergence.compare-bounds/1";
  j["baseline"] = o.baseline;
  j["alpha_deg"] = o.alpha * 180.0 / std::numbers::pi;
  j["rotation"] = o.alpha > 0 ? "inward" : "outward";
  j["bound"] = o.alpha > 0 ? "circle" : "lines";
  j["grid"] = {{"x", o.x.ToString()}, {"z", o.z.ToString()}};
  j["points"] = r.points;
  j["agree"] = r.agree;
  j["agreement"] = r.agreement;
  j["iou"] = r.iou;
  j["disagreeing"] = r.disagreeing;
  j["disagreeing_max_distance"] = r.disagreeing_max_distance;
  j["disagreeing_beyond_one_cell"] = r.disagreeing_beyond_one_cell;
  j["cell_diagonal"] = r.cell_diagonal;
  j["distance_units"] = "baseline L";
  j["numeric_stable_fraction"] =
      r.points ? static_cast<double>(r.map.StablePoints()) / r.points : 0.0;
  j["compute_seconds"] = r.map.compute_seconds;
  j["points_per_second"] = r.map.PointsPerSecond();
  return j;
}

Plot CompareBoundsPlot(const stability::CompareBoundsResult& r,
                       const stability::CompareBoundsOptions& o, const std::string& title) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%s rotation alpha=%g deg: agreement %.4f, IoU %.4f",
                o.alpha > 0 ? "Inward" : "Outward", o.alpha * 180 / std::numbers::pi, r.agreement,
                r.iou);
  MapFigureOptions fig = PlanarFigure(o.baseline, o.alpha, o.x, o.z, title.empty() ? buf : title);
  for (int64_t i = 0; i < r.points; ++i) {
    if (r.analytic[i] == r.map.stable[i]) continue;
    double x, y, z;
    r.map.Position(i, &x, &y, &z);
    fig.highlight.push_back({x, z});
  }
  fig.highlight_label = "numeric != analytic";
  return MapPlot(r.map, fig);
}

std::vector<uint8_t> RenderCompareBoundsPng(const stability::CompareBoundsResult& r,
                                            const stability::CompareBoundsOptions& o,
                                            const std::string& title) {
  return CompareBoundsPlot(r, o, title).RenderPng();
}

}  // namespace vergence::report
