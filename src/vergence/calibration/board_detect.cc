#include "vergence/calibration/board_detect.h"

#include <apriltag/apriltag.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "vergence/board/aruco.h"
#include "vergence/util/error.h"

namespace vergence::calibration {
namespace {

using board::Board;
using board::BoardType;

// OpenCV's board frame: origin at the top-left corner, y down, z into the board.
cv::Point3f ToOpenCv(const Board& b, const Eigen::Vector3d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(b.height - p.y()), 0.0f};
}

// The homography that best maps `from` to `to` (least squares over all points) and its RMS
// residual in pixels (and the largest, in `*max_residual`); NaN when there is none.
double HomographyRms(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to,
                     cv::Mat* H, double* max_residual = nullptr) {
  *H = cv::findHomography(from, to, 0);
  if (max_residual) *max_residual = std::nan("");
  if (H->empty()) return std::nan("");
  std::vector<cv::Point2f> mapped;
  cv::perspectiveTransform(from, mapped, *H);
  double sum = 0, largest = 0;
  for (size_t k = 0; k < to.size(); ++k) {
    const cv::Point2f d = mapped[k] - to[k];
    sum += d.x * d.x + d.y * d.y;
    largest = std::max(largest, std::sqrt(static_cast<double>(d.x * d.x + d.y * d.y)));
  }
  if (max_residual) *max_residual = largest;
  return std::sqrt(sum / to.size());
}

// OpenCV's ChArUco board with the markers, ids and chessboard corners of `b` (either layout),
// and for each corner the markers next to it and their corner nearest to it: the tables
// OpenCV's interpolation reads (CharucoBoard::_getNearestMarkerCorners in OpenCV 4.6: the
// markers whose centre is nearest, within 1 % of a square; here the diagonal neighbours, at
// sqrt(2)/2 square, the nearest by far).
cv::Ptr<cv::aruco::CharucoBoard> OpenCvCharuco(const Board& b) {
  cv::Ptr<cv::aruco::CharucoBoard> cvb = cv::aruco::CharucoBoard::create(
      b.cols, b.rows, static_cast<float>(b.square), static_cast<float>(b.marker),
      board::ArucoDictionary(b.dictionary));
  cvb->objPoints.clear();
  cvb->ids.clear();
  for (const board::BoardMarker& m : b.markers) {
    std::vector<cv::Point3f> corners;
    for (const Eigen::Vector3d& c : m.corners) corners.push_back(ToOpenCv(b, c));
    cvb->objPoints.push_back(corners);
    cvb->ids.push_back(m.id);
  }
  cvb->chessboardCorners.clear();
  cvb->nearestMarkerIdx.assign(b.points.size(), {});
  cvb->nearestMarkerCorners.assign(b.points.size(), {});
  for (size_t i = 0; i < b.points.size(); ++i) {
    const Eigen::Vector3d& p = b.points[i].position;
    cvb->chessboardCorners.push_back(ToOpenCv(b, p));
    for (size_t j = 0; j < b.markers.size(); ++j) {
      const auto& c = b.markers[j].corners;
      const Eigen::Vector3d centre = (c[0] + c[1] + c[2] + c[3]) / 4;
      if ((centre - p).norm() > 0.75 * b.square) continue;
      int nearest = 0;
      for (int k = 1; k < 4; ++k) {
        if ((c[k] - p).norm() < (c[nearest] - p).norm()) nearest = k;
      }
      cvb->nearestMarkerIdx[i].push_back(static_cast<int>(j));
      cvb->nearestMarkerCorners[i].push_back(nearest);
    }
  }
  return cvb;
}

// The RMS (pixels) of the homography that best maps the board's marker corners to the
// detected ones, for the markers of `b` among `ids`; NaN with fewer than two such markers.
double MarkerLayoutResidual(const Board& b, const std::vector<int>& ids,
                            const std::vector<std::vector<cv::Point2f>>& corners) {
  std::map<int, const board::BoardMarker*> by_id;
  for (const board::BoardMarker& m : b.markers) by_id[m.id] = &m;
  std::vector<cv::Point2f> from, to;
  for (size_t k = 0; k < ids.size(); ++k) {
    const auto it = by_id.find(ids[k]);
    if (it == by_id.end()) continue;
    for (int j = 0; j < 4; ++j) {
      from.emplace_back(static_cast<float>(it->second->corners[j].x()),
                        static_cast<float>(it->second->corners[j].y()));
      to.push_back(corners[k][j]);
    }
  }
  if (from.size() < 8) return std::nan("");
  cv::Mat H;
  return HomographyRms(from, to, &H);
}

// The largest RMS of the markers' homography, as a share of their size in pixels, for markers
// that sit where the board puts them (far above the corners' noise, far below a square).
constexpr double kMaxLayoutResidual = 0.1;

// Throws when the markers found fit the other ChArUco layout and not the board's, or neither.
void CheckCharucoLayout(const Board& b, const std::vector<int>& ids,
                        const std::vector<std::vector<cv::Point2f>>& corners,
                        const std::string& source) {
  if (ids.size() < 2) return;
  const double mine = MarkerLayoutResidual(b, ids, corners);
  double side = 0;
  for (const auto& c : corners) side += cv::norm(c[1] - c[0]) / corners.size();
  if (std::isnan(mine)) return;
  const bool layouts_differ = b.rows % 2 == 0;  // odd rows: the two layouts are the same
  double theirs = NAN;
  if (layouts_differ) {
    board::BoardOptions other_options = board::OptionsOf(b);
    other_options.legacy = !b.legacy;
    theirs = MarkerLayoutResidual(board::MakeBoard(other_options), ids, corners);
  }
  // Four markers or more that no homography of the board's layout (nor of the other) puts
  // where they are: a board of another size, square-to-marker ratio or first id.
  if (ids.size() >= 4 && mine > kMaxLayoutResidual * side &&
      !(theirs < kMaxLayoutResidual * side)) {
    throw InputError(Parameter{"board"},
                     Where(source) + "the ChArUco markers found (" + std::to_string(ids.size()) +
                         ") do not sit where the board puts them (marker homography RMS " +
                         std::to_string(mine) + " px, markers " + std::to_string(side) +
                         " px wide): expected " + board::Describe(b));
  }
  if (!layouts_differ || std::isnan(theirs)) return;
  if (mine > kMaxLayoutResidual * side && theirs < 0.5 * mine) {
    throw InputError(
        Parameter{"legacy"},
        Where(source) + "the ChArUco markers sit where the " +
            (b.legacy ? "current (OpenCV 4.6 and later)" : "legacy (OpenCV before 4.6)") +
            " layout puts them, not where the board file's layout does (marker homography RMS " +
            std::to_string(mine) + " px against " + std::to_string(theirs) +
            " px): the board file's legacy must be " + (b.legacy ? "false" : "true"));
  }
}

void DetectCharuco(const Board& b, const cv::Mat& image, const std::string& source,
                   std::vector<std::pair<int, Eigen::Vector2d>>* found) {
  const cv::Ptr<cv::aruco::CharucoBoard> cvb = OpenCvCharuco(b);
  const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
  cv::aruco::detectMarkers(image, cvb->dictionary, corners, ids, params, rejected);
  cv::aruco::refineDetectedMarkers(image, cvb, corners, ids, rejected);
  CheckCharucoLayout(b, ids, corners, source);
  if (ids.empty()) return;
  std::vector<cv::Point2f> charuco;
  std::vector<int> charuco_ids;
  cv::aruco::interpolateCornersCharuco(corners, ids, image, cvb, charuco, charuco_ids);
  // OpenCV 4.6 refines the corners with a window that reaches the markers' edges, which pull
  // them by up to ~0.75 px; refined again in a window that stays between the corner and the
  // markers (the gap of (square - marker) / 2 on each side, at the markers' scale in pixels).
  double side_px = 0;
  for (const auto& c : corners) side_px += cv::norm(c[1] - c[0]) / corners.size();
  const double gap_px = (b.square - b.marker) / 2 * side_px / b.marker;
  const int half = std::min(8, static_cast<int>(std::floor(0.7 * gap_px)));
  if (!charuco.empty() && half >= 2) {
    cv::cornerSubPix(image, charuco, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 40, 0.001));
  }
  for (size_t k = 0; k < charuco_ids.size(); ++k) {
    found->push_back({b.points[charuco_ids[k]].id, Eigen::Vector2d(charuco[k].x, charuco[k].y)});
  }
}

