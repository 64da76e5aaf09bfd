// The loop's stability as the planner's task (calibration/task.h): the linearised closed-loop
// matrix against the stability module at a perturbed rig (the gradient), the stability boundary
// against the sampled loop's closed form, the χ distribution function, the linearised P(stable)
// against the full Monte Carlo, and task- and MV-optimal plans on their own objectives.
#include "vergence/planning/task.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "testing/rigs.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/stereo.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/util/error.h"

namespace vergence::planning {
namespace {

using namespace calibration;

constexpr double kGain = 15.8;  // the sampled loop's limit at exact calibration is 1/T = 15.87
constexpr double kPeriod = 0.063;

StabilityTask Task(const geometry::Rig& nominal, int samples, bool sampled = true) {
  StabilityTask t = StabilityTask::OfBox(nominal, Eigen::Vector3d::Constant(-0.1),
                                         Eigen::Vector3d::Constant(0.1), samples);
  if (sampled) {
    stability::SampledOptions so;
    so.gain = kGain;
    so.period = kPeriod;
    so.delay = 1;
    t.sampled = so;
  }
  t.probability.threads = 1;
  return t;
}

std::vector<std::string> Names(const geometry::Rig& rig) {
  std::vector<std::string> names, units;
  PlanParameters(rig, false, &names, &units);
  return names;
}

PlanOptions Options(int poses) {
  PlanOptions o;
  o.poses = poses;
  o.noise_px = 0.3;
  o.lost_fraction = 0.1;
  o.threads = 1;
  return o;
}

std::vector<PlanPose> Candidates(int count) {
  CandidateOptions c;
  c.count = count;
  c.seed = 3;
  return SampleCandidates(c);
}

// The gradient: M at a rig moved by a small δ against I + E(δ), E from the task's Jacobians,
// at every region point (second-order agreement), and a wrong-signed δ far off.
TEST(StabilityTask, LinearisedClosedLoopMatchesTheStabilityModule) {
  const geometry::Rig nominal = testing::PaperRig();
  const StabilityTask task = Task(nominal, 3);
  const std::vector<std::string> names = Names(nominal);
  const LinearStabilityTask linear(task, names, 24);
  ASSERT_EQ(linear.Points(), 27);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd delta(linear.Parameters());
  for (int j = 0; j < delta.size(); ++j) delta(j) = 5e-4 * normal(rng);  // 0.5 mm, 0.03°
  const geometry::Rig truth =
      stability::ApplyCovarianceDelta(nominal, {names, Eigen::MatrixXd()}, delta);
  const std::vector<Eigen::Vector3d> points = task.Points();
  for (int i = 0; i < linear.Points(); ++i) {
    ASSERT_TRUE(linear.Valid(i)) << i;
    stability::ClosedLoop cl;
    ASSERT_TRUE(stability::ComputeClosedLoop(geometry::MakeViews(truth, nominal),
                                             geometry::MakeViews(nominal),
                                             control::Reduction::kDrop4, points[i], &cl));
    const Eigen::Matrix3d actual = cl.M() - Eigen::Matrix3d::Identity();
    const Eigen::VectorXd e = linear.Jacobian(i) * delta;
    const Eigen::Map<const Eigen::Matrix3d> predicted(e.data());
    EXPECT_LT((actual - predicted).norm(), 0.02 * actual.norm()) << "point " << i;
    EXPECT_GT(actual.norm(), 1e-4) << "point " << i;  // the check is not vacuous
  }
}

// The boundary: P control one sample late is stable for real λ < 1/(T k); the continuous loop
// for Re λ > 0.
TEST(StabilityTask, ExitRadiusMatchesTheLoopsLimits) {
  const geometry::Rig nominal = testing::PaperRig();
  const LinearStabilityTask sampled(Task(nominal, 1), Names(nominal), 24);
  const double limit = 1.0 / (kPeriod * kGain) - 1.0;
  EXPECT_NEAR(sampled.ExitRadius(1.0), limit, 1e-9);
  EXPECT_NEAR(sampled.ExitRadius(2e-3), limit / 2e-3, 1e-6);
  EXPECT_TRUE(std::isinf(sampled.ExitRadius(0.0)));
  const LinearStabilityTask continuous(Task(nominal, 1, false), Names(nominal), 24);
  EXPECT_NEAR(continuous.ExitRadius(-1.0), 1.0, 1e-9);
  EXPECT_TRUE(std::isinf(continuous.ExitRadius(1.0)));
  EXPECT_NEAR(continuous.ExitRadius(std::polar(0.5, 0.75 * std::numbers::pi)),
              1.0 / (0.5 * std::cos(0.25 * std::numbers::pi)), 1e-3);
}

// F_χn of the task (Boost.Math's regularised gamma function, tabulated) against the closed form
// for even n: P(n/2, y) = 1 − e^{−y} Σ_{k<n/2} y^k / k!, y = r²/2.
TEST(StabilityTask, ChiDistributionMatchesClosedForm) {
  const geometry::Rig nominal = testing::PaperRig();
  const std::vector<std::string> names = Names(nominal);
  ASSERT_EQ(names.size() % 2, 0u);
  const LinearStabilityTask linear(Task(nominal, 1), names, 24);
  const int half = static_cast<int>(names.size()) / 2;
  for (double r : {0.0, 0.5, 1.0, 2.5, 3.3, 4.0, 5.5, 7.0}) {
    const double y = 0.5 * r * r;
    double term = 1, sum = 1;
    for (int k = 1; k < half; ++k) sum += term *= y / k;
    EXPECT_NEAR(linear.ChiCdf(r), 1 - std::exp(-y) * sum, 1e-5) << r;
  }
}

// The linearised P(stable) against the full Monte Carlo of the stability module (true rigs drawn
// from the plan's predicted covariance), per point and in the mean.
TEST(StabilityTask, LinearisedProbabilityAgreesWithMonteCarlo) {
  const geometry::Rig nominal = testing::PaperRig();
  StabilityTask task = Task(nominal, 3);
  task.probability.samples = 3000;
  const CalibrationPlan plan = PlanCalibration(nominal, Candidates(500), Options(12));
  const LinearStabilityTask linear(task, plan.prediction.parameter_names, 480);
  const double mc = task.MeanPStable(plan.prediction);
  const double lin = linear.MeanPStable(plan.prediction.covariance);
  EXPECT_GT(mc, 0.5);
  EXPECT_LT(mc, 0.99);  // not trivial
  EXPECT_NEAR(lin, mc, 0.02);
  const stability::ProbabilityMap pm = stability::StabilityProbability(
      task.problem, {plan.prediction.parameter_names, plan.prediction.covariance}, task.probability,
      &*task.sampled);
  const std::vector<double> per_point = linear.PointPStable(plan.prediction.covariance);
  for (size_t i = 0; i < per_point.size(); ++i) {
    EXPECT_NEAR(per_point[i], pm.p_disc_stable[i], 0.06) << "point " << i;
  }
  // More error, less stability: the covariance doubled.
  EXPECT_LT(linear.MeanPStable(4.0 * plan.prediction.covariance), lin - 0.05);
}

// Task-optimal starts from the better of the D- and A-optimal plans and only accepts exchanges
// that raise its value, so on its own objective it is at least theirs; MV-optimal's largest
// centre σ against D's, A's and random subsets'.
TEST(StabilityTask, TaskAndMvOptimalWinOnTheirOwnObjectives) {
  const geometry::Rig nominal = testing::PaperRig();
  const StabilityTask task = Task(nominal, 3);
  const std::vector<PlanPose> candidates = Candidates(400);
  PlanOptions o = Options(12);
  const CalibrationPlan d = PlanCalibration(nominal, candidates, o);
  o.criterion = PlanCriterion::kAOptimal;
  const CalibrationPlan a = PlanCalibration(nominal, candidates, o);
  o.criterion = PlanCriterion::kMvOptimal;
  const CalibrationPlan mv = PlanCalibration(nominal, candidates, o);
  const LinearStabilityTask linear(task, d.prediction.parameter_names, 96);
  o.criterion = PlanCriterion::kTaskOptimal;
  o.task = linear.ToPlanTask(16);
  const CalibrationPlan t = PlanCalibration(nominal, candidates, o);
  EXPECT_GE(t.criterion_value, linear.MeanPStable(d.prediction.covariance) - 1e-12);
  EXPECT_GE(t.criterion_value, linear.MeanPStable(a.prediction.covariance) - 1e-12);
  EXPECT_NEAR(t.criterion_value, linear.MeanPStable(t.prediction.covariance), 1e-12);
  EXPECT_GT(t.criterion_value, std::max(linear.MeanPStable(d.prediction.covariance),
                                        linear.MeanPStable(a.prediction.covariance)));  // it moved
  // MV is a local optimum of the power mean (greedy and exchange), not a certified minimax: at
  // most D's, within 1 % of A's here, and below every one of 50 random subsets.
  EXPECT_LE(mv.prediction.max_centre_std_m, d.prediction.max_centre_std_m);
  EXPECT_LE(mv.prediction.max_centre_std_m, 1.01 * a.prediction.max_centre_std_m);
  std::mt19937_64 rng(11);
  for (int k = 0; k < 50; ++k) {
    std::vector<PlanPose> subset = candidates;
    std::shuffle(subset.begin(), subset.end(), rng);
    subset.resize(12);
    const PlanPrediction p = PredictPlan(nominal, subset, o);
    if (p.determined) {
      EXPECT_LT(mv.prediction.max_centre_std_m, p.max_centre_std_m) << k;
    }
  }
  EXPECT_DOUBLE_EQ(mv.criterion_value, 1e3 * mv.prediction.max_centre_std_m);
}

TEST(StabilityTask, TaskOptimalNeedsATask) {
  PlanOptions o = Options(12);
  o.criterion = PlanCriterion::kTaskOptimal;
  EXPECT_THROW(PlanCalibration(testing::PaperRig(), Candidates(50), o), vergence::InputError);
  EXPECT_EQ(ParsePlanCriterion("task-optimal"), PlanCriterion::kTaskOptimal);
  EXPECT_EQ(ToString(PlanCriterion::kMvOptimal), "mv-optimal");
}

}  // namespace
}  // namespace vergence::planning
