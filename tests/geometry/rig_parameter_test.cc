// One vocabulary for rig parameters: the perturbation specs and the covariance names agree
// on axes and signs, the name table round-trips, and bad names are refused.
#include "vergence/geometry/rig_parameter.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "testing/input_error.h"
#include "vergence/geometry/perturb.h"
#include "vergence/util/error.h"
#include "vergence/util/units.h"

namespace vergence::geometry {
namespace {

constexpr double kDeg = util::kDegToRad;

Rig TwoCameras() {
  Rig rig;
  for (int i = 0; i < 2; ++i) {
    Camera c;
    c.name = i == 0 ? "left" : "right";
    c.c = Eigen::Vector3d(i == 0 ? -0.15 : 0.15, 0.02 * i, 0.01);
    c.R = Eigen::AngleAxisd(0.1 + 0.2 * i, Eigen::Vector3d(0.3, 1, -0.2).normalized())
              .toRotationMatrix();
    c.K << 800, 0.5, 320, 0, 790, 240, 0, 0, 1;
    c.has_extrinsics = true;
    rig.cameras.push_back(c);
  }
  return rig;
}

double Distance(const Rig& a, const Rig& b) {
  double d = 0;
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    d = std::max({d, (a.cameras[i].R - b.cameras[i].R).cwiseAbs().maxCoeff(),
                  (a.cameras[i].c - b.cameras[i].c).cwiseAbs().maxCoeff(),
                  (a.cameras[i].K - b.cameras[i].K).cwiseAbs().maxCoeff()});
  }
  return d;
}

// The two conventions agree: left.yaw = 0.5 (degrees, R' = RotY(a)ᵀ R) is the covariance parameter
// left.ry = -0.5·π/180 (radians, R' = Exp(δ) R); likewise pitch ↔ -rx, roll ↔ -rz.
TEST(RigParameter, PerturbationAndCovarianceConventionsAgree) {
  const Rig rig = TwoCameras();
  const std::pair<const char*, const char*> pairs[] = {
      {"yaw", "ry"}, {"pitch", "rx"}, {"roll", "rz"}};
  for (const auto& [angle, vec] : pairs) {
    for (const char* cam : {"left", "right"}) {
      const std::string a = std::string(cam) + "." + angle;
      const std::string v = std::string(cam) + "." + vec;
      const Rig by_angle = ApplyPerturbation(rig, a + "=0.5");
      const Rig by_vector = Applied(rig, {ParseRigParameter(rig, v, -0.5 * kDeg)});
      EXPECT_LT(Distance(by_angle, by_vector), 1e-12) << a << " vs " << v;
      EXPECT_GT(Distance(by_angle, rig), 1e-4) << a;  // it did change the rig
    }
  }
}

// Hand-computed: yaw = +a on a camera with R = I gives R' = RotY(a)ᵀ, so the optical axis
// in W (row z of R') turns toward +x; ry = δ gives R' = Exp(δ e_y).
TEST(RigParameter, SensesAgainstHandComputedRotations) {
  Rig rig = TwoCameras();
  rig.cameras[0].R.setIdentity();
  const double a = 10 * kDeg;
  const Rig yawed = ApplyPerturbation(rig, "left.yaw=10");
  Eigen::Matrix3d expected;
  expected << std::cos(a), 0, -std::sin(a), 0, 1, 0, std::sin(a), 0, std::cos(a);
  EXPECT_LT((yawed.cameras[0].R - expected).norm(), 1e-15);
  EXPECT_GT(yawed.cameras[0].R.row(2).x(), 0);  // optical axis toward +x
  const Rig ry = Applied(rig, {ParseRigParameter(rig, "left.ry", a)});
  Eigen::Matrix3d exp_ry;
  exp_ry << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  EXPECT_LT((ry.cameras[0].R - exp_ry).norm(), 1e-15);
}

TEST(RigParameter, RotationVectorComponentsOfOneCameraCombine) {
  const Rig rig = TwoCameras();
  const Rig out = Applied(
      rig, {ParseRigParameter(rig, "right.rx", 0.02), ParseRigParameter(rig, "left.cz", 0.5),
            ParseRigParameter(rig, "right.rz", -0.03)});
  const Eigen::Vector3d delta(0.02, 0, -0.03);
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(delta.norm(), delta.normalized()).toRotationMatrix() * rig.cameras[1].R;
  EXPECT_LT((out.cameras[1].R - expected).norm(), 1e-15);
  EXPECT_NEAR(out.cameras[0].c.z(), rig.cameras[0].c.z() + 0.5, 1e-15);
  EXPECT_EQ(out.cameras[0].R, rig.cameras[0].R);
}

TEST(RigParameter, IntrinsicsAndCentres) {
  const Rig rig = TwoCameras();
  const Rig out = ApplyPerturbation(rig, "2.fx=3,2.fy=-2,2.u0=1.5,2.v0=-4,1.cy=0.25,1.f=1.1");
  EXPECT_DOUBLE_EQ(out.cameras[1].K(0, 0), 803);
  EXPECT_DOUBLE_EQ(out.cameras[1].K(1, 1), 788);
  EXPECT_DOUBLE_EQ(out.cameras[1].K(0, 2), 321.5);
  EXPECT_DOUBLE_EQ(out.cameras[1].K(1, 2), 236);
  EXPECT_DOUBLE_EQ(out.cameras[0].c.y(), 0.25);
  EXPECT_DOUBLE_EQ(out.cameras[0].K(0, 0), 880);
  EXPECT_DOUBLE_EQ(out.cameras[0].K(0, 1), 0.55);
}

TEST(RigParameter, NameTableRoundTrips) {
  const Rig rig = TwoCameras();
  for (const ParameterInfo& info : ParameterTable()) {
    const std::string key =
        info.kind == ParameterKind::kInward ? "inward" : std::string("right.") + info.name;
    const RigParameter p = ParseRigParameter(rig, key, 2.5);
    EXPECT_EQ(p.kind, info.kind) << key;
    EXPECT_EQ(ParameterName(rig, p), key);
    EXPECT_DOUBLE_EQ(UserValue(p), 2.5) << key;
    EXPECT_DOUBLE_EQ(p.value, 2.5 * info.to_si) << key;
    EXPECT_EQ(&Info(info.kind), &info);
  }
  EXPECT_EQ(ParseRigParameter(rig, "2.yaw", 1).camera, 1);
  EXPECT_FALSE(TryParseRigParameter(rig, "tool.x").has_value());
  EXPECT_FALSE(TryParseRigParameter(rig, "left.k1").has_value());
}

TEST(RigParameter, BadNamesAndValuesAreInputErrors) {
  const Rig rig = TwoCameras();
  testing::ExpectInputError([&] { ParseRigParameter(rig, "middle.yaw", 1); },
                            "unknown camera 'middle'");
  testing::ExpectInputError([&] { ParseRigParameter(rig, "left.spin", 1); },
                            "unknown camera parameter 'spin'");
  testing::ExpectInputError([&] { ParseRigParameter(rig, "yaw", 1); }, "expected CAM.PARAM");
  testing::ExpectInputError([&] { ApplyPerturbation(rig, "1.f=0"); }, "must be > 0");
  Rig one = rig;
  one.cameras.pop_back();
  testing::ExpectInputError([&] { ApplyPerturbation(one, "inward=2"); }, "exactly two cameras");
  // Library messages name the spec, not a command-line option.
  const std::string msg = testing::InputErrorMessage([&] { ApplyPerturbation(rig, "1.yaw=x"); });
  EXPECT_EQ(msg.find("--"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1.yaw=x"), std::string::npos) << msg;
}

}  // namespace
}  // namespace vergence::geometry
