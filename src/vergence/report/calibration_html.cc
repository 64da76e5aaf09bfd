#include "vergence/report/calibration_html.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "vergence/report/html_page.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"

namespace vergence::report {
namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

// The page's script: the summary, per camera the residual field and histogram, the poses'
// held-out errors (plot and sortable table), the parameters, the observability and the 3D view,
// from VG.data.
constexpr const char* kCalibrationPageScript = R"js(
// The page's own style rules (the shared sheet has none for tables with headers).
const style = VG.el('style', document.head);
style.textContent = 'table.summary th { text-align: left; padding: 2px 12px 2px 0; } ' +
    'table.summary th button { font: inherit; font-weight: 600; background: none; border: 0; ' +
    'padding: 0; cursor: pointer; color: #1d3f72; text-decoration: underline dotted; } ' +
    'tr.flagged td { color: #b2182b; font-weight: 600; } #pose-table td, #parameter-table td ' +
    '{ font-variant-numeric: tabular-nums; } ol#weakest li { margin: 4px 0; }';
const D = VG.data;
const C = D.cameras, O = D.observations, P = D.poses;
const nc = C.length;
// Every plot is drawn once the whole page is built, so that each takes the width its panel
// finally has.
const pending = [];
const draw = (div, traces, layout) => pending.push(() => Plotly.newPlot(div, traces, layout,
                                                                         VG.config));
const pct = (a, b) => b ? (100 * a / b).toFixed(1) + ' %' : '–';
const header = VG.el('header', document.body);
VG.el('h1', header, D.title);
VG.el('p', header, 'vergence calibration: ' + nc + ' camera' + (nc === 1 ? '' : 's') + ', ' +
      P.count + (D.robot ? ' poses' : ' images') + ', ' +
      D.summary.observations.toLocaleString('en') + ' observations' +
      (D.robot ? '' : ' (a board moved by hand, no robot poses)'));
const main = VG.el('main', document.body);
const card = (title, id) => {
  const c = VG.el('div', main, undefined, 'card');
  if (id) c.id = id;
  VG.el('h2', c, title);
  return c;
};
const plotDiv = (parent, id, height) => {
  const d = VG.el('div', parent, undefined, 'plot');
  d.id = id;
  if (height) d.style.height = height + 'px';
  return d;
};

// Summary.
const top = card('Summary', 'summary');
const S = D.summary;
const rows = [];
for (const [k, v] of Object.entries(D.inputs)) if (v) rows.push([k, v]);
rows.push(['solver', S.termination + ' after ' + S.iterations + ' iterations (' + S.loss +
           ' loss, refine ' + S.refine + '), ' + VG.fmt(S.seconds, 3) + ' s']);
rows.push(['inliers', S.inliers + ' of ' + S.observations + ' (' + pct(S.inliers, S.observations) +
           ')']);
rows.push(['noise estimate σ̂', VG.fmt(S.noise_px, 4) + ' px']);
C.forEach((c) => rows.push(['camera ' + c.name, 'RMS ' + VG.fmt(c.rms_px, 4) + ' px, ' + c.used +
    ' used, ' + c.rejected + ' rejected; σ centre ' +
    c.std_centre_mm.map((x) => VG.fmt(x, 3)).join(', ') + ' mm']));
D.tool_points.forEach((t, k) => rows.push([D.tool_points.length > 1 ? 'tool point ' + (k + 1) :
    'tool point', t.p_in_tool_m.map((x) => VG.fmt(x, 5)).join(', ') + ' m (σ ' +
    t.std_mm.map((x) => VG.fmt(x, 3)).join(', ') + ' mm)']));
if (D.board_in_tool) {
  const b = D.board_in_tool;
  rows.push(['board in tool', 't ' + b.t_m.map((x) => VG.fmt(x, 5)).join(', ') + ' m (σ ' +
             b.std_translation_mm.map((x) => VG.fmt(x, 3)).join(', ') + ' mm), rotation ' +
             b.rotation_vector_deg.map((x) => VG.fmt(x, 4)).join(', ') + ' deg']);
}
if (S.one_pixel_lateral_mm !== null) {
  rows.push(['one pixel at the workspace centre', VG.fmt(S.one_pixel_lateral_mm, 3) +
             ' mm lateral, ' + VG.fmt(S.one_pixel_depth_mm, 3) + ' mm depth']);
}
if (D.observability) {
  rows.push(['observability', 'grade ' + D.observability.grade + ' (' +
             D.observability.grade_reason + ')']);
}
VG.summary(top, rows);
if (D.warnings.length) {
  const w = VG.el('div', top, undefined, 'note');
  w.id = 'warnings';
  VG.el('b', w, 'Warnings');
  const ul = VG.el('ul', w);
  for (const m of D.warnings) VG.el('li', ul, m);
}

// Residual vectors per camera.
const rc = card('Residuals over each image', 'residuals');
if (O.decimated) {
  const n = VG.el('div', rc, undefined, 'note');
  n.id = 'decimation-note';
  VG.el('span', n, 'Arrows shown decimated: every outlier and every ' + O.stride +
        '-th inlier (' + O.shown.toLocaleString('en') + ' of ' + O.total.toLocaleString('en') +
        ' observations); the histograms and the pose table hold them all. Every residual: ');
  const a = VG.el('a', n, O.csv);
  a.href = './' + O.csv.split('/').map(encodeURIComponent).join('/');
  a.id = 'residuals-csv';
}
const ctl = VG.el('div', rc, undefined, 'controls');
const sl = VG.el('label', ctl, 'arrow scale ');
const scaleSel = VG.el('select', sl);
scaleSel.id = 'arrow-scale';
const mags = [];
for (let k = 0; k < O.cam.length; ++k) if (O.inlier[k]) mags.push(Math.hypot(O.du[k], O.dv[k]));
mags.sort((a, b) => a - b);
const m95 = mags.length ? mags[Math.floor(0.95 * (mags.length - 1))] : 1;
const diag = Math.max(...C.map((c) => Math.hypot(c.width || 2 * c.u0, c.height || 2 * c.v0)));
const steps = [1, 3, 10, 30, 100, 300, 1000, 3000];
let auto = steps[0];
for (const s of steps) if (m95 * s <= 0.04 * diag) auto = s;
for (const s of steps) {
  const o = VG.el('option', scaleSel, '× ' + s + (s === auto ? ' (auto)' : ''));
  o.value = s;
}
scaleSel.value = auto;
VG.el('span', ctl, 'Each arrow starts at the observed pixel and points along projected − ' +
      'observed (scaled); the marker\'s colour is |residual|; outliers are red crosses.');
const viridis = ['#440154', '#414487', '#2a788e', '#22a884', '#7ad151', '#fde725'];
const colourOf = (m, cmax) => viridis[Math.min(viridis.length - 1,
    Math.floor(viridis.length * m / (cmax || 1)))];
const obsText = (k) => VG.esc('pose ' + O.pose[k] + ', camera ' + C[O.cam[k]].name + ', point ' +
    O.point[k]) + '<br>' + 'observed (' + VG.fmt(O.u[k], 7) + ', ' + VG.fmt(O.v[k], 7) +
    ') px<br>residual du ' + VG.fmt(O.du[k]) + ', dv ' + VG.fmt(O.dv[k]) + ' px, |r| ' +
    VG.fmt(Math.hypot(O.du[k], O.dv[k])) + ' px<br>' + (O.inlier[k] ? 'inlier' : 'outlier');
const fields = [];
function fieldTraces(c, scale) {
  const ks = [];
  for (let k = 0; k < O.cam.length; ++k) if (O.cam[k] === c) ks.push(k);
  const inl = ks.filter((k) => O.inlier[k]), out = ks.filter((k) => !O.inlier[k]);
  const m = inl.map((k) => Math.hypot(O.du[k], O.dv[k])).sort((a, b) => a - b);
  const cmax = m.length ? m[Math.floor(0.99 * (m.length - 1))] || m[m.length - 1] || 1 : 1;
  const bins = viridis.map(() => ({x: [], y: []}));
  const red = {x: [], y: []};
  for (const k of ks) {
    const mag = Math.hypot(O.du[k], O.dv[k]);
    const b = O.inlier[k] ? bins[viridis.indexOf(colourOf(mag, cmax))] : red;
    b.x.push(O.u[k], O.u[k] + scale * O.du[k], null);
    b.y.push(O.v[k], O.v[k] + scale * O.dv[k], null);
  }
  const tr = bins.map((b, i) => ({type: 'scatter', mode: 'lines', x: b.x, y: b.y,
      line: {color: viridis[i], width: 1.2}, hoverinfo: 'skip', showlegend: false}));
  tr.push({type: 'scatter', mode: 'lines', x: red.x, y: red.y, line: {color: '#d62728', width: 1.2},
           hoverinfo: 'skip', showlegend: false});
  tr.push({type: 'scatter', mode: 'markers', name: 'inliers', x: inl.map((k) => O.u[k]),
           y: inl.map((k) => O.v[k]), customdata: inl,
           marker: {size: 5, color: inl.map((k) => Math.hypot(O.du[k], O.dv[k])),
                    colorscale: 'Viridis', cmin: 0, cmax: cmax,
                    colorbar: {title: {text: '|residual| px', side: 'right'}, len: 0.9}},
           text: inl.map(obsText), hoverinfo: 'text'});
  tr.push({type: 'scatter', mode: 'markers', name: 'outliers (' + out.length + ')',
           x: out.map((k) => O.u[k]), y: out.map((k) => O.v[k]), customdata: out,
           marker: {size: 9, symbol: 'x', color: '#d62728'}, text: out.map(obsText),
           hoverinfo: 'text'});
  return tr;
}
function fieldLayout(c) {
  const cam = C[c];
  const w = cam.width || 2 * cam.u0, h = cam.height || 2 * cam.v0;
  return {title: {text: VG.esc(cam.name) + ': residual vectors', font: {size: 14}, x: 0.02,
                  xanchor: 'left'},
          margin: {l: 55, r: 10, t: 40, b: 45}, hovermode: 'closest',
          xaxis: {title: {text: 'u [px]'}, range: [0, w], zeroline: false, constrain: 'domain'},
          yaxis: {title: {text: 'v [px]'}, range: [h, 0], zeroline: false, scaleanchor: 'x',
                  scaleratio: 1, constrain: 'domain'},
          shapes: [{type: 'rect', x0: 0, y0: 0, x1: w, y1: h, line: {color: '#888', width: 1}}],
          legend: {orientation: 'h', y: -0.15}, plot_bgcolor: '#fafafa'};
}
function normal(x, sigma, n, width) {
  return n * width * Math.exp(-0.5 * (x / sigma) ** 2) / (sigma * Math.sqrt(2 * Math.PI));
}
C.forEach((cam, c) => {
  const panels = VG.el('div', rc, undefined, 'panels');
  const a = VG.el('div', panels, undefined, 'panel');
  const f = plotDiv(a, 'residuals-' + c, 520);
  fields.push(f);
  draw(f, fieldTraces(c, Number(scaleSel.value)), fieldLayout(c));
  const b = VG.el('div', panels, undefined, 'panel');
  const hd = plotDiv(b, 'histogram-' + c, 520);
  const H = cam.histogram;
  const x = [];
  for (let i = 0; i < H.bins; ++i) x.push(H.start + (i + 0.5) * H.width);
  const xs = [], ys = [];
  for (let i = 0; i <= 200; ++i) {
    const t = H.start + i * H.bins * H.width / 200;
    xs.push(t);
    ys.push(normal(t, H.sigma_px, H.inliers, H.width));
  }
  draw(hd, [
    {type: 'bar', name: 'du', x: x, y: H.du, width: H.width, marker: {color: '#1f77b4'},
     opacity: 0.55, hovertemplate: 'du %{x:.3g} px: %{y}<extra></extra>'},
    {type: 'bar', name: 'dv', x: x, y: H.dv, width: H.width, marker: {color: '#ff7f0e'},
     opacity: 0.55, hovertemplate: 'dv %{x:.3g} px: %{y}<extra></extra>'},
    {type: 'scatter', mode: 'lines', name: 'noise model N(0, σ̂²), σ̂ = ' + VG.fmt(H.sigma_px, 3) +
     ' px', x: xs, y: ys, line: {color: '#111', width: 2}, hoverinfo: 'skip'}],
    {title: {text: VG.esc(cam.name) + ': residual components (' + H.inliers + ' inliers' +
             (H.beyond ? ', ' + H.beyond + ' beyond ±4σ̂' : '') + ')', font: {size: 14},
             x: 0.02, xanchor: 'left'},
     barmode: 'overlay', margin: {l: 55, r: 10, t: 40, b: 45},
     xaxis: {title: {text: 'residual component [px]'}}, yaxis: {title: {text: 'count'}},
     legend: {orientation: 'h', y: -0.15}});
});
scaleSel.addEventListener('change', () => {
  fields.forEach((f, c) => Plotly.react(f, fieldTraces(c, Number(scaleSel.value)),
                                        fieldLayout(c), VG.config));
});

// Poses: held-out error per camera, and which camera each pose hurts.
const pc = card(D.robot ? 'Poses: held-out error' : 'Images: residual per camera', 'poses');
const H = D.held_out;
const heldOut = H && H.cameras;
if (H && !heldOut) VG.el('div', pc, 'Held-out error not computed: ' + H.skipped, 'note');
if (!H) VG.el('div', pc, 'Held-out error and bootstrap need robot poses; the table shows each ' +
              'image\'s RMS residual (inliers) per camera.', 'note');
const flaggedAt = {};
if (heldOut) for (const f of H.flagged) flaggedAt[f.pose + ':' + f.camera] = true;
const poseRows = [];
for (let p = 0; p < P.count; ++p) {
  const r = {pose: p + 1, observations: P.observations[p], cams: [], worst: null, ratio: null,
             flagged: false};
  P.cameras.forEach((pcam, c) => {
    const v = heldOut ? pcam.held_out_px[p] : pcam.fit_rms_px[p];
    r.cams.push(v);
    const thr = heldOut ? H.cameras[c].threshold_px : null;
    const ratio = v === null ? null : thr ? v / thr : v;
    if (ratio !== null && (r.ratio === null || ratio > r.ratio)) { r.ratio = ratio; r.worst = c; }
    if (flaggedAt[(p + 1) + ':' + c]) r.flagged = true;
  });
  if (r.observations) poseRows.push(r);
}
const hp = plotDiv(pc, 'pose-errors', 360);
const ptr = [];
const colours = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#17becf'];
C.forEach((cam, c) => {
  const rs = poseRows.filter((r) => r.cams[c] !== null);
  ptr.push({type: 'scatter', mode: 'markers', name: VG.esc(cam.name), x: rs.map((r) => r.pose),
            y: rs.map((r) => r.cams[c]), marker: {size: 7, color: colours[c % colours.length]},
            text: rs.map((r) => VG.esc('pose ' + r.pose + ', camera ' + cam.name) + '<br>' +
                          (heldOut ? 'held-out ' : 'RMS ') + VG.fmt(r.cams[c], 4) + ' px'),
            hoverinfo: 'text'});
  if (heldOut && H.cameras[c].threshold_px !== null) {
    ptr.push({type: 'scatter', mode: 'lines', name: VG.esc(cam.name + ' threshold'),
              x: [1, P.count], y: [H.cameras[c].threshold_px, H.cameras[c].threshold_px],
              line: {color: colours[c % colours.length], dash: 'dash', width: 1.5},
              hoverinfo: 'skip'});
  }
});
draw(hp, ptr, {margin: {l: 60, r: 10, t: 20, b: 45}, hovermode: 'closest',
     xaxis: {title: {text: D.robot ? 'pose' : 'image'}},
     yaxis: {title: {text: (heldOut ? 'held-out' : 'RMS') + ' error [px]'}, rangemode: 'tozero'},
     legend: {orientation: 'h', y: -0.2}});
if (heldOut) {
  VG.el('p', pc, H.method + ', ' + H.folds + ' refits' + (H.failed ? ' (' + H.failed +
        ' failed)' : '') + '. Per camera: ' + H.cameras.map((c) => c.name + ' held-out ' +
        VG.fmt(c.held_out_rms_px, 4) + ' px (training ' + VG.fmt(c.training_rms_px, 4) +
        ' px, threshold ' + VG.fmt(c.threshold_px, 4) + ' px)').join('; ') +
        '. "Hurts" is the camera where the pose\'s held-out error is largest relative to that ' +
        'camera\'s threshold.');
}
const MAX_ROWS = 500;
const cols = [{key: 'pose', label: D.robot ? 'pose' : 'image', get: (r) => r.pose},
              {key: 'observations', label: 'observations', get: (r) => r.observations}];
C.forEach((cam, c) => cols.push({key: 'cam' + c, label: cam.name + (heldOut ? ' held-out px' :
    ' RMS px'), get: (r) => r.cams[c]}));
cols.push({key: 'ratio', label: heldOut ? 'hurts (error / threshold)' : 'largest (px)',
           get: (r) => r.ratio});
let sortKey = 'ratio', sortDesc = true;
const tnote = VG.el('p', pc);
const table = VG.el('table', pc, undefined, 'summary');
table.id = 'pose-table';
const thead = VG.el('tr', VG.el('thead', table));
const tbody = VG.el('tbody', table);
for (const col of cols) {
  const th = VG.el('th', thead);
  const b = VG.el('button', th, col.label);
  b.dataset.key = col.key;
  b.addEventListener('click', () => {
    if (sortKey === col.key) sortDesc = !sortDesc; else { sortKey = col.key; sortDesc = true; }
    renderTable();
  });
}
function renderTable() {
  const col = cols.find((c) => c.key === sortKey);
  const sorted = poseRows.slice().sort((a, b) => {
    const x = col.get(a), y = col.get(b);
    if (x === null && y === null) return a.pose - b.pose;
    if (x === null) return 1;
    if (y === null) return -1;
    return (sortDesc ? y - x : x - y) || a.pose - b.pose;
  });
  tbody.textContent = '';
  for (const r of sorted.slice(0, MAX_ROWS)) {
    const tr = VG.el('tr', tbody);
    tr.dataset.pose = r.pose;
    if (r.flagged) tr.className = 'flagged';
    for (const c of cols) {
      if (c.key === 'ratio') {
        VG.el('td', tr, r.worst === null ? '–' : C[r.worst].name + ' (' + VG.fmt(r.ratio, 3) +
              ')' + (r.flagged ? ' named' : ''));
      } else {
        VG.el('td', tr, c.key.startsWith('cam') ? VG.fmt(c.get(r), 4) : String(c.get(r)));
      }
    }
  }
  const shown = sorted.length > MAX_ROWS ? '; the first ' + MAX_ROWS + ' of ' + sorted.length +
      ' rows' : '';
  tnote.textContent = 'Sorted by ' + col.label + (sortDesc ? ', largest first' :
      ', smallest first') + shown +
      ' (click a column to sort).';
  window.vergencePage.sort = {key: sortKey, descending: sortDesc};
}
renderTable();

// Parameters: covariance σ beside the bootstrap spread.
const bc = card('Parameters: covariance σ and bootstrap spread', 'parameters');
const B = D.bootstrap;
VG.el('p', bc, B.resamples ? B.resamples + ' bootstrap resamples of the poses (seed ' + B.seed +
      (B.failed ? ', ' + B.failed + ' failed' : '') + '): spread / σ mean ' +
      VG.fmt(B.mean_ratio, 3) + ', median ' + VG.fmt(B.median_ratio, 3) +
      '. Above 2 the poses disagree more than the pixel noise explains (model error).' :
      'Bootstrap not run: ' + B.skipped + '. σ from the covariance alone.');
const Q = D.parameters;
if (B.resamples) {
  const bd = plotDiv(bc, 'bootstrap-ratio', 360);
  draw(bd, [{type: 'bar', x: Q.map((q) => VG.esc(q.name)), y: Q.map((q) => q.ratio),
             marker: {color: Q.map((q) => q.flagged ? '#d62728' : '#4c78a8')},
             hovertext: Q.map((q) => VG.esc(q.name) + '<br>σ ' + VG.fmt(q.sigma, 4) + ' ' +
                                     q.unit + ', spread ' + VG.fmt(q.spread, 4) + ' ' + q.unit),
             hoverinfo: 'text', name: 'spread / σ'},
            {type: 'scatter', mode: 'lines', x: [VG.esc(Q[0].name), VG.esc(Q[Q.length - 1].name)],
             y: [2, 2], line: {color: '#d62728', dash: 'dash'}, name: 'flag (2)',
             hoverinfo: 'skip'}],
       {margin: {l: 60, r: 10, t: 20, b: 110}, xaxis: {type: 'category', tickangle: -45},
        yaxis: {title: {text: 'bootstrap spread / σ'}, rangemode: 'tozero'}, showlegend: false});
}
const pt = VG.el('table', bc, undefined, 'summary');
pt.id = 'parameter-table';
const ph = VG.el('tr', VG.el('thead', pt));
for (const h of ['parameter', 'unit', 'σ (covariance)', 'bootstrap spread', 'spread / σ']) {
  VG.el('th', ph, h);
}
const pb = VG.el('tbody', pt);
for (const q of Q) {
  const tr = VG.el('tr', pb);
  if (q.flagged) tr.className = 'flagged';
  for (const v of [q.name, q.unit, VG.fmt(q.sigma, 4), VG.fmt(q.spread, 4), VG.fmt(q.ratio, 3)]) {
    VG.el('td', tr, v);
  }
}

// Observability.
const oc = card('Observability', 'observability');
const OB = D.observability;
if (!OB) {
  VG.el('div', oc, D.robot ? 'No observability analysis (no free parameters or residuals).' :
        'The observability analysis needs robot poses.', 'note');
} else {
  VG.summary(oc, [['grade', OB.grade + ' (' + OB.grade_reason + ')'],
                  ['condition number', VG.fmt(OB.condition_number, 4)],
                  ['weakest σ (scaled units)', VG.fmt(OB.weakest_sigma, 4)]]);
  const ol = VG.el('ol', oc);
  ol.id = 'weakest';
  for (const w of OB.weakest) {
    const li = VG.el('li', ol);
    VG.el('b', li, w.description);
    VG.el('span', li, ' — ' + w.advice);
  }
  const od = plotDiv(oc, 'observability-sigma', 300);
  const sig = OB.direction_sigma;
  draw(od, [{type: 'bar', x: sig.map((_, k) => k + 1), y: sig, marker: {color: sig.map((_, k) =>
             k < OB.weakest.length ? '#d62728' : '#4c78a8')},
             hovertemplate: 'direction %{x}: σ %{y:.4g}<extra></extra>'}],
       {margin: {l: 60, r: 10, t: 20, b: 45},
        xaxis: {title: {text: 'direction of the information matrix, weakest first'}},
        yaxis: {title: {text: 'σ along it (mm ≈ mrad)'}, type: 'log', dtick: 1}});
}

// The 3D view.
const sc = card('Cameras and poses in ' + D.scene.frame, 'scene');
const sctl = VG.el('div', sc, undefined, 'controls');
const el = VG.el('label', sctl, 'σ ellipsoids of the centres ');
const ellSel = VG.el('select', el);
ellSel.id = 'ellipsoid-scale';
const sizes = C.map((c) => c.centre_ellipsoid_m ? Math.max(...c.centre_ellipsoid_m.map((a) =>
    Math.hypot(...a))) : 0);
const span = (() => {
  const xs = D.scene.points.x.concat(C.map((c) => c.centre[0]));
  const ys = D.scene.points.y.concat(C.map((c) => c.centre[1]));
  const zs = D.scene.points.z.concat(C.map((c) => c.centre[2]));
  const r = (v) => Math.max(...v) - Math.min(...v);
  return Math.max(r(xs), r(ys), r(zs)) || 1;
})();
const esteps = [1, 3, 10, 30, 100, 300, 1000, 3000, 10000];
let eauto = 1;
const emax = Math.max(...sizes);
for (const s of esteps) if (emax > 0 && emax * s <= 0.06 * span) eauto = s;
for (const s of esteps) {
  const o = VG.el('option', ellSel, '× ' + s + (s === eauto ? ' (auto)' : ''));
  o.value = s;
}
ellSel.value = eauto;
VG.el('span', sctl, 'Frusta reach a third of the way to the points each camera saw.' +
      (D.scene.pose_stride > 1 ? ' Points of every ' + D.scene.pose_stride + '-th pose.' : ''));
function ellipsoid(c, scale, colour) {
  const A = c.centre_ellipsoid_m, x = [], y = [], z = [], i = [], j = [], k = [];
  const nu = 16, nv = 9;
  for (let a = 0; a < nv; ++a) {
    const th = Math.PI * a / (nv - 1);
    for (let b = 0; b < nu; ++b) {
      const ph = 2 * Math.PI * b / nu;
      const e = [Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th)];
      const p = [0, 1, 2].map((d) => c.centre[d] + scale * (A[0][d] * e[0] + A[1][d] * e[1] +
                                                            A[2][d] * e[2]));
      x.push(p[0]); y.push(p[1]); z.push(p[2]);
    }
  }
  for (let a = 0; a + 1 < nv; ++a) {
    for (let b = 0; b < nu; ++b) {
      const p0 = a * nu + b, p1 = a * nu + (b + 1) % nu, p2 = p0 + nu, p3 = p1 + nu;
      i.push(p0, p1); j.push(p2, p2); k.push(p1, p3);
    }
  }
  return {type: 'mesh3d', x: x, y: y, z: z, i: i, j: j, k: k, color: colour, opacity: 0.45,
          name: VG.esc(c.name + ': centre σ ellipsoid × ' + scale), hoverinfo: 'name'};
}
function sceneTraces(scale) {
  const tr = [];
  const T = D.scene.tool_positions;
  if (T.length) {
    tr.push({type: 'scatter3d', mode: 'markers', name: 'tool positions (log)',
             x: T.map((p) => p[0]), y: T.map((p) => p[1]), z: T.map((p) => p[2]),
             marker: {size: 2.5, color: '#555'}, hoverinfo: 'skip'});
  }
  const Pt = D.scene.points;
  tr.push({type: 'scatter3d', mode: 'markers', name: D.scene.board ? 'board points' :
           'tracked points', x: Pt.x, y: Pt.y, z: Pt.z,
           marker: {size: 2, color: Pt.pose, colorscale: 'Viridis',
                    colorbar: {title: {text: D.robot ? 'pose' : 'image'}, len: 0.6}},
           text: Pt.pose.map((p) => (D.robot ? 'pose ' : 'image ') + p), hoverinfo: 'text'});
  C.forEach((c, n) => {
    const col = colours[n % colours.length];
    const F = c.frustum, x = [], y = [], z = [];
    const add = (p) => { x.push(p[0]); y.push(p[1]); z.push(p[2]); };
    for (const f of F) { add(c.centre); add(f); add([null, null, null]); }
    for (const q of [0, 1, 2, 3, 0]) add(F[q]);
    tr.push({type: 'scatter3d', mode: 'lines', name: VG.esc(c.name), x: x, y: y, z: z,
             line: {color: col, width: 4}, hoverinfo: 'name'});
    tr.push({type: 'scatter3d', mode: 'markers+text', x: [c.centre[0]], y: [c.centre[1]],
             z: [c.centre[2]], text: [VG.esc(c.name)], textposition: 'top center',
             marker: {size: 3, color: col}, showlegend: false, hoverinfo: 'text',
             hovertext: [VG.esc('camera ' + c.name + ': centre ' + c.centre.map((v) =>
                 VG.fmt(v, 5)).join(', ') + ' m, σ ' + c.std_centre_mm.map((v) =>
                 VG.fmt(v, 3)).join(', ') + ' mm')]});
    if (c.centre_ellipsoid_m) tr.push(ellipsoid(c, scale, col));
  });
  return tr;
}
const sd = plotDiv(sc, 'scene-3d', 640);
const sceneLayout = {margin: {l: 0, r: 0, t: 10, b: 0}, legend: {orientation: 'h'},
                     scene: {aspectmode: 'data', xaxis: {title: {text: 'x [m]'}},
                             yaxis: {title: {text: 'y [m]'}}, zaxis: {title: {text: 'z [m]'}}}};
