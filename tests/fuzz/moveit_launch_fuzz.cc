// Fuzz target: MoveIt Calibration launch files (interop::ParseRig as moveit: the XML's
// <node type="static_transform_publisher" args=...> composed into a tree of frames), read with
// each camera-frame convention (auto, optical, body). The checks (rig_format_fuzz.h): an
// accepted rig holds the rig invariant, every camera has a pose, and interop::RenderRig's launch
// file, detected as moveit, reads back to the same cameras.
#include "rig_format_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vergence::fuzz::RigFormatCheck check{
      .format = vergence::interop::RigFormat::kMoveit,
      .input_path = "fuzz.launch",
      .output_paths = {"r.launch"},
      .read_options = vergence::fuzz::EveryCameraFrame(),
      .pose = true};
  vergence::fuzz::CheckRigFormat(data, size, check);
  return 0;
}
