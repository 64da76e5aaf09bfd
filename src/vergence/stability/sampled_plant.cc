#include "vergence/stability/sampled_plant.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "vergence/util/error.h"

namespace vergence::stability {

const char* ToString(PlantResponse r) {
  switch (r) {
    case PlantResponse::kFirstOrder:
      return "first-order";
    case PlantResponse::kSecondOrder:
      return "second-order";
    default:
      return "none";
  }
}

void RobotPlant::Check() const {
  Require(std::isfinite(servo_rate) && servo_rate >= 0 && servo_rate <= 1e5,
          Param("servo_rate") + ": expected a rate in [0, 100000] Hz (0: continuous)");
  if (response == PlantResponse::kFirstOrder) {
    Require(std::isfinite(time_constant) && time_constant > 0,
            Param("robot_time_constant") + ": must be > 0 s");
  }
  if (response == PlantResponse::kSecondOrder) {
    Require(std::isfinite(natural_frequency) && natural_frequency > 0,
            Param("robot_bandwidth") + ": the natural frequency must be > 0 Hz");
    Require(std::isfinite(damping) && damping > 0 && damping <= 10,
            Param("robot_damping") + ": expected a damping ratio in (0, 10]");
  }
}

namespace {

// The tick recurrence of the digital servo on the state just before a tick (sim/robot.h).
void TickRecurrence(const RobotPlant& r, double dt, Eigen::MatrixXd* Ad, Eigen::VectorXd* Bd) {
  if (r.response == PlantResponse::kNone) {  // p += dt u
    *Ad = Eigen::MatrixXd::Identity(1, 1);
    *Bd = Eigen::VectorXd::Constant(1, dt);
  } else if (r.response == PlantResponse::kFirstOrder) {  // (s, p): p += dt (s − p) / τ
    const double x = dt / r.time_constant;
    Ad->resize(2, 2);
    *Ad << 1, 0, x, 1 - x;
    Bd->resize(2);
    *Bd << dt, 0;
  } else {  // (s, p, w = the velocity of the last tick): v = w + dt (wn² (s − p) + c (u − w))
    const double wn = 2 * M_PI * r.natural_frequency, w2 = wn * wn, c = 2 * r.damping * wn;
    Ad->resize(3, 3);
    *Ad << 1, 0, 0,                                         // s
        dt * dt * w2, 1 - dt * dt * w2, dt * (1 - c * dt),  // p + dt v
        dt * w2, -dt * w2, 1 - c * dt;                      // v
    Bd->resize(3);
    *Bd << dt, c * dt * dt, c * dt;
  }
}

// exp([[A, B], [0, 0]] h): e^{Ah} and ∫₀^h e^{Aσ} dσ B.
void Propagate(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, double h, Eigen::MatrixXd* Phi,
               Eigen::VectorXd* Gamma) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + 1, n + 1);
  aug.topLeftCorner(n, n) = A * h;
  aug.topRightCorner(n, 1) = B * h;
  const Eigen::MatrixXd e = aug.exp();
  *Phi = e.topLeftCorner(n, n);
  *Gamma = e.topRightCorner(n, 1);
}

}  // namespace

ContinuousPlant ContinuousModel(const RobotPlant& r) {
  r.Check();
  ContinuousPlant p;
  const int n = r.response == PlantResponse::kNone         ? 1
                : r.response == PlantResponse::kFirstOrder ? 2
                                                           : 3;
  p.C = Eigen::RowVectorXd::Zero(n);
  p.C(n == 1 ? 0 : 1) = 1;  // the point: x = p, (s, p) or (s, p, ·)
  if (r.servo_rate == 0) {
    p.A = Eigen::MatrixXd::Zero(n, n);
    p.B = Eigen::VectorXd::Zero(n);
    p.B(0) = 1;  // s' = u (p' = u with no response)
    if (r.response == PlantResponse::kFirstOrder) {
      p.A(1, 0) = 1 / r.time_constant;
      p.A(1, 1) = -1 / r.time_constant;
    } else if (r.response == PlantResponse::kSecondOrder) {
      const double wn = 2 * M_PI * r.natural_frequency, c = 2 * r.damping * wn;
      p.A(1, 2) = 1;
      p.A(2, 0) = wn * wn;
      p.A(2, 1) = -wn * wn;
      p.A(2, 2) = -c;
      p.B(2) = c;
    }
    return p;
  }
  const double dt = 1 / r.servo_rate;
  Eigen::MatrixXd Ad;
  Eigen::VectorXd Bd;
  TickRecurrence(r, dt, &Ad, &Bd);
  // A real logarithm needs no real eigenvalue <= 0 (a tick that overshoots or stops the motion).
  const Eigen::VectorXcd ev = Ad.eigenvalues();
  for (int k = 0; k < ev.size(); ++k) {
    const bool real = std::abs(ev(k).imag()) <= 1e-12 * std::max(1.0, std::abs(ev(k)));
    Require(!(real && ev(k).real() <= 1e-9),
            r.response == PlantResponse::kFirstOrder
                ? Param("robot_time_constant") +
                      ": the digital servo's lag must be longer than one tick of " +
                      Param("servo_rate") + " (at most a tick, each tick stops or overshoots)"
                : Param("robot_bandwidth") + ": the digital servo's step at " +
                      Param("servo_rate") +
                      " overshoots each tick (a real eigenvalue <= 0): expected a lower frequency "
                      "or damping");
  }
  p.A = Ad.log() / dt;
  Eigen::MatrixXd Phi;
  Eigen::VectorXd integral;  // ∫₀^dt e^{Aσ} dσ times the unit vector e_j, column by column
  Eigen::MatrixXd S(n, n);
  for (int j = 0; j < n; ++j) {
    Propagate(p.A, Eigen::VectorXd::Unit(n, j), dt, &Phi, &integral);
    S.col(j) = integral;
  }
  p.B = S.partialPivLu().solve(Bd);
  p.extra_latency_s = dt / 2;
  return p;
}

DiscretePlant Discretise(const ContinuousPlant& plant, double period, double f) {
  const int n = static_cast<int>(plant.A.rows());
  Eigen::MatrixXd Phi, Phi_rest, Phi_f;
  Eigen::VectorXd gamma_period, gamma0, gamma_f;
  Propagate(plant.A, plant.B, period, &Phi, &gamma_period);
  Propagate(plant.A, plant.B, (1 - f) * period, &Phi_rest, &gamma0);
  Propagate(plant.A, plant.B, f * period, &Phi_f, &gamma_f);
  const Eigen::VectorXd gamma1 = Phi_rest * gamma_f;
  // Faddeev–LeVerrier: adj(zI − Φ) = Σ_k M_k z^{n−1−k}, det(zI − Φ) = Σ_k c_k z^{n−k}.
  DiscretePlant out;
  out.den.assign(n + 1, 0.0);
  out.num0.assign(n, 0.0);
  out.num1.assign(n, 0.0);
  out.den[0] = 1;
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n);
  for (int k = 0; k < n; ++k) {
    out.num0[k] = plant.C * M * gamma0;
    out.num1[k] = plant.C * M * gamma1;
    const Eigen::MatrixXd PM = Phi * M;
    out.den[k + 1] = -PM.trace() / (k + 1);
    M = PM + out.den[k + 1] * Eigen::MatrixXd::Identity(n, n);
  }
  return out;
}

}  // namespace vergence::stability
