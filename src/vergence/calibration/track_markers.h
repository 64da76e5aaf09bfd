// A motion log from recorded images and robot poses: one ArUco marker on the tool, detected in
// every camera's image of every pose with OpenCV's aruco module (docs/method.md, "The real
// recording").
//
// Images are found by a pattern with "{N}" (the 0-based pose number, zero-padded to the number
// of N's, e.g. "{NN}" -> 07) and "{C}" (the 0-based camera number), relative to a folder:
// "pose{NN}_cam{C}.jpg" for data/real. A missing image or a marker not found is "not tracked".
#pragma once

#include <string>
#include <vector>

#include "vergence/io/motions_csv.h"

namespace vergence::calibration {

// The ArUco dictionaries by OpenCV's names ("4X4_50" .. "7X7_1000", "ARUCO_ORIGINAL").
std::vector<std::string> MarkerDictionaries();

struct TrackMarkersOptions {
  std::string dictionary = "4X4_50";  // 4X4_50 .. 7X7_1000, ARUCO_ORIGINAL (OpenCV names)
  int marker_id = 0;
  int corner = 0;  // 0..3, OpenCV's corner order (clockwise from top left), the log's point
  int num_cameras = 1;
  std::string pattern = "pose{NN}_cam{C}.jpg";
  bool subpixel = true;   // CORNER_REFINE_SUBPIX
  bool progress = false;  // a progress line over the poses on a terminal (util/progress.h)
  void Check() const;     // throws InputError
};

struct TrackedMarkers {
  io::MotionLog log;                          // the poses with u_i, v_i of `corner`
  std::vector<io::PointObservation> corners;  // all four corners of every detection
  int images_read = 0, detections = 0;
};

// `poses`: positions and orientations (a vergence.motions/1 file without u/v, or any CSV with
// x,y,z,qw,qx,qy,qz columns). Throws InputError for a bad option or an unreadable folder.
TrackedMarkers TrackMarkers(const io::MotionLog& poses, const std::string& image_dir,
                            const TrackMarkersOptions& options);

// A folder written by recording::ImportRecording (docs/formats.md, "Imported recordings"):
// the poses of its motions.csv, the images its images.csv lists (row,camera,t,file; a file
// relative to the folder), the cameras in the order of import.json's "cameras" (the log's
// columns). options.num_cameras and options.pattern are not used (the folder says them).
// Throws InputError naming the file and line for a folder that is not an import.
TrackedMarkers TrackRecording(const std::string& folder, const TrackMarkersOptions& options);

}  // namespace vergence::calibration
