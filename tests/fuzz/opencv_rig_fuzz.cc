// Fuzz target: OpenCV FileStorage rigs (interop::ParseRig as opencv: YAML, XML and JSON; one
// flat camera, cv::stereoCalibrate's M1 D1 M2 D2 R T, a 'cameras' sequence or maps named by
// camera). The checks (rig_format_fuzz.h): an accepted rig holds the rig invariant, and
// interop::RenderRig's YAML, XML and JSON files, each detected as opencv, read back to the same
// cameras.
#include "rig_format_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const vergence::fuzz::RigFormatCheck check{.format = vergence::interop::RigFormat::kOpenCv,
                                                    .input_path = "fuzz.yaml",
                                                    .output_paths = {"r.yaml", "r.xml", "r.json"}};
  vergence::fuzz::CheckRigFormat(data, size, check);
  return 0;
}
