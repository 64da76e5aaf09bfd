// Calibration perturbations: "CAM.PARAM=VALUE,..." applied to a rig.
//
// CAM is a camera name or its 1-based number; PARAM any rig parameter of
// geometry/rig_parameter.h in its user unit (yaw, pitch, roll in degrees, x, y, z in metres
// along the camera's own axes, f a focal factor, rx..v0 as calibration's covariance names
// them). The shorthand inward=DEG yaws every camera of a two-camera rig toward the other by
// DEG (negative: outward). Entries apply in order.
#pragma once

#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/geometry/rig_parameter.h"

namespace vergence::geometry {

// Rotates a camera by `angle_rad` about its own axis `axis` (0 = x, 1 = y, 2 = z):
// R' = Rot_axis(angle)ᵀ R.
void RotateCameraAboutOwnAxis(Camera* cam, int axis, double angle_rad);

// Yaws both cameras of a two-camera rig toward each other by `degrees`.
void PerturbInward(Rig* rig, double degrees);

// Parses a perturbation spec against the rig's camera names and parameter names; throws
// InputError naming the bad entry (the message names the spec, not a command-line option).
// Values are checked where they are applied (Apply: f > 0, inward on a pair).
std::vector<RigParameter> ParsePerturbation(const Rig& rig, const std::string& spec);

// Applied(rig, ParsePerturbation(rig, spec)).
Rig ApplyPerturbation(const Rig& rig, const std::string& spec);

}  // namespace vergence::geometry
