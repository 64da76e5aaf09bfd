// End-to-end tests of the `vergence` binary: real files, exit codes, messages, and no
// partial output after a failure.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "cli_fixture.h"

namespace {

namespace fs = std::filesystem;

using vergence::testing::Result;
using vergence::testing::Slurp;

class Cli : public vergence::testing::CliTest {};

TEST_F(Cli, HelpDescribesCommands) {
  const Result r = Run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("stability-map"), std::string::npos);
  EXPECT_NE(r.out.find("compare-bounds"), std::string::npos);
  EXPECT_NE(r.out.find("reproduce"), std::string::npos);
  const Result p = Run("stability-map planar --help");
  EXPECT_EQ(p.code, 0);
  EXPECT_NE(p.out.find("--est-baseline"), std::string::npos);
}

TEST_F(Cli, PlanarMapWritesCsvJsonPng) {
  const Result r =
      Run("stability-map planar --baseline 2 --theta 15,-15 --x=-3:3:61 --z 0.05:6:60"
          " --csv " +
          Out("m.csv") + " --json " + Out("m.json") + " --png " + Out("m.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = Slurp(Out("m.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "x,y,z,valid,stable,eig1_re,eig1_im,eig2_re,eig2_im,visible,reason");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 61 * 60 + 1);
  const auto j = nlohmann::json::parse(Slurp(Out("m.json")));
  EXPECT_EQ(j["points"], 61 * 60);
  EXPECT_GT(j["stable_fraction"].get<double>(), 0.05);
  EXPECT_LT(j["stable_fraction"].get<double>(), 0.95);
  EXPECT_GT(j["points_per_second"].get<double>(), 0);
  EXPECT_EQ(j["inputs"]["analytic_bound"], "circle");
  const std::string png = Slurp(Out("m.png"));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

TEST_F(Cli, NegativeValuesWorkInBothSpellings) {
  const Result a =
      Run("stability-map planar --baseline 2 --theta=-10,10 --x -3:3:31 --z 0.1:4:20 --json -");
  const Result b =
      Run("stability-map planar --baseline 2 --theta -10,10 --x=-3:3:31 --z 0.1:4:20 --json -");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(ja["stable_points"], jb["stable_points"]);
  EXPECT_EQ(ja["grid"]["x"], "-3:3:31");
}

TEST_F(Cli, HumanSummaryWithoutOutputFlags) {
  const Result r = Run("stability-map planar --baseline 2 --theta 5,-5 --x=-3:3:11 --z 1:6:11");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("stable"), std::string::npos);
  EXPECT_NE(r.out.find("points"), std::string::npos);
}

