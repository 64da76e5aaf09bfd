// A board to print: an SVG at exact physical scale (one user unit = 1 mm) and a raster image at
// a resolution in dots per inch, both of the same page: the pattern inside a white margin
// (PageMargin). The marker and tag cells come from the dictionaries themselves (dictionary.h).
#pragma once

#include <Eigen/Core>
#include <string>

#include "vergence/board/board.h"
#include "vergence/imaging/image_file.h"

namespace vergence::board {

// The white margin around the pattern on the page: the larger of 10 mm and half a square.
double PageMargin(const Board& board);
// The page's width and height in metres: the pattern and its margin on every side.
Eigen::Vector2d PageSize(const Board& board);

// The SVG document: width and height in mm (the page), viewBox in mm, the pattern as black
// rectangles and circles on white, and the board's parameters (Describe) and page size in the
// bottom-left corner of the margin.
std::string BoardSvg(const Board& board);

// The page as an 8-bit grey image at `dpi` dots per inch: round(page size x dpi / 25.4 mm)
// pixels, each the exact share of it the pattern leaves white (rectangles exactly, circles to
// 1/256 of a pixel). No text. Throws InputError (field "dpi") outside 10..2400 dpi or for an
// image of more than 400 megapixels.
imaging::Image BoardImage(const Board& board, double dpi);

// Where a board-frame point lies in BoardImage(board, dpi), in OpenCV's pixel coordinates
// (the centre of the top-left pixel is (0, 0)).
Eigen::Vector2d PixelOf(const Board& board, double dpi, const Eigen::Vector3d& point);

}  // namespace vergence::board
