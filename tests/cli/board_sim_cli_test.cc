// Rendered board recordings end to end through the binary: simulate-log --board renders every
// board type on the tool in both cameras of a 1280 x 720 stereo rig at random poses, and
// track-markers --board detects them; every point found must lie within a sub-pixel bound of
// the truth, the board's point projected through the true camera (geometry::ProjectPixel) at
// the pose in the log, independently of the renderer. Also partial views, the occluder, the
// two ChArUco layouts and board files that do not match the images.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "cli_fixture.h"
#include "vergence/board/board_json.h"
#include "vergence/geometry/camera.h"
#include "vergence/imaging/image_file.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"

namespace vergence::testing {
namespace {

// Every chessboard corner and circle centre found within this of the truth (pixels), at 0.7 px
// blur and 1.5 DN noise (simulate-log's defaults).
constexpr double kMaxErrorPx = 0.25;
// AprilTag corners are the outer corners of a black square on white (not the crossing of a
// chessboard): cornerSubPix is pulled by the blur along the diagonal.
constexpr double kMaxTagCornerErrorPx = 0.5;
// The board's centre in the tool frame (simulate-log --tool-offset; the board's axes are the
// tool's).
const Eigen::Vector3d kCentreInTool(0.01, -0.02, 0.06);

class BoardSimCli : public CliTest {
 protected:
  // The paper-like rig with 1280 x 720 images (cx, cy at the centre, f 1400 px).
  std::string Rig1280() {
    nlohmann::json rig = nlohmann::json::parse(Slurp(Rig()));
    for (auto& cam : rig["cameras"]) {
      cam["image_size"] = {1280, 720};
      cam["K"] = {{1400, 0, 640}, {0, 1400, 360}, {0, 0, 1}};
    }
    return Write("rig1280.json", rig.dump());
  }

  // simulate-log --board into the recording folder `name`/ with `extra` options; returns its
  // result.
  Result Simulate(const std::string& board, const std::string& name, int samples,
                  const std::string& extra = "") {
    return Run("simulate-log --true " + Rig1280() + " --board " + board + " --samples " +
               std::to_string(samples) +
               " --box x=-0.08:0.08,y=-0.12:0.12,z=-0.08:0.08 --max-tilt 35 --tool-offset 0.01,"
               "-0.02,0.06 --seed 11 -o " +
               Out(name) + " " + extra);
  }

  // track-markers --board on the recording folder `name`/.
  Result Track(const std::string& board, const std::string& name, const std::string& extra = "") {
    return Run("track-markers --board " + board + " --recording " + Out(name) + " --points " +
               Out(name + "_pts.csv") + " --summary " + Out(name + "_sum.json") + " -o " +
               Out(name + "_log.csv") + " --quiet " + extra);
  }

  // The truth of every point found: its projection through the true camera at the logged pose
  // (with `turned`, of the point a half turn about the board's centre puts in its place).
  // Returns the worst error; `found[(sample, camera)]` counts the points of each view.
  double WorstError(const std::string& board_file, const std::string& name,
                    std::map<std::pair<int, int>, int>* found = nullptr, bool turned = false) {
    const board::Board b = board::ReadBoard(board_file);
    const geometry::Rig rig = io::ReadVergenceRig(Out("rig1280.json")).rig;
    io::MotionReadOptions ro;
    ro.require_pixels = false;
    const io::MotionLog log = io::ReadMotions(Out(name + "/motions.csv"), ro);
    const std::vector<io::PointObservation> points =
        io::ReadPointObservations(Out(name + "_pts.csv"), static_cast<int>(log.samples.size()), 2);
    const Eigen::Vector3d t = kCentreInTool - Eigen::Vector3d(b.width / 2, b.height / 2, 0);
    double worst = 0;
    for (const io::PointObservation& p : points) {
      const io::MotionSample& s = log.samples[p.sample];
      const int index = b.PointIndex(p.point);
      EXPECT_GE(index, 0) << p.point;
      if (index < 0) continue;
      Eigen::Vector3d q = b.points[index].position;
      if (turned) q = Eigen::Vector3d(b.width - q.x(), b.height - q.y(), 0);
      const Eigen::Vector3d r = s.position + s.orientation * (q + t);
      const std::optional<Eigen::Vector2d> truth = geometry::ProjectPixel(rig.cameras[p.camera], r);
      EXPECT_TRUE(truth.has_value());
      if (!truth) continue;
      worst = std::max(worst, (p.uv - *truth).norm());
      if (found) ++(*found)[{p.sample, p.camera}];
    }
    EXPECT_FALSE(points.empty());
    return worst;
  }

