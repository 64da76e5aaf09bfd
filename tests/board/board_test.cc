// The board model against OpenCV's own ChArUco board and Kalibr's aprilgrid formulas, the
// vergence.board/1 file read back, Kalibr target files, and bad options.
#include "vergence/board/board.h"

#include <gtest/gtest.h>

#include <opencv2/aruco/charuco.hpp>
#include <set>

#include "testing/input_error.h"
#include "vergence/board/aruco.h"
#include "vergence/board/board_json.h"
#include "vergence/board/kalibr.h"

namespace vergence::board {
namespace {

using testing::ExpectInputError;

BoardOptions Charuco(int cols, int rows, bool legacy = false, int first_id = 0) {
  BoardOptions o;
  o.type = "charuco";
  o.cols = cols;
  o.rows = rows;
  o.square = 0.04;
  o.marker = 0.03;
  o.dictionary = "4X4_250";
  o.first_id = first_id;
  o.legacy = legacy;
  return o;
}

// OpenCV's board frame: origin at the top-left corner, y down; ours: bottom-left, y up.
Eigen::Vector3d FromOpenCv(const Board& b, const cv::Point3f& p) {
  return {p.x, b.height - p.y, p.z};
}

// OpenCV 4.6 (Debian 12) is the reference of the current layout: its corners, markers, ids and
// marker corners in its order.
TEST(Board, CharucoIsOpenCvsBoard) {
  for (const auto& [cols, rows] :
       std::vector<std::pair<int, int>>{{5, 7}, {7, 5}, {6, 4}, {4, 4}, {3, 2}}) {
    const Board b = MakeBoard(Charuco(cols, rows));
    const cv::Ptr<cv::aruco::CharucoBoard> cvb =
        cv::aruco::CharucoBoard::create(cols, rows, 0.04f, 0.03f, ArucoDictionary("4X4_250"));
    ASSERT_EQ(b.points.size(), cvb->chessboardCorners.size());
    for (size_t k = 0; k < b.points.size(); ++k) {
      EXPECT_EQ(b.points[k].id, static_cast<int>(k));
      EXPECT_LT((b.points[k].position - FromOpenCv(b, cvb->chessboardCorners[k])).norm(), 1e-7);
    }
    ASSERT_EQ(b.markers.size(), cvb->ids.size());
    for (size_t k = 0; k < b.markers.size(); ++k) {
      EXPECT_EQ(b.markers[k].id, cvb->ids[k]);
      for (int j = 0; j < 4; ++j) {
        EXPECT_LT((b.markers[k].corners[j] - FromOpenCv(b, cvb->objPoints[k][j])).norm(), 1e-7)
            << cols << "x" << rows << " marker " << k << " corner " << j;
      }
    }
    EXPECT_DOUBLE_EQ(b.width, cols * 0.04);
    EXPECT_DOUBLE_EQ(b.height, rows * 0.04);
  }
}

// The square (column, row from the top) a marker sits in.
std::pair<int, int> SquareOf(const Board& b, const BoardMarker& m) {
  const Eigen::Vector3d c = (m.corners[0] + m.corners[2]) / 2;
  return {static_cast<int>(c.x() / b.square), static_cast<int>((b.height - c.y()) / b.square)};
}

// The layout before OpenCV 4.6 (setLegacyPattern in OpenCV 4.7+): with an even number of rows
// the top-left square is white and holds the first marker, so the marker squares are the
// current layout's mirrored top to bottom; with an odd number the layouts are the same.
TEST(Board, LegacyCharucoLayout) {
  for (const auto& [cols, rows] :
       std::vector<std::pair<int, int>>{{5, 4}, {6, 6}, {7, 5}, {4, 3}}) {
    const Board now = MakeBoard(Charuco(cols, rows)), legacy = MakeBoard(Charuco(cols, rows, true));
    std::set<std::pair<int, int>> now_squares, legacy_squares;
    for (const BoardMarker& m : now.markers) {
      const auto [x, y] = SquareOf(now, m);
      now_squares.insert({x, rows % 2 == 0 ? rows - 1 - y : y});
    }
    for (const BoardMarker& m : legacy.markers) legacy_squares.insert(SquareOf(legacy, m));
    EXPECT_EQ(now_squares, legacy_squares) << cols << "x" << rows;
    if (rows % 2 == 0) {
      EXPECT_EQ(SquareOf(legacy, legacy.markers[0]), std::make_pair(0, 0));
      EXPECT_EQ(SquareOf(now, now.markers[0]), std::make_pair(1, 0));
    }
    // Ids row by row from the top, left to right, in both.
    for (size_t k = 1; k < legacy.markers.size(); ++k) {
      const auto a = SquareOf(legacy, legacy.markers[k - 1]),
                 c = SquareOf(legacy, legacy.markers[k]);
      EXPECT_TRUE(a.second < c.second || (a.second == c.second && a.first < c.first));
      EXPECT_EQ(legacy.markers[k].id, legacy.markers[k - 1].id + 1);
    }
    // The chessboard corners do not move.
    ASSERT_EQ(now.points.size(), legacy.points.size());
    for (size_t k = 0; k < now.points.size(); ++k) {
      EXPECT_EQ(now.points[k].position, legacy.points[k].position);
    }
  }
}

// Kalibr's GridCalibrationTargetAprilgrid: the (2 tagCols) x (2 tagRows) corner grid,
// point (r, c) at ((c/2)(1 + spacing) s + (c%2) s, (r/2)(1 + spacing) s + (r%2) s), and the
// corners of tag i at base, base+1, base+cols2+1, base+cols2 with
// base = (i / tagCols) * cols2 * 2 + (i % tagCols) * 2.
TEST(Board, AprilGridIsKalibrs) {
  BoardOptions o;
  o.type = "apriltag-grid";
  o.cols = 6;
  o.rows = 4;
  o.square = 0.088;
  o.spacing = 0.3;
  o.first_id = 3;
  const Board b = MakeBoard(o);
  EXPECT_EQ(b.dictionary, "tag36h11");
  const int cols2 = 12;
  ASSERT_EQ(b.points.size(), 12u * 8u);
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < cols2; ++c) {
      const Eigen::Vector3d kalibr((c / 2) * (1 + 0.3) * 0.088 + (c % 2) * 0.088,
                                   (r / 2) * (1 + 0.3) * 0.088 + (r % 2) * 0.088, 0);
      const BoardPoint& p = b.points[r * cols2 + c];
      EXPECT_EQ(p.id, r * cols2 + c);
      EXPECT_LT((p.position - kalibr).norm(), 1e-12);
    }
  }
  ASSERT_EQ(b.markers.size(), 24u);
  for (int i = 0; i < 24; ++i) {
    const int base = (i / 6) * cols2 * 2 + (i % 6) * 2;
    const int ids[4] = {base, base + 1, base + cols2 + 1, base + cols2};
    EXPECT_EQ(b.markers[i].id, 3 + i);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(b.markers[i].corners[k], b.points[ids[k]].position);
  }
  EXPECT_NEAR(b.width, 6 * 0.088 + 5 * 0.3 * 0.088, 1e-12);
}

