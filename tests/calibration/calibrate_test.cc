// Calibration accuracy on the paper-like rig (docs/method.md, "Accuracy required"), fixed
// seeds.
#include "vergence/calibration/calibrate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/calibration/simulate.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/calibration_report.h"
#include "vergence/util/error.h"

namespace vergence::calibration {
namespace {

constexpr double kMaxRotationErrorDeg = 0.08;  // docs/method.md "Accuracy required"
constexpr double kMaxCentreErrorM = 1.0e-3;

using testing::PaperRig;

// docs/method.md "Simulated logs": 300 samples in a 24 cm cube at the target, 0.3 px noise, 5 %
// glitches of 15-40 px, 5 % dropped.
SimulateOptions PaperLogOptions(uint64_t seed, int samples = 300) {
  SimulateOptions o;
  o.samples = samples;
  o.box_min = Eigen::Vector3d::Constant(-0.12);
  o.box_max = Eigen::Vector3d::Constant(0.12);
  o.noise_px = 0.3;
  o.outlier_fraction = 0.05;
  o.outlier_min_px = 15;
  o.outlier_max_px = 40;
  o.drop_fraction = 0.05;
  o.seed = seed;
  return o;
}

struct Errors {
  double rot_deg[2], centre_m[2];
  double Worst(bool rotation) const {
    return rotation ? std::max(rot_deg[0], rot_deg[1]) : std::max(centre_m[0], centre_m[1]);
  }
};

Errors ErrorsOf(const geometry::Rig& estimate, const geometry::Rig& truth) {
  Errors e;
  for (int i = 0; i < 2; ++i) {
    e.rot_deg[i] = RotationErrorDeg(estimate.cameras[i], truth.cameras[i]);
    e.centre_m[i] = CentreError(estimate.cameras[i], truth.cameras[i]);
  }
  return e;
}

TEST(Calibrate, PaperRigFromNominalMeetsTheIssuesAccuracy) {
  const geometry::Rig truth = PaperRig();
  const SimulatedLog sim = SimulateLog(truth, PaperLogOptions(42));
  const geometry::Rig nominal = PerturbRigRandomly(truth, 3.0, 0.03, 7);
  const Errors e0 = ErrorsOf(nominal, truth);
  const CalibrateSummary s = Calibrate(FromMotionLog(sim.log), &nominal, CalibrateOptions{});
  const Errors e = ErrorsOf(s.rig, truth);
  for (int i = 0; i < 2; ++i) {
    std::printf(
        "camera %d: start %.3f deg %.1f mm -> %.4f deg %.3f mm; rms %.3f px, %d used, %d "
        "rejected\n",
        i, e0.rot_deg[i], 1e3 * e0.centre_m[i], e.rot_deg[i], 1e3 * e.centre_m[i],
        s.cameras[i].rms_px, s.cameras[i].used, s.cameras[i].rejected);
    EXPECT_LE(e.rot_deg[i], kMaxRotationErrorDeg);
    EXPECT_LE(e.centre_m[i], kMaxCentreErrorM);
  }
  std::printf("iterations %d stages %d solve %.4f s total %.4f s, %s\n", s.iterations, s.stages,
              s.solve_seconds, s.total_seconds, s.termination.c_str());
  EXPECT_TRUE(s.converged);
  EXPECT_TRUE(s.covariance_ok);
}

// The data and start of the accuracy test, for the tests that vary one thing.
struct PaperCase {
  geometry::Rig truth = PaperRig();
  SimulatedLog sim;
  geometry::Rig nominal;
  PaperCase(uint64_t seed, int samples = 300)
      : sim(SimulateLog(truth, PaperLogOptions(seed, samples))),
        nominal(PerturbRigRandomly(truth, 3.0, 0.03, seed + 1000)) {}
};

TEST(Calibrate, CommittedLogMeetsTheAccuracy) {
  const std::string dir = std::string(VERGENCE_SOURCE_DIR) + "/data/calibration/";
  const geometry::Rig truth = io::ReadVergenceRig(dir + "paper_true.json").rig;
  const geometry::Rig nominal = io::ReadVergenceRig(dir + "paper_nominal.json").rig;
  const Errors e0 = ErrorsOf(nominal, truth);
  EXPECT_NEAR(e0.rot_deg[0], 3.0, 1e-6);
  EXPECT_NEAR(e0.centre_m[1], 0.03, 1e-9);
  const CalibrateSummary s =
      Calibrate(FromMotionLog(io::ReadMotions(dir + "paper_log.csv")), &nominal, {});
  const Errors e = ErrorsOf(s.rig, truth);
  EXPECT_LE(e.Worst(true), kMaxRotationErrorDeg);
  EXPECT_LE(e.Worst(false), kMaxCentreErrorM);
}

// The cells of the Markdown table row that starts with `| name |` (trimmed, the name first);
// empty when no row does.
std::vector<std::string> TableRow(const std::string& md, const std::string& name) {
  std::istringstream lines(md);
  std::vector<std::string> cells;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| " + name + " |", 0) != 0) continue;
    std::istringstream row(line.substr(1));
    for (std::string cell; std::getline(row, cell, '|');) {
      const size_t first = cell.find_first_not_of(' '), last = cell.find_last_not_of(' ');
      cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    }
    break;
  }
  return cells;
}

// "(x, y, z)" as three numbers.
Eigen::Vector3d Triple(const std::string& cell) {
  Eigen::Vector3d v;
  EXPECT_EQ(std::sscanf(cell.c_str(), "(%lf, %lf, %lf)", &v.x(), &v.y(), &v.z()), 3) << cell;
  return v;
}

// The table's numbers have the properties the log and the truth give them: every observation
// of a camera in the log is either used or rejected, at least the glitches the simulator added
// are rejected (and little else), the RMS of the inliers is what the pixel noise gives, and the
// error columns are the distances between the table's rig and the true one.
TEST(Calibrate, ResultTableNamesEveryCameraAndItsErrors) {
  const PaperCase pc(42);
  const SimulateOptions so = PaperLogOptions(42);
  const CalibrateSummary s = Calibrate(FromMotionLog(pc.sim.log), &pc.nominal, {});
  const std::string md = report::CalibrationResultMarkdown(s, &pc.truth);
  std::printf("%s", md.c_str());
  // The per-observation residual is a 2-D pixel error of noise σ per coordinate: its RMS is
  // σ √2, a little less for the degrees of freedom the fit takes.
  const double expected_rms = so.noise_px * std::sqrt(2.0);
  for (int i = 0; i < 2; ++i) {
    const geometry::Camera& truth = pc.truth.cameras[i];
    SCOPED_TRACE(truth.name);
    int observed = 0, glitches = 0;
    for (size_t k = 0; k < pc.sim.log.samples.size(); ++k) {
      observed += pc.sim.log.samples[k].pixels[i].has_value();
      glitches += pc.sim.glitch[k][i];
    }
    const std::vector<std::string> row = TableRow(md, truth.name);
    ASSERT_EQ(row.size(), 10u) << md;
    int used = -1, rejected = -1;
    ASSERT_EQ(std::sscanf(row[1].c_str(), "%d / %d", &used, &rejected), 2) << row[1];
    EXPECT_EQ(used + rejected, observed);
    EXPECT_GE(rejected, glitches);
    EXPECT_LE(rejected, glitches + 0.02 * observed);
    const double rms = std::stod(row[2]);
    EXPECT_GT(rms, 0.85 * expected_rms);
    EXPECT_LT(rms, 1.1 * expected_rms);
    EXPECT_LE((Triple(row[6]) - truth.c).cwiseAbs().maxCoeff(), 5e-5);  // printed to 0.1 mm
    const geometry::Camera& estimate = s.rig.cameras[i];
    EXPECT_LE((Triple(row[3]) - estimate.c).cwiseAbs().maxCoeff(), 5e-5);
    EXPECT_NEAR(std::stod(row[7]), RotationErrorDeg(estimate, truth), 5e-5);
    EXPECT_NEAR(std::stod(row[8]), 1e3 * (estimate.c - truth.c).norm(), 5e-4);
  }
  EXPECT_NE(md.find("Solver: CONVERGENCE"), std::string::npos);
}

TEST(Calibrate, RobustLossMattersOnTheSameData) {
  double worst_robust_rot = 0, worst_robust_c = 0, worst_plain_rot = 0, worst_plain_c = 0;
  for (uint64_t seed : {42, 43, 44}) {
    const PaperCase pc(seed);
    const CalibrationData data = FromMotionLog(pc.sim.log);
    const CalibrateSummary robust = Calibrate(data, &pc.nominal, CalibrateOptions{});
    CalibrateOptions plain_options;
    plain_options.loss = Loss::kNone;
    const CalibrateSummary plain = Calibrate(data, &pc.nominal, plain_options);
    const Errors r = ErrorsOf(robust.rig, pc.truth), p = ErrorsOf(plain.rig, pc.truth);
    std::printf("seed %d: robust %.4f deg %.3f mm, --loss none %.4f deg %.3f mm (rms %.2f px)\n",
                static_cast<int>(seed), r.Worst(true), 1e3 * r.Worst(false), p.Worst(true),
                1e3 * p.Worst(false), plain.cameras[0].rms_px);
    worst_robust_rot = std::max(worst_robust_rot, r.Worst(true));
    worst_robust_c = std::max(worst_robust_c, r.Worst(false));
    worst_plain_rot = std::max(worst_plain_rot, p.Worst(true));
    worst_plain_c = std::max(worst_plain_c, p.Worst(false));
    // Plain least squares keeps every glitch and reports it in its RMS.
    EXPECT_EQ(plain.cameras[0].rejected, 0);
    EXPECT_GT(plain.cameras[0].rms_px, 3 * robust.cameras[0].rms_px);
  }
  // Clearly worse: at least three times the error, and outside the required accuracy.
  EXPECT_GT(worst_plain_rot, 3 * worst_robust_rot);
  EXPECT_GT(worst_plain_c, 3 * worst_robust_c);
  EXPECT_GT(worst_plain_c, kMaxCentreErrorM);
}

TEST(Calibrate, ErrorShrinksAsSamplesGrow) {
  const int sizes[3] = {60, 300, 1500};
  double mean_c[3] = {0, 0, 0}, mean_r[3] = {0, 0, 0}, mean_sigma[3] = {0, 0, 0};
  constexpr int kSeeds = 6;
  for (int k = 0; k < 3; ++k) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const PaperCase pc(500 + seed, sizes[k]);
      const CalibrateSummary s =
          Calibrate(FromMotionLog(pc.sim.log), &pc.nominal, CalibrateOptions{});
      const Errors e = ErrorsOf(s.rig, pc.truth);
      mean_c[k] += (e.centre_m[0] + e.centre_m[1]) / (2 * kSeeds);
      mean_r[k] += (e.rot_deg[0] + e.rot_deg[1]) / (2 * kSeeds);
      mean_sigma[k] += s.cameras[0].std_centre_mm.norm() / kSeeds;
    }
    std::printf("%4d samples: mean centre error %.3f mm, rotation %.4f deg, |sigma_c| %.3f mm\n",
                sizes[k], 1e3 * mean_c[k], mean_r[k], mean_sigma[k]);
  }
  // Error ~ 1/sqrt(N): 5x the samples should give about 0.45x the error.
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(mean_c[k + 1], 0.7 * mean_c[k]);
    EXPECT_LT(mean_r[k + 1], 0.7 * mean_r[k]);
    EXPECT_LT(mean_sigma[k + 1], 0.6 * mean_sigma[k]);
  }
}

