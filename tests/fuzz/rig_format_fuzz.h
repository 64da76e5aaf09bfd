// Shared by the fuzz targets of the rig readers of other tools' files (interop::ParseRig:
// OpenCV FileStorage, ROS camera_info, Kalibr camchain, easy_handeye2, MoveIt launch files,
// static_transform_publisher lines, URDF).
//
// For an input the reader accepts:
//   - invariant: every number of the rig is finite, every pose's R is a rotation (|R Rᵀ - I|
//     and |det R - 1| within 1e-6), image sizes are not negative, and every camera carries
//     what the format holds (intrinsics for the intrinsics formats, a pose for the pose ones);
//   - round trip: interop::RenderRig writes the rig in the same format (one file per camera
//     where the format holds one camera; a writer's InputError is a finding, since the rig
//     came from that format), DetectFormat recognises every file written as that format, and
//     ParseRig reads the files back to the same cameras: names, sizes and distortion exactly,
//     K to 1e-12 relative, R and c to 1e-9 (c relative to its size: the poses pass through
//     quaternions or roll/pitch/yaw).
#pragma once

#include <Eigen/LU>
#include <algorithm>
#include <vector>

#include "fuzz_common.h"
#include "vergence/interop/rig_formats.h"

namespace vergence::fuzz {

struct RigFormatCheck {
  interop::RigFormat format;
  std::string input_path;                 // the name the input is read under
  std::vector<std::string> output_paths;  // the names it is written to (each read back)
  std::vector<interop::ReadOptions> read_options = {{}};
  bool intrinsics = false, pose = false;  // what every camera of the format holds
  double rotation_tol = 1e-9;
};

inline std::string Describe(const geometry::Camera& c) {
  std::ostringstream s;
  s.precision(17);
  s << "'" << c.name << "' " << c.width << "x" << c.height << " K=[" << c.K.reshaped().transpose()
    << "] d=" << c.distortion.size() << " R=[" << c.R.reshaped().transpose() << "] c=["
    << c.c.transpose() << "] intr=" << c.has_intrinsics << " pose=" << c.has_extrinsics;
  return s.str();
}

inline void CheckRigInvariant(const geometry::Rig& rig, const RigFormatCheck& f,
                              const std::string& what) {
  FUZZ_CHECK(!rig.cameras.empty(), what + ": an accepted rig without a camera");
  for (const geometry::Camera& c : rig.cameras) {
    const std::string cam = what + ": camera " + Describe(c);
    FUZZ_CHECK(!f.intrinsics || c.has_intrinsics, cam + ": no intrinsics");
    FUZZ_CHECK(!f.pose || c.has_extrinsics, cam + ": no pose");
    FUZZ_CHECK(c.width >= 0 && c.height >= 0, cam + ": negative image size");
    FUZZ_CHECK(c.K.allFinite() && c.R.allFinite() && c.c.allFinite(), cam + ": not finite");
    FUZZ_CHECK(std::all_of(c.distortion.begin(), c.distortion.end(),
                           [](double d) { return std::isfinite(d); }),
               cam + ": distortion not finite");
    if (c.has_extrinsics) {
      const double orth =
          (c.R * c.R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
      FUZZ_CHECK(orth <= 1e-6 && std::abs(c.R.determinant() - 1.0) <= 1e-6,
                 cam + ": R is not a rotation");
    }
  }
}

inline void CheckSameRig(const geometry::Rig& a, const geometry::Rig& b, const RigFormatCheck& f,
                         const std::string& what) {
  FUZZ_CHECK(a.cameras.size() == b.cameras.size(), what + ": camera count changed");
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    const geometry::Camera &x = a.cameras[i], &y = b.cameras[i];
    const std::string cam = what + ":\n  read    " + Describe(x) + "\n  re-read " + Describe(y);
    FUZZ_CHECK(x.name == y.name, cam + "\n  name changed");
    FUZZ_CHECK(x.has_intrinsics == y.has_intrinsics && x.has_extrinsics == y.has_extrinsics,
               cam + "\n  what the camera holds changed");
    if (x.has_intrinsics) {
      FUZZ_CHECK(x.width == y.width && x.height == y.height, cam + "\n  image size changed");
      FUZZ_CHECK(x.distortion == y.distortion, cam + "\n  distortion changed");
      for (int k = 0; k < 9; ++k) {
        FUZZ_CHECK(Near(x.K(k), y.K(k)), cam + "\n  K changed");
      }
    }
    if (x.has_extrinsics) {
      FUZZ_CHECK((x.R - y.R).cwiseAbs().maxCoeff() <= f.rotation_tol, cam + "\n  R changed");
      FUZZ_CHECK((x.c - y.c).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + x.c.cwiseAbs().maxCoeff()),
                 cam + "\n  c changed");
    }
  }
}

// Reads `data` as the format, checks the invariant and the round trip (see above).
inline void CheckRigFormat(const uint8_t* data, size_t size, const RigFormatCheck& f) {
  const std::string text = Text(data, size);
  RunParser([&] { interop::DetectFormat(f.input_path, text); });
  for (const interop::ReadOptions& options : f.read_options) {
    RunParser([&] {
      const geometry::Rig rig = interop::ParseRig(f.input_path, text, f.format, options).rig;
      CheckRigInvariant(rig, f, "read");
      for (const std::string& out : f.output_paths) {
        interop::Rendered rendered;
        try {
          rendered = interop::RenderRig(rig, f.format, out);
        } catch (const InputError& e) {
          FUZZ_CHECK(false, std::string("the writer refuses a rig its reader gave: ") + e.what());
        }
        std::vector<geometry::Rig> parts;
        std::vector<std::string> names;
        for (const interop::OutputFile& file : rendered.files) {
          try {
            FUZZ_CHECK(interop::DetectFormat(file.path, file.content) == f.format,
                       file.path + " is detected as another format:\n" + file.content);
            parts.push_back(interop::ParseRig(file.path, file.content, f.format).rig);
          } catch (const InputError& e) {
            FUZZ_CHECK(false, std::string("the writer's output is rejected: ") + e.what() + "\n" +
                                  file.content);
          }
          names.push_back(file.path);
        }
        geometry::Rig again;
        try {
          again = interop::MergeRigs(parts, names);
        } catch (const InputError& e) {
          FUZZ_CHECK(false, std::string("the files written do not merge: ") + e.what());
        }
        CheckSameRig(rig, again, f, out);
      }
    });
  }
}

// The read options of the transform formats: the naming rule, and each frame convention.
inline std::vector<interop::ReadOptions> EveryCameraFrame() {
  std::vector<interop::ReadOptions> all;
  for (interop::CameraFrame frame :
       {interop::CameraFrame::kAuto, interop::CameraFrame::kOptical, interop::CameraFrame::kBody}) {
    interop::ReadOptions o;
    o.camera_frame = frame;
    all.push_back(o);
  }
  return all;
}

}  // namespace vergence::fuzz
