#include "vergence/identify/identify.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "vergence/util/error.h"
#include "vergence/util/format.h"
#include "vergence/util/statistics.h"

namespace vergence::identify {

const char* ToString(RobotModel m) {
  switch (m) {
    case RobotModel::kDelay:
      return "delay";
    case RobotModel::kFirstOrder:
      return "first-order";
    case RobotModel::kSecondOrder:
      return "second-order";
  }
  return "delay";
}

RobotModel ParseRobotModel(const std::string& text) {
  if (text == "delay") return RobotModel::kDelay;
  if (text == "first-order") return RobotModel::kFirstOrder;
  if (text == "second-order") return RobotModel::kSecondOrder;
  throw InputError(Parameter{"model"},
                   "expected delay, first-order or second-order, got '" + text + "'");
}

void IdentifyOptions::Check() const {
  Require(std::isfinite(period) && period >= 0, Parameter{"period"},
          "must be > 0 s (or 0: the median frame interval)");
  Require(std::isfinite(period_tolerance) && period_tolerance > 0 && period_tolerance < 1,
          Parameter{"period_tolerance"}, "expected a relative tolerance in (0, 1)");
  Require(std::isfinite(max_delay) && max_delay > 0 && max_delay <= 10, Parameter{"max_delay"},
          "expected (0, 10] s");
  Require(min_frames >= 10, Parameter{"min_frames"}, "expected at least 10");
  Require(std::isfinite(servo_rate) && servo_rate >= 0 && servo_rate <= 1e5,
          Parameter{"servo_rate"}, "expected a rate in [0, 100000] Hz (0: continuous)");
}

namespace {

// State of the response between events: set point s, and e = s - p with its rate.
struct State {
  Eigen::Vector3d s, e = Eigen::Vector3d::Zero(), de = Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  // current set-point speed g u
};

// exp(A h) for A = [[0, 1], [-wn², -2 ζ wn]] (the error dynamics of the second-order
// response between command changes), as its four entries.
std::array<double, 4> OscillatorTransition(double wn, double zeta, double h) {
  const double mu = -zeta * wn, nu2 = wn * wn * (zeta * zeta - 1), x = nu2 * h * h;
  double c, s;  // cosh(nu h) and sinh(nu h) / nu, continued through nu² < 0
  if (std::abs(x) < 1e-8) {
    c = 1 + x / 2;
    s = h * (1 + x / 6);
  } else if (nu2 > 0) {
    const double nu = std::sqrt(nu2);
    c = std::cosh(nu * h);
    s = std::sinh(nu * h) / nu;
  } else {
    const double om = std::sqrt(-nu2);
    c = std::cos(om * h);
    s = std::sin(om * h) / om;
  }
  const double g = std::exp(mu * h);
  // A - mu I = [[-mu, 1], [-wn², -2 ζ wn - mu]]
  return {g * (c - mu * s), g * s, g * (-wn * wn * s), g * (c + (-2 * zeta * wn - mu) * s)};
}

void Advance(RobotModel m, const ResponseParameters& p, double h, State* x) {
  if (h <= 0) return;
  x->s += x->w * h;
  if (m == RobotModel::kFirstOrder) {
    const double tau = p.time_constant, a = std::exp(-h / tau);
    x->e = x->w * tau + (x->e - x->w * tau) * a;
  } else if (m == RobotModel::kSecondOrder) {
    const auto f = OscillatorTransition(2 * M_PI * p.natural_frequency, p.damping, h);
    const Eigen::Vector3d e = x->e, de = x->de;
    x->e = f[0] * e + f[1] * de;
    x->de = f[2] * e + f[3] * de;
  }
}

}  // namespace

namespace {

// The digital inner servo: ticks at t_0 + k / rate, each reading the latest command.
std::vector<Eigen::Vector3d> SimulateTicks(const LoopLog& log, RobotModel model,
                                           const ResponseParameters& p) {
  const size_t n = log.t.size();
  std::vector<Eigen::Vector3d> out(n);
  if (n == 0) return out;
  const double dt = 1 / p.servo_rate, t0 = log.t[0];
  const double w2 = std::pow(2 * M_PI * p.natural_frequency, 2);
  const double c = 4 * M_PI * p.damping * p.natural_frequency;
  Eigen::Vector3d s = p.start, pos = p.start, v = Eigen::Vector3d::Zero(),
                  u = Eigen::Vector3d::Zero();
  double now = t0;
  long long tick = 0;
  size_t next = 0;
  for (size_t m = 0; m < n; ++m) {
    for (double at = t0 + tick * dt; at <= log.t[m]; at = t0 + (++tick) * dt) {
      pos += (at - now) * v;
      now = at;
      while (next < n && log.t[next] + p.delay < at) u = p.gain * log.u[next++];
      const Eigen::Vector3d err = s - pos;
      if (model == RobotModel::kDelay) {
        v = u;
      } else if (model == RobotModel::kFirstOrder) {
        v = err / p.time_constant;
      } else {
        v += dt * (w2 * err + c * (u - v));
      }
      s += u * dt;
    }
    pos += (log.t[m] - now) * v;
    now = log.t[m];
    out[m] = pos;
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector3d> SimulateResponse(const LoopLog& log, RobotModel model,
                                              const ResponseParameters& p) {
  if (p.servo_rate > 0) return SimulateTicks(log, model, p);
  const size_t n = log.t.size();
  std::vector<Eigen::Vector3d> out(n);
  State x;
  x.s = p.start;
  double now = n ? log.t[0] : 0;
  size_t next = 0;  // the next command to take effect, at t[next] + delay
  for (size_t m = 0; m < n; ++m) {
    while (next < n && log.t[next] + p.delay <= log.t[m]) {
      const double at = log.t[next] + p.delay;
      Advance(model, p, at - now, &x);
      now = std::max(now, at);
      const Eigen::Vector3d w = p.gain * log.u[next];
      x.de += w - x.w;  // e' = s' - p': the set point's speed jumps, the point's does not
      x.w = w;
      ++next;
    }
    Advance(model, p, log.t[m] - now, &x);
    now = std::max(now, log.t[m]);
    out[m] = x.s - x.e;
  }
  return out;
}

namespace {

// The parameters fitted for a model, in order: delay, gain, start x, y, z, then τ (first
// order) or wn, ζ (second order).
int ParameterCount(RobotModel m) {
  return m == RobotModel::kDelay ? 5 : m == RobotModel::kFirstOrder ? 6 : 7;
}

Eigen::VectorXd Pack(RobotModel m, const ResponseParameters& p) {
  Eigen::VectorXd v(ParameterCount(m));
  v.head(5) << p.delay, p.gain, p.start.x(), p.start.y(), p.start.z();
  if (m == RobotModel::kFirstOrder) v(5) = p.time_constant;
  if (m == RobotModel::kSecondOrder) v.tail(2) << p.natural_frequency, p.damping;
  return v;
}

struct Bounds {
  Eigen::VectorXd lo, hi;
};

Bounds ParameterBounds(RobotModel m, double max_delay, double period, double servo_rate) {
  const int k = ParameterCount(m);
  const double inf = std::numeric_limits<double>::infinity();
  Bounds b{Eigen::VectorXd::Constant(k, -inf), Eigen::VectorXd::Constant(k, inf)};
  b.lo(0) = 0;
  b.hi(0) = max_delay;
  if (m == RobotModel::kFirstOrder) {
    // At one tick, v = (s - p) / τ puts the point on the set point at the next tick: a tick of
    // delay, not a lag (and below it the update overshoots).
    b.lo(5) = servo_rate > 0 ? 1 / servo_rate : 1e-4;
    b.hi(5) = 100 * period;
  }
  if (m == RobotModel::kSecondOrder) {
    b.lo(5) = 0.02;
    b.hi(5) = servo_rate > 0 ? servo_rate / 4 : 100;  // Hz
    b.lo(6) = 0.05;
    b.hi(6) = 10;
  }
  return b;
}

ResponseParameters Unpack(RobotModel m, const Eigen::VectorXd& v, double servo_rate) {
  ResponseParameters p;
  p.servo_rate = servo_rate;
  p.delay = v(0);
  p.gain = v(1);
  p.start = v.segment<3>(2);
  if (m == RobotModel::kFirstOrder) p.time_constant = v(5);
  if (m == RobotModel::kSecondOrder) {
    p.natural_frequency = v(5);
    p.damping = v(6);
  }
  return p;
}

class Problem {
 public:
  Problem(const LoopLog& log, RobotModel m, double servo_rate)
      : log_(log), m_(m), servo_rate_(servo_rate) {
    for (size_t i = 0; i < log.r.size(); ++i) {
      if (log.r[i].allFinite()) measured_.push_back(i);
    }
  }
  int Residuals() const { return 3 * static_cast<int>(measured_.size()); }
  Eigen::VectorXd Residual(const Eigen::VectorXd& v) const {
    const std::vector<Eigen::Vector3d> pred =
        SimulateResponse(log_, m_, Unpack(m_, v, servo_rate_));
    Eigen::VectorXd r(Residuals());
    for (size_t j = 0; j < measured_.size(); ++j) {
      r.segment<3>(3 * j) = pred[measured_[j]] - log_.r[measured_[j]];
    }
    return r;
  }
  // Central differences (the delay's effect is piecewise smooth: kinks where a shifted
  // command change crosses a frame time).
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& v, const Bounds& b) const {
    Eigen::MatrixXd J(Residuals(), v.size());
    for (int k = 0; k < v.size(); ++k) {
      // The delay: wide enough to span several of the steps a digital servo's ticks make.
      const double h = k == 0 ? (servo_rate_ > 0 ? 0.1 / servo_rate_ : 2e-4)
                              : 1e-6 * std::max(1.0, std::abs(v(k)));
      Eigen::VectorXd a = v, c = v;
      a(k) = std::min(v(k) + h, b.hi(k));
      c(k) = std::max(v(k) - h, b.lo(k));
      J.col(k) = (Residual(a) - Residual(c)) / (a(k) - c(k));
    }
    return J;
  }
  RobotModel model() const { return m_; }

 private:
  const LoopLog& log_;
  RobotModel m_;
  double servo_rate_;
  std::vector<size_t> measured_;
};

// Levenberg–Marquardt with the parameters clamped to their bounds.
// With `fix_delay` the delay stays where it is (a digital servo's ticks make the cost a
// staircase in the delay, without a slope to follow: it is scanned instead).
Eigen::VectorXd Minimise(const Problem& pr, Eigen::VectorXd v, const Bounds& b, bool fix_delay,
                         int max_iterations, int* iterations) {
  auto clamp = [&](Eigen::VectorXd x) { return x.cwiseMax(b.lo).cwiseMin(b.hi).eval(); };
  v = clamp(v);
  double cost = pr.Residual(v).squaredNorm(), lambda = 1e-3;
  int it = 0;
  for (; it < max_iterations; ++it) {
    Eigen::MatrixXd J = pr.Jacobian(v, b);
    if (fix_delay) J.col(0).setZero();
    const Eigen::VectorXd r = pr.Residual(v);
    Eigen::MatrixXd H = J.transpose() * J;
    if (fix_delay) H(0, 0) = 1;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    while (lambda < 1e12) {
      Eigen::MatrixXd A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd next = clamp(v - A.ldlt().solve(g));
      const double c = pr.Residual(next).squaredNorm();
      if (std::isfinite(c) && c < cost) {
        const double gain = cost - c;
        v = next;
        cost = c;
        lambda = std::max(lambda / 4, 1e-12);
        improved = gain > 1e-12 * cost;
        break;
      }
      lambda *= 8;
    }
    if (!improved) break;
  }
  *iterations = it;
  return v;
}

// A digital servo's cost is constant in the delay between the delays at which a command's
// effect moves to another tick (t_n + d crossing a tick): the midpoints of those intervals in
// [lo, hi], at most `cap` of them (evenly thinned).
std::vector<double> TickDelays(const LoopLog& log, double servo_rate, double lo, double hi,
                               size_t cap) {
  const double dt = 1 / servo_rate, t0 = log.t.empty() ? 0 : log.t[0];
  std::vector<double> phase;
  for (double t : log.t) phase.push_back(std::fmod(t - t0, dt));
  std::sort(phase.begin(), phase.end());
  phase.erase(std::unique(phase.begin(), phase.end(),
                          [&](double a, double b) { return b - a < 1e-9 * dt; }),
              phase.end());
  std::vector<double> cuts;
  for (double k = std::floor(lo / dt); k * dt <= hi + dt; ++k) {
    for (double p : phase) {
      const double d = k * dt + (p > 0 ? dt - p : 0);
      if (d >= lo && d <= hi) cuts.push_back(d);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  std::vector<double> mid;
  if (cuts.empty() || cuts.front() > lo) mid.push_back(lo);
  for (size_t i = 0; i + 1 < cuts.size(); ++i) mid.push_back(0.5 * (cuts[i] + cuts[i + 1]));
  if (!cuts.empty() && cuts.back() < hi) mid.push_back(0.5 * (cuts.back() + hi));
  if (mid.size() <= cap) return mid;
  std::vector<double> thin;
  for (size_t i = 0; i < cap; ++i) thin.push_back(mid[i * mid.size() / cap]);
  return thin;
}

// σ of a response parameter at index k; the reason it is not identifiable, or "".
std::string Unidentifiable(const Eigen::VectorXd& v, const Eigen::VectorXd& sd, const Bounds& b,
                           int k, const char* what, const char* unit) {
  const double span = 1e-3 * std::max(std::abs(v(k)), 1e-3);
  if (v(k) - b.lo(k) < span || b.hi(k) - v(k) < span) {
    return util::Format(
        "%s: the fit runs to the edge of its range (%g %s): this run does not "
        "constrain it",
        what, v(k), unit);
  }
  if (!(sd(k) < 0.5 * std::abs(v(k)))) {
    return util::Format(
        "%s: %g ± %g %s, σ above half the value: the response to this run's "
        "commands does not pin it",
        what, v(k), sd(k), unit);
  }
  return "";
}

ModelFit FitModel(const LoopLog& log, RobotModel m, const std::vector<ResponseParameters>& starts,
                  double max_delay, double period, double servo_rate) {
  const Problem pr(log, m, servo_rate);
  const Bounds b = ParameterBounds(m, max_delay, period, servo_rate);
  ModelFit best;
  double best_cost = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_v;
  const bool ticks = servo_rate > 0;
  // Continuous: every start with the delay free. Ticks: every start at each delay of a grid
  // (an eighth of a period apart, a quarter of a period either side of the start's).
  for (const ResponseParameters& s : starts) {
    std::vector<double> delays = {NAN};
    if (ticks) {
      delays.clear();
      for (int j = -2; j <= 2; ++j) {
        const double d = s.delay + j * period / 8;
        if (d >= 0 && d <= b.hi(0)) delays.push_back(d);
      }
    }
    for (double d : delays) {
      int iterations = 0;
      Eigen::VectorXd v0 = Pack(m, s);
      if (ticks) v0(0) = d;
      const Eigen::VectorXd v = Minimise(pr, v0, b, ticks, ticks ? 20 : 200, &iterations);
      const double c = pr.Residual(v).squaredNorm();
      if (c < best_cost) {
        best_cost = c;
        best_v = v;
        best.iterations = iterations;
      }
    }
  }
  const int n = pr.Residuals(), k = static_cast<int>(best_v.size());
  double delay_std = NAN;
  if (ticks) {
    // The delay's profile: the cost minimised over the other parameters at each of the
    // delays between tick crossings within half a period of the grid's best, σ from the parabola
    // through the profile near its minimum (profile likelihood: s² / a for cost ≈ a (d - d*)² + c).
    std::vector<std::pair<double, double>> profile;
    auto scan = [&](double centre, double half) {
      Eigen::VectorXd v = best_v;
      for (double d : TickDelays(log, servo_rate, std::max(0.0, centre - half),
                                 std::min(b.hi(0), centre + half), 400)) {
        v(0) = d;
        int iterations = 0;
        v = Minimise(pr, v, b, true, 4, &iterations);
        const double c = pr.Residual(v).squaredNorm();
        profile.emplace_back(d, c);
        if (c < best_cost) {
          best_cost = c;
          best_v = v;
        }
      }
    };
    scan(best_v(0), period / 2);
    int iterations = 0;
    best_v = Minimise(pr, best_v, b, true, 200, &iterations);
    best_cost = pr.Residual(best_v).squaredNorm();
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (const auto& [d, c] : profile) {
      const double x = d - best_v(0);
      if (std::abs(x) > period / 4) continue;
      const Eigen::Vector3d row(x * x, x, 1);
      A += row * row.transpose();
      y += row * c;
    }
    const Eigen::Vector3d q = A.completeOrthogonalDecomposition().solve(y);
    const double s2 = best_cost / std::max(1, n - k);
    delay_std = q(0) > 0 ? std::sqrt(s2 / q(0)) : INFINITY;
    // At least the resolution of the staircase: the cost is flat over the interval of delays
    // between the tick crossings about the best (σ of a uniform over its width).
    double width = INFINITY;
    for (const auto& [d, c] : profile) {
      if (d != best_v(0)) width = std::min(width, std::abs(d - best_v(0)));
    }
    if (std::isfinite(width)) delay_std = std::max(delay_std, width / std::sqrt(12.0));
  }
  best.model = m;
  best.parameters = Unpack(m, best_v, servo_rate);
  best.parameter_count = k;
  best.residual_rms = std::sqrt(best_cost / n);
  best.aic = n * std::log(std::max(best_cost, 1e-300) / n) + 2 * k;
  best.predicted = SimulateResponse(log, m, best.parameters);
  const Eigen::MatrixXd J = pr.Jacobian(best_v, b);
  const double s2 = best_cost / std::max(1, n - k);
  const Eigen::MatrixXd cov =
      s2 * (J.transpose() * J).completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::VectorXd sd = cov.diagonal().cwiseMax(0).cwiseSqrt();
  best.delay = {best_v(0), ticks ? delay_std : sd(0)};
  best.gain = {best_v(1), sd(1)};
  auto response = [&](int idx, const char* what, const char* unit) {
    Estimate e{best_v(idx), sd(idx)};
    e.reason = Unidentifiable(best_v, sd, b, idx, what, unit);
    if (!e.reason.empty()) {
      e.identifiable = false;
      e.value = e.std = NAN;
    }
    return e;
  };
  if (m == RobotModel::kFirstOrder) best.time_constant = response(5, "time constant", "s");
  if (m == RobotModel::kSecondOrder) {
    best.natural_frequency = response(5, "natural frequency", "Hz");
    best.damping = response(6, "damping", "");
    // A frequency the run does not pin leaves the damping without meaning, and the reverse.
    if (!best.natural_frequency.identifiable || !best.damping.identifiable) {
      const std::string why =
          best.natural_frequency.identifiable ? best.damping.reason : best.natural_frequency.reason;
      for (Estimate* e : {&best.natural_frequency, &best.damping}) {
        if (e->identifiable) *e = {NAN, NAN, false, why};
      }
    }
  }
  return best;
}

// The gain and start of `model` at the delay and response of `p` (the response is linear in
// both: the point is start + gain times the response to the commands from rest at 0): linear
// least squares.
ResponseParameters LinearAt(const LoopLog& log, RobotModel model, ResponseParameters p,
                            double* cost) {
  p.gain = 1;
  p.start = Eigen::Vector3d::Zero();
  const std::vector<Eigen::Vector3d> s = SimulateResponse(log, model, p);
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d y = Eigen::Vector4d::Zero();
  for (size_t i = 0; i < s.size(); ++i) {
    if (!log.r[i].allFinite()) continue;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector4d row = Eigen::Vector4d::Zero();
      row(0) = s[i](a);
      row(1 + a) = 1;
      A += row * row.transpose();
      y += row * log.r[i](a);
    }
  }
  const Eigen::Vector4d x = A.completeOrthogonalDecomposition().solve(y);
  p.gain = x(0);
  p.start = x.tail<3>();
  *cost = 0;
  const std::vector<Eigen::Vector3d> pred = SimulateResponse(log, model, p);
  for (size_t i = 0; i < s.size(); ++i) {
    if (log.r[i].allFinite()) *cost += (pred[i] - log.r[i]).squaredNorm();
  }
  return p;
}

// The delays searched in [lo, hi]: those between the tick crossings at a digital servo's rate
// (at most `cap`), else steps of a twentieth of the period.
std::vector<double> DelayGrid(const LoopLog& log, double servo_rate, double period, double lo,
                              double hi, size_t cap) {
  if (servo_rate > 0) return TickDelays(log, servo_rate, lo, hi, cap);
  std::vector<double> delays;
  const int steps = std::max(10, static_cast<int>(std::ceil((hi - lo) / (period / 20))));
  for (int i = 0; i <= steps; ++i) delays.push_back(lo + (hi - lo) * i / steps);
  return delays;
}

// The first-order start: the delay and τ of least cost over a grid (τ from one servo tick, or
// 1 ms, to three periods, 16 steps a decade; the delays up to the delay fit's `delay.delay`,
// where a lag makes the delay model's delay longer), gain and start linear at each.
ResponseParameters ScanFirstOrder(const LoopLog& log, const ResponseParameters& delay,
                                  double period, double servo_rate, double max_delay) {
  const double tau_lo = servo_rate > 0 ? 1 / servo_rate : 1e-3;
  const double tau_hi = 3 * period;
  const std::vector<double> delays =
      DelayGrid(log, servo_rate, period, 0, std::min(max_delay, delay.delay + period / 4), 600);
  ResponseParameters best = delay;
  double best_cost = std::numeric_limits<double>::infinity();
  const int per_decade = 16;
  const int n = static_cast<int>(std::ceil(per_decade * std::log10(tau_hi / tau_lo)));
  for (int i = 0; i <= n; ++i) {
    ResponseParameters p = delay;
    p.time_constant = tau_lo * std::pow(tau_hi / tau_lo, double(i) / n);
    for (double d : delays) {
      if (d > delay.delay + period / 4) continue;
      p.delay = d;
      double cost = 0;
      const ResponseParameters fit = LinearAt(log, RobotModel::kFirstOrder, p, &cost);
      if (cost < best_cost) best_cost = cost, best = fit;
    }
  }
  return best;
}

}  // namespace

stability::RobotPlant SampledRobot(RobotModel model, double time_constant, double natural_frequency,
                                   double damping, double servo_rate) {
  stability::RobotPlant r;
  r.servo_rate = servo_rate;
  if (model == RobotModel::kFirstOrder) {
    r.response = stability::PlantResponse::kFirstOrder;
    r.time_constant = time_constant;
  } else if (model == RobotModel::kSecondOrder) {
    r.response = stability::PlantResponse::kSecondOrder;
    r.natural_frequency = natural_frequency;
    r.damping = damping;
  }
  return r;
}

LoopIdentification IdentifyLoop(const LoopLog& log, const IdentifyOptions& o) {
  o.Check();
  LoopIdentification out;
  const std::string& file = log.source;
  out.frames = static_cast<int>(log.t.size());
  for (const Eigen::Vector3d& r : log.r) out.measured_frames += r.allFinite();
  Require(out.measured_frames >= o.min_frames,
          util::Format("too few frames: expected at least %d frames with a measured point, got "
                       "%d (of %d)",
                       o.min_frames, out.measured_frames, out.frames),
          file);
  // The period, and every frame interval within tolerance of it.
  std::vector<double> dt;
  for (size_t i = 1; i < log.t.size(); ++i) {
    const double d = log.t[i] - log.t[i - 1];
    Require(d > 0, "time stamps out of order: expected t to increase", file, log.line[i], "t");
    dt.push_back(d);
  }
  out.period_given = o.period > 0;
  out.period = out.period_given ? o.period : util::Median(dt);
  size_t worst = 0;
  for (size_t i = 0; i < dt.size(); ++i) {
    const double dev = std::abs(dt[i] - out.period) / out.period;
    if (dev > out.period_spread) {
      out.period_spread = dev;
      worst = i;
    }
  }
  Require(out.period_spread <= o.period_tolerance,
          util::Format("the frame interval %g s (from the previous frame) differs from the period "
                       "%g s (%s) by %.1f %%: expected at most %s = %.1f %%",
                       dt.empty() ? 0.0 : dt[worst], out.period,
                       out.period_given ? "given" : "the median interval", 100 * out.period_spread,
                       Param("period_tolerance").c_str(), 100 * o.period_tolerance),
          file, log.line.empty() ? 0 : log.line[worst + 1], "t");
  double command_max = 0;
  for (const Eigen::Vector3d& u : log.u)
    command_max = std::max(command_max, u.cwiseAbs().maxCoeff());
  Require(command_max > 0,
          "no excitation: every command is zero (expected a run in which the robot was "
          "commanded to move)",
          file);
  const double max_delay = std::min(o.max_delay, 0.5 * (log.t.back() - log.t.front()));

  // The delay: a 1-D search (linear in gain and start at each delay), then refined.
  double best_cost = std::numeric_limits<double>::infinity();
  ResponseParameters start;
  for (double d : DelayGrid(log, o.servo_rate, out.period, 0, max_delay, 4000)) {
    double cost = 0;
    ResponseParameters at;
    at.servo_rate = o.servo_rate;
    at.delay = d;
    const ResponseParameters p = LinearAt(log, RobotModel::kDelay, at, &cost);
    if (cost < best_cost) {
      best_cost = cost;
      start = p;
    }
  }
  out.delay_fit = FitModel(log, RobotModel::kDelay, {start}, max_delay, out.period, o.servo_rate);
  const Estimate& g = out.delay_fit.gain;
  Require(g.value > 5 * g.std && g.value > 1e-3,
          util::Format("no excitation: the measured point does not follow the commands (gain "
                       "%g ± %g; expected a robot that moved with its commands)",
                       g.value, g.std),
          file);
  out.fit = out.delay_fit;
  if (o.model != RobotModel::kDelay) {
    std::vector<ResponseParameters> starts;
    ResponseParameters s = out.delay_fit.parameters;
    if (o.model == RobotModel::kFirstOrder) {
      // The delay model takes a lag for delay (d ≈ delay + τ): each start's delay is the delay
      // fit's less its τ.
      // The delay and τ scanned together (the cost is a fine staircase in the delay at a
      // digital servo's rate): τ on a log grid, the delay below the delay fit's.
      starts.push_back(ScanFirstOrder(log, s, out.period, o.servo_rate, max_delay));
      const double d0 = s.delay;
      for (double tau : {0.25, 1.0, 3.0}) {
        s.time_constant = tau * out.period;
        s.delay = std::max(0.0, d0 - s.time_constant);
        starts.push_back(s);
      }
    } else {
      for (double f : {1.0, 2.0, 4.0, 8.0}) {
        for (double z : {0.3, 0.7, 1.2}) {
          s.natural_frequency = f;
          s.damping = z;
          starts.push_back(s);
        }
      }
    }
    out.fit = FitModel(log, o.model, starts, max_delay, out.period, o.servo_rate);
    const ModelFit& f = out.fit;
    const bool pinned = f.model == RobotModel::kFirstOrder
                            ? f.time_constant.identifiable
                            : f.natural_frequency.identifiable && f.damping.identifiable;
    out.richer_warranted = pinned && f.aic < out.delay_fit.aic;
  }
  const ModelFit& chosen = out.richer_warranted ? out.fit : out.delay_fit;
  out.timing.period = out.period;
  const ResponseParameters& cp = chosen.parameters;
  out.timing.robot =
      SampledRobot(chosen.model, cp.time_constant, cp.natural_frequency, cp.damping, o.servo_rate);
  out.timing = stability::WithLatency(out.timing, chosen.delay.value);
  const stability::Complex lambda(chosen.gain.value, 0);
  out.bounds = stability::ComputeGainBounds(out.timing, &lambda, 1);
  return out;
}

}  // namespace vergence::identify
