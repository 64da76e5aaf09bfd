// The calibration planner (calibration/plan.h; docs/method.md, "Planning a calibration"): the
// predicted covariance against central-difference Jacobians of the pixel projection and against
// the spread of simulate + calibrate over seeds (Monte Carlo), D- and A-optimal plans against
// random subsets, the target search, the path, the plan file round trip and the bad inputs.
#include "vergence/planning/plan.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/camera.h"
#include "vergence/io/motions_csv.h"
#include "vergence/util/units.h"

namespace vergence::planning {
namespace {

using namespace calibration;

using testing::ExpectInputError;
using testing::PaperRig;

constexpr double kNoisePx = 0.3;
constexpr double kCovarianceRelTol = 1e-4;  // analytic against central differences
constexpr double kMonteCarloTol = 0.25;     // the brief: within ~20–30 % over seeds
constexpr double kRoundTripTol = 1e-9;      // 9 digits after the point

CandidateOptions Box(int count, bool orientations = false) {
  CandidateOptions c;
  c.count = count;
  c.orientations = orientations;
  c.tool_offset = Eigen::Vector3d(0.02, -0.01, 0.12);
  c.seed = 3;
  return c;
}

PlanOptions Options(int poses, bool orientations = false) {
  PlanOptions o;
  o.poses = poses;
  o.noise_px = kNoisePx;
  o.orientations = orientations;
  o.tool_offset = Eigen::Vector3d(0.02, -0.01, 0.12);
  o.threads = 1;
  return o;
}

// The information of the poses from central differences of geometry::ProjectPixel, in the
// covariance's parameters (rx, ry, rz with R = Exp(δ) R̂; cx, cy, cz; tool), SI units.
Eigen::MatrixXd NumericalInformation(const geometry::Rig& rig, const std::vector<PlanPose>& poses,
                                     const PlanOptions& o) {
  const int nc = static_cast<int>(rig.cameras.size());
  const int n = 6 * nc + (o.orientations ? 3 : 0);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n, n);
  const double h = 1e-6;
  for (const PlanPose& p : poses) {
    for (int i = 0; i < nc; ++i) {
      const auto project = [&](const Eigen::VectorXd& d) {
        geometry::Camera cam = rig.cameras[i];
        const Eigen::Vector3d dr = d.segment<3>(6 * i);
        if (dr.norm() > 0) cam.R = Eigen::AngleAxisd(dr.norm(), dr.normalized()) * cam.R;
        cam.c += d.segment<3>(6 * i + 3);
        Eigen::Vector3d tool = o.tool_offset;
        if (o.orientations) tool += d.tail<3>();
        const Eigen::Vector3d r =
            o.orientations ? Eigen::Vector3d(p.position + p.orientation * tool) : p.position;
        return *geometry::ProjectPixel(cam, r);
      };
      const Eigen::Vector3d r0 =
          o.orientations ? Eigen::Vector3d(p.position + p.orientation * o.tool_offset) : p.position;
      if (!geometry::IsVisible(rig.cameras[i], r0, o.image_margin_px)) continue;
      Eigen::MatrixXd J(2, n);
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
        d[j] = h;
        const Eigen::Vector2d up = project(d);
        d[j] = -h;
        J.col(j) = (up - project(d)) / (2 * h);
      }
      F += J.transpose() * J / (o.noise_px * o.noise_px);
    }
  }
  return F;
}

std::vector<PlanPose> RandomSubset(const std::vector<PlanPose>& all, int k, std::mt19937_64& rng) {
  std::vector<int> idx(all.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), rng);
  std::vector<PlanPose> out;
  for (int j = 0; j < k; ++j) out.push_back(all[idx[j]]);
  return out;
}

