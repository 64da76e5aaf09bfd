#include "vergence/board/board.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vergence/board/dictionary.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::board {
namespace {

const char* DefaultDictionary(BoardType type) {
  switch (type) {
    case BoardType::kCharuco:
      return "4X4_50";
    case BoardType::kAprilTagGrid:
      return "tag36h11";
    default:
      return "";
  }
}

bool HasMarkers(BoardType type) {
  return type == BoardType::kCharuco || type == BoardType::kAprilTagGrid;
}

// The squares of a ChArUco board that hold a marker: (x, y) with y counted from the top row,
// OpenCV's order (row by row from the top, left to right). OpenCV from 4.6 leaves the top-left
// square black; the legacy layout (before 4.6) starts with a white square when the number of
// rows is even (CharucoBoard::setLegacyPattern in OpenCV 4.7 and later).
bool CharucoMarkerSquare(int x, int y, int rows, bool legacy) {
  if (legacy && rows % 2 == 0) return (y + 1) % 2 != x % 2;
  return y % 2 != x % 2;
}

int MarkerCount(const Board& b) {
  if (b.type == BoardType::kAprilTagGrid) return b.cols * b.rows;
  int n = 0;
  for (int y = 0; y < b.rows; ++y) {
    for (int x = 0; x < b.cols; ++x) n += CharucoMarkerSquare(x, y, b.rows, b.legacy) ? 1 : 0;
  }
  return n;
}

// A point given in the printed page's orientation (x right, y down from the pattern's top-left
// corner) in the board frame.
Eigen::Vector3d FromTop(const Board& b, double x, double y_down) {
  return {x, b.height - y_down, 0.0};
}

void AddCharuco(Board* b) {
  const double s = b->square;
  for (int y = 0; y + 1 < b->rows; ++y) {
    for (int x = 0; x + 1 < b->cols; ++x) {
      b->points.push_back({y * (b->cols - 1) + x, FromTop(*b, (x + 1) * s, (y + 1) * s)});
    }
  }
  if (b->type != BoardType::kCharuco) return;
  const double d = (s - b->marker) / 2, m = b->marker;
  int next = b->first_id;
  for (int y = 0; y < b->rows; ++y) {
    for (int x = 0; x < b->cols; ++x) {
      if (!CharucoMarkerSquare(x, y, b->rows, b->legacy)) continue;
      const double x0 = x * s + d, y0 = y * s + d;
      b->markers.push_back({next++,
                            {FromTop(*b, x0, y0), FromTop(*b, x0 + m, y0),
                             FromTop(*b, x0 + m, y0 + m), FromTop(*b, x0, y0 + m)}});
    }
  }
}

void AddCircles(Board* b) {
  const double s = b->square;
  const bool asym = b->type == BoardType::kAsymmetricCircles;
  for (int r = 0; r < b->rows; ++r) {
    for (int c = 0; c < b->cols; ++c) {
      const double x = asym ? (2 * c + r % 2 + 0.5) * s : (c + 0.5) * s;
      b->points.push_back({r * b->cols + c, FromTop(*b, x, (r + 0.5) * s)});
    }
  }
}

// Kalibr's aprilgrid: tag i in column i % cols and row i / cols counted from the bottom; its
// corners are points of a (2 cols) x (2 rows) grid numbered row by row from the bottom left,
// and a tag's corners (bottom-left, bottom-right, top-right, top-left) are grid points
// base, base + 1, base + 2 cols + 1, base + 2 cols with base = 4 cols (i / cols) + 2 (i % cols).
void AddAprilGrid(Board* b) {
  const double s = b->square, step = (1 + b->spacing) * s;
  const int cols2 = 2 * b->cols;
  for (int r = 0; r < 2 * b->rows; ++r) {
    for (int c = 0; c < cols2; ++c) {
      b->points.push_back(
          {r * cols2 + c, {(c / 2) * step + (c % 2) * s, (r / 2) * step + (r % 2) * s, 0.0}});
    }
  }
  for (int i = 0; i < b->cols * b->rows; ++i) {
    const int base = 4 * b->cols * (i / b->cols) + 2 * (i % b->cols);
    b->markers.push_back(
        {b->first_id + i,
         {b->points[base].position, b->points[base + 1].position,
          b->points[base + cols2 + 1].position, b->points[base + cols2].position}});
  }
}

std::string Millimetres(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g mm", metres * 1000);
  return text;
}

}  // namespace

