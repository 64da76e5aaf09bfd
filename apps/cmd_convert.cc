// vergence convert: a rig from and to the files of other tools (interop/rig_formats.h).
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "rig_output.h"
#include "vergence/interop/rig_formats.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct ConvertArgs {
  std::vector<std::string> files;
  std::string from, to, cameras, world, camera_frame = "auto", base_frame, out_frame = "optical",
                                        out_base = "base_link";
  bool quiet = false;
};

void Run(const ConvertArgs& a) {
  Require(a.files.size() >= 2, "expected IN [IN ...] OUT: at least one input and the output");
  const std::vector<std::string> inputs(a.files.begin(), a.files.end() - 1);
  const std::string& out = a.files.back();
  CheckOutputPaths({out});
  const interop::RigFormat to = OutputFormat(a.to, out, "--to");
  std::optional<interop::RigFormat> from;
  if (!a.from.empty()) from = interop::ParseFormat(a.from, "--from");
  interop::ReadOptions ro;
  ro.camera_frame = interop::ParseCameraFrame(a.camera_frame);
  ro.base_frame = a.base_frame;
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;

  std::vector<geometry::Rig> rigs;
  nlohmann::json document;  // a single vergence.rig/1 input: its other keys are kept
  for (const std::string& in : inputs) {
    Require(in != out, in + ": the output would overwrite this input");
    interop::ReadResult r = interop::ReadRigFile(in, from, ro);
    PrintWarnings(r.warnings);
    geometry::ValidateRig(r.rig, in, check);
    rigs.push_back(r.rig);
    if (inputs.size() == 1 && a.world.empty() && a.cameras.empty()) {
      document = std::move(r.document);  // null unless vergence.rig/1
    }
  }
  geometry::Rig rig = interop::MergeRigs(rigs, inputs);
  if (!a.world.empty()) {
    geometry::Rig world;
    if (!std::filesystem::exists(a.world) && a.world.find(',') != std::string::npos) {
      world = interop::RigOfPose(a.world, "--world");  // T_base_cam0 given inline
    } else {
      const interop::ReadResult w = interop::ReadRigFile(a.world, std::nullopt, ro);
      PrintWarnings(w.warnings);
      world = w.rig;
    }
    geometry::ValidateRig(world, a.world, check);
    rig = interop::PlaceInWorld(rig, world, "--world");
  }
  if (!a.cameras.empty()) rig = interop::PickCameras(rig, a.cameras, out);
  geometry::ValidateRig(rig, out, check);

  interop::WriteOptions wo;
  wo.camera_frame = interop::ParseCameraFrame(a.out_frame);
  wo.base_frame = a.out_base;
  wo.vergence_document = document.is_null() ? nullptr : &document;
  PendingOutputs files;
  const std::vector<std::string> written = AddRigFiles(&files, rig, to, out, wo);
  files.WriteAll();
  if (a.quiet || out == "-") return;
  std::string names, paths;
  for (const geometry::Camera& c : rig.cameras) names += (names.empty() ? "" : ", ") + c.name;
  for (const std::string& p : written) paths += (paths.empty() ? "" : ", ") + p;
  std::printf("wrote %zu camera%s (%s) as %s: %s\n", rig.cameras.size(),
              rig.cameras.size() == 1 ? "" : "s", names.c_str(), interop::FormatName(to).c_str(),
              paths.c_str());
}

}  // namespace

void RegisterConvert(CLI::App* app) {
  auto a = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app->add_subcommand(
      "convert",
      "Convert a rig between vergence.rig/1 and the files of other tools: OpenCV FileStorage\n"
      "(YAML, XML, JSON; one camera, a 'cameras' list or stereoCalibrate's M1 D1 M2 D2 R T),\n"
      "ROS camera_info YAML, Kalibr camchains, easy_handeye2 .calib, MoveIt Calibration launch\n"
      "files, static_transform_publisher lines (tf) and URDF joints (docs/formats.md). Several\n"
      "inputs are merged in order; --world places a chain given relative to its first camera\n"
      "(Kalibr, stereoCalibrate, a one-camera file) by a rig or hand-eye file of that camera.\n"
      "A one-camera format (ros, easy_handeye2) writes a rig of several cameras to a name with\n"
      "{camera} in it, one file per camera. Every command that takes a rig reads these files.");
  cmd->add_option("files", a->files, "IN [IN ...] OUT")->required()->expected(2, -1);
  Choices(cmd->add_option("--from", a->from,
                          "format of the inputs (default: from each file's content)"),
          interop::FormatNames());
  Choices(cmd->add_option("--to", a->to,
                          "format of OUT (default: from its name: .json vergence, .xml opencv, "
                          ".calib easy_handeye2, .launch moveit, .urdf urdf)"),
          interop::FormatNames());
  cmd->add_option("--cameras", a->cameras, "write only these cameras (names or 1-based numbers)");
  cmd->add_option("--world", a->world,
                  "a rig or hand-eye file whose first posed camera (or the camera of the same "
                  "name) is the pose in the world of the inputs' first camera; or that pose "
                  "inline, x,y,z,qx,qy,qz,qw (T_base_cam0, the optical frame)");
  AddFrameOptions(cmd, &a->camera_frame, &a->base_frame, true);
  Choices(cmd->add_option("--out-camera-frame", a->out_frame,
                          "child frame written for each camera in tf, urdf, moveit and "
                          "easy_handeye2: optical (default, NAME_optical_frame) or body "
                          "(NAME_link, REP 103)"),
          {"optical", "body"});
  cmd->add_option("--out-base-frame", a->out_base,
                  "parent frame written in tf, urdf, moveit and easy_handeye2 (default "
                  "base_link)");
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
