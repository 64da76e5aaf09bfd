#include "vergence/report/map_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "vergence/control/point_status.h"
#include "vergence/report/html_page.h"
#include "vergence/stability/certify.h"
#include "vergence/stability/discrete.h"
#include "vergence/util/error.h"

namespace vergence::report {
namespace {

// `v` rounded to `digits` significant digits (the page shows at most five; the JSON then
// holds the short decimal form). NaN stays NaN (null in the JSON).
double Round(double v, int digits = 6) {
  if (!std::isfinite(v)) return v;
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return std::strtod(buf, nullptr);
}

// The indices 0, s, 2s, ... of an axis of n samples.
std::vector<int> Kept(int n, int stride) {
  std::vector<int> k;
  for (int i = 0; i < n; i += stride) k.push_back(i);
  return k;
}

nlohmann::json AxisJson(const GridAxis& a) { return {{"min", a.min}, {"max", a.max}, {"n", a.n}}; }

// A symmetric colour range about `centre` from the 5th and 95th percentiles of the finite
// values (a few points near a singularity would otherwise wash the scale out).
double SpreadAbout(std::vector<double> v, double centre) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return 1.0;
  std::sort(v.begin(), v.end());
  const double lo = v[static_cast<size_t>(0.05 * (v.size() - 1))];
  const double hi = v[static_cast<size_t>(0.95 * (v.size() - 1))];
  const double s = std::max(std::abs(lo - centre), std::abs(hi - centre));
  return s > 0 ? s : 1.0;
}

// The page's script: builds the header, the field selector, one heat map per plane (three
// with sliders for a volume) and the hover text, from VG.data.
constexpr const char* kMapScript = R"js(
const D = VG.data;
const AX = ['x', 'y', 'z'];
const nx = D.display.x.length, ny = D.display.y.length, nz = D.display.z.length;
const idx = (i, j, k) => (k * ny + j) * nx + i;
const header = VG.el('header', document.body);
VG.el('h1', header, D.title);
VG.el('p', header, 'vergence stability map: ' + D.full_points.toLocaleString('en') +
      ' points on ' + AX.filter((a) => D.grid[a].n > 1).map((a) => a + ' ' +
      D.grid[a].min + '…' + D.grid[a].max + ' m (' + D.grid[a].n + ')').join(', '));
const main = VG.el('main', document.body);
if (D.display.decimated) {
  const n = VG.el('div', main, undefined, 'note');
  n.id = 'decimation-note';
  VG.el('span', n, 'Shown decimated: every ' + D.display.stride + ' samples along each axis (' +
        D.display.points.toLocaleString('en') + ' of ' + D.full_points.toLocaleString('en') +
        ' points). The full map: ');
  const a = VG.el('a', n, D.csv);
  a.href = './' + D.csv.split('/').map(encodeURIComponent).join('/');
  a.id = 'full-csv';
}
const top = VG.el('div', main, undefined, 'card');
VG.el('h2', top, 'Summary');
const S = D.summary || {};
const pct = (a, b) => b ? (100 * a / b).toFixed(2) + ' %' : '–';
const rows = [['points', String(S.points)], ['valid (M defined)', String(S.valid_points)],
              ['stable (continuous)', S.stable_points + ' (' + pct(S.stable_points, S.points) + ')']];
if (S.visible_points !== undefined) {
  rows.push(['visible', S.visible_points + ' (' + S.visibility.test + ')']);
}
if (S.sampled) {
  rows.push(['stable (sampled)', S.sampled.stable_points + ' (' +
             pct(S.sampled.stable_points, S.points) + '), T = ' + S.sampled.period +
             ' s, d = ' + S.sampled.delay + ', k = ' + S.sampled.gain]);
}
if (S.probability) {
  rows.push(['P(stable)', 'mean ' + VG.fmt(S.probability.mean_p_stable, 4) + ' over ' +
             S.probability.samples + ' draws from ' + S.probability.covariance_file]);
}
if (S.certified) {
  rows.push(['certified', Object.entries(S.certified.cells || {}).map(([k, v]) => k + ' ' + v)
             .join(', ')]);
}
VG.summary(top, rows);
const card = VG.el('div', main, undefined, 'card');
const controls = VG.el('div', card, undefined, 'controls');
const fl = VG.el('label', controls, 'colour by ');
const select = VG.el('select', fl);
select.id = 'field';
for (const f of D.fields) {
  const o = VG.el('option', select, f.label);
  o.value = f.key;
}
select.value = D.primary;
const fieldOf = (key) => D.fields.find((f) => f.key === key);

// The hover text of one point.
function pointText(p) {
  const lines = [];
  lines.push(AX.map((a, k) => a + ' = ' + VG.fmt([D.display.x, D.display.y, D.display.z][k][
      [p % nx, Math.floor(p / nx) % ny, Math.floor(p / (nx * ny))][k]], 6) + ' m').join(', '));
  if (D.valid[p]) {
    const e = [];
    for (let k = 0; k < D.dim; ++k) {
      const re = D.eig[p * 2 * D.dim + 2 * k], im = D.eig[p * 2 * D.dim + 2 * k + 1];
      e.push(VG.fmt(re) + (im ? (im > 0 ? ' + ' : ' − ') + VG.fmt(Math.abs(im)) + 'i' : ''));
    }
    lines.push('eigenvalues of M: ' + e.join(', '));
    lines.push(D.stable[p] ? 'stable (continuous)' : 'unstable (continuous)');
  } else {
    lines.push('M undefined');
  }
  lines.push('reason: ' + D.reasons[D.reason[p]]);
  if (D.visible) lines.push('visible: ' + (D.visible[p] ? 'yes' : 'no'));
  if (D.max_root_modulus && D.valid[p]) {
    lines.push('max |root| (sampled): ' + VG.fmt(D.max_root_modulus[p]) + ', ' +
               D.dampings[D.damping[p]] + (D.disc_stable[p] ? '' : ' (unstable)'));
  }
  for (const f of D.fields) {
    if (f.probability) lines.push(f.label + ': ' + VG.fmt(f.values[p], 4));
  }
  if (D.certified) lines.push('certified: ' + D.certified_labels[D.certified[p]]);
  return lines.map(VG.esc).join('<br>');
}

// Planes: [h, v, fixed axis]; a volume gets all three with a slider on the fixed one.
const varying = [0, 1, 2].filter((a) => D.grid[AX[a]].n > 1);
let planes;
if (D.volume && varying.length === 3) {
  planes = [[0, 1, 2], [0, 2, 1], [1, 2, 0]];
} else {
  const hv = varying.length >= 2 ? varying.slice(0, 2) : (D.dim === 2 ? [0, 2] : [0, 1]);
  planes = [[hv[0], hv[1], 3 - hv[0] - hv[1]]];
}
const coords = [D.display.x, D.display.y, D.display.z];
const panelsDiv = VG.el('div', card, undefined, 'panels');
const panels = [];

function colourOf(f) {
  if (f.kind === 'categorical') {
    const n = f.categories.length, cs = [];
    f.colours.forEach((c, k) => { cs.push([k / n, c]); cs.push([(k + 1) / n, c]); });
    return {colorscale: cs, zmin: -0.5, zmax: n - 0.5, colorbar: {
      title: {text: VG.esc(f.label), side: 'right'}, tickvals: f.categories.map((_, k) => k),
      ticktext: f.categories.map(VG.esc), len: 0.9}};
  }
  return {colorscale: f.colorscale, zmin: f.vmin, zmax: f.vmax,
          colorbar: {title: {text: VG.esc(f.label), side: 'right'}, len: 0.9}};
}

function cameraTraces(h, v) {
  const tr = [];
  const span = Math.max(coords[h][coords[h].length - 1] - coords[h][0],
                        coords[v][coords[v].length - 1] - coords[v][0]) || 1;
  D.cameras.forEach((c, k) => {
    const p = [c.centre[h], c.centre[v]], a = [c.axis[h], c.axis[v]];
    const n = Math.hypot(a[0], a[1]);
    const len = 0.12 * span;
    const end = n > 1e-9 ? [p[0] + len * a[0] / n, p[1] + len * a[1] / n] : p;
    tr.push({type: 'scatter', mode: 'lines+markers+text', x: [p[0], end[0]], y: [p[1], end[1]],
             line: {color: '#222', width: 2}, marker: {size: [11, 0], color: '#222',
             symbol: 'square'}, text: [VG.esc(c.name), ''],
             // Alternate sides, so that cameras projected onto one place keep both labels.
             textposition: k % 2 ? 'top center' : 'bottom center',
             textfont: {size: 12, color: '#111'}, name: VG.esc('camera ' + c.name),
             hovertext: [VG.esc('camera ' + c.name + ': centre (' +
                                c.centre.map((x) => VG.fmt(x, 4)).join(', ') + ') m'), ''],
             hoverinfo: 'text', showlegend: false, cliponaxis: false});
  });
  return tr;
}

function boundTraces(h, v) {
  if (!D.bound || h !== D.bound_axes[0] || v !== D.bound_axes[1]) return [];
  return D.bound.map((line, k) => ({type: 'scatter', mode: 'lines', x: line.map((q) => q[0]),
      y: line.map((q) => q[1]), line: {color: '#111', width: 2, dash: 'dash'},
      name: VG.esc(D.bound_label), showlegend: k === 0, hoverinfo: 'skip'}));
}

function render(panel) {
  const f = fieldOf(select.value);
  const [h, v, w] = panel.plane;
  const at = panel.slider ? Number(panel.slider.value) : 0;
  const z = [], text = [];
  for (let j = 0; j < coords[v].length; ++j) {
    const zr = [], tr = [];
    for (let i = 0; i < coords[h].length; ++i) {
      const ijk = [0, 0, 0];
      ijk[h] = i; ijk[v] = j; ijk[w] = at;
      const p = idx(ijk[0], ijk[1], ijk[2]);
      zr.push(f.values[p]);
      tr.push(pointText(p));
    }
    z.push(zr);
    text.push(tr);
  }
  const heat = Object.assign({type: 'heatmap', x: coords[h], y: coords[v], z: z, text: text,
      hoverinfo: 'text', hoverongaps: false, name: VG.esc(f.label)}, colourOf(f));
  const traces = [heat].concat(boundTraces(h, v), cameraTraces(h, v));
  const title = planes.length > 1 ? AX[h] + AX[v] + ' slice at ' + AX[w] + ' = ' +
      VG.fmt(coords[w][at], 5) + ' m' : VG.esc(D.plane_title || '');
  const layout = {title: {text: title, font: {size: 14}}, margin: {l: 60, r: 20, t: 40, b: 50},
      xaxis: {title: {text: AX[h] + ' [m]'}, zeroline: false, constrain: 'domain'},
      yaxis: {title: {text: AX[v] + ' [m]'}, zeroline: false, scaleanchor: 'x', scaleratio: 1,
              constrain: 'domain'},
      legend: {orientation: 'h', y: -0.15}, plot_bgcolor: '#e6e6e6', hovermode: 'closest'};
  if (panel.label) {
    panel.label.textContent = AX[w] + ' = ' + VG.fmt(coords[w][at], 5) + ' m (' + (at + 1) +
        ' of ' + coords[w].length + ')';
  }
  return Plotly.react(panel.div, traces, layout, VG.config);
}

for (const plane of planes) {
  const box = VG.el('div', panelsDiv, undefined, 'panel');
  const panel = {plane: plane, name: AX[plane[0]] + AX[plane[1]]};
  if (planes.length > 1) {
    const c = VG.el('div', box, undefined, 'controls');
    const l = VG.el('label', c, AX[plane[2]] + ' ');
    panel.slider = VG.el('input', l);
    panel.slider.type = 'range';
    panel.slider.min = 0;
    panel.slider.max = coords[plane[2]].length - 1;
    panel.slider.value = Math.floor((coords[plane[2]].length - 1) / 2);
    panel.slider.id = 'slider-' + AX[plane[2]];
    panel.label = VG.el('span', l);
    panel.slider.addEventListener('input', () => render(panel));
  }
  panel.div = VG.el('div', box, undefined, 'plot');
  panel.div.id = 'plot-' + panel.name;
  panels.push(panel);
}
select.addEventListener('change', () => panels.forEach(render));
window.vergencePage.panels = panels;
window.vergencePage.index = idx;
Promise.all(panels.map(render)).then(() => {
  window.vergencePage.rendered_ms = performance.now();
  window.vergencePage.rendered = true;
});
)js";

}  // namespace