// The poses every camera of `rig` sees (the planner's default constraint).
std::vector<PlanPose> SeenByAll(const geometry::Rig& rig, const std::vector<PlanPose>& poses,
                                const PlanOptions& o) {
  std::vector<PlanPose> out;
  for (const PlanPose& p : poses) {
    const Eigen::Vector3d r =
        o.orientations ? Eigen::Vector3d(p.position + p.orientation * o.tool_offset) : p.position;
    bool all = true;
    for (const geometry::Camera& cam : rig.cameras) all = all && geometry::IsVisible(cam, r);
    if (all) out.push_back(p);
  }
  return out;
}

TEST(PlanCalibration, PredictedCovarianceIsTheInverseOfTheNumericalInformation) {
  const geometry::Rig rig = PaperRig();
  for (bool oriented : {false, true}) {
    const PlanOptions o = Options(8, oriented);
    std::vector<PlanPose> poses = SampleCandidates(Box(10, oriented));
    const PlanPrediction p = PredictPlan(rig, poses, o);
    ASSERT_TRUE(p.determined);
    ASSERT_EQ(p.parameter_names.size(), oriented ? 15u : 12u);
    EXPECT_EQ(p.parameter_names[3], "left.cx");
    const Eigen::MatrixXd cov = NumericalInformation(rig, poses, o).inverse();
    for (int j = 0; j < cov.rows(); ++j) {
      EXPECT_NEAR(p.Sigma(j), std::sqrt(cov(j, j)), kCovarianceRelTol * std::sqrt(cov(j, j)))
          << p.parameter_names[j] << (oriented ? " (orientations)" : "");
    }
  }
}

TEST(PlanCalibration, DOptimalPlanHasALargerLogDetThanRandomSubsets) {
  const geometry::Rig rig = PaperRig();
  const std::vector<PlanPose> candidates = SampleCandidates(Box(2000));
  const PlanOptions o = Options(12);
  const CalibrationPlan plan = PlanCalibration(rig, candidates, o);
  ASSERT_EQ(plan.poses.size(), 12u);
  EXPECT_NEAR(plan.criterion_value, plan.prediction.log_det, 1e-9);
  // The same poses predicted from scratch.
  EXPECT_NEAR(PredictPlan(rig, plan.poses, o).log_det, plan.prediction.log_det, 1e-9);
  const std::vector<PlanPose> usable = SeenByAll(rig, candidates, o);
  std::mt19937_64 rng(5);
  double best_random = -INFINITY, best_trace = INFINITY;
  for (int k = 0; k < 200; ++k) {
    const PlanPrediction r = PredictPlan(rig, RandomSubset(usable, 12, rng), o);
    if (!r.determined) continue;
    best_random = std::max(best_random, r.log_det);
    best_trace = std::min(best_trace, r.centre_trace_mm2);
  }
  EXPECT_GT(plan.prediction.log_det, best_random);
  // A-optimal: a smaller sum of centre variances than the D-optimal plan and every random one.
  PlanOptions a = o;
  a.criterion = PlanCriterion::kAOptimal;
  const CalibrationPlan aplan = PlanCalibration(rig, candidates, a);
  EXPECT_NEAR(aplan.criterion_value, aplan.prediction.centre_trace_mm2, 1e-12);
  EXPECT_LE(aplan.prediction.centre_trace_mm2, plan.prediction.centre_trace_mm2);
  EXPECT_LT(aplan.prediction.centre_trace_mm2, best_trace);
}

