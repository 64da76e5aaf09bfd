#include "vergence/stability/sampled_kernel.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "testing/rigs.h"
#include "vergence/geometry/camera.h"
#include "vergence/geometry/matrix3.h"
#include "vergence/stability/criteria.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/map.h"
#include "vergence/stability/probability.h"
#include "vergence/util/units.h"

namespace vergence::stability {
namespace {

constexpr double kDeg = util::kDegToRad;
constexpr double kPeriod = 0.063;

// Points whose eigenvalue-path max root modulus is within this of 1 may differ.
constexpr double kBand = 1e-9;

bool Coefficients(const Eigen::MatrixXd& m, double a, int delay) {
  if (m.rows() == 2) return SampledStableInvariants(2, m.trace(), m.determinant(), 0, a, delay);
  return SampledStableInvariants(3, m.trace(), geometry::PrincipalMinorSum3(m), m.determinant(), a,
                                 delay);
}

RootSummary EigenPath(const Eigen::MatrixXd& m, double a, int delay) {
  SampledOptions o;
  o.period = kPeriod;
  o.gain = a / kPeriod;
  o.delay = delay;
  if (m.rows() == 2) {
    const auto e = Eigenvalues2(m);
    return AnalyseEigenvalues(o, e.data(), 2);
  }
  const auto e = Eigenvalues3(m);
  return AnalyseEigenvalues(o, e.data(), 3);
}

struct Tally {
  double band = kBand;  // disagreements allowed only where |max modulus − 1| <= band
  int cases = 0, stable = 0, disagree = 0, disagree_in_band = 0;
  int conservative = 0;  // disagreements where only the eigenvalue path says stable
  double worst = 0;      // largest |max modulus − 1| of a disagreement
  void Add(const Eigen::MatrixXd& m, double a, int delay) {
    const RootSummary s = EigenPath(m, a, delay);
    const bool c = Coefficients(m, a, delay);
    ++cases;
    stable += s.stable;
    if (c == s.stable) return;
    ++disagree;
    conservative += s.stable;
    const double off = std::abs(s.max_modulus - 1);
    worst = std::max(worst, off);
    if (off <= band) {
      ++disagree_in_band;
    } else {
      ADD_FAILURE() << "delay " << delay << " a " << a << " max modulus " << s.max_modulus
                    << " eigen " << s.stable << " coefficients " << c << "\n"
                    << m;
    }
  }
  void Print(const std::string& what) const {
    std::printf(
        "%s: %d cases, %d stable, %d disagreements (%d conservative), largest |max modulus - 1| "
        "of a disagreement %.2g\n",
        what.c_str(), cases, stable, disagree, conservative, worst);
  }
};

// A random real similarity S B S⁻¹ (S well conditioned).
Eigen::MatrixXd Similar(const Eigen::MatrixXd& b, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = static_cast<int>(b.rows());
  for (;;) {
    Eigen::MatrixXd s = Eigen::MatrixXd::Identity(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) s(i, j) += 0.5 * u(*rng);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(s);
    if (svd.singularValues()(n - 1) > 0.2 * svd.singularValues()(0)) return s * b * s.inverse();
  }
}

// Eigenvalue structure of B: real distinct, a complex pair, a repeated eigenvalue (diagonal),
// a Jordan block.
Eigen::MatrixXd Structured(int n, int kind, Complex lambda, double other) {
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, n);
  switch (kind) {
    case 0:
      b(0, 0) = lambda.real();
      b(1, 1) = lambda.real() + lambda.imag();
      break;
    case 1:
      b(0, 0) = b(1, 1) = lambda.real();
      b(0, 1) = lambda.imag();
      b(1, 0) = -lambda.imag();
      break;
    case 2:
      b(0, 0) = b(1, 1) = lambda.real();
      break;
    default:
      b(0, 0) = b(1, 1) = lambda.real();
      b(0, 1) = 1;
  }
  if (n == 3) b(2, 2) = kind == 2 ? lambda.real() : other;
  return b;
}

TEST(SampledKernel, ClosedFormsForExactCalibration) {
  // M = I: d = 0 stable iff 0 < a < 2, d = 1 iff a < 1, d = 2 iff a < 2 sin(π/10) = 0.618.
  for (int dim : {2, 3}) {
    const Eigen::MatrixXd m = Eigen::MatrixXd::Identity(dim, dim);
    EXPECT_TRUE(Coefficients(m, 1.99, 0));
    EXPECT_FALSE(Coefficients(m, 2.01, 0));
    EXPECT_FALSE(Coefficients(m, 0.0, 0));
    EXPECT_FALSE(Coefficients(m, -0.01, 0));
    EXPECT_TRUE(Coefficients(m, 0.999, 1));
    EXPECT_FALSE(Coefficients(m, 1.001, 1));
    // M = I repeats every root (for 3×3, a triple complex pair), so stay 1e-3 (relative gain,
    // roots ~3e-4 off the circle) away from the boundary: at 1e-4 below it (roots ~3e-5
    // inside) the coefficient test already says unstable (see
    // RepeatedRootsNearTheUnitCircle).
    const double a2 = 2 * std::sin(M_PI / 10);
    EXPECT_TRUE(Coefficients(m, a2 * (1 - 1e-3), 2));
    EXPECT_FALSE(Coefficients(m, a2 * (1 + 1e-9), 2));
    EXPECT_FALSE(Coefficients(m, 0.0, 2));
  }
}

TEST(SampledKernel, MonicRecursion) {
  // (z − 0.5)(z + 0.9) = z² + 0.4 z − 0.45: stable; (z − 0.5)(z + 1.1): not; z: stable.
  const double p[] = {-0.45, 0.4}, q[] = {-0.55, 0.6}, r[] = {0.0};
  EXPECT_TRUE(SchurStableMonic(p, 2));
  EXPECT_FALSE(SchurStableMonic(q, 2));
  EXPECT_TRUE(SchurStableMonic(r, 1));
}

TEST(SampledKernel, AgreesWithEigenvaluesOnRandomMatrices) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> re(-0.5, 3.0), im(0.0, 2.0);
  for (int n : {2, 3}) {
    for (int delay : {0, 1, 2, 3, 5}) {
      // Repeated eigenvalues may disagree within the wider band of repeated roots that
      // RepeatedRootsNearTheUnitCircle measures: a double root (kind 3, the Jordan block; kind 2
      // for 2×2) decides outside 1e-4 of the circle, a triple one (kind 2 for 3×3: λ I, every
      // root of the degree-3(d+1) polynomial triple) only outside 1e-3.
      Tally simple, repeated, triple;
      repeated.band = 1e-4;
      triple.band = 1e-3;
      for (int i = 0; i < 4000; ++i) {
        // One draw a statement: the order of a call's arguments is unspecified (g++ and clang
        // differ), and each compiler would test other matrices.
        const double lambda_re = re(rng), lambda_im = im(rng), other = re(rng);
        const Eigen::MatrixXd m =
            Similar(Structured(n, i % 4, {lambda_re, lambda_im}, other), &rng);
        Tally& t = i % 4 < 2 ? simple : (i % 4 == 2 && n == 3 ? triple : repeated);
        for (double a : {0.05, 0.2, 0.5, 1.0}) t.Add(m, a, delay);
      }
      const std::string name = "random n=" + std::to_string(n) + " d=" + std::to_string(delay);
      simple.Print(name + " distinct");
      repeated.Print(name + " double");
      if (n == 3) triple.Print(name + " triple");
      for (const Tally* t : {&simple, &repeated, &triple}) {
        if (t->cases == 0) continue;
        EXPECT_GT(t->stable, t->cases / 10);
        EXPECT_LT(t->stable, t->cases * 9 / 10);
      }
    }
  }
}

