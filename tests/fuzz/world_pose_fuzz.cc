// Fuzz target: the inline world pose "x,y,z,qx,qy,qz,qw" (interop::RigOfPose, `vergence convert
// --world` and `import-recording --world`). An accepted pose is a one-camera rig named "world"
// whose pose is finite with R a rotation (the rig invariant of the other rig readers); written
// back as x,y,z and the quaternion of R (17 significant digits) and read again, it gives the
// same camera (R and c to 1e-9).
#include <Eigen/Geometry>

#include "rig_format_fuzz.h"

namespace {

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  vergence::fuzz::RunParser([&] {
    const vergence::geometry::Rig rig = vergence::interop::RigOfPose(text, "--world");
    vergence::fuzz::RigFormatCheck f;
    f.pose = true;
    vergence::fuzz::CheckRigInvariant(rig, f, "--world");
    FUZZ_CHECK(rig.cameras.size() == 1 && rig.cameras[0].name == "world",
               "not one camera named world");
    const vergence::geometry::Camera& c = rig.cameras[0];
    const Eigen::Quaterniond q(Eigen::Matrix3d(c.R.transpose()));
    const std::string written = Number(c.c.x()) + "," + Number(c.c.y()) + "," + Number(c.c.z()) +
                                "," + Number(q.x()) + "," + Number(q.y()) + "," + Number(q.z()) +
                                "," + Number(q.w());
    vergence::geometry::Rig again;
    try {
      again = vergence::interop::RigOfPose(written, "written");
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, "the written pose '" + written + "' is rejected: " + e.what());
    }
    vergence::fuzz::CheckSameRig(rig, again, f, "--world written back");
  });
  return 0;
}
