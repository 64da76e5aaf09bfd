// Delay margins and the (gain, latency) map of gain-bounds against the servo
// loop itself: the simulator schedules each command `--latency` seconds after its image, with
// no knowledge of the fractional-delay polynomial, and must converge a little inside the
// predicted margin and fail a little outside it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

class LatencyCli : public vergence::testing::CliTest {
 protected:
  json RunJson(const std::string& args) {
    const vergence::testing::Result r = Run(args + " --json -");
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    return json::parse(r.out);
  }
};

std::string Num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

TEST_F(LatencyCli, ServoLoopConvergesInsideTheDelayMarginAndFailsOutside) {
  const std::string rig = Rig();
  const double T = 0.063;
  struct Case {
    std::string truth, point;
    double gain;
  };
  // Exact calibration at the target, and a point of a rig turned 2 degrees inward.
  for (const Case& c :
       {Case{"--true " + rig, "0,0,0", 12.0}, Case{"--perturb inward=2", "0.05,0,0.05", 7.0}}) {
    const json g = RunJson("gain-bounds rig --estimate " + rig + " " + c.truth + " --point " +
                           c.point + " --gain " + Num(c.gain));
    const json& dm = g["delay_margin"];
    ASSERT_TRUE(dm["stable_at_latency"].get<bool>());
    ASSERT_FALSE(dm["stable_unbounded"].get<bool>());
    const double margin = dm["extra_latency_stable"].get<double>();
    ASSERT_GT(margin, 0.0);
    ASSERT_LT(margin, 0.5);
    for (double factor : {0.85, 1.15}) {
      const double latency = T + factor * margin;
      // The same loop in simulation: ideal robot, fast mode, period T, from 2 cm away.
      const json s =
          RunJson("servo --estimate " + rig + " " + c.truth + " --goal " + c.point + " --start " +
                  [&] {
                    std::istringstream in(c.point);
                    double x, y, z;
                    char comma;
                    in >> x >> comma >> y >> comma >> z;
                    return Num(x + 0.02) + "," + Num(y + 0.01) + "," + Num(z);
                  }() +
                  " --gain " + Num(c.gain) + " --latency " + Num(latency) +
                  " --robot ideal --rate " + Num(1 / T) + " --duration 60");
      EXPECT_EQ(s["converged"].get<bool>(), factor < 1)
          << c.truth << " at " << c.point << ", gain " << c.gain << ", latency " << latency
          << " (margin " << margin << " beyond " << T << ")";
    }
  }
}

TEST_F(LatencyCli, GainLatencyMapFiles) {
  const vergence::testing::Result r =
      Run("gain-bounds planar --baseline 0.3 --theta 0,0 --point 0,1 --gains 1:31:31 --latencies "
          "0:0.189:28 --csv " +
          Out("m.csv") + " --png " + Out("m.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(Out("m.csv"));
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "gain,latency,stable,overdamped,max_root_modulus");
  int rows = 0, stable = 0;
  while (std::getline(in, line)) {
    ++rows;
    double k, l;
    int st, od;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%d,%d", &k, &l, &st, &od), 4) << line;
    stable += st;
    // Exact calibration at whole samples (docs/method.md, section 7): d = 0 stable iff
    // k < 2/T = 31.7, d = 1 iff k < 1/T = 15.87, d = 2 iff k < 9.810.
    if (l == 0) EXPECT_EQ(st, k < 2 / 0.063) << line;
    if (std::abs(l - 0.063) < 1e-12) EXPECT_EQ(st, k < 1 / 0.063) << line;
    if (std::abs(l - 0.126) < 1e-12) EXPECT_EQ(st, k < 9.81) << line;
    if (od) EXPECT_TRUE(st) << line;
  }
  EXPECT_EQ(rows, 31 * 28);
  EXPECT_GT(stable, 0);
  EXPECT_GT(fs::file_size(Out("m.png")), 10000u);
  const vergence::testing::Result bad =
      Run("gain-bounds planar --baseline 0.3 --theta 0,0 --point 0,1 --gains 1:31:31 --csv " +
          Out("b.csv"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("needs both --gains"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(Out("b.csv")));
  const vergence::testing::Result both =
      Run("gain-bounds planar --baseline 0.3 --theta 0,0 --point 0,1 --delay 2 --latency 0.1");
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("not both"), std::string::npos) << both.err;
}

TEST_F(LatencyCli, RobotResponseOptions) {
  // The inner servo's rate and response reach the simulated robot (and are recorded).
  const std::string base = "servo --estimate " + Rig() + " --true " + Rig() +
                           " --start 0.02,0.01,0 --goal 0,0,0 --gain 4 --duration 10";
  const json fast = RunJson(base);
  const json slow = RunJson(base + " --robot-time-constant 0.08 --servo-rate 50");
  EXPECT_EQ(fast["servo_rate_hz"].get<double>(), 140.0);
  EXPECT_EQ(fast["robot_time_constant_s"].get<double>(), 0.01);
  EXPECT_EQ(slow["servo_rate_hz"].get<double>(), 50.0);
  EXPECT_EQ(slow["robot_time_constant_s"].get<double>(), 0.08);
  EXPECT_NE(slow["overshoot_m"].get<double>(), fast["overshoot_m"].get<double>());
  EXPECT_TRUE(RunJson(base + " --robot ideal")["servo_rate_hz"].is_null());
  for (const char* bad : {" --servo-rate 0", " --robot-time-constant -1"}) {
    const vergence::testing::Result r = Run(base + bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find(std::string(bad).substr(1, std::string(bad).find(' ', 1) - 1)),
              std::string::npos)
        << r.err;
  }
}

}  // namespace
