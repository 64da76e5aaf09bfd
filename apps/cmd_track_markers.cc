// vergence track-markers: a motion log from recorded images and robot poses (ArUco).
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/calibration/track_markers.h"
#include "vergence/io/csv.h"
#include "vergence/io/motions_csv.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct TrackArgs {
  std::string poses, images, recording, output, corners;
  calibration::TrackMarkersOptions options;
  bool quiet = false;
};

void Run(const TrackArgs& a) {
  CheckOutputPaths({a.output, a.corners});
  calibration::TrackMarkersOptions options = a.options;
  options.progress = !a.quiet;
  calibration::TrackedMarkers t;
  std::string source;
  if (!a.recording.empty()) {
    t = calibration::TrackRecording(a.recording, options);
    source = "the imported recording " + a.recording;
  } else {
    Require(!a.poses.empty() && !a.images.empty() && a.options.num_cameras > 0,
            "--poses, --images and --cameras are required without --recording");
    a.options.Check();
    io::MotionReadOptions ro;
    ro.require_pixels = false;
    const io::MotionLog poses = io::ReadMotions(a.poses, ro);
    t = calibration::TrackMarkers(poses, a.images, options);
    source = a.images + ", poses " + a.poses;
  }
  PendingOutputs files;
  files.Add(a.output, io::MotionsToCsv(t.log, {std::string(io::kMotionsFormat) + ": ArUco " +
                                               a.options.dictionary + " marker " +
                                               std::to_string(a.options.marker_id) + " corner " +
                                               std::to_string(a.options.corner) +
                                               " tracked by vergence "
                                               "track-markers in " +
                                               source}));
  if (!a.corners.empty()) {
    std::string csv = "idx,cam,point_id,u,v\n";
    for (const io::PointObservation& o : t.corners) {
      csv += std::to_string(o.sample) + "," + std::to_string(o.camera) + "," +
             std::to_string(o.point) + ",";
      io::AppendFixed(&csv, o.uv.x(), 4);
      csv += ",";
      io::AppendFixed(&csv, o.uv.y(), 4);
      csv += "\n";
    }
    files.Add(a.corners, csv);
  }
  files.WriteAll();
  if (a.output != "-") {
    std::printf("wrote %s: %zu poses, %d images read, marker %d found in %d\n", a.output.c_str(),
                t.log.samples.size(), t.images_read, a.options.marker_id, t.detections);
  }
}

}  // namespace

void RegisterTrackMarkers(CLI::App* app) {
  auto a = std::make_shared<TrackArgs>();
  a->options.num_cameras = 0;  // required without --recording
  CLI::App* cmd = app->add_subcommand(
      "track-markers",
      "Build a vergence.motions/1 log from recorded images and robot poses: an ArUco marker\n"
      "on the tool, detected with OpenCV's aruco module in every camera's image of every pose.\n"
      "Either --poses, --images and --cameras, or --recording DIR: a folder written by\n"
      "import-recording (its motions.csv, images.csv and import.json's camera order).");
  CLI::Option* poses = cmd->add_option("--poses", a->poses,
                                       "robot poses: CSV with x,y,z,qw,qx,qy,qz (one row a pose)");
  CLI::Option* images = cmd->add_option("--images", a->images, "folder of the images");
  cmd->add_option("--pattern", a->options.pattern,
                  "image names, {NN} = pose number (zero-padded), {C} = camera number (default "
                  "pose{NN}_cam{C}.jpg)");
  CLI::Option* cameras = cmd->add_option("--cameras", a->options.num_cameras, "number of cameras");
  cmd->add_option("--recording", a->recording,
                  "a folder written by import-recording, instead of --poses/--images/--cameras")
      ->excludes(poses)
      ->excludes(images)
      ->excludes(cameras);
  Choices(
      cmd->add_option("--dictionary", a->options.dictionary, "ArUco dictionary (default 4X4_50)"),
      calibration::MarkerDictionaries());
  cmd->add_option("--marker-id", a->options.marker_id, "marker id")->required();
  cmd->add_option("--corner", a->options.corner, "tracked corner 0..3 (default 0)");
  cmd->add_option("--corners", a->corners,
                  "also write all four corners (CSV idx,cam,point_id,u,v, for calibrate --points)");
  cmd->add_option("-o,--output", a->output, "output log (CSV)")->required();
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