// The grid of a grid board: points per row and rows, in the order of `b.points`.
cv::Size GridOf(const Board& b) {
  return b.type == BoardType::kCheckerboard ? cv::Size(b.cols - 1, b.rows - 1)
                                            : cv::Size(b.cols, b.rows);
}

// Pixel value at a sub-pixel position (bilinear), or -1 outside the image.
double Sample(const cv::Mat& image, const cv::Point2f& p) {
  if (p.x < 0 || p.y < 0 || p.x > image.cols - 1 || p.y > image.rows - 1) return -1;
  cv::Mat patch;
  cv::getRectSubPix(image, cv::Size(1, 1), p, patch, CV_32F);
  return patch.at<float>(0, 0);
}

// For a checkerboard: whether the four corner squares have the board's colours in the image
// under `H` (board x, y to pixels). The top-left square is black.
bool CornerSquaresMatch(const Board& b, const cv::Mat& image, const cv::Mat& H) {
  const double s = b.square;
  std::vector<cv::Point2f> centres;
  std::vector<bool> black;
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{
           {0, 0}, {b.cols - 1, 0}, {0, b.rows - 1}, {b.cols - 1, b.rows - 1}}) {
    centres.emplace_back(static_cast<float>((x + 0.5) * s),
                         static_cast<float>(b.height - (y + 0.5) * s));
    black.push_back((x + y) % 2 == 0);
  }
  std::vector<cv::Point2f> pixels;
  cv::perspectiveTransform(centres, pixels, H);
  std::vector<double> values;
  for (const cv::Point2f& p : pixels) values.push_back(Sample(image, p));
  if (*std::min_element(values.begin(), values.end()) < 0) return false;
  // The board's two colours: the mean of the squares it says are black, and of the white.
  double sum_black = 0, sum_white = 0;
  int n_black = 0, n_white = 0;
  for (size_t k = 0; k < values.size(); ++k) {
    (black[k] ? sum_black : sum_white) += values[k];
    (black[k] ? n_black : n_white) += 1;
  }
  if (n_white == 0) return true;  // all four black: no colour tells the orders apart
  return sum_black / n_black < sum_white / n_white;
}