// True error in the parameterisation of the covariance: R_true = Exp(δ) R_est (δ about the
// estimated camera's axes), c_true - c_est in W.
Eigen::Matrix<double, 6, 1> TrueError(const geometry::Camera& est, const geometry::Camera& truth) {
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(truth.R * est.R.transpose()));
  Eigen::Matrix<double, 6, 1> e;
  e << aa.angle() * aa.axis(), truth.c - est.c;
  return e;
}

TEST(Calibrate, StandardDeviationsAreHonestOverFiftySeeds) {
  int within3 = 0, within1 = 0, total = 0;
  double worst_rot = 0, worst_c = 0;
  for (int seed = 0; seed < 50; ++seed) {
    const PaperCase pc(1000 + seed);
    const CalibrateSummary s =
        Calibrate(FromMotionLog(pc.sim.log), &pc.nominal, CalibrateOptions{});
    ASSERT_TRUE(s.covariance_ok);
    ASSERT_EQ(s.covariance.rows(), 12);
    const Errors e = ErrorsOf(s.rig, pc.truth);
    worst_rot = std::max(worst_rot, e.Worst(true));
    worst_c = std::max(worst_c, e.Worst(false));
    for (int i = 0; i < 2; ++i) {
      const Eigen::Matrix<double, 6, 1> err = TrueError(s.rig.cameras[i], pc.truth.cameras[i]);
      for (int k = 0; k < 6; ++k) {
        const double sigma = std::sqrt(s.covariance(6 * i + k, 6 * i + k));
        within3 += std::abs(err[k]) <= 3 * sigma;
        within1 += std::abs(err[k]) <= sigma;
        ++total;
      }
    }
  }
  const double f3 = static_cast<double>(within3) / total, f1 = static_cast<double>(within1) / total;
  std::printf(
      "%d parameter errors: %.1f%% within 3 sigma, %.1f%% within 1 sigma; worst %.4f deg "
      "%.3f mm\n",
      total, 100 * f3, 100 * f1, worst_rot, 1e3 * worst_c);
  EXPECT_GE(f3, 0.95);  // docs/method.md "Accuracy required"
  // Not honest by inflation either: a Gaussian has 68 % within 1 sigma.
  EXPECT_GT(f1, 0.55);
  EXPECT_LT(f1, 0.80);
  EXPECT_LE(worst_rot, kMaxRotationErrorDeg);
  EXPECT_LE(worst_c, kMaxCentreErrorM);
}

