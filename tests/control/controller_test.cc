// The controller's two faces agree: the stability analysis's linearisation S⁻¹T is
// -∂u/∂r, the numerical Jacobian of the command the simulator issues (gain 1), with
// respect to the true robot position at the set point, for every reduction, on random
// rigs with perturbed calibrations (extrinsics and an intrinsics mismatch).
#include "vergence/control/controller.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "testing/jacobian.h"
#include "vergence/geometry/rig.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/util/units.h"

namespace vergence::control {
namespace {

using geometry::StereoViews;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;

const Reduction kAll[] = {Reduction::kDrop1, Reduction::kDrop2,    Reduction::kDrop3,
                          Reduction::kDrop4, Reduction::kPosition, Reduction::kFull};

Eigen::Matrix3d SmallRotation(std::mt19937* rng, double max_rad) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec3 axis = Vec3(u(*rng), u(*rng), u(*rng)).normalized();
  return Eigen::AngleAxisd(max_rad * u(*rng), axis).toRotationMatrix();
}

// Camera rows looking from c toward `at` (rows x, y, optical axis z).
Eigen::Matrix3d LookAt(const Vec3& c, const Vec3& at) {
  const Vec3 z = (at - c).normalized();
  const Vec3 x = Vec3::UnitY().cross(z).normalized();
  Eigen::Matrix3d P;
  P.row(0) = x.transpose();
  P.row(1) = z.cross(x).transpose();
  P.row(2) = z.transpose();
  return P;
}

struct Case {
  StereoViews<double> truth;     // what the controller's pixels see (K̂⁻¹K R rows)
  StereoViews<double> estimate;  // the controller's calibration
};

// Cameras separated diagonally (every row choice keeps depth information), verging on a
// workspace 0.9 m away; the estimate is rotated by up to 3°, shifted by up to 1 cm, and
// the true rows are skewed by up to 2 % (intrinsics mismatch).
Case RandomCase(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec3 at(0.02 * u(*rng), 0.02 * u(*rng), 0.9 + 0.05 * u(*rng));
  Case k;
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? -1 : 1;
    const Vec3 c(side * (0.15 + 0.02 * u(*rng)), side * (0.1 + 0.02 * u(*rng)), 0.02 * u(*rng));
    k.truth[i].c = c;
    k.truth[i].P = LookAt(c, at);
    k.estimate[i].c = c + 0.01 * Vec3(u(*rng), u(*rng), u(*rng));
    k.estimate[i].P = k.truth[i].P * SmallRotation(rng, 3.0 * util::kDegToRad);
    Eigen::Matrix3d skew = Eigen::Matrix3d::Identity();
    skew.topRows<2>() += 0.02 * Eigen::Matrix<double, 2, 3>::NullaryExpr([&] { return u(*rng); });
    k.truth[i].P = skew * k.truth[i].P;
  }
  return k;
}

Vec4 Measure(const StereoViews<double>& v, const Vec3& r) {
  Vec4 y;
  EXPECT_TRUE(geometry::StereoProject(v, r, &y));
  return y;
}

TEST(Controller, LinearisationIsMinusTheSimulatorsCommandJacobian) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Reduction red : kAll) {
    int checked = 0;
    for (int trial = 0; trial < 40; ++trial) {
      const Case k = RandomCase(&rng);
      const Vec3 r_star{0.1 * u(rng), 0.1 * u(rng), 0.9 + 0.1 * u(rng)};
      ControllerOptions co;
      co.reduction = red;
      co.gain = 1.0;
      const Controller controller(k.estimate, co);
      Linearisation lin;
      ASSERT_TRUE(controller.Linearise(k.truth, r_star, &lin)) << ToString(red);
      const Vec4 y_star = Measure(k.truth, r_star);
      // The simulator's command as a function of the true robot position (fresh P state).
      auto command = [&](const Vec3& r) -> Vec3 {
        ControllerState state;
        const Command c = controller.Step(Measure(k.truth, r), y_star, 0.0, 0.05, &state);
        EXPECT_TRUE(c.valid);
        return c.u;
      };
      const Eigen::MatrixXd du_dr = testing::NumericalJacobian(command, r_star, 1e-6);
      const Eigen::Matrix3d SinvT = lin.S.inverse() * lin.T;
      const double scale = SinvT.norm();
      EXPECT_LT((SinvT + du_dr).norm(), 1e-6 * scale)
          << ToString(red) << " trial " << trial << "\nS^-1 T =\n"
          << SinvT << "\n-du/dr =\n"
          << -du_dr;
      // The scaled form the maps use is the same matrix.
      EXPECT_LT((lin.M() - SinvT).norm(), 1e-9 * scale) << ToString(red);
      // And the stability code's entry point is this linearisation.
      stability::ClosedLoop cl;
      ASSERT_TRUE(stability::ComputeClosedLoop(k.truth, k.estimate, red, r_star, &cl));
      EXPECT_EQ((cl.N - lin.N).norm(), 0.0);
      EXPECT_EQ(cl.d, lin.d);
      ++checked;
    }
    EXPECT_EQ(checked, 40) << ToString(red);
  }
}

