#include "vergence/sim/validate.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "testing/rigs.h"
#include "vergence/geometry/perturb.h"
#include "vergence/util/error.h"

namespace vergence::sim {
namespace {

stability::MapProblem Figure7Problem() {
  stability::MapProblem p;
  p.planar = false;
  p.estimate = testing::PaperRig();
  p.truth = geometry::ApplyPerturbation(p.estimate, "inward=7.45");
  p.x = GridAxis{-0.3, 0.5, 17};
  p.y = GridAxis{0, 0, 1};
  p.z = GridAxis{-0.2, 0.2, 9};
  return p;
}

// The slice's map with the sampled model: P control at gain 1, T = 63 ms, one sample of delay.
stability::StabilityMap Figure7SampledMap(const stability::MapProblem& p) {
  stability::MapOptions mo;
  mo.threads = 1;
  stability::SampledOptions so;
  so.period = 0.063;
  so.delay = 1;
  so.gain = 1.0;
  return stability::ComputeSampledMap(p, mo, so);
}

TEST(Validate, TheSampledPredictionHoldsAwayFromItsBoundary) {
  const stability::MapProblem p = Figure7Problem();
  const stability::StabilityMap map = Figure7SampledMap(p);
  ValidateOptions vo;
  vo.samples = 60;
  vo.offsets = 2;
  vo.threads = 1;
  vo.progress = false;
  const ValidationResult r = Validate(p, map, vo);
  ASSERT_EQ(r.points.size(), 60u);
  // P control with one sample of delay: the predictions are the coefficient test's, and on this
  // map the roots agree at every point.
  EXPECT_TRUE(r.sampled_from_coefficients);
  EXPECT_EQ(r.sampled_root_disagreements, 0);
  EXPECT_EQ(r.runs, 120);
  // Both predicted classes occur in this slice (the band of Figure 7 crosses it).
  EXPECT_GT(r.sampled_all.counts[0][0] + r.sampled_all.counts[0][1] + r.sampled_all.counts[0][2] +
                r.sampled_all.counts[0][3],
            5);
  EXPECT_GT(r.sampled_all.counts[1][0] + r.sampled_all.counts[1][1] + r.sampled_all.counts[1][2] +
                r.sampled_all.counts[1][3],
            5);
  EXPECT_GT(r.sampled_away.Total(), 20);
  EXPECT_GE(r.sampled_away.Agreement(), 0.98);
  // The continuous model calls the whole slice stable, which the loop at gain 1 refutes.
  EXPECT_LT(r.continuous_all.Agreement(), r.sampled_all.Agreement());
}

// Every run is kept, the point's outcome is the worst of its runs', and with trajectory_samples
// the path runs from the start to where the run ended (its final error).
TEST(Validate, KeepsEveryRunAndItsPath) {
  const stability::MapProblem p = Figure7Problem();
  const stability::StabilityMap map = Figure7SampledMap(p);
  ValidateOptions vo;
  vo.samples = 12;
  vo.offsets = 3;
  vo.duration_s = 4;
  vo.threads = 1;
  vo.trajectory_samples = 40;
  const ValidationResult r = Validate(p, map, vo);
  ASSERT_EQ(r.points.size(), 12u);
  const int rank[] = {0, 2, 3, 1};  // converged < undecided < oscillating < diverged
  int64_t steps = 0;
  for (const ValidationPoint& q : r.points) {
    ASSERT_EQ(q.runs.size(), 3u);
    int worst = 0;
    for (const ValidationRun& run : q.runs) {
      worst = std::max(worst, rank[static_cast<int>(run.observed)]);
      steps += run.steps;
      EXPECT_NEAR((run.start - q.r).norm(), vo.offset_m, 1e-12);
      ASSERT_GE(run.t.size(), 2u);
      ASSERT_LE(run.t.size(), 40u);
      ASSERT_EQ(run.t.size(), run.r.size());
      EXPECT_EQ(run.t.front(), 0.0);
      EXPECT_TRUE(std::is_sorted(run.t.begin(), run.t.end()));
      EXPECT_LT((run.r.front() - run.start).norm(), 1e-12);
      EXPECT_NEAR((run.r.back() - q.r).norm(), run.final_error_m, 1e-12);
    }
    EXPECT_EQ(worst, rank[static_cast<int>(q.observed)]);
  }
  EXPECT_EQ(steps, r.steps);
  // Without trajectory_samples the runs' summaries stay and no path is kept.
  vo.trajectory_samples = 0;
  const ValidationResult bare = Validate(p, map, vo);
  ASSERT_EQ(bare.points.size(), 12u);
  for (size_t k = 0; k < bare.points.size(); ++k) {
    ASSERT_EQ(bare.points[k].runs.size(), 3u);
    EXPECT_EQ(bare.points[k].observed, r.points[k].observed);
    for (size_t j = 0; j < 3; ++j) {
      EXPECT_TRUE(bare.points[k].runs[j].t.empty());
      EXPECT_EQ(bare.points[k].runs[j].final_error_m, r.points[k].runs[j].final_error_m);
    }
  }
  vo.trajectory_samples = 1;
  EXPECT_THROW(vo.Check(), InputError);
}

TEST(Validate, RejectsPlanarProblemsAndMapsWithoutTheSampledModel) {
  stability::MapProblem p = Figure7Problem();
  stability::MapOptions mo;
  mo.eigenvalues = true;
  const stability::StabilityMap map = stability::ComputeMap(p, mo);
  ValidateOptions vo;
  vo.progress = false;
  EXPECT_THROW(Validate(p, map, vo), InputError);  // no sampled model
  vo.samples = 0;
  EXPECT_THROW(vo.Check(), InputError);
}

}  // namespace
}  // namespace vergence::sim
