#include "vergence/report/margin_html.h"

#include <algorithm>
#include <cmath>

#include "vergence/report/html_page.h"
#include "vergence/report/page_parts.h"

namespace vergence::report {
namespace {

// The page's script: header, result, the perturbation's bars, the rig views with the region.
constexpr const char* kMarginScript = R"js(
const D = VG.data, R = D.region, AX = ['x', 'y', 'z'];
const header = VG.el('header', document.body);
VG.el('h1', header, D.title);
VG.el('p', header, 'vergence margin: ' + D.result + ' of ' + R.points.length + ' region points (' +
      R.description + ') under the family ' + D.family + ', ' + D.model + ' model');
const main = VG.el('main', document.body);
const top = VG.el('div', main, undefined, 'card');
VG.el('h2', top, 'Result');
const W = D.worst;
const rows = [['nominal margin (exact calibration)', VG.fmt(D.nominal_margin, 6)]];
if (D.rho_lo !== null) rows.push(['proved radius ρ_lo', VG.fmt(D.rho_lo, 6)]);
if (W) {
  rows.push(['worst perturbation: radius', VG.fmt(W.radius, 6) + ' (scaled units of the family)']);
  rows.push(['margin under it', VG.fmt(W.margin, 6)]);
  rows.push(['unstable points under it', W.unstable + ' of ' + R.points.length + ' (' +
             (100 * W.unstable / R.points.length).toFixed(1) + ' %)']);
} else {
  rows.push(['worst perturbation', 'none: the region stays stable up to the search limit']);
}
if (D.summary && D.summary.message) rows.push(['search', D.summary.message]);
VG.summary(top, rows).id = 'result';
VG.el('p', top, 'Region points drawn × are unstable. A point\'s margin: ' + (D.model === 'sampled'
    ? '1 − the largest root modulus of the sampled loop (> 0: stable)'
    : 'the smallest real part of the eigenvalues of M⁻¹ (1 at exact calibration, > 0: stable)') +
    '; −1 where the point is not seen.', 'note');

const plots = [];
if (W) {
  const card = VG.el('div', main, undefined, 'card');
  VG.el('h2', card, 'The worst perturbation');
  const row = VG.el('div', card, undefined, 'panels');
  // One chart per unit (degrees, metres, focal factors): each on its own scale.
  const units = [...new Set(W.parameters.map((p) => p.unit))];
  // Every chart's box first, so that each is drawn at its final width.
  const divs = units.map((unit, k) => {
    const div = VG.el('div', VG.el('div', row, undefined, 'panel'), undefined, 'plot');
    div.id = 'plot-perturbation-' + k;
    div.style.height = Math.max(200, 94 + 26 * W.parameters.filter((p) => p.unit === unit)
                                                  .length) + 'px';
    return div;
  });
  for (const [k, unit] of units.entries()) {
    const ps = W.parameters.filter((p) => p.unit === unit);
    const div = divs[k];
    const big = Math.max(1e-12, ...ps.map((p) => Math.abs(p.value)));
    plots.push(Plotly.react(div, [{type: 'bar', orientation: 'h',
        y: ps.map((p) => VG.esc(p.parameter)), x: ps.map((p) => p.value),
        marker: {color: ps.map((p) => p.value >= 0 ? '#2166ac' : '#b2182b')},
        text: ps.map((p) => VG.fmt(p.value, 4)), textposition: 'outside', cliponaxis: false,
        hoverinfo: 'text', hovertext: ps.map((p) => VG.esc(p.parameter + ': ' +
            VG.fmt(p.value, 6) + ' ' + p.unit + ' (scaled ' + VG.fmt(p.scaled, 6) + ', scale ' +
            VG.fmt(p.scale, 6) + ')'))}],
        {margin: {l: 10, r: 30, t: 34, b: 44}, hovermode: 'closest',
         yaxis: {type: 'category', autorange: 'reversed', automargin: true},
         xaxis: {title: {text: VG.esc(unit)}, zeroline: true, range: [-1.4 * big, 1.4 * big]}},
        VG.config));
  }
}

const card = VG.el('div', main, undefined, 'card');
VG.el('h2', card, 'The rig and the region');
const controls = VG.el('div', card, undefined, 'controls');
const cl = VG.el('label', controls, 'colour the points by ');
const colourSel = VG.el('select', cl);
colourSel.id = 'colour';
const fields = [['nominal', 'margin at the nominal calibration']];
if (W) fields.unshift(['worst', 'margin under the worst perturbation']);
for (const [k, t] of fields) VG.el('option', colourSel, t).value = k;
let magnify = {value: '1'};
if (W) {
  const ml = VG.el('label', controls, 'draw the perturbed cameras\' difference ×');
  magnify = VG.el('select', ml);
  magnify.id = 'magnify';
  for (const k of [1, 10, 30, 100, 300, 1000]) VG.el('option', magnify, String(k)).value = k;
  magnify.value = String(D.magnify);
}
const panelsDiv = VG.el('div', card, undefined, 'panels');
const views = D.problem === 'planar' ? [[0, 2, 'side']] : [[0, 1, 'top'], [0, 2, 'side']];
const divs = views.map(([h, v, name]) => {
  const d = VG.el('div', VG.el('div', panelsDiv, undefined, 'panel'), undefined, 'plot');
  d.id = 'plot-' + name;
  return d;
});

// The worst-perturbed cameras drawn at nominal + k (perturbed − nominal).
function magnified(k) {
  const lerp = (a, b) => a.map((x, i) => x + k * (b[i] - x));
  return D.cameras.worst.map((c, i) => {
    const n = D.cameras.nominal[i];
    return {name: c.name, centre: lerp(n.centre, c.centre), axis: lerp(n.axis, c.axis),
            corners: c.corners.map((q, j) => lerp(n.corners[j], q))};
  });
}
function axisTraces(cams, h, v, colour, legend) {  // cameras without frusta (planar)
  return cams.map((c, k) => ({type: 'scatter', mode: 'lines+markers+text',
      x: [c.centre[h], c.centre[h] + D.axis_length * c.axis[h]],
      y: [c.centre[v], c.centre[v] + D.axis_length * c.axis[v]], text: [VG.esc(c.name), ''],
      marker: {size: [9, 0], color: colour, symbol: 'square'}, line: {color: colour, width: 2},
      name: VG.esc(legend), legendgroup: legend, showlegend: k === 0, hoverinfo: 'skip',
      textposition: k % 2 ? 'top center' : 'bottom center'}));
}
function pointText(i) {
  const p = R.points[i];
  const lines = ['point (' + p.map((x) => VG.fmt(x, 6)).join(', ') + ') m',
                 'nominal margin ' + VG.fmt(R.nominal[i], 6)];
  if (W) {
    lines.push('worst-case margin ' + VG.fmt(R.worst[i], 6) +
               (R.worst[i] > 0 ? ' (stable)' : ' (unstable)'));
  }
  return lines.map(VG.esc).join('<br>');
}
function render() {
  const key = colourSel.value, values = R[key];
  const span = Math.max(1e-9, ...values.filter((x) => x !== null).map(Math.abs));
  // The lowest margins drawn last, on top of the others.
  const order = values.map((_, i) => i).sort((a, b) => values[b] - values[a]);
  const k = Number(magnify.value);
  const cams = W ? magnified(k) : [];
  return Promise.all(views.map(([h, v, name], n) => {
    let traces;
    const planar = D.problem === 'planar';
    traces = planar ? axisTraces(D.cameras.nominal, h, v, '#555', 'nominal cameras')
                    : frustumTraces2d(D.cameras.nominal, h, v, {colour: '#555',
                                      legend: 'nominal cameras'});
    if (W) {
      const legend = 'worst-perturbed cameras' + (k !== 1 ? ' (difference ×' + k + ')' : '');
      traces = traces.concat(planar ? axisTraces(cams, h, v, '#d7301f', legend)
          : frustumTraces2d(cams, h, v, {colour: '#d7301f', dash: 'dash', legend: legend,
                                         names: false}));
    }
    traces.push({type: 'scatter', mode: 'markers', x: order.map((i) => R.points[i][h]),
        y: order.map((i) => R.points[i][v]), customdata: order, name: 'region points',
        text: order.map(pointText), hoverinfo: 'text',
        marker: {size: order.map((i) => values[i] > 0 ? 9 : 12), color: order.map((i) => values[i]),
                 symbol: order.map((i) => values[i] > 0 ? 'circle' : 'x'),
                 // A break at 0: every unstable point red, every stable one blue.
                 colorscale: [[0, '#b2182b'], [0.5, '#f4a582'], [0.5, '#92c5de'],
                              [1, '#2166ac']], cmin: -span, cmax: span, line: {color: '#333', width: 0.5},
                 colorbar: {title: {text: VG.esc(fields.find((f) => f[0] === key)[1]),
                            side: 'right'}, len: 0.8}}});
    const layout = {title: {text: (name === 'top' ? 'top view' : 'side view') + ' (' + AX[h] +
                            AX[v] + ')', font: {size: 14}},
        margin: {l: 60, r: 20, t: 40, b: 50}, hovermode: 'closest',
        xaxis: {title: {text: AX[h] + ' [m]'}, zeroline: false},
        yaxis: {title: {text: AX[v] + ' [m]'}, zeroline: false, scaleanchor: 'x', scaleratio: 1},
        legend: {orientation: 'h', y: -0.15}};
    return Plotly.react(divs[n], traces, layout, VG.config);
  }));
}
colourSel.addEventListener('change', render);
if (W) magnify.addEventListener('change', render);
window.vergencePage.magnified = magnified;
Promise.all(plots.concat([render()])).then(() => {
  window.vergencePage.rendered_ms = performance.now();
  window.vergencePage.rendered = true;
});
)js";

// The planar problem's cameras: centres at x = ∓L/2, optical axes rotated by θ about y.
nlohmann::json PlanarCameras(const stability::PlanarCalibration& c) {
  nlohmann::json out = nlohmann::json::array();
  const double theta[2] = {c.theta1, c.theta2};
  for (int i = 0; i < 2; ++i) {
    out.push_back(
        {{"name", i == 0 ? "1" : "2"},
         {"centre", {PageRound((i == 0 ? -0.5 : 0.5) * c.baseline, 10), 0.0, 0.0}},
         {"axis", {PageRound(std::sin(theta[i]), 9), 0.0, PageRound(std::cos(theta[i]), 9)}},
         {"corners", nlohmann::json::array()}});
  }
  return out;
}

// The rig's cameras with frusta reaching just beyond the region's farthest point.
nlohmann::json RigCameras(const geometry::Rig& rig, const stability::Region& region) {
  nlohmann::json out = nlohmann::json::array();
  for (const geometry::Camera& cam : rig.cameras) {
    double depth = 0.05;
    for (const Eigen::Vector3d& r : region.points)
      depth = std::max(depth, 1.05 * cam.PointInCam(r).z());
    out.push_back(FrustumJson(cam, depth));
  }
  return out;
}

}  // namespace