// The predicted σ against the spread of the errors of simulate-log + calibrate over seeds, at
// exactly the planned poses (no glitches, so that the prediction's model is the simulation's).
TEST(PlanCalibration, PredictedSigmaAgreesWithCalibrateOverSeeds) {
  const geometry::Rig truth = PaperRig();
  for (bool oriented : {false, true}) {
    const PlanOptions o = Options(oriented ? 10 : 12, oriented);
    const CalibrationPlan plan = PlanCalibration(truth, SampleCandidates(Box(1500, oriented)), o);
    io::MotionLog plan_log;
    plan_log.has_orientations = oriented;
    for (const PlanPose& p : plan.poses) {
      io::MotionSample s;
      s.position = p.position;
      s.orientation = p.orientation;
      plan_log.samples.push_back(s);
    }
    const int n = static_cast<int>(plan.prediction.parameter_names.size());
    const int seeds = 40;
    Eigen::VectorXd sum2 = Eigen::VectorXd::Zero(n);
    int ok = 0;
    for (int seed = 0; seed < seeds; ++seed) {
      SimulateOptions so;
      so.plan = &plan_log;
      so.noise_px = kNoisePx;
      so.tool_offset = o.tool_offset;
      so.seed = 100 + seed;
      const SimulatedLog sim = SimulateLog(truth, so);
      const geometry::Rig init = PerturbRigRandomly(truth, 1.0, 0.01, 900 + seed);
      CalibrateOptions co;
      co.covariance = false;
      const CalibrateSummary s = Calibrate(FromMotionLog(sim.log), &init, co);
      Eigen::VectorXd e(n);
      for (int i = 0; i < 2; ++i) {
        const Eigen::AngleAxisd d(
            Eigen::Matrix3d(s.rig.cameras[i].R * truth.cameras[i].R.transpose()));
        e.segment<3>(6 * i) = d.angle() * d.axis();
        e.segment<3>(6 * i + 3) = s.rig.cameras[i].c - truth.cameras[i].c;
      }
      if (oriented) e.tail<3>() = s.tool_points[0] - o.tool_offset;
      sum2 += e.cwiseAbs2();
      ++ok;
    }
    ASSERT_EQ(ok, seeds);
    double ratio2 = 0;
    for (int j = 0; j < n; ++j) {
      const double spread = std::sqrt(sum2[j] / seeds);
      const double ratio = spread / plan.prediction.Sigma(j);
      // One parameter over 40 seeds: the spread's relative error is about 11 %.
      EXPECT_NEAR(ratio, 1.0, 0.45) << plan.prediction.parameter_names[j];
      ratio2 += ratio * ratio / n;
    }
    EXPECT_NEAR(std::sqrt(ratio2), 1.0, kMonteCarloTol) << (oriented ? "orientations" : "");
  }
}

TEST(PlanCalibration, TargetGivesTheSmallestNThatMeetsIt) {
  const geometry::Rig rig = PaperRig();
  const std::vector<PlanPose> candidates = SampleCandidates(Box(1000));
  PlanOptions o = Options(60);
  o.target_std_m = 0.4e-3;
  const CalibrationPlan plan = PlanCalibration(rig, candidates, o);
  ASSERT_TRUE(plan.target_met);
  const int n = static_cast<int>(plan.poses.size());
  EXPECT_GT(plan.target_inflation, 1.0);
  EXPECT_LE(plan.prediction.max_centre_std_m * plan.target_inflation, o.target_std_m);
  // N − 1 poses (the most allowed) do not meet it.
  PlanOptions fewer = o;
  fewer.poses = n - 1;
  EXPECT_FALSE(PlanCalibration(rig, candidates, fewer).target_met) << n - 1 << " poses meet it";
  // A rotation target: every rx, ry, rz within it.
  PlanOptions rot = Options(60);
  rot.target_rot_rad = 0.03 * util::kDegToRad;
  const CalibrationPlan rplan = PlanCalibration(rig, candidates, rot);
  ASSERT_TRUE(rplan.target_met);
  double worst = 0;
  for (int j : {0, 1, 2, 6, 7, 8}) worst = std::max(worst, rplan.prediction.Sigma(j));
  EXPECT_DOUBLE_EQ(worst, rplan.prediction.max_rotation_std_rad);
  EXPECT_LE(worst * rplan.target_inflation, rot.target_rot_rad);
  rot.poses = static_cast<int>(rplan.poses.size()) - 1;
  EXPECT_FALSE(PlanCalibration(rig, candidates, rot).target_met);
  // Too few poses allowed: not met, said so.
  PlanOptions few = o;
  few.poses = 6;
  few.target_std_m = 0.01e-3;
  const CalibrationPlan miss = PlanCalibration(rig, candidates, few);
  EXPECT_FALSE(miss.target_met);
  ASSERT_FALSE(miss.warnings.empty());
}

