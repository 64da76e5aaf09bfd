// Rigs in the files of other tools (docs/formats.md, "Rig formats of other tools"): OpenCV
// FileStorage (YAML, XML, JSON), ROS camera_info YAML, Kalibr camchains, easy_handeye2 .calib,
// MoveIt Calibration launch files, ROS static_transform_publisher command lines (`tf`) and URDF
// joints, read into and written from vergence's one rig type (geometry::Rig).
//
// Frames. vergence's camera frame is the optical frame (x right, y down, z along the optical
// axis), the same as OpenCV's, Kalibr's and ROS's `*_optical_frame`; `R` maps world to camera and
// `c` is the centre in the world. A tf-style transform T_parent_child (p_parent = R p_child + t)
// of a camera whose child frame is its optical frame is R = camera.Rᵀ, t = camera.c. A ROS body
// frame (`camera_link`, REP 103: x forward, y left, z up) shares the optical frame's origin here
// and is turned into it by the fixed rotation between the two.
//
// This library links OpenCV's core and yaml-cpp: the analysis commands load it only when a rig
// file is not vergence.rig/1 (io::ReadRig, through util/library.h).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"

namespace vergence::interop {

enum class RigFormat { kVergence, kOpenCv, kRos, kKalibr, kEasyHandeye2, kMoveit, kTf, kUrdf };

// "vergence", "opencv", "ros", "kalibr", "easy_handeye2", "moveit", "tf", "urdf".
const std::vector<std::string>& FormatNames();
std::string FormatName(RigFormat format);
// InputError naming `what` with the nearest names when `name` is none of FormatNames().
RigFormat ParseFormat(const std::string& name, const std::string& what = "format");

// The format of a file from its content (and, where the content is ambiguous, its name).
// InputError naming the file when it is none of them.
RigFormat DetectFormat(const std::string& path, const std::string& text);
// The format an output's name asks for (.json vergence, .xml opencv, .calib easy_handeye2,
// .launch moveit, .urdf urdf); nullopt where the name does not tell (.yaml: opencv, ros or
// kalibr).
std::optional<RigFormat> FormatFromName(const std::string& path);

// Whether a transform's child frame is the camera's optical frame or its ROS body frame.
// kAuto: a frame name containing "optical" is the optical frame, one ending in "_link" the
// body frame (REP 103), any other name the optical frame.
enum class CameraFrame { kAuto, kOptical, kBody };
CameraFrame ParseCameraFrame(const std::string& name);  // auto|optical|body

struct ReadOptions {
  CameraFrame camera_frame = CameraFrame::kAuto;
  // tf, urdf, moveit: the frame the cameras are placed in (the robot base). Empty: the one
  // root of the transforms read.
  std::string base_frame;
};

struct ReadResult {
  geometry::Rig rig;
  RigFormat format = RigFormat::kVergence;  // the format it was read as
  nlohmann::json document;  // vergence.rig/1: the document as read (its other keys); else null
  std::vector<std::string> warnings;  // what the file held that vergence did not keep, etc.
};

// Parses `text` (the content of `path`, named in messages) as `format`. Cameras the format
// gives without a pose are intrinsics-only; a format without intrinsics gives pose-only
// cameras. Does not run ValidateRig. InputError naming the file, line or key, and the field.
ReadResult ParseRig(const std::string& path, const std::string& text, RigFormat format,
                    const ReadOptions& options = {});
// Reads a file in the format given, or detected from its content when `format` is empty.
ReadResult ReadRigFile(const std::string& path, std::optional<RigFormat> format = std::nullopt,
                       const ReadOptions& options = {});

struct WriteOptions {
  CameraFrame camera_frame = CameraFrame::kOptical;  // kAuto is kOptical
  std::string base_frame = "base_link";              // parent frame of tf, urdf, moveit, .calib
  // vergence: the document read earlier (its unknown keys, std and covariance are kept).
  const nlohmann::json* vergence_document = nullptr;
};

struct OutputFile {
  std::string path, content;
};
struct Rendered {
  std::vector<OutputFile> files;
  std::vector<std::string> warnings;  // what the format cannot hold and was left out
};

// The files that hold `rig` in `format` at `path`. Formats of one camera a file (ros,
// easy_handeye2) write one file per camera when `path` contains "{camera}" (replaced by the
// camera's name); a rig of several cameras needs it. InputError when the format cannot hold
// something that would change the rig's projection (Kalibr: skew, k3; a pose-only camera in
// an intrinsics format), naming the camera and the field.
Rendered RenderRig(const geometry::Rig& rig, RigFormat format, const std::string& path,
                   const WriteOptions& options = {});

// Places a chain given relative to one of its frames (Kalibr: cam0; OpenCV stereo: camera 1;
// a one-camera file without a pose) in the world: `world`'s first posed camera is the pose of
// the chain's first camera (or of the camera of the same name, when `world` has one). Every
// posed camera of the chain moves with it; the chain's first camera gets the pose even when
// it had none. InputError naming `world_source` when it has no posed camera.
geometry::Rig PlaceInWorld(const geometry::Rig& chain, const geometry::Rig& world,
                           const std::string& world_source);

// A one-camera rig (camera "world") whose optical frame is at the pose "x,y,z,qx,qy,qz,qw"
// (T_world_camera, quaternion in ROS order, normalised), for PlaceInWorld. InputError naming
// `what`.
geometry::Rig RigOfPose(const std::string& text, const std::string& what);

// The cameras of several rigs in order; InputError naming both sources when two share a name.
geometry::Rig MergeRigs(const std::vector<geometry::Rig>& rigs,
                        const std::vector<std::string>& sources);

// The cameras named (or numbered, 1-based) in `names` ("A,B"), in that order.
geometry::Rig PickCameras(const geometry::Rig& rig, const std::string& names,
                          const std::string& source);

}  // namespace vergence::interop
