// The identified loop (vergence.loop/1 of identify-loop) in every sampled analysis and the
// servo simulator: a run of the simulator with a known latency and robot is identified, then each
// command with --loop must say in its JSON that it used the identified period, delay and robot,
// and give the result of the same command with those values as explicit flags. --loop with a
// timing flag is refused by name.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.h"

namespace {

using nlohmann::json;

std::string Num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

class LoopCli : public vergence::testing::CliTest {
 protected:
  json RunJson(const std::string& args) {
    const vergence::testing::Result r = Run(args + " --json -");
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    return r.code == 0 ? json::parse(r.out) : json();
  }
  // identify-loop of a simulated square-task run: `robot` the servo's robot flags.
  std::string Identify(const std::string& robot, const std::string& model, double latency,
                       const std::string& extra = "") {
    const std::string run = Out("run.csv"), loop = Out("loop_" + model + ".json");
    const vergence::testing::Result s =
        Run("servo --estimate " + Rig() +
            " --perturb inward=0 --start 0.03,0.02,-0.02 --goal "
            "0,0,0 --task square --gain 2 --duration 12 --noise-px 0.3 --seed 7 --latency " +
            Num(latency) + " " + robot + " --csv " + run);
    EXPECT_EQ(s.code, 0) << s.err;
    const vergence::testing::Result i =
        Run("identify-loop --log " + run + " --model " + model + " " + extra + " --json " + loop);
    EXPECT_EQ(i.code, 0) << i.err;
    return loop;
  }
  json Read(const std::string& path) { return json::parse(std::ifstream(path)); }
};

// The identified values as identify-loop wrote them.
struct Loop {
  double period, delay, hz = NAN, zeta = NAN;
};

Loop Values(const json& j) {
  const json& f = j["fit"];
  Loop l{j["period_s"].get<double>(), f["delay"]["s"].get<double>()};
  if (f.contains("natural_frequency_hz")) {
    l.hz = f["natural_frequency_hz"]["value"].get<double>();
    l.zeta = f["damping"]["value"].get<double>();
  }
  return l;
}

void ExpectTiming(const json& used, const std::string& file, const Loop& l,
                  const std::string& model) {
  EXPECT_EQ(used["source"], file);
  EXPECT_EQ(used["model"], model);
  EXPECT_DOUBLE_EQ(used["period_s"].get<double>(), l.period);
  EXPECT_DOUBLE_EQ(used["latency_s"].get<double>(), l.delay);
  const double samples = used["delay_samples"].get<int>() + used["delay_fraction"].get<double>();
  EXPECT_NEAR(samples * l.period, l.delay, 1e-12);
}

TEST_F(LoopCli, EverySampledAnalysisTakesTheIdentifiedTiming) {
  // A delay model fitted as continuous (the ideal robot): the sampled model's robot is ideal, and
  // every analysis gives the result of its explicit timing flags.
  const std::string loop = Identify("--robot ideal", "delay", 0.08);
  const Loop l = Values(Read(loop));
  ASSERT_NEAR(l.delay, 0.08, 0.005);  // the simulator's latency, identified
  const std::string timing = " --period " + Num(l.period) + " --latency " + Num(l.delay);
  const std::string rig = " --estimate " + Rig() + " --perturb inward=2";

  const json g = RunJson("gain-bounds rig" + rig + " --point 0.02,0,0.05 --gain 3 --loop " + loop);
  ExpectTiming(g["loop"], loop, l, "delay");
  EXPECT_EQ(g["loop"]["sampled_robot"]["response"], "none");
  EXPECT_EQ(g["loop"]["sampled_robot"]["servo_rate_hz"], 0);
  EXPECT_FALSE(g["loop"].contains("robot"));
  EXPECT_DOUBLE_EQ(g["period"].get<double>(), l.period);
  const json ge = RunJson("gain-bounds rig" + rig + " --point 0.02,0,0.05 --gain 3" + timing);
  EXPECT_EQ(g["k_max"], ge["k_max"]);
  EXPECT_EQ(g["k_osc"], ge["k_osc"]);
  EXPECT_EQ(g["delay_margin"], ge["delay_margin"]);
  EXPECT_FALSE(ge.contains("loop"));

  // gain-bounds over a plane.
  const std::string plane = " --plane xz --at 0 --x -0.1:0.1:7 --z -0.1:0.1:5";
  const json gm = RunJson("gain-bounds rig" + rig + plane + " --loop " + loop);
  ExpectTiming(gm["loop"], loop, l, "delay");
  const json gme = RunJson("gain-bounds rig" + rig + plane + timing);
  EXPECT_EQ(gm["k_max_min"], gme["k_max_min"]);
  EXPECT_EQ(gm["k_max_median"], gme["k_max_median"]);

  // stability-map --model sampled.
  const json m =
      RunJson("stability-map rig" + rig + plane + " --model sampled --gain 6 --loop " + loop);
  ExpectTiming(m["loop"], loop, l, "delay");
  const json me = RunJson("stability-map rig" + rig + plane + " --model sampled --gain 6" + timing);
  for (const char* k : {"stable_points", "valid_points", "disc_stable_points"}) {
    if (me.contains(k)) EXPECT_EQ(m[k], me[k]) << k;
  }
  json ms = m["sampled"], mes = me["sampled"];
  for (const char* timing : {"classify_points_per_second", "classify_seconds"}) {
    ms.erase(timing);
    mes.erase(timing);
  }
  EXPECT_EQ(ms, mes);
  EXPECT_GT(ms["stable_points"].get<int>(), 0);

  // margin with the sampled model.
  const std::string margin =
      "margin --planar 2 --region point:0,6 --family inward+ --model "
      "sampled --gain 6";
  const json r = RunJson(margin + " --loop " + loop);
  ExpectTiming(r["loop"], loop, l, "delay");
  const json re = RunJson(margin + timing);
  EXPECT_EQ(r["largest_radius"], re["largest_radius"]);
  EXPECT_EQ(r["sampled"], re["sampled"]);
}

// A second-order response identified at the inner servo's rate: the sampled analyses put it in
// their model (it takes phase, so the gain limit falls below that of the latency alone), and say
// so in their JSON.
TEST_F(LoopCli, SampledAnalysesTakeTheIdentifiedResponse) {
  const std::string loop =
      Identify("--robot-response second-order --robot-bandwidth 3 --robot-damping 0.7",
               "second-order", 0.08, "--servo-rate 140");
  const json id = Read(loop);
  ASSERT_TRUE(id["model_selection"]["richer_warranted"].get<bool>());
  const Loop l = Values(id);
  ASSERT_NEAR(l.hz, 3, 0.45);
  EXPECT_TRUE(id["gain_bounds"]["robot_response_included"].get<bool>());
  EXPECT_EQ(id["gain_bounds"]["sampled_robot"]["response"], "second-order");
  const std::string timing = " --period " + Num(l.period) + " --latency " + Num(l.delay);
  const std::string rig = " --estimate " + Rig() + " --perturb inward=2";
  const json g = RunJson("gain-bounds rig" + rig + " --point 0.02,0,0.05 --gain 3 --loop " + loop);
  ExpectTiming(g["loop"], loop, l, "second-order");
  const json& robot = g["loop"]["sampled_robot"];
  EXPECT_TRUE(g["loop"]["robot_response_included"].get<bool>());
  EXPECT_EQ(robot["response"], "second-order");
  EXPECT_DOUBLE_EQ(robot["natural_frequency_hz"].get<double>(), l.hz);
  EXPECT_DOUBLE_EQ(robot["damping"].get<double>(), l.zeta);
  EXPECT_DOUBLE_EQ(robot["servo_rate_hz"].get<double>(), 140);
  EXPECT_DOUBLE_EQ(robot["extra_latency_s"].get<double>(), 0.5 / 140);
  EXPECT_TRUE(robot["time_constant_s"].is_null());
  const json ge = RunJson("gain-bounds rig" + rig + " --point 0.02,0,0.05 --gain 3" + timing);
  EXPECT_LT(g["k_max"].get<double>(), ge["k_max"].get<double>());
  // stability-map --model sampled: a gain between the two limits is stable without the response
  // and unstable with it.
  const double k = 0.5 * (g["k_max"].get<double>() + ge["k_max"].get<double>());
  const std::string point = " --plane xz --at 0 --x 0.02:0.02:1 --z 0.05:0.05:1";
  const json m = RunJson("stability-map rig" + rig + point + " --model sampled --gain " + Num(k) +
                         " --loop " + loop);
  const json me =
      RunJson("stability-map rig" + rig + point + " --model sampled --gain " + Num(k) + timing);
  EXPECT_EQ(m["sampled"]["stable_points"], 0);
  EXPECT_EQ(me["sampled"]["stable_points"], 1);
}

// The servo simulator with --loop runs the identified rate, latency and second-order robot:
// the same run as the explicit flags, and its JSON says which.
TEST_F(LoopCli, ServoRunsTheIdentifiedLoop) {
  const std::string loop =
      Identify("--robot-response second-order --robot-bandwidth 2 --robot-damping 0.5",
               "second-order", 0.05, "--servo-rate 140");
  const Loop l = Values(Read(loop));
  ASSERT_TRUE(std::isfinite(l.hz));
  const std::string base = "servo --estimate " + Rig() +
                           " --perturb inward=1 --start 0.01,0.01,0.02 --goal 0,0,0 --gain 3 "
                           "--duration 4";
  const json s = RunJson(base + " --loop " + loop);
  ExpectTiming(s["loop"], loop, l, "second-order");
  const json& robot = s["loop"]["robot"];
  EXPECT_EQ(robot["robot"], "servo");
  EXPECT_EQ(robot["robot_response"], "second-order");
  EXPECT_DOUBLE_EQ(robot["robot_bandwidth_hz"].get<double>(), l.hz);
  EXPECT_DOUBLE_EQ(robot["robot_damping"].get<double>(), l.zeta);
  EXPECT_DOUBLE_EQ(robot["servo_rate_hz"].get<double>(), 140);
  EXPECT_DOUBLE_EQ(s["rate_hz"].get<double>(), 1 / l.period);
  EXPECT_DOUBLE_EQ(s["latency_s"].get<double>(), l.delay);
  EXPECT_DOUBLE_EQ(s["robot_bandwidth_hz"].get<double>(), l.hz);
  const json e = RunJson(base + " --rate " + Num(1 / l.period) + " --latency " + Num(l.delay) +
                         " --robot-response second-order --robot-bandwidth " + Num(l.hz) +
                         " --robot-damping " + Num(l.zeta) + " --servo-rate 140");
  for (const char* k : {"frames", "converged", "final_position_error_m", "overshoot_m"}) {
    EXPECT_EQ(s[k], e[k]) << k;
  }
}

// A delay model identified from an ideal robot's run: validate runs the ideal robot at the
// identified period and latency, as with the explicit flags.
TEST_F(LoopCli, ValidateRunsTheIdentifiedLoop) {
  const std::string loop = Identify("--robot ideal", "delay", 0.07);
  const Loop l = Values(Read(loop));
  ASSERT_NEAR(l.delay, 0.07, 0.005);
  const std::string base = "validate --estimate " + Rig() +
                           " --perturb inward=3 --plane xz --at 0 --x -0.1:0.1:9 --z "
                           "-0.1:0.1:9 --samples 6 --offsets 1 --duration 4 --gain 8 --quiet";
  const json v = RunJson(base + " --loop " + loop);
  ExpectTiming(v["loop"], loop, l, "delay");
  EXPECT_TRUE(v["loop"]["robot_response_included"].get<bool>());
  EXPECT_EQ(v["loop"]["robot"]["robot"], "ideal");
  EXPECT_EQ(v["robot"], "ideal");
  const json e = RunJson(base + " --period " + Num(l.period) + " --latency " + Num(l.delay) +
                         " --robot ideal");
  EXPECT_EQ(v["sampled"], e["sampled"]);
  EXPECT_EQ(v["continuous"], e["continuous"]);
  EXPECT_EQ(v["agreement"], e["agreement"]);
}

TEST_F(LoopCli, RefusesTheLoopWithTimingFlagsAndBadLoopFiles) {
  const std::string loop = Identify("--robot ideal", "delay", 0.063);
  const std::string rig = " --estimate " + Rig() + " --perturb inward=2";
  struct Case {
    std::string args, flag;
  };
  for (const Case& c : {
           Case{"gain-bounds rig" + rig + " --point 0,0,0 --period 0.05", "--period"},
           Case{"gain-bounds rig" + rig + " --point 0,0,0 --delay 2", "--delay"},
           Case{"stability-map rig" + rig +
                    " --plane xz --at 0 --x -0.1:0.1:3 --z -0.1:0.1:3 "
                    "--model sampled --latency 0.1",
                "--latency"},
           Case{"margin --planar 2 --region point:0,6 --family inward+ --model sampled --period 1",
                "--period"},
           Case{"validate" + rig + " --plane xz --at 0 --x -0.1:0.1:3 --z -0.1:0.1:3 --robot servo",
                "--robot"},
           Case{"servo" + rig + " --start 0.01,0,0 --goal 0,0,0 --latency 0.05", "--latency"},
           Case{"servo" + rig + " --start 0.01,0,0 --goal 0,0,0 --rate 30", "--rate"},
           Case{"servo" + rig + " --start 0.01,0,0 --goal 0,0,0 --robot-response second-order",
                "--robot-response"},
           Case{"servo" + rig + " --start 0.01,0,0 --goal 0,0,0 --robot-time-constant 0.02",
                "--robot-time-constant"},
       }) {
    const vergence::testing::Result r = Run(c.args + " --loop " + loop);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_NE(r.err.find("--loop"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << r.err;
  }
  // The continuous model has no period: --loop needs --model sampled.
  const vergence::testing::Result c = Run("stability-map rig" + rig +
                                          " --plane xz --at 0 --x -0.1:0.1:3 --z -0.1:0.1:3 "
                                          "--loop " +
                                          loop);
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("--model sampled"), std::string::npos) << c.err;
  // A loop file with a negative delay: exit 2 naming the file and the field.
  json bad = Read(loop);
  bad["fit"]["delay"]["s"] = -0.01;
  const std::string bad_path = Write("bad_loop.json", bad.dump());
  const vergence::testing::Result b =
      Run("gain-bounds rig" + rig + " --point 0,0,0 --loop " + bad_path);
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("bad_loop.json"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("fit.delay.s"), std::string::npos) << b.err;
}

}  // namespace