// The points of a grid detector (row by row, `grid`) given the board's ids, or a reason. With
// `keep_half_turn`, two orders a half turn apart give the first, and `*half_turn` is set.
std::string OrderGrid(const Board& b, const cv::Mat& image, const std::vector<cv::Point2f>& points,
                      bool keep_half_turn, bool* half_turn,
                      std::vector<std::pair<int, Eigen::Vector2d>>* found) {
  const int C = GridOf(b).width, R = GridOf(b).height;
  // The maps of the grid onto itself: (r, c) of the board -> index of the detected point.
  std::vector<std::function<int(int, int)>> maps = {
      [&](int r, int c) { return r * C + c; },
      [&](int r, int c) { return (R - 1 - r) * C + (C - 1 - c); },
      [&](int r, int c) { return (R - 1 - r) * C + c; },
      [&](int r, int c) { return r * C + (C - 1 - c); }};
  if (R == C) {
    maps.push_back([&](int r, int c) { return c * C + r; });
    maps.push_back([&](int r, int c) { return (C - 1 - c) * C + (R - 1 - r); });
    maps.push_back([&](int r, int c) { return (C - 1 - c) * C + r; });
    maps.push_back([&](int r, int c) { return c * C + (R - 1 - r); });
  }
  std::vector<cv::Point2f> from;
  for (const board::BoardPoint& p : b.points) {
    from.emplace_back(static_cast<float>(p.position.x()), static_cast<float>(p.position.y()));
  }
  double step = 0;  // mean distance between neighbours in a row, pixels
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c + 1 < C; ++c) step += cv::norm(points[r * C + c + 1] - points[r * C + c]);
  }
  step /= R * (C - 1);
  std::vector<std::vector<cv::Point2f>> orders;
  for (const auto& map : maps) {
    std::vector<cv::Point2f> to(from.size());
    for (int r = 0; r < R; ++r) {
      for (int c = 0; c < C; ++c) to[r * C + c] = points[map(r, c)];
    }
    cv::Mat H;
    double largest = 0;
    const double rms = HomographyRms(from, to, &H, &largest);
    // NaN: no homography. The largest residual too: OpenCV's circle grid finder may put one
    // point (the last) on a blob a fraction of a step away, which the RMS alone lets through.
    if (!(rms <= 0.1 * step) || !(largest <= 0.2 * step)) continue;
    // The front: board x right and y up map to pixels with a negative Jacobian determinant
    // (image v runs down). At the board's centre:
    const cv::Point2f centre(static_cast<float>(b.width / 2), static_cast<float>(b.height / 2));
    const float e = static_cast<float>(b.square / 10);
    std::vector<cv::Point2f> probe = {centre, centre + cv::Point2f(e, 0),
                                      centre + cv::Point2f(0, e)},
                             img;
    cv::perspectiveTransform(probe, img, H);
    const cv::Point2f dx = img[1] - img[0], dy = img[2] - img[0];
    if (dx.x * dy.y - dx.y * dy.x >= 0) continue;
    if (b.type == BoardType::kCheckerboard && !CornerSquaresMatch(b, image, H)) continue;
    orders.push_back(to);
  }
  if (orders.empty()) return "no order of the grid found fits the board";
  const size_t n = b.points.size();
  *half_turn = orders.size() == 2 && keep_half_turn;
  for (size_t k = 0; *half_turn && k < n; ++k) *half_turn = orders[1][k] == orders[0][n - 1 - k];
  if (orders.size() > 1 && !*half_turn) {
    return "ambiguous order: the board looks the same turned (" + std::to_string(orders.size()) +
           " orders fit; a checkerboard needs cols + rows odd, a circle grid to be asymmetric "
           "with an odd number of rows)";
  }
  for (size_t k = 0; k < b.points.size(); ++k) {
    found->push_back({b.points[k].id, Eigen::Vector2d(orders[0][k].x, orders[0][k].y)});
  }
  return "";
}