TEST_F(Cli, RigPlaneWithPerturbation) {
  const Result r = Run("stability-map rig --estimate " + Rig() +
                       " --perturb inward=5 --plane xy --at 0 --x=-0.3:0.6:31 --y=-0.4:0.4:31"
                       " --json " +
                       Out("r.json") + " --png " + Out("r.png") + " --csv " + Out("r.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(Out("r.json")));
  EXPECT_EQ(j["points"], 31 * 31);
  EXPECT_EQ(j["inputs"]["projection"], "drop4");
  const std::string csv = Slurp(Out("r.csv"));
  EXPECT_NE(csv.find("eig3_re,eig3_im"), std::string::npos);
}

TEST_F(Cli, CompareBoundsReportsAgreement) {
  const Result r =
      Run("compare-bounds --baseline 2 --alpha 15 --x=-3:3:121 --z 0.05:6:120 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"agreement", "iou", "points", "disagreeing_max_distance"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_GT(j["agreement"].get<double>(), 0.99);
}

// Each bad input: exit 2, a message naming the problem, and no output file.
struct BadCase {
  std::string args, expect;
};

TEST_F(Cli, BadInputsExitTwoAndLeaveNoOutput) {
  const std::string bad_json = Write("bad.json", "{\"format\": \"vergence.rig/1\", \"cameras\": [");
  const std::string skew = Write(
      "skew.json",
      R"({"format":"vergence.rig/1","cameras":[{"name":"a","R":[[1,0.2,0],[0,1,0],[0,0,1]],"c":[0,0,0]},)"
      R"({"name":"b","R":[[1,0,0],[0,1,0],[0,0,1]],"c":[1,0,0]}]})");
  const std::string same = Write(
      "same.json",
      R"({"format":"vergence.rig/1","cameras":[{"name":"a","R":[[1,0,0],[0,1,0],[0,0,1]],"c":[0,0,0]},)"
      R"({"name":"b","R":[[1,0,0],[0,1,0],[0,0,1]],"c":[0,0,0]}]})");
  const int inputs = CountFiles();
  const std::string outs =
      " --json " + Out("o.json") + " --csv " + Out("o.csv") + " --png " + Out("o.png");
  const std::string plane = " --plane xz --at 0 --x=-0.3:0.3:5 --z 0.5:1.5:5";
  const BadCase cases[] = {
      {"stability-map rig --estimate " + Out("missing.json") + " --perturb inward=1" + plane,
       "missing.json: file not found"},
      {"stability-map rig --estimate " + bad_json + " --perturb inward=1" + plane,
       "not valid JSON"},
      {"stability-map rig --estimate " + skew + " --perturb inward=1" + plane, "orthonormal"},
      {"stability-map rig --estimate " + same + " --perturb inward=1" + plane, "coincident"},
      {"stability-map rig --estimate " + Rig() + " --perturb middle.yaw=2" + plane,
       "unknown camera 'middle'"},
      {"stability-map planar --baseline 2 --theta 5,-5 --x 1:0:0 --z 1:2:3", "--x"},
      {"stability-map planar --baseline 2 --theta 5,-5 --x 0:1:3 --z 2:1:3", "MIN must be less"},
      {"stability-map planar --baseline 0 --theta 5,-5 --x 0:1:3 --z 1:2:3", "--baseline"},
      {"stability-map planar --baseline 2 --theta 5 --x 0:1:3 --z 1:2:3", "--theta"},
      {"stability-map planar --baseline 2 --theta nan,1 --x 0:1:3 --z 1:2:3", "--theta"},
      {"stability-map rig --estimate " + Rig() +
           " --perturb inward=1 --plane xq --at 0 --x 0:1:2 --z 1:2:2",
       "--plane"},
      {"stability-map rig --estimate " + Rig() + " --projection drop9 --perturb inward=1" + plane,
       "--projection"},
      {"compare-bounds --alpha 0 --x=-3:3:5 --z 1:2:5", "--alpha"},
      // The library names fields; the command line names the option they came from.
      {"stability-map planar --baseline 2 --theta 5,-5 --x 0:1:3 --z 1:2:3 --model sampled "
       "--period 0",
       "--period: must be > 0"},
      {"servo --estimate " + Rig() + " --perturb inward=1 --start 0.01,0,0 --goal 0,0,0 --rate 0",
       "--rate: must be in"},
      {"servo --estimate " + Rig() +
           " --perturb inward=1 --start 0.01,0,0 --goal 0,0,0 --fault move@1:9.yaw=1",
       "--fault 'move@1:9.yaw=1': unknown camera '9'"},
      {"stability-map rig --estimate " + Rig() + " --perturb left.spin=1" + plane,
       "--perturb: unknown camera parameter 'spin'"},
      // A message that refers to two parameters (robot_bandwidth, servo_rate) names both flags.
      {"servo --estimate " + Rig() +
           " --perturb inward=1 --start 0.01,0,0 --goal 0,0,0 --robot-response second-order "
           "--robot-bandwidth 1000 --servo-rate 100",
       "--robot-bandwidth: at most a quarter of --servo-rate (25"},
  };
  for (const BadCase& c : cases) {
    const bool map_command = c.args.rfind("stability-map", 0) == 0;
    const Result r =
        Run(c.args + (map_command ? outs : " --json " + Out("o.json") + " --png " + Out("o.png")));
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\nstderr: " << r.err;
    EXPECT_EQ(CountFiles(), inputs) << "output left behind by: " << c.args;
  }
}

TEST_F(Cli, OutputIntoMissingFolderFailsBeforeWork) {
  const Result r =
      Run("stability-map planar --baseline 2 --theta 5,-5 --x 0:1:3 --z 1:2:3 --json " +
          Out("nope/m.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

TEST_F(Cli, GainBoundsAtExactCalibrationMatchPaper) {
  const Result r =
      Run("gain-bounds planar --baseline 2 --theta 0,0 --point 0,0,2 --period 0.063 "
          "--delay 1 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["k_max"].get<double>(), 15.873, 0.001);
  EXPECT_NEAR(j["k_osc"].get<double>(), 3.968, 0.001);
  const Result text = Run("gain-bounds planar --baseline 2 --theta 0,0 --point 0,0,2");
  EXPECT_NE(text.out.find("k_max = 15.873"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("k_osc = 3.96825"), std::string::npos) << text.out;
}

TEST_F(Cli, GainBoundsMapWritesColumns) {
  const Result r =
      Run("gain-bounds rig --estimate " + Rig() +
          " --perturb inward=6 --plane xy --at 0 --x=-0.2:0.2:11 --y=-0.2:0.2:11 --csv " +
          Out("g.csv") + " --png " + Out("g.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = Slurp(Out("g.csv"));
  EXPECT_NE(csv.substr(0, csv.find('\n')).find(",k_max,k_osc"), std::string::npos);
  EXPECT_EQ(Slurp(Out("g.png")).substr(1, 3), "PNG");
}

TEST_F(Cli, SampledModelAddsColumnsAndShrinksStableSet) {
  const Result r =
      Run("stability-map planar --baseline 2 --theta 8,-8 --x=-3:3:61 --z 0.05:6:60 "
          "--model sampled --period 0.063 --delay 1 --gain 1 --csv " +
          Out("s.csv") + " --json " + Out("s.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = Slurp(Out("s.csv"));
  EXPECT_NE(csv.substr(0, csv.find('\n')).find(",disc_stable,damping,max_root_modulus"),
            std::string::npos);
  const auto j = nlohmann::json::parse(Slurp(Out("s.json")));
  const int64_t cont = j["stable_points"], disc = j["sampled"]["stable_points"];
  EXPECT_GT(disc, 0);
  EXPECT_LT(disc, cont);  // gain 1 with 63 ms delay loses the points where M is large
  const Result bad =
      Run("stability-map planar --baseline 2 --theta 8,-8 --x=-3:3:61 --z 1:6:6 "
          "--model sampled --period 0 --json " +
          Out("bad.json"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--period"), std::string::npos);
  EXPECT_FALSE(fs::exists(Out("bad.json")));
  const Result bad_model =
      Run("stability-map planar --baseline 2 --theta 8,-8 --x=-3:3:6 --z 1:6:6 "
          "--model discrete");
  EXPECT_EQ(bad_model.code, 2);
}

TEST_F(Cli, MarginMatchesAnalyticPlanarCase) {
  const Result r = Run("margin --planar 2 --region point:0,6 --family inward --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["largest_radius"].get<double>(), 9.462, 0.02);
  EXPECT_EQ(j["worst_perturbation"][0]["parameter"], "inward");
  EXPECT_GT(j["evaluations"].get<int>(), 10);
  const Result w = Run("margin --planar 2 --region point:0,6 --family inward --radius 12 --json -");
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(w.out)["unstable_fraction"].get<double>(), 1.0);
}

TEST_F(Cli, MarginRigAndBadSpecs) {
  const Result r = Run("margin --estimate " + Rig() +
                       " --region x=-0.05:0.05,y=-0.05:0.05,z=-0.05:0.05 --region-samples 2 "
                       "--family left.yaw=1deg,right.yaw=1deg --evaluations 100 --json " +
                       Out("m.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(Out("m.json")));
  EXPECT_GT(j["largest_radius"].get<double>(), 1.0);
  EXPECT_FALSE(j["unbounded"].get<bool>());
  for (const std::string& bad : {std::string("--family wobble=1"), std::string("--region cube:3"),
                                 std::string("--algorithm annealing")}) {
    const std::string args = "margin --estimate " + Rig() +
                             " --region point:0,0,0 --family inward " + bad + " --json " +
                             Out("bad.json");
    const Result b = Run(args);
    EXPECT_EQ(b.code, 2) << args << "\n" << b.err;
    EXPECT_FALSE(fs::exists(Out("bad.json"))) << args;
  }
}

TEST_F(Cli, ProbabilityMapFromCovariance) {
  // Two cameras at x = -1, +1 looking along +z; ry of the two anti-correlated = inward
  // rotation alpha ~ N(0, sigma^2) with sigma = atan(1/6): P(stable at (0, 0, 6)) = Phi(1).
  const double s2 = std::pow(std::atan(1.0 / 6.0), 2);
  const std::string rig =
      Write("cov.json", R"({"format":"vergence.rig/1","cameras":[)"
                        R"({"name":"left","R":[[1,0,0],[0,1,0],[0,0,1]],"c":[-1,0,0]},)"
                        R"({"name":"right","R":[[1,0,0],[0,1,0],[0,0,1]],"c":[1,0,0]}],)"
                        R"("covariance":{"parameters":["left.ry","right.ry"],"matrix":[[)" +
                            std::to_string(s2) + "," + std::to_string(-s2) + "],[" +
                            std::to_string(-s2) + "," + std::to_string(s2) + "]]}}");
  const Result r = Run("stability-map rig --estimate " + rig + " --covariance " + rig +
                       " --samples 2000 --seed 3 --plane xz --at 0 --x 0:0:1 --z 6:6:1 --csv " +
                       Out("p.csv") + " --json " + Out("p.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = Slurp(Out("p.csv"));
  const std::string header = csv.substr(0, csv.find('\n'));
  ASSERT_NE(header.find(",p_stable"), std::string::npos);
  // Columns by name: visible and reason follow p_stable (docs/formats.md).
  const std::string row = csv.substr(csv.find('\n') + 1);
  const auto field = [](const std::string& line, size_t k) {
    size_t start = 0;
    for (size_t i = 0; i < k; ++i) start = line.find(',', start) + 1;
    return line.substr(start, line.find_first_of(",\n", start) - start);
  };
  const size_t column =
      std::count(header.begin(), header.begin() + header.find(",p_stable"), ',') + 1;
  const double p = std::stod(field(row, column));
  EXPECT_NEAR(p, 0.8413, 4 * std::sqrt(0.8413 * 0.1587 / 2000));
  const auto j = nlohmann::json::parse(Slurp(Out("p.json")));
  EXPECT_EQ(j["probability"]["samples"], 2000);
  const Result both = Run("stability-map rig --estimate " + rig + " --covariance " + rig +
                          " --perturb inward=1 --plane xz --at 0 --x 0:0:1 --z 6:6:1");
  EXPECT_EQ(both.code, 2);
  const Result nocov = Run("stability-map rig --estimate " + Rig() + " --covariance " + Rig() +
                           " --plane xz --at 0 --x 0:0:1 --z 6:6:1 --json " + Out("n.json"));
  EXPECT_EQ(nocov.code, 2);
  EXPECT_NE(nocov.err.find("covariance"), std::string::npos) << nocov.err;
  EXPECT_FALSE(fs::exists(Out("n.json")));
}

TEST_F(Cli, MarginRegionFromPointsCsv) {
  // Two planar points: (0, 6) (critical 9.462 deg) and (0.5, 3) (larger): the region's
  // margin is the smaller one.
  const std::string pts = Write("pts.csv", "# region\nx,z\n0,6\n0.5,3\n");
  const Result r = Run("margin --planar 2 --region points:" + pts + " --family inward+ --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["region"]["points"], 2);
  EXPECT_NEAR(j["largest_radius"].get<double>(), std::atan(1.0 / 6.0) * 180 / std::numbers::pi,
              1e-3);
  const std::string bad = Write("bad.csv", "x,z\n0,6\n0.5,abc\n");
  const Result b = Run("margin --planar 2 --region points:" + bad + " --family inward");
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("bad.csv:3"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("'z'"), std::string::npos) << b.err;
}

TEST_F(Cli, ServoFastModeShowsTheFigure7Effect) {
  const std::string common = "servo --estimate " + Rig() +
                             " --perturb inward=7.45 --start 0.01,-0.005,0.005 --goal 0,0,0 "
                             "--rate 15.873 --latency 0.063 --duration 20 --json -";
  const Result k1 = Run(common + " --gain 1");
  ASSERT_EQ(k1.code, 0) << k1.err;
  EXPECT_FALSE(nlohmann::json::parse(k1.out)["converged"].get<bool>());
  const Result k05 = Run(common + " --gain 0.5 --csv " + Out("t.csv") + " --png " + Out("t.png"));
  ASSERT_EQ(k05.code, 0) << k05.err;
  const auto j = nlohmann::json::parse(k05.out);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LT(j["final_position_error_m"].get<double>(), 1e-3);
  EXPECT_EQ(Slurp(Out("t.csv")).substr(0, 9), "t,x,y,z,x");
  EXPECT_EQ(Slurp(Out("t.png")).substr(1, 3), "PNG");
  const Result bad =
      Run("servo --estimate " + Rig() + " --perturb inward=1 --start 0,0 --goal 0,0,0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--start"), std::string::npos);
}

TEST_F(Cli, ServoImageModeWithFaultsReportsThem) {
  const Result r = Run("servo --images --estimate " + Rig() +
                       " --perturb inward=0 --start 0.03,0.02,0.02 --goal 0,0,0 --duration 8 "
                       "--fault move@4:1.y=0.02,1.yaw=2 --fault drop@5+0.3 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mode"], "images");
  EXPECT_TRUE(j["converged"].get<bool>());
  ASSERT_EQ(j["faults"].size(), 2u);
  EXPECT_EQ(j["faults"][0]["kind"], "move");
  EXPECT_TRUE(j["faults"][0]["recovered"].get<bool>());
  EXPECT_EQ(j["faults"][1]["frames_affected"].get<int>(), 6);  // frames 93..98
  EXPECT_LT(j["final_position_error_m"].get<double>(), 1e-3);
}

TEST_F(Cli, ServoRejectsBadFaultsAndOptionsWithoutOutput) {
  const std::string common = "servo --estimate " + Rig() +
                             " --perturb inward=0 --start 0.03,0.02,0.02 --goal 0,0,0 --json " +
                             Out("s.json");
  for (const std::string& bad :
       {std::string(" --fault bump@1:1.x=1"), std::string(" --fault drop@1"),
        std::string(" --fault lose@1+1:7"), std::string(" --fault move@1:1.bogus=2"),
        std::string(" --robot magic"), std::string(" --task circle"), std::string(" --gain -1"),
        std::string(" --camera-gain 1"), std::string(" --task square --dwell -1"),
        std::string(" --task square --image-speed -5"), std::string(" --compute 0.1 --latency 0.2"),
        std::string(" --duration 1e9"), std::string(" --robot-response third-order"),
        std::string(" --robot-bandwidth 3"),  // a second-order option on the first-order robot
        std::string(" --robot-response second-order --robot-time-constant 0.05"),
        std::string(" --robot-response second-order --robot-bandwidth 50"),  // > 140 / 4 Hz
        std::string(" --robot-response second-order --robot-damping 0"),
        std::string(" --robot-integral-gain -1")}) {
    const Result r = Run(common + bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << bad;
    EXPECT_FALSE(fs::exists(Out("s.json"))) << bad;
  }
}

TEST_F(Cli, ValidateWritesConfusionMatricesAndAFigure) {
  const Result r = Run("validate --estimate " + Rig() +
                       " --perturb inward=7.45 --plane xz --at 0 --x=-0.3:0.5:17 "
                       "--z=-0.2:0.2:9 --model sampled --samples 40 --offsets 1 --json " +
                       Out("v.json") + " --png " + Out("v.png") + " --csv " + Out("v.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(Out("v.json")));
  EXPECT_EQ(j["format"], "vergence.validate/1");
  EXPECT_EQ(j["points"].get<int>(), 40);
  EXPECT_GE(j["sampled"]["away_from_boundary"]["agreement"].get<double>(), 0.98);
  const auto& c = j["sampled"]["all"]["counts"];
  EXPECT_EQ(c["predicted_stable"]["converged"].get<int>() +
                c["predicted_stable"]["diverged"].get<int>() +
                c["predicted_stable"]["oscillating"].get<int>() +
                c["predicted_stable"]["undecided"].get<int>() +
                c["predicted_unstable"]["converged"].get<int>() +
                c["predicted_unstable"]["diverged"].get<int>() +
                c["predicted_unstable"]["oscillating"].get<int>() +
                c["predicted_unstable"]["undecided"].get<int>(),
            40);
  EXPECT_EQ(Slurp(Out("v.png")).substr(1, 3), "PNG");
  EXPECT_EQ(Slurp(Out("v.csv")).substr(0, 6), "x,y,z,");
  // Bad input: exit 2, nothing written.
  for (const std::string& bad : {std::string(" --samples 0"), std::string(" --offset -1"),
                                 std::string(" --robot x"), std::string(" --period 0")}) {
    const Result b = Run("validate --estimate " + Rig() +
                         " --perturb inward=7 --plane xz --at 0 --x=-0.3:0.5:5 --z=-0.2:0.2:5" +
                         bad + " --json " + Out("w.json"));
    EXPECT_EQ(b.code, 2) << bad << ": " << b.err;
    EXPECT_FALSE(fs::exists(Out("w.json"))) << bad;
  }
}

TEST_F(Cli, GridLargerThanMemoryIsRefusedBeforeAnyWork) {
  const Result r =
      Run("stability-map planar --baseline 2 --theta 5,-5 --x=-1:1:200000 "
          "--z 0.5:3:200000 --csv " +
          Out("m.csv") + " --json " + Out("m.json"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("a grid of 200000 x 1 x 200000 points needs about"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out("m.csv")));
  EXPECT_FALSE(fs::exists(Out("m.json")));
}

TEST_F(Cli, UnknownOptionIsUsageError) {
  const Result r = Run("stability-map planar --bogus 1");
  EXPECT_EQ(r.code, 2);
}

}  // namespace