std::string MarginHtml(const stability::MapProblem& base, const stability::Region& region,
                       const stability::PerturbationFamily& family,
                       const stability::MarginOptions& options, const MarginPageOptions& o) {
  const std::vector<double> nominal = stability::PointMargins(base, region, options);
  nlohmann::json d;
  d["format"] = "vergence.margin-page/1";
  d["title"] = o.title;
  d["summary"] = o.summary;
  d["problem"] = base.planar ? "planar" : "rig";
  d["model"] = options.model == stability::MarginModel::kSampled ? "sampled" : "continuous";
  d["family"] = family.spec;
  d["result"] = o.result;
  d["rho_lo"] = std::isnan(o.rho_lo) ? nlohmann::json() : nlohmann::json(o.rho_lo);
  double nominal_min = INFINITY;
  for (double m : nominal) nominal_min = std::min(nominal_min, m);
  d["nominal_margin"] = PageRound(nominal_min);
  nlohmann::json points = nlohmann::json::array();
  std::vector<double> nominal_r, worst_r;
  for (const Eigen::Vector3d& r : region.points) {
    points.push_back({PageRound(r.x(), 10), PageRound(r.y(), 10), PageRound(r.z(), 10)});
  }
  for (double m : nominal) nominal_r.push_back(PageRound(m));
  d["region"] = {{"description", region.description}, {"points", points}, {"nominal", nominal_r}};
  double extent = 0;  // the planar axes' drawn length: a third of the region's distance
  for (const Eigen::Vector3d& r : region.points) extent = std::max(extent, r.norm());
  d["axis_length"] = PageRound(std::max(0.1, extent / 3));
  const stability::MapProblem worst =
      o.worst_p.empty() ? base : stability::ApplyFamily(family, o.worst_p, base);
  if (base.planar) {
    d["cameras"] = {{"nominal", PlanarCameras(base.planar_problem.estimate)},
                    {"worst", PlanarCameras(worst.planar_problem.truth)}};
  } else {
    d["cameras"] = {{"nominal", RigCameras(base.estimate, region)},
                    {"worst", RigCameras(worst.truth, region)}};
  }
  d["worst"] = nullptr;
  d["magnify"] = 1;
  if (!o.worst_p.empty()) {
    const std::vector<double> m = stability::PointMargins(worst, region, options);
    double lowest = INFINITY;
    int unstable = 0;
    for (double v : m) {
      worst_r.push_back(PageRound(v));
      lowest = std::min(lowest, v);
      unstable += !(v > 0);
    }
    d["region"]["worst"] = worst_r;
    nlohmann::json params = nlohmann::json::array();
    for (int k = 0; k < family.Dim() && k < static_cast<int>(o.worst_p.size()); ++k) {
      params.push_back(
          {{"parameter", family.names[k]},
           {"scaled", PageRound(o.worst_p[k])},
           {"scale", family.scales[k]},
           {"value", PageRound(family.scales[k] * o.worst_p[k])},
           {"unit", family.units[k] == "factor" ? "relative focal change" : family.units[k]}});
    }
    d["worst"] = {{"radius", PageRound(o.worst_radius)},
                  {"margin", PageRound(lowest)},
                  {"unstable", unstable},
                  {"parameters", params}};
    // A perturbation of degrees and millimetres is invisible at the rig's scale: start with
    // its difference drawn magnified, the largest camera change at most about 5 % of a frustum.
    if (!base.planar) {
      double moved = 0, span = 0;
      for (size_t i = 0; i < base.estimate.cameras.size(); ++i) {
        const auto& n = d["cameras"]["nominal"][i];
        const auto& w = d["cameras"]["worst"][i];
        for (size_t c = 0; c < n["corners"].size(); ++c) {
          for (int a = 0; a < 3; ++a) {
            moved = std::max(moved, std::abs(w["corners"][c][a].get<double>() -
                                             n["corners"][c][a].get<double>()));
            span = std::max(
                span, std::abs(n["corners"][c][a].get<double>() - n["centre"][a].get<double>()));
          }
        }
      }
      int k = 1;
      for (int f : {10, 30, 100, 300, 1000}) {
        if (moved > 0 && moved * f <= 0.05 * span) k = f;
      }
      d["magnify"] = k;
    }
  }
  return HtmlPage(o.title, d, std::string(kFrustumScript) + kMarginScript);
}

}  // namespace vergence::report
