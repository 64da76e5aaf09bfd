// What a batch's runs produced: completion records (done.json), flattened metrics,
// expectations, DIR/results.csv and DIR/report.md with plots along the swept axes, and
// DIR/report.html, the same results as an interactive page (results_html.h).
//
// results.csv: one row per run, sorted by experiment (manifest order) then id, so that
// the file never depends on scheduling or sharding. Columns: experiment, id, status
// (ok | failed | interrupted | missing), the swept parameters (variables without their '$'), the
// metrics (numbers and booleans of the run's JSON summary, top level and one level down,
// "sampled.stable_fraction"; timing metrics such as compute_seconds are left out so that
// reruns give the same file; a metric named like a parameter column gets a "summary."
// prefix), error, and last `seconds` (the run's wall time, the only column that varies
// between identical runs). report.md holds no timings either.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/batch/manifest.h"

namespace vergence::batch {

// The completion record of a run (done.json).
struct RunRecord {
  std::string status;  // "ok", "failed" or "interrupted" (stopped by SIGINT/SIGTERM of the batch)
  int exit_code = 0;
  double seconds = 0;
  std::string finished_at;                            // UTC, ISO 8601
  nlohmann::json metrics = nlohmann::json::object();  // flattened
  std::string error;                                  // failed runs: why
  // The run folder's files when the run ended (name -> bytes; not .lock or done.json). A
  // resumed batch trusts the record only while they are all there with these sizes: a
  // machine that stopped before its writes reached the disk leaves a short or empty file,
  // and the run is done again. (Records of batches before this field: not checked.)
  std::map<std::string, uint64_t> files;
  nlohmann::json ToJson(const Run& run) const;
};

// Numbers and booleans of a JSON summary, top level and one level down ("a.b").
nlohmann::json FlattenMetrics(const nlohmann::json& summary);
// "seconds", "*_seconds", "*per_second": left out of results.csv and report.md.
bool IsTimingMetric(const std::string& name);

// The record in `run_dir` when done.json and params.json are complete and params.json
// matches `run` (command, parameters, outputs); std::nullopt otherwise. When the files are
// there but cannot be used (truncated or corrupt: a node died mid-write; another run's),
// `problem` (if given) says why; it is left empty when the run simply has no record.
std::optional<RunRecord> ReadRecord(const std::string& run_dir, const Run& run,
                                    std::string* problem = nullptr);

// The folder of a run: DIR/<experiment>/<id>.
std::string RunDir(const std::string& out_dir, const Run& run);

// Records by run key (experiment + "/" + id); missing entries are runs without a result.
using Records = std::map<std::string, RunRecord>;
std::string RunKey(const Run& run);

struct ExpectationFailure {
  std::string experiment, id, context;  // context: the swept values, "alpha=15"
  std::string metric, condition, actual;
  std::string Message()
      const;  // "cmp/0123456789abcdef (alpha=15): agreement = 0.99 fails >= 0.999"
};

// Checks the expectations of every run in `runs` that has an experiment with
// expectations; a run that failed or has no result fails each of them once.
std::vector<ExpectationFailure> CheckExpectations(const Manifest& m,
                                                  const std::vector<const Run*>& runs,
                                                  const Records& records, int* checked = nullptr);

// The column of a parameter in results.csv and report.md: a variable without its '$'.
std::string ParameterColumn(const std::string& param);

// The columns of results.csv for `runs`: the swept parameters (their manifest names, '$'
// included, sorted) and the metrics (their names in the records, sorted, timing metrics left
// out), with each metric's column name (a name that a parameter column or a fixed column has
// already gets a "summary." prefix).
struct ResultColumns {
  std::vector<std::string> params;
  std::vector<std::string> metrics;
  std::vector<std::string> metric_columns;
};
ResultColumns ResultsColumns(const Manifest& m, const std::vector<const Run*>& runs,
                             const Records& records);

// The metrics report.md tables and plots for an experiment (over its ok runs): `shown`, its
// expected and plotted metrics, else up to four that vary; `plotted`, its `plots`, else every
// metric that varies and does not repeat a swept parameter (alpha_deg for alpha).
struct ExperimentMetrics {
  std::vector<std::string> shown, plotted;
};
ExperimentMetrics ChosenMetrics(const Experiment& e, const Records& records);

// results.csv for `runs` (in the order given: use Manifest::AllRuns()).
std::string ResultsCsv(const Manifest& m, const std::vector<const Run*>& runs,
                       const Records& records);

// Writes DIR/results.csv, DIR/report.md, DIR/plots/*.png and DIR/report.html (results_html.h)
// for every run of `m`, the plots on `threads` threads. Returns the expectation failures (also
// listed in the report).
std::vector<ExpectationFailure> WriteResults(const Manifest& m, const Records& records,
                                             const std::string& out_dir, int threads = 1);

}  // namespace vergence::batch
