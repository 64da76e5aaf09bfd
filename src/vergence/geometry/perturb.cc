#include "vergence/geometry/perturb.h"

#include <cmath>
#include <numbers>

#include "vergence/util/error.h"
#include "vergence/util/grid.h"

namespace vergence::geometry {

void RotateCameraAboutOwnAxis(Camera* cam, int axis, double a) {
  // The camera body turns by Q = Rᵀ Rot_axis(a) R (about its own axis), so its axes
  // become Q x_i and R' = R Qᵀ = Rot_axis(a)ᵀ R.
  const Eigen::Matrix3d rot = axis == 0 ? RotX(a) : axis == 1 ? RotY(a) : RotZ(a);
  cam->R = rot.transpose() * cam->R;
}

void PerturbCamera(Camera* cam, const std::string& param, double value) {
  const double deg = std::numbers::pi / 180.0;
  if (param == "yaw") {
    RotateCameraAboutOwnAxis(cam, 1, value * deg);
  } else if (param == "pitch") {
    RotateCameraAboutOwnAxis(cam, 0, value * deg);
  } else if (param == "roll") {
    RotateCameraAboutOwnAxis(cam, 2, value * deg);
  } else if (param == "x" || param == "y" || param == "z") {
    const int axis = param == "x" ? 0 : param == "y" ? 1 : 2;
    cam->c += value * cam->R.row(axis).transpose();
  } else if (param == "f") {
    Require(value > 0, "focal factor f must be > 0");
    cam->K(0, 0) *= value;
    cam->K(1, 1) *= value;
    cam->K(0, 1) *= value;
  } else {
    throw InputError("unknown camera parameter '" + param +
                     "' (expected yaw, pitch, roll, x, y, z or f)");
  }
}

void PerturbInward(Rig* rig, double degrees) {
  Require(rig->cameras.size() == 2, "inward=DEG needs a rig of exactly two cameras");
  const Rig before = *rig;
  for (int i = 0; i < 2; ++i) {
    Camera& cam = rig->cameras[i];
    const Eigen::Vector3d to_other = before.cameras[1 - i].c - cam.c;
    const double side = cam.R.row(0).dot(to_other);
    Require(std::abs(side) > 1e-9 * to_other.norm(),
            "inward: camera " + std::to_string(i + 1) +
                " has the other camera straight ahead or behind; inward yaw is undefined");
    RotateCameraAboutOwnAxis(&cam, 1, (side > 0 ? 1.0 : -1.0) * degrees * std::numbers::pi / 180.0);
  }
}

Rig ApplyPerturbation(const Rig& rig, const std::string& spec) {
  Rig out = rig;
  Require(!spec.empty(), "--perturb: empty perturbation spec (expected CAM.PARAM=VALUE,...)");
  for (const std::string& entry : Split(spec, ',')) {
    const auto eq = entry.find('=');
    Require(eq != std::string::npos && eq > 0,
            "--perturb: expected CAM.PARAM=VALUE or inward=DEG, got '" + entry + "'");
    const std::string key = entry.substr(0, eq);
    const double value = ParseDouble(entry.substr(eq + 1), "--perturb " + key);
    try {
      if (key == "inward") {
        PerturbInward(&out, value);
        continue;
      }
      const auto dot = key.find('.');
      Require(dot != std::string::npos,
              "expected CAM.PARAM=VALUE (e.g. left.yaw=2), got '" + entry + "'");
      const std::string cam_key = key.substr(0, dot);
      const int idx = FindCamera(out, cam_key);
      Require(idx >= 0, "unknown camera '" + cam_key + "' in '" + entry +
                            "' (use a camera name from the rig or its number 1.." +
                            std::to_string(out.cameras.size()) + ")");
      PerturbCamera(&out.cameras[idx], key.substr(dot + 1), value);
    } catch (const InputError& e) {
      const std::string msg = e.what();
      if (msg.rfind("--perturb", 0) == 0) throw;
      throw InputError("--perturb: " + msg + " (in '" + entry + "')");
    }
  }
  return out;
}

}  // namespace vergence::geometry