geometry::Rig IntrinsicsOnly(geometry::Rig rig) {
  for (geometry::Camera& c : rig.cameras) {
    c.has_extrinsics = false;
    c.R = Eigen::Matrix3d::Identity();
    c.c = Eigen::Vector3d::Zero();
  }
  return rig;
}

TEST(Calibrate, IntrinsicsOnlyInitReachesTheSameAccuracy) {
  const PaperCase pc(42);
  const geometry::Rig intrinsics = IntrinsicsOnly(pc.truth);
  const CalibrateSummary s = Calibrate(FromMotionLog(pc.sim.log), &intrinsics, CalibrateOptions{});
  const CalibrateSummary ref =
      Calibrate(FromMotionLog(pc.sim.log), &pc.nominal, CalibrateOptions{});
  const Errors e = ErrorsOf(s.rig, pc.truth);
  for (int i = 0; i < 2; ++i) {
    std::printf("camera %d from intrinsics only: %.4f deg %.3f mm (%s)\n", i, e.rot_deg[i],
                1e3 * e.centre_m[i], s.cameras[i].initialisation.c_str());
    EXPECT_EQ(s.cameras[i].initialisation, "pnp-ransac");
    EXPECT_LE(e.rot_deg[i], kMaxRotationErrorDeg);
    EXPECT_LE(e.centre_m[i], kMaxCentreErrorM);
    // Same minimum as from the nominal start.
    EXPECT_NEAR(CentreError(s.rig.cameras[i], ref.rig.cameras[i]), 0, 1e-6);
  }
}

