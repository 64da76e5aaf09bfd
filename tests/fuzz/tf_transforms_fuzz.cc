// Fuzz target: static_transform_publisher command lines (interop::ParseRig as tf: ROS 1 and
// ROS 2 positional arguments, ROS 2 flags, shell continuations, ROS 2 Python launch files'
// arguments=[...] lists), read with each camera-frame convention (auto, optical, body). The
// checks (rig_format_fuzz.h): an accepted rig holds the rig invariant, every camera has a pose,
// and interop::RenderRig's command lines, detected as tf, read back to the same cameras.
#include "rig_format_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vergence::fuzz::RigFormatCheck check{
      .format = vergence::interop::RigFormat::kTf,
      .input_path = "fuzz.sh",
      .output_paths = {"r.sh"},
      .read_options = vergence::fuzz::EveryCameraFrame(),
      .pose = true};
  vergence::fuzz::CheckRigFormat(data, size, check);
  return 0;
}
