// The text and figures of one calibration and one plan: the calibration table of a report (the
// paper report's), calibrate's quality report (`calibrate --report`) with its held-out figure,
// and the plan figure of plan-calibration. The experiments behind reports/calibration.md and
// their Markdown are the evidence module's (evidence/calibration_markdown.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/quality.h"
#include "vergence/geometry/rig.h"
#include "vergence/planning/plan.h"
#include "vergence/report/plot.h"

namespace vergence::report {

// A markdown table of one calibration for a report (reports/paper/README.md): per camera the
// estimated centre, RMS, observations used/rejected and σ; with `truth`, also the true centre and
// the rotation and centre errors, and the errors in units of σ. Then the tool point(s) and the
// one-pixel accuracy.
std::string CalibrationResultMarkdown(const calibration::CalibrateSummary& summary,
                                      const geometry::Rig* truth = nullptr);

// The quality report of one calibration (`calibrate --report FILE.md`): the grade and weakest
// directions, the held-out table per camera and the poses named, the bootstrap spread beside
// the covariance σ per parameter, the warnings. `figure` (may be empty) is the file name of the
// held-out figure beside it.
std::string CalibrationQualityMarkdown(const calibration::CalibrateSummary& summary,
                                       const calibration::CalibrationQuality& quality,
                                       const std::string& log_name, const std::string& figure);

// The figures of a plan (plan-calibration --png): the planned poses (numbered in path order,
// the path, a sample of the candidates) with the camera frusta in a top (x–y) and a side (x–z)
// view, side by side, above the predicted σ of every parameter (rotations in mrad, positions in
// mm) of the plan beside `random` (e.g. the mean σ of random subsets of the same size; may be
// empty). Returns the PNG bytes.
std::vector<uint8_t> PlanFigurePng(const geometry::Rig& nominal,
                                   const std::vector<planning::PlanPose>& candidates,
                                   const planning::CalibrationPlan& plan,
                                   const std::vector<double>& random_sigma,
                                   const std::string& random_label);

// The tables alone (held-out per camera, bootstrap per parameter), for reports/calibration.md.
std::string HeldOutTableMarkdown(const calibration::HeldOutResult& held_out);
std::string BootstrapTableMarkdown(const calibration::BootstrapResult& bootstrap);
std::string ObservabilityMarkdown(const calibration::ObservabilityResult& observability);

// The held-out error of every pose per camera (markers) with each camera's flagging threshold
// (dashed); nullopt without a held-out analysis.
std::optional<Plot> HeldOutFigure(const calibration::CalibrationQuality& quality);

}  // namespace vergence::report