TEST(Calibrate, WithoutInitDltThenEverythingRefined) {
  const PaperCase pc(42, 600);
  const CalibrateSummary s = Calibrate(FromMotionLog(pc.sim.log), nullptr, CalibrateOptions{});
  EXPECT_EQ(s.refine, Refine::kAll);
  ASSERT_TRUE(s.covariance_ok);
  ASSERT_EQ(s.covariance.rows(), 24);
  const Errors e = ErrorsOf(s.rig, pc.truth);
  for (int i = 0; i < 2; ++i) {
    const double df = s.rig.cameras[i].K(0, 0) - pc.truth.cameras[i].K(0, 0);
    std::printf("camera %d without init: %.4f deg %.3f mm, f error %.2f px, k1 %.4f, rms %.3f px\n",
                i, e.rot_deg[i], 1e3 * e.centre_m[i], df, s.rig.cameras[i].distortion[0],
                s.cameras[i].rms_px);
    EXPECT_EQ(s.cameras[i].initialisation, "dlt-ransac");
    EXPECT_LT(s.cameras[i].rms_px, 0.5);  // the model fits as well as with known intrinsics
    // Focal length and depth are nearly interchangeable over a 24 cm workspace at 0.9 m: the
    // accuracy is lower than with known intrinsics, and the reported sigma says so.
    EXPECT_LT(e.rot_deg[i], 1.0);
    EXPECT_LT(e.centre_m[i], 0.03);
    EXPECT_LT(std::abs(df), 30.0);
    const Eigen::Matrix<double, 6, 1> err = TrueError(s.rig.cameras[i], pc.truth.cameras[i]);
    const int off = i * 12;  // rx..cz, fx..v0, k1, k2 per camera
    for (int k = 3; k < 6; ++k)
      EXPECT_LE(std::abs(err[k]), 4 * std::sqrt(s.covariance(off + k, off + k)));
  }
}