draw(sd, sceneTraces(eauto), sceneLayout);
ellSel.addEventListener('change', () => Plotly.react(sd, sceneTraces(Number(ellSel.value)),
                                                     sceneLayout, VG.config));

window.vergencePage.poseRows = poseRows;
Promise.all(pending.map((f) => f())).then(() => {
  window.vergencePage.rendered_ms = performance.now();
  window.vergencePage.rendered = true;
});
)js";

json Num(double v, int digits = 6) {
  return std::isfinite(v) ? json(RoundSignificant(v, digits)) : json();
}

json Vec(const Eigen::Vector3d& v, int digits = 9) {
  return json::array({Num(v.x(), digits), Num(v.y(), digits), Num(v.z(), digits)});
}

// The index of `name` in the covariance's parameters, or -1.
int ParameterIndex(const calibration::CalibrateSummary& s, const std::string& name) {
  const auto it = std::find(s.parameter_names.begin(), s.parameter_names.end(), name);
  return it == s.parameter_names.end() ? -1 : static_cast<int>(it - s.parameter_names.begin());
}

// The semi-axes (m) of a camera centre's 1σ ellipsoid: the eigenvectors of its 3 × 3 covariance
// scaled by the square roots of their eigenvalues; null without a covariance of the centre.
json CentreEllipsoid(const calibration::CalibrateSummary& s, const std::string& camera) {
  const int i = ParameterIndex(s, camera + ".cx");
  if (!s.covariance_ok || i < 0 || i + 2 >= s.covariance.rows()) return json();
  const Eigen::Matrix3d c = s.covariance.block<3, 3>(i, i);
  if (!c.allFinite()) return json();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (c + c.transpose()));
  json axes = json::array();
  for (int k = 0; k < 3; ++k) {
    axes.push_back(Vec(es.eigenvectors().col(k) * std::sqrt(std::max(0.0, es.eigenvalues()(k)))));
  }
  return axes;
}

