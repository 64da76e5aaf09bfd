// End-to-end tests of `vergence simulate-log` and `vergence calibrate`: real files, exit codes,
// messages, no partial output after a failure.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "cli_fixture.h"

namespace {

namespace fs = std::filesystem;

using vergence::testing::Result;
using vergence::testing::Slurp;

class CalibrateCli : public vergence::testing::CliTest {};

TEST_F(CalibrateCli, SimulateIsDeterministicPerSeed) {
  const std::string args = "simulate-log --true " + Src("data/rigs/paper.json") +
                           " --samples 50 --outliers 0.05:15:40 --drop 0.05 --seed 9 -o ";
  ASSERT_EQ(Run(args + Out("a.csv")).code, 0);
  ASSERT_EQ(Run(args + Out("b.csv")).code, 0);
  const Result c =
      Run("simulate-log --true " + Src("data/rigs/paper.json") +
          " --samples 50 --outliers 0.05:15:40 --drop 0.05 --seed 10 -o " + Out("c.csv"));
  ASSERT_EQ(c.code, 0);
  EXPECT_EQ(Slurp(Out("a.csv")), Slurp(Out("b.csv")));
  EXPECT_NE(Slurp(Out("a.csv")), Slurp(Out("c.csv")));
  EXPECT_NE(Slurp(Out("a.csv")).find("t,x,y,z,u1,v1,u2,v2\n"), std::string::npos);
  const Result o = Run("simulate-log --true " + Src("data/rigs/paper.json") +
                       " --samples 20 --orientations --tool-offset 0,0,0.1 --box "
                       "x=-0.1:0.1,y=-0.1:0.1,z=0:0.1 --seed 1 -o " +
                       Out("o.csv"));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(Slurp(Out("o.csv")).find("t,x,y,z,qw,qx,qy,qz,u1,v1,u2,v2\n"), std::string::npos);
}

TEST_F(CalibrateCli, CalibratesASimulatedLogWithRigAndReport) {
  ASSERT_EQ(Run("simulate-log --true " + Src("data/rigs/paper.json") +
                " --samples 300 --outliers 0.05:15:40 --drop 0.05 --seed 42 -o " + Out("log.csv"))
                .code,
            0);
  const Result r =
      Run("calibrate --log " + Out("log.csv") + " --init " + Src("data/rigs/paper.json") + " -o " +
          Out("rig.json") + " --report " + Out("report.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("CONVERGENCE"), std::string::npos) << r.out;
  const nlohmann::json rig = nlohmann::json::parse(Slurp(Out("rig.json")));
  EXPECT_EQ(rig["format"], "vergence.rig/1");
  EXPECT_EQ(rig["description"],
            nlohmann::json::parse(Slurp(Src("data/rigs/paper.json")))["description"]);
  ASSERT_EQ(rig["cameras"].size(), 2u);
  EXPECT_TRUE(rig["cameras"][0].contains("std"));
  EXPECT_LT(rig["cameras"][0]["calibration"]["rms_px"].get<double>(), 0.6);
  EXPECT_GT(rig["cameras"][0]["calibration"]["observations_rejected"].get<int>(), 5);
  const nlohmann::json& cov = rig["covariance"];
  ASSERT_EQ(cov["parameters"].size(), 12u);
  EXPECT_EQ(cov["parameters"][0], "left.rx");
  EXPECT_EQ(cov["parameters"][5], "left.cz");
  EXPECT_EQ(cov["matrix"].size(), 12u);
  const double var = cov["matrix"][3][3].get<double>();
  EXPECT_NEAR(std::sqrt(var) * 1e3, rig["cameras"][0]["std"]["cx_mm"].get<double>(), 1e-9);
  const nlohmann::json rep = nlohmann::json::parse(Slurp(Out("report.json")));
  EXPECT_EQ(rep["format"], "vergence.calibration-report/1");
  EXPECT_EQ(rep["solver"]["termination"], "CONVERGENCE");
  EXPECT_GT(rep["cameras"][1]["samples_used"].get<int>(), 250);
  EXPECT_NEAR(rep["one_pixel_accuracy"]["lateral_mm"].get<double>(), 0.95, 0.1);
  EXPECT_NEAR(rep["one_pixel_accuracy"]["depth_mm"].get<double>(), 2.8, 0.2);
  EXPECT_TRUE(rep["warnings"].empty());
  // The calibrated rig reads back as a rig (e.g. for stability-map --estimate).
  const Result again = Run("calibrate --log " + Out("log.csv") + " --init " + Out("rig.json") +
                           " -o " + Out("rig2.json"));
  EXPECT_EQ(again.code, 0) << again.err;
}

TEST_F(CalibrateCli, RealRecordingWithThreeCamerasAndOrientations) {
  const Result r = Run("calibrate --log " + Src("data/real/motions.csv") + " --init " +
                       Src("data/real/intrinsics.json") + " -o " + Out("real.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rig = nlohmann::json::parse(Slurp(Out("real.json")));
  ASSERT_EQ(rig["cameras"].size(), 3u);
  ASSERT_TRUE(rig.contains("tool_point"));
  EXPECT_EQ(rig["covariance"]["parameters"].back(), "tool.z");
  const Result four = Run("calibrate --log " + Src("data/real/motions.csv") + " --init " +
                          Src("data/real/intrinsics.json") + " --points " +
                          Src("data/real/observations.csv") + " -o " + Out("four.json"));
  ASSERT_EQ(four.code, 0) << four.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(Out("four.json")))["tool_points"].size(), 4u);
}

TEST_F(CalibrateCli, BoardPointIdsThatAreNotTheBoardsAreRefused) {
  ASSERT_EQ(Run("board --type charuco --size 7x5 --square 0.035 -o " + Out("board.json")).code, 0);
  {
    std::ofstream f(Out("points.csv"));
    f << "idx,cam,point_id,u,v\n0,0,3,100.5,200.5\n0,0,500,110.5,210.5\n";
  }
  const Result r = Run("calibrate --log " + Src("data/real/motions.csv") + " --init " +
                       Src("data/real/intrinsics.json") + " --board " + Out("board.json") +
                       " --points " + Out("points.csv") + " -o " + Out("rig.json"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(Out("points.csv") + ":3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("point_id 500"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0..23"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out("rig.json")));
  const Result no_points = Run("calibrate --log " + Src("data/real/motions.csv") + " --board " +
                               Out("board.json") + " -o " + Out("rig.json"));
  EXPECT_EQ(no_points.code, 2) << no_points.err;
  EXPECT_NE(no_points.err.find("--points"), std::string::npos) << no_points.err;
}

// --residuals: one row per observation of --points (the same pixels), whose inliers' RMS per
// camera is the JSON report's; --html beside --report FILE.html is refused, writing nothing.
TEST_F(CalibrateCli, ResidualsCsvHoldsEveryObservationWithTheReportsRms) {
  constexpr double kRmsTol = 1e-6;  // relative: the CSV's 9 significant digits
  const std::string base = "calibrate --log " + Src("data/real/motions.csv") + " --init " +
                           Src("data/real/intrinsics.json") + " --points " +
                           Src("data/real/observations.csv") + " -o " + Out("rig.json");
  const Result r = Run(base + " --report " + Out("rep.json") + " --residuals " + Out("res.csv") +
                       " --bootstrap 0 --holdout none -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::map<std::tuple<int, int, int>, std::pair<double, double>> observed;
  {
    std::ifstream f(Src("data/real/observations.csv"));
    std::string line;
    std::getline(f, line);
    while (std::getline(f, line)) {
      int idx, cam, id;
      double u, v;
      ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%d,%lf,%lf", &idx, &cam, &id, &u, &v), 5);
      observed[{idx + 1, cam, id}] = {u, v};
    }
  }
  std::ifstream f(Out("res.csv"));
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "pose,cam,point,u,v,du,dv,residual_px,inlier,held_out_px");
  std::vector<double> sum2(3, 0.0);
  std::vector<int> inliers(3, 0);
  size_t rows = 0;
  while (std::getline(f, line)) {
    int pose, cam, point, inlier;
    double u, v, du, dv, norm;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%d,%lf,%lf,%lf,%lf,%lf,%d,", &pose, &cam, &point, &u,
                          &v, &du, &dv, &norm, &inlier),
              9)
        << line;
    ASSERT_TRUE(observed.count({pose, cam, point})) << line;
    EXPECT_EQ(observed.at(std::make_tuple(pose, cam, point)), std::make_pair(u, v)) << line;
    EXPECT_NEAR(norm, std::hypot(du, dv), 1e-8 * (1 + norm)) << line;
    EXPECT_EQ(line.back(), ',') << "no held-out analysis: held_out_px empty";
    if (inlier) {
      sum2[cam] += du * du + dv * dv;
      ++inliers[cam];
    }
    ++rows;
  }
  EXPECT_EQ(rows, observed.size());
  const nlohmann::json rep = nlohmann::json::parse(Slurp(Out("rep.json")));
  for (int c = 0; c < 3; ++c) {
    const double rms = rep["cameras"][c]["rms_px"].get<double>();
    EXPECT_NEAR(std::sqrt(sum2[c] / inliers[c]), rms, kRmsTol * rms) << c;
    EXPECT_EQ(inliers[c], rep["cameras"][c]["samples_used"].get<int>()) << c;
  }
  const Result twice = Run(base + " --report " + Out("a.html") + " --html " + Out("b.html"));
  EXPECT_EQ(twice.code, 2) << twice.err;
  EXPECT_NE(twice.err.find("--html"), std::string::npos) << twice.err;
  EXPECT_FALSE(fs::exists(Out("a.html")) || fs::exists(Out("b.html")));
}

TEST_F(CalibrateCli, NominalRigHuberLossAndOneCamera) {
  ASSERT_EQ(Run("simulate-log --true " + Src("data/rigs/paper.json") +
                " --samples 200 --outliers 0.05:15:40 --seed 3 -o " + Out("log.csv") +
                " --nominal-out " + Out("nominal.json") + " --nominal-error 2,0.02")
                .code,
            0);
  const nlohmann::json nominal = nlohmann::json::parse(Slurp(Out("nominal.json")));
  ASSERT_EQ(nominal["cameras"].size(), 2u);
  const Result h = Run("calibrate --log " + Out("log.csv") + " --init " + Out("nominal.json") +
                       " --loss huber -o " + Out("h.json") + " --report " + Out("h_report.json"));
  ASSERT_EQ(h.code, 0) << h.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(Out("h_report.json")))["solver"]["loss"], "huber");
  const Result one = Run("calibrate --log " + Out("log.csv") + " --init " + Out("nominal.json") +
                         " --cameras right -o " + Out("one.json"));
  ASSERT_EQ(one.code, 0) << one.err;
  const nlohmann::json r1 = nlohmann::json::parse(Slurp(Out("one.json")));
  ASSERT_EQ(r1["cameras"].size(), 1u);
  EXPECT_EQ(r1["cameras"][0]["name"], "right");
}

