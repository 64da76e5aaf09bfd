// The "covariance" object of a rig document written by `vergence calibrate`
// (docs/formats.md): {"parameters": [names...], "matrix": [[...], ...]}.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vergence/geometry/rig_parameter.h"

namespace vergence::io {

// Throws InputError naming `source` and the field: the matrix must be square with a row per
// name, finite, symmetric and positive semi-definite (no eigenvalue below -1e-9 times the
// largest). With `rig`, a name CAM.PARAM whose PARAM is a rig parameter
// (geometry/rig_parameter.h) must name one of its cameras, unless CAM is calibrate's tracked
// point "tool" or "toolN" (those, and other names such as distortion coefficients, are
// carried).
geometry::RigCovariance CovarianceFromJson(const nlohmann::json& doc, const std::string& source,
                                           const geometry::Rig* rig = nullptr);

// Reads the covariance of a rig document file. A file that is not JSON (another tool's rig
// format, which holds no covariance) is refused with a message that says where calibrate puts
// it. `rig` as for CovarianceFromJson.
geometry::RigCovariance ReadCovariance(const std::string& path,
                                       const geometry::Rig* rig = nullptr);

}  // namespace vergence::io
