// reports/calibration.md: vergence's calibration side by side with OpenCV on the same
// simulated logs, and the real recording in data/real (docs/method.md, "Comparison with
// OpenCV" and "The real recording").
#pragma once

#include <cstdint>
#include <string>

#include "vergence/geometry/rig.h"

namespace vergence::calibration {

struct ComparisonOptions {
  int seeds = 20;  // simulated logs per method (seeds first_seed .. first_seed + seeds - 1)
  uint64_t first_seed = 1000;
  int samples = 300;  // docs/method.md "Simulated logs" settings otherwise
  // Folder of the real recording (intrinsics.json, motions.csv, observations.csv); empty: skip.
  std::string real_data_dir;
  void Check() const;
};

// The whole markdown document. `truth` is the paper-like rig (data/rigs/paper.json), `truth_name`
// its file name for the text. Timings are measured here and written on the document's last
// line only (they differ from run to run); everything else is deterministic.
std::string CalibrationComparisonMarkdown(const geometry::Rig& truth, const std::string& truth_name,
                                          const ComparisonOptions& options);

struct CalibrateSummary;

// A markdown table of one calibration for a report (reports/paper/README.md): per camera the
// estimated centre, RMS, observations used/rejected and σ; with `truth`, also the true centre and
// the rotation and centre errors, and the errors in units of σ. Then the tool point(s) and the
// one-pixel accuracy.
std::string CalibrationResultMarkdown(const CalibrateSummary& summary,
                                      const geometry::Rig* truth = nullptr);

}  // namespace vergence::calibration