// A camera's frustum: the image corners (0, 0), (w, 0), (w, h), (0, h) through K⁻¹ (no
// distortion) at `depth` along the optical axis, in W.
json Frustum(const geometry::Camera& cam, double depth) {
  const double w = cam.width > 0 ? cam.width : 2 * cam.K(0, 2);
  const double h = cam.height > 0 ? cam.height : 2 * cam.K(1, 2);
  const Eigen::Matrix3d Kinv = cam.K.inverse();
  json corners = json::array();
  const Eigen::Vector2d image_corners[4] = {{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}};
  for (const Eigen::Vector2d& uv : image_corners) {
    const Eigen::Vector3d ray = Kinv * uv.homogeneous();
    corners.push_back(Vec(cam.c + cam.R.transpose() * (depth * ray / ray.z())));
  }
  return corners;
}

// Per camera: the histogram of the inliers' residual components du and dv over ±4σ̂ in 40 bins
// (the counts beyond it apart), for the page's normal curve N(0, σ̂²).
json Histogram(const calibration::CalibrationData& data, const calibration::CalibrateSummary& s,
               const std::vector<calibration::ObservationResidual>& r, int camera) {
  constexpr int kBins = 40;
  const double sigma = s.sigma_px > 0 ? s.sigma_px : 1.0;
  const double half = 4 * sigma, width = 2 * half / kBins;
  std::vector<int> du(kBins, 0), dv(kBins, 0);
  int beyond = 0, n = 0;
  for (size_t k = 0; k < r.size(); ++k) {
    if (data.observations[k].camera != camera || !s.inlier[k] || !r[k].residual_px.allFinite()) {
      continue;
    }
    ++n;
    for (int a = 0; a < 2; ++a) {
      const double x = r[k].residual_px(a);
      const double b = std::floor((x + half) / width);
      if (b < 0 || b >= kBins) {
        ++beyond;
      } else {
        (a == 0 ? du : dv)[static_cast<int>(b)]++;
      }
    }
  }
  return {{"start", RoundSignificant(-half, 12)},
          {"width", RoundSignificant(width, 12)},
          {"bins", kBins},
          {"du", du},
          {"dv", dv},
          {"beyond", beyond},
          {"inliers", n},
          {"sigma_px", Num(sigma)}};
}

