#include "vergence/evidence/plan_evidence.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "vergence/io/rig_json.h"
#include "vergence/util/statistics.h"

namespace vergence::evidence {
namespace {

// Every seed an evidence run on the set can draw: each experiment, use and index.
std::set<uint64_t> AllSeeds(const EvidenceSeeds& set) {
  std::set<uint64_t> seeds;
  for (int x = 0; x < set.count; ++x) {
    for (int use = 0; use < kSeedUses; ++use) {
      for (int index = 0; index < kSeedIndices; ++index) {
        seeds.insert(
            EvidenceSeed(set.first + static_cast<uint64_t>(x), static_cast<SeedUse>(use), index));
      }
    }
  }
  return seeds;
}

TEST(EvidenceSeeds, TuningAndHeldOutSetsAreDisjoint) {
  const EvidenceSeeds tuning = SeedsOf(EvidenceSeedSet::kTuning);
  const EvidenceSeeds held_out = SeedsOf(EvidenceSeedSet::kHeldOut);
  EXPECT_EQ(tuning.first, 3000u);  // the seeds the planner was developed on
  const std::set<uint64_t> a = AllSeeds(tuning), b = AllSeeds(held_out);
  // One-to-one within each set: as many seeds as (experiment, use, index) triples.
  const size_t per_set = static_cast<size_t>(kSeedUses) * kSeedIndices;
  EXPECT_EQ(a.size(), per_set * tuning.count);
  EXPECT_EQ(b.size(), per_set * held_out.count);
  for (uint64_t s : a) ASSERT_EQ(b.count(s), 0u) << "seed " << s << " is in both sets";
}

TEST(EvidenceSeeds, EvidenceDefaultsToTheTuningSet) {
  EXPECT_EQ(PlanEvidenceOptions{}.seed_set, EvidenceSeedSet::kTuning);
}

TEST(BoxCornersAndCentre, EightCornersThenTheCentreRepeatedInTheDocumentedOrder) {
  const Eigen::Vector3d lo(-1, -2, -3), hi(4, 5, 6);
  // x follows bit 0 of the corner's number, y bit 1, z bit 2; then the centre.
  const std::vector<Eigen::Vector3d> expected = {{-1, -2, -3}, {4, -2, -3}, {-1, 5, -3},
                                                 {4, 5, -3},   {-1, -2, 6}, {4, -2, 6},
                                                 {-1, 5, 6},   {4, 5, 6},   {1.5, 1.5, 1.5}};
  const std::vector<planning::PlanPose> poses = BoxCornersAndCentre(lo, hi, 21);
  ASSERT_EQ(poses.size(), 21u);
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].position, expected[i % 9]) << "pose " << i;
    EXPECT_TRUE(poses[i].orientation.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs()));
  }
  EXPECT_TRUE(BoxCornersAndCentre(lo, hi, 0).empty());
}

// A small run of the evidence: its ratios are the ratios of its per-experiment means, each inside
// its interval, and the two seed sets give different experiments.
TEST(MeasurePlanEvidence, RatiosAreOfThePerExperimentMeansWithTheirIntervals) {
  const geometry::Rig truth =
      io::ReadVergenceRig(std::string(VERGENCE_SOURCE_DIR) + "/data/rigs/paper.json").rig;
  PlanEvidenceOptions o;
  o.seed_set = EvidenceSeedSet::kHeldOut;
  o.seeds = 4;
  o.reach_seeds = 1;
  o.candidates = 200;
  o.plan_for_target = false;
  o.bootstrap.resamples = 500;
  const PlanEvidence held_out = MeasurePlanEvidence(truth, o);
  ASSERT_EQ(held_out.uniform.experiment_mm.size(), 4u);
  ASSERT_EQ(held_out.corners.experiment_mm.size(), 4u);
  for (const PlanCriterion c : {PlanCriterion::kDOptimal, PlanCriterion::kAOptimal}) {
    const CriterionEvidence& ce = held_out.Of(c);
    ASSERT_EQ(ce.planned_experiment_mm.size(), 4u);
    ASSERT_EQ(ce.uniform_over_planned.experiments, 4 - ce.planned_failed);
    ASSERT_EQ(ce.planned_failed, 0);
    ASSERT_EQ(held_out.uniform.failed, 0);
    const double ratio =
        util::Mean(held_out.uniform.experiment_mm) / util::Mean(ce.planned_experiment_mm);
    EXPECT_NEAR(ce.uniform_over_planned.value, ratio, 1e-12);
    EXPECT_LE(ce.uniform_over_planned.ci.lo, ce.uniform_over_planned.value);
    EXPECT_GE(ce.uniform_over_planned.ci.hi, ce.uniform_over_planned.value);
    EXPECT_LE(ce.corners_over_planned.ci.lo, ce.corners_over_planned.ci.hi);
    // The mean over experiments of the per-camera means is the mean over every camera.
    EXPECT_NEAR(util::Mean(ce.planned_experiment_mm), ce.planned_mean_mm, 1e-12);
    // One reach experiment: its interval is the single value.
    ASSERT_EQ(ce.reach_experiment_poses.size(), 1u);
  }
  const CriterionEvidence& mv = held_out.Of(PlanCriterion::kMvOptimal);
  ASSERT_EQ(mv.reach_experiment_poses.size(), 1u);
  if (mv.reach_experiment_poses[0] > 0) {
    EXPECT_EQ(mv.reach_ci.lo, mv.reach_experiment_poses[0]);
    EXPECT_EQ(mv.reach_ci.hi, mv.reach_experiment_poses[0]);
  }
  o.seed_set = EvidenceSeedSet::kTuning;
  o.reach_seeds = 0;
  const PlanEvidence tuning = MeasurePlanEvidence(truth, o);
  for (size_t s = 0; s < 4; ++s) {
    EXPECT_NE(tuning.uniform.experiment_mm[s], held_out.uniform.experiment_mm[s]) << s;
  }
}

TEST(MeasurePlanEvidence, RefusesMoreSeedsThanTheSetHolds) {
  PlanEvidenceOptions o;
  o.seeds = SeedsOf(o.seed_set).count + 1;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.reach_seeds = o.seeds + 1;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace vergence::evidence
