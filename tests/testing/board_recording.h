// A simulated board recording for the calibration of whole recordings (tests and the large-log
// benchmark): a ChArUco board on the tool of a rig of 1280 × 720 cameras 1 m from the
// workspace at the designed poses of a board recording (calibration::DesignBoardPoses: the
// board over the cameras' common field of view and a range of distances, tilted by up to 45°
// from facing them, seen whole by every camera), each board point projected through the true
// rig (geometry::ProjectPixel, independent of the calibration's model) with Gaussian pixel
// noise: calibration::SimulateBoardOnTool with this rig, board and pose on the tool.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"

namespace vergence::testing {

struct BoardRecording {
  geometry::Rig truth;                             // the true rig
  board::Board board;                              // the 7 × 5 ChArUco, 35 mm squares
  Eigen::Isometry3d tool_from_board;               // its true pose on the tool
  io::MotionLog log;                               // the robot poses (no pixels)
  std::vector<io::PointObservation> observations;  // point = the board point's id
};

// `poses` tool poses seen by `cameras` cameras (1 to 3: left, right, and one above them).
BoardRecording SimulateBoardRecording(int poses, int cameras, double noise_px, uint64_t seed);

// The points CSV (idx,cam,point_id,u,v) that track-markers --board writes.
std::string PointObservationsCsv(const std::vector<io::PointObservation>& observations);

}  // namespace vergence::testing