std::string DetectGrid(const Board& b, const cv::Mat& image, bool keep_half_turn, bool* half_turn,
                       std::vector<std::pair<int, Eigen::Vector2d>>* found) {
  std::vector<cv::Point2f> points;
  if (b.type == BoardType::kCheckerboard) {
    const bool ok = cv::findChessboardCornersSB(image, GridOf(b), points,
                                                cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    if (!ok || points.size() != b.points.size()) return "board not found";
    return OrderGrid(b, image, points, keep_half_turn, half_turn, found);
  }
  // The default largest blob, 5000 px², is small for a board near the camera; the image over
  // the number of circles is the most one circle of a board seen whole can cover. Not more:
  // the background's contour around a board drawn lighter than it is a "blob" the board's
  // size, centred on the middle circle of a grid with odd columns and rows, and the blob
  // detector's merging across thresholds moves the circles near it.
  cv::SimpleBlobDetector::Params params;
  params.maxArea = static_cast<float>(image.total()) / static_cast<float>(b.points.size());
  const cv::Ptr<cv::SimpleBlobDetector> blobs = cv::SimpleBlobDetector::create(params);
  const int grid =
      b.type == BoardType::kCircles ? cv::CALIB_CB_SYMMETRIC_GRID : cv::CALIB_CB_ASYMMETRIC_GRID;
  // OpenCV's grid of the blobs' neighbours first; where it finds no grid, or one that no order
  // of the board fits, its clustering of the blobs (which takes turned and tilted grids that
  // the first misses). Either way the order check decides.
  std::string reason = "board not found";
  for (const int flags : {grid, grid | cv::CALIB_CB_CLUSTERING}) {
    points.clear();
    const bool ok = cv::findCirclesGrid(image, GridOf(b), points, flags, blobs);
    if (!ok || points.size() != b.points.size()) continue;
    std::vector<std::pair<int, Eigen::Vector2d>> these;
    bool turn = false;
    const std::string why = OrderGrid(b, image, points, keep_half_turn, &turn, &these);
    if (why.empty()) {
      *half_turn = turn;
      *found = std::move(these);
      return "";
    }
    if (reason == "board not found") reason = why;
  }
  return reason;
}

void DetectAprilTags(const Board& b, const cv::Mat& image,
                     std::vector<std::pair<int, Eigen::Vector2d>>* found) {
  const std::shared_ptr<apriltag_family> family = board::TagFamily(b.dictionary);
  std::unique_ptr<apriltag_detector_t, void (*)(apriltag_detector_t*)> detector(
      apriltag_detector_create(), apriltag_detector_destroy);
  apriltag_detector_add_family_bits(detector.get(), family.get(), 1);
  detector->nthreads = 1;
  detector->quad_decimate = 1;
  image_u8_t im{image.cols, image.rows, static_cast<int32_t>(image.step), image.data};
  std::unique_ptr<zarray_t, void (*)(zarray_t*)> detections(
      apriltag_detector_detect(detector.get(), &im), apriltag_detections_destroy);
  std::map<int, int> marker_of;  // tag id -> index in b.markers
  for (size_t k = 0; k < b.markers.size(); ++k) marker_of[b.markers[k].id] = static_cast<int>(k);
  std::map<int, std::vector<cv::Point2f>> tags;  // tag id -> its corners; a repeated id is dropped
  std::map<int, int> seen;
  for (int i = 0; i < zarray_size(detections.get()); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(detections.get(), i, &det);
    if (marker_of.count(det->id) == 0) continue;
    ++seen[det->id];
    std::vector<cv::Point2f> corners;
    for (int k = 0; k < 4; ++k) {
      // libapriltag puts a pixel's centre at +0.5 (its corners sit half a pixel right of and
      // below OpenCV's convention, where the top-left pixel's centre is 0, 0).
      corners.emplace_back(static_cast<float>(det->p[k][0] - 0.5),
                           static_cast<float>(det->p[k][1] - 0.5));
    }
    tags[det->id] = corners;
  }
  const int cells = family->width_at_border;
  for (auto& [id, corners] : tags) {
    if (seen[id] > 1) continue;
    // Sub-pixel corners: the window stays inside the tag's black border cell.
    const double side = cv::norm(corners[1] - corners[0]) + cv::norm(corners[2] - corners[1]);
    const int half = static_cast<int>(std::floor(0.7 * side / 2 / cells));
    // A tag with a corner whose window (and the white beyond it) leaves the image: its corners
    // are not refined where they are, and it is left out.
    const float reach = static_cast<float>(std::min(half, 8) + 2);
    bool near_border = false;
    for (const cv::Point2f& c : corners) {
      near_border = near_border || c.x < reach || c.y < reach || c.x > image.cols - 1 - reach ||
                    c.y > image.rows - 1 - reach;
    }
    if (near_border) continue;
    if (half >= 2) {
      cv::cornerSubPix(
          image, corners, cv::Size(std::min(half, 8), std::min(half, 8)), cv::Size(-1, -1),
          cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 40, 0.001));
    }
    // The tag's corners are board points (the same coordinates: board/board.cc).
    const board::BoardMarker& m = b.markers[marker_of[id]];
    for (int k = 0; k < 4; ++k) {
      for (const board::BoardPoint& p : b.points) {
        if (p.position == m.corners[k]) {
          found->push_back({p.id, Eigen::Vector2d(corners[k].x, corners[k].y)});
          break;
        }
      }
    }
  }
}

}  // namespace

