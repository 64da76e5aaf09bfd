#include "vergence/batch/results_html.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "vergence/report/html_page.h"

namespace vergence::batch {
namespace {

using nlohmann::json;

// The page's script: the header, the failed expectations, the results table with its sort
// and filters, and one plot per experiment with a numeric swept parameter.
constexpr const char* kBatchScript = R"js(
const D = VG.data, R = D.runs, n = R.id.length;
const header = VG.el('header', document.body);
VG.el('h1', header, D.title);
const C = D.counts;
VG.el('p', header, 'vergence batch: ' + D.experiments.length + ' experiment(s), ' + C.runs +
      ' run(s): ' + C.ok + ' ok, ' + C.failed + ' failed, ' + C.missing + ' missing' +
      (D.expectations.checked || D.expectations.failures.length
           ? '; expectations: ' + D.expectations.checked + ' condition(s) checked, ' +
                 D.expectations.failures.length + ' failed' : ''));
const main = VG.el('main', document.body);
const files = VG.el('p', main, 'Every run is a row of ');
const link = (text, href) => { const a = VG.el('a', files, text); a.href = href; return a; };
link('results.csv', D.files.csv).id = 'csv-link';
files.append(' (with each run\'s wall time) and of the tables in ');
link('report.md', D.files.markdown);
files.append('; each run\'s folder <experiment>/<id>/ holds its parameters, outputs and record.');
if (D.expectations.failures.length) {
  const f = VG.el('div', main, undefined, 'note');
  f.id = 'failed-expectations';
  VG.el('strong', f, 'Failed expectations');
  const ul = VG.el('ul', f);
  for (const x of D.expectations.failures) VG.el('li', ul, x.message);
}

// ---- the results table ----
// Parameters as results.csv writes them (shortest round trip), metrics to six digits.
const fmtCell = (v, exact) => v === null || v === undefined ? '' : typeof v === 'number'
    ? (Number.isInteger(v) || exact ? String(v) : VG.fmt(v, 6)) : String(v);
const expectText = (i) => !D.experiments[R.experiment[i]].expect.length ? ''
    : R.expectation_failed[i] ? 'failed' : 'met';
const cols = [
  {label: 'experiment', get: (i) => D.experiments[R.experiment[i]].name},
  {label: 'id', get: (i) => R.id[i]},
  {label: 'status', get: (i) => R.status[i]},
  {label: 'expectations', get: expectText}];
D.columns.params.forEach((p, k) => cols.push({label: p, kind: 'param', exact: true,
                                             get: (i) => R.params[k][i]}));
D.columns.metrics.forEach((m, k) => cols.push({label: m, kind: 'metric',
                                              get: (i) => R.metrics[k][i]}));
cols.push({label: 'error', get: (i) => R.error[i]});
const card = VG.el('div', main, undefined, 'card');
VG.el('h2', card, 'Runs');
const controls = VG.el('div', card, undefined, 'controls');
const el = (tag, parent, text, id) => { const e = VG.el(tag, parent, text); if (id) e.id = id; return e; };
const expSel = el('select', VG.el('label', controls, 'experiment '), undefined, 'experiment');
el('option', expSel, 'all').value = '';
D.experiments.forEach((e, k) => { el('option', expSel, e.name).value = String(k); });
const statusSel = el('select', VG.el('label', controls, 'status '), undefined, 'status');
for (const s of ['', 'ok', 'failed', 'interrupted', 'missing', 'expectation failed']) {
  el('option', statusSel, s || 'all').value = s;
}
const filterLabel = VG.el('label', controls, 'filter ');
const filter = el('input', filterLabel, undefined, 'filter');
filter.type = 'search';
filter.size = 40;
filter.placeholder = 'alpha>=10 gain=2 text';
const shownCount = el('span', controls, '', 'shown-count');
const filterNote = el('div', card, '', 'filter-note');
filterNote.className = 'hint';
const scroll = VG.el('div', card, undefined, 'table-scroll');
const table = el('table', scroll, undefined, 'results');
table.className = 'results';
const thead = VG.el('thead', table), tbody = VG.el('tbody', table);
const MAX_ROWS = 1000;
const sort = {col: -1, dir: 1};

// A cell's value for sorting: numbers (booleans as 0/1) before strings; empty last.
function compare(a, b) {
  const e = (v) => v === null || v === undefined || v === '';
  if (e(a) || e(b)) return e(a) - e(b);
  const na = typeof a === 'boolean' ? +a : a, nb = typeof b === 'boolean' ? +b : b;
  if (typeof na === 'number' && typeof nb === 'number') return na - nb;
  if (typeof na === 'number') return -1;
  if (typeof nb === 'number') return 1;
  return String(na) < String(nb) ? -1 : String(na) > String(nb) ? 1 : 0;
}

// The filter line: words "COLUMN OP VALUE" (OP one of >= <= != = < >) on a column, other
// words a text some cell of the row contains (case-insensitive).
function parseFilter(text) {
  const conds = [], words = [], unknown = [];
  for (const w of text.trim().split(/\s+/).filter((w) => w)) {
    const m = /^([^<>=!]+)(>=|<=|!=|=|<|>)(.*)$/.exec(w);
    if (!m) { words.push(w.toLowerCase()); continue; }
    const c = cols.findIndex((c) => c.label === m[1]) >= 0
        ? cols.findIndex((c) => c.label === m[1])
        : cols.findIndex((c) => c.label.toLowerCase() === m[1].toLowerCase());
    if (c < 0) { unknown.push(m[1]); continue; }
    conds.push({col: c, op: m[2], value: m[3]});
  }
  return {conds, words, unknown};
}

// "COLUMN=VALUE": the number, or the cell's text.
function equal(v, cond) {
  const num = Number(cond.value);
  if ((typeof v === 'number' || typeof v === 'boolean') && cond.value !== '' &&
      Number.isFinite(num)) {
    return (typeof v === 'boolean' ? +v : v) === num;
  }
  return fmtCell(v, true) === cond.value;
}

function holds(cond, i) {
  const v = cols[cond.col].get(i), num = Number(cond.value);
  const isNum = typeof v === 'number' || typeof v === 'boolean';
  const x = typeof v === 'boolean' ? +v : v;
  switch (cond.op) {
    case '>=': return isNum && x >= num;
    case '<=': return isNum && x <= num;
    case '>': return isNum && x > num;
    case '<': return isNum && x < num;
    case '=': return equal(v, cond);
    default: return !equal(v, cond);
  }
}

function selectedRows() {
  const exp = expSel.value, st = statusSel.value, f = parseFilter(filter.value);
  filterNote.textContent = f.unknown.length ? 'no column named ' + f.unknown.join(', ') +
      ' (columns: ' + cols.map((c) => c.label).join(', ') + ')' : '';
  const rows = [];
  for (let i = 0; i < n; ++i) {
    if (exp !== '' && R.experiment[i] !== Number(exp)) continue;
    if (st === 'expectation failed' ? !R.expectation_failed[i] : st !== '' && R.status[i] !== st) {
      continue;
    }
    if (!f.conds.every((c) => holds(c, i))) continue;
    if (f.words.length) {
      const text = cols.map((c) => fmtCell(c.get(i), c.exact)).join('\u0001').toLowerCase();
      if (!f.words.every((w) => text.includes(w))) continue;
    }
    rows.push(i);
  }
  if (sort.col >= 0) {
    const g = cols[sort.col].get;
    rows.sort((a, b) => {
      const c = compare(g(a), g(b));
      const e = (v) => v === null || v === undefined || v === '';
      return (e(g(a)) || e(g(b)) ? c : sort.dir * c) || a - b;
    });
  }
  return rows;
}

function renderTable() {
  const rows = selectedRows();
  // Columns without a value in the selected experiment's runs are left out.
  const exp = expSel.value;
  const scope = [];
  for (let i = 0; i < n; ++i) if (exp === '' || R.experiment[i] === Number(exp)) scope.push(i);
  const visible = cols.map((c, k) => k < 4 || scope.some((i) => fmtCell(c.get(i), c.exact) !== ''));
  thead.textContent = '';
  const hr = VG.el('tr', thead);
  cols.forEach((c, k) => {
    if (!visible[k]) return;
    const th = VG.el('th', hr, c.label + (sort.col === k ? (sort.dir > 0 ? ' ▲' : ' ▼') : ''));
    th.dataset.col = String(k);
    th.className = c.kind || '';
    th.title = 'sort by ' + c.label;
    th.addEventListener('click', () => {
      sort.dir = sort.col === k ? -sort.dir : 1;
      sort.col = k;
      renderTable();
    });
  });
  tbody.textContent = '';
  for (const i of rows.slice(0, MAX_ROWS)) {
    const tr = VG.el('tr', tbody);
    tr.dataset.run = String(i);
    if (R.status[i] !== 'ok') tr.className = 'bad';
    else if (R.expectation_failed[i]) tr.className = 'expect-failed';
    cols.forEach((c, k) => {
      if (!visible[k]) return;
      const v = c.get(i);
      const td = VG.el('td', tr, fmtCell(v, c.exact));
      if (typeof v === 'number') td.className = 'num';
    });
  }
  shownCount.textContent = rows.length === n ? n + ' runs'
      : rows.length + ' of ' + n + ' runs match';
  if (rows.length > MAX_ROWS) {
    shownCount.textContent += '; the first ' + MAX_ROWS + ' are shown (every run: results.csv)';
  }
  window.vergencePage.table = {rows: rows.slice(0, MAX_ROWS), matching: rows.length};
}
for (const c of [expSel, statusSel]) c.addEventListener('change', renderTable);
filter.addEventListener('input', renderTable);
renderTable();

// ---- the plots: a metric against a numeric swept parameter ----
const numericOf = (v) => typeof v === 'boolean' ? +v : v;
function plotTraces(e, k, metric, x) {
  const mi = D.columns.metrics.indexOf(metric), xi = D.columns.params.indexOf(x);
  const others = e.swept.filter((p) => p !== x).map((p) => D.columns.params.indexOf(p));
  const series = new Map();
  for (let i = 0; i < n; ++i) {
    if (R.experiment[i] !== k || R.status[i] !== 'ok') continue;
    const xv = R.params[xi][i], yv = numericOf(R.metrics[mi][i]);
    if (typeof xv !== 'number' || typeof yv !== 'number' || !Number.isFinite(yv)) continue;
    const label = others.map((p) => D.columns.params[p] + '=' + fmtCell(R.params[p][i], true))
        .join(', ');
    if (!series.has(label)) series.set(label, []);
    series.get(label).push(i);
  }
  const traces = [];
  for (const [label, runs] of [...series.entries()].sort((a, b) => compare(a[0], b[0]))) {
    runs.sort((a, b) => R.params[xi][a] - R.params[xi][b]);
    traces.push({type: 'scatter', mode: runs.length > 1 ? 'lines+markers' : 'markers',
      x: runs.map((i) => R.params[xi][i]), y: runs.map((i) => numericOf(R.metrics[mi][i])),
      customdata: runs, name: VG.esc(label || metric), showlegend: series.size > 1,
      marker: {size: 8, symbol: runs.map((i) => R.expectation_failed[i] ? 'x' : 'circle'),
               line: {width: 1, color: '#1d2330'}},
      hoverinfo: 'text', hoverlabel: {align: 'left'},
      text: runs.map((i) => ['run ' + R.id[i] + ' (' + e.name + ')']
          .concat(e.swept.map((p) => p + ' = ' +
                                     fmtCell(R.params[D.columns.params.indexOf(p)][i], true)))
          .concat([metric + ' = ' + fmtCell(R.metrics[mi][i])])
          .concat(R.expectation_failed[i] ? ['an expectation failed'] : [])
          .map(VG.esc).join('<br>'))});
  }
  return traces;
}
const plots = [];
D.experiments.forEach((e, k) => {
  if (!e.numeric_swept.length || !e.metrics.length) return;
  const box = VG.el('div', main, undefined, 'card');
  VG.el('h2', box, e.name + ' (' + e.command + ')');
  if (e.description) VG.el('p', box, e.description, 'hint');
  if (e.expect.length) VG.el('p', box, 'Expected: ' + e.expect.join(', '), 'hint');
  const c = VG.el('div', box, undefined, 'controls');
  const metric = el('select', VG.el('label', c, 'metric '), undefined, 'metric-' + k);
  for (const m of e.metrics) el('option', metric, m).value = m;
  metric.value = e.plotted.length ? e.plotted[0] : e.metrics[0];
  const x = el('select', VG.el('label', c, 'against '), undefined, 'x-' + k);
  for (const p of e.numeric_swept) el('option', x, p).value = p;
  const div = el('div', box, undefined, 'plot-' + k);
  div.className = 'plot batch-plot';
  const p = {div, metric, x, experiment: k};
  p.render = () => Plotly.react(div, plotTraces(e, k, metric.value, x.value), {
      margin: {l: 70, r: 20, t: 20, b: 50}, hovermode: 'closest',
      xaxis: {title: {text: VG.esc(x.value)}, zeroline: false},
      yaxis: {title: {text: VG.esc(metric.value)}, zeroline: false},
      legend: {title: {text: VG.esc(e.swept.filter((q) => q !== x.value).join(', '))}}},
      VG.config);
  metric.addEventListener('change', p.render);
  x.addEventListener('change', p.render);
  plots.push(p);
});
window.vergencePage.plots = plots;
Promise.all(plots.map((p) => p.render())).then(() => {
  window.vergencePage.rendered_ms = performance.now();
  window.vergencePage.rendered = true;
});
)js";

// The page's own style rules: the table and the plots (the shared style sheet has the rest).
constexpr const char* kBatchStyle = R"css(
.table-scroll { overflow: auto; max-height: 480px; margin-top: 8px; }
table.results { border-collapse: collapse; font-size: 12px; white-space: nowrap; }
table.results th { position: sticky; top: 0; background: #e9edf2; cursor: pointer;
                   text-align: left; padding: 4px 8px; border-bottom: 1px solid #c5ccd6; }
table.results th.param { background: #e3ecf7; }
table.results td { padding: 2px 8px; border-bottom: 1px solid #eef0f3; }
table.results td.num { text-align: right; font-variant-numeric: tabular-nums; }
table.results tr.bad td { background: #fbe3e1; }
table.results tr.expect-failed td { background: #fff1d6; }
table.results tbody tr:hover td { background: #eef4fb; }
.hint { color: #5a6472; font-size: 13px; margin: 4px 0; }
.batch-plot { height: 420px; }

)css";

json Value(const json& v) { return v.is_null() ? json() : v; }

}  // namespace

std::string ResultsHtml(const Manifest& m, const Records& records,
                        const std::vector<ExpectationFailure>& failures, int checked) {
  const std::vector<const Run*> runs = m.AllRuns();
  const ResultColumns columns = ResultsColumns(m, runs, records);
  json d;
  d["format"] = "vergence.batch-page/1";
  d["title"] = m.title.empty() ? std::string("Batch results") : m.title;
  d["files"] = {{"csv", "results.csv"}, {"markdown", "report.md"}};
  int ok = 0, failed = 0, missing = 0;
  for (const Run* r : runs) {
    const auto it = records.find(RunKey(*r));
    ok += it != records.end() && it->second.status == "ok";
    failed += it != records.end() && it->second.status != "ok";
    missing += it == records.end();
  }
  d["counts"] = {{"runs", runs.size()}, {"ok", ok}, {"failed", failed}, {"missing", missing}};
  json fails = json::array();
  std::set<std::string> failed_runs;
  for (const ExpectationFailure& f : failures) {
    fails.push_back({{"experiment", f.experiment},
                     {"id", f.id},
                     {"metric", f.metric},
                     {"condition", f.condition},
                     {"actual", f.actual},
                     {"message", f.Message()}});
    failed_runs.insert(f.experiment + "/" + f.id);
  }
  d["expectations"] = {{"checked", checked}, {"failures", fails}};
  std::vector<std::string> param_columns;
  for (const std::string& p : columns.params) param_columns.push_back(ParameterColumn(p));
  d["columns"] = {{"params", param_columns}, {"metrics", columns.metric_columns}};

  json experiments = json::array();
  for (const Experiment& e : m.experiments) {
    json swept = json::array(), numeric = json::array();
    for (const std::string& p : e.swept) {
      swept.push_back(ParameterColumn(p));
      bool all_numbers = !e.runs.empty();
      for (const Run& r : e.runs)
        all_numbers = all_numbers && r.params.value(p, json()).is_number();
      if (all_numbers) numeric.push_back(ParameterColumn(p));
    }
    // The metrics with a number or boolean in some ok run, by their column names.
    json metrics = json::array();
    for (size_t k = 0; k < columns.metrics.size(); ++k) {
      const bool plottable = std::any_of(e.runs.begin(), e.runs.end(), [&](const Run& r) {
        const auto it = records.find(RunKey(r));
        if (it == records.end() || it->second.status != "ok") return false;
        const json& v = it->second.metrics.value(columns.metrics[k], json());
        return v.is_number() || v.is_boolean();
      });
      if (plottable) metrics.push_back(columns.metric_columns[k]);
    }
    json plotted = json::array();
    for (const std::string& k : ChosenMetrics(e, records).plotted) {
      const auto at = std::find(columns.metrics.begin(), columns.metrics.end(), k);
      if (at != columns.metrics.end()) {
        plotted.push_back(columns.metric_columns[at - columns.metrics.begin()]);
      }
    }
    json expect = json::array();
    for (const Expectation& x : e.expect) {
      for (const Condition& c : x.conditions) expect.push_back(x.metric + " " + c.text);
    }
    experiments.push_back({{"name", e.name},
                           {"command", e.command},
                           {"description", e.description},
                           {"swept", swept},
                           {"numeric_swept", numeric},
                           {"metrics", metrics},
                           {"plotted", plotted},
                           {"expect", expect}});
  }
  d["experiments"] = experiments;

  json experiment = json::array(), id = json::array(), status = json::array(),
       expectation_failed = json::array(), error = json::array();
  json params = json::array(), metrics = json::array();
  for (size_t k = 0; k < columns.params.size(); ++k) params.push_back(json::array());
  for (size_t k = 0; k < columns.metrics.size(); ++k) metrics.push_back(json::array());
  for (const Run* r : runs) {
    const Experiment& e = m.experiments[r->experiment_index];
    const auto it = records.find(RunKey(*r));
    experiment.push_back(r->experiment_index);
    id.push_back(r->id);
    status.push_back(it == records.end() ? std::string("missing") : it->second.status);
    expectation_failed.push_back(failed_runs.count(RunKey(*r)) ? 1 : 0);
    const std::string& err = it == records.end() ? std::string() : it->second.error;
    error.push_back(err.substr(0, err.find('\n')));
    for (size_t k = 0; k < columns.params.size(); ++k) {
      const std::string& p = columns.params[k];
      const bool swept = std::find(e.swept.begin(), e.swept.end(), p) != e.swept.end();
      params[k].push_back(swept && r->params.contains(p) ? Value(r->params[p]) : json());
    }
    for (size_t k = 0; k < columns.metrics.size(); ++k) {
      metrics[k].push_back(it != records.end()
                               ? Value(it->second.metrics.value(columns.metrics[k], json()))
                               : json());
    }
  }
  d["runs"] = {{"experiment", experiment}, {"id", id},
               {"status", status},         {"expectation_failed", expectation_failed},
               {"error", error},           {"params", params},
               {"metrics", metrics}};
  return report::HtmlPage(d["title"].get<std::string>(), d, kBatchScript,
                          report::PlotlyBundleKind::kCartesian, kBatchStyle);
}

}  // namespace vergence::batch
