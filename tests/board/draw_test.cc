// The printed board found by the detectors themselves: OpenCV's ArUco and ChArUco detection,
// findChessboardCornersSB, findCirclesGrid and libapriltag's detector find every point of the
// generated image where the board's coordinates put it, with the board's ids; the SVG read by
// an XML parser (tinyxml2) is the page at its physical size.
#include "vergence/board/draw.h"

#include <apriltag/apriltag.h>
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <cmath>
#include <map>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include "board/board_options.h"
#include "testing/input_error.h"
#include "vergence/board/aruco.h"
#include "vergence/board/board.h"

namespace vergence::board {
namespace {

cv::Mat AsMat(imaging::Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, image.pixels.data());
}

using testing::Options;

// The largest distance between detected points and the board's, the detected ones in the
// board's order or in the reverse one (a symmetric grid looks the same turned by 180 degrees;
// which way the detector numbers it is not the board's business).
double MaxErrorUpToReversal(const Board& b, double dpi, const std::vector<cv::Point2f>& found) {
  EXPECT_EQ(found.size(), b.points.size());
  if (found.size() != b.points.size()) return 1e9;
  double forward = 0, reverse = 0;
  const size_t n = found.size();
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d a = PixelOf(b, dpi, b.points[k].position);
    forward = std::max(forward, (a - Eigen::Vector2d(found[k].x, found[k].y)).norm());
    reverse =
        std::max(reverse, (a - Eigen::Vector2d(found[n - 1 - k].x, found[n - 1 - k].y)).norm());
  }
  return std::min(forward, reverse);
}

void ExpectCharucoFound(const BoardOptions& o, double dpi) {
  const Board b = MakeBoard(o);
  imaging::Image image = BoardImage(b, dpi);
  const cv::Mat mat = AsMat(image);
  const cv::Ptr<cv::aruco::Dictionary> dict = ArucoDictionary(b.dictionary);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  cv::aruco::detectMarkers(mat, dict, corners, ids, params);
  // Every marker, at its board corners.
  ASSERT_EQ(ids.size(), b.markers.size());
  std::map<int, const BoardMarker*> by_id;
  for (const BoardMarker& m : b.markers) by_id[m.id] = &m;
  for (size_t k = 0; k < ids.size(); ++k) {
    ASSERT_EQ(by_id.count(ids[k]), 1u) << "marker " << ids[k] << " is not the board's";
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector2d expected = PixelOf(b, dpi, by_id[ids[k]]->corners[j]);
      EXPECT_LT((expected - Eigen::Vector2d(corners[k][j].x, corners[k][j].y)).norm(), 0.4)
          << "marker " << ids[k] << " corner " << j;
    }
  }
  if (b.legacy && b.rows % 2 == 0) return;  // OpenCV 4.6 has no board of the legacy layout
  // OpenCV's own board of this layout, ids from first_id, interpolates every corner.
  const cv::Ptr<cv::aruco::CharucoBoard> cvb = cv::aruco::CharucoBoard::create(
      b.cols, b.rows, static_cast<float>(b.square), static_cast<float>(b.marker), dict);
  for (size_t k = 0; k < cvb->ids.size(); ++k) cvb->ids[k] = b.first_id + static_cast<int>(k);
  std::vector<cv::Point2f> charuco;
  std::vector<int> charuco_ids;
  cv::aruco::interpolateCornersCharuco(corners, ids, mat, cvb, charuco, charuco_ids);
  ASSERT_EQ(charuco_ids.size(), b.points.size());
  double worst = 0;
  for (size_t k = 0; k < charuco_ids.size(); ++k) {
    const int index = b.PointIndex(charuco_ids[k]);
    ASSERT_GE(index, 0);
    const Eigen::Vector2d expected = PixelOf(b, dpi, b.points[index].position);
    worst = std::max(worst, (expected - Eigen::Vector2d(charuco[k].x, charuco[k].y)).norm());
  }
  // OpenCV 4.6 refines the interpolated corners in a window that reaches the markers' edges,
  // which pull a corner by most of a pixel (the detection in calibration/board_detect.cc refines
  // them again, to a tenth of a pixel: board_detect_test.cc).
  EXPECT_LT(worst, 1.0) << "px, worst ChArUco corner";
}

