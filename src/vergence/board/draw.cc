#include "vergence/board/draw.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "vergence/board/dictionary.h"
#include "vergence/util/error.h"

namespace vergence::board {
namespace {

constexpr double kMetresPerInch = 0.0254;

// Page coordinates: metres, x right and y down from the page's top-left corner.
struct Rect {
  double x0, y0, x1, y1;
};
struct Circle {
  double cx, cy, r;
};
struct Shapes {
  std::vector<Rect> rects;
  std::vector<Circle> circles;
};

Eigen::Vector2d OnPage(const Board& b, const Eigen::Vector3d& p) {
  const double m = PageMargin(b);
  return {m + p.x(), m + b.height - p.y()};
}

// The black cells of a marker whose top-left corner is at `x0, y0` on the page, `side` wide,
// merged into one rectangle per run of black cells in a row.
void AddMarker(const MarkerCells& cells, double x0, double y0, double side, Shapes* out) {
  const double cell = side / cells.side;
  for (int r = 0; r < cells.side; ++r) {
    for (int c = 0; c < cells.side;) {
      if (!cells.black[r * cells.side + c]) {
        ++c;
        continue;
      }
      int end = c;
      while (end < cells.side && cells.black[r * cells.side + end]) ++end;
      out->rects.push_back({x0 + c * cell, y0 + r * cell, x0 + end * cell, y0 + (r + 1) * cell});
      c = end;
    }
  }
}

Shapes ShapesOf(const Board& b) {
  Shapes out;
  const double m = PageMargin(b), s = b.square;
  switch (b.type) {
    case BoardType::kCharuco:
    case BoardType::kCheckerboard: {
      // A black square is one a ChArUco marker square is not; on a checkerboard the top-left
      // square is black. Squares are merged along rows into runs.
      std::vector<bool> white(b.cols * b.rows, false);
      if (b.type == BoardType::kCharuco) {
        for (const BoardMarker& mk : b.markers) {
          const Eigen::Vector2d tl = OnPage(b, mk.corners[0]);
          const int x = static_cast<int>(std::floor((tl.x() - m) / s));
          const int y = static_cast<int>(std::floor((tl.y() - m) / s));
          white[y * b.cols + x] = true;
        }
      } else {
        for (int y = 0; y < b.rows; ++y) {
          for (int x = 0; x < b.cols; ++x) white[y * b.cols + x] = (x + y) % 2 == 1;
        }
      }
      for (int y = 0; y < b.rows; ++y) {
        for (int x = 0; x < b.cols; ++x) {
          if (!white[y * b.cols + x])
            out.rects.push_back({m + x * s, m + y * s, m + (x + 1) * s, m + (y + 1) * s});
        }
      }
      for (const BoardMarker& mk : b.markers) {
        const Eigen::Vector2d tl = OnPage(b, mk.corners[0]);
        AddMarker(CellsOf(b.dictionary, mk.id), tl.x(), tl.y(), b.marker, &out);
      }
      break;
    }
    case BoardType::kCircles:
    case BoardType::kAsymmetricCircles:
      for (const BoardPoint& p : b.points) {
        const Eigen::Vector2d c = OnPage(b, p.position);
        out.circles.push_back({c.x(), c.y(), b.marker / 2});
      }
      break;
    case BoardType::kAprilTagGrid:
      for (const BoardMarker& mk : b.markers) {
        const Eigen::Vector2d tl = OnPage(b, mk.corners[3]);  // top-left
        AddMarker(CellsOf(b.dictionary, mk.id), tl.x(), tl.y(), s, &out);
      }
      break;
  }
  return out;
}

std::string Mm(double metres) {
  char text[40];
  std::snprintf(text, sizeof text, "%.10g", metres * 1000);
  return text;
}

// The share of [lo, hi) inside [a, b).
double Overlap(double lo, double hi, double a, double b) {
  return std::max(0.0, std::min(hi, b) - std::max(lo, a));
}

}  // namespace

double PageMargin(const Board& board) { return std::max(0.01, board.square / 2); }

Eigen::Vector2d PageSize(const Board& board) {
  const double m = PageMargin(board);
  return {board.width + 2 * m, board.height + 2 * m};
}

std::string BoardSvg(const Board& board) {
  const Eigen::Vector2d page = PageSize(board);
  const Shapes shapes = ShapesOf(board);
  const std::string w = Mm(page.x()), h = Mm(page.y());
  std::string svg =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
      w + "mm\" height=\"" + h + "mm\" viewBox=\"0 0 " + w + " " + h + "\">\n<title>" +
      Describe(board) + "</title>\n<rect x=\"0\" y=\"0\" width=\"" + w + "\" height=\"" + h +
      "\" fill=\"white\"/>\n<g fill=\"black\" stroke=\"none\">\n";
  for (const Rect& r : shapes.rects) {
    svg += "<rect x=\"" + Mm(r.x0) + "\" y=\"" + Mm(r.y0) + "\" width=\"" + Mm(r.x1 - r.x0) +
           "\" height=\"" + Mm(r.y1 - r.y0) + "\"/>\n";
  }
  for (const Circle& c : shapes.circles) {
    svg += "<circle cx=\"" + Mm(c.cx) + "\" cy=\"" + Mm(c.cy) + "\" r=\"" + Mm(c.r) + "\"/>\n";
  }
  const double margin = PageMargin(board), font = std::min(0.003, 0.4 * margin);
  svg += "</g>\n<text x=\"" + Mm(margin) + "\" y=\"" + Mm(page.y() - 0.35 * margin) +
         "\" font-family=\"sans-serif\" font-size=\"" + Mm(font) + "\" fill=\"black\">" +
         Describe(board) + "; page " + Mm(page.x()) + " x " + Mm(page.y()) +
         " mm, print at 100 %</text>\n</svg>\n";
  return svg;
}

Eigen::Vector2d PixelOf(const Board& board, double dpi, const Eigen::Vector3d& point) {
  const double ppm = dpi / kMetresPerInch;
  return OnPage(board, point) * ppm - Eigen::Vector2d(0.5, 0.5);
}

imaging::Image BoardImage(const Board& board, double dpi) {
  Require(std::isfinite(dpi) && dpi >= 10 && dpi <= 2400, Parameter{"dpi"},
          "expected 10 to 2400 dots per inch, got " + std::to_string(dpi));
  const double ppm = dpi / kMetresPerInch;
  const Eigen::Vector2d page = PageSize(board) * ppm;
  imaging::Image image;
  image.width = std::max(1, static_cast<int>(std::lround(page.x())));
  image.height = std::max(1, static_cast<int>(std::lround(page.y())));
  Require(static_cast<double>(image.width) * image.height <= 4e8, Parameter{"dpi"},
          "the image would have " + std::to_string(image.width) + " x " +
              std::to_string(image.height) + " pixels (at most 400 megapixels): lower the dpi");
  image.channels = 1;
  std::vector<float> black(static_cast<size_t>(image.width) * image.height, 0.0f);
  const Shapes shapes = ShapesOf(board);
  auto clamp_x = [&](double v) {
    return std::clamp(static_cast<int>(std::floor(v)), 0, image.width - 1);
  };
  auto clamp_y = [&](double v) {
    return std::clamp(static_cast<int>(std::floor(v)), 0, image.height - 1);
  };
  for (const Rect& r : shapes.rects) {
    const double x0 = r.x0 * ppm, x1 = r.x1 * ppm, y0 = r.y0 * ppm, y1 = r.y1 * ppm;
    for (int y = clamp_y(y0); y <= clamp_y(y1); ++y) {
      const double fy = Overlap(y, y + 1, y0, y1);
      if (fy <= 0) continue;
      for (int x = clamp_x(x0); x <= clamp_x(x1); ++x) {
        black[static_cast<size_t>(y) * image.width + x] +=
            static_cast<float>(fy * Overlap(x, x + 1, x0, x1));
      }
    }
  }
  constexpr int kSub = 16;  // 16 x 16 samples in a pixel the circle's edge crosses
  for (const Circle& c : shapes.circles) {
    const double cx = c.cx * ppm, cy = c.cy * ppm, r = c.r * ppm;
    for (int y = clamp_y(cy - r); y <= clamp_y(cy + r); ++y) {
      for (int x = clamp_x(cx - r); x <= clamp_x(cx + r); ++x) {
        const double dx = std::max({x - cx, 0.0, cx - (x + 1)}),
                     dy = std::max({y - cy, 0.0, cy - (y + 1)});
        const double fx = std::max(std::abs(x - cx), std::abs(x + 1 - cx)),
                     fy = std::max(std::abs(y - cy), std::abs(y + 1 - cy));
        double share = 0;
        if (fx * fx + fy * fy <= r * r) {
          share = 1;
        } else if (dx * dx + dy * dy < r * r) {
          int inside = 0;
          for (int i = 0; i < kSub; ++i) {
            for (int j = 0; j < kSub; ++j) {
              const double sx = x + (j + 0.5) / kSub - cx, sy = y + (i + 0.5) / kSub - cy;
              inside += sx * sx + sy * sy <= r * r ? 1 : 0;
            }
          }
          share = static_cast<double>(inside) / (kSub * kSub);
        }
        black[static_cast<size_t>(y) * image.width + x] += static_cast<float>(share);
      }
    }
  }
  image.pixels.resize(black.size());
  for (size_t i = 0; i < black.size(); ++i) {
    image.pixels[i] = static_cast<uint8_t>(std::lround(255.0 * (1.0 - std::min(1.0f, black[i]))));
  }
  return image;
}

BoardTexture::BoardTexture(const Board& board, float black, float white)
    : margin_(PageMargin(board)), height_(board.height), black_(black), white_(white) {
  extent_ = Eigen::Vector4d(-margin_, -margin_, board.width + margin_, board.height + margin_);
  const Shapes shapes = ShapesOf(board);
  double smallest = INFINITY;
  for (const Rect& r : shapes.rects) {
    shapes_.push_back({false, r.x0, r.y0, r.x1, r.y1});
    smallest = std::min({smallest, r.x1 - r.x0, r.y1 - r.y0});
  }
  for (const Circle& c : shapes.circles) {
    shapes_.push_back({true, c.cx, c.cy, c.r, c.r * c.r});
    smallest = std::min(smallest, 2 * c.r);
  }
  const Eigen::Vector2d page = PageSize(board);
  constexpr double kMaxBuckets = 1 << 22;
  bucket_m_ = std::max(smallest / 2, std::sqrt(page.x() * page.y() / kMaxBuckets));
  if (!std::isfinite(bucket_m_)) bucket_m_ = std::max(page.x(), page.y());  // no shapes
  nx_ = static_cast<int>(std::ceil(page.x() / bucket_m_));
  ny_ = static_cast<int>(std::ceil(page.y() / bucket_m_));
  state_.assign(static_cast<size_t>(nx_) * ny_, Bucket::kEmpty);
  edges_.assign(state_.size(), {});
  for (size_t k = 0; k < shapes_.size(); ++k) {
    const Shape& s = shapes_[k];
    const double x0 = s.circle ? s.a - s.c : s.a, x1 = s.circle ? s.a + s.c : s.c;
    const double y0 = s.circle ? s.b - s.c : s.b, y1 = s.circle ? s.b + s.c : s.d;
    for (int by = BucketY(y0); by <= BucketY(y1); ++by) {
      for (int bx = BucketX(x0); bx <= BucketX(x1); ++bx) {
        const size_t i = static_cast<size_t>(by) * nx_ + bx;
        if (state_[i] == Bucket::kFull) continue;
        const double u0 = bx * bucket_m_, u1 = u0 + bucket_m_, v0 = by * bucket_m_,
                     v1 = v0 + bucket_m_;
        bool full;
        if (s.circle) {
          const double fx = std::max(std::abs(u0 - s.a), std::abs(u1 - s.a)),
                       fy = std::max(std::abs(v0 - s.b), std::abs(v1 - s.b));
          full = fx * fx + fy * fy < s.d;
        } else {
          full = s.a <= u0 && u1 <= s.c && s.b <= v0 && v1 <= s.d;
        }
        if (full) {
          state_[i] = Bucket::kFull;
          edges_[i].clear();
        } else {
          state_[i] = Bucket::kEdge;
          edges_[i].push_back(static_cast<int>(k));
        }
      }
    }
  }
}

Eigen::Vector4d BoardTexture::Extent() const { return extent_; }

int BoardTexture::BucketX(double px) const {
  return std::clamp(static_cast<int>(std::floor(px / bucket_m_)), 0, nx_ - 1);
}
int BoardTexture::BucketY(double py) const {
  return std::clamp(static_cast<int>(std::floor(py / bucket_m_)), 0, ny_ - 1);
}

bool BoardTexture::Inside(const Shape& s, double px, double py) const {
  if (s.circle) return (px - s.a) * (px - s.a) + (py - s.b) * (py - s.b) <= s.d;
  return px >= s.a && px < s.c && py >= s.b && py < s.d;
}

float BoardTexture::Radiance(double x, double y) const {
  const double px = margin_ + x, py = margin_ + height_ - y;  // page coordinates
  const size_t i = static_cast<size_t>(BucketY(py)) * nx_ + BucketX(px);
  if (state_[i] != Bucket::kEdge) return state_[i] == Bucket::kFull ? black_ : white_;
  for (int k : edges_[i]) {
    if (Inside(shapes_[k], px, py)) return black_;
  }
  return white_;
}

bool BoardTexture::Uniform(double x0, double y0, double x1, double y1, float* value) const {
  const int bx0 = BucketX(margin_ + x0), bx1 = BucketX(margin_ + x1);
  const int by0 = BucketY(margin_ + height_ - y1), by1 = BucketY(margin_ + height_ - y0);
  const Bucket first = state_[static_cast<size_t>(by0) * nx_ + bx0];
  if (first == Bucket::kEdge) return false;
  for (int by = by0; by <= by1; ++by) {
    for (int bx = bx0; bx <= bx1; ++bx) {
      if (state_[static_cast<size_t>(by) * nx_ + bx] != first) return false;
    }
  }
  *value = first == Bucket::kFull ? black_ : white_;
  return true;
}

}  // namespace vergence::board
