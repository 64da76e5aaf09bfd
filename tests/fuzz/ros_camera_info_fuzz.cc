// Fuzz target: ROS camera_info YAML (interop::ParseRig as ros: image size, camera_matrix,
// distortion_model and distortion_coefficients, rectification and projection matrices). The
// checks (rig_format_fuzz.h): an accepted camera holds the rig invariant and has intrinsics, and
// interop::RenderRig's camera_info file, detected as ros, reads back to the same camera.
#include "rig_format_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vergence::fuzz::RigFormatCheck check{.format = vergence::interop::RigFormat::kRos,
                                                    .input_path = "fuzz.yaml",
                                                    .output_paths = {"r-{camera}.yaml"},
                                                    .intrinsics = true};
  vergence::fuzz::CheckRigFormat(data, size, check);
  return 0;
}