// The page's parameters: the bootstrap's (σ, spread, ratio) where it ran, else the covariance's
// σ alone, in the bootstrap's display units (deg, mm, px, 1; the clock offset in ms).
json Parameters(const calibration::CalibrateSummary& s, const calibration::CalibrationQuality* q) {
  json out = json::array();
  if (q && q->bootstrap && q->bootstrap->resamples > 0) {
    for (const calibration::SpreadParameter& p : q->bootstrap->parameters) {
      out.push_back({{"name", p.name},
                     {"unit", p.unit},
                     {"sigma", Num(p.sigma)},
                     {"spread", Num(p.spread)},
                     {"ratio", Num(p.ratio)},
                     {"flagged", p.flagged}});
    }
    return out;
  }
  for (size_t i = 0; i < s.parameter_names.size(); ++i) {
    const std::string& u = s.parameter_units[i];
    double sigma = s.covariance_ok && static_cast<int>(i) < s.covariance.rows()
                       ? std::sqrt(std::max(0.0, s.covariance(i, i)))
                       : NAN;
    std::string unit = u;
    if (u == "rad") {
      sigma *= 180 / kPi;
      unit = "deg";
    } else if (u == "m" || u == "s") {
      sigma *= 1e3;
      unit = u == "m" ? "mm" : "ms";
    }
    out.push_back({{"name", s.parameter_names[i]},
                   {"unit", unit},
                   {"sigma", Num(sigma)},
                   {"spread", json()},
                   {"ratio", json()},
                   {"flagged", false}});
  }
  return out;
}

