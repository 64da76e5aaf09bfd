// The progress line of the long commands: drawn on a terminal (here a pseudo-terminal from
// forkpty, testing::ShellInTerminal), silent with --quiet and when stderr is a file.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "cli_fixture.h"

namespace {

using vergence::testing::Result;
using vergence::testing::ShellInTerminal;

class ProgressCli : public vergence::testing::CliTest {
 protected:
  // `vergence ARGS` at a terminal (stdout and stderr both on it), the line drawn from the
  // start (VERGENCE_PROGRESS_DELAY=0) so that short test runs show it.
  Result RunInTerminal(const std::string& args) {
    return ShellInTerminal("VERGENCE_PROGRESS_DELAY=0 " + std::string(VERGENCE_BINARY) + " " +
                           args);
  }

  // Runs ARGS at a terminal, with --quiet at a terminal, and with stderr in a file: the
  // line "LABEL: DONE/TOTAL (P%) elapsed Xs eta Ys" shows only in the first, at 0 at once
  // and at 100% when done (TOTAL = `total` unless -1), before what the command prints
  // (`printed`) on stdout.
  void ExpectProgressOnlyAtATerminal(const std::string& args, const std::string& label,
                                     int64_t total, const std::string& printed) {
    SCOPED_TRACE(args);
    const Result tty = RunInTerminal(args);
    ASSERT_EQ(tty.code, 0) << tty.out;
    const std::regex first("^\r" + label + R"(: 0/\d+ \(  0%\) elapsed \d+\.\ds eta --)");
    EXPECT_TRUE(std::regex_search(tty.out, first)) << tty.out;
    const std::regex last("\r" + label + R"(: (\d+)/\1 \(100%\) elapsed \d+\.\ds eta 0\.0s *\r\n)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(tty.out, m, last)) << tty.out;
    if (total >= 0) {
      EXPECT_EQ(m[1].str(), std::to_string(total)) << tty.out;
    }
    EXPECT_LT(static_cast<size_t>(m.position(0)), tty.out.find(printed)) << tty.out;
    // One line, drawn over itself: its first newline ends it.
    EXPECT_EQ(tty.out.find("\r\n"), static_cast<size_t>(m.position(0) + m.length(0) - 2));

    const std::regex any(label + R"(: \d+/\d+ \()");
    const Result quiet = RunInTerminal(args + " --quiet");
    ASSERT_EQ(quiet.code, 0) << quiet.out;
    EXPECT_FALSE(std::regex_search(quiet.out, any)) << quiet.out;
    EXPECT_EQ(quiet.out.find("elapsed"), std::string::npos) << quiet.out;
    EXPECT_NE(quiet.out.find(printed), std::string::npos) << quiet.out;

    const Result pipe = Run(args);
    ASSERT_EQ(pipe.code, 0) << pipe.err;
    EXPECT_EQ(pipe.err.find("elapsed"), std::string::npos) << pipe.err;
    EXPECT_EQ(pipe.err.find('\r'), std::string::npos) << pipe.err;
    EXPECT_NE(pipe.out.find(printed), std::string::npos) << pipe.out;
  }

  // A calibrated rig with a covariance, from the committed log.
  std::string Calibrated() {
    const Result r = Run("calibrate --log " + Src("data/calibration/paper_log.csv") + " --init " +
                         Src("data/calibration/paper_nominal.json") + " -o " + Out("cal.json"));
    EXPECT_EQ(r.code, 0) << r.err;
    return Out("cal.json");
  }
};

TEST_F(ProgressCli, Calibrate) {
  ExpectProgressOnlyAtATerminal("calibrate --log " + Src("data/calibration/paper_log.csv") +
                                    " --init " + Src("data/calibration/paper_nominal.json") +
                                    " -o " + Out("rig.json"),
                                "calibrate", -1, "calibrated 2 cameras");
}

TEST_F(ProgressCli, ProbabilityMap) {
  const std::string cal = Calibrated();
  ExpectProgressOnlyAtATerminal("stability-map rig --estimate " + cal + " --covariance " + cal +
                                    " --samples 30 --plane xy --at 0 --x=-0.3:0.6:31 "
                                    "--y=-0.4:0.4:31 --model sampled --gain 15",
                                "probability map", 30, "p_stable");  // the draws
}

TEST_F(ProgressCli, StabilityMapVolume) {
  ExpectProgressOnlyAtATerminal("stability-map rig --estimate " + Rig() +
                                    " --perturb inward=5 --volume --x=-0.2:0.2:21 "
                                    "--y=-0.2:0.2:21 --z=-0.2:0.2:20 --model sampled",
                                "stability map", 8820, "stereo rig map");
}

TEST_F(ProgressCli, GainBoundsOverAGrid) {
  ExpectProgressOnlyAtATerminal("gain-bounds rig --estimate " + Rig() +
                                    " --perturb inward=6 --plane xy --at 0 --x=-0.3:0.6:41 "
                                    "--y=-0.4:0.4:31",
                                "stability map", 1271, "gain bounds over 1,271 points");
}

TEST_F(ProgressCli, MarginAndWorstCase) {
  ExpectProgressOnlyAtATerminal("margin --estimate " + Rig() +
                                    " --family rot=1deg --region point:0,0,0 --evaluations 60 "
                                    "--local-evaluations 20 --tolerance 1e-3",
                                "margin radii", -1, "largest radius");
  ExpectProgressOnlyAtATerminal("margin --estimate " + Rig() +
                                    " --family rot=1deg --radius 5 --region point:0,0,0 "
                                    "--evaluations 60 --local-evaluations 20",
                                "margin evaluations", -1, "worst case at radius 5");
}

TEST_F(ProgressCli, ServoAndTrackMarkers) {
  ExpectProgressOnlyAtATerminal("servo --estimate " + Rig() +
                                    " --perturb inward=0 --start 0.01,0.01,0.01 --goal 0,0,0 "
                                    "--duration 5",
                                "servo", -1, "servo (fast mode): converged");
  ExpectProgressOnlyAtATerminal("track-markers --poses " + Src("data/real/poses.csv") +
                                    " --images " + Src("data/real/images") +
                                    " --cameras 3 --marker-id 9 -o " + Out("log.csv"),
                                "track-markers", 20, "20 poses, 60 images read");  // the poses
}

TEST_F(ProgressCli, CompareCalibration) {
  ExpectProgressOnlyAtATerminal("compare-calibration --true " + Rig() + " --seeds 3 -o -",
                                "compare-calibration", 3, "# Calibration: vergence against OpenCV");
}

TEST_F(ProgressCli, Validate) {
  ExpectProgressOnlyAtATerminal("validate --estimate " + Rig() +
                                    " --perturb inward=7.45 --plane xz --at 0 --x=-0.3:0.5:9 "
                                    "--z=-0.2:0.2:5 --samples 20 --duration 5",
                                "validate", 20, "validate: 20 points");
}

}  // namespace

namespace {

// With the standard first delay (0.5 s) a command that finishes sooner leaves no line at
// a terminal: a quick map prints its summary and nothing else.
TEST_F(ProgressCli, QuickCommandsLeaveNoLine) {
  const Result r =
      ShellInTerminal(std::string("env -u VERGENCE_PROGRESS_DELAY ") + VERGENCE_BINARY +
                      " stability-map planar --baseline 2 --theta 5,-5 "
                      "--x=-1:1:11 --z=0.5:3:11");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("stable"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("elapsed"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find('\r'), r.out.find("\r\n")) << r.out;  // no line drawn over
}

}  // namespace
