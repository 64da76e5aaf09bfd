#include "vergence/stability/discrete.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "vergence/util/error.h"

namespace vergence::stability {

void SampledOptions::Check() const {
  Require(std::isfinite(period) && period > 0, Param("period") + ": must be > 0 seconds");
  Require(delay >= 0 && delay <= 1000,
          Param("delay") + ": must be a whole number of samples in 0..1000");
  Require(std::isfinite(gain) && gain >= 0, Param("gain") + ": must be >= 0");
  Require(std::isfinite(integral_gain) && integral_gain >= 0,
          Param("integral_gain") + ": must be >= 0");
  Require(std::isfinite(delay_fraction) && delay_fraction >= 0 && delay_fraction < 1,
          Param("delay_fraction") +
              ": must be in [0, 1) (the latency beyond whole samples, in samples)");
  robot.Check();
}

SampledOptions WithLatency(const SampledOptions& o, double latency_s) {
  Require(std::isfinite(latency_s) && latency_s >= 0, Param("latency") + ": must be >= 0 seconds");
  SampledOptions s = o;
  const double samples = latency_s / o.period;
  s.delay = static_cast<int>(std::floor(samples));
  s.delay_fraction = samples - s.delay;
  // Within rounding of a whole sample: that sample (no spurious extra root at 0).
  if (s.delay_fraction > 1 - 1e-12) {
    ++s.delay;
    s.delay_fraction = 0;
  } else if (s.delay_fraction < 1e-12) {
    s.delay_fraction = 0;
  }
  s.Check();
  return s;
}

std::string ToString(Damping d) {
  switch (d) {
    case Damping::kOverdamped:
      return "overdamped";
    case Damping::kUnderdamped:
      return "underdamped";
    default:
      return "unstable";
  }
}

namespace {

// The plant of a loop with the robot's response at its latency (sampled_plant.h), the same for
// every λ and gain: kept per thread for the last loop asked (maps ask one loop at every point).
struct LoopPlant {
  RobotPlant robot;
  double period = NAN, latency = NAN;
  int delay = 0;          // whole samples of the latency with the plant's own
  bool fraction = false;  // a fraction of a sample beyond them (N₁ acts)
  DiscretePlant plant;
};

bool SameRobot(const RobotPlant& a, const RobotPlant& b) {
  return a.response == b.response && a.time_constant == b.time_constant &&
         a.natural_frequency == b.natural_frequency && a.damping == b.damping &&
         a.servo_rate == b.servo_rate;
}

const LoopPlant& PlantOf(const SampledOptions& o) {
  thread_local LoopPlant cache;
  const double latency = o.Latency();
  if (SameRobot(cache.robot, o.robot) && cache.period == o.period && cache.latency == latency) {
    return cache;
  }
  const ContinuousPlant c = ContinuousModel(o.robot);
  const SampledOptions at = WithLatency(o, latency + c.extra_latency_s);
  cache.plant = Discretise(c, o.period, at.delay_fraction);
  cache.delay = at.delay;
  cache.fraction = at.delay_fraction > 0;
  cache.robot = o.robot;
  cache.period = o.period;
  cache.latency = latency;
  return cache;
}

// a(x) b(x), coefficients highest power first.
std::vector<Complex> Multiply(const std::vector<Complex>& a, const std::vector<Complex>& b) {
  std::vector<Complex> p(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) p[i + j] += a[i] * b[j];
  }
  return p;
}

// The loop polynomial with the plant (the header's): A(x) + B(x) with A = x^e D(x) [(x − 1)],
// B = λ K(x) N(x), K = k or k (x − 1) + T k2, N = x N₀ + N₁ or N₀.
std::vector<Complex> PlantPolynomial(const SampledOptions& o, Complex lambda) {
  const LoopPlant& lp = PlantOf(o);
  const bool pi = o.integral_gain != 0;
  std::vector<Complex> a(lp.plant.den.begin(), lp.plant.den.end());
  a.resize(a.size() + lp.delay + (lp.fraction ? 1 : 0), 0.0);  // times x^e
  if (pi) a = Multiply(a, {1.0, -1.0});
  std::vector<Complex> n(lp.plant.num0.begin(), lp.plant.num0.end());
  if (lp.fraction) {
    n.push_back(0.0);  // x N₀ + N₁
    for (size_t k = 0; k < lp.plant.num1.size(); ++k) n[k + 1] += lp.plant.num1[k];
  }
  const std::vector<Complex> gain =
      pi ? std::vector<Complex>{o.gain * lambda, (o.period * o.integral_gain - o.gain) * lambda}
         : std::vector<Complex>{o.gain * lambda};
  const std::vector<Complex> b = Multiply(gain, n);
  for (size_t k = 0; k < b.size(); ++k) a[a.size() - b.size() + k] += b[k];
  return a;
}

}  // namespace