BoardDetection DetectBoard(const Board& b, const imaging::Image& image,
                           const BoardDetectOptions& options, const std::string& source) {
  VERGENCE_CHECK(image.channels == 1, "DetectBoard takes a grey image");
  const cv::Mat mat(image.height, image.width, CV_8UC1, const_cast<uint8_t*>(image.pixels.data()));
  std::vector<std::pair<int, Eigen::Vector2d>> found;
  BoardDetection out;
  switch (b.type) {
    case BoardType::kCharuco:
      DetectCharuco(b, mat, source, &found);
      break;
    case BoardType::kCheckerboard:
    case BoardType::kCircles:
    case BoardType::kAsymmetricCircles:
      out.rejected = DetectGrid(b, mat, options.keep_half_turn, &out.half_turn, &found);
      break;
    case BoardType::kAprilTagGrid:
      DetectAprilTags(b, mat, &found);
      break;
  }
  if (!out.rejected.empty()) return out;
  if (static_cast<int>(found.size()) < options.min_points) {
    out.rejected = found.empty() ? "board not found"
                                 : "too few points (" + std::to_string(found.size()) +
                                       ", fewer than " + std::to_string(options.min_points) + ")";
    return out;
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& c) { return a.first < c.first; });
  for (const auto& [id, px] : found) {
    out.ids.push_back(id);
    out.pixels.push_back(px);
  }
  return out;
}

}  // namespace vergence::calibration
