// The interactive page of a validation (validate --html): a self-contained HTML file
// (html_page.h) with the map's prediction (continuous or sampled, chosen on the page) as a heat
// map and the validation points over it, marked by what the servo runs did (converged,
// oscillating, diverged, undecided) and whether that agrees with the prediction shown; the
// confusion matrices of both predictions (all points and those away from the boundary),
// tallied by the page from its points; a filter (all, agreeing, disagreeing points); hovering a
// point shows its predictions and each run's numbers (start, outcome, final error, settling
// time, largest speed, reversals, frames), and clicking it draws its runs' paths: the distance
// to the point over time (log scale, with the converged and diverged thresholds) and the path
// in the map's plane. A volume's points are shown projected onto its first two axes, without
// the map. Maps over ValidatePageOptions::max_display_points are drawn decimated (every s-th
// sample along each axis) and the page links the full map's CSV.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/report/map_html.h"
#include "vergence/sim/validate.h"
#include "vergence/stability/map.h"

namespace vergence::report {

struct ValidatePageOptions {
  std::string title;
  std::vector<MapPageCamera> cameras;  // the true cameras, drawn in the plane
  // The validation's JSON summary (vergence.validate/1), shown on the page.
  nlohmann::json summary;
  bool sampled_first = false;  // show the sampled prediction first (else the continuous one)
  // The full map's CSV, relative to the page (needed when the map is drawn decimated).
  std::string map_csv_href;
  int64_t max_display_points = 62500;
};

// The page. `result` must come from `map` with `options` (its runs with their paths:
// ValidateOptions::trajectory_samples > 0). Throws InputError when the map needs decimating
// and options.map_csv_href is empty.
std::string ValidateHtml(const stability::StabilityMap& map, const sim::ValidationResult& result,
                         const sim::ValidateOptions& validate, const ValidatePageOptions& options);

}  // namespace vergence::report
