// The experiments of reports/calibration.md as Markdown: vergence against OpenCV on simulated
// logs and on the real recording (comparison.h), the hand-eye solvers (handeye_comparison.h), the
// planner's evidence (plan_evidence.h, task_evidence.h).
#pragma once

#include <string>
#include <vector>

#include "vergence/evidence/board_comparison.h"
#include "vergence/evidence/comparison.h"
#include "vergence/evidence/plan_evidence.h"
#include "vergence/evidence/task_evidence.h"
#include "vergence/geometry/rig.h"

namespace vergence::evidence {

// The whole markdown document. `truth` is the paper-like rig (data/rigs/paper.json), `truth_name`
// its file name for the text. Timings are measured here and written on the document's last
// line only (they differ from run to run); everything else is deterministic.
std::string CalibrationComparisonMarkdown(const geometry::Rig& truth, const std::string& truth_name,
                                          const ComparisonOptions& options);

// The board section (CompareBoardCalibrations), between the two marker lines below, which
// compare-calibration --only board finds to rewrite it in place.
inline constexpr const char* kBoardSectionBegin = "<!-- board comparison: begin -->";
inline constexpr const char* kBoardSectionEnd = "<!-- board comparison: end -->";
std::string BoardComparisonMarkdown(const BoardComparison& comparison);
// `document` with its board section (the blank line before the first marker line, the marker
// lines and what lies between) replaced by `section` (BoardComparisonMarkdown's, which starts
// with that blank line). InputError naming `source` when the markers are missing.
std::string ReplaceMarkedSection(const std::string& document, const std::string& section,
                                 const std::string& source);

// One rig's planner evidence and how the report names the rig ("paper-like") and describes it.
struct NamedPlanEvidence {
  std::string rig, description;
  PlanEvidence evidence;
};
// The planner's section of reports/calibration.md (MeasurePlanEvidence), over the rigs (the
// first: the truth of the target plan and the real recording's rows, when measured).
std::string PlanEvidenceMarkdown(const std::vector<NamedPlanEvidence>& rigs);
// The task-optimal criterion against D and A (MeasureTaskEvidence).
std::string TaskEvidenceMarkdown(const TaskEvidence& evidence);

}  // namespace vergence::evidence
