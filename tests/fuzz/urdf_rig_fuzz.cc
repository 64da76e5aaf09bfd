// Fuzz target: URDF joints (interop::ParseRig as urdf: <joint> parent and child links and origin
// xyz/rpy; cameras behind movable joints left out), read with each camera-frame convention
// (auto, optical, body). The checks (rig_format_fuzz.h): an accepted rig holds the rig
// invariant, every camera has a pose, and interop::RenderRig's URDF (poses as roll/pitch/yaw),
// detected as urdf, reads back to the same cameras.
#include "rig_format_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vergence::fuzz::RigFormatCheck check{
      .format = vergence::interop::RigFormat::kUrdf,
      .input_path = "fuzz.urdf",
      .output_paths = {"r.urdf"},
      .read_options = vergence::fuzz::EveryCameraFrame(),
      .pose = true};
  vergence::fuzz::CheckRigFormat(data, size, check);
  return 0;
}
