// A figure (plot.h) as data: `vergence.figure/1`, its panels (one Plot each: the PNG's
// panels, side by side or stacked), each the JSON of a Plot's ranges, options and layers in
// the order they were added, which a page script draws with Plotly (the paper's index page,
// paper/index_page.h). Heat maps of more than `max_cells` cells are decimated
// (every s-th cell along both axes: `stride`, with the full size in `full_nx`, `full_ny`);
// numbers are rounded to 6 significant digits, NaN written as null.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "vergence/report/plot.h"

namespace vergence::report {

// One panel: {title, x_label, y_label, x_range, y_range, equal_aspect, x_categories, layers}.
nlohmann::json PlotJson(const Plot& plot, int64_t max_cells = 62500);

// The figure: {"format": "vergence.figure/1", "panels": [PlotJson of each]}.
nlohmann::json FigureJson(const std::vector<Plot>& panels, int64_t max_cells = 62500);

}  // namespace vergence::report
