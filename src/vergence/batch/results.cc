#include "vergence/batch/results.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "vergence/batch/results_html.h"
#include "vergence/report/plot.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/parallel.h"

namespace vergence::batch {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string ColumnName(const std::string& param) {
  return !param.empty() && param[0] == '$' ? param.substr(1) : param;
}

std::string FirstLine(const std::string& s) {
  const size_t n = s.find('\n');
  return n == std::string::npos ? s : s.substr(0, n);
}

// "alpha=15, gain=1": the swept values of a run.
std::string Context(const Experiment& e, const Run& r) {
  std::string s;
  for (const std::string& k : e.swept) {
    if (!r.params.contains(k)) continue;
    s += (s.empty() ? "" : ", ") + ColumnName(k) + "=" + FormatValue(r.params[k]);
  }
  return s;
}

bool Holds(const Condition& c, const json& v) {
  if (c.value.is_boolean() || c.value.is_string()) {
    if (v.type() != c.value.type()) return c.op == "!=";
    return (v == c.value) == (c.op == "==");
  }
  if (!v.is_number()) return false;
  const double a = v.get<double>(), b = c.value.get<double>();
  if (c.op == ">=") return a >= b;
  if (c.op == "<=") return a <= b;
  if (c.op == ">") return a > b;
  if (c.op == "<") return a < b;
  if (c.op == "==") return a == b;
  return a != b;
}

std::string Sanitize(const std::string& s) {
  std::string out;
  for (char c : s)
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ? c : '_';
  return out;
}

const report::Rgb kPalette[] = {{31, 119, 180}, {214, 39, 40},  {44, 160, 44}, {148, 103, 189},
                                {255, 127, 14}, {23, 190, 207}, {140, 86, 75}, {127, 127, 127}};

// Plots `metric` against the numeric swept parameter `x`, one line per combination of the
// other swept values. Returns false when there is nothing to draw.
// The plot of `metric` against the swept parameter `x` over the experiment's ok runs;
// std::nullopt when there is nothing to draw (no numeric values, a single x).
std::optional<report::Plot> PlotMetric(const Experiment& e, const Records& records,
                                       const std::string& metric, const std::string& x) {
  std::map<std::string, std::vector<std::array<double, 2>>> series;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const Run& r : e.runs) {
    const auto it = records.find(RunKey(r));
    if (it == records.end() || it->second.status != "ok") continue;
    const json& m = it->second.metrics;
    if (!m.contains(metric) || !r.params.contains(x) || !r.params[x].is_number()) continue;
    const json& v = m[metric];
    if (!v.is_number() && !v.is_boolean()) continue;
    const double xv = r.params[x].get<double>();
    const double yv = v.is_boolean() ? (v.get<bool>() ? 1.0 : 0.0) : v.get<double>();
    if (!std::isfinite(yv)) continue;
    std::string label;
    for (const std::string& k : e.swept) {
      if (k == x || !r.params.contains(k)) continue;
      label += (label.empty() ? "" : ", ") + ColumnName(k) + "=" + FormatValue(r.params[k]);
    }
    series[label].push_back({xv, yv});
    x0 = std::min(x0, xv);
    x1 = std::max(x1, xv);
    y0 = std::min(y0, yv);
    y1 = std::max(y1, yv);
  }
  if (series.empty() || !(x1 > x0)) return std::nullopt;
  const double pad = y1 > y0 ? 0.06 * (y1 - y0) : std::max(0.5, 0.05 * std::fabs(y0));
  report::PlotOptions po;
  po.width = 720;
  po.height = 480;
  po.equal_aspect = false;
  po.title = metric + " vs " + ColumnName(x) + " (" + e.name + ")";
  po.x_label = ColumnName(x);
  po.y_label = metric;
  const double xpad = 0.03 * (x1 - x0);
  report::Plot plot(x0 - xpad, x1 + xpad, y0 - pad, y1 + pad, po);
  const bool legend = series.size() > 1 && series.size() <= 8;
  int c = 0;
  for (auto& [label, pts] : series) {
    std::sort(pts.begin(), pts.end());
    const report::Rgb color = series.size() <= 8 ? kPalette[c++ % 8] : report::Rgb{31, 119, 180};
    if (series.size() <= 8 && pts.size() > 1) {
      report::PolylineLayer line;
      line.points = pts;
      line.color = color;
      line.label = legend ? label : "";
      plot.Add(std::move(line));
    }
    report::MarkerLayer mk;
    mk.points = pts;
    mk.color = color;
    mk.label = legend && pts.size() == 1 ? label : "";
    plot.Add(std::move(mk));
  }
  return plot;
}