// M with one eigenvalue λ chosen so that one root of z^d (z − 1) + a λ is z0 = ρ e^{iθ}
// (λ = z0^d (1 − z0) / a), the others at 0.1 / a and 0.2 / a. multiplicity 1: a complex pair
// (θ in (0, π)) or a simple real root (θ = 0 or π, alternately); 2, 3: λ repeated (3 only for
// 3×3; λ I for 2×2 with multiplicity 2) with a real root.
Eigen::MatrixXd NearCircle(int n, int multiplicity, double rho, int delay, double a, int i,
                           std::mt19937* rng) {
  std::uniform_real_distribution<double> theta(0.01, M_PI - 0.01);
  const bool pair = multiplicity == 1 && i % 2 == 0;
  const Complex z0 = pair ? std::polar(rho, theta(*rng)) : Complex((i / 2) % 2 ? -rho : rho);
  const Complex lambda = std::pow(z0, delay) * (1.0 - z0) / a;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, n);
  if (pair) {
    b = Structured(n, 1, lambda, 0.1 / a);
  } else {
    for (int k = 0; k < n; ++k) b(k, k) = k < multiplicity ? lambda.real() : (0.1 + 0.1 * k) / a;
  }
  return Similar(b, rng);
}

TEST(SampledKernel, AgreesWithEigenvaluesNearTheUnitCircle) {
  // Simple roots at |z| = 1 ± 1e-6: agreement outside the 1e-9 band.
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(0, 1);
  for (int n : {2, 3}) {
    for (int delay : {0, 1, 2, 3}) {
      Tally t;
      for (int i = 0; i < 4000; ++i) {
        const double a = 0.1 + u(rng);
        t.Add(NearCircle(n, 1, i % 3 ? 1 + 1e-6 : 1 - 1e-6, delay, a, i / 3, &rng), a, delay);
      }
      t.Print("simple roots at 1 +- 1e-6, n=" + std::to_string(n) + " d=" + std::to_string(delay));
      EXPECT_GT(t.stable, t.cases / 10);
    }
  }
}

