// Stability maps as files: the CSV table and JSON summary of docs/formats.md, and a
// PNG figure (stable/unstable shading, smallest real eigenvalue part as colour,
// cameras with their optical axes, the analytic bound when one applies).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/report/plot.h"
#include "vergence/stability/certify.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/map.h"
#include "vergence/stability/margin.h"
#include "vergence/stability/probability.h"

namespace vergence::report {

// A named extra CSV column (NaN: empty field).
struct ExtraColumn {
  std::string name;
  std::vector<double> values;
};

// "x,y,z" of a map row (17 significant digits, io::AppendNumber), appended.
void AppendPosition(std::string* out, double x, double y, double z);

// x,y,z,valid,stable,eig1_re,eig1_im,... (eigenvalue columns empty where not valid),
// then disc_stable,damping,max_root_modulus when the sampled model was applied, then
// `extra`, then certified (the stability::CellLabel token of the sample's cell, when
// `certified` is given: one label per point), then visible (0/1, when the map has
// visibility) and reason (the token of control::PointStatus: ok where valid). The map must
// hold eigenvalues.
std::string MapCsv(const stability::StabilityMap& map, const std::vector<ExtraColumn>& extra = {},
                   const std::vector<uint8_t>* certified = nullptr);

// The "certified" block of a stability map (stability-map --certify): the model, the cell
// definition, the minimum cell, grid cells per label, the measure (area m² or volume m³) of
// the pieces proved in each class, boxes evaluated, depth, seconds.
nlohmann::json CertifiedJson(const stability::CertifiedMap& certified);

// The map as VTK ImageData XML (.vti, for ParaView and VTK's vtkXMLImageDataReader): the grid's
// extent, origin and spacing (1 along an axis with one sample), and point arrays `valid` and
// `stable` (UInt8), `min_real_eig` (Float64, NaN where M is undefined; when the map holds
// eigenvalues), `disc_stable` and `max_root_modulus` (when the sampled model was applied), then
// `extra` (Float64, e.g. p_stable), then `visible` and `reason_code` (UInt8, the
// control::PointStatus value: 0 ok, 1 behind_camera, ...). Points in the map's order (x fastest,
// then y, then z), which is VTK's; arrays base64-encoded binary with a UInt64 byte-count header.
std::string MapVti(const stability::StabilityMap& map, const std::vector<ExtraColumn>& extra = {});

// The summary fields every map has; callers add their inputs under "inputs". With reasons:
// `reasons` (points per control::PointStatus token); with visibility: `visibility` (test,
// image_margin_px), visible_points, valid_visible_points, stable_visible_points,
// stable_fraction_of_visible (and in `sampled` stable_visible_points,
// stable_fraction_of_visible).
nlohmann::json MapSummary(const stability::StabilityMap& map);

// The "probability" block of a stability map drawn from a calibration covariance; with
// `visible` (one flag per point) also mean_p_stable_of_visible.
nlohmann::json ProbabilityJson(const stability::ProbabilityMap& probability,
                               const std::string& covariance_file,
                               const std::vector<std::string>& parameters, uint64_t seed,
                               const std::vector<uint8_t>& visible = {});

// "format": "vergence.stability-map/1": MapSummary, the map's `inputs`, `probability`
// (ProbabilityJson) and `certified` (CertifiedJson) unless null.
nlohmann::json StabilityMapJson(const stability::StabilityMap& map, const nlohmann::json& inputs,
                                const nlohmann::json& probability = nullptr,
                                const nlohmann::json& certified = nullptr);

// "format": "vergence.gain-bounds-map/1": MapSummary plus the sampled loop and the k_max
// statistics over the valid points (NaN: none finite) computed in `gain_seconds`.
nlohmann::json GainBoundsMapJson(const stability::StabilityMap& map,
                                 const stability::SampledOptions& sampled, double k_max_min,
                                 double k_max_median, double gain_seconds,
                                 const nlohmann::json& inputs);

// "format": "vergence.gain-bounds/1": the gain bounds at one point with M's eigenvalues
// (`bounds` only meaningful when `continuous_stable`).
nlohmann::json GainBoundsPointJson(const std::array<double, 3>& point,
                                   const stability::SampledOptions& sampled,
                                   const std::vector<stability::Complex>& eigenvalues,
                                   bool continuous_stable, const stability::GainBounds& bounds,
                                   const nlohmann::json& inputs);

// A camera drawn in a map figure, already in the figure's 2-D coordinates.
struct FigureCamera {
  std::string name;
  std::array<double, 2> centre;
  std::array<double, 2> axis;  // optical axis direction (unit length in the plane)
};

// What the figure colours. Empty `values`: the smallest real part of M's eigenvalues
// (diverging colours about 0) with unstable points hatched.
struct FigureField {
  std::vector<double> values;  // one per grid point (NaN: not drawn)
  std::vector<uint8_t> hatch;  // one per grid point (1: hatched)
  std::string label;           // colour-bar label
  std::string hatch_label = "unstable";
  std::string masked_label = "M undefined";  // legend entry of the points not valid
  bool diverging = false;                    // symmetric about 0, else viridis
  double vmin = NAN, vmax = NAN;             // NaN: from the 10th/90th percentiles
  // Non-empty: `values` are indices into these categories, drawn in their colours with a
  // legend entry each and no colour bar (NaN: masked).
  std::vector<std::pair<std::string, Rgb>> categories;
};

// The "certified" block of vergence.margin/1 (margin --certify): the proved and attained
// radii, the gap, the work and its time.
nlohmann::json CertifiedMarginJson(const stability::CertifiedMargin& margin,
                                   bool region_continuous);

// The figure field of a certified map: its three labels as categories (undecided, proved
// stable, proved unstable) in a legend, NaN invalid (masked).
FigureField CertifiedField(const stability::CertifiedMap& certified);

// The rig's cameras in a figure spanned by W's axes h and v (0 = x, 1 = y, 2 = z): centres
// and optical axes projected into the plane (a zero axis where it is normal to the plane).
std::vector<FigureCamera> FigureCameras(const geometry::Rig& rig, int h, int v);

struct MapFigureOptions {
  FigureField field;
  std::string title;
  std::string h_label = "x [m]";
  std::string v_label = "z [m]";
  std::vector<FigureCamera> cameras;
  std::vector<std::vector<std::array<double, 2>>> bound;  // analytic boundary polylines
  std::string bound_label = "analytic bound";
  std::vector<std::array<double, 2>> highlight;  // points marked with crosses (may be empty)
  std::string highlight_label;
  std::vector<MarkerLayer> markers;  // further point layers, in figure coordinates
};

// Which two grid axes span the figure: the first two with more than one sample.
// Throws InputError when the map is not two-dimensional (a volume or a line).
std::array<int, 2> FigureAxes(const stability::StabilityMap& map);

// The figure of a map (which must hold eigenvalues); `options.markers` (e.g. disagreeing
// points) are drawn on top. Cameras far outside the grid are drawn at the plot's edge.
Plot MapPlot(const stability::StabilityMap& map, const MapFigureOptions& options);

// MapPlot rendered as PNG bytes.
// The delay margins at one gain (gain-bounds --point --gain): "delay_margin" of
// vergence.gain-bounds/1.
nlohmann::json DelayMarginJson(const stability::SampledOptions& at_gain,
                               const stability::DelayMargins& m, double max_extra_s);

// The loop over (gain, latency) at one point (gain-bounds --gains/--latencies): CSV
// gain,latency,stable,overdamped,max_root_modulus, and a figure of the largest root modulus
// with the unstable cells hatched and the stability and oscillation limits of the latency
// drawn (stability::ComputeDelayMargins per gain).
std::string GainLatencyCsv(const stability::GainLatencyMap& map);
std::vector<uint8_t> RenderGainLatencyPng(const stability::GainLatencyMap& map,
                                          const std::string& title);

std::vector<uint8_t> RenderMapPng(const stability::StabilityMap& map,
                                  const MapFigureOptions& options);

}  // namespace vergence::report

