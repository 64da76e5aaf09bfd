// Pieces the validate, margin and plan pages (validate_html.h, margin_html.h, plan_html.h)
// share: numbers rounded for the embedded JSON, and cameras drawn as frusta (the JSON of a
// camera and the page-script functions that turn it into Plotly traces, in a plane of W's axes
// or in 3D).
#pragma once

#include <nlohmann/json.hpp>

#include "vergence/geometry/camera.h"

namespace vergence::report {

// `v` rounded to `digits` significant digits (the short decimal form in the page's JSON); NaN
// and infinities stay as they are (null in the JSON).
double PageRound(double v, int digits = 6);

// A camera as the pages draw it: {"name", "centre": [x, y, z], "axis": the optical axis (unit),
// "corners": the four image corners' rays (0,0), (w,0), (w,h), (0,h) at depth `depth` along the
// axis} in W (metres). Without an image size the principal point's double is the image.
nlohmann::json FrustumJson(const geometry::Camera& camera, double depth);

// Page-script functions (JavaScript, defined in the page's scope) over cameras as FrustumJson
// writes them: frustumTraces2d(cameras, h, v, style) the frusta projected into the plane of
// axes h, v (0 = x, 1 = y, 2 = z) with the camera names at the centres, and
// frustumTraces3d(cameras, style) the frusta in a scatter3d view; style = {colour, dash,
// legend (its legend name), width, names (false: no name labels in 2D)}.
extern const char* const kFrustumScript;

}  // namespace vergence::report
