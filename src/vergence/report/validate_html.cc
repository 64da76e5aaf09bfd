#include "vergence/report/validate_html.h"

#include <algorithm>
#include <cmath>

#include "vergence/report/html_page.h"
#include "vergence/report/page_parts.h"
#include "vergence/util/error.h"

namespace vergence::report {
namespace {

// The page's script: the header, the confusion matrices (tallied from the points), the map
// with the points over it, the filter and the prediction selector, the hover text of a point
// and the paths of the selected point's runs.
constexpr const char* kValidateScript = R"js(
const D = VG.data, P = D.points, OBS = D.observed_labels, AX = ['x', 'y', 'z'];
const MODELS = ['continuous', 'sampled'];
const OBS_COLOUR = ['#1b7837', '#e08214', '#111111', '#762a83'];
const n = P.x.length;
const header = VG.el('header', document.body);
VG.el('h1', header, D.title);
const S = D.summary || {};
VG.el('p', header, 'vergence validate: ' + n + ' map points × ' + D.offsets + ' runs from ' +
      VG.fmt(1e3 * D.offset_m, 4) + ' mm away, ' + VG.fmt(D.duration_s, 4) + ' s each; T = ' +
      S.period + ' s, delay ' + S.delay + ' samples, gain ' + S.gain + ', ' + S.robot + ' robot');
const main = VG.el('main', document.body);
const coord = (i) => [P.x[i], P.y[i], P.z[i]];
const stableOf = (model, i) => P[model + '_stable'][i] === 1;
const agrees = (model, i) => stableOf(model, i) ? P.observed[i] === 0
                                                : P.observed[i] === 1 || P.observed[i] === 2;

// The confusion matrices: rows predicted stable / unstable, columns the outcomes.
const tables = VG.el('div', main, undefined, 'card');
VG.el('h2', tables, 'Predictions against the servo runs');
const tablesRow = VG.el('div', tables, undefined, 'panels');
window.vergencePage.confusion = {};
for (const model of MODELS) {
  for (const subset of ['all', 'away']) {
    const counts = [[0, 0, 0, 0], [0, 0, 0, 0]];
    let agreeing = 0, total = 0;
    for (let i = 0; i < n; ++i) {
      if (subset === 'away' && P['near_' + model][i]) continue;
      counts[stableOf(model, i) ? 0 : 1][P.observed[i]] += 1;
      agreeing += agrees(model, i);
      ++total;
    }
    window.vergencePage.confusion[model + '_' + subset] = {counts, agreeing, total};
    const box = VG.el('div', tablesRow, undefined, 'panel confusion');
    VG.el('h3', box, model + ' prediction, ' + (subset === 'all' ? 'all points'
        : 'away from its boundary') + ': ' + (total ? (100 * agreeing / total).toFixed(1) +
        ' % agree (' + agreeing + ' of ' + total + ')' : 'no points'));
    const t = VG.el('table', box, undefined, 'confusion');
    t.id = 'confusion-' + model + '-' + subset;
    const hr = VG.el('tr', t);
    VG.el('th', hr, '');
    OBS.forEach((o) => VG.el('th', hr, o));
    ['predicted stable', 'predicted unstable'].forEach((name, p) => {
      const tr = VG.el('tr', t);
      VG.el('th', tr, name);
      counts[p].forEach((c, o) => {
        const good = p === 0 ? o === 0 : o === 1 || o === 2;
        VG.el('td', tr, String(c), c === 0 ? 'zero' : good ? 'agree' : 'disagree');
      });
    });
  }
}

// The map and the points.
const card = VG.el('div', main, undefined, 'card');
const controls = VG.el('div', card, undefined, 'controls');
const ml = VG.el('label', controls, 'prediction ');
const modelSel = VG.el('select', ml);
modelSel.id = 'model';
MODELS.forEach((m) => { VG.el('option', modelSel, m).value = m; });
modelSel.value = D.primary;
const fl = VG.el('label', controls, 'show ');
const filterSel = VG.el('select', fl);
filterSel.id = 'filter';
[['all', 'all points'], ['agree', 'agreeing points'], ['disagree', 'disagreeing points']]
  .forEach(([v, t]) => { VG.el('option', filterSel, t).value = v; });
const shownNote = VG.el('span', controls);
shownNote.id = 'shown-count';
const M = D.map;
const h = M ? M.h : 0, v = M ? M.v : 1;
if (!M) {
  VG.el('div', card, 'A volume: the points are shown projected onto the ' + AX[h] + AX[v] +
        ' plane, without the map.', 'note');
} else if (M.decimated) {
  const note = VG.el('div', card, undefined, 'note');
  note.id = 'decimation-note';
  VG.el('span', note, 'The map is drawn decimated: every ' + M.stride + ' samples along each ' +
        'axis (the validation points are all shown). The full map: ');
  const a = VG.el('a', note, M.csv);
  a.href = './' + M.csv.split('/').map(encodeURIComponent).join('/');
  a.id = 'full-csv';
}
const panels = VG.el('div', card, undefined, 'panels');
const mapDiv = VG.el('div', VG.el('div', panels, undefined, 'panel map'), undefined, 'plot');
mapDiv.id = 'plot-map';
const runsBox = VG.el('div', panels, undefined, 'panel runs');
const selected = VG.el('div', runsBox, undefined, 'note');
selected.id = 'selected-point';
const distDiv = VG.el('div', runsBox, undefined, 'plot half');
distDiv.id = 'plot-distance';
const pathDiv = VG.el('div', runsBox, undefined, 'plot half');
pathDiv.id = 'plot-path';

const mm = (x) => VG.fmt(1e3 * x, 4);
function pointText(i, model) {
  const lines = ['point (' + coord(i).map((x) => VG.fmt(x, 6)).join(', ') + ') m'];
  lines.push(MODELS.map((m) => m + ': ' + (stableOf(m, i) ? 'stable' : 'unstable') +
                        (P['near_' + m][i] ? ' (near its boundary)' : '')).join('; '));
  lines.push('observed: ' + OBS[P.observed[i]] + ' (' + (agrees(model, i) ? 'agrees' : 'disagrees') +
             ' with the ' + model + ' prediction)');
  P.runs[i].forEach((r, k) => {
    lines.push('run ' + (k + 1) + ': ' + OBS[r.observed] + ', final error ' +
               mm(r.final_error_m) + ' mm, settling ' + (r.settling_time_s === null ? '–'
               : VG.fmt(r.settling_time_s, 4) + ' s') + ', ' + r.steps + ' frames');
    lines.push('    from (' + r.start.map((s, a) => mm(s - coord(i)[a])).join(', ') +
               ') mm off, max speed ' + mm(r.max_speed_m_s) + ' mm/s, ' + r.reversals +
               ' reversals');
  });
  return lines.map(VG.esc).join('<br>');
}

function mapTraces(model) {
  if (!M) return [];
  const z = [], text = [];
  for (let j = 0; j < M.y.length; ++j) {
    const zr = [], tr = [];
    for (let k = 0; k < M.x.length; ++k) {
      const c = j * M.x.length + k;
      zr.push(M[model][c]);
      tr.push(VG.esc(AX[h] + ' = ' + VG.fmt(M.x[k], 6) + ' m, ' + AX[v] + ' = ' +
                     VG.fmt(M.y[j], 6) + ' m: ' + (M[model][c] === null ? 'M undefined'
                     : model + ' prediction ' + (M[model][c] ? 'stable' : 'unstable'))));
    }
    z.push(zr);
    text.push(tr);
  }
  return [{type: 'heatmap', x: M.x, y: M.y, z: z, text: text, hoverinfo: 'text', zmin: 0, zmax: 1,
           hoverongaps: false, name: VG.esc(model + ' prediction'),
           colorscale: [[0, '#f4b6a6'], [0.5, '#f4b6a6'], [0.5, '#b6d3ea'], [1, '#b6d3ea']],
           colorbar: {title: {text: VG.esc(model + ' prediction'), side: 'right'}, len: 0.6,
                      tickvals: [0.25, 0.75], ticktext: ['unstable', 'stable'], y: 0.7}}];
}

let current = 0;
function shownPoints(model) {
  const keep = [];
  for (let i = 0; i < n; ++i) {
    const a = agrees(model, i);
    if (filterSel.value === 'all' || (filterSel.value === 'agree') === a) keep.push(i);
  }
  return keep;
}

function pointTraces(model, keep) {
  return OBS.map((label, o) => {
    const ids = keep.filter((i) => P.observed[i] === o);
    return {type: 'scatter', mode: 'markers', x: ids.map((i) => coord(i)[h]),
            y: ids.map((i) => coord(i)[v]), customdata: ids, name: VG.esc(label),
            text: ids.map((i) => pointText(i, model)), hoverinfo: 'text',
            hoverlabel: {align: 'left'},
            marker: {color: OBS_COLOUR[o], size: ids.map((i) => agrees(model, i) ? 8 : 12),
                     symbol: ids.map((i) => agrees(model, i) ? 'circle' : 'x'),
                     line: {color: '#fff', width: 1}}};
  });
}

function cameraTraces() {
  return D.cameras.map((c, k) => ({type: 'scatter', mode: 'markers+text', x: [c.centre[h]],
      y: [c.centre[v]], marker: {size: 10, color: '#222', symbol: 'square'},
      text: [VG.esc(c.name)], textposition: k % 2 ? 'top center' : 'bottom center',
      showlegend: false, cliponaxis: false, hoverinfo: 'text',
      hovertext: [VG.esc('camera ' + c.name + ': centre (' +
                         c.centre.map((x) => VG.fmt(x, 4)).join(', ') + ') m')]}));
}

function renderMap() {
  const model = modelSel.value;
  const keep = shownPoints(model);
  shownNote.textContent = keep.length + ' of ' + n + ' points shown';
  const traces = mapTraces(model).concat(pointTraces(model, keep));
  if (M) traces.push(...cameraTraces());
  const layout = {title: {text: VG.esc(model + ' prediction and what the runs did (×: disagrees)'),
                          font: {size: 14}, x: 0.01, xanchor: 'left'},
      margin: {l: 60, r: 20, t: 40, b: 50}, hovermode: 'closest', plot_bgcolor: M ? '#d9d9d9' : '#fff',
      xaxis: {title: {text: AX[h] + ' [m]'}, zeroline: false, constrain: 'domain'},
      yaxis: {title: {text: AX[v] + ' [m]'}, zeroline: false, scaleanchor: 'x', scaleratio: 1,
              constrain: 'domain'},
      legend: {orientation: 'h', y: -0.15, title: {text: 'observed: '}}};
  if (M) {
    layout.xaxis.range = [M.x[0], M.x[M.x.length - 1]];
    layout.yaxis.range = [M.y[0], M.y[M.y.length - 1]];
  }
  return Plotly.react(mapDiv, traces, layout, VG.config);
}

function renderRuns(i) {
  current = i;
  const runs = P.runs[i];
  selected.textContent = 'Runs from point (' + coord(i).map((x) => VG.fmt(x, 6)).join(', ') +
      ') m: observed ' + OBS[P.observed[i]] + '; continuous ' +
      (stableOf('continuous', i) ? 'stable' : 'unstable') + ', sampled ' +
      (stableOf('sampled', i) ? 'stable' : 'unstable') + '. Click another point to see its runs.';
  const dist = [], path = [];
  runs.forEach((r, k) => {
    const d = r.e.map((e) => 1e3 * Math.hypot(e[0], e[1], e[2]));
    const name = VG.esc('run ' + (k + 1) + ': ' + OBS[r.observed]);
    dist.push({type: 'scatter', mode: 'lines', x: r.t, y: d, name: name,
               line: {color: OBS_COLOUR[r.observed], width: 2, dash: k % 2 ? 'dot' : 'solid'},
               text: r.t.map((t, s) => VG.esc('run ' + (k + 1) + ', t = ' + VG.fmt(t, 5) +
                                              ' s: ' + VG.fmt(d[s], 5) + ' mm from the point')),
               hoverinfo: 'text'});
    path.push({type: 'scatter', mode: 'lines+markers', x: r.e.map((e) => 1e3 * e[h]),
               y: r.e.map((e) => 1e3 * e[v]), name: name, showlegend: false,
               marker: {size: r.e.map((_, s) => s === 0 ? 9 : 0), color: OBS_COLOUR[r.observed]},
               line: {color: OBS_COLOUR[r.observed], width: 1.5, dash: k % 2 ? 'dot' : 'solid'},
               hoverinfo: 'skip'});
  });
  const tEnd = Math.max(...runs.map((r) => r.t.length ? r.t[r.t.length - 1] : 0), D.duration_s);
  for (const [y, label, dash] of [[1e3 * D.converge_m, 'converged within', 'dash'],
                                  [1e3 * D.diverge_m, 'diverged beyond', 'dashdot']]) {
    dist.push({type: 'scatter', mode: 'lines', x: [0, tEnd], y: [y, y], hoverinfo: 'skip',
               line: {color: '#888', width: 1, dash: dash},
               name: VG.esc(label + ' ' + VG.fmt(y, 3) + ' mm')});
  }
  path.push({type: 'scatter', mode: 'markers', x: [0], y: [0], hoverinfo: 'skip',
             marker: {symbol: 'cross', size: 12, color: '#000'}, showlegend: false});
  const a = Plotly.react(distDiv, dist, {title: {text: 'distance to the point', font: {size: 13},
                                                x: 0.01, xanchor: 'left'},
      margin: {l: 60, r: 10, t: 32, b: 40}, hovermode: 'closest',
      xaxis: {title: {text: 't [s]'}},
      yaxis: {title: {text: 'distance [mm]'}, type: 'log', exponentformat: 'power'},
      legend: {orientation: 'h', y: -0.25}}, VG.config);
  const b = Plotly.react(pathDiv, path, {title: {text: 'path in the ' + AX[h] + AX[v] +
      ' plane about the point (start: dot)', font: {size: 13}, x: 0.01, xanchor: 'left'},
      margin: {l: 60, r: 10, t: 32, b: 40}, hovermode: 'closest',
      xaxis: {title: {text: 'Δ' + AX[h] + ' [mm]'}},
      yaxis: {title: {text: 'Δ' + AX[v] + ' [mm]'}, scaleanchor: 'x', scaleratio: 1}}, VG.config);
  return Promise.all([a, b]);
}

let first = 0;
for (let i = 0; i < n; ++i) if (!agrees(D.primary, i)) { first = i; break; }
modelSel.addEventListener('change', renderMap);
filterSel.addEventListener('change', renderMap);
window.vergencePage.selectPoint = renderRuns;
window.vergencePage.current = () => current;
window.vergencePage.axes = [h, v];
Promise.all([renderMap(), renderRuns(first)]).then(() => {
  mapDiv.on('plotly_click', (ev) => {
    const p = ev.points.find((q) => q.customdata !== undefined);
    if (p) renderRuns(p.customdata);
  });
  window.vergencePage.rendered_ms = performance.now();
  window.vergencePage.rendered = true;
});
)js";

constexpr const char* kValidateStyle = R"js(
const style = document.createElement('style');
style.textContent = '.plot.half { height: 330px; } table.confusion { border-collapse: collapse;' +
    ' font-size: 13px; } table.confusion th, table.confusion td { padding: 3px 8px;' +
    ' border: 1px solid #dde2e8; text-align: right; } table.confusion td.agree {' +
    ' background: #e3f1e0; } table.confusion td.disagree { background: #f8dcd6; }' +
    ' .confusion h3 { font-size: 13px; font-weight: 600; margin: 4px 0; }' +
    ' .panel.confusion { flex: 1 1 460px; min-width: 460px; }' +
    ' .panel.map { flex: 3 1 640px; } .panel.runs { flex: 2 1 460px; }';
document.head.appendChild(style);
)js";

}  // namespace

