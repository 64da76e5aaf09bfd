// A board to print: an SVG at exact physical scale (one user unit = 1 mm) and a raster image at
// a resolution in dots per inch, both of the same page: the pattern inside a white margin
// (PageMargin). The marker and tag cells come from the dictionaries themselves (dictionary.h).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/imaging/image_file.h"
#include "vergence/imaging/render.h"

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

// The printed page as the texture of a plane (imaging/render.h) in board coordinates (metres,
// x right, y up, the board frame of board.h): the pattern's shapes (the same rectangles and
// circles as BoardSvg and BoardImage) in `black`, the rest of the page, margin included, in
// `white`. A grid of square buckets (half the smallest shape's size, at most 2^22 of them) over
// the page records which buckets lie wholly inside a shape, touch none or meet an edge, so that
// Radiance tests only the shapes of its bucket and Uniform answers from the buckets alone.
class BoardTexture : public imaging::PlaneTexture {
 public:
  BoardTexture(const Board& board, float black, float white);
  Eigen::Vector4d Extent() const override;
  float Radiance(double x, double y) const override;
  bool Uniform(double x0, double y0, double x1, double y1, float* value) const override;

 private:
  struct Shape {
    bool circle;
    double a, b, c, d;  // rectangle x0, y0, x1, y1; circle cx, cy, r, r^2 (page metres)
  };
  enum class Bucket : uint8_t { kEmpty, kFull, kEdge };
  bool Inside(const Shape& s, double px, double py) const;
  int BucketX(double px) const;
  int BucketY(double py) const;

  double margin_, height_;
  Eigen::Vector4d extent_;
  float black_, white_;
  std::vector<Shape> shapes_;
  double bucket_m_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<Bucket> state_;
  std::vector<std::vector<int>> edges_;  // per bucket, the shapes meeting it (kEdge only)
};

}  // namespace vergence::board