int MapPageStride(const stability::StabilityMap& map, int64_t max_display_points) {
  const int64_t n = map.Points();
  if (max_display_points <= 0 || n <= max_display_points) return 1;
  int varying = (map.x.n > 1) + (map.y.n > 1) + (map.z.n > 1);
  int s =
      std::max(1, static_cast<int>(std::floor(std::pow(static_cast<double>(n) / max_display_points,
                                                       1.0 / std::max(1, varying)))));
  auto kept = [&](int stride) {
    return static_cast<int64_t>((map.x.n + stride - 1) / stride) *
           ((map.y.n + stride - 1) / stride) * ((map.z.n + stride - 1) / stride);
  };
  while (kept(s) > max_display_points) ++s;
  return s;
}

std::vector<MapPageCamera> MapPageCameras(const geometry::Rig& rig) {
  std::vector<MapPageCamera> out;
  for (const geometry::Camera& c : rig.cameras) {
    const Eigen::Vector3d a = c.OpticalAxis();
    out.push_back({c.name, {c.c.x(), c.c.y(), c.c.z()}, {a.x(), a.y(), a.z()}});
  }
  return out;
}

MapPageOptions MapPageFromFigure(const MapFigureOptions& figure,
                                 const stability::MapProblem& problem) {
  MapPageOptions o;
  o.title = figure.title;
  o.bound = figure.bound;
  o.bound_label = figure.bound_label;
  if (!problem.planar) {
    o.cameras = MapPageCameras(problem.truth);
  } else {
    for (const FigureCamera& c : figure.cameras) {  // the x–z plane of the planar problem
      o.cameras.push_back({c.name, {c.centre[0], 0.0, c.centre[1]}, {c.axis[0], 0.0, c.axis[1]}});
    }
  }
  return o;
}

