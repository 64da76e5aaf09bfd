// vergence track-markers: a motion log from recorded images and robot poses (ArUco).
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/board/board_json.h"
#include "vergence/board/dictionary.h"
#include "vergence/calibration/half_turn.h"
#include "vergence/calibration/track_markers.h"
#include "vergence/io/csv.h"
#include "vergence/io/motions_csv.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct TrackArgs {
  std::string poses, images, recording, output, corners, board, points, summary, rig;
  bool marker_id_given = false;
  calibration::TrackMarkersOptions options;
  bool quiet = false;
};

// CSV idx,cam,point_id,u,v (what calibrate --points reads).
std::string PointsCsv(const std::vector<io::PointObservation>& observations) {
  std::string csv = "idx,cam,point_id,u,v\n";
  for (const io::PointObservation& o : observations) {
    csv += std::to_string(o.sample) + "," + std::to_string(o.camera) + "," +
           std::to_string(o.point) + ",";
    io::AppendFixed(&csv, o.uv.x(), 4);
    csv += ",";
    io::AppendFixed(&csv, o.uv.y(), 4);
    csv += "\n";
  }
  return csv;
}

// Tracks the marker or board in the images of a recording folder or of --poses/--images.
void Track(const TrackArgs& a, const calibration::TrackMarkersOptions& options,
           calibration::TrackedMarkers* t, std::string* source) {
  if (!a.recording.empty()) {
    *t = calibration::TrackRecording(a.recording, options);
    *source = "the imported recording " + a.recording;
  } else {
    Require(!a.poses.empty() && !a.images.empty() && a.options.num_cameras > 0,
            "--poses, --images and --cameras are required without --recording");
    a.options.Check();
    io::MotionReadOptions ro;
    ro.require_pixels = false;
    const io::MotionLog poses = io::ReadMotions(a.poses, ro);
    *t = calibration::TrackMarkers(poses, a.images, options);
    *source = a.images + ", poses " + a.poses;
  }
}

void Run(const TrackArgs& a) {
  CheckOutputPaths({a.output, a.corners, a.points, a.summary});
  calibration::TrackMarkersOptions options = a.options;
  options.progress = !a.quiet;
  if (!a.board.empty()) {
    Require(!a.marker_id_given && a.corners.empty(),
            "--marker-id and --corners track one marker: with --board, --points writes every "
            "board point found");
    Require(!a.points.empty(), "--board needs --points FILE (the board points found)");
    options.board = board::ReadBoard(a.board);
    if (!a.rig.empty()) {
      const io::RigFile rig = ReadRigArg(a.rig);
      options.half_turn.rig = rig.rig;
      options.half_turn.board_in_tool = calibration::ReadBoardInTool(rig.document, rig.path);
    }
  } else {
    Require(a.marker_id_given, "--marker-id is required without --board");
    Require(a.points.empty() && a.summary.empty() && a.rig.empty(),
            "--points, --summary and --rig need --board");
  }
  calibration::TrackedMarkers t;
  std::string source;
  try {
    Track(a, options, &t, &source);
  } catch (const InputError& e) {
    if ((e.parameter() != "legacy" && e.parameter() != "board") || !options.board) throw;
    std::string message = WithFieldNames(e.message());
    message.erase(0, e.parameter().size() + 2);  // "legacy: ", "board: "
    if (e.parameter() == "board") {
      // The board file does not describe the board in the images.
      throw InputError("--board " + a.board +
                       ": the board file does not match the images: " + message);
    }
    // The board file's layout is not the images': say which flag of vergence board makes it.
    throw InputError(message + "; make " + a.board + " again with vergence board " +
                     (options.board->legacy ? "without" : "with") + " --legacy");
  }

  PendingOutputs files;
  if (options.board) {
    files.Add(a.output,
              io::MotionsToCsv(t.log, {std::string(io::kMotionsFormat) +
                                       ": robot poses of the board tracked by vergence "
                                       "track-markers --board " +
                                       a.board + " in " + source + " (points: " + a.points + ")"}));
    files.Add(a.points, PointsCsv(t.corners));
    if (!a.summary.empty()) {
      files.Add(a.summary, calibration::TrackingSummary(t, *options.board, a.board).dump(1) + "\n");
    }
    files.WriteAll();
    if (t.half_turn && t.half_turn->dropped > 0) {
      PrintWarnings({std::to_string(t.half_turn->dropped) + " of the " +
                     std::to_string(t.half_turn->views) +
                     " views of this half-turn-symmetric board were dropped, their order left "
                     "undecided by the " +
                     t.half_turn->method + " of the robot poses (the reasons: --summary)" +
                     (a.rig.empty() ? "; --rig RIG with the board's pose on the tool "
                                      "(board_in_tool, as calibrate --board writes it) predicts "
                                      "each view's order"
                                    : "")});
    }
    if (a.output != "-" && a.points != "-") {
      std::printf(
          "wrote %s and %s: %zu poses, %d images read, the board found in %d (%zu points)\n",
          a.output.c_str(), a.points.c_str(), t.log.samples.size(), t.images_read, t.detections,
          t.corners.size());
    }
    return;
  }
  files.Add(a.output, io::MotionsToCsv(t.log, {std::string(io::kMotionsFormat) + ": ArUco " +
                                               a.options.dictionary + " marker " +
                                               std::to_string(a.options.marker_id) + " corner " +
                                               std::to_string(a.options.corner) +
                                               " tracked by vergence "
                                               "track-markers in " +
                                               source}));
  if (!a.corners.empty()) files.Add(a.corners, PointsCsv(t.corners));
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
      "on the tool, detected with OpenCV's aruco module in every camera's image of every pose,\n"
      "or with --board a calibration board's points with their ids (--points, --summary).\n"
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
      board::MarkerDictionaries());
  CLI::Option* marker_id =
      cmd->add_option("--marker-id", a->options.marker_id, "marker id (required without --board)");
  cmd->add_option("--corner", a->options.corner, "tracked corner 0..3 (default 0)");
  cmd->add_option("--corners", a->corners,
                  "also write all four corners (CSV idx,cam,point_id,u,v, for calibrate --points)");
  cmd->add_option("-o,--output", a->output, "output log (CSV)")->required();
  cmd->add_option("--board", a->board,
                  "a board file (vergence.board/1, from vergence board) instead of one marker: "
                  "every image gets the board's points with their ids");
  cmd->add_option("--points", a->points,
                  "with --board: the board points found (CSV idx,cam,point_id,u,v, for "
                  "calibrate --points)");
  cmd->add_option("--summary", a->summary,
                  "with --board: vergence.tracking/1 JSON (views, points per view, rejected "
                  "views and why)");
  cmd->add_option("--rig", a->rig,
                  "with --board: a rig estimate, for a board that a half turn maps onto itself "
                  "(a checkerboard with cols + rows even, a symmetric circle grid): with the "
                  "board's pose on the tool (board_in_tool, as calibrate --board writes it) "
                  "each view's order is the one the tool pose predicts, else the rig's "
                  "intrinsics serve the views' consistency (without --rig: intrinsics from the "
                  "views); views left undecided are dropped and counted in --summary");
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a, marker_id] {
    a->marker_id_given = marker_id->count() > 0;
    Run(*a);
  });
}

}  // namespace vergence::cli