std::vector<Complex> CharacteristicPolynomial(const SampledOptions& o, Complex lambda) {
  if (!o.robot.Ideal()) return PlantPolynomial(o, lambda);
  const int d = o.delay;
  const Complex c = o.period * o.gain * lambda;
  const double f = o.delay_fraction;
  if (f > 0) {
    if (o.integral_gain == 0) {
      // x^(d+2) - x^(d+1) + c (1 - f) x + c f
      std::vector<Complex> p(d + 3, 0.0);
      p[0] = 1.0;
      p[1] = -1.0;
      p[d + 1] += c * (1 - f);
      p[d + 2] += c * f;
      return p;
    }
    // (x - 1)² x^(d+1) + ((1 - f) x + f) (c (x - 1) + c2)
    //   = x^(d+3) - 2 x^(d+2) + x^(d+1) + c (1 - f) x² + (c2 (1 - f) - c (1 - f) + c f) x
    //     + (c2 - c) f
    const Complex c2 = o.period * o.period * o.integral_gain * lambda;
    std::vector<Complex> p(d + 4, 0.0);
    p[0] = 1.0;
    p[1] = -2.0;
    p[2] += 1.0;
    p[d + 1] += c * (1 - f);
    p[d + 2] += c2 * (1 - f) - c * (1 - f) + c * f;
    p[d + 3] += (c2 - c) * f;
    return p;
  }
  if (o.integral_gain == 0) {
    // x^(d+1) - x^d + c
    std::vector<Complex> p(d + 2, 0.0);
    p[0] = 1.0;
    p[1] = -1.0;
    p[d + 1] += c;
    return p;
  }
  // (x - 1)² x^d + c (x - 1) + T² k2 λ = x^(d+2) - 2 x^(d+1) + x^d + c x - c + T² k2 λ
  const Complex c2 = o.period * o.period * o.integral_gain * lambda;
  std::vector<Complex> p(d + 3, 0.0);
  p[0] = 1.0;
  p[1] = -2.0;
  p[2] += 1.0;
  p[d + 1] += c;  // coefficient of x^1
  p[d + 2] += -c + c2;
  return p;
}

bool SchurStable(const std::vector<Complex>& coeffs) {
  // Schur transform: p stable iff |a_0| < |a_n| and
  // q(x) = (conj(a_n) p(x) - a_0 p*(x)) / x is stable, p*(x) = x^n conj(p(1/conj x)).
  std::vector<Complex> a(coeffs.rbegin(), coeffs.rend());  // a[k] multiplies x^k
  while (a.size() > 1) {
    const size_t n = a.size() - 1;
    const Complex an = a[n], a0 = a[0];
    if (!(std::abs(a0) < std::abs(an))) return false;
    std::vector<Complex> q(n);
    for (size_t k = 1; k <= n; ++k) q[k - 1] = std::conj(an) * a[k] - a0 * std::conj(a[n - k]);
    // Normalise to keep the recursion well scaled.
    double scale = 0;
    for (const Complex& v : q) scale = std::max(scale, std::abs(v));
    if (!(scale > 0)) return false;
    for (Complex& v : q) v /= scale;
    a = std::move(q);
  }
  return true;
}

std::vector<Complex> PolynomialRoots(const std::vector<Complex>& coeffs) {
  const int n = static_cast<int>(coeffs.size()) - 1;
  if (n < 1) return {};
  Eigen::MatrixXcd companion = Eigen::MatrixXcd::Zero(n, n);
  for (int k = 0; k < n; ++k) companion(0, k) = -coeffs[k + 1] / coeffs[0];
  for (int k = 1; k < n; ++k) companion(k, k - 1) = 1.0;
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> solver(companion, false);
  std::vector<Complex> roots(n);
  for (int k = 0; k < n; ++k) roots[k] = solver.eigenvalues()(k);
  return roots;
}

namespace {

constexpr double kRealTol = 1e-9;      // |Im| below this (relative) counts as real
constexpr double kDominantTol = 1e-9;  // relative modulus tie for "dominant"

RootSummary Summarise(const Complex* roots, int n) {
  // Squared moduli: one square root at the end instead of a hypot per root.
  double max2 = 0;
  for (int k = 0; k < n; ++k) max2 = std::max(max2, std::norm(roots[k]));
  RootSummary s;
  s.max_modulus = std::sqrt(max2);
  s.stable = max2 < 1.0;
  const double dominant2 = max2 * (1 - kDominantTol) * (1 - kDominantTol);
  bool over = true;
  for (int k = 0; k < n; ++k) {
    const Complex& r = roots[k];
    const double m2 = std::norm(r);
    if (m2 < dominant2) continue;  // not dominant
    over = over && std::abs(r.imag()) <= kRealTol * std::max(1.0, std::sqrt(m2)) && r.real() >= 0;
  }
  s.shape = over ? Damping::kOverdamped : Damping::kUnderdamped;
  s.damping = s.stable ? s.shape : Damping::kUnstable;
  return s;
}

}  // namespace