TEST(SampledKernel, RepeatedRootsNearTheUnitCircle) {
  // A root of multiplicity m at distance δ from the circle: the coefficients (rounded to ε)
  // place it only within ~ε^(1/m), and Schur–Cohn's reflection coefficients approach 1 as
  // 1 − O(δ²), so the coefficient test decides only outside a wider band, which depends on
  // the build: with the kernels' default -march=native (FMA contraction) double and triple
  // real roots 1e-6 from the circle and triple ones 1e-5 away disagree; without FMA
  // (VERGENCE_NATIVE_KERNELS=OFF) double roots 1e-6 away and triple roots up to 1e-4 away do.
  // Always conservatively (eigen path stable, coefficients unstable); at δ = 1e-3 (triple)
  // and 1e-4 (double) never.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  for (int n : {2, 3}) {
    for (int mult = 2; mult <= n; ++mult) {
      for (double delta : {1e-6, 1e-5, 1e-4, 1e-3}) {
        for (int delay : {0, 1, 2, 3}) {
          Tally t;
          t.band = delta < 1e-4 || (mult == 3 && delta < 1e-3) ? 2 * delta : kBand;
          for (int i = 0; i < 2000; ++i) {
            const double a = 0.1 + u(rng);
            t.Add(NearCircle(n, mult, i % 2 ? 1 + delta : 1 - delta, delay, a, i / 2, &rng), a,
                  delay);
          }
          t.Print("multiplicity " + std::to_string(mult) + " at 1 +- " + std::to_string(delta) +
                  ", n=" + std::to_string(n) + " d=" + std::to_string(delay));
          EXPECT_EQ(t.conservative, t.disagree);
        }
      }
    }
  }
}

MapProblem PaperProblem() {
  MapProblem p;
  p.planar = false;
  p.estimate = testing::PaperLikeRig();
  p.truth = p.estimate;
  p.x = {-0.3, 0.3, 41};
  p.y = {-0.2, 0.2, 5};
  p.z = {0.4, 1.6, 41};
  return p;
}

