// The interactive page of a stability map (stability-map --html): a self-contained HTML file
// (html_page.h) with the map as a heat map whose hover shows the point's coordinates, M's
// eigenvalues (or the sampled loop's largest root modulus), the reason M is undefined, the
// visibility, the certified label and P(stable); a field selector (smallest Re λ, stable,
// max |root|, P(stable), certified label); the cameras (centre and optical axis) and the analytic
// bound drawn in; a volume as three orthogonal slices with a slider along each axis. Maps with
// more points than MapPageOptions::max_display_points are shown decimated (every s-th sample
// along each axis) and the page says so and links the full CSV.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/report/map_output.h"
#include "vergence/stability/map.h"

namespace vergence::report {

// A camera drawn on the page: its centre and optical axis in W (metres; unit axis).
struct MapPageCamera {
  std::string name;
  std::array<double, 3> centre{};
  std::array<double, 3> axis{};
};

struct MapPageOptions {
  std::string title;
  std::vector<MapPageCamera> cameras;
  // Analytic boundary polylines in the plane of W's axes bound_axes (0 = x, 1 = y, 2 = z).
  std::vector<std::vector<std::array<double, 2>>> bound;
  std::array<int, 2> bound_axes{0, 2};
  std::string bound_label = "analytic bound";
  // A stability::CellLabel per point (stability-map --certify), or null.
  const std::vector<uint8_t>* certified = nullptr;
  // Per-point columns drawn as probabilities on a 0..1 scale (p_stable, p_disc_stable).
  std::vector<ExtraColumn> probability;
  // The full map's CSV, relative to the page (the link of a decimated page; may be empty
  // when the map is not decimated).
  std::string csv_href;
  // The map's JSON summary (MapSummary and more), shown on the page.
  nlohmann::json summary;
  // At most this many points are embedded; a larger map is decimated.
  int64_t max_display_points = 62500;
};

// The stride along every axis of the map's displayed samples (1: every point).
int MapPageStride(const stability::StabilityMap& map, int64_t max_display_points);

// The cameras of a rig for the page (centre c and the third row of R, the optical axis).
std::vector<MapPageCamera> MapPageCameras(const geometry::Rig& rig);

// The page options of a map's figure (MapFigureOptions, as the map commands resolve it): its
// title, the analytic bound, and the cameras of the problem (a rig's true cameras; the planar
// problem's two cameras in the x–z plane).
MapPageOptions MapPageFromFigure(const MapFigureOptions& figure,
                                 const stability::MapProblem& problem);

// The path `target` relative to the folder of `page` (both as given, made absolute first), as a
// page's link to a file beside it.
std::string RelativeHref(const std::string& page, const std::string& target);

// The page. The map must hold eigenvalues; throws InputError when a stride > 1 is needed and
// options.csv_href is empty.
std::string MapHtml(const stability::StabilityMap& map, const MapPageOptions& options);

}  // namespace vergence::report
