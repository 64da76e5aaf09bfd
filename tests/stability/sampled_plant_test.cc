#include "vergence/stability/sampled_plant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <random>

#include "testing/input_error.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/sampled_kernel.h"

namespace vergence::stability {
namespace {

constexpr double kT = 1 / 18.5;        // the servo simulator's default period (s)
constexpr double kPlantTol = 1e-12;    // the discretised integrator against its closed form
constexpr double kBoundTol = 1e-6;     // relative, gain bounds against closed forms
constexpr double kNearZeroLag = 1e-3;  // relative, a 1 µs lag against no lag

RobotPlant FirstOrder(double tau, double servo_rate = 0) {
  RobotPlant r;
  r.response = PlantResponse::kFirstOrder;
  r.time_constant = tau;
  r.servo_rate = servo_rate;
  return r;
}

RobotPlant SecondOrder(double hz, double zeta, double servo_rate = 0) {
  RobotPlant r;
  r.response = PlantResponse::kSecondOrder;
  r.natural_frequency = hz;
  r.damping = zeta;
  r.servo_rate = servo_rate;
  return r;
}

double KMax(const SampledOptions& o, Complex lambda = 1.0) {
  return ComputeGainBounds(o, &lambda, 1).k_max;
}

TEST(SampledPlant, NoResponseIsTheIntegrator) {
  // Φ = 1, Γ₀ = (1 − f) T, Γ₁ = f T: discrete.h's polynomials without a robot.
  for (double f : {0.0, 0.3, 0.9}) {
    const DiscretePlant p = Discretise(ContinuousModel(RobotPlant{}), kT, f);
    ASSERT_EQ(p.den.size(), 2u);
    EXPECT_NEAR(p.den[0], 1, kPlantTol);
    EXPECT_NEAR(p.den[1], -1, kPlantTol);
    EXPECT_NEAR(p.num0[0], (1 - f) * kT, kPlantTol);
    EXPECT_NEAR(p.num1[0], f * kT, kPlantTol);
  }
}

TEST(SampledPlant, VanishingLagGivesTheLoopWithoutRobot) {
  // The plant's polynomial path (a 1 µs lag, continuous) against today's closed forms and
  // polynomials of the ideal robot: P and PI control, whole and fractional delays.
  for (double latency : {0.0, kT, 0.3 * kT, 2.6 * kT}) {
    for (double ki_ratio : {0.0, 0.5}) {
      SampledOptions ideal;
      ideal.period = kT;
      ideal.gain = 1;
      ideal.integral_gain = ki_ratio;
      ideal = WithLatency(ideal, latency);
      SampledOptions lag = ideal;
      lag.robot = FirstOrder(1e-6);
      const double k0 = KMax(ideal), k1 = KMax(lag);
      EXPECT_NEAR(k1, k0, kNearZeroLag * k0) << "latency " << latency << " ki " << ki_ratio;
    }
  }
}

TEST(SampledPlant, FirstOrderWithoutDelayMatchesJuryConditions) {
  // d = 0, f = 0: (z − 1)(z − a) + k ((T − τ(1 − a)) z + τ(1 − a) − a T), a = e^{−T/τ}, the
  // zero-order hold of 1/(s (τ s + 1)). Jury for z² + a1 z + a0: |a0| < 1, 1 ± a1 + a0 > 0,
  // which bound k by (1 − a) / (τ(1 − a) − a T) and 2(1 + a) / (T(1 + a) − 2τ(1 − a)).
  for (double tau : {0.005, 0.02, 0.05, 0.2, 1.0}) {
    const double a = std::exp(-kT / tau);
    const double k_a0 = (1 - a) / (tau * (1 - a) - a * kT);
    const double k_neg = 2 * (1 + a) / (kT * (1 + a) - 2 * tau * (1 - a));
    SampledOptions o;
    o.period = kT;
    o.delay = 0;
    o.robot = FirstOrder(tau);
    const double k = KMax(o);
    EXPECT_NEAR(k, std::min(k_a0, k_neg), kBoundTol * k) << "tau " << tau;
    // For a complex λ the bound is along λ's direction: a real λ scales it by 1/|λ|.
    EXPECT_NEAR(KMax(o, 2.5), k / 2.5, kBoundTol * k) << "tau " << tau;
  }
}

// The loop e_n → u_n = −k λ p(t_n), applied from t_n + L, simulated on the continuous plant
// with fine Runge–Kutta steps (not the exponentials of the discretisation): the ratio of the
// largest |p| over the last quarter of `periods` to that over the first quarter.
double SimulatedGrowth(const ContinuousPlant& c, double k, Complex lambda, double latency,
                       int periods) {
  const int n = static_cast<int>(c.A.rows());
  using State = Eigen::VectorXcd;
  State x = State::Zero(n);
  x(n == 1 ? 0 : 1) = 1;  // the point 1 away from the goal, at rest
  if (n > 1) x(0) = 1;    // with its set point there too
  const int steps = 400;  // per period
  const double h = kT / steps;
  std::deque<std::pair<double, Complex>> pending;  // (time it acts, command)
  Complex u = 0;
  double first = 0, last = 0;
  auto rhs = [&](const State& s, Complex v) -> State {
    return c.A.cast<Complex>() * s + c.B.cast<Complex>() * v;
  };
  for (int m = 0; m < periods; ++m) {
    const Complex p = (c.C.cast<Complex>() * x)(0);
    if (m < periods / 4) first = std::max(first, std::abs(p));
    if (m >= periods - periods / 4) last = std::max(last, std::abs(p));
    pending.emplace_back(m * kT + latency, -k * lambda * p);
    for (int i = 0; i < steps; ++i) {
      const double t = m * kT + i * h;
      while (!pending.empty() && pending.front().first <= t + 1e-12) {
        u = pending.front().second;
        pending.pop_front();
      }
      // A command change inside the step is rounded to the step (h = T / 400).
      const State k1 = rhs(x, u), k2 = rhs(x + 0.5 * h * k1, u), k3 = rhs(x + 0.5 * h * k2, u),
                  k4 = rhs(x + h * k3, u);
      x += h / 6 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }
  return last / first;
}

TEST(SampledPlant, GainBoundMatchesSimulatedLoop) {
  // Below k_max the simulated loop decays, above it grows: continuous first- and second-order
  // responses, whole and fractional latencies, real and complex λ.
  struct Case {
    RobotPlant robot;
    double latency;
    Complex lambda;
  };
  const std::vector<Case> cases = {
      {FirstOrder(0.04), 0.3 * kT, 1.0},    {FirstOrder(0.07), 1.0 * kT, 1.0},
      {FirstOrder(0.01), 2.25 * kT, 0.8},   {SecondOrder(2, 0.4), 0.5 * kT, 1.0},
      {SecondOrder(4, 1.0), 0.1 * kT, 1.0}, {SecondOrder(1.5, 0.7), 1.5 * kT, Complex(1, 0.3)}};
  for (const Case& c : cases) {
    SampledOptions o;
    o.period = kT;
    o.robot = c.robot;
    o = WithLatency(o, c.latency);
    const double k = ComputeGainBounds(o, &c.lambda, 1).k_max;
    const ContinuousPlant plant = ContinuousModel(c.robot);
    const std::string what =
        std::string(ToString(c.robot.response)) + " latency " + std::to_string(c.latency);
    EXPECT_LT(SimulatedGrowth(plant, 0.95 * k, c.lambda, c.latency, 400), 1) << what;
    EXPECT_GT(SimulatedGrowth(plant, 1.05 * k, c.lambda, c.latency, 400), 1) << what;
  }
}

TEST(SampledPlant, LagLowersTheGainLimit) {
  // A lag or a slower response can only take phase: k_max falls as τ grows or wn falls.
  SampledOptions o;
  o.period = kT;
  o = WithLatency(o, 0.02);
  double previous = KMax(o);
  for (double tau : {0.005, 0.02, 0.05, 0.1}) {
    o.robot = FirstOrder(tau);
    const double k = KMax(o);
    EXPECT_LT(k, previous) << "tau " << tau;
    previous = k;
  }
}

TEST(SampledPlant, DigitalServoAtTheTicksIsItsRecurrence) {
  // The continuous equivalent of the digital servo reproduces the tick recurrence of
  // sim/robot.h at every tick for a command held over ticks.
  const double rate = 140, dt = 1 / rate;
  for (const RobotPlant& r :
       {FirstOrder(0.03, rate), SecondOrder(3, 0.5, rate), SecondOrder(5, 1, rate)}) {
    const ContinuousPlant c = ContinuousModel(r);
    EXPECT_NEAR(c.extra_latency_s, dt / 2, 1e-15);
    // The recurrence by hand: (s, p, v) with v held over a tick.
    double s = 0, p = 0, v = 0;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(c.A.rows());
    const Eigen::MatrixXd aug = [&] {
      Eigen::MatrixXd m = Eigen::MatrixXd::Zero(c.A.rows() + 1, c.A.rows() + 1);
      m.topLeftCorner(c.A.rows(), c.A.rows()) = c.A * dt;
      m.topRightCorner(c.A.rows(), 1) = c.B * dt;
      return m;
    }();
    const double wn = 2 * M_PI * r.natural_frequency;
    for (int k = 0; k < 50; ++k) {
      const double u = std::sin(0.3 * k) + 0.5;
      if (r.response == PlantResponse::kFirstOrder) {
        v = (s - p) / r.time_constant;
      } else {
        v += dt * (wn * wn * (s - p) + 2 * r.damping * wn * (u - v));
      }
      p += dt * v;
      s += dt * u;
      // One tick of the continuous equivalent: x ← e^{A dt} x + ∫ e^{Aσ} B u.
      Eigen::VectorXd xa(x.size() + 1);
      xa << x, u;
      Eigen::MatrixXd e = Eigen::MatrixXd::Identity(aug.rows(), aug.cols());
      Eigen::MatrixXd term = e;
      for (int i = 1; i < 30; ++i) {  // the series of exp(aug), independent of Eigen's
        term = term * aug / i;
        e += term;
      }
      x = (e * xa).head(x.size());
      EXPECT_NEAR((c.C * x)(0), p, 1e-9) << ToString(r.response) << " tick " << k;
    }
  }
}

TEST(SampledPlant, DigitalLagOfOneTickIsRefused) {
  testing::ExpectInputError([] { ContinuousModel(FirstOrder(1 / 140.0, 140)); },
                            "robot_time_constant");
  testing::ExpectInputError([] { ContinuousModel(FirstOrder(0.004, 140)); }, "robot_time_constant");
}

TEST(SampledPlant, CoefficientTestLeavesTheRobotToEigenvalues) {
  // The eigenvalue-free test knows the integrator only: a robot's loop goes to the roots.
  SampledOptions o;
  EXPECT_TRUE(CoefficientTestCovers(o));
  o.robot = FirstOrder(0.02);
  EXPECT_FALSE(CoefficientTestCovers(o));
  o.robot = RobotPlant{};
  o.robot.servo_rate = 140;
  EXPECT_FALSE(CoefficientTestCovers(o));
}

}  // namespace
}  // namespace vergence::stability