  std::string MakeBoard(const std::string& name, const std::string& args) {
    const Result r = Run("board " + args + " -o " + Out(name));
    EXPECT_EQ(r.code, 0) << r.err;
    return Out(name);
  }
};

TEST_F(BoardSimCli, EveryBoardTypeIsDetectedAtTheTruth) {
  const std::vector<std::pair<std::string, std::string>> boards = {
      {"charuco", "--type charuco --size 7x5 --square 0.035"},
      {"charuco-even", "--type charuco --size 6x4 --square 0.04"},
      {"charuco-legacy", "--type charuco --size 6x4 --square 0.04 --legacy"},
      {"checkerboard", "--type checkerboard --size 8x5 --square 0.03"},
      {"asymmetric", "--type asymmetric-circles --size 4x11 --square 0.02"},
      {"apriltag", "--type apriltag-grid --size 6x4 --square 0.03"},
  };
  for (const auto& [name, args] : boards) {
    const std::string board = MakeBoard(name + ".json", args);
    const Result sim = Simulate(board, name, 4);
    ASSERT_EQ(sim.code, 0) << sim.err;
    const Result track = Track(board, name);
    ASSERT_EQ(track.code, 0) << track.err;
    std::map<std::pair<int, int>, int> found;
    const double worst = WorstError(board, name, &found);
    std::printf("%s: worst %.3f px over %zu views\n", name.c_str(), worst, found.size());
    EXPECT_LT(worst, name == "apriltag" ? kMaxTagCornerErrorPx : kMaxErrorPx) << name;
    EXPECT_GE(found.size(), 6u) << name << ": views with points, of 8";
  }
}

// The rendered folder is a recording as import-recording writes it (import.json with the rig's
// cameras in order, images.csv, motions.csv, robot.csv, intrinsics.json): track-markers
// --recording reads it, and calibrate --board on its points, from the intrinsics it holds,
// gives the true rig: each camera's centre and rotation, and the board's pose on the tool.
TEST_F(BoardSimCli, ARenderedRecordingCalibratesToTheTruth) {
  constexpr double kMaxCentreErrorMm = 0.5, kMaxAngleErrorDeg = 0.05;
  const std::string board_file = MakeBoard("cell.json", "--type charuco --size 7x5 --square 0.035");
  const Result sim = Simulate(board_file, "cell", 12);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const geometry::Rig truth = io::ReadVergenceRig(Out("rig1280.json")).rig;
  const nlohmann::json imported = nlohmann::json::parse(Slurp(dir_ / "cell/import.json"));
  EXPECT_EQ(imported["format"], "vergence.import/1");
  ASSERT_EQ(imported["cameras"].size(), truth.cameras.size());
  for (size_t i = 0; i < truth.cameras.size(); ++i) {
    EXPECT_EQ(imported["cameras"][i]["name"], truth.cameras[i].name);
  }
  EXPECT_EQ(imported["rows"], 12);
  EXPECT_EQ(imported["images_kept"], 24);
  const Result track = Track(board_file, "cell");
  ASSERT_EQ(track.code, 0) << track.err;
  EXPECT_LT(WorstError(board_file, "cell"), kMaxErrorPx);
  const Result cal = Run("calibrate --log " + Out("cell_log.csv") + " --init " +
                         Out("cell/intrinsics.json") + " --board " + board_file + " --points " +
                         Out("cell_pts.csv") + " -o " + Out("cell_rig.json") + " --quiet");
  ASSERT_EQ(cal.code, 0) << cal.err;
  const io::RigFile rig = io::ReadVergenceRig(Out("cell_rig.json"));
  ASSERT_EQ(rig.rig.cameras.size(), truth.cameras.size());
  auto angle_deg = [](const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
    return Eigen::AngleAxisd(A * B.transpose()).angle() * 180 / M_PI;
  };
  for (size_t i = 0; i < truth.cameras.size(); ++i) {
    const geometry::Camera &est = rig.rig.cameras[i], &cam = truth.cameras[i];
    EXPECT_LT(1e3 * (est.c - cam.c).norm(), kMaxCentreErrorMm) << cam.name;
    EXPECT_LT(angle_deg(est.R, cam.R), kMaxAngleErrorDeg) << cam.name;
  }
  // The board's pose on the tool: its axes the tool's, its centre at --tool-offset.
  const board::Board b = board::ReadBoard(board_file);
  ASSERT_TRUE(rig.document.contains("board_in_tool")) << rig.document.dump();
  const nlohmann::json& bt = rig.document["board_in_tool"];
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = bt["R"][r][c].get<double>();
    t[r] = bt["t"][r].get<double>();
  }
  const Eigen::Vector3d t_true = kCentreInTool - Eigen::Vector3d(b.width / 2, b.height / 2, 0);
  EXPECT_LT(1e3 * (t - t_true).norm(), kMaxCentreErrorMm);
  EXPECT_LT(angle_deg(R, Eigen::Matrix3d::Identity()), kMaxAngleErrorDeg);
}

// A folder that is neither empty nor a recording is not replaced: exit 2, the folder as it was,
// nothing left beside it.
TEST_F(BoardSimCli, ARecordingIsNotWrittenOverAnotherFolder) {
  const std::string board_file = MakeBoard("b.json", "--type charuco --size 7x5 --square 0.035");
  fs::create_directories(dir_ / "taken");
  Write("taken/notes.txt", "mine");
  const Result r = Simulate(board_file, "taken", 2);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("neither empty nor a previous import"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(dir_ / "taken/notes.txt"), "mine");
  EXPECT_FALSE(fs::exists(dir_ / "taken/import.json"));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) entries += e.path().filename() != "b.json";
  EXPECT_EQ(entries, 2) << "rig1280.json and taken/ only";
}

