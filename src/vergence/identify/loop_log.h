// A recorded run of the servo loop: per frame its time stamp, the velocity command issued at
// that frame and the measured robot point (method, "The loop identified from a recorded run").
//
// Two CSV layouts are read, told apart by their header:
//   servo      the trajectory `vergence servo --csv` writes (t, x, y, z, x_hat, y_hat, z_hat,
//              ..., ux, uy, uz, measured): the command is ux, uy, uz and the measured point
//              x_hat, y_hat, z_hat (the controller's triangulated robot point; empty where the
//              frame had no measurement);
//   generic    t, u_x, u_y, u_z, r_x, r_y, r_z (other columns ignored): t in s, u in m/s, r
//              in m; r may be empty on a frame without a measurement.
// Time stamps must increase strictly; every other check (period, excitation) belongs to the
// identification, which names the line through `line`.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vergence/sim/servo_loop.h"

namespace vergence::identify {

struct LoopLog {
  std::string source;              // file name, for messages
  std::string layout;              // "servo" or "generic"
  std::vector<double> t;           // s, strictly increasing
  std::vector<Eigen::Vector3d> u;  // command issued at the frame (m/s)
  std::vector<Eigen::Vector3d> r;  // measured point (m), NaN where not measured
  std::vector<int> line;           // 1-based line of each frame in the file
};

// Parses CSV text (`source` names it in errors). Throws InputError naming the line and
// column: a missing column, a field that is not a number, stamps that do not increase.
LoopLog ParseLoopLogCsv(const std::string& text, const std::string& source);
LoopLog ReadLoopLogCsv(const std::string& path);

// The run of the simulator (recorded: ServoOptions::record) as a recorded run: per frame its time,
// the command issued and the robot's true position (the servo CSV's x, y, z).
LoopLog LoopLogOfRun(const sim::ServoSummary& run, const std::string& source);

}  // namespace vergence::identify
