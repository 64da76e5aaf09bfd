// The README's "A board cell from print to rig": its commands run as written there, in a folder
// where the test puts what the cell would record between them: each camera's image of the
// printed page (board/draw.h at 60 dpi) warped into the camera by the homography of the board's
// plane at each simulated tool pose (cv::warpPerspective, an independent renderer), the robot's
// poses and the cameras' intrinsics. The rigs the commands write against the simulator's truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "testing/rigs.h"
#include "vergence/board/board_json.h"
#include "vergence/board/draw.h"
#include "vergence/calibration/simulate.h"
#include "vergence/evidence/board_comparison.h"
#include "vergence/geometry/camera.h"
#include "vergence/imaging/image_file.h"
#include "vergence/io/rig_json.h"

namespace {

namespace fs = std::filesystem;
namespace board = vergence::board;
namespace calibration = vergence::calibration;
namespace evidence = vergence::evidence;
namespace geometry = vergence::geometry;
namespace imaging = vergence::imaging;
namespace io = vergence::io;
using vergence::testing::Result;

constexpr double kDpi = 60;
constexpr int kPoses = 20;
// Detected corners are not the simulated 0.3 px: the tolerance is looser than the unit tests'.
constexpr double kMaxCentreErrorMm = 3.0;
constexpr double kMaxRelativeCentreErrorMm = 5.0;
constexpr double kMaxFocalRelError = 0.01;

// The commands of the README's section `heading`: its first ```sh block, continuation lines
// joined, each without the leading "vergence ".
std::vector<std::string> ReadmeCommands(const std::string& heading) {
  std::ifstream f(std::string(VERGENCE_SOURCE_DIR) + "/README.md");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const size_t at = text.find("\n" + heading + "\n");
  if (at == std::string::npos) return {};
  const size_t open = text.find("```sh\n", at);
  const size_t close = text.find("\n```", open + 6);
  if (open == std::string::npos || close == std::string::npos) return {};
  std::istringstream block(text.substr(open + 6, close - open - 6));
  std::vector<std::string> out;
  std::string line, command;
  while (std::getline(block, line)) {
    const bool more = !line.empty() && line.back() == '\\';
    if (more) line.pop_back();
    command += line;
    if (more) continue;
    const std::string prefix = "vergence ";
    if (command.rfind(prefix, 0) == 0) out.push_back(command.substr(prefix.size()));
    command.clear();
  }
  return out;
}

// The cell's truth: the board cell's two cameras without distortion (the page's image is then
// exactly a homography of it).
geometry::Rig Truth() {
  geometry::Rig rig = evidence::BoardCellRig(vergence::testing::PaperRig());
  for (geometry::Camera& c : rig.cameras) c.distortion.clear();
  return rig;
}

// cell/poses.csv and cell/poseNN_camC.png: the printed page seen at each pose.
void RecordCell(const board::Board& board, const geometry::Rig& truth, const fs::path& cell) {
  calibration::BoardSimulationOptions so;
  so.design.poses = kPoses;
  so.board_in_tool = evidence::BoardCellBoardInTool();
  so.design.seed = 5;
  const calibration::BoardRecording rec = calibration::SimulateBoardOnTool(truth, board, so);
  fs::create_directories(cell);
  std::ofstream poses(cell / "poses.csv");
  poses << "x,y,z,qw,qx,qy,qz\n";
  const imaging::Image page = board::BoardImage(board, kDpi);
  const cv::Mat printed(page.height, page.width, CV_8UC1, const_cast<uint8_t*>(page.pixels.data()));
  // The page at 60 dpi is about 2.4 times finer than the camera sees it: smoothed first, so
  // that the warp's bilinear sampling does not alias the markers' bits.
  cv::Mat src;
  cv::GaussianBlur(printed, src, cv::Size(0, 0), 1.0);
  for (int k = 0; k < kPoses; ++k) {
    const io::MotionSample& m = rec.log.samples[k];
    poses << m.position.x() << "," << m.position.y() << "," << m.position.z() << ","
          << m.orientation.w() << "," << m.orientation.x() << "," << m.orientation.y() << ","
          << m.orientation.z() << "\n";
    for (int i = 0; i < 2; ++i) {
      const geometry::Camera& cam = truth.cameras[i];
      std::vector<cv::Point2f> on_page, in_image;
      for (const board::BoardPoint& p : board.points) {
        const Eigen::Vector2d a = board::PixelOf(board, kDpi, p.position);
        const std::optional<Eigen::Vector2d> b =
            geometry::ProjectPixel(cam, rec.board_in_W[k] * p.position);
        if (!b) continue;
        on_page.emplace_back(a.x(), a.y());
        in_image.emplace_back(b->x(), b->y());
      }
      cv::Mat dst(cam.height, cam.width, CV_8UC1, cv::Scalar(128));
      // The printed face turned toward the camera (the back of the board shows nothing).
      const Eigen::Vector3d normal = rec.board_in_W[k].linear().col(2);
      if (on_page.size() >= 4 && normal.dot(cam.c - rec.board_in_W[k].translation()) > 0) {
        const cv::Mat H = cv::findHomography(on_page, in_image);
        cv::warpPerspective(src, dst, H, dst.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                            cv::Scalar(128));
      }
      imaging::Image img;
      img.width = dst.cols;
      img.height = dst.rows;
      img.channels = 1;
      img.pixels.assign(dst.data, dst.data + dst.total());
      const std::vector<uint8_t> png = imaging::EncodePng(img);
      char name[64];
      std::snprintf(name, sizeof name, "pose%02d_cam%d.png", k, i);
      std::ofstream(cell / name, std::ios::binary)
          .write(reinterpret_cast<const char*>(png.data()),
                 static_cast<std::streamsize>(png.size()));
    }
  }
}

class ReadmeBoardCell : public vergence::testing::CliTest {
 protected:
  // `vergence ARGS` with the scratch folder as the working directory, as a user runs the
  // README's commands in the cell's folder.
  Result RunHere(const std::string& args) {
    return vergence::testing::Shell(std::string(VERGENCE_BINARY) + " " + args, dir_, dir_);
  }
};

TEST_F(ReadmeBoardCell, TheReadmesCommandsCalibrateTheCell) {
  const std::vector<std::string> commands = ReadmeCommands("### A board cell from print to rig");
  ASSERT_EQ(commands.size(), 4u) << "the README's board cell section has changed";
  ASSERT_EQ(commands[0].rfind("board ", 0), 0u) << commands[0];
  const Result made = RunHere(commands[0]);
  ASSERT_EQ(made.code, 0) << made.err;
  const board::Board board = board::ReadBoard(Out("board.json"));
  const geometry::Rig truth = Truth();
  RecordCell(board, truth, dir_ / "cell");
  geometry::Rig intrinsics = truth;
  for (geometry::Camera& c : intrinsics.cameras) c.has_extrinsics = false;
  Write("intrinsics.json", io::RigToJson(intrinsics).dump(1));
  for (size_t k = 1; k < commands.size(); ++k) {
    const Result r = RunHere(commands[k]);
    ASSERT_EQ(r.code, 0) << commands[k] << "\n" << r.err;
  }
  // With the robot's poses: the cameras in the robot's base.
  const geometry::Rig rig = io::ReadVergenceRig(Out("rig.json")).rig;
  ASSERT_EQ(rig.cameras.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(1e3 * calibration::CentreError(rig.cameras[i], truth.cameras[i]), kMaxCentreErrorMm)
        << i;
  }
  // Without them: the second camera relative to the first, and the intrinsics.
  const geometry::Rig hand = io::ReadVergenceRig(Out("hand_rig.json")).rig;
  ASSERT_EQ(hand.cameras.size(), 2u);
  const Eigen::Vector3d rel = truth.cameras[0].R * (truth.cameras[1].c - truth.cameras[0].c);
  EXPECT_LT(1e3 * (hand.cameras[1].c - rel).norm(), kMaxRelativeCentreErrorMm);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::abs(hand.cameras[i].K(0, 0) / truth.cameras[i].K(0, 0) - 1), kMaxFocalRelError)
        << i;
  }
}

}  // namespace
