#include "vergence/sim/validate.h"

#include <gtest/gtest.h>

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

TEST(Validate, TheSampledPredictionHoldsAwayFromItsBoundary) {
  const stability::MapProblem p = Figure7Problem();
  stability::MapOptions mo;
  mo.threads = 1;
  stability::SampledOptions so;
  so.period = 0.063;
  so.delay = 1;
  so.gain = 1.0;
  const stability::StabilityMap map = stability::ComputeSampledMap(p, mo, so);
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
