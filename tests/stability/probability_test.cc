#include "vergence/stability/probability.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vergence/geometry/camera.h"
#include "vergence/geometry/perturb.h"
#include "vergence/util/units.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = util::kDegToRad;

// The planar problem as a rig: cameras at x = -1 and +1, axes along +z.
MapProblem PlanarAsRig(const GridAxis& x, const GridAxis& z) {
  MapProblem p;
  p.planar = false;
  for (int i = 0; i < 2; ++i) {
    geometry::Camera c;
    c.name = i == 0 ? "left" : "right";
    c.c = Eigen::Vector3d(i == 0 ? -1 : 1, 0, 0);
    c.has_extrinsics = true;
    p.estimate.cameras.push_back(c);
  }
  p.truth = p.estimate;
  p.x = x;
  p.y = {0, 0, 1};
  p.z = z;
  return p;
}

// Inward rotation α of both cameras: ry = -α for camera 1, +α for camera 2
// (R = Exp([0, ry, 0]) R_est, and a yaw a is R = RotY(-a) R). Perfectly
// anti-correlated ry's make α ~ N(0, σ²).
RigCovariance InwardCovariance(double sigma_rad) {
  RigCovariance c;
  c.parameters = {"left.ry", "right.ry", "left.cx"};
  c.matrix = Eigen::MatrixXd::Zero(3, 3);
  c.matrix(0, 0) = c.matrix(1, 1) = sigma_rad * sigma_rad;
  c.matrix(0, 1) = c.matrix(1, 0) = -sigma_rad * sigma_rad;
  return c;
}

TEST(Probability, DeltaMatchesInwardPerturbation) {
  const MapProblem p = PlanarAsRig({0, 0, 1}, {6, 6, 1});
  Eigen::VectorXd d(3);
  d << -5 * kDeg, 5 * kDeg, 0.0;
  const geometry::Rig a = ApplyCovarianceDelta(p.estimate, InwardCovariance(1), d);
  const geometry::Rig b = geometry::ApplyPerturbation(p.estimate, "inward=5");
  for (int i = 0; i < 2; ++i) EXPECT_LT((a.cameras[i].R - b.cameras[i].R).norm(), 1e-12);
}

TEST(Probability, MatchesNormalProbabilityOfTheCriticalAngle) {
  // Point (0, 6), L = 2: stable for inward α < atan(1/6) (and any outward α < 80 deg).
  const MapProblem p = PlanarAsRig({0, 0, 1}, {6, 6, 1});
  const double critical = std::atan(1.0 / 6.0);
  const double sigma = critical / 1.0;  // P(stable) = Φ(1)
  ProbabilityOptions o;
  o.samples = 4000;
  o.seed = 7;
  const ProbabilityMap m = StabilityProbability(p, InwardCovariance(sigma), o);
  const double expected = 0.5 * std::erfc(-1.0 / std::sqrt(2.0));  // Φ(1) = 0.8413
  const double stderr_ = std::sqrt(expected * (1 - expected) / o.samples);
  EXPECT_NEAR(m.p_stable[0], expected, 4 * stderr_);
  EXPECT_NEAR(m.max_standard_error, stderr_, 0.002);
}

TEST(Probability, ZeroCovarianceEqualsDeterministicMap) {
  const MapProblem p = PlanarAsRig({-3, 3, 31}, {0.05, 6, 30});
  ProbabilityOptions o;
  o.samples = 5;
  const ProbabilityMap m = StabilityProbability(p, InwardCovariance(0.0), o);
  const StabilityMap det = ComputeMap(p);
  for (size_t i = 0; i < m.p_stable.size(); ++i) EXPECT_EQ(m.p_stable[i], det.stable[i]) << i;
  EXPECT_EQ(m.max_standard_error, 0.0);
}

TEST(Probability, ConvergesToDeterministicMapAsCovarianceShrinks) {
  // Around a perturbed estimate (inward 10 deg): as σ → 0 the probability map becomes
  // the 0/1 map of that estimate, except within a shrinking band at the boundary.
  MapProblem p = PlanarAsRig({-3, 3, 41}, {0.05, 6, 40});
  p.estimate = geometry::ApplyPerturbation(p.estimate, "inward=10");
  MapProblem det_problem = p;
  det_problem.truth = p.estimate;
  const StabilityMap det = ComputeMap(det_problem);
  double previous = 1e9;
  for (double sigma_deg : {4.0, 1.0, 0.01}) {
    ProbabilityOptions o;
    o.samples = 60;
    const ProbabilityMap m = StabilityProbability(p, InwardCovariance(sigma_deg * kDeg), o);
    double err = 0;
    for (size_t i = 0; i < m.p_stable.size(); ++i) err += std::abs(m.p_stable[i] - det.stable[i]);
    EXPECT_LT(err, previous) << "sigma " << sigma_deg;
    previous = err;
  }
  EXPECT_LT(previous, 3.0);  // at 0.01 deg only a few boundary points are uncertain
}

}  // namespace
}  // namespace vergence::stability