TEST_F(CalibrateCli, TrackMarkersBuildsTheRealLog) {
  const Result r = Run("track-markers --poses " + Src("data/real/poses.csv") + " --images " +
                       Src("data/real/images") + " --cameras 3 --marker-id 9 -o " +
                       Out("tracked.csv") + " --corners " + Out("corners.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("marker 9 found in 50"), std::string::npos) << r.out;
  const Result c =
      Run("calibrate --log " + Out("tracked.csv") + " --init " + Src("data/real/intrinsics.json") +
          " --points " + Out("corners.csv") + " -o " + Out("rig.json"));
  ASSERT_EQ(c.code, 0) << c.err;
  const int inputs = CountFiles();
  const Result bad = Run("track-markers --poses " + Src("data/real/poses.csv") + " --images " +
                         Src("data/real/images") +
                         " --cameras 3 --marker-id 9 --dictionary 9X9 -o " + Out("bad.csv"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--dictionary"), std::string::npos) << bad.err;
  EXPECT_EQ(CountFiles(), inputs);
}

TEST_F(CalibrateCli, BadInputsExitTwoAndLeaveNoOutput) {
  const std::string rig = Src("data/rigs/paper.json");
  const std::string good = "t,x,y,z,u1,v1,u2,v2\n";
  Write("text.csv", good + "0,0.1,abc,0.2,300,200,310,205\n");
  Write("count.csv", good + "0,0.1,0.1,0.2,300,200,310\n");
  Write("dup.csv", "t,x,y,z,u1,v1,u2,v2,x\n0,0.1,0.1,0.2,300,200,310,205,1\n");
  Write("missing.csv", "t,x,y,u1,v1,u2,v2\n0,0.1,0.1,300,200,310,205\n");
  Write("empty.csv", "");
  Write("inf.csv", good + "0,0.1,0.1,inf,300,200,310,205\n");
  std::string few = good;
  for (int k = 0; k < 5; ++k)
    few += std::to_string(k) + ",0.0" + std::to_string(k) + ",0.01,0.02,300,200,310,205\n";
  Write("few.csv", few);
  Write("three.csv", "t,x,y,z,u1,v1,u2,v2,u3,v3\n0,0.1,0.1,0.2,300,200,310,205,1,2\n");
  struct Case {
    std::string args, expect;
  };
  const std::string o = " -o " + Out("out.json") + " --report " + Out("rep.json");
  const Case cases[] = {
      {"calibrate --log " + Out("text.csv") + " --init " + rig + o, "text.csv:2:7: column 'y'"},
      {"calibrate --log " + Out("count.csv") + " --init " + rig + o, "count.csv:2:1: expected 8"},
      {"calibrate --log " + Out("dup.csv") + " --init " + rig + o, "duplicate column name 'x'"},
      {"calibrate --log " + Out("missing.csv") + " --init " + rig + o,
       "missing required column 'z'"},
      {"calibrate --log " + Out("empty.csv") + " --init " + rig + o, "empty.csv: empty file"},
      {"calibrate --log " + Out("inf.csv") + " --init " + rig + o, "inf.csv:2:11: column 'z'"},
      {"calibrate --log " + Out("few.csv") + " --init " + rig + o, "too few samples for camera 1"},
      {"calibrate --log " + Out("three.csv") + " --init " + rig + o,
       "the rig has 2 cameras but the log"},
      {"calibrate --log " + Out("nope.csv") + " --init " + rig + o, "nope.csv"},
      {"calibrate --log " + Src("data/real/motions.csv") + " --loss tukey" + o, "--loss"},
      {"calibrate --log " + Src("data/real/motions.csv") + " --refine some" + o, "--refine"},
      {"simulate-log --true " + rig + " --samples 10 --outliers 0.1:20 --seed 1 -o " + Out("s.csv"),
       "--outliers"},
      {"simulate-log --true " + rig + " --box x=0:1 --seed 1 -o " + Out("s.csv"), "--box"},
  };
  const int inputs = CountFiles();
  for (const Case& c : cases) {
    const Result r = Run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    EXPECT_EQ(CountFiles(), inputs) << "output left behind by: " << c.args;
  }
}

TEST_F(CalibrateCli, QualityReportInMarkdownWithItsFigureAndInTheJson) {
  const std::string real =
      " --log " + Src("data/real/motions.csv") + " --init " + Src("data/real/intrinsics.json");
  const Result md = Run("calibrate" + real + " -o " + Out("rig.json") + " --report " + Out("q.md"));
  ASSERT_EQ(md.code, 0) << md.err;
  EXPECT_NE(md.out.find("observability: grade C"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("held-out error (leave-one-out, 20 refits): cam0"), std::string::npos)
      << md.out;
  EXPECT_NE(md.out.find("bootstrap (200 resamples, seed 1)"), std::string::npos) << md.out;
  const std::string text = Slurp(Out("q.md"));
  EXPECT_NE(text.find("## Held-out error"), std::string::npos);
  EXPECT_NE(text.find("![held-out error per pose](q_held_out.png)"), std::string::npos);
  EXPECT_NE(text.find("| cam2 | 20 | 0.624 |"), std::string::npos) << text;
  EXPECT_NE(text.find("| tool.z | mm |"), std::string::npos);
  const std::string png = Slurp(Out("q_held_out.png"));
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  // The JSON report has the same numbers in its quality section; k-fold and a seed asked for.
  const Result js = Run("calibrate" + real + " -o " + Out("rig2.json") + " --report " +
                        Out("q.json") + " --holdout kfold:4 --bootstrap 50 --bootstrap-seed 7");
  ASSERT_EQ(js.code, 0) << js.err;
  const nlohmann::json q = nlohmann::json::parse(Slurp(Out("q.json")))["quality"];
  EXPECT_EQ(q["held_out"]["method"], "k-fold");
  EXPECT_EQ(q["held_out"]["folds"], 4);
  EXPECT_EQ(q["bootstrap"]["resamples"].get<int>() + q["bootstrap"]["failed"].get<int>(), 50);
  EXPECT_EQ(q["bootstrap"]["seed"], 7);
  EXPECT_EQ(q["observability"]["grade"], "C");
  EXPECT_EQ(q["observability"]["parameters"].size(), 21u);
  const Result none =
      Run("calibrate" + real + " -o " + Out("rig3.json") + " --holdout none --bootstrap 0 --quiet");
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_NE(none.out.find("held-out error: not asked for"), std::string::npos) << none.out;
}

TEST_F(CalibrateCli, DegenerateLogsAreRefusedNamingTheParameter) {
  const std::string rig = Src("data/rigs/paper.json");
  const std::string sim = "simulate-log --true " + rig + " --seed 3 ";
  ASSERT_EQ(Run(sim + "--samples 100 --orientations --max-tilt 0 --tool-offset 0,0,0.26 -o " +
                Out("fixed.csv"))
                .code,
            0);
  ASSERT_EQ(Run(sim + "--samples 100 --box x=-0.0005:0.0005,y=-0.06:0.06,z=-0.06:0.06 -o " +
                Out("slab.csv"))
                .code,
            0);
  std::string line = "t,x,y,z,u1,v1,u2,v2\n";
  for (int k = 0; k < 20; ++k) {
    const double y = -0.1 + 0.01 * k;
    line += std::to_string(k) + ",0," + std::to_string(y) + ",0," + std::to_string(320 + 100 * y) +
            ",240," + std::to_string(320 + 90 * y) + ",240\n";
  }
  Write("line.csv", line);
  struct Case {
    std::string args, expect;
  };
  const std::string o = " -o " + Out("out.json") + " --report " + Out("rep.json");
  const Case cases[] = {
      {"calibrate --log " + Out("fixed.csv") + " --init " + rig + o,
       "(tool.x, tool.y, tool.z) cannot be separated from the camera positions; add poses that "
       "tilt the tool"},
      {"calibrate --log " + Out("slab.csv") + " --init " + rig + " --refine intrinsics" + o,
       "its focal length (left.fx, left.fy) cannot be separated from its distance"},
      {"calibrate --log " + Out("line.csv") + " --init " + rig + o, "are collinear"},
  };
  const int inputs = CountFiles();
  for (const Case& c : cases) {
    const Result r = Run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("InitGoogleLogging"), std::string::npos) << r.err;
    EXPECT_EQ(CountFiles(), inputs) << "output left behind by: " << c.args;
  }
  // Nearly degenerate: a warning in vergence's words, no raw solver log line.
  ASSERT_EQ(Run(sim + "--samples 100 --orientations --max-tilt 6 --tool-offset 0,0,0.26 -o " +
                Out("weak.csv"))
                .code,
            0);
  const Result weak = Run("calibrate --log " + Out("weak.csv") + " --init " + rig + o);
  ASSERT_EQ(weak.code, 0) << weak.err;
  EXPECT_NE(weak.err.find("vergence: warning: the tool turns little"), std::string::npos)
      << weak.err;
  EXPECT_NE(weak.err.find("tilt the tool about its"), std::string::npos) << weak.err;
  EXPECT_EQ(weak.err.find("InitGoogleLogging"), std::string::npos) << weak.err;
  EXPECT_EQ(weak.err.find("WARNING:"), std::string::npos) << weak.err;
}

TEST_F(CalibrateCli, MemoryNeedBeyondWhatIsAvailableIsRefused) {
  ASSERT_EQ(
      Run("simulate-log --true " + Rig() + " --samples 100 --seed 4 -o " + Out("log.csv")).code, 0);
  const int inputs = CountFiles();
  const std::string cmd = std::string(VERGENCE_BINARY) + " calibrate --log " + Out("log.csv") +
                          " --init " + Rig() + " -o " + Out("rig.json");
  const Result r = vergence::testing::Shell("VERGENCE_MEMORY_AVAILABLE=100000 " + cmd, dir_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("the log has 200 observations (100 samples); calibrating it needs about "
                       "260000 bytes"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("only 100000 bytes"), std::string::npos) << r.err;
  EXPECT_EQ(CountFiles(), inputs);
  const Result bad = vergence::testing::Shell("VERGENCE_MEMORY_AVAILABLE=lots " + cmd, dir_);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("VERGENCE_MEMORY_AVAILABLE"), std::string::npos) << bad.err;
  const Result ok = vergence::testing::Shell("VERGENCE_MEMORY_AVAILABLE=260000 " + cmd, dir_);
  EXPECT_EQ(ok.code, 0) << ok.err;
  // --max-memory: the same check against the limit given (exit 2 naming the flag), and the
  // estimate made before solving in the JSON report (200 observations at Ceres' 1300 bytes).
  const int before = CountFiles();
  const Result limited = Run("calibrate --log " + Out("log.csv") + " --init " + Rig() +
                             " --max-memory 100kB -o " + Out("m.json"));
  EXPECT_EQ(limited.code, 2) << limited.err;
  EXPECT_NE(limited.err.find("--max-memory"), std::string::npos) << limited.err;
  EXPECT_NE(limited.err.find("only 100000 bytes"), std::string::npos) << limited.err;
  EXPECT_EQ(CountFiles(), before);  // refused before writing anything
  EXPECT_EQ(
      Run("calibrate --log " + Out("log.csv") + " --max-memory lots -o " + Out("m.json")).code, 2);
  const Result allowed =
      Run("calibrate --log " + Out("log.csv") + " --init " + Rig() + " --max-memory 1GB --report " +
          Out("m_report.json") + " -o " + Out("m.json"));
  ASSERT_EQ(allowed.code, 0) << allowed.err;
  const nlohmann::json rep = nlohmann::json::parse(Slurp(Out("m_report.json")));
  EXPECT_EQ(rep["solver"]["method"], "ceres");
  EXPECT_EQ(rep["solver"]["estimate"]["observations"], 200);
  EXPECT_EQ(rep["solver"]["estimate"]["bytes"], 260000.0);
  EXPECT_EQ(rep["solver"]["estimate"]["limit_bytes"], 1000000000);
  const Result holdout = Run("calibrate --log " + Out("log.csv") + " --init " + Rig() +
                             " --holdout kfold:1 -o " + Out("x.json"));
  EXPECT_EQ(holdout.code, 2);
  EXPECT_NE(holdout.err.find("--holdout"), std::string::npos) << holdout.err;
}

}  // namespace

namespace {

// The clock offset end to end: simulate-log writes the log and robot.csv with a known δ,
// calibrate --time-offset estimate finds it and writes it into the rig and the report's
// quality section; a stop-and-go log is refused naming --time-offset none.
TEST_F(CalibrateCli, EstimatesTheClockOffsetOfASimulatedLog) {
  const std::string sim = "simulate-log --true " + Src("data/rigs/paper.json") +
                          " --trajectory-rate 250 --seed 4 --nominal-out " + Out("nominal.json");
  const Result s = Run(sim + " --speed 0.15 --time-offset 0.025 --trajectory " + Out("robot.csv") +
                       " -o " + Out("log.csv"));
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_EQ(Slurp(Out("robot.csv")).rfind("t,x,y,z,qw,qx,qy,qz\n", 0), 0u);
  const Result r = Run("calibrate --log " + Out("log.csv") + " --init " + Out("nominal.json") +
                       " --trajectory " + Out("robot.csv") + " --time-offset estimate -o " +
                       Out("rig.json") + " --report " + Out("report.json") + " --bootstrap 0");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rig = nlohmann::json::parse(Slurp(Out("rig.json")));
  EXPECT_NEAR(rig["time_offset"].get<double>(), 0.025, 1e-3);
  EXPECT_GT(rig["time_offset_std"].get<double>(), 0.0);
  EXPECT_EQ(rig["covariance"]["parameters"].back(), "time_offset");
  const nlohmann::json rep = nlohmann::json::parse(Slurp(Out("report.json")));
  const nlohmann::json& t = rep["quality"]["time_offset"];
  EXPECT_EQ(t["mode"], "estimate");
  EXPECT_NEAR(t["speed_m_s"].get<double>(), 0.15, 0.05);
  EXPECT_EQ(t["centre_effect_mm"].size(), 2u);

  const Result still = Run(sim + " --sample-period 0.5 --samples 60 --trajectory " +
                           Out("still.csv") + " -o " + Out("still_log.csv"));
  ASSERT_EQ(still.code, 0) << still.err;
  const Result refused =
      Run("calibrate --log " + Out("still_log.csv") + " --init " + Out("nominal.json") +
          " --trajectory " + Out("still.csv") + " --time-offset estimate -o " + Out("no.json"));
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--time-offset none"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(Out("no.json")));
}

}  // namespace
