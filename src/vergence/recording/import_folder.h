// The folder of an imported recording (docs/formats.md, "The output folder"), written by one
// writer: import-recording (import.h) and the rendered board recordings of simulate-log --board
// both go through it, and track-markers --recording (calibration/track_markers.h) reads it.
//
//   motions.csv      vergence.motions/1: a row per trigger, t in seconds from the origin (9
//                    decimals), the tool pose in the base (12 decimals), u_i, v_i empty
//   images.csv       row,camera,t,file: each image's row, camera name, own stamp and file
//   images/CAMERA/NNNNNN.EXT   NNNNNN the row
//   robot.csv        t,x,y,z,qw,qx,qy,qz: the tool pose at the robot data's own stamps
//   intrinsics.json  an intrinsics-only vergence.rig/1, when every camera has intrinsics
//   import.json      vergence.import/1, written last
//
// Whole or not at all: the files go into a temporary sibling folder, renamed onto the
// destination by Commit(); a destination that exists must be empty or a previous import (an
// import.json of format vergence.import/1), which is then replaced. A writer destroyed without
// Commit() removes its temporary folder.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/recording/tf_tree.h"

namespace vergence::recording {

inline constexpr const char* kImportFormat = "vergence.import/1";

// One row of motions.csv (or robot.csv): its stamp and the tool pose in the base frame.
struct FolderRow {
  std::int64_t t_ns = 0;
  RigidPose pose;
};

// One image of a row: its camera (index into the cameras), its own stamp and its file, relative
// to the folder (ImportFolderWriter::ImageFile).
struct RowImage {
  int row = 0, camera = 0;
  std::int64_t t_ns = 0;
  std::string file;
};

class ImportFolderWriter {
 public:
  // Checks `dest` (see above; InputError naming it otherwise) and creates the temporary folder.
  explicit ImportFolderWriter(const std::string& dest);
  ~ImportFolderWriter();
  ImportFolderWriter(const ImportFolderWriter&) = delete;
  ImportFolderWriter& operator=(const ImportFolderWriter&) = delete;

  // A path inside the temporary folder.
  std::string operator/(const std::string& rel) const;

  // "images/CAMERA/NNNNNN.EXT": the file of a camera's image in `row`.
  static std::string ImageFile(const std::string& camera, size_t row, const std::string& ext);

  // Writes `bytes` to `rel` (its folders created).
  void WriteFile(const std::string& rel, std::string_view bytes) const;

  // motions.csv and images.csv. `source` says where the poses come from (the file's first
  // comment: "vergence.motions/1 SOURCE: the tool pose in 'BASE' at each image stamp, ...");
  // `cameras` are the log's columns in order; every t is relative to `origin_ns`.
  void WriteMotions(const std::string& source, const std::string& base_frame,
                    const std::vector<std::string>& cameras, const std::vector<FolderRow>& rows,
                    const std::vector<RowImage>& images, std::int64_t origin_ns) const;

  // robot.csv from the robot's samples (t relative to `origin_ns`).
  void WriteRobot(const std::vector<FolderRow>& samples, std::int64_t origin_ns) const;

  // intrinsics.json: a vergence.rig/1 of these cameras (each name, image_size, K, distortion).
  void WriteIntrinsics(const nlohmann::json& cameras) const;

  // Writes import.json (`report`, of format kImportFormat) and renames the folder onto the
  // destination.
  void Commit(const nlohmann::json& report);

 private:
  std::string dest_, path_;
  bool committed_ = false;
};

// A recording made without a container (a simulated one): its poses, cameras and how to get
// each camera's image of each row, written as an import folder.
struct FolderRecording {
  std::string input, kind;   // import.json's input: what the recording was made from, its kind
  std::string source;        // motions.csv's first comment (ImportFolderWriter::WriteMotions)
  std::string robot_source;  // import.json's robot.source
  std::string base_frame = "base", tool_frame = "tool";
  std::vector<std::string> cameras;  // names, the log's columns in order
  // vergence.rig/1 cameras (name, image_size, K, distortion) for intrinsics.json; null: none.
  nlohmann::json intrinsics;
  // The rows, stamps increasing; the robot still at each (robot.csv holds the same poses) and
  // every image stamped at its row.
  std::vector<FolderRow> rows;
};

// Writes `recording` into the folder `dest` (ImportFolderWriter), each image from `image(row,
// camera, &ext)`: its encoded bytes and extension ("png", "jpg"), none when empty. Returns
// import.json. Throws InputError for a destination that cannot be written or replaced, a recording
// without rows, cameras or images, a camera named twice or with a name that cannot be a folder's,
// or stamps that do not increase.
nlohmann::json WriteFolderRecording(
    const std::string& dest, const FolderRecording& recording,
    const std::function<std::vector<std::uint8_t>(int row, int camera, std::string* ext)>& image);

}  // namespace vergence::recording
