// The interactive page of one calibration (calibrate --report FILE.html, or --html FILE): a
// self-contained HTML file (html_page.h) with, per camera, the residual vectors over the image
// (an arrow from each observation, scaled, coloured by its magnitude, outliers marked; hovering
// an observation shows its pose, camera, point and residual) and the histogram of the residual
// components with the noise model's normal curve N(0, σ̂²); per pose, the held-out error in each
// camera and the camera it hurts most (relative to that camera's flagging threshold), in a
// sortable table and a plot; per parameter, the covariance σ beside the bootstrap spread; the
// observability grade, the weakest directions and the motions that would determine them; and a
// 3D view of the cameras (frusta at their estimated poses, σ ellipsoids of the centres at a
// chosen scale), the tool positions of the log and the tracked or board points in W.
//
// The same page serves calibrations from robot poses (a tracked point, several points, a board
// on the tool) and a board moved by hand (calibrate --no-robot: W is the first camera's frame,
// no tool positions and no quality analysis). More observations than
// CalibrationPageOptions::max_display_observations are shown decimated (every outlier, every
// s-th inlier); the histograms and the pose table always hold every observation, and the page
// links the residuals CSV (CalibrationResidualsCsv) with all of them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/quality.h"

namespace vergence::report {

struct CalibrationPageOptions {
  std::string title;
  // The input files, as given (shown on the page).
  std::string log, init, points, board;
  // The residuals CSV relative to the page: the link of a decimated page (may be empty when the
  // observations are shown whole).
  std::string residuals_href;
  // At most this many observations are drawn as arrows; more are decimated.
  int64_t max_display_observations = 40000;
  // At most this many tracked or board points (and as many tool positions) in the 3D view;
  // more: every s-th pose.
  int64_t max_display_points = 20000;
};

// What the page shows: the data and the calibration made from it, the residuals of every
// observation (calibration::ObservationResiduals), and the quality analysis (null without one:
// a board moved by hand). `robot` is false for a calibration without robot poses.
struct CalibrationPageInput {
  const calibration::CalibrationData* data = nullptr;
  const calibration::CalibrateSummary* summary = nullptr;
  const std::vector<calibration::ObservationResidual>* residuals = nullptr;
  const calibration::CalibrationQuality* quality = nullptr;
  bool robot = true;
};

// The number of observations drawn of `observations` (every outlier, every stride-th inlier).
int CalibrationPageStride(const calibration::CalibrateSummary& summary, int64_t max_display);

// The page. Throws InputError (about the parameter "residuals") when the observations must be
// decimated and options.residuals_href is empty.
std::string CalibrationHtml(const CalibrationPageInput& input,
                            const CalibrationPageOptions& options);

// The residual of every observation as CSV (docs/formats.md, "Calibration residuals"): pose
// (1-based log row or image), cam (0-based), point (0-based tracked point; for a board the
// index into its points), u, v (observed px), du, dv (projected − observed px), residual_px,
// inlier (0/1), held_out_px (the RMS held-out error of the pose in that camera; empty without
// a held-out analysis or where its refit failed).
std::string CalibrationResidualsCsv(const CalibrationPageInput& input);

}  // namespace vergence::report
