// The JSON summaries the commands write, one builder per result type (docs/formats.md
// documents every field; docs/schemas/ holds a JSON Schema per format). The map-shaped
// ones (stability-map, gain-bounds, compare-bounds) live in map_output.h; the calibration
// documents in calibration/calibrate.h; batch done.json in batch/results.h.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/sim/servo_loop.h"
#include "vergence/sim/validate.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/margin.h"

namespace vergence::report {

// A number, or null where it is not finite (JSON has no NaN).
inline nlohmann::json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// "format": "vergence.servo/1": the run's metrics and the loop's settings.
nlohmann::json ServoJson(const sim::ServoSummary& summary, const sim::ServoOptions& options);

// One confusion matrix of a validation: counts per prediction and outcome, agreement.
nlohmann::json ConfusionJson(const sim::Confusion& confusion);

// What a validation ran with, beyond the validation options.
struct ValidationSettings {
  stability::SampledOptions sampled;  // the loop the map's sampled prediction is for
  std::string robot;                  // "ideal" or "servo"
  nlohmann::json inputs;              // the map's inputs (as in the stability-map JSON)
};

// "format": "vergence.validate/1".
nlohmann::json ValidationJson(const sim::ValidationResult& result,
                              const sim::ValidateOptions& options,
                              const ValidationSettings& settings);

// "format": "vergence.margin/1" without the result: the problem, the family, the region and
// the search settings. `planar`: the planar problem, else a rig.
nlohmann::json MarginJson(bool planar, const stability::PerturbationFamily& family,
                          const stability::Region& region, const stability::MarginOptions& options);

// The result fields of `vergence margin` (largest stable radius) added to `doc`.
void AddMarginResult(nlohmann::json* doc, const stability::PerturbationFamily& family,
                     const stability::MarginResult& result);

// The result fields of `vergence margin --radius R` (worst case at R) added to `doc`.
void AddWorstCase(nlohmann::json* doc, const stability::PerturbationFamily& family, double radius,
                  const stability::WorstCase& worst, double seconds);

}  // namespace vergence::report