// OpenCV's calcBoardCornerPositions (calibration sample) for the asymmetric grid:
// ((2 j + i % 2) s, i s) for row i, column j, y down; ours half a step inside the pattern.
TEST(Board, AsymmetricCirclesAreOpenCvsGrid) {
  BoardOptions o;
  o.type = "asymmetric-circles";
  o.cols = 4;
  o.rows = 11;
  o.square = 0.02;
  const Board b = MakeBoard(o);
  ASSERT_EQ(b.points.size(), 44u);
  for (int i = 0; i < 11; ++i) {
    for (int j = 0; j < 4; ++j) {
      const cv::Point3f p((2 * j + i % 2) * 0.02f, i * 0.02f, 0);
      const Eigen::Vector3d expected = FromOpenCv(b, p) + Eigen::Vector3d(0.01, -0.01, 0);
      EXPECT_LT((b.points[i * 4 + j].position - expected).norm(), 1e-7);
    }
  }
  EXPECT_DOUBLE_EQ(b.marker, 0.01);
}

TEST(Board, BadOptions) {
  BoardOptions o = Charuco(5, 7);
  o.marker = 0.05;
  ExpectInputError([&] { MakeBoard(o); }, "marker: the marker must be smaller than the square");
  o = Charuco(1, 7);
  ExpectInputError([&] { MakeBoard(o); }, "size: expected at least 2x2");
  o = Charuco(5, 7);
  o.dictionary = "4X4_50";
  o.first_id = 40;  // 17 markers from 40 > 50
  ExpectInputError([&] { MakeBoard(o); }, "needs 17 markers from id 40 but 4X4_50 holds 50");
  o.dictionary = "4x4_50";
  o.first_id = 0;
  ExpectInputError([&] { MakeBoard(o); }, "did you mean '4X4_50'");
  o = Charuco(5, 7);
  o.type = "checkerboard";
  o.marker = 0;
  o.dictionary = "";
  o.legacy = true;
  ExpectInputError([&] { MakeBoard(o); }, "legacy: only a ChArUco board has a legacy layout");
  o.legacy = false;
  o.type = "chessboard";
  ExpectInputError([&] { MakeBoard(o); }, "type: expected charuco, checkerboard");
  o.type = "apriltag-grid";
  o.spacing = 0.1;  // less than one of tag36h11's 8 cells
  ExpectInputError([&] { MakeBoard(o); }, "spacing: the gap between tags must be at least one");
  o.spacing = 0.3;
  o.dictionary = "tag25h9";
  o.cols = 6;
  o.rows = 6;  // 36 tags, tag25h9 has 35
  ExpectInputError([&] { MakeBoard(o); }, "needs 36 markers from id 0 but tag25h9 holds 35");
}

