#include "vergence/interop/internal.h"

#include <Eigen/SVD>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "vergence/util/error.h"

namespace vergence::interop::internal {

void RequireAt(bool ok, const std::string& what, const std::string& where) {
  if (ok) return;
  if (where.size() >= 2 && where.compare(where.size() - 2, 2, ": ") == 0) {
    throw InputError(where + what);
  }
  Require(false, what, where);
}

Pose WorldFromCamera(const geometry::Camera& cam) { return {cam.R.transpose(), cam.c}; }

void SetWorldFromCamera(geometry::Camera* cam, const Pose& world_from_optical) {
  cam->R = world_from_optical.R.transpose();
  cam->c = world_from_optical.t;
  cam->has_extrinsics = true;
}

Pose BodyFromOptical() {
  Pose p;
  // Columns: the optical x (right), y (down), z (forward) axes in the body frame.
  p.R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return p;
}

namespace {
bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

void RequireRosName(const std::string& name, const std::string& what, const std::string& where) {
  const size_t bad = name.find_first_not_of(
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_/.-:~");
  if (bad == std::string::npos) return;
  char byte[8];
  std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(name[bad]));
  RequireAt(false,
            what + " '" + name.substr(0, bad) + "...' has byte " + byte + " at position " +
                std::to_string(bad + 1) + ": expected letters, digits and _ / . - : ~ (a ROS name)",
            where);
}

bool IsOpticalFrame(const std::string& frame, CameraFrame mode) {
  if (mode == CameraFrame::kOptical) return true;
  if (mode == CameraFrame::kBody) return false;
  if (frame.find("optical") != std::string::npos) return true;
  return !EndsWith(frame, "_link");
}

std::string CameraNameOfFrame(const std::string& frame) {
  std::string name = frame;
  while (!name.empty() && name.front() == '/') name.erase(0, 1);
  for (const char* suffix : {"_optical_frame", "_optical", "_link", "_frame"}) {
    if (EndsWith(name, suffix) && name.size() > std::string(suffix).size()) {
      name.resize(name.size() - std::string(suffix).size());
      break;
    }
  }
  return name;
}

std::string FrameOfCamera(const std::string& name, CameraFrame mode) {
  return name + (mode == CameraFrame::kBody ? "_link" : "_optical_frame");
}

Eigen::Matrix3d RotationFromQuaternion(double x, double y, double z, double w,
                                       const std::string& where) {
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  RequireAt(std::isfinite(n) && std::abs(n - 1.0) <= 1e-3,
            "expected a unit quaternion (x, y, z, w), got norm " + Num(n), where);
  return Eigen::Quaterniond(w / n, x / n, y / n, z / n).toRotationMatrix();
}

Eigen::Vector4d QuaternionOf(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return {q.x(), q.y(), q.z(), q.w()};
}

Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d RpyOf(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(0,0) = cos y cos p, R(1,0) = sin y cos p.
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cos_pitch);
  // Near gimbal lock (cos p -> 0) the yaw from R(1,0) and R(0,0) is ill-conditioned (1e-10 of
  // cos p leaves it 1e-6 off); the roll is then taken from Rz(y)ᵀ R = Ry(p) Rx(r), whose entries
  // are of order 1, so that the three angles give R back to rounding whatever the yaw's error.
  const double yaw = cos_pitch > 0 ? std::atan2(R(1, 0), R(0, 0)) : 0.0;
  const Eigen::Matrix3d pitch_roll = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * R;
  const double roll = std::atan2(-pitch_roll(1, 2), pitch_roll(1, 1));
  return {roll, pitch, yaw};
}

Eigen::Matrix3d CheckedRotation(const Eigen::Matrix3d& R, const std::string& where) {
  RequireAt(R.allFinite(), "expected finite numbers in the rotation", where);
  const double orth = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  RequireAt(orth <= 1e-6, "not a rotation: |R Rᵀ - I| = " + Num(orth) + " (tolerance 1e-6)", where);
  RequireAt(std::abs(R.determinant() - 1.0) <= 1e-6,
            "not a rotation: det R = " + Num(R.determinant()) + " (a reflection, expected +1)",
            where);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

double ParseNumber(const std::string& text, const std::string& where) {
  size_t b = text.find_first_not_of(" \t\r\n");
  size_t e = text.find_last_not_of(" \t\r\n");
  RequireAt(b != std::string::npos, "expected a number, got an empty field", where);
  const std::string s = text.substr(b, e - b + 1);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  RequireAt(end == s.c_str() + s.size() && s.find_first_of("xXpP") == std::string::npos,
            "expected a number, got '" + s + "'", where);
  RequireAt(std::isfinite(v) && errno != ERANGE, "expected a finite number, got '" + s + "'",
            where);
  return v;
}

std::string Num(double v) {
  if (v == 0.0) v = 0.0;  // no "-0"
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

YAML::Node LoadYaml(const std::string& text, const std::string& path) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(Where(path, e.mark.line >= 0 ? e.mark.line + 1 : 0) +
                     "not valid YAML: " + e.msg);
  }
}

std::string At(const std::string& path, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? path + ":" + std::to_string(m.line + 1) : path;
}

YAML::Node Key(const YAML::Node& map, const std::string& key, const std::string& path,
               const std::string& key_path) {
  Require(map.IsMap(), "expected a mapping", At(path, map), 0, key_path);
  const YAML::Node n = map[key];
  Require(n.IsDefined() && !n.IsNull(), "missing", At(path, map), 0,
          key_path.empty() ? key : key_path + "." + key);
  return n;
}

double YamlNumber(const YAML::Node& node, const std::string& path, const std::string& key_path) {
  Require(node.IsScalar(), "expected a number", At(path, node), 0, key_path);
  return ParseNumber(node.Scalar(), Where(At(path, node), 0, key_path));
}

std::string YamlString(const YAML::Node& node, const std::string& path,
                       const std::string& key_path) {
  Require(node.IsScalar(), "expected a string", At(path, node), 0, key_path);
  return node.Scalar();
}

int YamlPixels(const YAML::Node& node, const std::string& path, const std::string& key_path) {
  const double v = YamlNumber(node, path, key_path);
  Require(v >= 0 && v == std::floor(v) && v < 1e6, "expected a whole number of pixels >= 0",
          At(path, node), 0, key_path);
  return static_cast<int>(v);
}

std::vector<double> YamlNumbers(const YAML::Node& node, const std::string& path,
                                const std::string& key_path, int n) {
  Require(node.IsSequence(), "expected a sequence of numbers", At(path, node), 0, key_path);
  Require(n < 0 || static_cast<int>(node.size()) == n,
          "expected " + std::to_string(n) + " numbers, got " + std::to_string(node.size()),
          At(path, node), 0, key_path);
  std::vector<double> v;
  for (size_t i = 0; i < node.size(); ++i) {
    v.push_back(YamlNumber(node[i], path, key_path + "[" + std::to_string(i) + "]"));
  }
  return v;
}

std::vector<double> Distortion(const std::vector<double>& d, const std::string& where) {
  std::vector<double> out = d;
  if (out.size() == 12 || out.size() == 14) {
    for (size_t k = 8; k < out.size(); ++k) {
      RequireAt(out[k] == 0.0,
                "coefficient " + std::to_string(k + 1) +
                    " (thin-prism or tilt terms) is not zero: vergence's model has k1, k2, p1, p2, "
                    "k3, k4, k5, k6",
                where);
    }
    out.resize(8);
  }
  RequireAt(out.empty() || out.size() == 4 || out.size() == 5 || out.size() == 8,
            "expected 4, 5 or 8 distortion coefficients (OpenCV order k1, k2, p1, p2[, k3[, k4, "
            "k5, k6]]), got " +
                std::to_string(d.size()),
            where);
  bool zero = true;
  for (double v : out) zero = zero && v == 0.0;
  if (zero) out.clear();
  return out;
}

}  // namespace vergence::interop::internal