json Observability(const calibration::CalibrationQuality* q) {
  if (!q || !q->observability.valid) return json();
  const calibration::ObservabilityResult& ob = q->observability;
  json weak = json::array();
  for (const calibration::WeakDirection& w : ob.weakest) {
    json comps = json::array();
    for (const auto& [name, c] : w.components) {
      comps.push_back({{"parameter", name}, {"weight", Num(c, 4)}});
    }
    weak.push_back({{"sigma", Num(w.sigma)},
                    {"unit", w.unit},
                    {"description", w.description},
                    {"advice", w.advice},
                    {"components", comps}});
  }
  json sigma = json::array();  // along each eigenvector, weakest first
  for (int k = 0; k < ob.eigenvalues.size(); ++k) {
    const double l = ob.eigenvalues(k);
    sigma.push_back(l > 0 ? Num(1 / std::sqrt(l)) : json());
  }
  return {{"grade", ob.grade},
          {"grade_reason", ob.grade_reason},
          {"condition_number", Num(ob.condition_number)},
          {"weakest_sigma", Num(ob.weakest_sigma)},
          {"rank_deficient", ob.rank_deficient},
          {"direction_sigma", sigma},
          {"weakest", weak}};
}

json HeldOut(const calibration::CalibrationQuality* q) {
  if (!q) return json();
  if (!q->held_out) return {{"method", "none"}, {"skipped", q->held_out_skipped}};
  const calibration::HeldOutResult& h = *q->held_out;
  json cams = json::array();
  for (const calibration::HeldOutCamera& c : h.cameras) {
    cams.push_back({{"name", c.name},
                    {"training_rms_px", Num(c.training_rms_px)},
                    {"held_out_rms_px", Num(c.held_out_rms_px)},
                    {"robust_rms_px", Num(c.robust_rms_px)},
                    {"threshold_px", Num(c.threshold_px)},
                    {"poses", c.poses}});
  }
  json flagged = json::array();
  for (const calibration::FlaggedPose& f : h.flagged) {
    flagged.push_back({{"pose", f.pose},
                       {"camera", f.camera},
                       {"error_px", Num(f.error_px)},
                       {"threshold_px", Num(f.threshold_px)},
                       {"rejected", f.rejected}});
  }
  return {{"method", h.method},
          {"folds", h.folds},
          {"failed", h.failed},
          {"cameras", cams},
          {"flagged", flagged}};
}

