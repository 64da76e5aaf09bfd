// Property tests over random rigs and degenerate geometry.
//
//   - 10 000 random rigs (baselines 5 cm to 1.5 m, distances 0.3 to 5 m, verging, rolled,
//     focal lengths 300 to 3000 px) with a random point each: at exact calibration every valid
//     point is stable and has M = I, to 1e-9 at all but 0.1 % of the points (ill-conditioned
//     solves: still within κ(S)² u for the drop-row reductions, 1e-7 for position and full),
//     for every reduction, and the vectorised drop-row kernel (the
//     map's fast path) says valid and stable there too;
//   - the same rigs with a random calibration error: the kernel agrees with the Eigen reference
//     (ComputeClosedLoop + StableScaled3) on valid and stable at every point, every dropped row;
//   - degenerate points and rigs (on the baseline, at a camera centre, behind a camera, two
//     cameras at one place, parallel optical axes, rigs a kilometre away or a millimetre apart):
//     valid = 0 where M is undefined, with the stated reason (control::PointStatus: the same
//     reason from the map's kernel and from the reference), and never a NaN or infinity in the
//     eigenvalues or the sampled root modulus of a valid point.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "vergence/geometry/camera.h"
#include "vergence/geometry/rig.h"
#include "vergence/geometry/stereo.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/stability/criteria.h"
#include "vergence/stability/map.h"

namespace vergence::stability {
namespace {

using control::Reduction;

constexpr int kTrials = 10000;
constexpr double kIdentityTol = 1e-9;
constexpr double kIllConditionedTol = 1e-7;
constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() / 2;
const Reduction kAll[] = {Reduction::kDrop1, Reduction::kDrop2,    Reduction::kDrop3,
                          Reduction::kDrop4, Reduction::kPosition, Reduction::kFull};

// A camera at `c` looking at `target`, image y pointing down (world -z), rolled by `roll`.
geometry::Camera LookAt(const Eigen::Vector3d& c, const Eigen::Vector3d& target, double roll,
                        double f, double aspect, double u0, double v0) {
  geometry::Camera cam;
  const Eigen::Vector3d z = (target - c).normalized();
  Eigen::Vector3d y = Eigen::Vector3d(0, 0, -1) - z * (-z.z());
  y.normalize();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = y;
  R.row(2) = z;
  cam.R = geometry::RotZ(roll) * R;
  cam.c = c;
  cam.K << f, 0, u0, 0, f * aspect, v0, 0, 0, 1;
  cam.has_intrinsics = cam.has_extrinsics = true;
  return cam;
}

struct RandomRigs {
  std::mt19937 rng{20261217};
  std::uniform_real_distribution<double> u{-1, 1};
  double Uniform(double lo, double hi) { return lo + (hi - lo) * 0.5 * (u(rng) + 1); }
  // Three draws in order. Every draw is its own statement: the order in which a function's
  // arguments (or an operator's operands) are evaluated is unspecified, and g++ and clang
  // differ, so draws inside one call would give each compiler different rigs.
  Eigen::Vector3d U3() {
    const double x = u(rng), y = u(rng), z = u(rng);
    return {x, y, z};
  }

