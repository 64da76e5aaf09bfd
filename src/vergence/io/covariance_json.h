// The "covariance" object of a rig document written by `vergence calibrate`
// (docs/formats.md): {"parameters": [names...], "matrix": [[...], ...]}.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vergence/geometry/rig_parameter.h"

namespace vergence::io {

// Throws InputError naming `source` and the field.
geometry::RigCovariance CovarianceFromJson(const nlohmann::json& doc, const std::string& source);

// Reads the covariance of a rig document file. A file that is not JSON (another tool's rig
// format, which holds no covariance) is refused with a message that says where calibrate puts
// it.
geometry::RigCovariance ReadCovariance(const std::string& path);

}  // namespace vergence::io