RootSummary AnalyseEigenvalue(const SampledOptions& o, Complex lambda) {
  const Complex c = o.period * o.gain * lambda;
  if (o.delay_fraction > 0 || !o.robot.Ideal()) {
    const std::vector<Complex> roots = PolynomialRoots(CharacteristicPolynomial(o, lambda));
    return Summarise(roots.data(), static_cast<int>(roots.size()));
  }
  if (o.integral_gain == 0 && o.delay == 0) {
    const Complex root = 1.0 - c;
    return Summarise(&root, 1);
  }
  if (o.integral_gain == 0 && o.delay == 1) {
    const Complex w = 1.0 - 4.0 * c;
    // Real λ with real roots (the common case): real square root.
    const Complex s =
        (w.imag() == 0 && w.real() >= 0) ? Complex(std::sqrt(w.real()), 0.0) : std::sqrt(w);
    const Complex roots[2] = {0.5 * (1.0 + s), 0.5 * (1.0 - s)};
    return Summarise(roots, 2);
  }
  const std::vector<Complex> roots = PolynomialRoots(CharacteristicPolynomial(o, lambda));
  return Summarise(roots.data(), static_cast<int>(roots.size()));
}

RootSummary AnalyseEigenvalues(const SampledOptions& o, const Complex* lambdas, int count) {
  RootSummary out;
  out.stable = true;
  out.damping = Damping::kOverdamped;
  for (int i = 0; i < count; ++i) {
    const RootSummary s = AnalyseEigenvalue(o, lambdas[i]);
    out.stable = out.stable && s.stable;
    out.max_modulus = std::max(out.max_modulus, s.max_modulus);
    out.damping = std::max(out.damping, s.damping);
    out.shape = std::max(out.shape, s.shape);
  }
  if (!out.stable) out.damping = Damping::kUnstable;
  return out;
}

