// The interactive page of a margin search (margin --html): a self-contained HTML file
// (html_page.h) with the result (nominal margin, largest radius or the radius asked for, the
// worst perturbation's margin and unstable fraction; a certified bracket), the worst
// perturbation per parameter as a bar chart (physical units), and the rig in a top (x–y) and a
// side (x–z) view: the nominal cameras' frusta and the worst-perturbed cameras' (their
// difference from the nominal drawn magnified by a factor chosen on the page), with the
// region's points coloured by their margin under the worst perturbation or at the nominal
// calibration; hovering a point shows both margins. The planar problem is drawn in its x–z
// plane (the cameras' centres and optical axes).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/stability/margin.h"

namespace vergence::report {

struct MarginPageOptions {
  std::string title;
  // The margin's JSON summary (vergence.margin/1), shown on the page.
  nlohmann::json summary;
  // What the search found: the worst perturbation (scaled, empty when none destabilises the
  // region within the search limit) and its radius; with a certified bracket its proved lower
  // end (NaN: not certified).
  std::vector<double> worst_p;
  double worst_radius = 0;
  double rho_lo = NAN;
  std::string result;  // "largest radius", "worst case at a radius" or "certified margin"
};

// The page: the region's margins at the nominal calibration and under the worst perturbation
// (stability::PointMargins with `options`) and the cameras before and after it.
std::string MarginHtml(const stability::MapProblem& base, const stability::Region& region,
                       const stability::PerturbationFamily& family,
                       const stability::MarginOptions& options, const MarginPageOptions& page);

}  // namespace vergence::report