// Per pose (sample): its observations and, per camera, the RMS residual of its inliers under the
// full solve and its held-out error.
json Poses(const CalibrationPageInput& in) {
  const calibration::CalibrationData& data = *in.data;
  const calibration::CalibrateSummary& s = *in.summary;
  const int nc = data.num_cameras;
  int ns = 0;
  for (const calibration::CalibrationObservation& o : data.observations) {
    ns = std::max(ns, o.sample + 1);
  }
  ns = std::max(ns, static_cast<int>(data.positions.size()));
  std::vector<std::vector<double>> sum2(nc, std::vector<double>(ns, 0.0));
  std::vector<std::vector<int>> inliers(nc, std::vector<int>(ns, 0)), seen = inliers;
  std::vector<int> observations(ns, 0);
  for (size_t k = 0; k < data.observations.size(); ++k) {
    const calibration::CalibrationObservation& o = data.observations[k];
    ++observations[o.sample];
    ++seen[o.camera][o.sample];
    const Eigen::Vector2d& r = (*in.residuals)[k].residual_px;
    if (s.inlier[k] && r.allFinite()) {
      sum2[o.camera][o.sample] += r.squaredNorm();
      ++inliers[o.camera][o.sample];
    }
  }
  const calibration::HeldOutResult* h =
      in.quality && in.quality->held_out ? &*in.quality->held_out : nullptr;
  json cams = json::array();
  for (int c = 0; c < nc; ++c) {
    json fit = json::array(), held = json::array(), count = json::array();
    for (int p = 0; p < ns; ++p) {
      fit.push_back(inliers[c][p] ? Num(std::sqrt(sum2[c][p] / inliers[c][p])) : json());
      held.push_back(h && c < static_cast<int>(h->pose_error_px.size()) &&
                             p < static_cast<int>(h->pose_error_px[c].size())
                         ? Num(h->pose_error_px[c][p])
                         : json());
      count.push_back(seen[c][p]);
    }
    cams.push_back({{"fit_rms_px", fit}, {"held_out_px", held}, {"observations", count}});
  }
  return {{"count", ns}, {"observations", observations}, {"cameras", cams}};
}

