// Board detection on images rendered at known poses: the printed page (board/draw.h) warped by
// a known homography into a 1280 x 720 camera image (cv::warpPerspective, an independent
// renderer); every point found must be the projected truth of its id, within a sub-pixel
// bound, in full and partial views, and turned boards keep their ids.
#include "vergence/calibration/board_detect.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "board/board_options.h"
#include "testing/input_error.h"
#include "vergence/board/aruco.h"
#include "vergence/board/draw.h"
#include "vergence/util/error.h"

namespace vergence::calibration {
namespace {

using board::Board;
using board::BoardOptions;

using board::testing::Options;

struct View {
  imaging::Image image;
  cv::Mat H;  // page pixels -> camera pixels
};

// The page at `dpi` seen by a camera: the page centre at (cx, cy), turned by `angle_deg` in the
// image, scaled by `scale` and tilted (a perspective term along x), on a grey background.
View Render(const Board& b, double dpi, double cx, double cy, double angle_deg, double scale,
            double tilt) {
  imaging::Image page = board::BoardImage(b, dpi);
  const cv::Mat src(page.height, page.width, CV_8UC1, page.pixels.data());
  const double a = angle_deg * M_PI / 180;
  const cv::Mat centre =
      (cv::Mat_<double>(3, 3) << 1, 0, -page.width / 2.0, 0, 1, -page.height / 2.0, 0, 0, 1);
  const cv::Mat turn = (cv::Mat_<double>(3, 3) << scale * std::cos(a), -scale * std::sin(a), 0,
                        scale * std::sin(a), scale * std::cos(a), 0, 0, 0, 1);
  const cv::Mat persp = (cv::Mat_<double>(3, 3) << 1, 0, 0, 0, 1, 0, tilt, 0, 1);
  const cv::Mat place = (cv::Mat_<double>(3, 3) << 1, 0, cx, 0, 1, cy, 0, 0, 1);
  View v;
  v.H = place * persp * turn * centre;
  cv::Mat dst;
  cv::warpPerspective(src, dst, v.H, cv::Size(1280, 720), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(128));
  v.image.width = 1280;
  v.image.height = 720;
  v.image.channels = 1;
  v.image.pixels.assign(dst.data, dst.data + dst.total());
  return v;
}

// The truth: where the camera sees board point `id`.
Eigen::Vector2d Truth(const Board& b, double dpi, const cv::Mat& H, int id) {
  const Eigen::Vector2d p = board::PixelOf(b, dpi, b.points[b.PointIndex(id)].position);
  const cv::Mat q = H * (cv::Mat_<double>(3, 1) << p.x(), p.y(), 1);
  return {q.at<double>(0) / q.at<double>(2), q.at<double>(1) / q.at<double>(2)};
}

// Checks every point found against the truth; returns how many were found.
size_t ExpectAtTruth(const Board& b, double dpi, const View& v, const BoardDetection& d,
                     double bound_px) {
  EXPECT_EQ(d.rejected, "");
  EXPECT_EQ(d.ids.size(), d.pixels.size());
  double worst = 0;
  for (size_t k = 0; k < d.ids.size(); ++k) {
    EXPECT_GE(b.PointIndex(d.ids[k]), 0);
    if (k > 0) {
      EXPECT_LT(d.ids[k - 1], d.ids[k]);
    }
    worst = std::max(worst, (d.pixels[k] - Truth(b, dpi, v.H, d.ids[k])).norm());
  }
  EXPECT_LT(worst, bound_px) << "px, worst point of " << board::Describe(b);
  return d.ids.size();
}

// How many of the board's points the camera sees, at least `inset` pixels inside the image.
size_t Visible(const Board& b, double dpi, const cv::Mat& H, double inset) {
  size_t n = 0;
  for (const board::BoardPoint& p : b.points) {
    const Eigen::Vector2d t = Truth(b, dpi, H, p.id);
    n += t.x() > inset && t.y() > inset && t.x() < 1280 - inset && t.y() < 720 - inset ? 1 : 0;
  }
  return n;
}

TEST(BoardDetect, CharucoFullTurnedAndPartial) {
  BoardOptions o = Options("charuco", 7, 5, 0.03);
  o.marker = 0.022;
  for (bool legacy : {false, true}) {
    o.rows = legacy ? 6 : 5;
    o.legacy = legacy;
    const Board b = board::MakeBoard(o);
    const View full = Render(b, 100, 640, 360, 8, 0.8, 1e-4);
    EXPECT_EQ(ExpectAtTruth(b, 100, full, DetectBoard(b, full.image, {}, "full.png"), 0.15),
              b.points.size());
    const View turned = Render(b, 100, 640, 360, 180 + 20, 0.7, -1e-4);
    EXPECT_EQ(ExpectAtTruth(b, 100, turned, DetectBoard(b, turned.image, {}, "turned.png"), 0.15),
              b.points.size());
    // Half of the board outside the image: the points it shows, with their ids.
    const View part = Render(b, 100, 1180, 300, -10, 1.0, 0);
    const size_t found =
        ExpectAtTruth(b, 100, part, DetectBoard(b, part.image, {}, "part.png"), 0.15);
    EXPECT_GT(found, 4u);
    EXPECT_LT(found, b.points.size());
    EXPECT_GE(found, Visible(b, 100, part.H, 120)) << "points a square inside the image missed";
  }
}

TEST(BoardDetect, WrongCharucoLayoutFailsNamingLegacy) {
  BoardOptions o = Options("charuco", 7, 6, 0.03);
  o.marker = 0.022;
  for (bool printed_legacy : {false, true}) {
    o.legacy = printed_legacy;
    const Board printed = board::MakeBoard(o);
    o.legacy = !printed_legacy;
    const Board file = board::MakeBoard(o);
    const View v = Render(printed, 100, 640, 360, 5, 0.8, 0);
    try {
      DetectBoard(file, v.image, {}, "view.png");
      ADD_FAILURE() << "no error for the wrong layout";
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), "legacy");
      EXPECT_NE(std::string(e.what()).find("view.png"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(printed_legacy ? "legacy must be true"
                                                          : "legacy must be false"),
                std::string::npos)
          << e.what();
    }
  }
}

// The tables OpenCV's interpolation reads, rebuilt from the board for either layout, are
// OpenCV's own for its layout: the same corners with the same ids as OpenCV's own board.
TEST(BoardDetect, CharucoAgreesWithOpenCvsOwnBoard) {
  BoardOptions o = Options("charuco", 6, 4, 0.03);
  o.marker = 0.022;
  const Board b = board::MakeBoard(o);
  const View v = Render(b, 100, 640, 360, 12, 0.8, 2e-4);
  const BoardDetection mine = DetectBoard(b, v.image, {}, "v.png");
  const cv::Mat mat(720, 1280, CV_8UC1, const_cast<uint8_t*>(v.image.pixels.data()));
  const cv::Ptr<cv::aruco::CharucoBoard> cvb =
      cv::aruco::CharucoBoard::create(6, 4, 0.03f, 0.022f, board::ArucoDictionary("4X4_50"));
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
  cv::aruco::detectMarkers(mat, cvb->dictionary, corners, ids,
                           cv::aruco::DetectorParameters::create(), rejected);
  cv::aruco::refineDetectedMarkers(mat, cvb, corners, ids, rejected);
  std::vector<cv::Point2f> theirs;
  std::vector<int> their_ids;
  cv::aruco::interpolateCornersCharuco(corners, ids, mat, cvb, theirs, their_ids);
  ASSERT_EQ(mine.ids.size(), their_ids.size());
  for (size_t k = 0; k < their_ids.size(); ++k) {
    const auto it = std::find(mine.ids.begin(), mine.ids.end(), their_ids[k]);
    ASSERT_NE(it, mine.ids.end());
    const Eigen::Vector2d p = mine.pixels[it - mine.ids.begin()];
    // OpenCV's own refinement is pulled by the markers' edges (up to ~0.75 px); ours refines
    // again between them.
    EXPECT_LT((p - Eigen::Vector2d(theirs[k].x, theirs[k].y)).norm(), 1.0);
  }
}

TEST(BoardDetect, CheckerboardOrderFromItsColours) {
  const Board b = board::MakeBoard(Options("checkerboard", 8, 5, 0.03));  // 8 + 5 odd
  for (double angle : {3.0, 183.0, 95.0}) {
    const View v = Render(b, 100, 640, 360, angle, 0.8, 1e-4);
    EXPECT_EQ(ExpectAtTruth(b, 100, v, DetectBoard(b, v.image, {}, "v.png"), 0.15), b.points.size())
        << angle << " degrees";
  }
  EXPECT_FALSE(board::HalfTurnSymmetric(b));
  const Board symmetric = board::MakeBoard(Options("checkerboard", 8, 6, 0.03));  // 8 + 6 even
  EXPECT_TRUE(board::HalfTurnSymmetric(symmetric));
  const View v = Render(symmetric, 100, 640, 360, 3, 0.8, 1e-4);
  const BoardDetection d = DetectBoard(symmetric, v.image, {}, "v.png");
  EXPECT_TRUE(d.ids.empty());
  EXPECT_NE(d.rejected.find("ambiguous order"), std::string::npos) << d.rejected;
}

TEST(BoardDetect, CircleGrids) {
  const Board asym = board::MakeBoard(Options("asymmetric-circles", 4, 11, 0.02));
  for (double angle : {90.0, 270.0 + 10}) {
    const View v = Render(asym, 100, 640, 360, angle, 0.8, 1e-4);
    EXPECT_EQ(ExpectAtTruth(asym, 100, v, DetectBoard(asym, v.image, {}, "v.png"), 0.15),
              asym.points.size())
        << angle << " degrees";
  }
  EXPECT_FALSE(board::HalfTurnSymmetric(asym));
  const Board symmetric = board::MakeBoard(Options("circles", 7, 5, 0.03));
  EXPECT_TRUE(board::HalfTurnSymmetric(symmetric));
  const View v = Render(symmetric, 100, 640, 360, 3, 0.8, 1e-4);
  const BoardDetection d = DetectBoard(symmetric, v.image, {}, "v.png");
  EXPECT_TRUE(d.ids.empty());
  EXPECT_NE(d.rejected.find("ambiguous order"), std::string::npos) << d.rejected;
}

TEST(BoardDetect, AprilGridFullAndPartial) {
  BoardOptions o = Options("apriltag-grid", 6, 4, 0.03);
  o.spacing = 0.3;
  o.first_id = 4;
  const Board b = board::MakeBoard(o);
  const View full = Render(b, 100, 640, 360, 10, 0.9, 1e-4);
  // Tag corners are corners of a black square on white (not the crossing of a chessboard):
  // refined to within 0.4 px here.
  EXPECT_EQ(ExpectAtTruth(b, 100, full, DetectBoard(b, full.image, {}, "full.png"), 0.4),
            b.points.size());
  const View part = Render(b, 100, 1150, 360, -15, 1.0, 0);
  const size_t found = ExpectAtTruth(b, 100, part, DetectBoard(b, part.image, {}, "part.png"), 0.4);
  EXPECT_GT(found, 8u);
  EXPECT_LT(found, b.points.size());
}

TEST(BoardDetect, NoBoard) {
  const Board b = board::MakeBoard(Options("charuco", 5, 5, 0.03));
  imaging::Image grey{1280, 720, 1, std::vector<uint8_t>(1280 * 720, 128)};
  const BoardDetection d = DetectBoard(b, grey, {}, "grey.png");
  EXPECT_TRUE(d.ids.empty());
  EXPECT_EQ(d.rejected, "board not found");
}

}  // namespace
}  // namespace vergence::calibration
