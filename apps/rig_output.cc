#include "rig_output.h"

#include <iostream>

#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::cli {

interop::RigFormat OutputFormat(const std::string& format, const std::string& path,
                                const std::string& flag) {
  if (!format.empty()) return interop::ParseFormat(format, flag);
  if (path == "-") return interop::RigFormat::kVergence;
  const std::optional<interop::RigFormat> f = interop::FormatFromName(path);
  Require(f.has_value(), path + ": cannot tell the rig format from the file name: say " + flag +
                             " (" + util::OneOf(interop::FormatNames()) +
                             "; a .yaml is opencv, ros or kalibr)");
  return *f;
}

std::vector<std::string> AddRigFiles(PendingOutputs* files, const geometry::Rig& rig,
                                     interop::RigFormat format, const std::string& path,
                                     const interop::WriteOptions& options) {
  const interop::Rendered r = interop::RenderRig(rig, format, path, options);
  std::vector<std::string> paths;
  for (const interop::OutputFile& f : r.files) {
    files->Add(f.path, f.content);
    paths.push_back(f.path);
  }
  PrintWarnings(r.warnings);
  return paths;
}

void AddFrameOptions(CLI::App* cmd, std::string* camera_frame, std::string* base_frame,
                     bool reading) {
  Choices(cmd->add_option("--camera-frame", *camera_frame,
                          reading ? "the cameras' frames in tf, urdf, moveit and easy_handeye2 "
                                    "files: optical (z forward, x right, y down), body (ROS "
                                    "camera_link: x forward, z up) or auto (default: a name "
                                    "with 'optical' is optical, one ending in '_link' body)"
                                  : "the child frame written for each camera in tf, urdf, "
                                    "moveit and easy_handeye2: optical (default, "
                                    "NAME_optical_frame) or body (NAME_link, REP 103)"),
          {"auto", "optical", "body"});
  cmd->add_option("--base-frame", *base_frame,
                  reading ? "tf, urdf, moveit: the robot base frame the cameras are placed in "
                            "(default: the one root frame)"
                          : "parent frame written in tf, urdf, moveit and easy_handeye2 "
                            "(default base_link)");
}

}  // namespace vergence::cli
