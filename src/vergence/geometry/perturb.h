// Calibration perturbations: "CAM.PARAM=VALUE,..." applied to a rig.
//
// CAM is a camera name or its 1-based number. PARAM:
//   yaw, pitch, roll  degrees, right-handed about the camera's own y, x, z axes
//                     (positive yaw turns the optical axis toward the image's +x);
//   x, y, z           metres, moving the optical centre along the camera's own axes;
//   f                 a factor applied to both focal lengths (f=1.01 is +1 %).
// The shorthand inward=DEG yaws every camera of a two-camera rig toward the other by
// DEG (negative: outward). Entries apply in order.
#pragma once

#include <string>

#include "vergence/geometry/rig.h"

namespace vergence::geometry {

// Rotates camera `index` by `angle_rad` about its own axis `axis` (0 = x, 1 = y, 2 = z).
void RotateCameraAboutOwnAxis(Camera* cam, int axis, double angle_rad);

// Changes one parameter of a camera: yaw, pitch, roll (degrees), x, y, z (metres along
// its own axes) or f (focal factor). Throws InputError for another name.
void PerturbCamera(Camera* cam, const std::string& param, double value);

// Yaws both cameras of a two-camera rig toward each other by `degrees`.
void PerturbInward(Rig* rig, double degrees);

// Applies a perturbation spec; throws InputError naming the bad entry.
Rig ApplyPerturbation(const Rig& rig, const std::string& spec);

}  // namespace vergence::geometry
