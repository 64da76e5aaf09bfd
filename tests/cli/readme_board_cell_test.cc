// The README's "A board cell from print to rig": its commands run as written there, in a folder
// where the test puts the simulated cell's rig (cell_rig.json) that simulate-log --board renders
// the board's recording from. The rigs the commands write against that truth: with the robot's
// poses each camera in the base and the board on the tool, without them the second camera
// relative to the first and the intrinsics.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "testing/rigs.h"
#include "vergence/board/board_json.h"
#include "vergence/calibration/simulate.h"
#include "vergence/evidence/board_comparison.h"
#include "vergence/geometry/camera.h"
#include "vergence/io/rig_json.h"

namespace {

namespace fs = std::filesystem;
namespace board = vergence::board;
namespace calibration = vergence::calibration;
namespace evidence = vergence::evidence;
namespace geometry = vergence::geometry;
namespace io = vergence::io;
using vergence::testing::Result;

// The board's points are detected in rendered images (within a quarter pixel of the truth:
// tests/cli/board_sim_cli_test.cc), 20 poses; the intrinsics without the robot from the same.
constexpr double kMaxCentreErrorMm = 0.5;
constexpr double kMaxAngleErrorDeg = 0.05;
constexpr double kMaxRelativeCentreErrorMm = 1.0;
constexpr double kMaxFocalRelError = 0.002;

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

// The cell's truth: the board cell's two cameras (1280 x 720, about 1 m from the board, their
// distortion kept).
geometry::Rig Truth() { return evidence::BoardCellRig(vergence::testing::PaperRig()); }

double AngleDeg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A * B.transpose()).angle() * 180 / M_PI;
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
  ASSERT_EQ(commands.size(), 5u) << "the README's board cell section has changed";
  ASSERT_EQ(commands[0].rfind("board ", 0), 0u) << commands[0];
  ASSERT_EQ(commands[1].rfind("simulate-log ", 0), 0u) << commands[1];
  ASSERT_NE(commands[1].find("--true cell_rig.json"), std::string::npos) << commands[1];
  const geometry::Rig truth = Truth();
  Write("cell_rig.json", io::RigToJson(truth).dump(1));
  for (const std::string& command : commands) {
    const Result r = RunHere(command);
    ASSERT_EQ(r.code, 0) << command << "\n" << r.err;
  }
  ASSERT_TRUE(fs::exists(dir_ / "cell/import.json"));
  // With the robot's poses: the cameras in the robot's base, the board on the tool (simulate-log
  // without --tool-offset: the tool's axes, the board's centre at the tool's origin).
  const io::RigFile rig = io::ReadVergenceRig(Out("rig.json"));
  ASSERT_EQ(rig.rig.cameras.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    std::printf("camera %d: centre %.4f mm, rotation %.5f deg\n", i,
                1e3 * calibration::CentreError(rig.rig.cameras[i], truth.cameras[i]),
                AngleDeg(rig.rig.cameras[i].R, truth.cameras[i].R));
    EXPECT_LT(1e3 * calibration::CentreError(rig.rig.cameras[i], truth.cameras[i]),
              kMaxCentreErrorMm)
        << i;
    EXPECT_LT(AngleDeg(rig.rig.cameras[i].R, truth.cameras[i].R), kMaxAngleErrorDeg) << i;
  }
  const board::Board board = board::ReadBoard(Out("board.json"));
  ASSERT_TRUE(rig.document.contains("board_in_tool"));
  const nlohmann::json& bt = rig.document["board_in_tool"];
  const Eigen::Vector3d t(bt["t"][0].get<double>(), bt["t"][1].get<double>(),
                          bt["t"][2].get<double>());
  EXPECT_LT(1e3 * (t - Eigen::Vector3d(-board.width / 2, -board.height / 2, 0)).norm(),
            kMaxCentreErrorMm)
      << bt.dump();
  // Without them: the second camera relative to the first, and the intrinsics.
  const geometry::Rig hand = io::ReadVergenceRig(Out("hand_rig.json")).rig;
  ASSERT_EQ(hand.cameras.size(), 2u);
  const Eigen::Vector3d rel = truth.cameras[0].R * (truth.cameras[1].c - truth.cameras[0].c);
  std::printf("hand: relative centre %.4f mm, focal %.5f %.5f\n",
              1e3 * (hand.cameras[1].c - rel).norm(),
              hand.cameras[0].K(0, 0) / truth.cameras[0].K(0, 0) - 1,
              hand.cameras[1].K(0, 0) / truth.cameras[1].K(0, 0) - 1);
  EXPECT_LT(1e3 * (hand.cameras[1].c - rel).norm(), kMaxRelativeCentreErrorMm);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::abs(hand.cameras[i].K(0, 0) / truth.cameras[i].K(0, 0) - 1), kMaxFocalRelError)
        << i;
  }
}

}  // namespace