TEST(BoardJson, ReadsBackEveryType) {
  std::vector<BoardOptions> all = {Charuco(5, 7), Charuco(6, 4, true, 7)};
  for (const char* type : {"checkerboard", "circles", "asymmetric-circles", "apriltag-grid"}) {
    BoardOptions o;
    o.type = type;
    o.cols = 4;
    o.rows = 3;
    o.square = 0.03;
    all.push_back(o);
  }
  for (const BoardOptions& o : all) {
    const Board b = MakeBoard(o);
    const nlohmann::json doc = nlohmann::json::parse(BoardToJsonText(b));
    EXPECT_EQ(doc["format"], "vergence.board/1");
    const Board back = ParseBoardJson(BoardToJsonText(b), "board.json");
    EXPECT_EQ(back.type, b.type);
    EXPECT_EQ(back.legacy, b.legacy);
    EXPECT_EQ(back.first_id, b.first_id);
    EXPECT_EQ(back.dictionary, b.dictionary);
    ASSERT_EQ(back.points.size(), b.points.size());
    ASSERT_EQ(doc["points"].size(), b.points.size());
    for (size_t k = 0; k < b.points.size(); ++k) {
      EXPECT_EQ(doc["points"][k]["id"].get<int>(), b.points[k].id);
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(doc["points"][k]["xyz"][i].get<double>(), b.points[k].position[i]);
      }
    }
    ASSERT_EQ(doc["markers"].size(), b.markers.size());
  }
}

TEST(BoardJson, BadFilesNameTheField) {
  const std::string good = BoardToJsonText(MakeBoard(Charuco(5, 7)));
  auto edited = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json doc = nlohmann::json::parse(good);
    edit(doc);
    return doc.dump();
  };
  auto fails = [](const std::string& text, const std::string& part) {
    ExpectInputError([&] { ParseBoardJson(text, "b.json"); }, part);
  };
  fails(edited([](auto& d) { d["format"] = "vergence.rig/1"; }),
        "b.json: field 'format': expected \"vergence.board/1\"");
  fails(edited([](auto& d) { d.erase("square"); }), "b.json: field 'square': missing");
  fails(edited([](auto& d) { d["cols"] = "5"; }), "b.json: field 'cols': expected an integer");
  fails(edited([](auto& d) { d["marker"] = 0.5; }),
        "b.json: field 'marker': the marker must be smaller than the square");
  fails(edited([](auto& d) { d["dictionary"] = "4X4_5"; }), "b.json: field 'dictionary': expected");
  fails(edited([](auto& d) { d["rows"] = 1; }), "b.json: field 'cols': expected at least 2x2");
  fails(edited([](auto& d) { d["points"][3]["xyz"][0] = 0.5; }),
        "b.json: field 'points[3]': expected point 3 at the position the board's parameters give");
  fails(edited([](auto& d) { d["points"].erase(0); }),
        "b.json: field 'points': expected the board's 24 points, got 23");
  fails(edited([](auto& d) { d["legacy"] = 1; }), "b.json: field 'legacy': expected true or false");
  fails("{", "b.json:1: not valid JSON");
}

