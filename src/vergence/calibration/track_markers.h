// A motion log from recorded images and robot poses: one ArUco marker on the tool, detected in
// every camera's image of every pose with OpenCV's aruco module (docs/method.md, "The real
// recording").
//
// Images are found by a pattern with "{N}" (the 0-based pose number, zero-padded to the number
// of N's, e.g. "{NN}" -> 07) and "{C}" (the 0-based camera number), relative to a folder:
// "pose{NN}_cam{C}.jpg" for data/real. A missing image or a marker not found is "not tracked".
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/calibration/half_turn.h"
#include "vergence/io/motions_csv.h"

namespace vergence::calibration {

struct TrackMarkersOptions {
  std::string dictionary = "4X4_50";  // board::MarkerDictionaries() (OpenCV's names)
  int marker_id = 0;
  int corner = 0;  // 0..3, OpenCV's corner order (clockwise from top left), the log's point
  int num_cameras = 1;
  std::string pattern = "pose{NN}_cam{C}.jpg";
  bool subpixel = true;   // CORNER_REFINE_SUBPIX
  bool progress = false;  // a progress line over the poses on a terminal (util/progress.h)
  // A calibration board instead of one marker: every image gets the board's points with their
  // ids (calibration/board_detect.h); dictionary, marker_id, corner and subpixel are not used.
  std::optional<board::Board> board;
  // A board that a half turn maps onto itself: how the order of its views is decided (a rig
  // estimate, the board's pose on the tool; half_turn.h).
  HalfTurnOptions half_turn;
  void Check() const;  // throws InputError
};

// With a board: one image of one pose and camera, and what it gave.
struct TrackedView {
  int sample = 0, camera = 0;
  std::string image;
  int points = 0;
  std::string rejected;  // why it gave no points ("" when it gave some)
};

struct TrackedMarkers {
  io::MotionLog log;  // the poses with u_i, v_i of `corner` (with a board: no pixels)
  // All four corners of every detection (point = the corner, 0..3); with a board, every board
  // point found (point = its id).
  std::vector<io::PointObservation> corners;
  int images_read = 0, detections = 0;  // detections: images where the marker (board) was found
  std::vector<TrackedView> views;       // with a board: every image read, in order
  // With a board that a half turn maps onto itself: how the views' orders were decided, the
  // views that needed it, those renumbered (their ids the half turn's of the detector's) and
  // those dropped (TrackedView::rejected says why).
  struct HalfTurn {
    std::string method;
    int views = 0, renumbered = 0, dropped = 0;
  };
  std::optional<HalfTurn> half_turn;
};

// The vergence.tracking/1 summary of a board tracking (docs/formats.md): the board, the images
// read, the views that gave points and how many, the rejected ones and why. `board_file` names
// the board's file.
nlohmann::json TrackingSummary(const TrackedMarkers& tracked, const board::Board& board,
                               const std::string& board_file);

// `poses`: positions and orientations (a vergence.motions/1 file without u/v, or any CSV with
// x,y,z,qw,qx,qy,qz columns). Throws InputError for a bad option or an unreadable folder.
TrackedMarkers TrackMarkers(const io::MotionLog& poses, const std::string& image_dir,
                            const TrackMarkersOptions& options);

// The tables of an imported recording folder as TrackRecording reads them: import.json's
// cameras (vergence.import/1, their names in order: the log's columns) and images.csv's rows
// (columns row, camera and file at least; any others are not read) for a motions.csv of
// `num_samples` rows. Each image is a row of motions.csv, a camera of import.json and a file
// relative to the folder (not absolute, no ".." component), with its line in images.csv.
// Throws InputError naming `import_where` or `images_where` and the line.
struct RecordingImage {
  int sample = 0, camera = 0, line = 0;
  std::string file;
};
struct RecordingTables {
  std::vector<std::string> cameras;
  std::vector<RecordingImage> images;
};
RecordingTables ParseRecordingTables(const std::string& import_json,
                                     const std::string& import_where, const std::string& images_csv,
                                     const std::string& images_where, size_t num_samples);

// A folder written by recording::ImportRecording (docs/formats.md, "Imported recordings"):
// the poses of its motions.csv, the images its images.csv lists (row,camera,t,file; a file
// relative to the folder), the cameras in the order of import.json's "cameras" (the log's
// columns). options.num_cameras and options.pattern are not used (the folder says them).
// Throws InputError naming the file and line for a folder that is not an import.
TrackedMarkers TrackRecording(const std::string& folder, const TrackMarkersOptions& options);

}  // namespace vergence::calibration
