// Reading and writing rigs in the `vergence.rig/1` JSON format (see docs/formats.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/io/json_text.h"  // ParseJson

namespace vergence::io {

inline constexpr const char* kRigFormat = "vergence.rig/1";

struct RigFile {
  geometry::Rig rig;
  nlohmann::json document;  // the file as read: unknown keys survive a rewrite
  std::string path;
  std::string format = "vergence";    // interop::FormatNames(): the format the file was in
  std::vector<std::string> warnings;  // what reading a file of another tool left out
};

// Parses a rig document. `source` names the file in messages. Cameras without `R`/`c`
// are intrinsics-only (has_extrinsics = false). Throws InputError with the JSON path
// of the offending field. Does not run ValidateRig.
geometry::Rig RigFromJson(const nlohmann::json& doc, const std::string& source);

// Whether the content of `path` is to be read as vergence.rig/1 JSON: JSON that is not OpenCV's
// FileStorage JSON (told apart by its "opencv-matrix" type ids), or any non-OpenCV file named
// .json (so that a .json that is not JSON at all gets the JSON parser's error with its line), or
// text that is empty or blank (the JSON parser's error, not a guess at another tool's format).
bool IsVergenceRigText(const std::string& path, const std::string& text);

// Reads a vergence.rig/1 file and validates it with `check`. A file of another tool (OpenCV, ROS
// camera_info, Kalibr, ...) is refused with an InputError: those are read by plugins::ReadRig
// (plugins/rig_loader.h), the rig loader the commands and the Python module call, which loads
// the interop library for them.
RigFile ReadVergenceRig(const std::string& path, const geometry::RigCheckOptions& check = {});

// The rig of vergence.rig/1 text read from `path` (empty or whitespace-only text gets the JSON
// parser's error), validated with `check`.
RigFile ParseVergenceRig(const std::string& path, const std::string& text,
                         const geometry::RigCheckOptions& check = {});

// Serialises a rig. With `base` (a document read earlier), its unknown keys are kept.
nlohmann::json RigToJson(const geometry::Rig& rig, const nlohmann::json* base = nullptr);

// Writes atomically (pretty-printed).
void WriteRig(const std::string& path, const geometry::Rig& rig,
              const nlohmann::json* base = nullptr);

}  // namespace vergence::io
