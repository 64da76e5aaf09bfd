// Image-folder recordings (no ROS): the robot's tool poses in `IN/poses.csv` and each camera's
// images in a folder of its own, named by their stamps in nanoseconds (as Kalibr's bag creator
// expects), or listed in `IN/images.csv` (docs/formats.md, "Image-folder recordings").
//
//   poses.csv    t,x,y,z,qw,qx,qy,qz (columns by name, any order, extra columns ignored):
//                t seconds (read exactly to the nanosecond), the tool in the base (m), a unit
//                quaternion (norm within 1e-3; normalised)
//   CAMERA/NNNNNNNNNNNNNNNNNNN.png|jpg   an image of camera CAMERA at NNN ns
//   images.csv   t,camera,file (instead of the camera folders): t seconds, file relative to IN
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vergence/recording/tf_tree.h"

namespace vergence::recording {

struct FolderPose {
  std::int64_t t_ns = 0;
  RigidPose pose;
  int line = 0;
};

struct FolderImage {
  std::int64_t t_ns = 0;
  std::string camera;
  std::string path;   // the file (IN joined with its name)
  std::string where;  // "IN/images.csv:LINE" or the file, for messages
};

struct ImageFolder {
  std::vector<FolderPose> poses;     // in file order
  std::vector<FolderImage> images;   // by camera, then stamp
  std::vector<std::string> cameras;  // sorted
};

// Seconds written as a decimal ("1700000000.123456789", "-0.5", "12") to integer
// nanoseconds, exactly for up to 9 digits after the point (more are rounded); exponent forms
// ("1.7e9") go through a double. False for anything else or beyond +-9.2e9 s.
bool ParseSecondsToNs(const std::string& text, std::int64_t* ns);

// poses.csv / images.csv text; `source` names the file in messages ("FILE:LINE:COLUMN: column
// 'NAME': what was expected"). Throw InputError; an empty table is an error.
std::vector<FolderPose> ParseFolderPoses(const std::string& text, const std::string& source);
std::vector<FolderImage> ParseFolderImages(const std::string& text, const std::string& source,
                                           const std::string& folder);

// True for a folder with a poses.csv (and no rosbag2 metadata.yaml).
bool IsImageFolder(const std::string& path);

// Reads the folder's tables and lists its images. Throws InputError naming the file.
ImageFolder ReadImageFolder(const std::string& path);

}  // namespace vergence::recording