// True when `metric` repeats a swept parameter in every run (e.g. alpha_deg for alpha):
// not worth a plot.
bool EchoesParameter(const Experiment& e, const Records& records, const std::string& metric) {
  for (const std::string& p : e.swept) {
    bool all = true, any = false;
    for (const Run& r : e.runs) {
      const auto it = records.find(RunKey(r));
      if (it == records.end() || it->second.status != "ok") continue;
      const json& m = it->second.metrics;
      if (!m.contains(metric) || !m[metric].is_number() || !r.params.contains(p) ||
          !r.params[p].is_number() ||
          std::fabs(m[metric].get<double>() - r.params[p].get<double>()) >
              1e-9 * std::max(1.0, std::fabs(r.params[p].get<double>()))) {
        all = false;
        break;
      }
      any = true;
    }
    if (all && any) return true;
  }
  return false;
}

}  // namespace

json RunRecord::ToJson(const Run& run) const {
  return {{"format", "vergence.batch-done/1"},
          {"experiment", run.experiment},
          {"id", run.id},
          {"status", status},
          {"exit_code", exit_code},
          {"seconds", seconds},
          {"finished_at", finished_at},
          {"metrics", metrics},
          {"error", error},
          {"files", files}};
}

json FlattenMetrics(const json& summary) {
  json out = json::object();
  if (!summary.is_object()) return out;
  for (const auto& [k, v] : summary.items()) {
    if (v.is_number() || v.is_boolean()) out[k] = v;
    if (v.is_object()) {
      for (const auto& [k2, v2] : v.items()) {
        if (v2.is_number() || v2.is_boolean()) out[k + "." + k2] = v2;
      }
    }
  }
  return out;
}