#include "vergence/stability/compare.h"

namespace vergence::report {

// The JSON summary of a compare-bounds run (agreement, iou, points, ...).
nlohmann::json CompareBoundsJson(const stability::CompareBoundsResult& result,
                                 const stability::CompareBoundsOptions& options);

// Figure: the numeric map with the analytic boundary and the disagreeing points.
Plot CompareBoundsPlot(const stability::CompareBoundsResult& result,
                       const stability::CompareBoundsOptions& options,
                       const std::string& title = "");

// CompareBoundsPlot rendered as PNG bytes.
std::vector<uint8_t> RenderCompareBoundsPng(const stability::CompareBoundsResult& result,
                                            const stability::CompareBoundsOptions& options,
                                            const std::string& title = "");

// The margin figure of a planar rig with baseline L (cameras at x = -L/2, L/2, z = 0): the
// critical inward rotation `crit_deg` (deg, one per grid point of x by z, x fastest) with its
// numeric contours at `levels_deg` and the analytic circles of eq. 21 for the same rotations.
Plot MarginPlot(const std::vector<double>& crit_deg, const GridAxis& x, const GridAxis& z,
                double baseline, const std::vector<double>& levels_deg, const std::string& title);

// The figure options of a planar problem with symmetric rotation alpha (radians).
MapFigureOptions PlanarFigure(double baseline, double alpha, const GridAxis& x, const GridAxis& z,
                              const std::string& title);

}  // namespace vergence::report
