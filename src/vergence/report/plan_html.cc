#include "vergence/report/plan_html.h"

#include <algorithm>
#include <cmath>

#include "vergence/report/html_page.h"
#include "vergence/report/page_parts.h"
#include "vergence/util/units.h"

namespace vergence::report {
namespace {

// The page's script: header, summary, the 3D view, the σ bars.
constexpr const char* kPlanScript = R"js(
const D = VG.data, P = D.poses, S = D.summary || {};
const style = document.createElement('style');
style.textContent = '.panel.poses { flex: 3 1 640px; } .panel.sigma { flex: 2 1 420px; }';
document.head.appendChild(style);
const n = P.x.length;
const header = VG.el('header', document.body);
VG.el('h1', header, D.title);
VG.el('p', header, 'vergence plan-calibration: ' + n + ' poses chosen from ' + S.candidates +
      ' candidates (' + S.usable_candidates + ' usable), ' + S.criterion + ', ' + S.noise_px +
      ' px noise');
const main = VG.el('main', document.body);
const top = VG.el('div', main, undefined, 'card');
VG.el('h2', top, 'Summary');
const rows = [['poses', String(n)],
              ['path through the poses', VG.fmt(S.path_length_m, 4) + ' m (nearest neighbour ' +
               VG.fmt(S.path_length_nearest_neighbour_m, 4) + ' m)'],
              ['log det of the information', VG.fmt(S.log_det_information, 6)],
              ['largest centre σ', VG.fmt(S.max_centre_std_mm, 4) + ' mm'],
              ['largest rotation σ', VG.fmt(S.max_rotation_std_deg, 4) + ' deg'],
              ['poses each camera sees', D.cameras.map((c, k) => c.name + ' ' +
               S.views_per_camera[k]).join(', ')]];
if (S.refine && S.refine.enabled) {
  rows.push(['refined within the box', S.refine.moved_poses + ' of ' + n + ' poses moved']);
}
if (S.coincident_poses) rows.push(['coinciding poses', String(S.coincident_poses)]);
if (S.target) rows.push(['target', S.target.met ? 'met' : 'NOT met']);
if (S.task) rows.push(['task: expected P(stable)', VG.fmt(S.task.mean_p_stable, 4)]);
VG.summary(top, rows);

const row = VG.el('div', main, undefined, 'panels');
const card3 = VG.el('div', VG.el('div', row, undefined, 'panel poses'), undefined, 'card');
VG.el('h2', card3, 'The planned poses');
VG.el('div', card3, 'Poses numbered in the order the robot visits them, joined by its path; ' +
      'grey: ' + (D.candidates.shown < D.candidates.total ? D.candidates.shown + ' of the ' +
      D.candidates.total + ' candidates (every ' + D.candidates.stride + '-th)' : 'the ' +
      D.candidates.total + ' candidates') + '. Drag to turn the view.', 'note');
const div3 = VG.el('div', card3, undefined, 'plot');
div3.id = 'plot-poses';
div3.style.height = '700px';
const seenBy = (i) => D.cameras.filter((_, c) => P.seen[i][c]).map((c) => c.name);
function poseText(i) {
  const lines = ['pose ' + (i + 1) + ' of ' + n + ': (' + [P.x[i], P.y[i], P.z[i]].map((x) =>
                 VG.fmt(x, 6)).join(', ') + ') m'];
  if (P.orientation) lines.push('orientation q = (' + P.orientation[i].map((x) =>
                                VG.fmt(x, 5)).join(', ') + ')');
  lines.push(P.line && P.line[i] ? 'line ' + P.line[i] + ' of the candidates file'
                                 : 'candidate ' + P.candidate[i]);
  lines.push('seen by ' + (seenBy(i).join(', ') || 'no camera'));
  return lines.map(VG.esc).join('<br>');
}
const traces3 = frustumTraces3d(D.cameras, {colour: '#3b4cc0', legend: 'nominal cameras'});
traces3.push({type: 'scatter3d', mode: 'markers', x: D.candidates.x, y: D.candidates.y,
              z: D.candidates.z, marker: {size: 1.6, color: '#9aa3ad', opacity: 0.5},
              name: 'candidates', hoverinfo: 'skip'});
traces3.push({type: 'scatter3d', mode: 'lines', x: P.x, y: P.y, z: P.z, name: 'path',
              line: {color: '#f28e2b', width: 4}, hoverinfo: 'skip'});
traces3.push({type: 'scatter3d', mode: 'markers+text', x: P.x, y: P.y, z: P.z,
              text: P.x.map((_, i) => String(i + 1)), textposition: 'top center',
              textfont: {size: 11, color: '#7a3e00'}, name: 'planned poses',
              marker: {size: 5, color: P.x.map((_, i) => i), colorscale: 'Viridis',
                       line: {color: '#222', width: 1}},
              hovertext: P.x.map((_, i) => poseText(i)), hoverinfo: 'text'});
const scene = {aspectmode: 'data', xaxis: {title: {text: 'x [m]'}},
               yaxis: {title: {text: 'y [m]'}}, zaxis: {title: {text: 'z [m]'}},
               camera: {eye: {x: -1.3, y: -1.3, z: 0.8}}};

const cardS = VG.el('div', VG.el('div', row, undefined, 'panel sigma'), undefined, 'card');
VG.el('h2', cardS, 'Predicted σ per parameter');
VG.el('div', cardS, 'The plan beside the baseline: ' + D.baseline_label + '. σ at ' + S.noise_px +
      ' px pixel noise, from the information of the planned observations.', 'note');
const sPanels = VG.el('div', cardS);
const groups = [['deg', 'rotations', 'σ [deg]'], ['mm', 'centres and tool point', 'σ [mm]']];
const bars = [];
// Every chart's box first, so that each is drawn at its final width.
const shown = groups.filter(([unit]) => D.parameters.some((p) => p.unit === unit));
const sDivs = shown.map(([unit]) => {
  const d = VG.el('div', sPanels, undefined, 'plot');
  d.id = 'plot-sigma-' + unit;
  d.style.height = '330px';
  return d;
});
for (const [k, [unit, what, title]] of shown.entries()) {
  const ps = D.parameters.filter((p) => p.unit === unit);
  const d = sDivs[k];
  const names = ps.map((p) => VG.esc(p.name));
  const hover = (p, which) => VG.esc(p.name + ': ' + which + ' σ ' + VG.fmt(
      which === 'planned' ? p.sigma : p.baseline_sigma, 4) + ' ' + unit + (p.baseline_sigma ?
      ' (plan / baseline ' + VG.fmt(p.sigma / p.baseline_sigma, 3) + ')' : ''));
  bars.push(Plotly.react(d, [
      {type: 'bar', x: names, y: ps.map((p) => p.sigma), name: 'planned', marker: {color: '#2166ac'},
       hovertext: ps.map((p) => hover(p, 'planned')), hoverinfo: 'text'},
      {type: 'bar', x: names, y: ps.map((p) => p.baseline_sigma), name: VG.esc('baseline'),
       marker: {color: '#bdbdbd'}, hovertext: ps.map((p) => hover(p, 'baseline')),
       hoverinfo: 'text'}],
      {barmode: 'group', hovermode: 'closest', margin: {l: 60, r: 10, t: 40, b: 10},
       xaxis: {type: 'category', tickangle: -35, automargin: true},
       yaxis: {title: {text: what + ' ' + title}, rangemode: 'tozero'},
       legend: {orientation: 'h', x: 0, y: 1.02, yanchor: 'bottom'}},
      VG.config));
}
// Drawn once every box is in place (at its final width).
const p3 = Plotly.react(div3, traces3, {scene: scene, margin: {l: 0, r: 0, t: 10, b: 0},
                        legend: {orientation: 'h', y: 0.02}, hovermode: 'closest'}, VG.config);
window.vergencePage.poseText = poseText;
Promise.all([p3].concat(bars)).then(() => {
  window.vergencePage.rendered_ms = performance.now();
  window.vergencePage.rendered = true;
});
)js";

}  // namespace

