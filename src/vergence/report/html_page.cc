#include "vergence/report/html_page.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace vergence::report {

// Plotly's bundles, embedded by plotly_bundle.S (.incbin of the files CMake found).
extern "C" const char vergence_plotly_bundle_begin[];
extern "C" const char vergence_plotly_bundle_end[];
extern "C" const char vergence_plotly_full_bundle_begin[];
extern "C" const char vergence_plotly_full_bundle_end[];

std::string ScriptSafeJson(const nlohmann::json& data) {
  // NaN and infinities have no JSON form: nlohmann writes them as null, which the pages read
  // as "no value".
  const std::string text = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size() + text.size() / 16);
  for (char c : text) {
    switch (c) {
      case '<':
        out += "\\u003c";
        break;
      case '>':
        out += "\\u003e";
        break;
      case '&':
        out += "\\u0026";
        break;
      default:
        out += c;
    }
  }
  return out;
}

double RoundSignificant(double v, int digits) {
  if (!std::isfinite(v)) return v;
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return std::strtod(buf, nullptr);
}

void AppendBase64(std::string* out, const uint8_t* data, size_t n) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  out->reserve(out->size() + (n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t b0 = data[i], b1 = i + 1 < n ? data[i + 1] : 0, b2 = i + 2 < n ? data[i + 2] : 0;
    const uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out->push_back(kAlphabet[(v >> 18) & 63]);
    out->push_back(kAlphabet[(v >> 12) & 63]);
    out->push_back(i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=');
    out->push_back(i + 2 < n ? kAlphabet[v & 63] : '=');
  }
}

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const std::string& PlotlyBundle(PlotlyBundleKind kind) {
  if (kind == PlotlyBundleKind::kFull) {
    static const std::string full(
        vergence_plotly_full_bundle_begin,
        vergence_plotly_full_bundle_end - vergence_plotly_full_bundle_begin);
    return full;
  }
  static const std::string cartesian(vergence_plotly_bundle_begin,
                                     vergence_plotly_bundle_end - vergence_plotly_bundle_begin);
  return cartesian;
}

namespace {

constexpr const char* kStyle = R"css(
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0;
       color: #1d2330; background: #f6f7f9; }
header { background: #1d2a3a; color: #fff; padding: 14px 24px; }
header h1 { font-size: 20px; margin: 0 0 4px 0; font-weight: 600; }
header p { margin: 0; color: #c9d3df; font-size: 13px; }
main { padding: 12px 24px 32px 24px; }
.note { background: #fff6dc; border: 1px solid #e8d28c; padding: 8px 12px; margin: 8px 0;
        font-size: 13px; border-radius: 4px; }
.card { background: #fff; border: 1px solid #dde2e8; border-radius: 6px; padding: 10px 14px;
        margin: 10px 0; }
.card h2 { font-size: 15px; margin: 2px 0 8px 0; font-weight: 600; }
.controls { display: flex; flex-wrap: wrap; gap: 16px; align-items: center; font-size: 13px; }
.controls label { display: flex; gap: 6px; align-items: center; }
.panels { display: flex; flex-wrap: wrap; gap: 10px; }
.panel { flex: 1 1 520px; min-width: 420px; }
.plot { width: 100%; height: 520px; }
table.summary { border-collapse: collapse; font-size: 13px; }
table.summary td { padding: 2px 12px 2px 0; }
table.summary td:first-child { color: #5a6472; }
input[type=range] { width: 260px; }
)css";

// The helpers every page script uses (VG): the embedded data, escaping for the strings handed
// to Plotly (whose labels understand a few tags and character references), number formatting
// and element builders that only ever set text.
constexpr const char* kHelpers = R"js(
const VG = (() => {
  const data = JSON.parse(document.getElementById('vergence-data').textContent);
  const esc = (s) => String(s).replace(/&/g, '&amp;').replace(/</g, '&lt;')
                               .replace(/>/g, '&gt;');
  const fmt = (v, digits = 5) => (v === null || v === undefined || Number.isNaN(v))
      ? '–' : Number(v).toPrecision(digits).replace(/\.?0+(e|$)/, '$1');
  function el(tag, parent, text, cls) {
    const e = document.createElement(tag);
    if (text !== undefined) e.textContent = text;
    if (cls) e.className = cls;
    if (parent) parent.appendChild(e);
    return e;
  }
  function summary(parent, rows) {
    const t = el('table', parent, undefined, 'summary');
    for (const [k, v] of rows) {
      const tr = el('tr', t);
      el('td', tr, k);
      el('td', tr, v);
    }
    return t;
  }
  const config = {displaylogo: false, responsive: true};
  window.vergencePage = {data, rendered: false};
  return {data, esc, fmt, el, summary, config};
})();
)js";

}  // namespace

std::string HtmlPage(const std::string& title, const nlohmann::json& data,
                     const std::string& script, PlotlyBundleKind bundle, const std::string& style) {
  std::string out;
  const std::string& plotly = PlotlyBundle(bundle);
  out.reserve(plotly.size() + 4096 + script.size() + data.size() * 16);
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  out += "<title>" + HtmlEscape(title) + "</title>\n<style>" + std::string(kStyle) + style +
         "</style>\n</head>\n<body>\n";
  out += "<script type=\"application/json\" id=\"vergence-data\">";
  out += ScriptSafeJson(data);
  out += "</script>\n<script>\n";
  out += plotly;
  out += "\n</script>\n<script>\n\"use strict\";\n";
  out += kHelpers;
  out += "(() => {\n";  // the page's names stay out of the global scope (window.top, ...)
  out += script;
  out += "\n})();\n</script>\n</body>\n</html>\n";
  return out;
}

}  // namespace vergence::report
