// Reading and writing logged robot motions in the `vergence.motions/1` CSV format
// (docs/formats.md).
//
// One row per sample; a header row names the columns; lines whose first non-blank
// character is '#' are comments (before or after the header). Columns, in any order:
// clang-format off
//   t                 seconds (optional; missing = the sample's 0-based index)
//   x, y, z           the tracked point (or, with orientations, the tool/flange origin) in W,
//                     metres
//   qw, qx, qy, qz    optional, all four or none: tool orientation in W (normalised on read;
//                     a norm off 1 by more than 1e-3 is an error)
//   u1, v1 .. uN, vN  pixel coordinates (raw, distorted) in camera i = 1..N; N is the largest i
//                     with a u_i column, and every u_i/v_i for i = 1..N must be present.
//                     An empty field or "nan" means "not tracked in camera i in this sample"
//                     (either of u_i, v_i missing: the observation is missing).
// clang-format on
// Extra columns are ignored. Every error throws InputError "FILE:LINE:COLUMN: column 'NAME'
// (field K): what was expected", COLUMN being the 1-based character position of the field.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace vergence::io {

inline constexpr const char* kMotionsFormat = "vergence.motions/1";

struct MotionSample {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // x, y, z in W (m)
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // tool in W (if logged)
  std::vector<std::optional<Eigen::Vector2d>> pixels;  // per camera; nullopt = not tracked
  int line = 0;                                        // 1-based line in the source (0: none)
};

struct MotionLog {
  int num_cameras = 0;
  bool has_orientations = false;
  std::vector<MotionSample> samples;
  std::string source;  // file name, for messages
};

struct MotionReadOptions {
  // Plans (robot motions without observations, e.g. simulate-log --plan) need no u/v columns.
  bool require_pixels = true;
  // A log without samples is an error unless this is set.
  bool allow_empty = false;
};

// Parses CSV text; `source` names the file in messages.
MotionLog ParseMotions(const std::string& text, const std::string& source,
                       const MotionReadOptions& options = {});

// Reads and parses a file.
MotionLog ReadMotions(const std::string& path, const MotionReadOptions& options = {});

// Serialises a log (header t,x,y,z[,qw,qx,qy,qz],u1,v1,...), each `comments` entry as a
// leading "# " line. Positions and quaternions with 9 digits after the point, pixels with 4,
// untracked observations as empty fields.
std::string MotionsToCsv(const MotionLog& log, const std::vector<std::string>& comments = {});

}  // namespace vergence::io

namespace vergence::io {

// Observations of several tracked points (e.g. the four corners of a marker), to use with the
// positions and orientations of a motion log: a header row, then `idx,cam,point_id,u,v` in any
// column order (extra columns ignored, '#' comments), where `idx` is the 0-based row of the
// sample in the log, `cam` the 0-based camera and `point_id` a 0-based point number.
struct PointObservation {
  int sample = 0, camera = 0, point = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  int line = 0;
};

// Parses the CSV; errors name FILE:LINE:COLUMN like ParseMotions. `num_samples` and
// `num_cameras` bound idx and cam (values outside are errors).
std::vector<PointObservation> ParsePointObservations(const std::string& text,
                                                     const std::string& source, int num_samples,
                                                     int num_cameras);
std::vector<PointObservation> ReadPointObservations(const std::string& path, int num_samples,
                                                    int num_cameras);

}  // namespace vergence::io
