// vergence board and track-markers --board end to end through the binary: the board file read
// back by the library's reader, the PNG by libpng, the points CSV by the reader calibrate uses,
// bad input refused with exit 2 naming the flag.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_fixture.h"
#include "vergence/board/board_json.h"
#include "vergence/board/draw.h"
#include "vergence/imaging/image_file.h"
#include "vergence/io/motions_csv.h"

namespace vergence::testing {
namespace {

class BoardCli : public CliTest {};

TEST_F(BoardCli, WritesTheBoardItsSvgAndPng) {
  const Result r =
      Run("board --type charuco --size 7x5 --square 0.035 --marker 0.026 "
          "--dictionary 5X5_100 --first-id 3 -o " +
          Out("b.json") + " --svg " + Out("b.svg") + " --png " + Out("b.png") + " --dpi 150");
  ASSERT_EQ(r.code, 0) << r.err;
  const board::Board b = board::ReadBoard(Out("b.json"));
  EXPECT_EQ(b.points.size(), 24u);
  EXPECT_EQ(b.markers.front().id, 3);
  EXPECT_EQ(b.dictionary, "5X5_100");
  const imaging::Image png = imaging::ReadImage(Out("b.png"), 1);
  EXPECT_EQ(png.width, std::lround(board::PageSize(b).x() / 0.0254 * 150));
  EXPECT_NE(Slurp(dir_ / "b.svg").find("width=\""), std::string::npos);
  const Result kalibr = Run("board --from-kalibr " +
                            Write("t.yaml",
                                  "target_type: aprilgrid\ntagCols: 3\ntagRows: 2\n"
                                  "tagSize: 0.05\ntagSpacing: 0.3\n") +
                            " -o " + Out("k.json"));
  ASSERT_EQ(kalibr.code, 0) << kalibr.err;
  EXPECT_EQ(board::ReadBoard(Out("k.json")).points.size(), 24u);
}

TEST_F(BoardCli, BadInputExitsTwoNamingTheFlag) {
  Result r = Run("board --type charuco --size 7by5 --square 0.03 -o " + Out("b.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--size: expected COLSxROWS"), std::string::npos) << r.err;
  r = Run("board --type charuco --size 7x5 --square 0.03 --marker 0.04 -o " + Out("b.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--marker: the marker must be smaller"), std::string::npos) << r.err;
  r = Run("board --type checkerboard --size 7x5 --square 0.03 --legacy -o " + Out("b.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--legacy"), std::string::npos) << r.err;
  r = Run("board --type charuco --size 7x5 --square 0.03 --png " + Out("b.png") + " --dpi 5 -o " +
          Out("b.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--dpi"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "b.json"));
  r = Run("board --from-kalibr " + Write("bad.yaml", "target_type: aprilgrid\ntagCols: 3\n") +
          " -o " + Out("b.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.yaml:1: field 'tagRows': missing"), std::string::npos) << r.err;
}

// The page warped into a 1280 x 720 camera image (pose 0), a grey image (pose 1).
void WriteViews(const board::Board& b, const fs::path& dir) {
  imaging::Image page = board::BoardImage(b, 100);
  const cv::Mat src(page.height, page.width, CV_8UC1, page.pixels.data());
  const cv::Mat H = (cv::Mat_<double>(3, 3) << 0.8, -0.05, 640 - 0.8 * page.width / 2, 0.05, 0.8,
                     360 - 0.8 * page.height / 2, 0, 0, 1);
  cv::Mat dst;
  cv::warpPerspective(src, dst, H, cv::Size(1280, 720), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(128));
  const std::vector<uint8_t> png = imaging::EncodePng(dst.data, 1280, 720, 1, dst.step);
  Spit(dir / "pose00_cam0.png", std::string(png.begin(), png.end()));
  const std::vector<uint8_t> grey(1280 * 720, 128);
  const std::vector<uint8_t> blank = imaging::EncodePng(grey.data(), 1280, 720, 1, 1280);
  Spit(dir / "pose01_cam0.png", std::string(blank.begin(), blank.end()));
}

TEST_F(BoardCli, TrackMarkersWithABoard) {
  ASSERT_EQ(Run("board --type charuco --size 6x4 --square 0.03 -o " + Out("b.json")).code, 0);
  ASSERT_EQ(Run("board --type charuco --size 6x4 --square 0.03 --legacy -o " + Out("l.json")).code,
            0);
  fs::create_directories(dir_ / "images");
  WriteViews(board::ReadBoard(Out("b.json")), dir_ / "images");
  const std::string poses =
      Write("poses.csv", "x,y,z,qw,qx,qy,qz\n0.5,0,0.3,1,0,0,0\n0.5,0.1,0.3,1,0,0,0\n");
  const std::string inputs = "track-markers --poses " + poses + " --images " + Out("images") +
                             " --cameras 1 --pattern 'pose{NN}_cam{C}.png' ";
  const Result r = Run(inputs + "--board " + Out("b.json") + " --points " + Out("p.csv") +
                       " --summary " + Out("s.json") + " -o " + Out("log.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<io::PointObservation> points =
      io::ReadPointObservations(Out("p.csv"), 2, 1);  // the reader calibrate --points uses
  EXPECT_EQ(points.size(), 15u);                      // every inner corner of pose 0
  for (const io::PointObservation& p : points) EXPECT_EQ(p.sample, 0);
  const nlohmann::json s = nlohmann::json::parse(Slurp(dir_ / "s.json"));
  EXPECT_EQ(s["format"], "vergence.tracking/1");
  EXPECT_EQ(s["images_read"], 2);
  EXPECT_EQ(s["views"], 1);
  EXPECT_EQ(s["rejected_views"], 1);
  EXPECT_EQ(s["rejected"]["board not found"], 1);
  EXPECT_EQ(s["per_view"][0]["points"], 15);
  EXPECT_TRUE(s["per_view"][1]["rejected"].is_string());
  // The images show the current layout; a legacy board file is refused, naming --legacy.
  const Result wrong = Run(inputs + "--board " + Out("l.json") + " --points " + Out("q.csv") +
                           " -o " + Out("log2.csv"));
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("--legacy"), std::string::npos) << wrong.err;
  EXPECT_NE(wrong.err.find("pose00_cam0.png"), std::string::npos) << wrong.err;
  EXPECT_FALSE(fs::exists(dir_ / "q.csv"));
  // One marker's options do not mix with a board.
  EXPECT_EQ(Run(inputs + "--board " + Out("b.json") + " --marker-id 3 --points " + Out("q.csv") +
                " -o " + Out("log3.csv"))
                .code,
            2);
}

}  // namespace
}  // namespace vergence::testing