std::string ValidateHtml(const stability::StabilityMap& map, const sim::ValidationResult& res,
                         const sim::ValidateOptions& vo, const ValidatePageOptions& o) {
  nlohmann::json d;
  d["format"] = "vergence.validate-page/1";
  d["title"] = o.title;
  d["summary"] = o.summary;
  d["primary"] = o.sampled_first ? "sampled" : "continuous";
  d["offsets"] = vo.offsets;
  d["offset_m"] = vo.offset_m;
  d["duration_s"] = vo.duration_s;
  d["converge_m"] = vo.offset_m / 20;  // sim/validate.h: the verdicts' thresholds
  d["diverge_m"] = 20 * vo.offset_m;
  d["observed_labels"] = {"converged", "oscillating", "diverged", "undecided"};
  nlohmann::json cameras = nlohmann::json::array();
  for (const MapPageCamera& c : o.cameras) {
    cameras.push_back({{"name", c.name}, {"centre", c.centre}, {"axis", c.axis}});
  }
  d["cameras"] = cameras;

  // The map's plane: its two varying axes (a volume: none drawn).
  const int ns[3] = {map.x.n, map.y.n, map.z.n};
  std::vector<int> varying;
  for (int a = 0; a < 3; ++a) {
    if (ns[a] > 1) varying.push_back(a);
  }
  if (varying.size() == 3) {
    d["map"] = nullptr;
  } else {
    int h = 0, v = 1;
    if (varying.size() == 2) {
      h = varying[0];
      v = varying[1];
    } else if (varying.size() == 1) {
      h = varying[0];
      v = h == 0 ? 1 : 0;
    }
    const int w = 3 - h - v;
    const int stride = MapPageStride(map, o.max_display_points);
    if (stride > 1 && o.map_csv_href.empty()) {
      throw InputError(Parameter{"csv"},
                       "a decimated map on the validation page links the full map: give its CSV");
    }
    const GridAxis* axes[3] = {&map.x, &map.y, &map.z};
    std::vector<double> xs, ys;
    std::vector<int> ki, kj;
    for (int i = 0; i < ns[h]; i += stride) {
      ki.push_back(i);
      xs.push_back(PageRound(axes[h]->Value(i), 10));
    }
    for (int j = 0; j < ns[v]; j += stride) {
      kj.push_back(j);
      ys.push_back(PageRound(axes[v]->Value(j), 10));
    }
    nlohmann::json cont = nlohmann::json::array(), samp = nlohmann::json::array();
    for (int j : kj) {
      for (int i : ki) {
        int ijk[3] = {0, 0, 0};
        ijk[h] = i;
        ijk[v] = j;
        ijk[w] = 0;
        const int64_t p = map.Index(ijk[0], ijk[1], ijk[2]);
        cont.push_back(map.valid[p] ? nlohmann::json(map.stable[p] ? 1 : 0) : nlohmann::json());
        samp.push_back(map.valid[p] && map.HasSampled() ? nlohmann::json(map.disc_stable[p] ? 1 : 0)
                                                        : nlohmann::json());
      }
    }
    d["map"] = {{"h", h},
                {"v", v},
                {"fixed", {{"axis", w}, {"value", PageRound(axes[w]->Value(0), 10)}}},
                {"x", xs},
                {"y", ys},
                {"continuous", cont},
                {"sampled", samp},
                {"stride", stride},
                {"decimated", stride > 1},
                {"csv", o.map_csv_href}};
  }

  nlohmann::json pts;
  std::vector<double> x, y, z;
  std::vector<int> cs, ss, nc, nsmp, obs;
  nlohmann::json runs = nlohmann::json::array();
  // A grid sample a rounding error off 0 is 0.
  auto coordinate = [](double v) { return std::abs(v) <= 1e-12 ? 0.0 : PageRound(v, 10); };
  for (const sim::ValidationPoint& p : res.points) {
    x.push_back(coordinate(p.r.x()));
    y.push_back(coordinate(p.r.y()));
    z.push_back(coordinate(p.r.z()));
    cs.push_back(p.continuous_stable);
    ss.push_back(p.sampled_stable);
    nc.push_back(p.near_continuous);
    nsmp.push_back(p.near_sampled);
    obs.push_back(static_cast<int>(p.observed));
    nlohmann::json rs = nlohmann::json::array();
    for (const sim::ValidationRun& r : p.runs) {
      nlohmann::json e = nlohmann::json::array();
      for (const Eigen::Vector3d& q : r.r) {
        const Eigen::Vector3d err = q - p.r;
        e.push_back({PageRound(err.x()), PageRound(err.y()), PageRound(err.z())});
      }
      std::vector<double> t;
      for (double s : r.t) t.push_back(PageRound(s, 7));
      rs.push_back(
          {{"start",
            {PageRound(r.start.x(), 10), PageRound(r.start.y(), 10), PageRound(r.start.z(), 10)}},
           {"observed", static_cast<int>(r.observed)},
           {"final_error_m", PageRound(r.final_error_m)},
           {"settling_time_s", PageRound(r.settling_time_s)},
           {"max_speed_m_s", PageRound(r.max_speed_m_s)},
           {"reversals", r.reversals},
           {"steps", r.steps},
           {"t", t},
           {"e", e}});
    }
    runs.push_back(rs);
  }
  d["points"] = {{"x", x},
                 {"y", y},
                 {"z", z},
                 {"continuous_stable", cs},
                 {"sampled_stable", ss},
                 {"near_continuous", nc},
                 {"near_sampled", nsmp},
                 {"observed", obs},
                 {"runs", runs}};
  return HtmlPage(o.title, d, std::string(kValidateStyle) + kValidateScript);
}

}  // namespace vergence::report
