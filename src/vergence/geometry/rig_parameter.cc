#include "vergence/geometry/rig_parameter.h"

#include <Eigen/Geometry>
#include <cmath>

#include "vergence/geometry/perturb.h"
#include "vergence/util/error.h"
#include "vergence/util/units.h"

namespace vergence::geometry {
namespace {

constexpr double kDeg = util::kDegToRad;

// Yaws both cameras of a two-camera rig toward each other by `angle` (radians).
void TurnInward(Rig* rig, double angle) {
  Require(rig->cameras.size() == 2, "inward=DEG needs a rig of exactly two cameras");
  const Rig before = *rig;
  for (int i = 0; i < 2; ++i) {
    Camera& cam = rig->cameras[i];
    const Eigen::Vector3d to_other = before.cameras[1 - i].c - cam.c;
    const double side = cam.R.row(0).dot(to_other);
    Require(std::abs(side) > 1e-9 * to_other.norm(),
            "inward: camera " + std::to_string(i + 1) +
                " has the other camera straight ahead or behind; inward yaw is undefined");
    RotateCameraAboutOwnAxis(&cam, 1, (side > 0 ? 1.0 : -1.0) * angle);
  }
}

}  // namespace

const std::vector<ParameterInfo>& ParameterTable() {
  using K = ParameterKind;
  static const std::vector<ParameterInfo> table = {
      {K::kYaw, "yaw", "deg", kDeg, 0},
      {K::kPitch, "pitch", "deg", kDeg, 0},
      {K::kRoll, "roll", "deg", kDeg, 0},
      {K::kX, "x", "m", 1, 0},
      {K::kY, "y", "m", 1, 0},
      {K::kZ, "z", "m", 1, 0},
      {K::kFocal, "f", "factor", 1, 1},
      {K::kRotX, "rx", "rad", 1, 0},
      {K::kRotY, "ry", "rad", 1, 0},
      {K::kRotZ, "rz", "rad", 1, 0},
      {K::kCentreX, "cx", "m", 1, 0},
      {K::kCentreY, "cy", "m", 1, 0},
      {K::kCentreZ, "cz", "m", 1, 0},
      {K::kFx, "fx", "px", 1, 0},
      {K::kFy, "fy", "px", 1, 0},
      {K::kU0, "u0", "px", 1, 0},
      {K::kV0, "v0", "px", 1, 0},
      {K::kInward, "inward", "deg", kDeg, 0},
  };
  return table;
}

const ParameterInfo& Info(ParameterKind kind) {
  for (const ParameterInfo& p : ParameterTable()) {
    if (p.kind == kind) return p;
  }
  throw std::logic_error("rig parameter kind missing from the table");
}

const ParameterInfo* FindParameter(const std::string& name) {
  for (const ParameterInfo& p : ParameterTable()) {
    if (p.kind != ParameterKind::kInward && name == p.name) return &p;
  }
  return nullptr;
}

std::string ParameterNames() {
  std::string out;
  for (const ParameterInfo& p : ParameterTable()) {
    if (p.kind == ParameterKind::kInward) continue;
    out += (out.empty() ? "" : ", ") + std::string(p.name);
  }
  return out;
}

std::optional<RigParameter> TryParseRigParameter(const Rig& rig, const std::string& key,
                                                 double value) {
  if (key == "inward") return RigParameter{-1, ParameterKind::kInward, value * kDeg};
  const auto dot = key.rfind('.');
  if (dot == std::string::npos) return std::nullopt;
  const int camera = FindCamera(rig, key.substr(0, dot));
  const ParameterInfo* info = FindParameter(key.substr(dot + 1));
  if (camera < 0 || !info) return std::nullopt;
  return RigParameter{camera, info->kind, value * info->to_si};
}

RigParameter ParseRigParameter(const Rig& rig, const std::string& key, double value) {
  if (key == "inward") return *TryParseRigParameter(rig, key, value);
  const auto dot = key.rfind('.');
  Require(dot != std::string::npos && dot > 0,
          "expected CAM.PARAM (e.g. left.yaw) or inward, got '" + key + "'");
  const std::string cam = key.substr(0, dot), name = key.substr(dot + 1);
  Require(FindCamera(rig, cam) >= 0, "unknown camera '" + cam + "' in '" + key +
                                         "' (use a camera name from the rig or its number 1.." +
                                         std::to_string(rig.cameras.size()) + ")");
  Require(FindParameter(name) != nullptr,
          "unknown camera parameter '" + name + "' (expected " + ParameterNames() + ")");
  return *TryParseRigParameter(rig, key, value);
}

std::string ParameterName(const Rig& rig, const RigParameter& p) {
  if (p.kind == ParameterKind::kInward) return "inward";
  return rig.cameras.at(p.camera).name + "." + Info(p.kind).name;
}

double UserValue(const RigParameter& p) { return p.value / Info(p.kind).to_si; }

void Apply(Rig* rig, const std::vector<RigParameter>& parameters) {
  using K = ParameterKind;
  std::vector<Eigen::Vector3d> rotation(rig->cameras.size(), Eigen::Vector3d::Zero());
  for (const RigParameter& p : parameters) {
    if (p.kind == K::kInward) {
      TurnInward(rig, p.value);
      continue;
    }
    Camera& cam = rig->cameras.at(p.camera);
    const double v = p.value;
    switch (p.kind) {
      case K::kYaw:
        RotateCameraAboutOwnAxis(&cam, 1, v);
        break;
      case K::kPitch:
        RotateCameraAboutOwnAxis(&cam, 0, v);
        break;
      case K::kRoll:
        RotateCameraAboutOwnAxis(&cam, 2, v);
        break;
      case K::kX:
      case K::kY:
      case K::kZ:
        cam.c += v * cam.R.row(static_cast<int>(p.kind) - static_cast<int>(K::kX)).transpose();
        break;
      case K::kFocal:
        Require(v > 0, "focal factor f must be > 0");
        cam.K(0, 0) *= v;
        cam.K(1, 1) *= v;
        cam.K(0, 1) *= v;
        break;
      case K::kRotX:
      case K::kRotY:
      case K::kRotZ:
        rotation[p.camera](static_cast<int>(p.kind) - static_cast<int>(K::kRotX)) += v;
        break;
      case K::kCentreX:
      case K::kCentreY:
      case K::kCentreZ:
        cam.c(static_cast<int>(p.kind) - static_cast<int>(K::kCentreX)) += v;
        break;
      case K::kFx:
        cam.K(0, 0) += v;
        break;
      case K::kFy:
        cam.K(1, 1) += v;
        break;
      case K::kU0:
        cam.K(0, 2) += v;
        break;
      case K::kV0:
        cam.K(1, 2) += v;
        break;
      case K::kInward:
        break;  // handled above
    }
  }
  for (size_t i = 0; i < rig->cameras.size(); ++i) {
    const double angle = rotation[i].norm();
    if (angle > 0) {
      rig->cameras[i].R =
          Eigen::AngleAxisd(angle, rotation[i] / angle).toRotationMatrix() * rig->cameras[i].R;
    }
  }
}

Rig Applied(const Rig& rig, const std::vector<RigParameter>& parameters) {
  Rig out = rig;
  Apply(&out, parameters);
  return out;
}

}  // namespace vergence::geometry