// Part of the board outside the image: a ChArUco or AprilTag board gives the points it shows,
// with their ids, each at the truth; every point well inside the image is among them.
TEST_F(BoardSimCli, PartialViewsGiveTheirVisibleIds) {
  const std::vector<std::pair<std::string, std::string>> boards = {
      {"charuco", "--type charuco --size 7x5 --square 0.035"},
      {"apriltag", "--type apriltag-grid --size 6x4 --square 0.03"},
  };
  const geometry::Rig rig = io::ReadVergenceRig(Rig1280()).rig;
  for (const auto& [name, args] : boards) {
    const std::string board_file = MakeBoard(name + ".json", args);
    // The board's centre 0.31 to 0.33 m to the side: at the images' edge.
    const Result sim = Run("simulate-log --true " + Out("rig1280.json") + " --board " + board_file +
                           " --samples 3 --box x=-0.02:0.02,y=0.31:0.33,z=-0.05:0.05 "
                           "--max-tilt 10 --tool-offset 0.01,-0.02,0.06 --seed 4 -o " +
                           Out(name));
    ASSERT_EQ(sim.code, 0) << sim.err;
    ASSERT_EQ(Track(board_file, name).code, 0);
    std::map<std::pair<int, int>, int> found;
    EXPECT_LT(WorstError(board_file, name, &found),
              name == "apriltag" ? kMaxTagCornerErrorPx : kMaxErrorPx);
    const board::Board b = board::ReadBoard(board_file);
    io::MotionReadOptions ro;
    ro.require_pixels = false;
    const io::MotionLog log = io::ReadMotions(Out(name + "/motions.csv"), ro);
    const Eigen::Vector3d t = kCentreInTool - Eigen::Vector3d(b.width / 2, b.height / 2, 0);
    int partial = 0;
    for (const auto& [view, n] : found) {
      const io::MotionSample& s = log.samples[view.first];
      const geometry::Camera& cam = rig.cameras[view.second];
      int inside = 0, well_inside = 0;  // the board's points in the image; a square inside it
      for (const board::BoardPoint& p : b.points) {
        const auto uv = geometry::ProjectPixel(cam, s.position + s.orientation * (p.position + t));
        const double m = 60;
        inside += uv && uv->x() > 0 && uv->y() > 0 && uv->x() < 1280 && uv->y() < 720;
        well_inside += uv && uv->x() > m && uv->y() > m && uv->x() < 1280 - m && uv->y() < 720 - m;
      }
      EXPECT_LE(n, inside) << name << " view " << view.first << "," << view.second;
      EXPECT_GE(n, well_inside) << name << " view " << view.first << "," << view.second;
      partial += inside < static_cast<int>(b.points.size()) && n > 0;
    }
    EXPECT_GE(partial, 2) << name << ": views with part of the board outside the image";
  }
}

