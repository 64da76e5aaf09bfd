#include "vergence/geometry/perturb.h"

#include <cmath>

#include "vergence/util/error.h"
#include "vergence/util/grid.h"
#include "vergence/util/units.h"

namespace vergence::geometry {

void RotateCameraAboutOwnAxis(Camera* cam, int axis, double a) {
  // The camera body turns by Q = Rᵀ Rot_axis(a) R (about its own axis), so its axes
  // become Q x_i and R' = R Qᵀ = Rot_axis(a)ᵀ R.
  const Eigen::Matrix3d rot = axis == 0 ? RotX(a) : axis == 1 ? RotY(a) : RotZ(a);
  cam->R = rot.transpose() * cam->R;
}

void PerturbInward(Rig* rig, double degrees) {
  Apply(rig, {RigParameter{-1, ParameterKind::kInward, degrees * util::kDegToRad}});
}

std::vector<RigParameter> ParsePerturbation(const Rig& rig, const std::string& spec) {
  Require(!spec.empty(), "empty perturbation spec (expected CAM.PARAM=VALUE,...)");
  std::vector<RigParameter> out;
  for (const std::string& entry : Split(spec, ',')) {
    const auto eq = entry.find('=');
    Require(eq != std::string::npos && eq > 0,
            "expected CAM.PARAM=VALUE or inward=DEG, got '" + entry + "'");
    const std::string key = entry.substr(0, eq);
    try {
      const double value = ParseDouble(entry.substr(eq + 1), key);
      out.push_back(ParseRigParameter(rig, key, value));  // values are checked by Apply
    } catch (const InputError& e) {
      throw InputError(e.message() + " (in '" + entry + "')");
    }
  }
  return out;
}

Rig ApplyPerturbation(const Rig& rig, const std::string& spec) {
  const std::vector<RigParameter> params = ParsePerturbation(rig, spec);
  try {
    return Applied(rig, params);
  } catch (const InputError& e) {
    throw InputError(e.message() + " (in '" + spec + "')");
  }
}

}  // namespace vergence::geometry
