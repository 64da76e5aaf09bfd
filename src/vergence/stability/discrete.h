// Sampled-time loops with delay (paper eq. 22, generalised).
//
// With the loop closed every T seconds and the command applied d samples late, each
// eigenvalue λ of M (complex in general) gives a scalar loop:
//   P control   e[n+1] = e[n] - T k λ e[n-d]
//               characteristic polynomial  x^(d+1) - x^d + T k λ;
//   PI control  z[n+1] = z[n] + T e[n],  u = -Ĵ⁻¹(k e + k2 z) applied d samples late:
//               (x - 1)² x^d + T k λ (x - 1) + T² k2 λ.
// The loop is stable iff every root lies strictly inside the unit circle (Schur–Cohn
// recursion; companion-matrix eigenvalues give the roots themselves). A point is
// overdamped when its dominant roots (those of largest modulus) are real and
// non-negative, underdamped when stable otherwise.
// A latency that is not a whole number of samples, (d + f) T with 0 < f < 1: the command of
// image n acts from (n + d + f) T for one period, so over the sample [m, m+1) the commands
// of images m-d-1 (for f T) and m-d (for the rest) act:
//   P control   e[m+1] = e[m] - T k λ (f e[m-d-1] + (1 - f) e[m-d])
//               characteristic polynomial  x^(d+2) - x^(d+1) + T k λ ((1 - f) x + f);
//   PI control  (x - 1)² x^(d+1) + T λ ((1 - f) x + f) (k (x - 1) + T k2).
// At f = 0 these are x times the whole-sample polynomials (the same roots and one at 0).
// With the robot's response (`robot`, sampled_plant.h: the plant from the command to the point
// discretised at T with the latency, D(z), N₀(z), N₁(z)) the integrator above becomes that plant:
//   P control   x^(d+1) D(x) + k λ (x N₀(x) + N₁(x))   (f > 0; x^d D(x) + k λ N₀(x) at f = 0)
//   PI control  (x − 1) x^(d+1) D(x) + λ (k (x − 1) + T k2) (x N₀(x) + N₁(x))   (likewise)
// at the latency (d + f) T plus the plant's own (a digital servo's half tick); with no response
// and no servo (RobotPlant::Ideal) these are the polynomials above, which are used.
// Closed forms: d = 0 (P): one root 1 - Tkλ. d = 1 (P): x² - x + c, c = Tkλ, roots
// (1 ± √(1 - 4c)) / 2; exact calibration (λ = 1) is stable for k < 1/T and free of
// oscillation for k ≤ 1/(4T).
#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/stability/sampled_plant.h"

namespace vergence::stability {

using Complex = std::complex<double>;

struct SampledOptions {
  double period = 0.063;        // T, seconds (paper: 54 + 5 + 4 ms)
  int delay = 1;                // d, whole samples
  double gain = 1.0;            // k (proportional)
  double integral_gain = 0.0;   // k2 (0: P control)
  double delay_fraction = 0.0;  // f in [0, 1): latency (d + f) T
  RobotPlant robot;             // the robot's response (default: the point moves with u)
  void Check() const;           // throws InputError
  double Latency() const { return (delay + delay_fraction) * period; }  // seconds
};

// `o` with its latency set to `latency_s` (>= 0): d = floor(latency / T), f the rest.
SampledOptions WithLatency(const SampledOptions& o, double latency_s);

enum class Damping { kOverdamped, kUnderdamped, kUnstable };
std::string ToString(Damping d);

struct RootSummary {
  bool stable = false;
  Damping damping = Damping::kUnstable;
  double max_modulus = 0;  // largest root modulus (convergence factor per sample)
  // The dominant roots' shape whether stable or not: kOverdamped when they are real and
  // non-negative, else kUnderdamped (damping is this where stable, kUnstable elsewhere).
  Damping shape = Damping::kOverdamped;
};

// Coefficients (highest power first) of the characteristic polynomial for λ (with the robot's
// response where o.robot is not ideal).
std::vector<Complex> CharacteristicPolynomial(const SampledOptions& o, Complex lambda);

// All roots strictly inside the unit circle, by the Schur–Cohn recursion.
bool SchurStable(const std::vector<Complex>& coeffs_high_first);

// Roots via the eigenvalues of the companion matrix.
std::vector<Complex> PolynomialRoots(const std::vector<Complex>& coeffs_high_first);

// Stability, damping and largest root modulus of the scalar loop for λ (closed form for
// P control with d = 0 or 1 and an ideal robot, roots of the polynomial otherwise).
RootSummary AnalyseEigenvalue(const SampledOptions& o, Complex lambda);

// The same for all eigenvalues of M: stable iff each is; damping is the worst; max
// modulus the largest.
RootSummary AnalyseEigenvalues(const SampledOptions& o, const Complex* lambdas, int count);

struct GainBounds {
  double k_max = 0;              // sup of gains k such that every gain in (0, k) is stable
  double k_osc = 0;              // sup of gains k such that every gain in (0, k] is overdamped
  bool k_max_unbounded = false;  // stable up to the search limit
};

struct GainBoundsOptions {
  double relative_tolerance = 1e-10;
  double max_gain = 1e7;  // search limit (1/s)
};

// Gain limits for the eigenvalues of M (options.gain is ignored; the ratio
// integral_gain / gain is kept fixed when integral_gain > 0). Closed form for exact
// real eigenvalues with P control, d <= 1 and an ideal robot, bracketing and bisection otherwise.
GainBounds ComputeGainBounds(const SampledOptions& o, const Complex* lambdas, int count,
                             const GainBoundsOptions& bo = {});

// How much more latency the loop takes at its gain: the largest extra latency Δ (seconds) such
// that the loop is stable (overdamped) for every latency in [L, L + Δ], L = o.Latency().
// Scanned in steps of T / `steps_per_sample` up to L + max_extra_s, then bisected to
// `tolerance_s`; *_unbounded when it still holds at the end of the scan.
struct DelayMargins {
  double stable_s = 0, overdamped_s = 0;
  bool stable_unbounded = false, overdamped_unbounded = false;
  bool stable_now = false, overdamped_now = false;  // at L itself
};
DelayMargins ComputeDelayMargins(const SampledOptions& o, const Complex* lambdas, int count,
                                 double max_extra_s, int steps_per_sample = 64,
                                 double tolerance_s = 1e-9);

// The loop over a grid of gains (1/s) and total latencies (s) for the eigenvalues of M
// (options.gain and the latency of `o` are replaced at each cell; the integral gain keeps
// its ratio to the gain). Index j * gains.n + i (i along the gains, j along the latencies).
struct GainLatencyMap {
  std::vector<double> gains, latencies;
  std::vector<uint8_t> stable, overdamped;
  std::vector<double> max_root_modulus;
  // Per gain: the largest latency from 0 up to which the loop stays stable (overdamped), by
  // ComputeDelayMargins (NaN where it is not stable at zero latency).
  std::vector<double> stable_latency_limit, overdamped_latency_limit;
};
GainLatencyMap ComputeGainLatencyMap(const SampledOptions& o, const Complex* lambdas, int count,
                                     double gain_min, double gain_max, int gain_n,
                                     double latency_min, double latency_max, int latency_n);

}  // namespace vergence::stability