TEST(PlanCalibration, EveryPoseIsVisibleWithTheMargin) {
  const geometry::Rig rig = PaperRig();
  CandidateOptions c = Box(2000);
  c.box_min = Eigen::Vector3d(-0.3, -0.3, -0.2);
  c.box_max = Eigen::Vector3d(0.3, 0.3, 0.2);  // wider than the images
  PlanOptions o = Options(15);
  o.image_margin_px = 40;
  const CalibrationPlan plan = PlanCalibration(rig, SampleCandidates(c), o);
  EXPECT_LT(plan.usable, plan.candidates);
  for (const PlanPose& p : plan.poses) {
    for (const geometry::Camera& cam : rig.cameras) {
      EXPECT_TRUE(geometry::IsVisible(cam, p.position, 40.0));
    }
  }
}

TEST(PlanCalibration, ShortPathIsNoLongerThanNearestNeighbourAndExactOnALine) {
  std::vector<Eigen::Vector3d> line;
  for (int k : {5, 1, 9, 3, 0, 7, 2, 8, 6, 4}) line.emplace_back(0.1 * k, 0, 0);
  double len = 0, nn = 0;
  const std::vector<int> order = ShortPath(line, &len, &nn);
  EXPECT_NEAR(len, 0.9, 1e-12);
  EXPECT_NEAR(PathLength(line, order), len, 1e-12);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> cloud(40);
  for (auto& p : cloud) p = Eigen::Vector3d{u(rng), u(rng), u(rng)};
  const std::vector<int> o2 = ShortPath(cloud, &len, &nn);
  EXPECT_LE(len, nn + 1e-12);
  std::vector<int> sorted = o2;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < 40; ++k) EXPECT_EQ(sorted[k], k);  // a permutation
}

TEST(PlanCalibration, PlanFileRoundTrips) {
  const geometry::Rig rig = PaperRig();
  for (bool oriented : {false, true}) {
    const CalibrationPlan plan =
        PlanCalibration(rig, SampleCandidates(Box(300, oriented)), Options(8, oriented));
    const std::string csv = PlanToCsv(plan, oriented, {"a comment"});
    EXPECT_EQ(csv.rfind("# a comment\n", 0), 0u);
    EXPECT_NE(csv.find(oriented ? "\nx,y,z,qw,qx,qy,qz\n" : "\nx,y,z\n"), std::string::npos);
    io::MotionReadOptions ro;
    ro.require_pixels = false;
    const io::MotionLog log = io::ParseMotions(csv, "plan.csv", ro);
    ASSERT_EQ(log.samples.size(), plan.poses.size());
    EXPECT_EQ(log.has_orientations, oriented);
    for (size_t k = 0; k < plan.poses.size(); ++k) {
      EXPECT_LT((log.samples[k].position - plan.poses[k].position).norm(), kRoundTripTol);
      if (oriented) {
        EXPECT_LT(log.samples[k].orientation.angularDistance(plan.poses[k].orientation), 1e-8);
      }
    }
  }
}

