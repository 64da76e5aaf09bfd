// End-to-end tests of `vergence plan-calibration`: a plan that simulate-log reads back and
// calibrate calibrates, the JSON summary, candidates from the real recording, and bad input
// (exit 2, the option named, no partial output).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_fixture.h"

namespace {

using vergence::testing::Result;
using vergence::testing::Slurp;

class PlanCli : public vergence::testing::CliTest {};

int DataRows(const std::string& csv) {
  std::istringstream in(csv);
  int rows = -1;  // the header
  for (std::string line; std::getline(in, line);) rows += !line.empty() && line[0] != '#';
  return rows;
}

TEST_F(PlanCli, PlansPosesThatSimulateLogAndCalibrateUse) {
  const Result r =
      Run("plan-calibration --estimate " + Rig() +
          " --box x=-0.12:0.12,y=-0.12:0.12,z=-0.12:0.12 --poses 12 --noise-px 0.3 "
          "--candidates-count 800 --image-margin 20 -o " +
          Out("plan.csv") + " --json " + Out("plan.json") + " --png " + Out("plan.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("plan: 12 poses from 827 candidates"), std::string::npos) << r.out;
  EXPECT_EQ(Slurp(Out("plan.png")).substr(1, 3), "PNG");
  EXPECT_NE(r.out.find("path: "), std::string::npos);
  EXPECT_NE(r.out.find("left "), std::string::npos);
  const std::string csv = Slurp(Out("plan.csv"));
  EXPECT_NE(csv.find("\nx,y,z\n"), std::string::npos);
  EXPECT_EQ(DataRows(csv), 12);
  const nlohmann::json j = nlohmann::json::parse(Slurp(Out("plan.json")));
  EXPECT_EQ(j["format"], "vergence.calibration-plan/1");
  EXPECT_EQ(j["poses"], 12);
  EXPECT_EQ(j["plan"].size(), 12u);
  EXPECT_EQ(j["parameters"].size(), 12u);
  EXPECT_GT(j["path_length_m"].get<double>(), 0.0);
  EXPECT_LE(j["path_length_m"].get<double>(), j["path_length_nearest_neighbour_m"].get<double>());
  // simulate-log at exactly those poses, then calibrate.
  const Result s = Run("simulate-log --true " + Rig() + " --plan " + Out("plan.csv") +
                       " --seed 4 -o " + Out("log.csv"));
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_NE(s.out.find("12 samples, 2 cameras, 24 observations"), std::string::npos) << s.out;
  const Result c = Run("calibrate --log " + Out("log.csv") + " --init " +
                       Src("data/calibration/paper_nominal.json") + " -o " + Out("rig.json") +
                       " --holdout none --bootstrap 0");
  ASSERT_EQ(c.code, 0) << c.err;
}

TEST_F(PlanCli, PlansOrientationsAndATargetAndChoosesAmongRecordedPoses) {
  const Result r = Run("plan-calibration --estimate " + Rig() +
                       " --box x=-0.1:0.1,y=-0.1:0.1,z=-0.1:0.1 --orientations --max-tilt 40 "
                       "--tool-offset 0,0,0.1 --target-std 0.5mm --candidates-count 500 -o " +
                       Out("plan.csv") + " --json " + Out("plan.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Slurp(Out("plan.csv")).find("\nx,y,z,qw,qx,qy,qz\n"), std::string::npos);
  EXPECT_NE(r.out.find("tool point (mm)"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(Out("plan.json")));
  EXPECT_TRUE(j["target"]["met"].get<bool>());
  EXPECT_LE(j["max_centre_std_mm"].get<double>() * j["target"]["inflation"].get<double>(), 0.5);
  EXPECT_EQ(j["parameters"].size(), 15u);
  // The real recording: calibrate it, then choose 8 of its 20 poses.
  const std::string real =
      " --log " + Src("data/real/motions.csv") + " --init " + Src("data/real/intrinsics.json");
  ASSERT_EQ(
      Run("calibrate" + real + " -o " + Out("real.json") + " --holdout none --bootstrap 0").code,
      0);
  const Result k =
      Run("plan-calibration --estimate " + Out("real.json") + " --candidates " +
          Src("data/real/motions.csv") + " --poses 8 --min-cameras 2 -o " + Out("real_plan.csv"));
  ASSERT_EQ(k.code, 0) << k.err;
  EXPECT_NE(k.out.find("plan: 8 poses from 20 candidates"), std::string::npos) << k.out;
  EXPECT_EQ(DataRows(Slurp(Out("real_plan.csv"))), 8);
}

// The task: the loop's expected P(stable) over a region from the predicted covariance. At gain
// 15.8 (the sampled loop's limit at exact calibration is 1 / (T k) = 1: k < 15.87 with T = 0.063
// s, one sample late) calibration error matters, so fewer poses give a lower P(stable).
TEST_F(PlanCli, TaskTargetOnTheProbabilityOfStability) {
  const std::string base = "plan-calibration --estimate " +
                           Src("data/calibration/paper_nominal.json") +
                           " --box x=-0.12:0.12,y=-0.12:0.12,z=-0.12:0.12 --candidates-count 1000 "
                           "--region x=-0.1:0.1,y=-0.1:0.1,z=-0.1:0.1 --region-samples 3 "
                           "--model sampled --gain 15.8 ";
  const auto p_stable = [&](const std::string& json) {
    return nlohmann::json::parse(Slurp(json))["task"]["mean_p_stable"].get<double>();
  };
  ASSERT_EQ(Run(base + "--poses 6 -o " + Out("a.csv") + " --json " + Out("a.json")).code, 0);
  ASSERT_EQ(Run(base + "--poses 40 -o " + Out("b.csv") + " --json " + Out("b.json")).code, 0);
  EXPECT_LT(p_stable(Out("a.json")), p_stable(Out("b.json")));
  const Result t =
      Run(base + "--target-p-stable 0.95 -o " + Out("t.csv") + " --json " + Out("t.json"));
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("target 0.950000 met"), std::string::npos) << t.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(Out("t.json")));
  EXPECT_GE(j["task"]["mean_p_stable"].get<double>(), 0.95);
  EXPECT_TRUE(j["target"]["met"].get<bool>());
  EXPECT_TRUE(j["target"]["std_mm"].is_null());
  EXPECT_LT(j["poses"].get<int>(), 40);
}

// Task-optimal: the linearised P(stable) as the criterion, starting from the D-optimal plan, so
// at least D's on it; its JSON carries both the linearised value and the Monte Carlo.
TEST_F(PlanCli, TaskOptimalCriterion) {
  const std::string base = "plan-calibration --estimate " +
                           Src("data/calibration/paper_nominal.json") +
                           " --box x=-0.12:0.12,y=-0.12:0.12,z=-0.12:0.12 --candidates-count 300 "
                           "--region x=-0.1:0.1,y=-0.1:0.1,z=-0.1:0.1 --region-samples 3 "
                           "--model sampled --gain 15.8 --poses 12 --task-directions 96 ";
  const Result t =
      Run(base + "--criterion task-optimal -o " + Out("t.csv") + " --json " + Out("t.json"));
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("task-optimal"), std::string::npos) << t.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(Out("t.json")));
  EXPECT_EQ(j["criterion"], "task-optimal");
  EXPECT_FALSE(j["refine"]["enabled"].get<bool>());  // its plan stays discrete
  const double linear = j["task"]["linearised_mean_p_stable"].get<double>();
  EXPECT_GT(linear, 0.5);
  EXPECT_LE(linear, 1.0);
  EXPECT_NEAR(linear, j["task"]["mean_p_stable"].get<double>(), 0.1);
  EXPECT_EQ(DataRows(Slurp(Out("t.csv"))), 12);
}

// --box refines the planned poses within the box by default (the plan's comments and JSON say
// so); --no-refine keeps the exchange's candidates, the plan the refinement starts from.
TEST_F(PlanCli, RefinesWithinTheBoxUnlessNoRefine) {
  const std::string base = "plan-calibration --estimate " +
                           Src("data/calibration/paper_nominal.json") +
                           " --box x=-0.12:0.12,y=-0.12:0.12,z=-0.12:0.12 --candidates-count 300 "
                           "--no-lattice --poses 12 --image-margin 20 ";
  const Result r = Run(base + "-o " + Out("r.csv") + " --json " + Out("r.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("refined within the box: "), std::string::npos) << r.out;
  const Result d = Run(base + "--no-refine -o " + Out("d.csv") + " --json " + Out("d.json"));
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(d.out.find("refined within the box"), std::string::npos) << d.out;
  const std::string refined_csv = Slurp(Out("r.csv"));
  EXPECT_NE(refined_csv.find("# refined within the box: "), std::string::npos) << refined_csv;
  EXPECT_NE(refined_csv.find("coincide with another within 1 mm"), std::string::npos);
  EXPECT_EQ(Slurp(Out("d.csv")).find("refined"), std::string::npos);
  const nlohmann::json rj = nlohmann::json::parse(Slurp(Out("r.json")));
  const nlohmann::json dj = nlohmann::json::parse(Slurp(Out("d.json")));
  EXPECT_TRUE(rj["refine"]["enabled"].get<bool>());
  EXPECT_FALSE(dj["refine"]["enabled"].get<bool>());
  EXPECT_GT(rj["refine"]["moved_poses"].get<int>(), 0);
  EXPECT_EQ(dj["refine"]["moved_poses"].get<int>(), 0);
  EXPECT_GT(rj["coincident_poses"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(rj["refine"]["criterion_value_unrefined"].get<double>(),
                   dj["log_det_information"].get<double>());
  EXPECT_GT(rj["log_det_information"].get<double>(), dj["log_det_information"].get<double>());
  for (const nlohmann::json& p : rj["plan"]) {
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(p["position"][k].get<double>()), 0.12);
  }
}

TEST_F(PlanCli, BadInputExitsTwoNamingTheProblem) {
  const std::string base = "plan-calibration --estimate " + Rig() + " -o " + Out("p.csv");
  const std::string box = " --box x=-0.1:0.1,y=-0.1:0.1,z=-0.1:0.1 --candidates-count 200";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {" --box x=-0.1:0.1,y=0:0,z=-0.1:0.1", "box: empty along y"},
      {box + " --poses 3", "below the 6 poses calibrate needs"},
      {box + " --criterion e-optimal",
       "--criterion: expected d-optimal, a-optimal, task-optimal or mv-optimal"},
      {box + " --criterion task-optimal", "--criterion task-optimal needs --region"},
      {box + " --criterion task-optimal --region x=-0.1:0.1,y=-0.1:0.1,z=-0.1:0.1 "
             "--task-directions 1",
       "--task-directions: must be in 2..100000"},
      {" --candidates " + Out("missing.csv"), "missing.csv"},
      {"", "give exactly one of --box"},
      {box + " --target-std fast", "--target-std"},
      {box + " --glitch-rate 1", "glitch-rate"},
      {box + " --target-rot 0", "--target-rot: expected a positive angle"},
      {box + " --target-p-stable 0.99", "--target-p-stable needs --region"},
      {" --box x=0.5:0.6,y=0.5:0.6,z=-0.1:0.1 --candidates-count 50", "usable candidate poses"},
  };
  for (const Case& c : cases) {
    const Result r = Run(base + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_EQ(CountFiles(), 0);  // no partial output
}

}  // namespace
