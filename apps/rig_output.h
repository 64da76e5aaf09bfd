// Writing a rig in the format a user asks for (vergence convert, calibrate --format): the one
// place that picks the format from an option or a file name and says what the format left out.
#pragma once

#include <string>

#include "cli_common.h"
#include "vergence/interop/rig_formats.h"

namespace vergence::cli {

// The format of an output: `format` when given, else the file name's (.json vergence, .xml
// opencv, .calib easy_handeye2, .launch moveit, .urdf urdf); InputError naming `flag` when
// neither tells (a .yaml is opencv, ros or kalibr).
interop::RigFormat OutputFormat(const std::string& format, const std::string& path,
                                const std::string& flag);

// Renders `rig` at `path` into `files` and prints, on stderr, what the format cannot hold.
// Returns the paths to be written.
std::vector<std::string> AddRigFiles(PendingOutputs* files, const geometry::Rig& rig,
                                     interop::RigFormat format, const std::string& path,
                                     const interop::WriteOptions& options);

// "--camera-frame" and "--base-frame", as convert and calibrate take them.
void AddFrameOptions(CLI::App* cmd, std::string* camera_frame, std::string* base_frame,
                     bool reading);

}  // namespace vergence::cli
