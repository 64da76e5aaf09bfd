// The robot's tool trajectory at its own rate: `robot.csv` as import-recording writes it
// (docs/formats.md, "The output folder"): a header naming t,x,y,z,qw,qx,qy,qz (any order, extra
// columns ignored), one row per robot sample, `t` seconds on the clock of the log's `t`, `x,y,z`
// the tool origin in W (m), `qw..qz` the tool orientation in W (a unit quaternion, norm within
// 1e-3, normalised). Stamps must increase strictly. Calibration's clock offset interpolates it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace vergence::io {

struct Trajectory {
  std::vector<double> t;                         // s, strictly increasing
  std::vector<Eigen::Vector3d> positions;        // tool origin in W (m)
  std::vector<Eigen::Quaterniond> orientations;  // tool in W
  std::vector<int> lines;                        // 1-based line of each row in `source`
  std::string source;                            // file name for messages
};

// Parses robot.csv text; `source` names it in messages (file, line, field). At least two
// rows. Throws InputError for a missing column, a field that is not a finite number, a
// quaternion that is not a unit one and a stamp that does not increase.
Trajectory ParseTrajectoryCsv(const std::string& text, const std::string& source);
Trajectory ReadTrajectoryCsv(const std::string& path);

// robot.csv text: the header, then one row per sample (t with 9 decimals, the pose with 12).
std::string TrajectoryToCsv(const Trajectory& trajectory);

}  // namespace vergence::io