// The observations drawn: every outlier and every stride-th inlier.
json Observations(const CalibrationPageInput& in, int stride, const std::string& href) {
  const calibration::CalibrationData& data = *in.data;
  const calibration::CalibrateSummary& s = *in.summary;
  std::vector<int> cam, pose, point, inlier;
  std::vector<double> u, v, du, dv;
  int64_t seen_inliers = 0;
  for (size_t k = 0; k < data.observations.size(); ++k) {
    const calibration::CalibrationObservation& o = data.observations[k];
    const Eigen::Vector2d& r = (*in.residuals)[k].residual_px;
    if (!r.allFinite()) continue;
    if (s.inlier[k] && seen_inliers++ % stride != 0) continue;
    cam.push_back(o.camera);
    pose.push_back(o.sample + 1);
    point.push_back(o.point);
    inlier.push_back(s.inlier[k]);
    u.push_back(RoundSignificant(o.uv.x(), 9));
    v.push_back(RoundSignificant(o.uv.y(), 9));
    du.push_back(RoundSignificant(r.x()));
    dv.push_back(RoundSignificant(r.y()));
  }
  return {{"total", data.observations.size()},
          {"shown", cam.size()},
          {"stride", stride},
          {"decimated", stride > 1},
          {"csv", href},
          {"cam", cam},
          {"pose", pose},
          {"point", point},
          {"inlier", inlier},
          {"u", u},
          {"v", v},
          {"du", du},
          {"dv", dv}};
}

// The 3D view: the tool positions of the log and the tracked (or board) points in W, every
// s-th pose of them when there are more than `max_points`.
json Scene(const CalibrationPageInput& in, int64_t max_points) {
  const calibration::CalibrationData& data = *in.data;
  std::map<std::pair<int, int>, Eigen::Vector3d> unique;  // (sample, point) -> in W
  for (size_t k = 0; k < data.observations.size(); ++k) {
    const calibration::CalibrationObservation& o = data.observations[k];
    const Eigen::Vector3d& p = (*in.residuals)[k].point_in_W;
    if (p.allFinite()) unique.emplace(std::pair{o.sample, o.point}, p);
  }
  const int64_t n = static_cast<int64_t>(unique.size());
  const int stride = n > max_points ? static_cast<int>((n + max_points - 1) / max_points) : 1;
  std::vector<double> x, y, z;
  std::vector<int> pose;
  for (const auto& [key, p] : unique) {
    if (key.first % stride != 0) continue;
    x.push_back(RoundSignificant(p.x(), 7));
    y.push_back(RoundSignificant(p.y(), 7));
    z.push_back(RoundSignificant(p.z(), 7));
    pose.push_back(key.first + 1);
  }
  json tool = json::array();
  if (in.robot) {
    for (size_t k = 0; k < data.positions.size(); k += stride)
      tool.push_back(Vec(data.positions[k], 7));
  }
  return {{"frame", in.robot ? "W (the robot's base)" : "the first camera's frame"},
          {"pose_stride", stride},
          {"points", {{"x", x}, {"y", y}, {"z", z}, {"pose", pose}}},
          {"board", !data.board_points.empty()},
          {"tool_positions", tool}};
}

json Cameras(const CalibrationPageInput& in) {
  const calibration::CalibrationData& data = *in.data;
  const calibration::CalibrateSummary& s = *in.summary;
  json out = json::array();
  for (int c = 0; c < static_cast<int>(s.rig.cameras.size()); ++c) {
    const geometry::Camera& cam = s.rig.cameras[c];
    const calibration::CameraStats& st = s.cameras[c];
    // The frustum reaches a third of the way to the centroid of the points the camera saw.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t k = 0; k < data.observations.size(); ++k) {
      const Eigen::Vector3d& p = (*in.residuals)[k].point_in_W;
      if (data.observations[k].camera == c && p.allFinite()) {
        sum += p;
        ++n;
      }
    }
    const double depth = n ? std::max(1e-3, (cam.R * (sum / n - cam.c)).z() / 3) : 0.1;
    json R = json::array();
    for (int r = 0; r < 3; ++r) R.push_back(Vec(cam.R.row(r).transpose()));
    out.push_back({{"name", cam.name},
                   {"width", cam.width},
                   {"height", cam.height},
                   {"fx", Num(cam.K(0, 0))},
                   {"fy", Num(cam.K(1, 1))},
                   {"u0", Num(cam.K(0, 2))},
                   {"v0", Num(cam.K(1, 2))},
                   {"used", st.used},
                   {"rejected", st.rejected},
                   {"rms_px", Num(st.rms_px)},
                   {"centre", Vec(cam.c)},
                   {"R", R},
                   {"std_centre_mm", Vec(st.std_centre_mm, 6)},
                   {"std_rotation_deg", Vec(st.std_rotation_deg, 6)},
                   {"centre_ellipsoid_m", CentreEllipsoid(s, cam.name)},
                   {"frustum", Frustum(cam, depth)},
                   {"histogram", Histogram(data, s, *in.residuals, c)}});
  }
  return out;
}

}  // namespace

