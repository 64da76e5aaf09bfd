// Fuzz target: easy_handeye2 .calib files and easy_handeye (ROS 1) calibrations
// (interop::ParseRig as easy_handeye2), read with each camera-frame convention (auto, optical,
// body). The checks (rig_format_fuzz.h): an accepted camera holds the rig invariant and has a
// pose, and interop::RenderRig's .calib file, detected as easy_handeye2, reads back to the same
// camera.
#include "rig_format_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vergence::fuzz::RigFormatCheck check{
      .format = vergence::interop::RigFormat::kEasyHandeye2,
      .input_path = "fuzz.calib",
      .output_paths = {"r-{camera}.calib"},
      .read_options = vergence::fuzz::EveryCameraFrame(),
      .pose = true};
  vergence::fuzz::CheckRigFormat(data, size, check);
  return 0;
}