// A box fixed in front of the board hides its left part: no point under it is reported, the
// others are at the truth.
TEST_F(BoardSimCli, TheOccluderHidesItsPoints) {
  const std::string board_file = MakeBoard("b.json", "--type charuco --size 7x5 --square 0.035");
  const Result sim =
      Simulate(board_file, "occ", 3, "--occluder x=-0.02:0.08,y=-0.02:0.2,z=0.01:0.02");
  ASSERT_EQ(sim.code, 0) << sim.err;
  ASSERT_EQ(Track(board_file, "occ").code, 0);
  EXPECT_LT(WorstError(board_file, "occ"), kMaxErrorPx);
  const board::Board b = board::ReadBoard(board_file);
  const std::vector<io::PointObservation> points =
      io::ReadPointObservations(Out("occ_pts.csv"), 3, 2);
  ASSERT_FALSE(points.empty());
  for (const io::PointObservation& p : points) {
    EXPECT_GT(b.points[b.PointIndex(p.point)].position.x(), 0.08) << "point " << p.point;
  }
}

// The images show one ChArUco layout, the board file says the other: exit 2 naming --legacy
// (never corners numbered as the mirror of the truth); a board file of another dictionary or
// size: exit 2 naming the file; no partial output.
TEST_F(BoardSimCli, ABoardFileThatDoesNotMatchTheImagesExitsTwo) {
  for (bool printed_legacy : {false, true}) {
    const std::string legacy = printed_legacy ? " --legacy" : "";
    const std::string printed =
        MakeBoard("printed.json", "--type charuco --size 6x4 --square 0.04" + legacy);
    const std::string other =
        MakeBoard("other.json", "--type charuco --size 6x4 --square 0.04" +
                                    std::string(printed_legacy ? "" : " --legacy"));
    ASSERT_EQ(Simulate(printed, "lay", 2).code, 0);
    const Result r = Track(other, "lay");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(printed_legacy ? "with --legacy" : "without --legacy"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("other.json"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "lay_pts.csv"));
  }
  const std::string printed = MakeBoard("c.json", "--type charuco --size 7x5 --square 0.035");
  ASSERT_EQ(Simulate(printed, "mis", 2).code, 0);
  for (const std::string& args :
       {std::string("--type charuco --size 7x5 --square 0.035 --dictionary 5X5_100"),
        std::string("--type charuco --size 5x4 --square 0.035"),
        std::string("--type checkerboard --size 9x6 --square 0.03"),
        std::string("--type apriltag-grid --size 6x4 --square 0.03")}) {
    const std::string wrong = MakeBoard("wrong.json", args);
    const Result r = Track(wrong, "mis");
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("--board " + wrong), std::string::npos) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("does not match the images"), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "mis_pts.csv")) << args;
  }
}