const std::vector<std::string>& BoardTypeNames() {
  static const std::vector<std::string> names = {"charuco", "checkerboard", "circles",
                                                 "asymmetric-circles", "apriltag-grid"};
  return names;
}

std::string BoardTypeName(BoardType type) { return BoardTypeNames()[static_cast<int>(type)]; }

int Board::PointIndex(int id) const {
  const auto it = std::lower_bound(points.begin(), points.end(), id,
                                   [](const BoardPoint& p, int v) { return p.id < v; });
  return it != points.end() && it->id == id ? static_cast<int>(it - points.begin()) : -1;
}

Board MakeBoard(const BoardOptions& o) {
  Board b;
  b.type = static_cast<BoardType>(util::ParseChoice("type", o.type, BoardTypeNames()));
  const bool squares = b.type == BoardType::kCharuco || b.type == BoardType::kCheckerboard;
  const int min_size = squares ? 2 : b.type == BoardType::kAprilTagGrid ? 1 : 2;
  Require(o.cols >= min_size && o.rows >= min_size && (squares ? o.cols * o.rows >= 6 : true),
          Parameter{"size"},
          "expected at least " + std::to_string(min_size) + "x" + std::to_string(min_size) +
              (squares                              ? " squares (and 6 in all)"
               : b.type == BoardType::kAprilTagGrid ? " tag"
                                                    : " circles") +
              ", got " + std::to_string(o.cols) + "x" + std::to_string(o.rows));
  Require(o.cols <= 1000 && o.rows <= 1000, Parameter{"size"},
          "expected at most 1000 in each direction, got " + std::to_string(o.cols) + "x" +
              std::to_string(o.rows));
  Require(std::isfinite(o.square) && o.square > 0 && o.square <= 10, Parameter{"square"},
          "expected a length in metres in (0, 10], got " + std::to_string(o.square));
  b.cols = o.cols;
  b.rows = o.rows;
  b.square = o.square;
  b.first_id = o.first_id;
  b.legacy = o.legacy;
  Require(!o.legacy || b.type == BoardType::kCharuco, Parameter{"legacy"},
          "only a ChArUco board has a legacy layout");
  Require(std::isfinite(o.marker) && o.marker >= 0, Parameter{"marker"},
          "expected a length in metres, got " + std::to_string(o.marker));
  Require(std::isfinite(o.spacing) && o.spacing >= 0, Parameter{"spacing"},
          "expected a ratio >= 0, got " + std::to_string(o.spacing));
  Require(o.spacing == 0 || b.type == BoardType::kAprilTagGrid, Parameter{"spacing"},
          "only an AprilTag grid has a tag spacing");
  switch (b.type) {
    case BoardType::kCharuco:
      b.marker = o.marker > 0 ? o.marker : 0.75 * o.square;
      Require(b.marker < o.square, Parameter{"marker"},
              "the marker must be smaller than the square (" + Millimetres(o.square) + "), got " +
                  Millimetres(b.marker));
      break;
    case BoardType::kCheckerboard:
    case BoardType::kAprilTagGrid:
      Require(o.marker == 0, Parameter{"marker"},
              "a " + BoardTypeName(b.type) + " has no marker size" +
                  (b.type == BoardType::kAprilTagGrid ? " (the tag size is the square)" : ""));
      break;
    case BoardType::kCircles:
    case BoardType::kAsymmetricCircles: {
      b.marker = o.marker > 0 ? o.marker : 0.5 * o.square;
      // Neighbours are `square` apart in a symmetric grid, sqrt(2) square in an asymmetric one.
      const double gap = b.type == BoardType::kCircles ? o.square : std::sqrt(2.0) * o.square;
      Require(b.marker < gap, Parameter{"marker"},
              "the circle diameter must be smaller than the distance between neighbouring "
              "centres (" +
                  Millimetres(gap) + "), got " + Millimetres(b.marker));
      break;
    }
  }
  if (HasMarkers(b.type)) {
    b.dictionary = o.dictionary.empty() ? DefaultDictionary(b.type) : o.dictionary;
    util::ParseChoice("dictionary", b.dictionary,
                      b.type == BoardType::kCharuco ? MarkerDictionaries() : TagFamilies());
    Require(o.first_id >= 0, Parameter{"first_id"},
            "expected an id >= 0, got " + std::to_string(o.first_id));
  } else {
    Require(o.dictionary.empty(), Parameter{"dictionary"},
            "a " + BoardTypeName(b.type) + " has no markers");
    Require(o.first_id == 0, Parameter{"first_id"},
            "a " + BoardTypeName(b.type) + " has no markers");
  }
  switch (b.type) {
    case BoardType::kCharuco:
    case BoardType::kCheckerboard:
      b.width = b.cols * b.square;
      b.height = b.rows * b.square;
      AddCharuco(&b);
      break;
    case BoardType::kCircles:
      b.width = b.cols * b.square;
      b.height = b.rows * b.square;
      AddCircles(&b);
      break;
    case BoardType::kAsymmetricCircles:
      b.width = 2 * b.cols * b.square;
      b.height = b.rows * b.square;
      AddCircles(&b);
      break;
    case BoardType::kAprilTagGrid: {
      b.spacing = o.spacing > 0 ? o.spacing : 0.3;
      const int side = CellsOf(b.dictionary, 0).side;
      Require(b.spacing * side >= 1 - 1e-9, Parameter{"spacing"},
              "the gap between tags must be at least one of the tag's " + std::to_string(side) +
                  " cells (spacing >= " + std::to_string(1.0 / side) + "), got " +
                  std::to_string(b.spacing));
      b.width = b.cols * b.square + (b.cols - 1) * b.spacing * b.square;
      b.height = b.rows * b.square + (b.rows - 1) * b.spacing * b.square;
      AddAprilGrid(&b);
      break;
    }
  }
  if (HasMarkers(b.type)) {
    const int size = DictionarySize(b.dictionary), n = MarkerCount(b);
    Require(static_cast<long>(b.first_id) + n <= size, Parameter{"first_id"},
            "the board needs " + std::to_string(n) + " markers from id " +
                std::to_string(b.first_id) + " but " + b.dictionary + " holds " +
                std::to_string(size) + " (ids 0.." + std::to_string(size - 1) +
                "): choose a larger dictionary or a lower first id");
  }
  return b;
}