TEST(BoardImage, CharucoFoundByOpenCv) {
  BoardOptions o = Options("charuco", 5, 7, 0.02);
  o.marker = 0.015;
  ExpectCharucoFound(o, 200);
  o.cols = 6;
  o.rows = 4;
  o.dictionary = "5X5_100";
  o.first_id = 20;
  ExpectCharucoFound(o, 150);
}

TEST(BoardImage, LegacyCharucoMarkersWhereTheBoardSays) {
  BoardOptions o = Options("charuco", 6, 4, 0.02);
  o.legacy = true;
  ExpectCharucoFound(o, 150);
  o.rows = 5;  // odd: the same as the current layout, which OpenCV interpolates
  ExpectCharucoFound(o, 150);
}

TEST(BoardImage, CheckerboardFoundBySB) {
  for (const auto& [cols, rows] : std::vector<std::pair<int, int>>{{8, 6}, {7, 5}}) {
    const Board b = MakeBoard(Options("checkerboard", cols, rows, 0.025));
    imaging::Image image = BoardImage(b, 150);
    std::vector<cv::Point2f> corners;
    ASSERT_TRUE(cv::findChessboardCornersSB(AsMat(image), cv::Size(cols - 1, rows - 1), corners));
    EXPECT_LT(MaxErrorUpToReversal(b, 150, corners), 0.1);
  }
}

cv::Ptr<cv::FeatureDetector> BlobDetector() {
  cv::SimpleBlobDetector::Params p;
  p.maxArea = 1e6f;  // the default 5000 px² is smaller than a 10 mm circle at 200 dpi
  return cv::SimpleBlobDetector::create(p);
}

TEST(BoardImage, CirclesFoundByFindCirclesGrid) {
  const Board b = MakeBoard(Options("circles", 7, 5, 0.02));
  imaging::Image image = BoardImage(b, 200);
  std::vector<cv::Point2f> centres;
  ASSERT_TRUE(cv::findCirclesGrid(AsMat(image), cv::Size(7, 5), centres,
                                  cv::CALIB_CB_SYMMETRIC_GRID, BlobDetector()));
  EXPECT_LT(MaxErrorUpToReversal(b, 200, centres), 0.1);
}

TEST(BoardImage, AsymmetricCirclesFoundByFindCirclesGrid) {
  const Board b = MakeBoard(Options("asymmetric-circles", 4, 11, 0.015));
  imaging::Image image = BoardImage(b, 200);
  std::vector<cv::Point2f> centres;
  ASSERT_TRUE(cv::findCirclesGrid(AsMat(image), cv::Size(4, 11), centres,
                                  cv::CALIB_CB_ASYMMETRIC_GRID, BlobDetector()));
  EXPECT_LT(MaxErrorUpToReversal(b, 200, centres), 0.1);
}

void ExpectTagsFound(const BoardOptions& o, double dpi) {
  const Board b = MakeBoard(o);
  imaging::Image image = BoardImage(b, dpi);
  const std::shared_ptr<apriltag_family_t> family = TagFamily(b.dictionary);
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family(detector, family.get());
  detector->quad_decimate = 1;
  detector->nthreads = 1;
  image_u8_t im{image.width, image.height, image.width, image.pixels.data()};
  zarray_t* detections = apriltag_detector_detect(detector, &im);
  std::map<int, const BoardMarker*> by_id;
  for (const BoardMarker& m : b.markers) by_id[m.id] = &m;
  EXPECT_EQ(zarray_size(detections), static_cast<int>(b.markers.size()));
  double worst = 0;
  for (int i = 0; i < zarray_size(detections); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(detections, i, &det);
    ASSERT_EQ(by_id.count(det->id), 1u) << "tag " << det->id << " is not the board's";
    EXPECT_EQ(det->hamming, 0);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d expected = PixelOf(b, dpi, by_id[det->id]->corners[k]);
      // libapriltag's pixel centres are at +0.5 (OpenCV's, and PixelOf's, at 0).
      const Eigen::Vector2d corner(det->p[k][0] - 0.5, det->p[k][1] - 0.5);
      worst = std::max(worst, (expected - corner).norm());
    }
  }
  // libapriltag's corners come from lines fitted to the tag's edges, without corner refinement.
  EXPECT_LT(worst, 0.4) << "px, worst tag corner";
  apriltag_detections_destroy(detections);
  apriltag_detector_destroy(detector);
}