// Boards that a half turn maps onto themselves, turned through every in-plane angle so that the
// detector numbers some views from the other end: with the rig estimate and the board's pose
// on the tool, every view is numbered as the truth; without, every kept view is numbered
// alike (the truth, or the truth turned as a whole), views are renumbered and the dropped are
// counted in the summary, with a warning that names --rig. Checkerboards and symmetric circle
// grids alike.
TEST_F(BoardSimCli, HalfTurnSymmetricBoardsAreNumberedAlikeInEveryView) {
  const std::vector<std::pair<std::string, std::string>> boards = {
      {"checker", "--type checkerboard --size 8x6 --square 0.03"},
      {"circles", "--type circles --size 7x5 --square 0.03"},
  };
  // The true rig with the board's pose on the tool, as calibrate --board writes it.
  nlohmann::json rig = nlohmann::json::parse(Slurp(Rig1280()));
  for (const auto& [name, args] : boards) {
    const std::string board_file = MakeBoard(name + ".json", args);
    const board::Board b = board::ReadBoard(board_file);
    const Eigen::Vector3d t = kCentreInTool - Eigen::Vector3d(b.width / 2, b.height / 2, 0);
    rig["board_in_tool"] = {{"R", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, {"t", {t.x(), t.y(), t.z()}}};
    const std::string with_board = Write("rig_" + name + ".json", rig.dump());
    const Result sim = Simulate(board_file, name, 10, "--board-spin 180");
    ASSERT_EQ(sim.code, 0) << sim.err;
    // Without a rig: consistency across the views.
    const Result cons = Track(board_file, name);
    ASSERT_EQ(cons.code, 0) << cons.err;
    const double as_is = WorstError(board_file, name),
                 turned = WorstError(board_file, name, nullptr, true);
    EXPECT_LT(std::min(as_is, turned), kMaxErrorPx) << name << ": one numbering for every view";
    const nlohmann::json s = nlohmann::json::parse(Slurp(dir_ / (name + "_sum.json")));
    ASSERT_TRUE(s["half_turn"].is_object()) << s.dump();
    EXPECT_EQ(s["half_turn"]["method"], "consistency");
    EXPECT_GT(s["half_turn"]["renumbered"].get<int>(), 0) << name << ": the detector turned none";
    EXPECT_LE(s["half_turn"]["dropped"].get<int>(), 4) << s.dump();
    EXPECT_GE(s["views"].get<int>(), 14) << name << ": views with points, of 20";
    int dropped = 0;
    for (const auto& [reason, n] : s["rejected"].items())
      dropped += reason.find("half-turn") == 0 ? n.get<int>() : 0;
    EXPECT_EQ(dropped, s["half_turn"]["dropped"].get<int>());
    EXPECT_EQ(dropped > 0, cons.err.find("--rig RIG") != std::string::npos) << cons.err;
    // With the rig estimate and the board's pose on the tool: the truth's numbering.
    const Result pred = Track(board_file, name, "--rig " + with_board);
    ASSERT_EQ(pred.code, 0) << pred.err;
    EXPECT_LT(WorstError(board_file, name), kMaxErrorPx) << name << " predicted";
    const nlohmann::json p = nlohmann::json::parse(Slurp(dir_ / (name + "_sum.json")));
    EXPECT_EQ(p["half_turn"]["method"], "prediction");
    EXPECT_EQ(p["half_turn"]["dropped"], 0);
    EXPECT_GT(p["half_turn"]["renumbered"].get<int>(), 0);
    EXPECT_GE(p["views"].get<int>(), 16) << name << ": views with points, of 20";
  }
}

// One pose: no other view relates a view's order, and without a rig none is numbered: exit 2
// naming --rig, and no points file (never views numbered by guess).
TEST_F(BoardSimCli, AHalfTurnOrderNothingDecidesIsNeverGuessed) {
  for (const std::string& args : {std::string("--type checkerboard --size 8x6 --square 0.03"),
                                  std::string("--type circles --size 7x5 --square 0.03")}) {
    const std::string board_file = MakeBoard("sym.json", args);
    ASSERT_EQ(Simulate(board_file, "single", 1).code, 0);
    const Result r = Track(board_file, "single");
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("--rig: the board was found in 2 of the 2 images"), std::string::npos)
        << args << "\n"
        << r.err;
    EXPECT_NE(r.err.find("half-turn order unresolved"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "single_pts.csv")) << args;
  }
}

}  // namespace
}  // namespace vergence::testing