TEST(Kalibr, TargetFiles) {
  const BoardOptions april = ParseKalibrTarget(
      "target_type: 'aprilgrid' #gridtype\ntagCols: 6\ntagRows: 6\ntagSize: 0.088\n"
      "tagSpacing: 0.3\n",
      "april.yaml");
  EXPECT_EQ(april.type, "apriltag-grid");
  EXPECT_EQ(april.cols, 6);
  EXPECT_EQ(april.rows, 6);
  EXPECT_DOUBLE_EQ(april.square, 0.088);
  EXPECT_DOUBLE_EQ(april.spacing, 0.3);
  EXPECT_EQ(MakeBoard(april).points.size(), 144u);
  const BoardOptions checker = ParseKalibrTarget(
      "target_type: 'checkerboard'\ntargetCols: 6\ntargetRows: 7\nrowSpacingMeters: 0.06\n"
      "colSpacingMeters: 0.06\n",
      "checker.yaml");
  EXPECT_EQ(checker.type, "checkerboard");
  EXPECT_EQ(checker.cols, 7);
  EXPECT_EQ(checker.rows, 8);
  EXPECT_EQ(MakeBoard(checker).points.size(), 42u);  // Kalibr's 6 x 7 inner corners
  const BoardOptions circles = ParseKalibrTarget(
      "target_type: 'circlegrid'\ntargetCols: 6\ntargetRows: 7\nspacingMeters: 0.02\n"
      "asymmetricGrid: False\n",
      "circles.yaml");
  EXPECT_EQ(circles.type, "circles");
  ExpectInputError(
      [] { ParseKalibrTarget("target_type: 'aprilgrid'\ntagCols: 6\ntagRows: x\n", "t.yaml"); },
      "t.yaml:3: field 'tagRows': expected a whole number >= 1, got 'x'");
  ExpectInputError([] { ParseKalibrTarget("target_type: 'april'\n", "t.yaml"); },
                   "t.yaml:1: field 'target_type': expected aprilgrid, checkerboard or circlegrid");
  // The file and line lead the message, named once.
  EXPECT_EQ(vergence::testing::InputErrorMessage([] {
              ParseKalibrTarget("target_type: 'april'\n", "t.yaml");
            }).rfind("t.yaml:1: field 'target_type': expected", 0),
            0u);
  ExpectInputError(
      [] {
        ParseKalibrTarget(
            "target_type: checkerboard\ntargetCols: 6\ntargetRows: 7\n"
            "rowSpacingMeters: 0.06\ncolSpacingMeters: 0.05\n",
            "t.yaml");
      },
      "t.yaml:5: field 'colSpacingMeters'");
  ExpectInputError([] { ParseKalibrTarget("[1, 2", "t.yaml"); }, "t.yaml:1: not YAML");
  // A size out of range is named by the file's key and line, not by the board option.
  ExpectInputError(
      [] {
        ParseKalibrTarget(
            "target_type: 'aprilgrid'\ntagCols: 6\ntagRows: 6\ntagSize: -0.088\n"
            "tagSpacing: 0.3\n",
            "t.yaml");
      },
      "t.yaml:4: field 'tagSize': expected a length in metres in (0, 10], got '-0.088'");
  ExpectInputError(
      [] {
        ParseKalibrTarget(
            "target_type: circlegrid\ntargetCols: 6\ntargetRows: 7\nspacingMeters: 0\n", "t.yaml");
      },
      "t.yaml:4: field 'spacingMeters'");
}

}  // namespace
}  // namespace vergence::board
