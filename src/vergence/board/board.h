// Calibration boards: ChArUco, checkerboards, symmetric and asymmetric circle grids and
// AprilTag grids (Kalibr's aprilgrid), as one model that generation, detection and calibration
// share: the board's parameters and every point a detector reports, with its id and its
// coordinates in the board frame (docs/formats.md, "Boards").
//
// The board frame: origin at the bottom-left corner of the pattern as printed (the outer corner
// of the bottom-left square of a ChArUco or checkerboard, of the bottom-left tag of an AprilTag
// grid, of the half-step cell around the bottom-left circle of a circle grid), x to the right,
// y up, z out of the board towards the viewer; metres.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace vergence::board {

enum class BoardType { kCharuco, kCheckerboard, kCircles, kAsymmetricCircles, kAprilTagGrid };

// "charuco", "checkerboard", "circles", "asymmetric-circles", "apriltag-grid".
const std::vector<std::string>& BoardTypeNames();
std::string BoardTypeName(BoardType type);

// What a board is made from (the fields of vergence board's options). Sizes in metres.
//   charuco, checkerboard: cols x rows squares of side `square`; ChArUco markers of side
//     `marker` (default 0.75 square) in the white squares, from ArUco `dictionary`
//     (OpenCV's names, default 4X4_50), ids from `first_id`; `legacy`: the ChArUco layout of
//     OpenCV before 4.6 (for an even number of rows the top-left square is white and holds
//     the first marker; later versions always start with a black square).
//   circles: cols x rows circles `square` apart (centre to centre), of diameter `marker`
//     (default 0.5 square).
//   asymmetric-circles: OpenCV's asymmetric grid: rows of cols circles 2 square apart, each
//     row shifted by one square against the one above and `square` below it; diameter
//     `marker` (default 0.5 square).
//   apriltag-grid: cols x rows AprilTags (Kalibr's tagCols x tagRows) of side `square`
//     (tagSize: the black square), `spacing` x square apart (tagSpacing, default 0.3),
//     family `dictionary` (tag36h11, the default, or tag25h9), tag ids from `first_id`.
struct BoardOptions {
  std::string type;
  int cols = 0, rows = 0;
  double square = 0;
  double marker = 0;       // 0: the type's default
  double spacing = 0;      // 0: the type's default (apriltag-grid only)
  std::string dictionary;  // "": the type's default
  int first_id = 0;
  bool legacy = false;
};

struct BoardPoint {
  int id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // board frame, metres
};

// A square marker or tag: its id and its four outer corners in the board frame, in the order
// the detector reports them (ArUco: top-left, top-right, bottom-right, bottom-left as seen;
// AprilTag: bottom-left, bottom-right, top-right, top-left).
struct BoardMarker {
  int id = 0;
  std::array<Eigen::Vector3d, 4> corners;
};

struct Board {
  BoardType type = BoardType::kCharuco;
  int cols = 0, rows = 0;
  double square = 0, marker = 0, spacing = 0;
  std::string dictionary;  // "" for checkerboards and circle grids
  int first_id = 0;
  bool legacy = false;
  double width = 0, height = 0;      // the pattern's extent: x in [0, width], y in [0, height]
  std::vector<BoardPoint> points;    // every point a detector reports, ids ascending
  std::vector<BoardMarker> markers;  // ChArUco markers, AprilTags; empty for the others
  // The index in `points` of the point with this id, or -1.
  int PointIndex(int id) const;
};

// The board of these options. Throws InputError naming the field for options that make no
// board (a size below the type's minimum, a marker that does not fit its square, a dictionary
// with too few markers for the board, an unknown type or dictionary).
Board MakeBoard(const BoardOptions& options);

// The options that make `board` again (MakeBoard(OptionsOf(b)) has b's points).
BoardOptions OptionsOf(const Board& board);

// Whether a half turn maps the board's points and colours onto themselves, so that no image
// tells which end is which: a checkerboard with cols + rows even, a symmetric circle grid, an
// asymmetric one with an even number of rows. (ChArUco and AprilTag grids never: their markers
// carry ids.)
bool HalfTurnSymmetric(const Board& board);

// One line of the board's parameters ("charuco 7x5, square 35 mm, marker 26 mm, 4X4_50,
// first id 0"): printed on the board and written into the files that name it.
std::string Describe(const Board& board);

}  // namespace vergence::board