TEST(Calibrate, RecoversTheToolPointWithOrientations) {
  const geometry::Rig truth = PaperRig();
  SimulateOptions o = PaperLogOptions(77);
  o.orientations = true;
  o.tool_offset = Eigen::Vector3d(0.02, -0.01, 0.12);
  const SimulatedLog sim = SimulateLog(truth, o);
  ASSERT_TRUE(sim.log.has_orientations);
  const geometry::Rig intrinsics = IntrinsicsOnly(truth);
  const geometry::Rig nominal = PerturbRigRandomly(truth, 3.0, 0.03, 9);
  for (const geometry::Rig* init : {&intrinsics, &nominal}) {
    const CalibrateSummary s = Calibrate(FromMotionLog(sim.log), init, CalibrateOptions{});
    ASSERT_TRUE(s.has_tool_points);
    const Eigen::Vector3d err = s.tool_points[0] - o.tool_offset;
    std::printf("tool point error %.3f %.3f %.3f mm (sigma %.3f %.3f %.3f mm)\n", 1e3 * err.x(),
                1e3 * err.y(), 1e3 * err.z(), 1e3 * s.tool_points_std[0].x(),
                1e3 * s.tool_points_std[0].y(), 1e3 * s.tool_points_std[0].z());
    EXPECT_LT(err.norm(), 1e-3);
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(err[k]), 4 * s.tool_points_std[0][k]);
    const Errors e = ErrorsOf(s.rig, truth);
    EXPECT_LE(e.Worst(true), kMaxRotationErrorDeg);
    EXPECT_LE(e.Worst(false), kMaxCentreErrorM);
    EXPECT_EQ(s.parameter_names.back(), "tool.z");
  }
}

TEST(Calibrate, OnePixelAccuracyOfThePaperRig) {
  // The paper: 0.9 mm lateral, 2.75 mm in depth, cameras 0.9 m away and 0.3 m apart
  // (Z/f = 0.94 mm, Z^2/(f B) = 2.8 mm).
  const OnePixelAccuracy a = PredictOnePixelAccuracy(PaperRig(), Eigen::Vector3d::Zero());
  ASSERT_TRUE(a.valid);
  EXPECT_NEAR(a.lateral_mm, 0.9, 0.1);
  EXPECT_NEAR(a.depth_mm, 2.75, 0.2);
}