BoardOptions OptionsOf(const Board& b) {
  BoardOptions o;
  o.type = BoardTypeName(b.type);
  o.cols = b.cols;
  o.rows = b.rows;
  o.square = b.square;
  o.marker =
      b.type == BoardType::kCheckerboard || b.type == BoardType::kAprilTagGrid ? 0 : b.marker;
  o.spacing = b.type == BoardType::kAprilTagGrid ? b.spacing : 0;
  o.dictionary = b.dictionary;
  o.first_id = b.first_id;
  o.legacy = b.legacy;
  return o;
}

bool HalfTurnSymmetric(const Board& b) {
  switch (b.type) {
    case BoardType::kCheckerboard:
      return (b.cols + b.rows) % 2 == 0;
    case BoardType::kCircles:
      return true;
    case BoardType::kAsymmetricCircles:
      return b.rows % 2 == 0;
    default:
      return false;
  }
}

std::string Describe(const Board& b) {
  std::string text = BoardTypeName(b.type) + " " + std::to_string(b.cols) + "x" +
                     std::to_string(b.rows) + ", square " + Millimetres(b.square);
  switch (b.type) {
    case BoardType::kCharuco:
      text += ", marker " + Millimetres(b.marker);
      break;
    case BoardType::kCircles:
    case BoardType::kAsymmetricCircles:
      text += ", diameter " + Millimetres(b.marker);
      break;
    case BoardType::kAprilTagGrid: {
      char spacing[32];
      std::snprintf(spacing, sizeof spacing, "%.6g", b.spacing);
      text += ", spacing " + std::string(spacing);
      break;
    }
    case BoardType::kCheckerboard:
      break;
  }
  if (!b.dictionary.empty())
    text += ", " + b.dictionary + ", first id " + std::to_string(b.first_id);
  if (b.legacy) text += ", legacy layout";
  return text;
}

}  // namespace vergence::board
