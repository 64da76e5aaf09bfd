// Fuzz target: Kalibr camchain YAML (interop::ParseRig as kalibr: cam0, cam1, ... with pinhole
// intrinsics, radtan distortion, resolution and the chain's T_cn_cnm1). The checks
// (rig_format_fuzz.h): an accepted rig holds the rig invariant, every camera has intrinsics and
// a pose, and interop::RenderRig's camchain, detected as kalibr, reads back to the same cameras.
#include "rig_format_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vergence::fuzz::RigFormatCheck check{.format = vergence::interop::RigFormat::kKalibr,
                                                    .input_path = "camchain.yaml",
                                                    .output_paths = {"camchain.yaml"},
                                                    .intrinsics = true,
                                                    .pose = true};
  vergence::fuzz::CheckRigFormat(data, size, check);
  return 0;
}
