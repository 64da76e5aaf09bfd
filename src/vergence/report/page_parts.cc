#include "vergence/report/page_parts.h"

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

namespace vergence::report {

double PageRound(double v, int digits) {
  if (!std::isfinite(v)) return v;
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return std::strtod(buf, nullptr);
}

nlohmann::json FrustumJson(const geometry::Camera& cam, double depth) {
  const double w = cam.width > 0 ? cam.width : 2 * cam.K(0, 2);
  const double h = cam.height > 0 ? cam.height : 2 * cam.K(1, 2);
  const Eigen::Matrix3d k_inv = cam.K.inverse();
  nlohmann::json corners = nlohmann::json::array();
  for (const auto& [u, v] :
       std::vector<std::pair<double, double>>{{0, 0}, {w, 0}, {w, h}, {0, h}}) {
    const Eigen::Vector3d ray = k_inv * Eigen::Vector3d(u, v, 1.0);
    const Eigen::Vector3d far = cam.c + cam.R.transpose() * (depth * ray / ray.z());
    corners.push_back({PageRound(far.x(), 9), PageRound(far.y(), 9), PageRound(far.z(), 9)});
  }
  const Eigen::Vector3d a = cam.OpticalAxis();
  return {
      {"name", cam.name},
      {"centre", {PageRound(cam.c.x(), 10), PageRound(cam.c.y(), 10), PageRound(cam.c.z(), 10)}},
      {"axis", {PageRound(a.x(), 9), PageRound(a.y(), 9), PageRound(a.z(), 9)}},
      {"corners", corners}};
}

const char* const kFrustumScript = R"js(
// The edges of a frustum: centre to each corner, then the corners' rectangle (null: a break).
function frustumPath(c) {
  const p = [];
  for (const q of c.corners) p.push(c.centre, q, null);
  for (let k = 0; k <= 4; ++k) p.push(c.corners[k % 4]);
  return p;
}
function frustumTraces2d(cameras, h, v, style) {
  const tr = [];
  cameras.forEach((c, k) => {
    const p = frustumPath(c);
    tr.push({type: 'scatter', mode: 'lines', x: p.map((q) => q ? q[h] : null),
             y: p.map((q) => q ? q[v] : null), line: {color: style.colour, width: style.width || 1.5,
             dash: style.dash || 'solid'}, name: VG.esc(style.legend), legendgroup: style.legend,
             showlegend: k === 0, hoverinfo: 'skip'});
    tr.push({type: 'scatter', mode: style.names === false ? 'markers' : 'markers+text',
             x: [c.centre[h]], y: [c.centre[v]],
             marker: {size: 9, color: style.colour, symbol: 'square'}, text: [VG.esc(c.name)],
             textposition: k % 2 ? 'top center' : 'bottom center', legendgroup: style.legend,
             textfont: {size: 12, color: style.colour}, showlegend: false, cliponaxis: false,
             hovertext: [VG.esc(style.legend + ' ' + c.name + ': centre (' +
                                c.centre.map((x) => VG.fmt(x, 6)).join(', ') + ') m')],
             hoverinfo: 'text'});
  });
  return tr;
}
function frustumTraces3d(cameras, style) {
  const tr = [];
  cameras.forEach((c, k) => {
    const p = frustumPath(c);
    tr.push({type: 'scatter3d', mode: 'lines', x: p.map((q) => q ? q[0] : null),
             y: p.map((q) => q ? q[1] : null), z: p.map((q) => q ? q[2] : null),
             line: {color: style.colour, width: style.width || 3}, name: VG.esc(style.legend),
             legendgroup: style.legend, showlegend: k === 0, hoverinfo: 'skip'});
    tr.push({type: 'scatter3d', mode: 'markers+text', x: [c.centre[0]], y: [c.centre[1]],
             z: [c.centre[2]], marker: {size: 4, color: style.colour, symbol: 'square'},
             // WebGL labels are drawn as glyphs, not parsed as markup: the name as it is.
             text: [c.name], textposition: 'top center', legendgroup: style.legend,
             textfont: {size: 12, color: style.colour}, showlegend: false,
             hovertext: [VG.esc(style.legend + ' ' + c.name + ': centre (' +
                                c.centre.map((x) => VG.fmt(x, 6)).join(', ') + ') m')],
             hoverinfo: 'text'});
  });
  return tr;
}
)js";

}  // namespace vergence::report
