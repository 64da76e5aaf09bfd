// Figures of servo runs (sim/servo_loop.h): the path in two views (default: top, x-y of
// W, and side, x-z), in mm relative to the goal (target corner A), with a dot at every frame,
// and the distance to the (moving) set point over time; several runs overlay with a
// legend. The image-plane figure shows the robot point's measured track in each camera.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vergence/report/map_output.h"
#include "vergence/report/plot.h"
#include "vergence/sim/servo_loop.h"
#include "vergence/sim/validate.h"

namespace vergence::report {

struct ServoTrace {
  std::string label;
  const sim::ServoSummary* run = nullptr;  // needs its trajectory
  Rgb color{31, 119, 180};
};

struct ServoFigureOptions {
  std::string title = "Servo run";
  bool dots = true;        // a dot at every frame
  bool log_error = false;  // distance axis on a log scale (mm, base 10)
  double zoom_mm = 0;      // > 0: path views span +-zoom_mm around the goal
  // The two path views: axes of W (0 x, 1 y, 2 z) as horizontal, vertical.
  std::array<std::array<int, 2>, 2> views = {{{0, 1}, {0, 2}}};
};

// The panels of RenderServoFigure: the two path views, then the distance over time.
std::vector<Plot> ServoFigurePlots(const std::vector<ServoTrace>& traces,
                                   const ServoFigureOptions& options);

// The path views side by side above the distance over time, as PNG bytes.
std::vector<uint8_t> RenderServoFigure(const std::vector<ServoTrace>& traces,
                                       const ServoFigureOptions& options);

// The panels of RenderImageTrackFigure: camera 1, camera 2.
std::vector<Plot> ImageTrackPlots(const std::vector<ServoTrace>& traces,
                                  const std::array<double, 2>& focal_px, const std::string& title);

// The robot point's image track in camera 1 and camera 2 (undistorted pixels from the
// principal point, image up drawn up) with the straight line from start to end drawn dashed.
std::vector<uint8_t> RenderImageTrackFigure(const std::vector<ServoTrace>& traces,
                                            const std::array<double, 2>& focal_px,
                                            const std::string& title);

// A plane map (holding eigenvalues and the sampled model) with the validation points on
// it: agreeing, disagreeing, and within one cell of the boundary. `sampled_view`: colour
// by the sampled loop's largest root modulus and judge by the sampled prediction; else
// the continuous map and prediction.
Plot ValidationPlot(const stability::StabilityMap& map, MapFigureOptions figure,
                    const sim::ValidationResult& result, bool sampled_view);

// ValidationPlot rendered as PNG bytes.
std::vector<uint8_t> RenderValidationPng(const stability::StabilityMap& map,
                                         const MapFigureOptions& figure,
                                         const sim::ValidationResult& result, bool sampled_view);

// Stacks PNG images vertically (widths padded with white to the widest).
std::vector<uint8_t> StackPngs(const std::vector<std::vector<uint8_t>>& pngs);

}  // namespace vergence::report
