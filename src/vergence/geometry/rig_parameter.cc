#include "vergence/geometry/rig_parameter.h"

#include <Eigen/Geometry>
#include <cmath>

#include "vergence/geometry/perturb.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"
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

namespace {

// The per-camera parameter names, in table order.
std::vector<std::string> CameraParameterNames() {
  std::vector<std::string> out;
  for (const ParameterInfo& p : ParameterTable()) {
    if (p.kind != ParameterKind::kInward) out.push_back(p.name);
  }
  return out;
}

}  // namespace

std::string ParameterNames() {
  std::string out;
  for (const std::string& name : CameraParameterNames()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

namespace {

// "CAM.NAME" split at its last dot and looked up: the camera index (-1 when absent) and the
// table entry (nullptr when absent). "inward" is the rig-level entry.
struct Resolved {
  bool has_dot = false;
  std::string camera_key, name;
  int camera = -1;
  const ParameterInfo* info = nullptr;
};

Resolved Resolve(const Rig& rig, const std::string& key) {
  Resolved r;
  if (key == "inward") {
    r.info = &Info(ParameterKind::kInward);
    return r;
  }
  const auto dot = key.rfind('.');
  if (dot == std::string::npos || dot == 0) return r;
  r.has_dot = true;
  r.camera_key = key.substr(0, dot);
  r.name = key.substr(dot + 1);
  r.camera = FindCamera(rig, r.camera_key);
  r.info = FindParameter(r.name);
  return r;
}

}  // namespace

std::optional<RigParameter> TryParseRigParameter(const Rig& rig, const std::string& key,
                                                 double value) {
  const Resolved r = Resolve(rig, key);
  if (!r.info || (r.info->kind != ParameterKind::kInward && r.camera < 0)) return std::nullopt;
  return RigParameter{r.camera, r.info->kind, value * r.info->to_si};
}

RigParameter ParseRigParameter(const Rig& rig, const std::string& key, double value) {
  const Resolved r = Resolve(rig, key);
  if (r.info && r.info->kind == ParameterKind::kInward) {
    return RigParameter{-1, ParameterKind::kInward, value * r.info->to_si};
  }
  Require(r.has_dot, "expected CAM.PARAM (e.g. left.yaw) or inward, got '" + key + "'" +
                         util::DidYouMean(key, {"inward"}));
  if (r.camera < 0) {
    std::vector<std::string> names;
    for (const Camera& cam : rig.cameras) names.push_back(cam.name);
    throw InputError("unknown camera '" + r.camera_key + "' in '" + key +
                     "' (use a camera name from the rig or its number 1.." +
                     std::to_string(rig.cameras.size()) + ")" +
                     util::DidYouMean(r.camera_key, names));
  }
  Require(r.info != nullptr, "unknown camera parameter '" + r.name + "' (expected " +
                                 ParameterNames() + ")" +
                                 util::DidYouMean(r.name, CameraParameterNames()));
  return RigParameter{r.camera, r.info->kind, value * r.info->to_si};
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
      case K::kFy:
      case K::kU0:
      case K::kV0: {
        // fx, fy, u0, v0 are K(0,0), K(1,1), K(0,2), K(1,2).
        constexpr int kEntry[4][2] = {{0, 0}, {1, 1}, {0, 2}, {1, 2}};
        const int* e = kEntry[static_cast<int>(p.kind) - static_cast<int>(K::kFx)];
        cam.K(e[0], e[1]) += v;
        break;
      }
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
