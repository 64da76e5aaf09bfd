// vergence convert and calibrate --format through the real binary: the README's path from a
// Kalibr camchain and an easy_handeye2 result to a map, a calibration and a ROS tf; other
// tools' rigs accepted by every rig option; bad input refused with exit 2 and no output.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"

namespace {

using nlohmann::json;
using vergence::testing::Result;
namespace fs = std::filesystem;

class ConvertCli : public vergence::testing::CliTest {
 protected:
  // Relative paths are in the scratch folder.
  Result Run(const std::string& args) {
    return vergence::testing::Shell(std::string(VERGENCE_BINARY) + " " + args, dir_, dir_);
  }
  json ReadJson(const std::string& name) {
    std::ifstream in(Out(name));
    return json::parse(in);
  }
};

double MaxDiff(const json& a, const json& b) {
  if (a.is_number()) return std::abs(a.get<double>() - b.get<double>());
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, MaxDiff(a[i], b[i]));
  return m;
}

TEST_F(ConvertCli, ReadmePathFromKalibrAndHandEyeToMapCalibrationAndTf) {
  const Result c = Run("convert " + Src("data/interop/camchain.yaml") + " cell.json --world " +
                       Src("data/interop/left.calib"));
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("wrote 2 cameras (left, right) as vergence: cell.json"), std::string::npos);
  // The two files hold the nominal rig they were written from.
  std::ifstream in(Src("data/calibration/paper_nominal.json"));
  const json nominal = json::parse(in);
  const json cell = ReadJson("cell.json");
  for (int i = 0; i < 2; ++i) {
    for (const char* k : {"K", "R", "c"}) {
      EXPECT_LT(MaxDiff(cell["cameras"][i][k], nominal["cameras"][i][k]), 1e-12) << k;
    }
  }
  const Result m =
      Run("stability-map rig --estimate cell.json --perturb inward=1 --plane xy --at 0 "
          "--x -0.12:0.12:9 --y -0.12:0.12:9 --png cell_map.png --json cell_map.json");
  ASSERT_EQ(m.code, 0) << m.err;
  // The same map from the camchain + hand-eye pair as from the nominal rig itself.
  ASSERT_EQ(Run("stability-map rig --estimate " + Src("data/calibration/paper_nominal.json") +
                " --perturb inward=1 --plane xy --at 0 --x -0.12:0.12:9 --y -0.12:0.12:9 "
                "--json nominal_map.json")
                .code,
            0);
  EXPECT_EQ(ReadJson("cell_map.json")["summary"], ReadJson("nominal_map.json")["summary"]);
  const Result cal = Run("calibrate --log " + Src("data/calibration/paper_log.csv") +
                         " --init cell.json -o cell.tf --format tf -q");
  ASSERT_EQ(cal.code, 0) << cal.err;
  EXPECT_NE(cal.out.find("covariance and statistics in"), std::string::npos);
  const json side = ReadJson("cell.vergence.json");
  ASSERT_TRUE(side.contains("covariance"));
  // The tf holds the calibrated poses: read back, they are the side file's to 1e-12.
  ASSERT_EQ(Run("convert cell.tf tf.json").code, 0);
  const json tf = ReadJson("tf.json");
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(MaxDiff(tf["cameras"][i]["R"], side["cameras"][i]["R"]), 1e-12);
    EXPECT_LT(MaxDiff(tf["cameras"][i]["c"], side["cameras"][i]["c"]), 1e-12);
  }
  // A map reads the side file's covariance; ROS camera_info files from it.
  ASSERT_EQ(Run("stability-map rig --estimate cell.vergence.json --covariance cell.vergence.json "
                "--samples 20 --plane xy --at 0 --x -0.05:0.05:3 --y -0.05:0.05:3 --csv p.csv")
                .code,
            0);
  const Result ros = Run("convert cell.vergence.json 'cell-{camera}.yaml' --to ros");
  ASSERT_EQ(ros.code, 0) << ros.err;
  EXPECT_NE(ros.err.find("ros holds no camera pose"), std::string::npos);
  EXPECT_TRUE(fs::exists(Out("cell-left.yaml")) && fs::exists(Out("cell-right.yaml")));
}

