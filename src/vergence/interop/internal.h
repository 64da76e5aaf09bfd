// Pieces the format readers and writers share: poses, frames, numbers and YAML nodes.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/interop/rig_formats.h"

namespace vergence::interop::internal {

// A rigid transform T_parent_child: p_parent = R p_child + t.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.t + t}; }
  Pose Inverse() const { return {R.transpose(), -R.transpose() * t}; }
};

// The optical frame in the world (T_world_optical) of a posed camera, and back.
Pose WorldFromCamera(const geometry::Camera& cam);
void SetWorldFromCamera(geometry::Camera* cam, const Pose& world_from_optical);

// T_body_optical: the optical frame (x right, y down, z forward) in the REP 103 body frame
// (x forward, y left, z up).
Pose BodyFromOptical();
// Whether `frame` names an optical frame under `mode` (kAuto: the naming rule in
// rig_formats.h).
bool IsOpticalFrame(const std::string& frame, CameraFrame mode);
// Throws unless `name` (a frame or topic of `what`: "frame", "rostopic") is a ROS name:
// letters, digits and _ / . - : ~. The tf, moveit, urdf, easy_handeye2 and Kalibr readers
// take camera names from them, and the writers write them back unquoted and unescaped (a
// space, a quote, a control character or bytes that are not ASCII would not survive).
void RequireRosName(const std::string& name, const std::string& what, const std::string& where);
// A camera's name from its frame's: "left_optical_frame" -> "left", "cam_link" -> "cam".
std::string CameraNameOfFrame(const std::string& frame);
// The child frame written for a camera: NAME_optical_frame or NAME_link.
std::string FrameOfCamera(const std::string& name, CameraFrame mode);

// A unit quaternion (x, y, z, w as the files order it) as a rotation. InputError naming
// `where` unless its norm is within 1e-3 of 1 (files print 6 digits); normalised.
Eigen::Matrix3d RotationFromQuaternion(double x, double y, double z, double w,
                                       const std::string& where);
// The quaternion of a rotation as (x, y, z, w) with w >= 0.
Eigen::Vector4d QuaternionOf(const Eigen::Matrix3d& R);
// URDF / ROS roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll), and back.
Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw);
Eigen::Vector3d RpyOf(const Eigen::Matrix3d& R);

// Require(ok, what, where) where `where` may already be a Where() prefix ("FILE: field 'F': ").
void RequireAt(bool ok, const std::string& what, const std::string& where);

// The rotation a file gives as a matrix: throws unless R is a rotation to 1e-6 (orthonormal,
// det +1), naming `where`; returns the nearest rotation (U Vᵀ of R's SVD), so that Rᵀ is its
// inverse to rounding (files print 6 to 17 digits) and a pose written back reads the same.
Eigen::Matrix3d CheckedRotation(const Eigen::Matrix3d& R, const std::string& where);

// A number in a text field ("1e-3", "+0.5"); InputError naming `where` unless the whole
// text is one finite number.
double ParseNumber(const std::string& text, const std::string& where);
// "%.17g": every double written is read back exactly.
std::string Num(double v);

// YAML: parses `text` (InputError "FILE:LINE: ..." on a syntax error).
YAML::Node LoadYaml(const std::string& text, const std::string& path);
// "FILE:LINE" of a node (1-based line), for messages.
std::string At(const std::string& path, const YAML::Node& node);
// A required key of a map; InputError naming the file, line and key path when absent.
YAML::Node Key(const YAML::Node& map, const std::string& key, const std::string& path,
               const std::string& key_path);
double YamlNumber(const YAML::Node& node, const std::string& path, const std::string& key_path);
std::string YamlString(const YAML::Node& node, const std::string& path,
                       const std::string& key_path);
int YamlPixels(const YAML::Node& node, const std::string& path, const std::string& key_path);
// A flow or block sequence of exactly `n` numbers (n < 0: any length).
std::vector<double> YamlNumbers(const YAML::Node& node, const std::string& path,
                                const std::string& key_path, int n = -1);

// Checks a distortion vector a format read and keeps it in vergence's form (4, 5 or 8
// coefficients in OpenCV order; all zero -> empty). Longer OpenCV vectors (12, 14) are
// accepted when the extra terms are zero.
std::vector<double> Distortion(const std::vector<double>& d, const std::string& where);

// Per-format readers and writers (one file each).
ReadResult ReadOpenCv(const std::string& path, const std::string& text);
Rendered WriteOpenCv(const geometry::Rig& rig, const std::string& path);
ReadResult ReadRos(const std::string& path, const std::string& text);
std::string WriteRosCamera(const geometry::Camera& cam, std::vector<std::string>* warnings);
ReadResult ReadKalibr(const std::string& path, const std::string& text);
std::string WriteKalibr(const geometry::Rig& rig, std::vector<std::string>* warnings);
ReadResult ReadEasyHandeye(const std::string& path, const std::string& text,
                           const ReadOptions& options);
std::string WriteEasyHandeye(const geometry::Camera& cam, const WriteOptions& options);
ReadResult ReadMoveit(const std::string& path, const std::string& text, const ReadOptions& options);
std::string WriteMoveit(const geometry::Rig& rig, const WriteOptions& options);
ReadResult ReadTf(const std::string& path, const std::string& text, const ReadOptions& options);
std::string WriteTf(const geometry::Rig& rig, const WriteOptions& options);
ReadResult ReadUrdf(const std::string& path, const std::string& text, const ReadOptions& options);
std::string WriteUrdf(const geometry::Rig& rig, const WriteOptions& options);

}  // namespace vergence::interop::internal
