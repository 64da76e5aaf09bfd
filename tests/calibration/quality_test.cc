// The quality analysis of a calibration (calibration/quality.h; docs/method.md, "Calibration
// quality") and the refusal of degenerate logs (calibrate.h): held-out errors that name a
// planted bad pose and no other, a bootstrap spread that agrees with the covariance σ on a
// well-modelled log, observability that names a constructed weak direction (and agrees with
// the covariance), the coverage of the σ over seeds, the degenerate motions refused with the
// parameter named, the solver's glog lines turned into warnings, the memory pre-check.
#include "vergence/calibration/quality.h"

#include <glog/logging.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/calibration/solver_log.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/units.h"

namespace vergence::calibration {
namespace {

using testing::PaperRig;

constexpr double kBadPosePx = 4.0;         // the planted error ("several px")
constexpr double kSpreadAgreement = 0.30;  // target: bootstrap spread within 30 % of σ
constexpr double kCoverage3Sigma = 0.99;   // target: truth within 3σ for >= 99 %
constexpr double kSigmaRelTol = 1e-6;      // observability against the covariance

// No glitches, no drops, 0.3 px noise; with orientations a 12 cm tool offset.
SimulateOptions CleanLog(uint64_t seed, int samples, bool orientations) {
  SimulateOptions o;
  o.samples = samples;
  o.noise_px = 0.3;
  o.seed = seed;
  o.orientations = orientations;
  o.tool_offset = Eigen::Vector3d(0.02, -0.01, 0.12);
  return o;
}

struct Case {
  geometry::Rig truth = PaperRig();
  geometry::Rig nominal;
  SimulatedLog sim;
  CalibrationData data;
  explicit Case(const SimulateOptions& o)
      : nominal(PerturbRigRandomly(truth, 2.0, 0.02, o.seed + 500)),
        sim(SimulateLog(truth, o)),
        data(FromMotionLog(sim.log)) {}
};

// Moves the observation of `sample` in `camera` by `du` pixels along u.
void Corrupt(CalibrationData* data, int sample, int camera, double du) {
  for (CalibrationObservation& o : data->observations) {
    if (o.sample == sample && o.camera == camera) o.uv.x() += du;
  }
}

QualityOptions Loo() {
  QualityOptions q;
  q.holdout.kind = HoldoutSpec::Kind::kLeaveOneOut;
  q.bootstrap = 0;
  return q;
}

TEST(QualityHeldOut, NamesAPlantedBadPoseAndNoOther) {
  Case c(CleanLog(11, 80, false));
  Corrupt(&c.data, 13, 1, kBadPosePx);  // pose 14 (1-based), camera "right"
  // Rejected by the robust solve (4 px > 5σ̂) or kept (a lax outlier threshold): both named.
  for (double outlier_sigmas : {5.0, 30.0}) {
    CalibrateOptions co;
    co.outlier_sigmas = outlier_sigmas;
    const CalibrateSummary s = Calibrate(c.data, &c.nominal, co);
    for (const QualityOptions& qo : {Loo(), [] {
                                       QualityOptions k = Loo();
                                       k.holdout = ParseHoldout("kfold:5");
                                       return k;
                                     }()}) {
      const HeldOutResult h = HeldOutErrors(c.data, s, qo);
      EXPECT_EQ(h.folds, qo.holdout.kind == HoldoutSpec::Kind::kKFold ? 5 : 80);
      EXPECT_EQ(h.failed, 0);
      ASSERT_EQ(h.flagged.size(), 1u) << (h.flagged.size() > 1 ? h.flagged[1].message : "");
      const FlaggedPose& f = h.flagged[0];
      EXPECT_EQ(f.pose, 14);
      EXPECT_EQ(f.camera, 1);
      EXPECT_NEAR(f.error_px, kBadPosePx, 0.5);
      EXPECT_EQ(f.rejected, outlier_sigmas == 5.0);
      EXPECT_NE(f.message.find("pose 14 disagrees with the others in right by"), std::string::npos)
          << f.message;
      EXPECT_NE(f.message.find("a bad detection or a wrong robot pose"), std::string::npos);
      // Predicting a pose not fitted is harder than fitting it: held-out RMS ≥ training RMS,
      // and with 80 poses for 6 parameters per camera not by much.
      for (const HeldOutCamera& cam : h.cameras) {
        EXPECT_GE(cam.held_out_rms_px, cam.training_rms_px);
        EXPECT_LT(cam.held_out_rms_px, 1.25 * cam.training_rms_px) << cam.name;
      }
    }
    if (outlier_sigmas == 30.0) {
      // A pose the solve kept is a warning of the whole analysis.
      const CalibrationQuality q = AnalyseQuality(c.data, s, Loo());
      ASSERT_FALSE(q.warnings.empty());
      EXPECT_NE(q.warnings[0].find("pose 14 disagrees"), std::string::npos) << q.warnings[0];
    }
  }
  // The clean log names nobody.
  const Case clean(CleanLog(11, 80, false));
  const CalibrateSummary s = Calibrate(clean.data, &clean.nominal, {});
  EXPECT_TRUE(HeldOutErrors(clean.data, s, Loo()).flagged.empty());
}

TEST(QualityBootstrap, SpreadAgreesWithTheCovarianceOnAWellModelledLog) {
  const Case c(CleanLog(3, 150, true));
  const CalibrateSummary s = Calibrate(c.data, &c.nominal, {});
  QualityOptions qo;
  qo.holdout.kind = HoldoutSpec::Kind::kNone;
  const BootstrapResult b = BootstrapSpread(c.data, s, qo);
  EXPECT_EQ(b.resamples, 200);
  EXPECT_EQ(b.failed, 0);
  ASSERT_EQ(b.parameters.size(), 15u);
  std::printf("bootstrap spread / sigma: mean %.3f median %.3f\n", b.mean_ratio, b.median_ratio);
  EXPECT_NEAR(b.mean_ratio, 1.0, kSpreadAgreement);
  for (const SpreadParameter& p : b.parameters) {
    EXPECT_FALSE(p.flagged) << p.name;
    EXPECT_GT(p.ratio, 0.6) << p.name;
    EXPECT_LT(p.ratio, 1.5) << p.name;
  }
  EXPECT_EQ(b.parameters[3].name, "left.cx");
  EXPECT_EQ(b.parameters[3].unit, "mm");
  EXPECT_NEAR(b.parameters[3].sigma, s.cameras[0].std_centre_mm.x(), 1e-9);
  // Deterministic for the seed; another seed, another draw.
  EXPECT_EQ(BootstrapSpread(c.data, s, qo).mean_ratio, b.mean_ratio);
  qo.bootstrap_seed = 2;
  EXPECT_NE(BootstrapSpread(c.data, s, qo).mean_ratio, b.mean_ratio);
}

// A plan whose tool turns freely about its z axis but tilts about x and y by at most
// `tilt_deg`: the offset along tool z is weakly separated from the camera positions.
io::MotionLog TurnsAboutZPlan(int samples, double tilt_deg, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  io::MotionLog plan;
  plan.has_orientations = true;
  for (int k = 0; k < samples; ++k) {
    io::MotionSample m;
    m.position = 0.12 * Eigen::Vector3d{u(rng), u(rng), u(rng)};
    m.orientation =
        Eigen::AngleAxisd(util::kDegToRad * 60 * u(rng), Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(util::kDegToRad * tilt_deg * u(rng), Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(util::kDegToRad * tilt_deg * u(rng), Eigen::Vector3d::UnitY());
    plan.samples.push_back(m);
  }
  return plan;
}

TEST(QualityObservability, NamesTheWeakDirectionAndAgreesWithTheCovariance) {
  const io::MotionLog plan = TurnsAboutZPlan(120, 2.0, 4);
  SimulateOptions o = CleanLog(4, 0, true);
  o.plan = &plan;
  o.tool_offset = Eigen::Vector3d(0, 0, 0.1);
  const Case c(o);
  const CalibrateSummary s = Calibrate(c.data, &c.nominal, {});
  std::string all;
  for (const std::string& w : s.warnings) all += w + "\n";
  EXPECT_NE(all.find("the tool turns little about the axes that move tool.z"), std::string::npos)
      << all;
  const ObservabilityResult ob = AnalyseObservability(c.data, s);
  ASSERT_TRUE(ob.valid);
  ASSERT_FALSE(ob.weakest.empty());
  const WeakDirection& w = ob.weakest[0];
  std::printf("grade %s (%s); weakest: %s: %s\n", ob.grade.c_str(), ob.grade_reason.c_str(),
              w.description.c_str(), w.advice.c_str());
  bool has_tool_z = false;
  for (const auto& [name, weight] : w.components) has_tool_z = has_tool_z || name == "tool.z";
  EXPECT_TRUE(has_tool_z) << w.description;
  EXPECT_NE(w.advice.find("tilt the tool about its x or y axis by 20° or more"), std::string::npos)
      << w.advice;
  // Independent reference: the largest variance of the scaled covariance (mm, mrad) is the
  // weakest direction's σ².
  const int n = static_cast<int>(s.parameter_names.size());
  Eigen::VectorXd inv_scale(n);
  for (int j = 0; j < n; ++j) inv_scale[j] = 1e3;  // rad -> mrad, m -> mm
  const Eigen::MatrixXd C = inv_scale.asDiagonal() * s.covariance * inv_scale.asDiagonal();
  const double max_var = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(C).eigenvalues()[n - 1];
  EXPECT_NEAR(w.sigma, std::sqrt(max_var), kSigmaRelTol * w.sigma);
  // A tool tilted 30° about random axes is far better determined.
  const Case good(CleanLog(4, 120, true));
  const CalibrateSummary sg = Calibrate(good.data, &good.nominal, {});
  const ObservabilityResult og = AnalyseObservability(good.data, sg);
  EXPECT_LT(og.weakest_sigma, w.sigma / 2);
  EXPECT_LE(og.grade, ob.grade);  // "A" < "B" < ...
  EXPECT_LT(sg.tool_points_std[0].z(), s.tool_points_std[0].z() / 2);
}

// The rotation error as a rotation vector about the camera axes (R_true = Exp(δ) R_est).
Eigen::Vector3d RotationErrorVector(const geometry::Camera& est, const geometry::Camera& truth) {
  const Eigen::AngleAxisd aa(truth.R * est.R.transpose());
  return aa.angle() * aa.axis();
}

// 50 seeds (the target asks for >= 20): 750 parameters, so that one unlucky seed does not
// decide a 1 % bound (over 150 seeds these logs give 99.6 % within 3σ, 69.3 % within 1σ).
TEST(QualityCoverage, TruthWithinThreeSigmaAndBootstrapAgreesOverFiftySeeds) {
  int within = 0, within1 = 0, total = 0;
  double ratio_sum = 0;
  int ratios = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const Case c(CleanLog(2000 + seed, 60, true));
    const CalibrateSummary s = Calibrate(c.data, &c.nominal, {});
    ASSERT_TRUE(s.covariance_ok);
    ASSERT_EQ(s.covariance.rows(), 15);
    Eigen::VectorXd err(15);
    for (int i = 0; i < 2; ++i) {
      err.segment<3>(6 * i) = RotationErrorVector(s.rig.cameras[i], c.truth.cameras[i]);
      err.segment<3>(6 * i + 3) = s.rig.cameras[i].c - c.truth.cameras[i].c;
    }
    err.segment<3>(12) = s.tool_points[0] - Eigen::Vector3d(0.02, -0.01, 0.12);
    for (int j = 0; j < 15; ++j) {
      within += std::abs(err[j]) <= 3 * std::sqrt(s.covariance(j, j));
      within1 += std::abs(err[j]) <= std::sqrt(s.covariance(j, j));
      ++total;
    }
    if (seed >= 20) continue;  // the bootstrap on the first 20
    QualityOptions qo;
    qo.holdout.kind = HoldoutSpec::Kind::kNone;
    qo.bootstrap_seed = seed + 1;
    const BootstrapResult b = BootstrapSpread(c.data, s, qo);
    for (const SpreadParameter& p : b.parameters) {
      ratio_sum += p.ratio;
      ++ratios;
    }
  }
  const double coverage = static_cast<double>(within) / total, mean_ratio = ratio_sum / ratios;
  const double coverage1 = static_cast<double>(within1) / total;
  std::printf(
      "%d parameters: %.2f %% within 3 sigma, %.1f %% within 1 sigma; bootstrap spread / sigma "
      "%.3f on average\n",
      total, 100 * coverage, 100 * coverage1, mean_ratio);
  EXPECT_GE(coverage, kCoverage3Sigma);
  // Not honest by inflation either (a Gaussian: 68.3 % within 1σ).
  EXPECT_GT(coverage1, 0.60);
  EXPECT_LT(coverage1, 0.78);
  EXPECT_NEAR(mean_ratio, 1.0, kSpreadAgreement);
}

TEST(QualityDegenerate, RefusedBeforeSolvingWithTheParameterNamed) {
  // Translation only with an unknown tool offset.
  SimulateOptions o = CleanLog(5, 60, true);
  o.max_tilt_deg = 0;
  const Case fixed(o);
  const std::string m =
      testing::InputErrorMessage([&] { Calibrate(fixed.data, &fixed.nominal, {}); });
  EXPECT_NE(m.find("the tool's orientation never changes"), std::string::npos) << m;
  EXPECT_NE(m.find("(tool.x, tool.y, tool.z) cannot be separated from the camera positions"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("tilt the tool about at least two of its axes by 20° or more"),
            std::string::npos);
  // Turning about tool z only: tool.z is unobservable.
  const io::MotionLog plan = TurnsAboutZPlan(60, 0.0, 6);
  SimulateOptions oz = CleanLog(6, 0, true);
  oz.plan = &plan;
  const Case z(oz);
  const std::string mz = testing::InputErrorMessage([&] { Calibrate(z.data, &z.nominal, {}); });
  EXPECT_NE(mz.find("tool.z cannot be separated from the camera positions"), std::string::npos)
      << mz;
  EXPECT_NE(mz.find("tilt the tool about its x or y axis"), std::string::npos) << mz;
  // A free focal length with every point at one depth (a slab 1 mm thick across the view).
  SimulateOptions thin = CleanLog(7, 100, false);
  thin.box_min = Eigen::Vector3d(-0.0005, -0.06, -0.06);  // cameras look along -x
  thin.box_max = Eigen::Vector3d(0.0005, 0.06, 0.06);
  const Case slab(thin);
  geometry::Rig intrinsics = slab.nominal;
  CalibrateOptions free_focal;
  free_focal.refine = Refine::kIntrinsics;
  const std::string mf =
      testing::InputErrorMessage([&] { Calibrate(slab.data, &intrinsics, free_focal); });
  EXPECT_NE(mf.find("its focal length (left.fx, left.fy) cannot be separated from its distance "
                    "(left.cz along the optical axis)"),
            std::string::npos)
      << mf;
  EXPECT_NE(mf.find("move the robot toward and away from the camera"), std::string::npos);
  // With the intrinsics fixed the same slab calibrates (a plane determines a pose).
  EXPECT_NO_THROW(Calibrate(slab.data, &intrinsics, {}));
  // A camera seeing few poses: a warning.
  Case few(CleanLog(8, 60, false));
  std::vector<CalibrationObservation> kept;
  int right = 0;
  for (const CalibrationObservation& ob : few.data.observations) {
    if (ob.camera == 1 && ++right > 8) continue;
    kept.push_back(ob);
  }
  few.data.observations = kept;
  std::string all;
  for (const std::string& w : Calibrate(few.data, &few.nominal, {}).warnings) all += w + "\n";
  EXPECT_NE(all.find("camera 'right' sees the tracked point in only 8 poses"), std::string::npos)
      << all;
}

TEST(QualityDegenerate, SolverLogLinesBecomeWarnings) {
  // Past the pre-check (thresholds off), the translation-only log makes Ceres' covariance
  // find the Jacobian rank deficient; that reaches the user as vergence's warning, not as
  // glog's line on stderr.
  SimulateOptions o = CleanLog(5, 60, true);
  o.max_tilt_deg = 0;
  const Case fixed(o);
  CalibrateOptions off;
  off.min_tool_tilt_deg = off.warn_tool_tilt_deg = 0;
  ::testing::internal::CaptureStderr();
  const CalibrateSummary s = Calibrate(fixed.data, &fixed.nominal, off);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.find("InitGoogleLogging"), std::string::npos) << err;
  EXPECT_EQ(err.find("rank deficient"), std::string::npos) << err;
  EXPECT_FALSE(s.covariance_ok);
  std::string all;
  for (const std::string& w : s.warnings) all += w + "\n";
  EXPECT_NE(all.find("the covariance could not be computed"), std::string::npos) << all;
  EXPECT_EQ(all.find("Ceres"), std::string::npos) << all;  // said once, in words
  // The observability analysis names the missing direction instead.
  const ObservabilityResult ob = AnalyseObservability(fixed.data, s);
  EXPECT_EQ(ob.grade, "F");
  EXPECT_TRUE(ob.rank_deficient);
  // Other solver messages are kept, in vergence's words.
  {
    const SolverLogCapture capture;
    LOG(WARNING) << "something else";
    LOG(INFO) << "chatter";
    const std::vector<std::string> w = SolverLogWarnings(capture.Messages(), false);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "the solver (Ceres) reported: something else");
  }
}

TEST(QualityMemory, RefusesALogLargerThanTheMemory) {
  const Case c(CleanLog(9, 100, false));
  CalibrateOptions o;
  o.memory_available_bytes = 100000;  // 100 kB: less than ~200 observations need
  const std::string m = testing::InputErrorMessage([&] { Calibrate(c.data, &c.nominal, o); });
  const std::string n = std::to_string(c.data.observations.size());
  EXPECT_NE(m.find("the log has " + n + " observations (100 samples)"), std::string::npos) << m;
  EXPECT_NE(m.find("needs about " + std::to_string(1300 * c.data.observations.size()) + " bytes"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("only 100000 bytes"), std::string::npos) << m;
  o.memory_available_bytes = 1300 * c.data.observations.size();  // exactly enough
  EXPECT_NO_THROW(Calibrate(c.data, &c.nominal, o));
}

TEST(QualityOptionsTest, HoldoutParsesAndBadValuesNameTheField) {
  EXPECT_EQ(ParseHoldout("auto").kind, HoldoutSpec::Kind::kAuto);
  EXPECT_EQ(ParseHoldout("loo").kind, HoldoutSpec::Kind::kLeaveOneOut);
  EXPECT_EQ(ParseHoldout("none").kind, HoldoutSpec::Kind::kNone);
  EXPECT_EQ(ParseHoldout("kfold:7").folds, 7);
  EXPECT_EQ(ToString(ParseHoldout("kfold:7")), "kfold:7");
  for (const char* bad : {"kfold:1", "kfold:", "kfold:x", "lo", "kfold:99999999"}) {
    testing::ExpectInputError([&] { ParseHoldout(bad); }, "holdout");
  }
}

TEST(QualityRealData, TheRecordingIsGradedAndNotRefused) {
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  const std::string dir = std::string(VERGENCE_SOURCE_DIR) + "/data/real/";
  const geometry::Rig intr = io::ReadVergenceRig(dir + "intrinsics.json", check).rig;
  const CalibrationData d = FromMotionLog(io::ReadMotions(dir + "motions.csv"));
  const CalibrateSummary s = Calibrate(d, &intr, {});
  EXPECT_TRUE(s.warnings.empty());
  const CalibrationQuality q = AnalyseQuality(d, s, {});
  ASSERT_TRUE(q.held_out);
  EXPECT_EQ(q.held_out->method, "leave-one-out");
  EXPECT_EQ(q.held_out->folds, 20);
  EXPECT_EQ(q.held_out->failed, 0);
  ASSERT_TRUE(q.bootstrap);
  EXPECT_EQ(q.bootstrap->resamples + q.bootstrap->failed, 200);
  for (const HeldOutCamera& c : q.held_out->cameras) {
    std::printf("%s: training %.3f px, held out %.3f px\n", c.name.c_str(), c.training_rms_px,
                c.held_out_rms_px);
    EXPECT_GT(c.held_out_rms_px, c.training_rms_px);
    EXPECT_LT(c.held_out_rms_px, 1.5);
  }
  std::printf("grade %s: %s\n", q.observability.grade.c_str(),
              q.observability.grade_reason.c_str());
  // The weakest direction couples the cameras' heights with the tool offset along tool z.
  const WeakDirection& w = q.observability.weakest[0];
  EXPECT_NE(w.advice.find("tilt the tool"), std::string::npos) << w.description << ": " << w.advice;
}

}  // namespace
}  // namespace vergence::calibration