std::string RelativeHref(const std::string& page, const std::string& target) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::absolute(fs::path(page)).parent_path();
  return fs::absolute(fs::path(target)).lexically_normal().lexically_relative(dir).generic_string();
}

std::string MapHtml(const stability::StabilityMap& map, const MapPageOptions& o) {
  VERGENCE_CHECK(!map.eig.empty() || map.Points() == 0, "the map page needs eigenvalues");
  const int stride = MapPageStride(map, o.max_display_points);
  if (stride > 1 && o.csv_href.empty()) {
    throw InputError(Parameter{"csv"},
                     "a decimated map page links the full CSV: give the CSV file beside it");
  }
  const std::vector<int> kx = Kept(map.x.n, stride), ky = Kept(map.y.n, stride),
                         kz = Kept(map.z.n, stride);
  std::vector<int64_t> points;
  points.reserve(kx.size() * ky.size() * kz.size());
  for (int k : kz) {
    for (int j : ky) {
      for (int i : kx) points.push_back(map.Index(i, j, k));
    }
  }
  auto values = [&](const GridAxis& a, const std::vector<int>& kept) {
    std::vector<double> v;
    for (int i : kept) {
      const double x = a.Value(i);  // a sample a rounding error off 0 is 0
      v.push_back(std::abs(x) <= 1e-12 * (std::abs(a.min) + std::abs(a.max)) ? 0.0 : Round(x, 10));
    }
    return v;
  };
  nlohmann::json d;
  d["format"] = "vergence.map-page/1";
  d["title"] = o.title;
  d["grid"] = {{"x", AxisJson(map.x)}, {"y", AxisJson(map.y)}, {"z", AxisJson(map.z)}};
  d["volume"] = map.x.n > 1 && map.y.n > 1 && map.z.n > 1;
  d["dim"] = map.dim;
  d["full_points"] = map.Points();
  d["display"] = {{"x", values(map.x, kx)}, {"y", values(map.y, ky)},  {"z", values(map.z, kz)},
                  {"stride", stride},       {"points", points.size()}, {"decimated", stride > 1}};
  d["csv"] = o.csv_href;
  d["summary"] = o.summary;
  std::vector<int> valid, stable, reason, visible;
  std::vector<double> eig, min_re, stable_value;
  for (int64_t p : points) {
    valid.push_back(map.valid[p]);
    stable.push_back(map.stable[p]);
    reason.push_back(map.reason.empty() ? (map.valid[p] ? 0 : 1) : map.reason[p]);
    if (map.HasVisibility()) visible.push_back(map.visible[p]);
    for (int k = 0; k < map.dim; ++k) {
      const std::complex<double> e = map.eig[p * map.dim + k];
      eig.push_back(map.valid[p] ? Round(e.real()) : NAN);
      eig.push_back(map.valid[p] ? Round(e.imag()) : NAN);
    }
    min_re.push_back(map.valid[p] ? Round(map.MinRealEigenvalue(p)) : NAN);
    stable_value.push_back(map.valid[p] ? map.stable[p] : NAN);
  }
  d["valid"] = valid;
  d["stable"] = stable;
  d["reason"] = reason;
  nlohmann::json reasons = nlohmann::json::array();
  for (int k = 0; k < control::kPointStatusCount; ++k) {
    reasons.push_back(control::ToString(static_cast<control::PointStatus>(k)));
  }
  d["reasons"] = reasons;
  if (map.HasVisibility()) d["visible"] = visible;
  d["eig"] = eig;
  // The fields the map can be coloured by: red where the loop is unstable, blue where stable.
  const nlohmann::json red_blue = {{0, "#b2182b"}, {0.5, "#f7f7f7"}, {1, "#2166ac"}};
  const nlohmann::json blue_red = {{0, "#2166ac"}, {0.5, "#f7f7f7"}, {1, "#b2182b"}};
  nlohmann::json fields = nlohmann::json::array();
  const double spread = SpreadAbout(min_re, 0.0);
  fields.push_back({{"key", "min_real_eig"},
                    {"label", "smallest Re λ of M"},
                    {"kind", "diverging"},
                    {"colorscale", red_blue},
                    {"vmin", -spread},
                    {"vmax", spread},
                    {"values", min_re}});
  fields.push_back({{"key", "stable"},
                    {"label", "stable (continuous)"},
                    {"kind", "categorical"},
                    {"categories", {"unstable", "stable"}},
                    {"colours", {"#d6604d", "#4393c3"}},
                    {"values", stable_value}});
  std::string primary = "min_real_eig";
  if (map.HasSampled()) {
    std::vector<double> root;
    std::vector<int> damping, disc;
    for (int64_t p : points) {
      root.push_back(Round(map.max_root_modulus[p]));
      damping.push_back(map.damping[p]);
      disc.push_back(map.disc_stable[p]);
    }
    d["max_root_modulus"] = root;
    d["damping"] = damping;
    d["disc_stable"] = disc;
    d["dampings"] = {stability::ToString(stability::Damping::kOverdamped),
                     stability::ToString(stability::Damping::kUnderdamped),
                     stability::ToString(stability::Damping::kUnstable)};
    const double s = std::min(SpreadAbout(root, 1.0), 1.0);
    fields.push_back({{"key", "max_root_modulus"},
                      {"label", "max |root| of the sampled loop"},
                      {"kind", "diverging"},
                      {"colorscale", blue_red},
                      {"vmin", 1 - s},
                      {"vmax", 1 + s},
                      {"values", root}});
    primary = "max_root_modulus";
  }
  for (const ExtraColumn& c : o.probability) {
    VERGENCE_CHECK(static_cast<int64_t>(c.values.size()) == map.Points(), "probability size");
    std::vector<double> v;
    for (int64_t p : points) v.push_back(Round(c.values[p], 5));
    fields.push_back({{"key", c.name},
                      {"label", c.name == "p_disc_stable" ? "P(stable), sampled" : "P(stable)"},
                      {"kind", "probability"},
                      {"probability", true},
                      {"colorscale", "Viridis"},
                      {"vmin", 0},
                      {"vmax", 1},
                      {"values", v}});
    if (primary != "p_stable" || c.name == "p_disc_stable") primary = c.name;
    if (!map.HasSampled() && c.name == "p_stable") primary = c.name;
  }
  if (o.certified) {
    VERGENCE_CHECK(static_cast<int64_t>(o.certified->size()) == map.Points(), "certified size");
    std::vector<int> label;
    std::vector<double> value;
    nlohmann::json names = nlohmann::json::array();
    for (int k = 0; k < stability::kCellLabelCount; ++k) {
      names.push_back(stability::ToString(static_cast<stability::CellLabel>(k)));
    }
    for (int64_t p : points) {
      label.push_back((*o.certified)[p]);
      value.push_back((*o.certified)[p]);
    }
    d["certified"] = label;
    d["certified_labels"] = names;
    fields.push_back({{"key", "certified"},
                      {"label", "certified cell"},
                      {"kind", "categorical"},
                      {"categories", names},
                      {"colours", {"#f2d36b", "#2166ac", "#b2182b", "#bdbdbd"}},
                      {"values", value}});
    primary = "certified";
  }
  d["fields"] = fields;
  d["primary"] = primary;
  nlohmann::json cameras = nlohmann::json::array();
  for (const MapPageCamera& c : o.cameras) {
    cameras.push_back({{"name", c.name}, {"centre", c.centre}, {"axis", c.axis}});
  }
  d["cameras"] = cameras;
  if (!o.bound.empty()) {
    nlohmann::json lines = nlohmann::json::array();
    for (const auto& line : o.bound) {
      nlohmann::json l = nlohmann::json::array();
      for (const auto& q : line) l.push_back({Round(q[0], 7), Round(q[1], 7)});
      lines.push_back(l);
    }
    d["bound"] = lines;
    d["bound_axes"] = o.bound_axes;
    d["bound_label"] = o.bound_label;
  }
  return HtmlPage(o.title, d, kMapScript);
}

}  // namespace vergence::report
