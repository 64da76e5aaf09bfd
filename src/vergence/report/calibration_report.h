// Calibration text for the reports: reports/calibration.md (vergence's calibration against
// OpenCV, and the real recording; the numbers come from calibration/comparison.h) and the
// table of one calibration used by the paper report.
#pragma once

#include <string>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/comparison.h"
#include "vergence/geometry/rig.h"

namespace vergence::report {

// The whole markdown document. `truth` is the paper-like rig (data/rigs/paper.json), `truth_name`
// its file name for the text. Timings are measured here and written on the document's last
// line only (they differ from run to run); everything else is deterministic.
std::string CalibrationComparisonMarkdown(const geometry::Rig& truth, const std::string& truth_name,
                                          const calibration::ComparisonOptions& options);

// A markdown table of one calibration for a report (reports/paper/README.md): per camera the
// estimated centre, RMS, observations used/rejected and σ; with `truth`, also the true centre and
// the rotation and centre errors, and the errors in units of σ. Then the tool point(s) and the
// one-pixel accuracy.
std::string CalibrationResultMarkdown(const calibration::CalibrateSummary& summary,
                                      const geometry::Rig* truth = nullptr);

}  // namespace vergence::report
