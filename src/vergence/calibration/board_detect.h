// A calibration board's points in one image, with their ids (board/board.h): ChArUco by
// OpenCV's marker detection, refinement of missed markers and ChArUco interpolation;
// checkerboards by findChessboardCornersSB; circle grids by findCirclesGrid (its grid of the
// blobs' neighbours, then its clustering where that finds none that fits); AprilTag grids by
// libapriltag with the tag corners refined to sub-pixel (cornerSubPix; a tag with a corner too
// near the image's border for its refinement window is left out). A ChArUco or AprilTag board
// seen in part gives the points it shows; the grid detectors need the whole board.
//
// Ordering. A grid detector numbers the points it finds in one of the orders that map the grid
// onto itself (a half turn, a mirror). The detection keeps the orders whose homography from
// the board fits the points (RMS under a tenth of the grid step, every point within a fifth of
// it), that show the board's front
// (z towards the camera) and, for a checkerboard, whose corner squares have the board's
// colours. One order left: the points get the board's ids in it. More than one (a board that a
// half turn maps onto itself: a checkerboard with cols + rows even, a symmetric circle grid, an
// asymmetric grid with an even number of rows): the view is rejected as ambiguous, never
// numbered by guess, unless the caller asks for the points in one of the two orders
// (keep_half_turn) to decide it from more than one image (half_turn.h: the robot poses).
// Square grids, which a quarter turn also maps onto themselves, are rejected.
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
  // With keep_half_turn, for a board a half turn maps onto itself: the ids are those of one of
  // the two orders, and the other (each id the half turn's, HalfTurnPartners) fits as well.
  bool half_turn = false;
};

struct BoardDetectOptions {
  int min_points = 4;  // fewer found: the view is rejected ("too few points")
  // A view whose only ambiguity is a half turn gives its points in one order with
  // BoardDetection::half_turn set, instead of being rejected.
  bool keep_half_turn = false;
};

// Detects `board` in the 8-bit grey `image`; `source` names the image in messages. Throws
// InputError about the parameter "legacy" (the board's field) when the ChArUco markers found sit
// where the other ChArUco layout puts them, not where the board's does: the board file does not
// match the images.
BoardDetection DetectBoard(const board::Board& board, const imaging::Image& image,
                           const BoardDetectOptions& options, const std::string& source);

}  // namespace vergence::calibration