  // Baseline 5 cm .. 1.5 m (with some vertical offset), the target 0.3 .. 5 m ahead, each
  // camera aimed a little off the target and rolled.
  geometry::Rig Rig() {
    const double depth = Uniform(0.3, 5);
    const double baseline = Uniform(0.05, 1.5);
    geometry::Rig rig;
    for (int i = 0; i < 2; ++i) {
      const double side = i == 0 ? -0.5 : 0.5;
      const Eigen::Vector3d c(side * baseline, -depth, 0.2 * baseline * u(rng));
      const double ax = u(rng), az = u(rng);
      const Eigen::Vector3d aim = 0.1 * depth * Eigen::Vector3d(ax, 0, az);
      const double roll = 0.2 * u(rng), f = Uniform(300, 3000), aspect = Uniform(0.9, 1.1);
      const double u0 = Uniform(200, 800), v0 = Uniform(200, 600);
      rig.cameras.push_back(LookAt(c, aim, roll, f, aspect, u0, v0));
      rig.cameras.back().name = i == 0 ? "left" : "right";
    }
    return rig;
  }
  // A point in the box of half-width 0.3 x depth around the target.
  Eigen::Vector3d Point(const geometry::Rig& rig) {
    const double depth = -0.5 * (rig.cameras[0].c.y() + rig.cameras[1].c.y());
    return 0.3 * depth * U3();
  }
  // A calibration error: up to 3 degrees about each axis, 2 % of the baseline along each
  // axis, 3 % focal length, per camera.
  geometry::Rig Perturbed(const geometry::Rig& rig) {
    geometry::Rig out = rig;
    const double baseline = (rig.cameras[1].c - rig.cameras[0].c).norm();
    for (auto& cam : out.cameras) {
      const Eigen::Vector3d angle = 0.05 * U3();
      cam.R =
          geometry::RotZ(angle.x()) * geometry::RotX(angle.y()) * geometry::RotY(angle.z()) * cam.R;
      cam.c += 0.02 * baseline * U3();
      const double f = 1 + 0.03 * u(rng);
      cam.K(0, 0) *= f;
      cam.K(1, 1) *= f;
    }
    return out;
  }
};

// The map's fast path (RigMap: the vectorised drop-row kernel) at one point: {valid, stable},
// and its reason in *reason.
std::pair<bool, bool> Kernel(const geometry::Rig& truth, const geometry::Rig& estimate, Reduction p,
                             const Eigen::Vector3d& r, PointStatus* reason = nullptr) {
  MapOptions o;
  o.threads = 1;
  const StabilityMap m =
      RigMap(truth, estimate, p, {r.x(), r.x(), 1}, {r.y(), r.y(), 1}, {r.z(), r.z(), 1}, o);
  EXPECT_TRUE(m.valid[0] <= 1 && m.stable[0] <= 1 && (m.valid[0] || !m.stable[0]));
  EXPECT_EQ(m.valid[0] == 1, m.reason[0] == 0) << "valid must be reason == ok";
  if (reason) *reason = static_cast<PointStatus>(m.reason[0]);
  return {m.valid[0] == 1, m.stable[0] == 1};
}

TEST(GeometryProperty, ExactCalibrationGivesIdentityAndStabilityOnRandomRigs) {
  RandomRigs gen;
  int64_t valid = 0, evaluated = 0, above = 0;
  double worst = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const geometry::Rig rig = gen.Rig();
    const Eigen::Vector3d r = gen.Point(rig);
    const auto v = geometry::MakeViews(rig);
    for (Reduction p : kAll) {
      ClosedLoop cl;
      ++evaluated;
      if (!ComputeClosedLoop(v, v, p, r, &cl)) continue;
      ++valid;
      const double err = (cl.M() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
      const int drop = static_cast<int>(p) - static_cast<int>(Reduction::kDrop1);
      worst = std::max(worst, err);
      // Rounding grows with the conditioning of the solve. Drop-k: r̂ solves the three kept
      // rows, whose Jacobian is S, so |r̂ − r| ≲ κ(S) u |r|; then M − I = S⁻¹ (J(r) − J(r̂)) ≈
      // S⁻¹ H (r − r̂) adds a second κ(S), with ‖H‖ |r| / ‖S‖ ≲ 1 (the points lie within
      // 0.3 × depth of the target): ‖M − I‖ ≲ κ(S)² u. Measured here: at most 0.1 κ(S)² u,
      // κ(S) up to 3e6 on near-horizontal baselines (drop1/drop3). Position and full (the
      // least-squares triangulation, S = I or Ĵᵀ Ĵ): within 1e-7 (measured ≤ 6e-9).
      if (drop >= 0 && drop < 4) {
        const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(cl.S).singularValues();
        const double kappa = sv(0) / sv(2);
        const double bound = std::max(kIdentityTol, kappa * kappa * kUnitRoundoff);
        ASSERT_LT(err, bound) << "trial " << trial << " " << control::ToString(p) << " cond(S) "
                              << kappa;
      } else {
        ASSERT_LT(err, kIllConditionedTol) << "trial " << trial << " " << control::ToString(p);
      }
      above += err >= kIdentityTol;
      ASSERT_TRUE(StableScaled3(cl.N, cl.d)) << "trial " << trial << " " << control::ToString(p);
      if (drop >= 0 && drop < 4) {
        const auto [kv, ks] = Kernel(rig, rig, p, r);
        ASSERT_TRUE(kv && ks) << "trial " << trial << " " << control::ToString(p);
      }
    }
  }
  // The points lie in front of both cameras: M must be defined at nearly all of them.
  EXPECT_GT(valid, evaluated * 99 / 100);
  EXPECT_LE(above, valid / 1000) << "worst |M - I| " << worst;
  RecordProperty("worst_identity_error", std::to_string(worst));
  RecordProperty("above_1e-9", std::to_string(above));
}

TEST(GeometryProperty, DropRowKernelAgreesWithTheEigenReferenceUnderCalibrationError) {
  RandomRigs gen;
  int64_t stable = 0, valid = 0, points = 0;
  std::array<int64_t, control::kPointStatusCount> reasons{};
  for (int trial = 0; trial < kTrials; ++trial) {
    const geometry::Rig est = gen.Rig();
    const geometry::Rig truth = gen.Perturbed(est);
    const Eigen::Vector3d r = gen.Point(est);
    const auto tv = geometry::MakeViews(truth, est);
    const auto ev = geometry::MakeViews(est);
    for (int drop = 0; drop < 4; ++drop) {
      const Reduction p = static_cast<Reduction>(static_cast<int>(Reduction::kDrop1) + drop);
      ClosedLoop cl;
      PointStatus why = PointStatus::kOk, kernel_why = PointStatus::kOk;
      const bool ok = ComputeClosedLoop(tv, ev, p, r, &cl, &why);
      const bool st = ok && StableScaled3(cl.N, cl.d);
      const auto [kv, ks] = Kernel(truth, est, p, r, &kernel_why);
      ASSERT_EQ(kv, ok) << "trial " << trial << " drop " << drop + 1;
      ASSERT_EQ(ks, st) << "trial " << trial << " drop " << drop + 1;
      ASSERT_EQ(ok, why == PointStatus::kOk) << "trial " << trial;
      ASSERT_EQ(kernel_why, why) << "trial " << trial << " drop " << drop + 1;
      reasons[static_cast<int>(why)] += 1;
      ++points;
      valid += ok;
      stable += st;
    }
  }
  // Not vacuous: most points valid, and both stable and unstable ones among them.
  EXPECT_GT(valid, points * 9 / 10);
  EXPECT_GT(stable, valid / 4);
  EXPECT_LT(stable, valid);
  EXPECT_EQ(reasons[static_cast<int>(PointStatus::kOk)], valid);
}

// Every point of a map: valid and stable are 0/1, stable only where valid, and a valid point
// has finite eigenvalues and (sampled model) a finite root modulus.
void ExpectNoNaNInValidPoints(const StabilityMap& m, const std::string& what) {
  SampledOptions so;
  StabilityMap sampled = m;
  ApplySampledModel(&sampled, so, 1);
  for (int64_t i = 0; i < m.Points(); ++i) {
    ASSERT_LE(m.valid[i], 1) << what;
    ASSERT_TRUE(m.valid[i] || !m.stable[i]) << what << " point " << i;
    if (!m.valid[i]) continue;
    for (int k = 0; k < m.dim; ++k) {
      ASSERT_TRUE(std::isfinite(m.eig[i * m.dim + k].real()) &&
                  std::isfinite(m.eig[i * m.dim + k].imag()))
          << what << " point " << i;
    }
    ASSERT_TRUE(std::isfinite(sampled.max_root_modulus[i])) << what << " point " << i;
  }
}

StabilityMap MapAt(const geometry::Rig& truth, const geometry::Rig& est, Reduction p,
                   const std::vector<Eigen::Vector3d>& points) {
  MapProblem problem;
  problem.planar = false;
  problem.truth = truth;
  problem.estimate = est;
  problem.projection = p;
  MapOptions o;
  o.threads = 1;
  o.eigenvalues = true;
  return PointsMap(problem, points, o);
}

geometry::Rig Pair(const Eigen::Vector3d& c1, const Eigen::Vector3d& t1, const Eigen::Vector3d& c2,
                   const Eigen::Vector3d& t2) {
  geometry::Rig rig;
  rig.cameras = {LookAt(c1, t1, 0, 960, 1, 320, 240), LookAt(c2, t2, 0, 960, 1, 320, 240)};
  rig.cameras[0].name = "left";
  rig.cameras[1].name = "right";
  return rig;
}

TEST(GeometryProperty, DegeneratePointsAreInvalidAndNeverNaN) {
  // The paper-like verging rig: cameras 0.3 m apart, 0.9 m from the target.
  const geometry::Rig rig = Pair({-0.15, -0.9, 0}, {0, 0, 0}, {0.15, -0.9, 0}, {0, 0, 0});
  const Eigen::Vector3d c1 = rig.cameras[0].c, c2 = rig.cameras[1].c;
  const Eigen::Vector3d axis1 = rig.cameras[0].R.row(2).transpose();
  struct Degenerate {
    std::string what;
    Eigen::Vector3d r;
    PointStatus reason;
  };
  const std::vector<Degenerate> degenerate = {
      // In front of both verging cameras, but on the line through their centres: the two
      // lines of sight coincide and the triangulation is singular.
      {"midpoint of the baseline", 0.5 * (c1 + c2), PointStatus::kSingularTriangulation},
      {"on the baseline beyond a camera", c2 + 0.5 * (c2 - c1), PointStatus::kBehindCamera},
      {"at camera 1's centre", c1, PointStatus::kBehindCamera},
      {"at camera 2's centre", c2, PointStatus::kBehindCamera},
      {"behind camera 1", c1 - 0.5 * axis1, PointStatus::kBehindCamera},
      {"in camera 1's focal plane", c1 + 0.2 * rig.cameras[0].R.row(0).transpose(),
       PointStatus::kBehindCamera},
  };
  for (Reduction p : kAll) {
    const auto v = geometry::MakeViews(rig);
    std::vector<Eigen::Vector3d> points;
    for (const Degenerate& d : degenerate) {
      ClosedLoop cl;
      PointStatus why = PointStatus::kOk;
      EXPECT_FALSE(ComputeClosedLoop(v, v, p, d.r, &cl, &why))
          << d.what << " " << control::ToString(p);
      EXPECT_EQ(why, d.reason) << d.what << " " << control::ToString(p) << ": "
                               << control::ToString(why);
      points.push_back(d.r);
      const int drop = control::DroppedRow(p);
      if (drop >= 0) {  // the grid kernel says the same
        PointStatus kernel_why = PointStatus::kOk;
        Kernel(rig, rig, p, d.r, &kernel_why);
        EXPECT_EQ(kernel_why, d.reason) << d.what << " " << control::ToString(p);
      }
    }
    const StabilityMap m = MapAt(rig, rig, p, points);
    for (size_t i = 0; i < degenerate.size(); ++i) {
      EXPECT_EQ(m.valid[i], 0) << degenerate[i].what << " " << control::ToString(p);
      EXPECT_EQ(m.stable[i], 0) << degenerate[i].what << " " << control::ToString(p);
      EXPECT_EQ(m.reason[i], static_cast<uint8_t>(degenerate[i].reason))
          << degenerate[i].what << " " << control::ToString(p);
      // Not seen: behind a camera or, on the baseline, seen by both but not triangulable.
      EXPECT_EQ(m.visible[i], degenerate[i].reason != PointStatus::kBehindCamera)
          << degenerate[i].what;
    }
    ExpectNoNaNInValidPoints(m, "degenerate points " + control::ToString(p));
  }
}

TEST(GeometryProperty, DegenerateRigsGiveNoNaNAndIdentityWhereValid) {
  RandomRigs gen;
  struct Case {
    std::string what;
    geometry::Rig rig;
    double depth;  // distance to the points
  };
  const std::vector<Case> cases = {
      // Parallel optical axes (no vergence): the rays still meet in front.
      {"parallel axes", Pair({-0.15, -0.9, 0}, {-0.15, 0, 0}, {0.15, -0.9, 0}, {0.15, 0, 0}), 0.9},
      {"a kilometre away", Pair({-0.15, -1000, 0}, {0, 0, 0}, {0.15, -1000, 0}, {0, 0, 0}), 1000},
      {"a millimetre apart", Pair({-0.0005, -0.9, 0}, {0, 0, 0}, {0.0005, -0.9, 0}, {0, 0, 0}),
       0.9},
      // Two cameras at one place (ValidateRig refuses such a file; the library must still not
      // produce NaN): every triangulation is degenerate.
      {"coincident cameras", Pair({0, -0.9, 0}, {-0.01, 0, 0}, {0, -0.9, 0}, {0.01, 0, 0}), 0.9},
  };
  for (const Case& c : cases) {
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 200; ++i) {
      points.push_back(c.depth * 0.2 * gen.U3());
    }
    for (Reduction p : kAll) {
      const StabilityMap m = MapAt(c.rig, c.rig, p, points);
      ExpectNoNaNInValidPoints(m, c.what + " " + control::ToString(p));
      const auto v = geometry::MakeViews(c.rig);
      int valid = 0;
      for (size_t i = 0; i < points.size(); ++i) {
        ClosedLoop cl;
        PointStatus why = PointStatus::kOk;
        const bool ok = ComputeClosedLoop(v, v, p, points[i], &cl, &why);
        EXPECT_EQ(ok, m.valid[i] == 1) << c.what << " " << control::ToString(p) << " point " << i;
        EXPECT_EQ(m.reason[i], static_cast<uint8_t>(why)) << c.what << " point " << i;
        if (!ok) continue;
        ++valid;
        // At exact calibration a valid point is stable, however ill-conditioned the rig.
        EXPECT_EQ(m.stable[i], 1) << c.what << " " << control::ToString(p) << " point " << i;
        EXPECT_TRUE(cl.M().allFinite()) << c.what << " " << control::ToString(p);
      }
      if (c.what == "coincident cameras") {
        EXPECT_EQ(valid, 0) << c.what << " " << control::ToString(p);
      }
    }
  }
}

}  // namespace
}  // namespace vergence::stability
