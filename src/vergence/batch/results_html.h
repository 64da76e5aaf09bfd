// report.html: a batch's results as one self-contained interactive page (report/html_page.h),
// written beside report.md and results.csv. The results table holds every run (experiment, id,
// status, the swept parameters, the metrics, the error: the columns of results.csv but the
// run's wall time), sortable by any column and filtered by experiment, status and a filter
// line of words ("alpha>=10", "status=failed", or text any cell contains); each experiment
// with a numeric swept parameter gets a plot of a metric against it, one line per combination
// of the other swept values, the metric and the parameter chosen on the page, whose hover
// shows the run's id, parameters and metric. Strings from the manifest (title, descriptions,
// parameter values) and from the runs (errors) are data only (`vergence.batch-page/1`).
#pragma once

#include <string>
#include <vector>

#include "vergence/batch/manifest.h"
#include "vergence/batch/results.h"

namespace vergence::batch {

// The page, for every run of `m` (Manifest::AllRuns() order: results.csv's), with the
// expectation failures and the number of conditions checked (CheckExpectations).
std::string ResultsHtml(const Manifest& m, const Records& records,
                        const std::vector<ExpectationFailure>& failures, int checked);

}  // namespace vergence::batch