TEST(BoardImage, AprilGridFoundByLibapriltag) {
  BoardOptions o = Options("apriltag-grid", 6, 4, 0.03);
  o.spacing = 0.3;
  o.first_id = 5;
  ExpectTagsFound(o, 150);
  o = Options("apriltag-grid", 5, 7, 0.02);
  o.dictionary = "tag25h9";
  o.spacing = 0.25;
  ExpectTagsFound(o, 200);
}

// The SVG: the page in mm, the same black area as the image (mm² against pixels at the dpi),
// and the parameters in the margin.
TEST(BoardSvg, PhysicalSizeAndInk) {
  for (const BoardOptions& o :
       {Options("charuco", 5, 7, 0.03), Options("circles", 4, 5, 0.02),
        Options("apriltag-grid", 3, 2, 0.04), Options("checkerboard", 9, 6, 0.025)}) {
    const Board b = MakeBoard(o);
    tinyxml2::XMLDocument doc;
    ASSERT_EQ(doc.Parse(BoardSvg(b).c_str()), tinyxml2::XML_SUCCESS);
    const tinyxml2::XMLElement* svg = doc.RootElement();
    ASSERT_STREQ(svg->Name(), "svg");
    const Eigen::Vector2d page = PageSize(b) * 1000;
    const std::string width = svg->Attribute("width"), height = svg->Attribute("height");
    ASSERT_EQ(width.substr(width.size() - 2), "mm");
    EXPECT_NEAR(std::stod(width), page.x(), 1e-6);
    EXPECT_NEAR(std::stod(height), page.y(), 1e-6);
    EXPECT_EQ(
        std::string(svg->Attribute("viewBox")),
        "0 0 " + width.substr(0, width.size() - 2) + " " + height.substr(0, height.size() - 2));
    EXPECT_NEAR(page.x(), (b.width + 2 * PageMargin(b)) * 1000, 1e-9);
    double ink = 0;  // mm²
    const tinyxml2::XMLElement* g = svg->FirstChildElement("g");
    ASSERT_NE(g, nullptr);
    for (const tinyxml2::XMLElement* e = g->FirstChildElement(); e; e = e->NextSiblingElement()) {
      if (std::string(e->Name()) == "rect") {
        ink += e->DoubleAttribute("width") * e->DoubleAttribute("height");
      } else {
        ink += M_PI * std::pow(e->DoubleAttribute("r"), 2);
      }
    }
    const double dpi = 100, mm_per_pixel = 25.4 / dpi;
    imaging::Image image = BoardImage(b, dpi);
    double dark = 0;
    for (uint8_t v : image.pixels) dark += (255.0 - v) / 255.0;
    EXPECT_NEAR(dark * mm_per_pixel * mm_per_pixel, ink, 1e-3 * ink + 0.5) << Describe(b);
    const tinyxml2::XMLElement* text = svg->FirstChildElement("text");
    ASSERT_NE(text, nullptr);
    EXPECT_NE(std::string(text->GetText()).find(Describe(b)), std::string::npos);
    EXPECT_LT(text->DoubleAttribute("y"), page.y());
    EXPECT_GT(text->DoubleAttribute("y"), page.y() - PageMargin(b) * 1000);
  }
}

TEST(BoardImage, DpiBounds) {
  const Board b = MakeBoard(Options("checkerboard", 9, 6, 0.025));
  vergence::testing::ExpectInputError([&] { BoardImage(b, 5); }, "dpi: expected 10 to 2400");
  const imaging::Image image = BoardImage(b, 300);
  EXPECT_EQ(image.width, std::lround(PageSize(b).x() / 0.0254 * 300));
}

}  // namespace
}  // namespace vergence::board