TEST_F(ConvertCli, EveryRigOptionReadsOtherToolsFiles) {
  ASSERT_EQ(Run("convert " + Rig() + " rig.yaml --to opencv -q").code, 0);
  ASSERT_EQ(Run("convert " + Rig() + " rig.urdf -q").code, 0);
  // --true as a URDF (poses only) against an estimate with intrinsics: refused, named.
  const Result mixed =
      Run("stability-map rig --estimate rig.yaml --true rig.urdf --plane xy "
          "--at 0 --x -0.05:0.05:3 --y -0.05:0.05:3 --csv m.csv");
  EXPECT_EQ(mixed.code, 2);
  EXPECT_NE(mixed.err.find("has intrinsics in rig.yaml but none in rig.urdf"), std::string::npos)
      << mixed.err;
  EXPECT_FALSE(fs::exists(Out("m.csv")));
  const Result sim = Run("simulate-log --true rig.yaml --samples 20 --seed 1 -o log.csv");
  EXPECT_EQ(sim.code, 0) << sim.err;
  const Result servo =
      Run("servo --estimate rig.yaml --perturb inward=1 --start 0.05,0,0 "
          "--goal 0,0,0 --duration 1 --json s.json");
  EXPECT_EQ(servo.code, 0) << servo.err;
}

TEST_F(ConvertCli, BadInputIsRefusedWithoutOutput) {
  struct Case {
    std::string args, message;
  };
  Write("bad_quat.tf", "ros2 run tf2_ros static_transform_publisher 0 0 1 0 0 0 3 base cam\n");
  Write("omni.yaml", "cam0:\n  camera_model: omni\n  intrinsics: [1, 500, 500, 320]\n");
  Write("hand.calib",
        "parameters:\n  calibration_type: eye_in_hand\n  tracking_base_frame: cam\n"
        "transform:\n  translation: {x: 0, y: 0, z: 0}\n  rotation: {x: 0, y: 0, z: 0, w: 1}\n");
  Write("notarig.yaml", "hello: world\n");
  const std::vector<Case> cases = {
      {"convert bad_quat.tf out.json", "bad_quat.tf:1: expected a unit quaternion"},
      {"convert omni.yaml out.json", "camera model 'omni' is not supported"},
      {"convert hand.calib out.json", "eye-in-hand"},
      {"convert notarig.yaml out.json", "not a rig format vergence knows"},
      {"convert " + Rig() + " out.yaml", "cannot tell the rig format from the file name"},
      {"convert " + Rig() + " out.yaml --to kalbr", "did you mean 'kalibr'"},
      {"convert " + Rig() + " left.yaml --to ros", "put {camera} in the output name"},
      {"convert " + Rig() + " out.json --cameras middle", "no camera 'middle'"},
      {"convert " + Rig() + " " + Rig() + " out.json", "camera 'left' is in"},
      {"convert " + Rig() + " missing/out.json", "does not exist"},
      {"convert missing.yaml out.json", "missing.yaml"},
      {"convert " + Rig() + " out.json --world hand.calib", "eye-in-hand"},
  };
  for (const Case& c : cases) {
    const int before = CountFiles();
    const Result r = Run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(CountFiles(), before) << c.args;
  }
}

TEST_F(ConvertCli, CalibrateFormatsAndHelp) {
  const Result h = Run("convert --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--world"), std::string::npos);
  EXPECT_NE(h.out.find("{camera}"), std::string::npos);
  const Result k =
      Run("calibrate --log " + Src("data/calibration/paper_log.csv") + " --init " +
          Src("data/calibration/paper_nominal.json") + " -o chain.yaml --format kalibr -q");
  ASSERT_EQ(k.code, 0) << k.err;
  EXPECT_NE(k.err.find("relative to cam0 only"), std::string::npos);
  EXPECT_TRUE(fs::exists(Out("chain.vergence.json")));
  const Result y = Run("calibrate --log " + Src("data/calibration/paper_log.csv") + " --init " +
                       Src("data/calibration/paper_nominal.json") + " -o cal.yaml -q");
  EXPECT_EQ(y.code, 2);
  EXPECT_NE(y.err.find("say --format"), std::string::npos);
  EXPECT_FALSE(fs::exists(Out("cal.yaml")));
}

}  // namespace
