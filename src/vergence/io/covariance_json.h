// The "covariance" object of a rig document written by `vergence calibrate`
// (docs/formats.md): {"parameters": [names...], "matrix": [[...], ...]}.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vergence/geometry/rig_parameter.h"

namespace vergence::io {

// Throws InputError naming `source` and the field.
geometry::RigCovariance CovarianceFromJson(const nlohmann::json& doc, const std::string& source);

}  // namespace vergence::io
