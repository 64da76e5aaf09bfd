// A plan from plain options (planning/request.h): the candidates from a box (refined within it)
// or from a log (not refined), the same plan as PlanCalibration of those candidates, the bad
// request, and the random subsets' mean σ of the plan figure.
#include "vergence/planning/request.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/input_error.h"
#include "testing/rigs.h"

namespace vergence::planning {
namespace {

using testing::ExpectInputError;
using testing::PaperRig;

constexpr double kSameTol = 1e-12;  // the same computation, relative

PlanRequest Request(int poses) {
  PlanRequest r;
  r.options.poses = poses;
  r.options.noise_px = 0.3;
  r.options.threads = 1;
  r.box.count = 300;
  r.box.seed = 5;
  return r;
}

TEST(PlanFromRequest, BoxCandidatesAreSampledAndTheirPlanRefinedWithinTheBox) {
  const geometry::Rig rig = PaperRig();
  const PlanRequest r = Request(8);
  const PlannedCalibration pc = PlanFromRequest(rig, r);
  const std::vector<PlanPose> candidates = SampleCandidates(r.box);
  ASSERT_EQ(pc.candidates.size(), candidates.size());
  EXPECT_TRUE(pc.options.refine);
  EXPECT_EQ(pc.options.refine_region.count, r.box.count);
  PlanOptions o = r.options;
  o.refine = true;
  o.refine_region = r.box;
  const CalibrationPlan direct = PlanCalibration(rig, candidates, o);
  EXPECT_EQ(pc.plan.chosen, direct.chosen);
  EXPECT_NEAR(pc.plan.criterion_value, direct.criterion_value,
              kSameTol * std::abs(direct.criterion_value));
  EXPECT_TRUE(std::isnan(pc.mean_p_stable)) << "no task, no P(stable)";

  PlanRequest unrefined = r;
  unrefined.refine = false;
  const PlannedCalibration pu = PlanFromRequest(rig, unrefined);
  EXPECT_FALSE(pu.options.refine);
  EXPECT_FALSE(pu.plan.refined);
}

TEST(PlanFromRequest, LogCandidatesAreTheLogsPosesUnrefined) {
  const geometry::Rig rig = PaperRig();
  PlanRequest r = Request(8);
  const io::MotionLog log = PlanMotionLog(SampleCandidates(r.box), false);
  r.candidate_log = &log;
  const PlannedCalibration pc = PlanFromRequest(rig, r);
  ASSERT_EQ(pc.candidates.size(), log.samples.size());
  for (size_t k = 0; k < log.samples.size(); ++k) {
    EXPECT_EQ(pc.candidates[k].position, log.samples[k].position) << k;
  }
  EXPECT_FALSE(pc.options.refine);
  EXPECT_FALSE(pc.options.orientations);
  EXPECT_EQ(pc.plan.poses.size(), 8u);
}

TEST(PlanFromRequest, TaskOptimalWithoutATaskIsAnInputErrorNamingTheTask) {
  PlanRequest r = Request(8);
  r.options.criterion = PlanCriterion::kTaskOptimal;
  ExpectInputError([&] { PlanFromRequest(PaperRig(), r); }, "the task-optimal criterion needs");
}

TEST(RandomSubsetSigma, SubsetsOfEveryCandidateHaveItsSigma) {
  // Every n-subset of n candidates is the set itself: the mean is its own predicted σ.
  const geometry::Rig rig = PaperRig();
  const PlanRequest r = Request(8);
  CandidateOptions box = r.box;
  box.count = 30;
  const std::vector<PlanPose> candidates = SampleCandidates(box);
  const PlanPrediction all = PredictPlan(rig, candidates, r.options);
  ASSERT_TRUE(all.determined);
  const size_t n = all.parameter_names.size();
  int used = -1;
  const std::vector<double> sigma = RandomSubsetSigma(
      rig, candidates, static_cast<int>(candidates.size()), r.options, n, 7, 5, &used);
  EXPECT_EQ(used, 5);
  ASSERT_EQ(sigma.size(), n);
  for (size_t j = 0; j < n; ++j) {
    EXPECT_NEAR(sigma[j], all.Sigma(static_cast<int>(j)), 1e-9 * all.Sigma(static_cast<int>(j)))
        << all.parameter_names[j];
  }
  // More poses than candidates: no subset, every σ NaN.
  const std::vector<double> none = RandomSubsetSigma(
      rig, candidates, static_cast<int>(candidates.size()) + 1, r.options, n, 7, 5, &used);
  EXPECT_EQ(used, 0);
  for (double v : none) EXPECT_TRUE(std::isnan(v));
}

}  // namespace
}  // namespace vergence::planning
