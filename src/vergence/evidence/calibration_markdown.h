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
#include "vergence/evidence/time_offset_evidence.h"
#include "vergence/geometry/rig.h"

namespace vergence::evidence {

// The whole markdown document. `truth` is the paper-like rig (data/rigs/paper.json), `truth_name`
// its file name for the text. Timings are measured here and written on the document's last
// line only (they differ from run to run); everything else is deterministic.
std::string CalibrationComparisonMarkdown(const geometry::Rig& truth, const std::string& truth_name,
                                          const ComparisonOptions& options);

// The board section (CompareBoardCalibrations), between the markers kBoardSectionBegin and
// kBoardSectionEnd (compare-calibration --only board rewrites it alone with ReplaceSection).
inline constexpr const char* kBoardSectionBegin = "<!-- board comparison: begin -->";
inline constexpr const char* kBoardSectionEnd = "<!-- board comparison: end -->";
std::string BoardComparisonMarkdown(const BoardComparison& comparison);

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

// The clock offset's section (MeasureTimeOffsetEvidence), between the markers
// kTimeOffsetBegin and kTimeOffsetEnd (the generator rewrites it alone with ReplaceSection).
inline constexpr const char* kTimeOffsetBegin = "<!-- clock-offset: begin -->";
inline constexpr const char* kTimeOffsetEnd = "<!-- clock-offset: end -->";
std::string TimeOffsetEvidenceMarkdown(const TimeOffsetEvidence& evidence);

// `document` with the text between the lines `begin` and `end` (markers kept) replaced by
// `section`; with no such markers, the section and its markers inserted before the last line
// that starts with `before` (the timings line: it stays last) or, without one, appended.
// InputError naming `source` when only one marker is there or they are out of order.
std::string ReplaceSection(const std::string& document, const std::string& begin,
                           const std::string& end, const std::string& section,
                           const std::string& source, const std::string& before = "Timings (");

}  // namespace vergence::evidence
