// A calibration board's points in one image, with their ids (board/board.h): ChArUco by
// OpenCV's marker detection, refinement of missed markers and ChArUco interpolation;
// checkerboards by findChessboardCornersSB; circle grids by findCirclesGrid; AprilTag grids by
// libapriltag with the tag corners refined to sub-pixel (cornerSubPix). A ChArUco or AprilTag
// board seen in part gives the points it shows; the grid detectors need the whole board.
//
// Ordering. A grid detector numbers the points it finds in one of the orders that map the grid
// onto itself (a half turn, a mirror). The detection keeps the orders whose homography from
// the board fits the points (RMS under a tenth of the grid step), that show the board's front
// (z towards the camera) and, for a checkerboard, whose corner squares have the board's
// colours. One order left: the points get the board's ids in it. More than one (a board that a
// half turn maps onto itself: a checkerboard with cols + rows even, a symmetric circle grid, an
// asymmetric grid with an even number of rows): the view is rejected as ambiguous, never
// numbered by guess. (The robot pose is not used: before calibration there is no camera model
// to predict the board's orientation in the image.)
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/imaging/image_file.h"

namespace vergence::calibration {

struct BoardDetection {
  std::vector<int> ids;                 // board point ids, ascending
  std::vector<Eigen::Vector2d> pixels;  // OpenCV pixel coordinates (top-left pixel centre 0, 0)
  std::string rejected;                 // why the view gives no points ("" when it gives some)
};

struct BoardDetectOptions {
  int min_points = 4;  // fewer found: the view is rejected ("too few points")
};

// Detects `board` in the 8-bit grey `image`; `source` names the image in messages. Throws
// InputError about the parameter "legacy" (the board's field) when the ChArUco markers found sit
// where the other ChArUco layout puts them, not where the board's does: the board file does not
// match the images.
BoardDetection DetectBoard(const board::Board& board, const imaging::Image& image,
                           const BoardDetectOptions& options, const std::string& source);

}  // namespace vergence::calibration