// The box's 3 x 3 x 3 lattice comes first (in up to 8 tilts with orientations), then the same
// uniform samples as without it; with it the planner does at least as well on its criterion.
TEST(PlanCalibration, TheBoxLatticeComesBeforeTheUniformCandidates) {
  for (bool oriented : {false, true}) {
    CandidateOptions c = Box(300, oriented);
    c.lattice = true;
    const std::vector<PlanPose> with = SampleCandidates(c);
    const size_t lattice = oriented ? 27u * 8 : 27u;
    ASSERT_EQ(with.size(), lattice + 300);
    int corners = 0;
    for (size_t i = 0; i < lattice; ++i) {
      // The tracked point: the position itself without orientations, x + Q p with them.
      const Eigen::Vector3d r =
          oriented ? Eigen::Vector3d(with[i].position + with[i].orientation * c.tool_offset)
                   : with[i].position;
      int extremes = 0;
      for (int k = 0; k < 3; ++k) {
        const double t = (r[k] - c.box_min[k]) / (c.box_max[k] - c.box_min[k]);
        EXPECT_NEAR(t * 2, std::round(t * 2), 1e-12) << i;  // 0, 1/2 or 1 of the side
        extremes += std::abs(t - 0.5) > 0.25;
      }
      corners += extremes == 3;
    }
    EXPECT_EQ(corners, oriented ? 64 : 8);
    if (oriented) continue;
    c.lattice = false;
    const std::vector<PlanPose> without = SampleCandidates(c);
    for (size_t i = 0; i < without.size(); ++i) {
      EXPECT_EQ(with[lattice + i].position, without[i].position) << i;
    }
    const geometry::Rig rig = PaperRig();
    const PlanOptions o = Options(12);
    EXPECT_GE(PlanCalibration(rig, with, o).criterion_value,
              PlanCalibration(rig, without, o).criterion_value);
  }
}

// Refinement (plan.h, "Refinement") within the box the candidates came from.
PlanOptions Refining(int poses, const CandidateOptions& region) {
  PlanOptions o = Options(poses, region.orientations);
  o.refine = true;
  o.refine_region = region;
  return o;
}

// Whether the criterion value `a` is at least as good as `b` (D: larger log det; A, MV: smaller).
bool AtLeastAsGood(PlanCriterion c, double a, double b) {
  return c == PlanCriterion::kDOptimal ? a >= b - 1e-12 : a <= b + 1e-12;
}

// The tracked point of a planned pose.
Eigen::Vector3d Tracked(const PlanPose& p, const PlanOptions& o) {
  return o.orientations ? Eigen::Vector3d(p.position + p.orientation * o.tool_offset) : p.position;
}