int CalibrationPageStride(const calibration::CalibrateSummary& s, int64_t max_display) {
  int64_t inliers = 0, outliers = 0;
  for (size_t k = 0; k < s.inlier.size(); ++k) {
    if (!std::isfinite(s.residual_px[k])) continue;
    (s.inlier[k] ? inliers : outliers)++;
  }
  if (max_display <= 0 || inliers + outliers <= max_display) return 1;
  const int64_t room = std::max<int64_t>(1, max_display - outliers);
  return static_cast<int>((inliers + room - 1) / room);
}

std::string CalibrationHtml(const CalibrationPageInput& in, const CalibrationPageOptions& o) {
  VERGENCE_CHECK(in.data && in.summary && in.residuals &&
                     in.residuals->size() == in.data->observations.size() &&
                     in.summary->inlier.size() == in.data->observations.size(),
                 "the calibration page needs the data, the calibration and every residual");
  const calibration::CalibrateSummary& s = *in.summary;
  const int stride = CalibrationPageStride(s, o.max_display_observations);
  if (stride > 1 && o.residuals_href.empty()) {
    throw InputError(Parameter{"residuals"},
                     "a decimated calibration page links every residual: give the residuals CSV "
                     "beside it");
  }
  json d;
  d["format"] = "vergence.calibration-page/1";
  d["title"] = o.title;
  d["robot"] = in.robot;
  d["inputs"] = {{"log", o.log}, {"init", o.init}, {"points", o.points}, {"board", o.board}};
  int inliers = 0;
  for (uint8_t i : s.inlier) inliers += i;
  d["summary"] = {
      {"observations", in.data->observations.size()},
      {"inliers", inliers},
      {"noise_px", Num(s.sigma_px)},
      {"loss", calibration::ToString(s.loss)},
      {"loss_scale_px", s.loss_scale_px},
      {"refine", calibration::ToString(s.refine)},
      {"termination", s.termination},
      {"converged", s.converged},
      {"iterations", s.iterations},
      {"seconds", Num(s.total_seconds, 4)},
      {"one_pixel_lateral_mm", s.one_pixel.valid ? Num(s.one_pixel.lateral_mm) : json()},
      {"one_pixel_depth_mm", s.one_pixel.valid ? Num(s.one_pixel.depth_mm) : json()}};
  json tool = json::array();
  for (size_t p = 0; p < s.tool_points.size(); ++p) {
    tool.push_back(
        {{"p_in_tool_m", Vec(s.tool_points[p])}, {"std_mm", Vec(1e3 * s.tool_points_std[p], 6)}});
  }
  d["tool_points"] = tool;
  if (s.has_board) {
    const Eigen::AngleAxisd aa(s.board_rotation);
    d["board_in_tool"] = {{"t_m", Vec(s.board_translation)},
                          {"rotation_vector_deg", Vec(aa.angle() * aa.axis() * 180 / kPi)},
                          {"std_translation_mm", Vec(s.board_std_translation_mm, 6)},
                          {"std_rotation_deg", Vec(s.board_std_rotation_deg, 6)}};
  }
  d["cameras"] = Cameras(in);
  d["observations"] = Observations(in, stride, o.residuals_href);
  d["poses"] = Poses(in);
  d["held_out"] = HeldOut(in.quality);
  d["parameters"] = Parameters(s, in.quality);
  if (in.quality && in.quality->bootstrap && in.quality->bootstrap->resamples > 0) {
    const calibration::BootstrapResult& b = *in.quality->bootstrap;
    d["bootstrap"] = {{"resamples", b.resamples},
                      {"failed", b.failed},
                      {"seed", b.seed},
                      {"mean_ratio", Num(b.mean_ratio)},
                      {"median_ratio", Num(b.median_ratio)}};
  } else {
    d["bootstrap"] = {
        {"resamples", 0},
        {"skipped", in.quality ? in.quality->bootstrap_skipped
                               : std::string("needs robot poses (a board moved by hand)")}};
  }
  d["observability"] = Observability(in.quality);
  d["scene"] = Scene(in, o.max_display_points);
  std::vector<std::string> warnings = s.warnings;
  if (in.quality) {
    warnings.insert(warnings.end(), in.quality->warnings.begin(), in.quality->warnings.end());
  }
  d["warnings"] = warnings;
  return HtmlPage(o.title, d, kCalibrationPageScript, PlotlyBundleKind::kFull);
}

std::string CalibrationResidualsCsv(const CalibrationPageInput& in) {
  const calibration::CalibrationData& data = *in.data;
  const calibration::CalibrateSummary& s = *in.summary;
  const calibration::HeldOutResult* h =
      in.quality && in.quality->held_out ? &*in.quality->held_out : nullptr;
  std::string out = "pose,cam,point,u,v,du,dv,residual_px,inlier,held_out_px\n";
  out.reserve(out.size() + 96 * data.observations.size());
  auto g = [](double v) { return std::isfinite(v) ? util::Format("%.9g", v) : std::string(); };
  for (size_t k = 0; k < data.observations.size(); ++k) {
    const calibration::CalibrationObservation& o = data.observations[k];
    const Eigen::Vector2d& r = (*in.residuals)[k].residual_px;
    const double held = h && o.camera < static_cast<int>(h->pose_error_px.size()) &&
                                o.sample < static_cast<int>(h->pose_error_px[o.camera].size())
                            ? h->pose_error_px[o.camera][o.sample]
                            : NAN;
    out += util::Format("%d,%d,%d,", o.sample + 1, o.camera, o.point) + g(o.uv.x()) + "," +
           g(o.uv.y()) + "," + g(r.x()) + "," + g(r.y()) + "," + g(r.norm()) + "," +
           (s.inlier[k] ? "1" : "0") + "," + g(held) + "\n";
  }
  return out;
}

}  // namespace vergence::report
