// The robot's response in the sampled loop: the plant from the commanded velocity u to the
// measured point p, discretised exactly at the loop's period with its transport delay.
//
// The robot (per axis; the same on every axis, so the loop still decouples along the
// eigenvectors of M) follows the integral s of its command, s' = u, through
//   none           p = s                                   P(s) = 1/s
//   first-order    τ p' = s − p                            P(s) = 1/(s (τ s + 1))
//   second-order   p'' = wn² (s − p) + 2 ζ wn (s' − p')    P(s) = (2ζ wn s + wn²) /
//                                                                 (s (s² + 2ζ wn s + wn²))
// (the models the loop identification fits, identify/identify.h; the second-order one feeds
// the set point's speed forward, which is the simulator's inner servo, sim/robot.h). As a
// state-space model x' = A x + B u, p = C x with x = p, (s, p) or (s, p, p').
//
// A digital inner servo at `servo_rate` (tick dt = 1 / rate) runs the same models as the tick
// recurrence of sim/robot.h: at each tick it reads the latest command u, sets the velocity v held
// until the next tick (none v = u; first-order v = (s − p) / τ; second-order
// v += dt [wn² (s − p) + 2ζ wn (u − v)]) and advances s by u dt. That recurrence,
// x_{k+1} = A_d x_k + B_d u_k on the state just before a tick, is replaced by its exact
// continuous equivalent (A = log(A_d) / dt, B = (∫₀^dt e^{Aσ} dσ)⁻¹ B_d: the same points at
// every tick for a command held over ticks), and a command, which arrives at an arbitrary phase
// of the ticks, waits for the next tick half a tick on average: `extra_latency_s` = dt / 2. Those
// two are the approximations of the digital servo (its loop is periodic in the ticks' phase, not
// time-invariant); the continuous models are exact.
//
// Discretised at period T with latency (d + f) T (d whole samples, 0 <= f < 1): over the
// sample [m, m+1) the command of image m−d−1 acts for f T, then that of image m−d, so
//   x_{m+1} = Φ x_m + Γ₁ u_{m−d−1} + Γ₀ u_{m−d},   Φ = e^{A T},
//   Γ₀ = ∫₀^{(1−f)T} e^{Aσ} dσ B,   Γ₁ = e^{A (1−f) T} ∫₀^{fT} e^{Aσ} dσ B
// (the augmented exponential exp([[A, B], [0, 0]] h) = [[e^{Ah}, ∫₀^h e^{Aσ} dσ B], [0, 1]]),
// and the transfer from the commands to the point is (z N₀(z) + N₁(z)) / (z^{d+1} D(z)) with
// D = det(zI − Φ) and N_j = C adj(zI − Φ) Γ_j (Faddeev–LeVerrier). With no response and no
// servo this is Φ = 1, Γ₀ = (1 − f) T, Γ₁ = f T: the integrator of discrete.h's polynomials.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vergence::stability {

enum class PlantResponse { kNone, kFirstOrder, kSecondOrder };
const char* ToString(PlantResponse r);  // "none", "first-order", "second-order"

// The robot of the sampled loop (the defaults: none, continuous: the point moves exactly with
// its command, the model of the loop without a robot).
struct RobotPlant {
  PlantResponse response = PlantResponse::kNone;
  double time_constant = 0.01;    // τ (s), first-order
  double natural_frequency = 10;  // Hz (wn = 2π this), second-order
  double damping = 1;             // ζ, second-order
  double servo_rate = 0;          // Hz: a digital inner servo at this rate (0: continuous)
  // The point moves exactly with its command: no response and no servo.
  bool Ideal() const { return response == PlantResponse::kNone && servo_rate == 0; }
  void Check() const;  // throws InputError
};

// x' = A x + B u, p = C x; the command acts `extra_latency_s` after the loop's latency.
struct ContinuousPlant {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double extra_latency_s = 0;
};

// The continuous model of `robot` (the digital servo's continuous equivalent; throws InputError
// where its tick recurrence has none: a first-order τ of at most one tick, or a second-order step
// with a real eigenvalue <= 0).
ContinuousPlant ContinuousModel(const RobotPlant& robot);

// D, N₀, N₁ of the plant at period T with the delay fraction f (coefficients highest power
// first; D monic of degree n, N₀ and N₁ of degree n − 1).
struct DiscretePlant {
  std::vector<double> den, num0, num1;
};
DiscretePlant Discretise(const ContinuousPlant& plant, double period, double delay_fraction);

}  // namespace vergence::stability
