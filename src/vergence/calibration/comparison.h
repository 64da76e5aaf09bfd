// reports/calibration.md: vergence's calibration side by side with OpenCV on the same
// simulated logs (issue #4 §4), and the real recording in data/real (§7).
#pragma once

#include <cstdint>
#include <string>

#include "vergence/geometry/rig.h"

namespace vergence::calibration {

struct ComparisonOptions {
  int seeds = 20;  // simulated logs per method (seeds first_seed .. first_seed + seeds - 1)
  uint64_t first_seed = 1000;
  int samples = 300;  // the issue's §3 settings otherwise
  // Folder of the real recording (intrinsics.json, motions.csv, observations.csv); empty: skip.
  std::string real_data_dir;
  void Check() const;
};

// The whole markdown document. `truth` is the paper-like rig (data/rigs/paper.json), `truth_name`
// its file name for the text. Timings are measured here, so the numbers differ from run to run
// in their last digits; everything else is deterministic.
std::string CalibrationComparisonMarkdown(const geometry::Rig& truth, const std::string& truth_name,
                                          const ComparisonOptions& options);

struct CalibrateSummary;

// A markdown table of one calibration for a report (issue #4 §5): per camera the estimated
// centre, RMS, observations used/rejected and σ; with `truth`, also the true centre and the
// rotation and centre errors, and the errors in units of σ. Then the tool point(s) and the
// one-pixel accuracy.
std::string CalibrationResultMarkdown(const CalibrateSummary& summary,
                                      const geometry::Rig* truth = nullptr);

}  // namespace vergence::calibration
