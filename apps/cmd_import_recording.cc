// vergence import-recording: a recording (MCAP, rosbag2, ROS 1 bag, image folder) to a motion
// log folder that track-markers --recording fills and calibrate reads.
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/recording/import.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct ImportArgs {
  std::string input, output;
  std::vector<std::string> cameras;
  double start = 0, end = 0;
  recording::ImportOptions options;
  bool quiet = false;
};

// The library names its fields (util/error.h Param); the command line renders them as flags.
void Run(ImportArgs a, const CLI::App* cmd) {
  recording::ImportOptions& o = a.options;
  if (cmd->count("--start") > 0) o.start = a.start;
  if (cmd->count("--end") > 0) o.end = a.end;
  for (const std::string& c : a.cameras) o.cameras.push_back(recording::ParseCameraSpec(c));
  const recording::ImportSummary s = recording::ImportRecording(a.input, a.output, o);
  for (const recording::Notice& n : s.notices) {
    std::cerr << "vergence: notice: " << n.file << ": byte offset " << n.offset << ": " << n.text
              << "\n";
  }
  if (!a.quiet) {
    std::printf("wrote %s: %s, %d rows, %d images kept, %d dropped, %d robot samples%s\n",
                a.output.c_str(), s.kind.c_str(), s.rows, s.images_kept, s.images_dropped,
                s.robot_samples, s.intrinsics ? ", intrinsics.json" : "");
  }
}

}  // namespace

void RegisterImportRecording(CLI::App* app) {
  auto a = std::make_shared<ImportArgs>();
  CLI::App* cmd = app->add_subcommand(
      "import-recording",
      "Import a robot-cell recording into a motion-log folder: the tool pose in the base frame\n"
      "at each image's header stamp, the images as files, the cameras' intrinsics. Then\n"
      "`track-markers --recording DIR` fills in the pixels and `calibrate` reads the log.\n"
      "IN: an MCAP file, a rosbag2 folder or .db3, a ROS 1 .bag (told apart by content), or an\n"
      "image folder (IN/poses.csv t,x,y,z,qw,qx,qy,qz and IN/CAMERA/<stamp in ns>.png|jpg, or\n"
      "IN/images.csv t,camera,file). The tool pose comes from /tf and /tf_static, composed\n"
      "from --base to --tool through every intermediate frame and interpolated at each image\n"
      "stamp (linear translation, slerp rotation), or from --pose-topic. Without --camera\n"
      "every Image/CompressedImage topic is a camera named by its namespace ('/left/image_raw'\n"
      "-> left; '/stereo/left/image' -> stereo_left; the topic's name where it has no\n"
      "namespace), with the CameraInfo beside it (same namespace, camera_info). Writes DIR/\n"
      "motions.csv, robot.csv, images.csv, images/CAMERA/NNNNNN.png|jpg, intrinsics.json (when\n"
      "every camera has a CameraInfo) and import.json, all or nothing: DIR must not exist, be\n"
      "empty, or be a previous import (replaced).");
  cmd->add_option("input", a->input, "the recording (file or folder)")->required();
  cmd->add_option("-o,--output", a->output, "the output folder")->required();
  cmd->add_option("--base", a->options.base_frame, "the robot base frame (tf)");
  cmd->add_option("--tool", a->options.tool_frame, "the tool frame (tf)");
  cmd->add_option("--camera", a->cameras,
                  "NAME=IMAGE_TOPIC[,INFO_TOPIC] (repeatable; the order is the log's camera "
                  "order; default: every image topic, by name)");
  cmd->add_option("--pose-topic", a->options.pose_topic,
                  "the tool pose from a PoseStamped or TransformStamped topic instead of tf");
  cmd->add_option("--start", a->start,
                  "skip images before S seconds after the recording's first message (its log "
                  "time; an image folder: its earliest stamp)");
  cmd->add_option("--end", a->end, "skip images after S seconds (same clock as --start)");
  cmd->add_option("--every", a->options.every, "keep every Nth image of each camera (default 1)");
  cmd->add_option("--max-tf-gap", a->options.max_tf_gap,
                  "drop an image further than S seconds from the robot data on either side "
                  "(default 0.05)");
  cmd->add_flag("--allow-truncated", a->options.allow_truncated,
                "read a recording cut off by a crash up to its last complete chunk");
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a, cmd] { Run(*a, cmd); });
}

}  // namespace vergence::cli
