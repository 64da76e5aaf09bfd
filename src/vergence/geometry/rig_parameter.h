// One typed vocabulary for "a change to a camera" (docs/formats.md, "Rig parameters").
//
// A RigParameter is {camera, kind, value}: the perturbation specs (--perturb, servo
// faults), the margin families and the covariance that calibration writes all name their
// parameters from one table, are parsed once at the edge (CLI, JSON) and applied by one
// Apply. Values are held in SI units (radians, metres, pixels, a factor); the table gives
// each name's user unit and the factor from it.
//
//   name           unit    effect on camera (R: world → camera rows, c: centre in W)
//   yaw/pitch/roll deg     the body turns by a about its own y/x/z axis: R' = Rot(a)ᵀ R
//                          (positive yaw turns the optical axis toward the image's +x)
//   x, y, z        m       c' = c + v · (row x/y/z of R)ᵀ (along the camera's own axes)
//   f              factor  fx, fy and the skew multiplied by v (1 = no change)
//   rx, ry, rz     rad     rotation vector δ in the camera's frame: R' = Exp(δ) R; the
//                          components of one camera in one list combine into one δ
//   cx, cy, cz     m       c' = c + v e_x/e_y/e_z (world axes)
//   fx, fy, u0, v0 px      added to K(0,0), K(1,1), K(0,2), K(1,2)
//   inward (rig)   deg     both cameras of a two-camera rig yawed toward each other
// Agreement of the senses: Rot_y(a)ᵀ = Exp(-a e_y), so CAM.yaw = a (degrees) is the same
// rig as CAM.ry = -a·π/180 (and pitch ↔ -rx, roll ↔ -rz).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"

namespace vergence::geometry {

// clang-format off
enum class ParameterKind {
  kYaw, kPitch, kRoll,           // body rotation about own y, x, z
  kX, kY, kZ,                    // centre along own axes
  kFocal,                        // focal factor
  kRotX, kRotY, kRotZ,           // rotation vector components (camera frame)
  kCentreX, kCentreY, kCentreZ,  // centre along world axes
  kFx, kFy, kU0, kV0,            // intrinsics (pixels)
  kInward,                       // rig-level: both cameras toward each other
};
// clang-format on

struct ParameterInfo {
  ParameterKind kind;
  const char* name;  // "yaw", "rx", ...
  const char* unit;  // the user's unit: "deg", "rad", "m", "factor", "px"
  double to_si;      // value_si = value_user × to_si
  double identity;   // the value (SI) that changes nothing: 0, or 1 for f
};

// Every parameter, in the order of the table above.
const std::vector<ParameterInfo>& ParameterTable();
const ParameterInfo& Info(ParameterKind kind);
// The entry named `name` (without a camera), or nullptr.
const ParameterInfo* FindParameter(const std::string& name);
// "yaw, pitch, roll, x, y, z, f, rx, ..." for error messages.
std::string ParameterNames();

struct RigParameter {
  int camera = -1;  // index into Rig::cameras; -1 for a rig-level parameter (inward)
  ParameterKind kind = ParameterKind::kYaw;
  double value = 0;  // SI units (see ParameterInfo::to_si)
};

// The parameter named `key` ("CAM.NAME" with CAM a camera name or its 1-based number, or
// "inward") with `value` in the name's user unit. Throws InputError naming the key.
RigParameter ParseRigParameter(const Rig& rig, const std::string& key, double value);
// Like ParseRigParameter, but nullopt for names that do not describe a camera of the rig
// or a parameter of the table (a tool point, distortion coefficients).
std::optional<RigParameter> TryParseRigParameter(const Rig& rig, const std::string& key,
                                                 double value = 0);
// "left.yaw" / "inward".
std::string ParameterName(const Rig& rig, const RigParameter& p);
// The value in the name's user unit.
double UserValue(const RigParameter& p);

// A covariance over named rig parameters (as calibration writes it: docs/formats.md);
// names that are not rig parameters (a tool point, distortion) are carried but change
// nothing when applied.
struct RigCovariance {
  std::vector<std::string> parameters;
  Eigen::MatrixXd matrix;
};

// Applies the parameters in order; rotation-vector components (rx, ry, rz) of one camera
// are gathered into one rotation vector applied after the others. Throws InputError
// where a value is impossible (f <= 0, inward on a rig that is not a pair).
void Apply(Rig* rig, const std::vector<RigParameter>& parameters);
Rig Applied(const Rig& rig, const std::vector<RigParameter>& parameters);

}  // namespace vergence::geometry