// Every refined pose inside the box (and the tilt range), seen by every camera with the margin
// (ProjectPixel: in front), every camera seeing enough; the criterion at least the unrefined
// plan's of the same N, which is the --no-refine plan itself; deterministic.
TEST(PlanCalibration, RefinementImprovesTheCriterionAndKeepsEveryConstraint) {
  const geometry::Rig rig = PaperRig();
  for (bool oriented : {false, true}) {
    CandidateOptions c = Box(400, oriented);
    c.box_min = Eigen::Vector3d(-0.3, -0.3, -0.2);
    c.box_max = Eigen::Vector3d(0.3, 0.3, 0.2);  // wider than the images: visibility binds
    c.max_tilt_deg = 25;
    const std::vector<PlanPose> candidates = SampleCandidates(c);
    for (PlanCriterion crit :
         {PlanCriterion::kDOptimal, PlanCriterion::kAOptimal, PlanCriterion::kMvOptimal}) {
      if (oriented && crit == PlanCriterion::kMvOptimal) continue;  // time
      SCOPED_TRACE(ToString(crit) + (oriented ? ", oriented" : ""));
      PlanOptions o = Refining(14, c);
      o.criterion = crit;
      o.image_margin_px = 40;
      const CalibrationPlan plan = PlanCalibration(rig, candidates, o);
      ASSERT_TRUE(plan.refined);
      EXPECT_GT(plan.moved_poses, 0);
      PlanOptions off = o;
      off.refine = false;
      const CalibrationPlan discrete = PlanCalibration(rig, candidates, off);
      EXPECT_FALSE(discrete.refined);
      EXPECT_EQ(discrete.moved_poses, 0);
      EXPECT_DOUBLE_EQ(plan.criterion_value_unrefined, discrete.criterion_value);
      EXPECT_TRUE(AtLeastAsGood(crit, plan.criterion_value, discrete.criterion_value))
          << plan.criterion_value << " against " << discrete.criterion_value;
      if (crit == PlanCriterion::kDOptimal) {
        EXPECT_GT(plan.criterion_value, discrete.criterion_value + 0.1);
      }
      // The unrefined plan's poses are its candidates.
      for (size_t k = 0; k < discrete.poses.size(); ++k) {
        EXPECT_EQ(discrete.poses[k].position, candidates[discrete.chosen[k]].position);
      }
      // The prediction is the refined poses' own.
      EXPECT_NEAR(PredictPlan(rig, plan.poses, o).log_det, plan.prediction.log_det, 1e-9);
      std::vector<int> views(rig.cameras.size(), 0);
      for (const PlanPose& p : plan.poses) {
        const Eigen::Vector3d r = Tracked(p, o);
        for (int k = 0; k < 3; ++k) {
          EXPECT_GE(r[k], c.box_min[k] - 1e-12);
          EXPECT_LE(r[k], c.box_max[k] + 1e-12);
        }
        if (oriented) {
          EXPECT_LE(p.orientation.angularDistance(c.base_orientation),
                    c.max_tilt_deg * util::kDegToRad + 1e-9);
        } else {
          EXPECT_EQ(p.orientation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
        }
        for (size_t i = 0; i < rig.cameras.size(); ++i) {
          EXPECT_TRUE(geometry::IsVisible(rig.cameras[i], r, o.image_margin_px));
          EXPECT_GT((rig.cameras[i].R * (r - rig.cameras[i].c)).z(), 0);
          ++views[i];
        }
      }
      for (int v : views) EXPECT_GE(v, o.min_views_per_camera);
      // Deterministic.
      const CalibrationPlan again = PlanCalibration(rig, candidates, o);
      ASSERT_EQ(again.poses.size(), plan.poses.size());
      for (size_t k = 0; k < plan.poses.size(); ++k) {
        EXPECT_EQ(again.poses[k].position, plan.poses[k].position);
        EXPECT_EQ(again.poses[k].orientation.coeffs(), plan.poses[k].orientation.coeffs());
      }
    }
  }
}

// With --min-cameras 1 a refined pose may leave one camera's image but stays in another's, and
// every camera keeps its 6 views.
TEST(PlanCalibration, RefinementKeepsOneCameraAndTheViewsPerCamera) {
  const geometry::Rig rig = PaperRig();
  CandidateOptions c = Box(1000);
  c.box_min = Eigen::Vector3d(-0.4, -0.4, -0.3);
  c.box_max = Eigen::Vector3d(0.4, 0.4, 0.3);
  const std::vector<PlanPose> candidates = SampleCandidates(c);
  for (PlanCriterion crit :
       {PlanCriterion::kDOptimal, PlanCriterion::kAOptimal, PlanCriterion::kMvOptimal}) {
    SCOPED_TRACE(ToString(crit));
    PlanOptions o = Refining(14, c);
    o.criterion = crit;
    o.min_cameras = 1;
    o.min_views_per_camera = 12;  // of 14: binds, most poses must stay in both images
    o.image_margin_px = 30;
    const CalibrationPlan plan = PlanCalibration(rig, candidates, o);
    ASSERT_TRUE(plan.refined);
    EXPECT_TRUE(AtLeastAsGood(crit, plan.criterion_value, plan.criterion_value_unrefined));
    std::vector<int> views(rig.cameras.size(), 0);
    for (const PlanPose& p : plan.poses) {
      int seen = 0;
      for (size_t i = 0; i < rig.cameras.size(); ++i) {
        const bool v = geometry::IsVisible(rig.cameras[i], p.position, o.image_margin_px);
        seen += v;
        views[i] += v;
      }
      EXPECT_GE(seen, 1);
    }
    for (size_t i = 0; i < views.size(); ++i) {
      EXPECT_GE(views[i], o.min_views_per_camera);
      EXPECT_EQ(views[i], plan.prediction.views[i]);
    }
  }
}

// Uniform candidates never lie on the box's faces (the nearest of a few hundred is millimetres
// inside); refined D-optimal poses go onto them, to the corners, and replicate there.
TEST(PlanCalibration, RefinementMovesPosesOntoTheBoxFaces) {
  const geometry::Rig rig = PaperRig();
  const CandidateOptions c = Box(300);
  const std::vector<PlanPose> candidates = SampleCandidates(c);
  const auto on_faces = [&](const PlanPose& p) {
    int faces = 0;
    for (int k = 0; k < 3; ++k)
      faces += p.position[k] == c.box_min[k] || p.position[k] == c.box_max[k];
    return faces;
  };
  PlanOptions o = Refining(16, c);
  PlanOptions off = o;
  off.refine = false;
  const CalibrationPlan discrete = PlanCalibration(rig, candidates, off);
  for (const PlanPose& p : discrete.poses) EXPECT_EQ(on_faces(p), 0);
  EXPECT_EQ(discrete.coincident_poses, 0);
  const CalibrationPlan plan = PlanCalibration(rig, candidates, o);
  int on_face = 0, corners = 0;
  for (const PlanPose& p : plan.poses) {
    on_face += on_faces(p) >= 1;
    corners += on_faces(p) == 3;
  }
  EXPECT_GE(on_face, 12) << "of 16";
  EXPECT_GE(corners, 8);
  EXPECT_GT(plan.coincident_poses, 0);  // replication at the corners, counted
  EXPECT_LE(plan.coincident_poses, 16);
}

// With a target the search checks the refined plans: the refined plan meets it by its own
// prediction, with no more poses than the discrete one.
TEST(PlanCalibration, RefinedTargetIsCheckedOnTheRefinedPoses) {
  const geometry::Rig rig = PaperRig();
  const CandidateOptions c = Box(1000);
  const std::vector<PlanPose> candidates = SampleCandidates(c);
  PlanOptions o = Refining(60, c);
  o.target_std_m = 0.4e-3;
  const CalibrationPlan plan = PlanCalibration(rig, candidates, o);
  ASSERT_TRUE(plan.target_met);
  ASSERT_TRUE(plan.refined);
  const PlanPrediction own = PredictPlan(rig, plan.poses, o);
  EXPECT_LE(own.max_centre_std_m * plan.target_inflation, o.target_std_m);
  PlanOptions off = o;
  off.refine = false;
  const CalibrationPlan discrete = PlanCalibration(rig, candidates, off);
  ASSERT_TRUE(discrete.target_met);
  EXPECT_LE(plan.poses.size(), discrete.poses.size());
  PlanOptions fewer = o;
  fewer.poses = static_cast<int>(plan.poses.size()) - 1;
  EXPECT_FALSE(PlanCalibration(rig, candidates, fewer).target_met);
}

TEST(PlanCalibration, BadInputIsRefusedWithTheFieldNamed) {
  const geometry::Rig rig = PaperRig();
  CandidateOptions flat = Box(100);
  flat.box_max.z() = flat.box_min.z();
  ExpectInputError([&] { SampleCandidates(flat); }, "box: empty along z");
  const std::vector<PlanPose> c = SampleCandidates(Box(300));
  ExpectInputError([&] { PlanCalibration(rig, c, Options(4)); }, "below the 6 poses");
  ExpectInputError([&] { ParsePlanCriterion("e-optimal"); }, "criterion: expected");
  ExpectInputError([&] { PlanCalibration(rig, {}, Options(8)); }, "candidates: none");
  // Orientations planned but never tilted: the tool offset is undetermined.
  PlanOptions o = Options(8, true);
  ExpectInputError([&] { PlanCalibration(rig, c, o); }, "the tool offset needs tilted");
  geometry::Rig no_pose = rig;
  no_pose.cameras[1].has_extrinsics = false;
  ExpectInputError([&] { PlanCalibration(no_pose, c, Options(8)); }, "needs K, R and c");
  PlanOptions refine = Options(8);
  refine.refine = true;
  refine.refine_last_step = 0;
  ExpectInputError([&] { PlanCalibration(rig, c, refine); }, "refine: the last step");
}

}  // namespace
}  // namespace vergence::planning
