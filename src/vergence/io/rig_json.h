// Reading and writing rigs in the `vergence.rig/1` JSON format (see docs/formats.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vergence/geometry/rig.h"
#include "vergence/io/json_text.h"  // ParseJson

namespace vergence::io {

inline constexpr const char* kRigFormat = "vergence.rig/1";

struct RigFile {
  geometry::Rig rig;
  nlohmann::json document;  // the file as read: unknown keys survive a rewrite
  std::string path;
};

// Parses a rig document. `source` names the file in messages. Cameras without `R`/`c`
// are intrinsics-only (has_extrinsics = false). Throws InputError with the JSON path
// of the offending field. Does not run ValidateRig.
geometry::Rig RigFromJson(const nlohmann::json& doc, const std::string& source);

// Reads and parses a file, then validates it with `check`.
RigFile ReadRig(const std::string& path, const geometry::RigCheckOptions& check = {});

// Serialises a rig. With `base` (a document read earlier), its unknown keys are kept.
nlohmann::json RigToJson(const geometry::Rig& rig, const nlohmann::json* base = nullptr);

// Writes atomically (pretty-printed).
void WriteRig(const std::string& path, const geometry::Rig& rig,
              const nlohmann::json* base = nullptr);

}  // namespace vergence::io
