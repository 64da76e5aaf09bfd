// The rig loader: any rig file a user names, whatever tool wrote it. vergence.rig/1 JSON is read
// by io (io/rig_json.h); a file of another tool (OpenCV FileStorage, ROS camera_info, Kalibr,
// easy_handeye2, MoveIt, tf, URDF: interop/rig_formats.h, detected from the content) by the
// interop library, loaded for it (plugins.h), so that the analysis commands start without
// OpenCV, yaml-cpp and tinyxml2. Every command and the Python module read rigs through it.
#pragma once

#include <string>

#include "vergence/geometry/rig.h"
#include "vergence/io/rig_json.h"

namespace vergence::plugins {

// Reads and parses a rig file, then validates it with `check`. A file that is not
// vergence.rig/1 is read as a rig of another tool, and `document` is its vergence.rig/1 form
// (`format` and `warnings` say what it was and what reading it left out).
io::RigFile ReadRig(const std::string& path, const geometry::RigCheckOptions& check = {});

}  // namespace vergence::plugins