// The map's sampled verdict (ComputeSampledMap: the coefficient test) against the roots'
// verdict of an eigenvalue-only map (ApplySampledModel without the coefficient flags), point by
// point; the map counts the same disagreements itself.
void ExpectVerdictsMatchTheRoots(const MapProblem& p, const SampledOptions& so,
                                 const std::string& what) {
  MapOptions mo;
  mo.threads = 1;
  const StabilityMap m = ComputeSampledMap(p, mo, so);
  ASSERT_TRUE(m.SampledFromCoefficients()) << what;
  ASSERT_EQ(m.sampled_stable, m.disc_stable) << what;
  mo.eigenvalues = true;
  StabilityMap roots = ComputeMap(p, mo);
  ApplySampledModel(&roots, so, 1);
  ASSERT_FALSE(roots.SampledFromCoefficients());
  int64_t stable = 0, differ = 0;
  for (int64_t i = 0; i < m.Points(); ++i) {
    stable += m.disc_stable[i];
    EXPECT_EQ(m.max_root_modulus[i] == roots.max_root_modulus[i] ||
                  (std::isnan(m.max_root_modulus[i]) && std::isnan(roots.max_root_modulus[i])),
              true)
        << what << " point " << i;
    if (m.disc_stable[i] == roots.disc_stable[i]) {
      EXPECT_EQ(m.damping[i], roots.damping[i]) << what << " point " << i;
      continue;
    }
    ++differ;
    EXPECT_LE(std::abs(roots.max_root_modulus[i] - 1), kBand) << what << " point " << i;
  }
  EXPECT_EQ(m.sampled_disagreements, differ) << what;
  std::printf("%s: %lld points, %lld stable, %lld differ\n", what.c_str(),
              static_cast<long long>(m.Points()), static_cast<long long>(stable),
              static_cast<long long>(differ));
  EXPECT_GT(stable, 0) << what;
  EXPECT_LT(stable, m.ValidPoints()) << what;
}

TEST(SampledKernel, RigMapVerdictsMatchTheEigenvaluePath) {
  MapProblem p = PaperProblem();
  p.truth.cameras[0].R = geometry::RotY(-4 * kDeg) * p.truth.cameras[0].R;
  p.truth.cameras[1].R = geometry::RotX(2 * kDeg) * p.truth.cameras[1].R;
  for (control::Reduction r : {control::Reduction::kDrop4, control::Reduction::kDrop1,
                               control::Reduction::kPosition, control::Reduction::kFull}) {
    for (int delay : {0, 1, 2, 3}) {
      SampledOptions so;
      so.delay = delay;
      so.gain = (const double[]){20, 8, 6, 4}[delay];
      p.projection = r;
      ExpectVerdictsMatchTheRoots(
          p, so, "rig map " + control::ToString(r) + " d=" + std::to_string(delay));
    }
  }
}

TEST(SampledKernel, PlanarMapVerdictsMatchTheEigenvaluePath) {
  MapProblem p;
  p.planar = true;
  p.planar_problem.truth.theta1 = 10 * kDeg;  // turned inward: the paper's circle
  p.planar_problem.truth.theta2 = -10 * kDeg;
  p.x = {-3, 3, 61};
  p.z = {0.05, 6, 61};
  for (int delay : {0, 1, 2, 4}) {
    SampledOptions so;
    so.delay = delay;
    so.gain = (const double[]){20, 8, 6, 0, 3}[delay];
    ExpectVerdictsMatchTheRoots(p, so, "planar map d=" + std::to_string(delay));
  }
}

TEST(SampledKernel, PointsMapGivesTheGridMapsVerdicts) {
  MapProblem p = PaperProblem();
  p.truth.cameras[0].R = geometry::RotY(-4 * kDeg) * p.truth.cameras[0].R;
  SampledOptions so;
  so.gain = 8;
  MapOptions mo;
  mo.threads = 1;
  const StabilityMap grid = ComputeSampledMap(p, mo, so);
  std::vector<Eigen::Vector3d> pts;
  std::vector<int64_t> index;
  for (int64_t i = 0; i < grid.Points(); i += 7) {
    double x, y, z;
    grid.Position(i, &x, &y, &z);
    pts.emplace_back(x, y, z);
    index.push_back(i);
  }
  const StabilityMap at = ComputeSampledPoints(p, pts, mo, so);
  ASSERT_TRUE(at.SampledFromCoefficients());
  int64_t stable = 0;
  for (size_t k = 0; k < pts.size(); ++k) {
    EXPECT_EQ(at.valid[k], grid.valid[index[k]]) << k;
    EXPECT_EQ(at.disc_stable[k], grid.disc_stable[index[k]]) << k;
    stable += at.disc_stable[k];
  }
  EXPECT_GT(stable, 0);
  EXPECT_LT(stable, static_cast<int64_t>(pts.size()));
}