TEST(Calibrate, HardErrorsNameTheProblem) {
  const PaperCase pc(42, 300);
  CalibrationData data = FromMotionLog(pc.sim.log);
  // Too few samples for a camera.
  CalibrationData few = data;
  few.observations.clear();
  int kept = 0;
  for (const CalibrationObservation& o : data.observations) {
    if (o.camera == 1 && ++kept > 5) continue;
    few.observations.push_back(o);
  }
  const std::string f = testing::InputErrorMessage([&] { Calibrate(few, &pc.nominal, {}); });
  EXPECT_NE(f.find("too few samples for camera 2 ('right'): 5 usable observations"),
            std::string::npos)
      << f;
  // Millimetres.
  CalibrationData mm = data;
  for (Eigen::Vector3d& p : mm.positions) p *= 1000;
  testing::ExpectInputError([&] { Calibrate(mm, &pc.nominal, {}); }, "look like millimetres");
  // Collinear positions.
  CalibrationData line = data;
  for (Eigen::Vector3d& p : line.positions) p = Eigen::Vector3d(0, 1, 0.5) * p.x();
  testing::ExpectInputError([&] { Calibrate(line, &pc.nominal, {}); }, "collinear");
  // Camera count.
  geometry::Rig one = pc.nominal;
  one.cameras.pop_back();
  const std::string m =
      testing::InputErrorMessage([&] { Calibrate(data, &one, {}, "nominal.json"); });
  EXPECT_NE(m.find("nominal.json"), std::string::npos) << m;
  EXPECT_NE(m.find("the rig has 1 camera but the log"), std::string::npos) << m;
  // Coplanar without intrinsics: the DLT cannot start.
  CalibrationData plane = data;
  for (Eigen::Vector3d& p : plane.positions) p.z() = 0;
  testing::ExpectInputError([&] { Calibrate(plane, nullptr, {}); }, "coplanar");
}

TEST(Calibrate, WarnsAboutPoorlyObservableMotions) {
  // A thin slab (2 mm deep, 6 cm wide) seen from 0.9 m: coplanar warning; a small field of
  // view does not separate the camera's lateral position from its rotation.
  const geometry::Rig truth = PaperRig();
  SimulateOptions o = PaperLogOptions(5, 40);
  o.box_min = Eigen::Vector3d(-0.001, -0.03, -0.03);
  o.box_max = Eigen::Vector3d(0.001, 0.03, 0.03);
  o.outlier_fraction = 0;
  const SimulatedLog sim = SimulateLog(truth, o);
  const geometry::Rig nominal = PerturbRigRandomly(truth, 1.0, 0.01, 3);
  const CalibrateSummary s = Calibrate(FromMotionLog(sim.log), &nominal, CalibrateOptions{});
  std::string all;
  for (const std::string& w : s.warnings) all += w + "\n";
  std::printf("%s", all.c_str());
  EXPECT_NE(all.find("nearly coplanar"), std::string::npos);
  EXPECT_NE(all.find("position along its x (image right) axis is poorly observable"),
            std::string::npos);
  EXPECT_NE(all.find("rotation about its y (image down) axis is poorly observable"),
            std::string::npos);
  EXPECT_NE(all.find("larger depth range"), std::string::npos);
  // A good log gives none.
  const PaperCase pc(42);
  EXPECT_TRUE(Calibrate(FromMotionLog(pc.sim.log), &pc.nominal, {}).warnings.empty());
}

TEST(Calibrate, NonConvergenceIsReported) {
  const PaperCase pc(42);
  CalibrateOptions o;
  o.max_iterations = 1;
  const CalibrateSummary s = Calibrate(FromMotionLog(pc.sim.log), &pc.nominal, o);
  EXPECT_FALSE(s.converged);
  bool found = false;
  for (const std::string& w : s.warnings)
    found = found || w.find("did not converge") != std::string::npos;
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace vergence::calibration