// At exact calibration the linearisation is the identity, and the command at the set
// point is zero, for every reduction.
TEST(Controller, ExactCalibrationGivesIdentityAndZeroCommandAtTheSetPoint) {
  std::mt19937 rng(3);
  for (Reduction red : kAll) {
    Case k = RandomCase(&rng);
    k.truth = k.estimate;
    ControllerOptions co;
    co.reduction = red;
    const Controller controller(k.estimate, co);
    const Vec3 r(0.03, -0.02, 0.95);
    Linearisation lin;
    ASSERT_TRUE(controller.Linearise(k.truth, r, &lin));
    EXPECT_LT((lin.M() - Eigen::Matrix3d::Identity()).norm(), 1e-9) << ToString(red);
    EXPECT_LT((lin.r_hat - r).norm(), 1e-12) << ToString(red);
    ControllerState state;
    const Vec4 y = Measure(k.truth, r);
    const Command c = controller.Step(y, y, 0.0, 0.05, &state);
    ASSERT_TRUE(c.valid);
    EXPECT_LT(c.u.norm(), 1e-12) << ToString(red);
    EXPECT_EQ(c.image_error_px, 0.0);
  }
}

// PI: the integral term is the sum of period × error over earlier frames, so with a
// constant error the second command is u₁ - k2 T S⁻¹ e (drop-k and position).
TEST(Controller, IntegralTermAccumulatesPeriodTimesError) {
  std::mt19937 rng(5);
  const Case k = RandomCase(&rng);
  for (Reduction red : {Reduction::kDrop4, Reduction::kPosition, Reduction::kFull}) {
    ControllerOptions p, pi;
    p.reduction = pi.reduction = red;
    p.gain = pi.gain = 2.0;
    pi.integral_gain = 3.0;
    const Controller cp(k.estimate, p), cpi(k.estimate, pi);
    const Vec4 y = Measure(k.truth, Vec3(0.01, 0.0, 0.9));
    const Vec4 y_star = Measure(k.truth, Vec3(-0.01, 0.01, 0.92));
    const double T = 0.05;
    ControllerState s_p, s_pi;
    const Command p1 = cp.Step(y, y_star, 0.0, T, &s_p);
    const Command i1 = cpi.Step(y, y_star, 0.0, T, &s_pi);
    const Command i2 = cpi.Step(y, y_star, T, T, &s_pi);
    ASSERT_TRUE(p1.valid && i1.valid && i2.valid);
    EXPECT_LT((i1.u - p1.u).norm(), 1e-15) << ToString(red);  // no integral yet
    // u₂ - u₁ = -k2 T · (the law applied to e), and the law is linear in e with gain 2.
    EXPECT_LT(((i2.u - i1.u) - (3.0 * T / 2.0) * p1.u).norm(), 1e-12 * p1.u.norm())
        << ToString(red);
  }
}

// One rank tolerance: with both cameras on one line (one behind the other, both looking
// along it), a robot point on that line does not triangulate (the four rows have rank
// 2), and neither face gives a result; off the line both do.
TEST(Controller, StepAndLineariseShareTheirValidity) {
  StereoViews<double> v;
  v[0].c = Vec3(0, 0, 0);
  v[1].c = Vec3(0, 0, 0.3);
  const Vec3 on_line(0, 0, 0.9), off_line(0.05, 0.04, 0.9), goal(-0.03, 0.05, 1.0);
  for (Reduction red : kAll) {
    ControllerOptions co;
    co.reduction = red;
    const Controller controller(v, co);
    Linearisation lin;
    ControllerState state;
    EXPECT_TRUE(controller.Linearise(v, off_line, &lin)) << ToString(red);
    EXPECT_TRUE(controller.Step(Measure(v, off_line), Measure(v, goal), 0, 0.05, &state).valid)
        << ToString(red);
    EXPECT_FALSE(controller.Linearise(v, on_line, &lin)) << ToString(red);
    const Command c = controller.Step(Measure(v, on_line), Measure(v, off_line), 0, 0.05, &state);
    EXPECT_FALSE(c.valid) << ToString(red);
    EXPECT_FALSE(c.triangulated) << ToString(red);
    EXPECT_FALSE(controller.Linearise(v, Vec3(0, 0, -0.5), &lin)) << ToString(red);  // behind
  }
}

}  // namespace
}  // namespace vergence::control
