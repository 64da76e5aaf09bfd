// The interactive page of a calibration plan (plan-calibration --html): a self-contained HTML
// file (html_page.h, with Plotly's full bundle for its 3D view) with the plan's summary; the
// planned poses in 3D, numbered in path order and joined by the robot's path, among a sample of
// the candidates, with the nominal cameras' frusta (hovering a pose shows its position,
// orientation, candidate and the cameras that see it); and the predicted σ of every parameter
// (rotations in degrees, centres and the tool point in millimetres) beside the baseline the
// command compares the plan with (the mean σ of random subsets of the candidates of the plan's
// size), with their ratio on hover.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/planning/plan.h"

namespace vergence::report {

struct PlanPageOptions {
  std::string title;
  // The plan's JSON summary (vergence.calibration-plan/1), shown on the page.
  nlohmann::json summary;
  // The baseline: the mean predicted σ per parameter (SI, PlanPrediction::parameter_names'
  // order; NaN where none determined the rig) and what it is.
  std::vector<double> baseline_sigma;
  std::string baseline_label;
  // At most this many candidates are drawn (every s-th).
  int max_candidates = 3000;
};

std::string PlanHtml(const geometry::Rig& nominal,
                     const std::vector<planning::PlanPose>& candidates,
                     const planning::CalibrationPlan& plan, const planning::PlanOptions& options,
                     const PlanPageOptions& page);

}  // namespace vergence::report
