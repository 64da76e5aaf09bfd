// Accuracy maps as files (stability/accuracy.h): the CSV table, the JSON summary
// ("format": "vergence.accuracy-map/1") and the figure of the total depth error.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/report/map_output.h"
#include "vergence/stability/accuracy.h"

namespace vergence::report {

// x,y,z,valid,visible,reason,depth_px_mm,lateral_px_mm,depth_cal_mm,lateral_cal_mm,
// depth_total_mm,lateral_total_mm,servo_precision_mm; numbers empty where not valid (and the
// _cal columns empty without a covariance).
std::string AccuracyCsv(const stability::AccuracyMap& map);

// The summary: counts, the noise and covariance used, and per column the min, median and max
// over the valid visible points (null: none); `inputs` as the command builds them.
nlohmann::json AccuracyMapJson(const stability::AccuracyMap& map,
                               const stability::AccuracyModel& model, const nlohmann::json& inputs,
                               const std::string& covariance_file);

// A heat map of depth_total_mm (viridis, colour bar) with contour lines at round levels, the
// cameras and their optical axes, over the two axes of a plane map (`figure` gives the title,
// axis labels and cameras).
std::vector<uint8_t> RenderAccuracyPng(const stability::AccuracyMap& map,
                                       const MapFigureOptions& figure);

}  // namespace vergence::report