// The verdict is the coefficient flags', whatever the roots say: flipping some flags flips the
// map's verdict there, makes the damping "unstable" exactly where the verdict is, and is counted.
TEST(SampledKernel, ApplySampledModelTakesTheVerdictFromTheCoefficientFlags) {
  const MapProblem p = PaperProblem();
  SampledOptions so;
  so.gain = 12;
  MapOptions mo;
  mo.threads = 1;
  mo.eigenvalues = true;
  mo.sampled_stability = &so;
  StabilityMap m = ComputeMap(p, mo);
  int64_t flipped = 0;
  for (int64_t i = 0; i < m.Points(); i += 5) {
    if (!m.valid[i]) continue;
    m.sampled_stable[i] ^= 1;
    ++flipped;
  }
  ApplySampledModel(&m, so, 1);
  EXPECT_EQ(m.sampled_disagreements, flipped);
  EXPECT_EQ(m.disc_stable, m.sampled_stable);
  for (int64_t i = 0; i < m.Points(); ++i) {
    if (!m.valid[i]) continue;
    EXPECT_EQ(m.damping[i] == static_cast<uint8_t>(Damping::kUnstable), !m.disc_stable[i]) << i;
  }
  // Flags for another loop are a programming error, not a silent mix.
  SampledOptions other = so;
  other.gain = 13;
  EXPECT_ANY_THROW(ApplySampledModel(&m, other, 1));
  other = so;
  other.integral_gain = 1;
  EXPECT_ANY_THROW(ApplySampledModel(&m, other, 1));
}

// PI control and fractional delays have no coefficient test: the roots decide, as before.
TEST(SampledKernel, LoopsWithoutACoefficientTestUseTheRoots) {
  const MapProblem p = PaperProblem();
  for (int k = 0; k < 2; ++k) {
    SampledOptions so;
    so.gain = 6;
    if (k == 0) so.integral_gain = 2;
    if (k == 1) so.delay_fraction = 0.4;
    MapOptions mo;
    mo.threads = 1;
    const StabilityMap m = ComputeSampledMap(p, mo, so);
    EXPECT_FALSE(m.SampledFromCoefficients());
    EXPECT_TRUE(m.sampled_stable.empty());
    EXPECT_EQ(m.sampled_disagreements, -1);
    mo.eigenvalues = true;
    StabilityMap roots = ComputeMap(p, mo);
    ApplySampledModel(&roots, so, 1);
    EXPECT_EQ(m.disc_stable, roots.disc_stable);
  }
}

TEST(SampledKernel, ProbabilityMapEqualsTheEigenvaluePath) {
  const MapProblem p = PaperProblem();
  RigCovariance cov;
  cov.parameters = {"left.ry", "right.ry", "left.rx", "right.cz"};
  cov.matrix = Eigen::Vector4d(4, 4, 1, 1e-2).asDiagonal();
  cov.matrix *= kDeg * kDeg;
  for (int delay : {1, 2}) {
    SampledOptions so;
    so.delay = delay;
    so.gain = delay == 1 ? 12 : 7;
    ProbabilityOptions o;
    o.samples = 30;
    o.threads = 1;
    const ProbabilityMap fast = StabilityProbability(p, cov, o, &so);
    o.sampled_eigenvalues = true;
    const ProbabilityMap ref = StabilityProbability(p, cov, o, &so);
    int band = 0;
    for (size_t i = 0; i < ref.p_disc_stable.size(); ++i) {
      EXPECT_EQ(fast.p_disc_stable[i], ref.p_disc_stable[i]) << i;
      EXPECT_EQ(fast.p_stable[i], ref.p_stable[i]) << i;
      band += ref.p_disc_stable[i] > 0 && ref.p_disc_stable[i] < 1;
    }
    std::printf("probability map d=%d: %zu points, %d strictly between 0 and 1\n", delay,
                ref.p_disc_stable.size(), band);
    EXPECT_GT(band, 10);
  }
}

}  // namespace
}  // namespace vergence::stability