namespace {

// Sup of k in (0, limit] such that pred holds on all of (0, k], assuming pred holds for
// small k and fails beyond one threshold: doubling bracket then bisection.
template <typename Pred>
double Threshold(Pred pred, double start, double limit, double rel_tol, bool* unbounded) {
  *unbounded = false;
  double lo = 0, hi = start;
  if (!pred(hi)) {
    // Shrink until it holds (or give 0).
    while (hi > start * 1e-12 && !pred(hi)) hi *= 0.5;
    if (!pred(hi)) return 0.0;
    lo = hi;
    hi *= 2;
  } else {
    lo = hi;
    while (pred(hi)) {
      lo = hi;
      hi *= 2;
      if (hi > limit) {
        *unbounded = true;
        return limit;
      }
    }
  }
  while (hi - lo > rel_tol * hi) {
    const double mid = 0.5 * (lo + hi);
    (pred(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

GainBounds ComputeGainBounds(const SampledOptions& o, const Complex* lambdas, int count,
                             const GainBoundsOptions& bo) {
  GainBounds g;
  bool all_real_positive = true;
  for (int i = 0; i < count; ++i) {
    all_real_positive = all_real_positive && lambdas[i].imag() == 0 && lambdas[i].real() > 0;
  }
  if (o.integral_gain == 0 && o.delay <= 1 && o.delay_fraction == 0 && o.robot.Ideal() &&
      all_real_positive) {
    // Closed forms: d = 0: |1 - Tkλ| < 1 ⇔ k < 2/(Tλ), overdamped ⇔ k ≤ 1/(Tλ);
    // d = 1: k < 1/(Tλ) stable, k ≤ 1/(4Tλ) real roots.
    double lmax = 0;
    for (int i = 0; i < count; ++i) lmax = std::max(lmax, lambdas[i].real());
    g.k_max = (o.delay == 0 ? 2.0 : 1.0) / (o.period * lmax);
    g.k_osc = (o.delay == 0 ? 1.0 : 0.25) / (o.period * lmax);
    return g;
  }
  const double ratio = o.gain > 0 ? o.integral_gain / o.gain : o.integral_gain;
  auto at = [&](double k) {
    SampledOptions s = o;
    s.gain = k;
    s.integral_gain = ratio * k;
    return AnalyseEigenvalues(s, lambdas, count);
  };
  const double start = 1.0 / o.period;
  g.k_max = Threshold([&](double k) { return at(k).stable; }, start, bo.max_gain,
                      bo.relative_tolerance, &g.k_max_unbounded);
  bool unused;
  g.k_osc = Threshold([&](double k) { return at(k).damping == Damping::kOverdamped; }, start * 0.25,
                      bo.max_gain, bo.relative_tolerance, &unused);
  return g;
}

DelayMargins ComputeDelayMargins(const SampledOptions& o, const Complex* lambdas, int count,
                                 double max_extra_s, int steps_per_sample, double tolerance_s) {
  o.Check();
  Require(std::isfinite(max_extra_s) && max_extra_s > 0, "max extra latency: must be > 0 s");
  Require(steps_per_sample >= 1, "steps per sample: must be >= 1");
  const double base = o.Latency();
  auto summary = [&](double extra) {
    return AnalyseEigenvalues(WithLatency(o, base + extra), lambdas, count);
  };
  DelayMargins m;
  const RootSummary now = summary(0);
  m.stable_now = now.stable;
  m.overdamped_now = now.stable && now.damping == Damping::kOverdamped;
  // The first scan step where each property fails, then bisection inside that step.
  const double step = o.period / steps_per_sample;
  auto margin = [&](auto holds, bool holds_now, bool* unbounded) {
    if (!holds_now) return 0.0;
    double lo = 0;
    for (double hi = step;; hi = std::min(hi + step, max_extra_s)) {
      if (!holds(summary(hi))) {
        while (hi - lo > tolerance_s) {
          const double mid = 0.5 * (lo + hi);
          (holds(summary(mid)) ? lo : hi) = mid;
        }
        return lo;
      }
      lo = hi;
      if (hi >= max_extra_s) {
        *unbounded = true;
        return max_extra_s;
      }
    }
  };
  m.stable_s =
      margin([](const RootSummary& s) { return s.stable; }, m.stable_now, &m.stable_unbounded);
  m.overdamped_s =
      margin([](const RootSummary& s) { return s.stable && s.damping == Damping::kOverdamped; },
             m.overdamped_now, &m.overdamped_unbounded);
  return m;
}

GainLatencyMap ComputeGainLatencyMap(const SampledOptions& o, const Complex* lambdas, int count,
                                     double gain_min, double gain_max, int gain_n,
                                     double latency_min, double latency_max, int latency_n) {
  o.Check();
  Require(gain_n >= 1 && latency_n >= 1 && std::isfinite(gain_min) && gain_min >= 0 &&
              gain_max >= gain_min && std::isfinite(latency_min) && latency_min >= 0 &&
              latency_max >= latency_min && std::isfinite(gain_max) && std::isfinite(latency_max),
          "gain-latency map: gains >= 0 and latencies >= 0 as MIN:MAX:N with MIN <= MAX");
  auto sample = [](double a, double b, int n, int i) {
    return n == 1 ? a : a + (b - a) * i / (n - 1);
  };
  const double ratio = o.gain > 0 ? o.integral_gain / o.gain : 0.0;
  GainLatencyMap m;
  for (int i = 0; i < gain_n; ++i) m.gains.push_back(sample(gain_min, gain_max, gain_n, i));
  for (int j = 0; j < latency_n; ++j) {
    m.latencies.push_back(sample(latency_min, latency_max, latency_n, j));
  }
  const size_t n = static_cast<size_t>(gain_n) * latency_n;
  m.stable.assign(n, 0);
  m.overdamped.assign(n, 0);
  m.max_root_modulus.assign(n, 0.0);
  for (int i = 0; i < gain_n; ++i) {
    SampledOptions g = o;
    g.gain = m.gains[i];
    g.integral_gain = ratio * g.gain;
    for (int j = 0; j < latency_n; ++j) {
      const RootSummary s = AnalyseEigenvalues(WithLatency(g, m.latencies[j]), lambdas, count);
      const size_t k = static_cast<size_t>(j) * gain_n + i;
      m.stable[k] = s.stable;
      m.overdamped[k] = s.stable && s.damping == Damping::kOverdamped;
      m.max_root_modulus[k] = s.max_modulus;
    }
    const DelayMargins dm = ComputeDelayMargins(WithLatency(g, 0.0), lambdas, count,
                                                std::max(latency_max, g.period) * 1.05);
    m.stable_latency_limit.push_back(dm.stable_now ? dm.stable_s : NAN);
    m.overdamped_latency_limit.push_back(dm.overdamped_now ? dm.overdamped_s : NAN);
  }
  return m;
}

}  // namespace vergence::stability