std::string PlanHtml(const geometry::Rig& nominal,
                     const std::vector<planning::PlanPose>& candidates,
                     const planning::CalibrationPlan& plan, const planning::PlanOptions& options,
                     const PlanPageOptions& o) {
  nlohmann::json d;
  d["format"] = "vergence.plan-page/1";
  d["title"] = o.title;
  d["summary"] = o.summary;
  d["baseline_label"] = o.baseline_label;
  // The tracked point of a pose (what the cameras see).
  auto tracked = [&](const planning::PlanPose& p) -> Eigen::Vector3d {
    return options.orientations ? Eigen::Vector3d(p.position + p.orientation * options.tool_offset)
                                : p.position;
  };
  nlohmann::json cameras = nlohmann::json::array();
  for (const geometry::Camera& cam : nominal.cameras) {
    double depth = 0.05;  // to just beyond the farthest planned pose
    for (const planning::PlanPose& p : plan.poses) {
      depth = std::max(depth, 1.1 * cam.PointInCam(tracked(p)).z());
    }
    cameras.push_back(FrustumJson(cam, depth));
  }
  d["cameras"] = cameras;
  std::vector<double> x, y, z;
  std::vector<int> line;
  nlohmann::json orientation = nlohmann::json::array(), seen = nlohmann::json::array();
  bool any_line = false;
  for (const planning::PlanPose& p : plan.poses) {
    x.push_back(PageRound(p.position.x(), 10));
    y.push_back(PageRound(p.position.y(), 10));
    z.push_back(PageRound(p.position.z(), 10));
    line.push_back(p.line);
    any_line |= p.line > 0;
    const Eigen::Quaterniond q = p.orientation.normalized();
    orientation.push_back(
        {PageRound(q.w(), 9), PageRound(q.x(), 9), PageRound(q.y(), 9), PageRound(q.z(), 9)});
    nlohmann::json s = nlohmann::json::array();
    for (size_t c = 0; c < nominal.cameras.size(); ++c) {
      s.push_back(!p.observed.empty() ? int{p.observed[c] != 0}
                                      : int{geometry::IsVisible(nominal.cameras[c], tracked(p))});
    }
    seen.push_back(s);
  }
  d["poses"] = {{"x", x}, {"y", y}, {"z", z}, {"candidate", plan.chosen}, {"seen", seen}};
  if (options.orientations) d["poses"]["orientation"] = orientation;
  if (any_line) d["poses"]["line"] = line;
  const int total = static_cast<int>(candidates.size());
  const int stride = std::max(1, (total + o.max_candidates - 1) / std::max(1, o.max_candidates));
  std::vector<double> cx, cy, cz;
  for (int i = 0; i < total; i += stride) {
    cx.push_back(PageRound(candidates[i].position.x(), 7));
    cy.push_back(PageRound(candidates[i].position.y(), 7));
    cz.push_back(PageRound(candidates[i].position.z(), 7));
  }
  d["candidates"] = {
      {"x", cx}, {"y", cy}, {"z", cz}, {"total", total}, {"shown", cx.size()}, {"stride", stride}};
  const planning::PlanPrediction& pr = plan.prediction;
  nlohmann::json params = nlohmann::json::array();
  for (size_t k = 0; k < pr.parameter_names.size(); ++k) {
    const bool rad = pr.parameter_units[k] == "rad";
    const double unit = rad ? util::kRadToDeg : 1e3;
    const double sigma = pr.determined ? pr.Sigma(static_cast<int>(k)) : NAN;
    const double base = k < o.baseline_sigma.size() ? o.baseline_sigma[k] : NAN;
    params.push_back({{"name", pr.parameter_names[k]},
                      {"unit", rad ? "deg" : "mm"},
                      {"sigma", PageRound(sigma * unit)},
                      {"baseline_sigma", PageRound(base * unit)}});
  }
  d["parameters"] = params;
  return HtmlPage(o.title, d, std::string(kFrustumScript) + kPlanScript, PlotlyBundleKind::kFull);
}

}  // namespace vergence::report
