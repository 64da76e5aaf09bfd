// A recording (MCAP, rosbag2, ROS 1 bag, or an image folder) to a motion-log folder: the tool
// pose in the base frame at each image's stamp, the images as files, the cameras' intrinsics
// and a report of what was read, kept, dropped and ignored (docs/formats.md, "Imported
// recordings"). The pixels are left to marker tracking (calibration/track_markers.h,
// TrackRecording).
//
// The output folder is written whole or not at all, by the one writer of import folders
// (import_folder.h): into a temporary sibling folder, renamed onto the destination at the end;
// a destination that exists must be empty or a previous import (it holds an import.json of
// format vergence.import/1), which is then replaced.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/recording/import_folder.h"
#include "vergence/recording/messages.h"

namespace vergence::recording {

struct CameraSpec {
  std::string name;
  std::string image_topic;
  std::string info_topic;  // empty: the CameraInfo beside the image topic, if there is one
};

// "left=/left/image_raw,/left/camera_info" (the info topic optional). Throws InputError
// naming `field`.
CameraSpec ParseCameraSpec(const std::string& text, const std::string& field = "camera");

// The camera name of an image topic without a camera spec: the topic's namespace with '/'
// between its parts replaced by '_' ("/left/image_raw" -> "left", "/stereo/left/image" ->
// "stereo_left"), or the last name component where there is no namespace ("/image" ->
// "image").
std::string CameraNameForTopic(const std::string& topic);

// The CameraInfo topic beside an image topic: its namespace + "/camera_info".
std::string InfoTopicBeside(const std::string& image_topic);

struct ImportOptions {
  std::string base_frame, tool_frame;  // the tf frames (required without pose_topic)
  std::vector<CameraSpec> cameras;     // empty: every Image / CompressedImage topic
  std::string pose_topic;              // PoseStamped or TransformStamped instead of tf
  // A window in seconds relative to the recording's first message (its log time; for an
  // image folder the earliest stamp of its poses and images), compared with each image's
  // log time (an image folder: its stamp).
  std::optional<double> start, end;
  int every = 1;             // keep every Nth image of each camera (after the window)
  double max_tf_gap = 0.05;  // s: an image further from the robot data on either side drops
  bool allow_truncated = false;
  void Check() const;  // throws InputError naming the field
};

struct ImportSummary {
  std::string kind;  // the input's kind ("mcap", ..., "image-folder")
  int rows = 0;      // motions.csv rows
  int images_kept = 0, images_dropped = 0;
  int robot_samples = 0;
  bool intrinsics = false;  // intrinsics.json written
  std::vector<Notice> notices;
  nlohmann::json report;  // import.json
};

// Imports `input` into the folder `output_dir` (see above). Throws InputError (nothing left
// at output_dir, no temporary folder left) for bad input: a missing topic (the topics the
// file has, the nearest suggested), a tool frame not reachable from the base (the frames
// connected to it), an unknown image encoding, stamps going backwards (the topic and byte
// offset), no image that could be posed.
ImportSummary ImportRecording(const std::string& input, const std::string& output_dir,
                              const ImportOptions& options);

// A calibration's camera–robot clock offset written back into an import's document (the
// import.json that `text` holds, named `source` in errors): each camera at a position of
// `cameras` (0-based, the order of its "cameras", which is the motion log's camera order that
// marker tracking keeps) gets "time_offset": {"s": offset_s, "std_s": std_s (null where not
// finite: an offset given, not estimated), "mode": `mode`, "rig": `rig`}, replacing an earlier
// one; every other field is kept as it is. Throws InputError for a document that is not
// vergence.import/1 or a camera position it does not have.
nlohmann::json ImportWithTimeOffset(const std::string& text, const std::string& source,
                                    const std::vector<int>& cameras, double offset_s, double std_s,
                                    const std::string& mode, const std::string& rig);

// --- parts, for tests ---

// Groups images by stamp into rows: images are taken in stamp order, and an image joins the
// current row when the row has no image of its camera yet and its stamp is closer than
// `tolerance_ns` to the row's first; otherwise it starts a row. Returns, per row, the indices
// into `stamps` (camera[i], stamps[i]).
std::vector<std::vector<int>> GroupByStamp(const std::vector<int>& camera,
                                           const std::vector<std::int64_t>& stamps,
                                           std::int64_t tolerance_ns);

// A CameraInfo as a vergence.rig/1 camera (name, image_size, K, distortion in OpenCV order):
// plumb_bob (5 coefficients) and rational_polynomial (8); throws InputError naming the
// camera for another model (equidistant: a fisheye model vergence does not have).
nlohmann::json CameraInfoToRigCamera(const CameraInfo& info, const std::string& camera,
                                     const std::string& where);

}  // namespace vergence::recording
