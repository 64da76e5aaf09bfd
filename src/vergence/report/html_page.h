// Self-contained HTML pages: one file that opens from disk with no network. The plotting
// library (one of Plotly's minified bundles, pinned in src/vergence/report/plotly and embedded in
// this library when it is built) is inlined, the page's data is
// embedded as JSON in a <script type="application/json"> element, and the page's own script
// builds the figures from that data. Strings from users' files (camera names, titles) reach
// the page only inside that JSON, with <, > and & written as \u003c, \u003e and \u0026, so no
// string can close the element or open markup; the page's script puts them into the document
// as text.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace vergence::report {

// The JSON text of `data` safe inside a <script> element: nlohmann's dump with every <, > and
// & (which JSON allows only inside strings) written as a \u escape. Parses back to `data`.
std::string ScriptSafeJson(const nlohmann::json& data);

// `v` rounded to `digits` significant digits (a page's JSON then holds the short decimal form);
// NaN and infinities stay as they are (null in the JSON).
double RoundSignificant(double v, int digits = 6);

// Base64 (RFC 4648) of `n` bytes, appended to `out` (data: URIs, VTK's binary arrays).
void AppendBase64(std::string* out, const uint8_t* data, size_t n);

// `text` with &, <, >, " and ' as character references (for the page's <title>).
std::string HtmlEscape(const std::string& text);

// Which of Plotly's bundles a page inlines: the cartesian one (scatter, heat maps, contours,
// bars, histograms; 1.5 MB) for 2D pages, the full one (adding scatter3d, mesh3d and every other
// trace; 4.8 MB) for pages with a 3D view.
enum class PlotlyBundleKind { kCartesian, kFull };

// Plotly's minified bundle of that kind, embedded in the library at build time (CMake checks at
// configure time that it has no "</script").
const std::string& PlotlyBundle(PlotlyBundleKind kind = PlotlyBundleKind::kCartesian);

// A whole page: <title> `title` (escaped), the shared style sheet, `data` as the JSON element
// with id "vergence-data", Plotly's `bundle`, the shared helpers of the page scripts (`VG`: the
// data, text escaping for Plotly labels, number formatting, element builders that set textContent)
// and then `script`, the page's own code; `style`, the page's own CSS rules, follows the shared
// style sheet.
std::string HtmlPage(const std::string& title, const nlohmann::json& data,
                     const std::string& script,
                     PlotlyBundleKind bundle = PlotlyBundleKind::kCartesian,
                     const std::string& style = "");

}  // namespace vergence::report