bool IsTimingMetric(const std::string& name) {
  const size_t dot = name.rfind('.');
  const std::string last = dot == std::string::npos ? name : name.substr(dot + 1);
  auto ends = [&](const std::string& suffix) {
    return last.size() >= suffix.size() &&
           last.compare(last.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return last == "seconds" || ends("_seconds") || ends("per_second");
}

std::string RunDir(const std::string& out_dir, const Run& run) {
  return (fs::path(out_dir) / run.experiment / run.id).string();
}

std::string RunKey(const Run& run) { return run.experiment + "/" + run.id; }

std::optional<RunRecord> ReadRecord(const std::string& run_dir, const Run& run,
                                    std::string* problem) {
  const fs::path dir(run_dir);
  std::error_code ec;
  if (!fs::is_regular_file(dir / kDoneFile, ec)) return std::nullopt;  // not finished
  auto unusable = [&](const std::string& why) -> std::optional<RunRecord> {
    if (problem) *problem = why;
    return std::nullopt;
  };
  if (!fs::is_regular_file(dir / kParamsFile, ec)) return unusable("done.json without params.json");
  try {
    const json done = json::parse(ReadFile((dir / kDoneFile).string()));
    const json params = json::parse(ReadFile((dir / kParamsFile).string()));
    if (done.value("format", "") != "vergence.batch-done/1" || done.value("id", "") != run.id ||
        done.value("experiment", "") != run.experiment) {
      return unusable("done.json is not this run's record");
    }
    const json want = run.Canonical();
    if (params.value("command", json()) != want["command"] ||
        params.value("params", json()) != want["params"] ||
        params.value("outputs", json()) != want["outputs"]) {
      return unusable("params.json does not match the manifest's run");
    }
    RunRecord r;
    r.status = done.at("status").get<std::string>();
    if (r.status != "ok" && r.status != "failed" && r.status != "interrupted") {
      return unusable("done.json has status '" + r.status + "'");
    }
    r.exit_code = done.at("exit_code").get<int>();
    r.seconds = done.at("seconds").get<double>();
    r.finished_at = done.value("finished_at", "");
    r.metrics = done.value("metrics", json::object());
    r.error = done.value("error", "");
    const json files = done.value("files", json::object());
    for (const auto& [name, bytes] : files.items()) {
      const uint64_t want = bytes.get<uint64_t>();
      const fs::path f = dir / name;
      if (!fs::is_regular_file(f, ec)) {
        return unusable(name + " is missing (done.json lists it): the run is incomplete");
      }
      const uint64_t got = fs::file_size(f, ec);
      if (ec || got != want) {
        return unusable(name + " has " + std::to_string(got) + " bytes, done.json recorded " +
                        std::to_string(want) + ": the run is incomplete");
      }
      r.files[name] = want;
    }
    return r;
  } catch (const std::exception& e) {
    return unusable(std::string("unreadable record (") + e.what() + ")");  // not complete
  }
}

std::string ExpectationFailure::Message() const {
  if (metric == "run") {
    return experiment + "/" + id + (context.empty() ? "" : " (" + context + ")") +
           ": no metrics to check, the run " + actual;
  }
  return experiment + "/" + id + (context.empty() ? "" : " (" + context + ")") + ": " + metric +
         (actual.empty() ? "" : (actual[0] == '(' ? " " : " = ") + actual) + " fails " + condition;
}

std::vector<ExpectationFailure> CheckExpectations(const Manifest& m,
                                                  const std::vector<const Run*>& runs,
                                                  const Records& records, int* checked) {
  std::vector<ExpectationFailure> out;
  int n = 0;
  for (const Run* r : runs) {
    const Experiment& e = m.experiments[r->experiment_index];
    if (e.expect.empty()) continue;
    const auto it = records.find(RunKey(*r));
    ExpectationFailure f{e.name, r->id, Context(e, *r), "", "", ""};
    if (it == records.end() || it->second.status != "ok") {
      f.metric = "run";
      f.condition = "the expectations";
      f.actual = it == records.end() ? "has no result"
                                     : "failed (exit " + std::to_string(it->second.exit_code) +
                                           "): " + FirstLine(it->second.error);
      out.push_back(f);
      continue;
    }
    for (const Expectation& x : e.expect) {
      for (const Condition& c : x.conditions) {
        ++n;
        f.metric = x.metric;
        f.condition = c.text;
        if (!it->second.metrics.contains(x.metric)) {
          f.actual = "(not in the run's summary)";
          out.push_back(f);
          continue;
        }
        const json& v = it->second.metrics[x.metric];
        if (!Holds(c, v)) {
          f.actual = v.dump();
          out.push_back(f);
        }
      }
    }
  }
  if (checked) *checked = n;
  return out;
}

ResultColumns ResultsColumns(const Manifest& m, const std::vector<const Run*>& runs,
                             const Records& records) {
  std::set<std::string> params, metrics;
  for (const Run* r : runs) {
    for (const std::string& k : m.experiments[r->experiment_index].swept) params.insert(k);
    const auto it = records.find(RunKey(*r));
    if (it == records.end()) continue;
    for (const auto& [k, v] : it->second.metrics.items()) {
      if (!IsTimingMetric(k)) metrics.insert(k);
    }
  }
  std::set<std::string> param_columns;
  for (const std::string& p : params) param_columns.insert(ColumnName(p));
  ResultColumns c;
  c.params.assign(params.begin(), params.end());
  for (const std::string& k : metrics) {
    c.metrics.push_back(k);
    c.metric_columns.push_back(param_columns.count(k) || k == "experiment" || k == "id" ||
                                       k == "status" || k == "error"
                                   ? "summary." + k
                                   : k);
  }
  return c;
}

ExperimentMetrics ChosenMetrics(const Experiment& e, const Records& records) {
  std::set<std::string> varying;
  std::map<std::string, json> first;
  for (const Run& r : e.runs) {
    const auto it = records.find(RunKey(r));
    if (it == records.end() || it->second.status != "ok") continue;
    for (const auto& [k, v] : it->second.metrics.items()) {
      if (IsTimingMetric(k)) continue;
      if (!first.count(k)) {
        first[k] = v;
      } else if (first[k] != v) {
        varying.insert(k);
      }
    }
  }
  ExperimentMetrics out;
  auto show = [&](const std::string& k) {
    if (std::find(out.shown.begin(), out.shown.end(), k) == out.shown.end()) out.shown.push_back(k);
  };
  for (const Expectation& x : e.expect) show(x.metric);
  for (const std::string& p : e.plots) show(p);
  if (out.shown.empty()) {
    for (const std::string& k : varying) {
      if (out.shown.size() < 4) show(k);
    }
  }
  out.plotted = e.plots;
  if (out.plotted.empty()) {
    for (const std::string& k : varying) {
      if (!EchoesParameter(e, records, k)) out.plotted.push_back(k);
    }
  }
  return out;
}

std::string ParameterColumn(const std::string& param) { return ColumnName(param); }

std::string ResultsCsv(const Manifest& m, const std::vector<const Run*>& runs,
                       const Records& records) {
  const ResultColumns columns = ResultsColumns(m, runs, records);
  const std::vector<std::string>& params = columns.params;
  const std::vector<std::string>& metrics = columns.metrics;
  std::string csv = "experiment,id,status";
  for (const std::string& p : params) csv += "," + CsvField(ColumnName(p));
  for (const std::string& k : columns.metric_columns) csv += "," + CsvField(k);
  csv += ",error,seconds\n";
  for (const Run* r : runs) {
    const Experiment& e = m.experiments[r->experiment_index];
    const auto it = records.find(RunKey(*r));
    csv += CsvField(r->experiment) + "," + r->id + "," +
           (it == records.end() ? "missing" : it->second.status);
    for (const std::string& p : params) {
      const bool swept = std::find(e.swept.begin(), e.swept.end(), p) != e.swept.end();
      csv += "," + (swept && r->params.contains(p) ? CsvField(FormatValue(r->params[p])) : "");
    }
    for (const std::string& k : metrics) {
      csv += ",";
      if (it != records.end() && it->second.metrics.contains(k)) {
        csv += it->second.metrics[k].dump();
      }
    }
    csv += ",";
    if (it != records.end()) csv += CsvField(FirstLine(it->second.error));
    csv += ",";
    if (it != records.end()) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.3f", it->second.seconds);
      csv += buf;
    }
    csv += "\n";
  }
  return csv;
}

std::vector<ExpectationFailure> WriteResults(const Manifest& m, const Records& records,
                                             const std::string& out_dir, int threads) {
  const std::vector<const Run*> runs = m.AllRuns();
  WriteFileDurable((fs::path(out_dir) / "results.csv").string(), ResultsCsv(m, runs, records));
  int checked = 0;
  const std::vector<ExpectationFailure> failures = CheckExpectations(m, runs, records, &checked);
  int ok = 0, failed = 0, missing = 0;
  for (const Run* r : runs) {
    const auto it = records.find(RunKey(*r));
    if (it == records.end()) {
      ++missing;
    } else if (it->second.status == "ok") {
      ++ok;
    } else {
      ++failed;
    }
  }
  std::string md = "# " + (m.title.empty() ? std::string("Batch results") : m.title) + "\n\n";
  md += "Batch of " + std::to_string(m.experiments.size()) + " experiment(s), " +
        std::to_string(runs.size()) + " run(s): " + std::to_string(ok) + " ok, " +
        std::to_string(failed) + " failed, " + std::to_string(missing) +
        " missing. Every row of `results.csv` is one run; each run's folder "
        "`<experiment>/<id>/` holds `params.json`, its outputs and `done.json`.\n\n";
  if (checked > 0 || !failures.empty()) {
    md += "Expectations: " + std::to_string(checked) + " condition(s) checked, " +
          std::to_string(failures.size()) + " failed.\n\n";
  }
  if (!failures.empty()) {
    md += "## Failed expectations\n\n";
    for (const ExpectationFailure& f : failures) md += "- " + f.Message() + "\n";
    md += "\n";
  }
  fs::create_directories(fs::path(out_dir) / "plots");
  // The plots are drawn after the text, on `threads` threads (rendering and PNG encoding are
  // most of what a batch does after its runs).
  std::vector<std::pair<report::Plot, std::string>> plots;
  for (const Experiment& e : m.experiments) {
    md += "## " + e.name + " (`" + e.command + "`)\n\n";
    if (!e.description.empty()) md += e.description + "\n\n";
    if (!e.expect.empty()) {
      md += "Expected:";
      for (const Expectation& x : e.expect) {
        for (const Condition& c : x.conditions) md += " `" + x.metric + " " + c.text + "`";
      }
      md += ".\n\n";
    }
    // Metrics to show: the plotted/expected ones, or those that vary.
    const ExperimentMetrics chosen = ChosenMetrics(e, records);
    const std::vector<std::string>& shown = chosen.shown;
    md += "| id |";
    for (const std::string& k : e.swept) md += " " + ColumnName(k) + " |";
    for (const std::string& k : shown) md += " " + k + " |";
    md += " status |\n|---|";
    for (size_t i = 0; i < e.swept.size() + shown.size() + 1; ++i) md += "---|";
    md += "\n";
    for (const Run& r : e.runs) {
      const auto it = records.find(RunKey(r));
      md += "| `" + r.id + "` |";
      for (const std::string& k : e.swept) {
        md += " " + (r.params.contains(k) ? FormatValue(r.params[k]) : "") + " |";
      }
      for (const std::string& k : shown) {
        md += " ";
        if (it != records.end() && it->second.metrics.contains(k)) {
          const json& v = it->second.metrics[k];
          if (v.is_number_float()) {
            char buf[32];
            std::snprintf(buf, sizeof(buf), "%.6g", v.get<double>());
            md += buf;
          } else {
            md += v.dump();
          }
        }
        md += " |";
      }
      std::string status = it == records.end() ? "missing" : it->second.status;
      for (const ExpectationFailure& f : failures) {
        if (f.experiment == e.name && f.id == r.id) {
          status = "**expectation failed**";
          break;
        }
      }
      md += " " + status + " |\n";
    }
    md += "\n";
    // Plots: every numeric swept parameter against each plotted metric.
    const std::vector<std::string>& plot_metrics = chosen.plotted;
    for (const std::string& x : e.swept) {
      for (const std::string& metric : plot_metrics) {
        const std::string name =
            Sanitize(e.name) + "--" + Sanitize(metric) + "--" + Sanitize(ColumnName(x)) + ".png";
        if (std::optional<report::Plot> plot = PlotMetric(e, records, metric, x)) {
          plots.emplace_back(std::move(*plot), (fs::path(out_dir) / "plots" / name).string());
          md += "![" + metric + " vs " + ColumnName(x) + "](plots/" + name + ")\n";
        }
      }
    }
    md += "\n";
  }
  util::ParallelFor(static_cast<int64_t>(plots.size()), std::max(1, threads),
                    [&plots](int64_t b, int64_t end) {
                      for (int64_t i = b; i < end; ++i) plots[i].first.WritePng(plots[i].second);
                    });
  WriteFileDurable((fs::path(out_dir) / "report.md").string(), md);
  WriteFileDurable((fs::path(out_dir) / "report.html").string(),
                   ResultsHtml(m, records, failures, checked));
  return failures;
}

}  // namespace vergence::batch
