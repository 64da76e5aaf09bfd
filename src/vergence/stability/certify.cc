#include "vergence/stability/certify.h"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>
#include <vector>

#include "vergence/control/reduction.h"
#include "vergence/geometry/matrix3.h"
#include "vergence/geometry/stereo.h"
#include "vergence/geometry/stereo_constants.h"
#include "vergence/stability/rig_kernel.h"
#include "vergence/stability/sampled_kernel.h"
#include "vergence/util/error.h"
#include "vergence/util/parallel.h"
#include "vergence/util/progress.h"

namespace vergence::stability {

const char* ToString(CellLabel label) {
  switch (label) {
    case CellLabel::kUndecided:
      return "undecided";
    case CellLabel::kProvedStable:
      return "proved_stable";
    case CellLabel::kProvedUnstable:
      return "proved_unstable";
    case CellLabel::kInvalid:
      return "invalid";
  }
  return "undecided";
}

void CertifyOptions::Check() const {
  Require(std::isfinite(min_cell) && min_cell >= 0,
          "certify min cell: expected a length >= 0 (m), got " + std::to_string(min_cell));
  Require(threads >= 0 && threads <= 1024, Param("threads") + ": expected 0 (all cores) .. 1024");
  if (sampled) {
    sampled_options.Check();
    Require(CoefficientTestCovers(sampled_options),
            Param("certify") +
                ": the sampled loop is certified for P control with a whole-sample delay "
                "and an ideal robot (no " +
                Param("integral_gain") + ", " + Param("latency") +
                " a whole number of periods, no robot response)");
    Require(sampled_options.delay <= 16, Param("certify") + ": a delay of at most 16 samples");
  }
}

bool CanCertify(const MapProblem& problem, std::string* why) {
  if (problem.planar) return true;
  if (control::DroppedRow(problem.projection) >= 0) return true;
  if (why) {
    *why = Param("certify") +
           ": rig maps are certified for the drop-row reductions drop1..drop4 (got " +
           control::ToString(problem.projection) + ")";
  }
  return false;
}

Interval CellBounds(const GridAxis& axis, int i) {
  if (axis.n <= 1) return Interval(axis.min);
  const double h = axis.Step();
  const double lo = i == 0 ? axis.Value(0) - 0.5 * h : 0.5 * (axis.Value(i - 1) + axis.Value(i));
  const double hi =
      i == axis.n - 1 ? axis.Value(i) + 0.5 * h : 0.5 * (axis.Value(i) + axis.Value(i + 1));
  return {lo, hi};
}

Certifier::Frames2 Certifier::FramesOf(const PlanarIntervalCalibration& c) {
  Frames2 f;
  const Interval th[2] = {c.theta1, c.theta2};
  for (int i = 0; i < 2; ++i) {
    f.cx[i] = (i == 0 ? Interval(-0.5) : Interval(0.5)) * c.baseline;
    const Interval co = Cos(th[i]), si = Sin(th[i]);
    f.ax[i] = co;
    f.az[i] = -si;
    f.bx[i] = si;
    f.bz[i] = co;
  }
  return f;
}

Certifier::Certifier(const MapProblem& problem, const CertifyOptions& options)
    : planar_(problem.planar), options_(options) {
  options_.Check();
  std::string why;
  const bool can = CanCertify(problem, &why);  // before `why` is read
  Require(can, why);
  if (options_.sampled) arcs_ = CircleArcs(planar_ ? 2 : 3, options_.sampled_options.delay);
  if (planar_) {
    const PlanarCalibration& t = problem.planar_problem.truth;
    const PlanarCalibration& e = problem.planar_problem.estimate;
    truth2_ = FramesOf({t.baseline, t.theta1, t.theta2});
    est2_ = FramesOf({e.baseline, e.theta1, e.theta2});
    return;
  }
  drop_ = control::DroppedRow(problem.projection);
  const geometry::StereoViews<double> tv = geometry::MakeViews(problem.truth, problem.estimate);
  const geometry::StereoViews<double> ev = geometry::MakeViews(problem.estimate);
  for (int i = 0; i < 2; ++i) {
    const geometry::Camera& cam = problem.estimate.cameras[i];
    const Eigen::Matrix3d k_map = cam.K.inverse() * cam.K;
    for (int r = 0; r < 3; ++r) {
      est_c_[i][r] = cam.c(r);
      for (int c = 0; c < 3; ++c) {
        est_R_[i][3 * r + c] = cam.R(r, c);
        k_map_[i][3 * r + c] = k_map(r, c);
      }
    }
  }
  for (int i = 0; i < 2; ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        tP_[i][3 * r + c] = tv[i].P(r, c);
        eP_[i][3 * r + c] = ev[i].P(r, c);
      }
      tc_[i][r] = tv[i].c(r);
      ec_[i][r] = ev[i].c(r);
    }
  }
}

CellLabel Certifier::Box(const Interval& x, const Interval& y, const Interval& z,
                         Scratch* scratch) const {
  if (planar_) return Planar(truth2_, x, z, scratch);
  return Rig(x, y, z, scratch);
}

CellLabel Certifier::PlanarBox(const PlanarIntervalCalibration& truth, const Interval& x,
                               const Interval& z) const {
  VERGENCE_CHECK(planar_, "PlanarBox: a planar problem");
  return Planar(FramesOf(truth), x, z, nullptr);
}

namespace {

// Plain doubles for the point guesses (Certifier::PointGuess) through the same templates.
inline Interval ToInterval(double v) { return Interval(v); }
inline double Sqr(double v) { return v * v; }

// Schur–Cohn step-down on the coefficients of the monic p (n low-order coefficients, affine
// forms over the box): kProvedStable when every reflection coefficient is proved inside
// (−1, 1), kProvedUnstable when one is proved outside after all earlier ones were proved
// inside, else undecided.
template <class S>
CellLabel SchurAffine(std::vector<S> cur) {
  std::vector<S> next(cur.size());
  for (int m = static_cast<int>(cur.size()); m >= 1; --m) {
    const S a0 = cur[0];
    const S a2 = a0 * a0;
    const Interval a2_i = ToInterval(a2);
    if (a2_i.lo >= 1) return CellLabel::kProvedUnstable;
    if (!(a2_i.hi < 1)) return CellLabel::kUndecided;
    const S r = Reciprocal(S(1.0) - a2);
    for (int k = 1; k < m; ++k) next[k - 1] = (cur[k] - a0 * cur[m - k]) * r;
    cur.swap(next);
  }
  return CellLabel::kProvedStable;
}

// A piece whose side is the minimum cell but for the rounding of the halvings' midpoints (a
// relative 1e-9) is not halved again.
constexpr double kMinCellSlack = 1 + 1e-9;

// The arcs of the unit-circle test (CircleArcs).
constexpr int kArcStart = kCircleArcStart, kArcDepth = kCircleArcDepth;
constexpr int kArcTreeNodes = (2 << kArcDepth) - 1;

}  // namespace

// w = z^d (z − 1) and its powers over each arc, in the first-order form of ArcPowers: on
// z = e^{iθ}, w^k = (e^{i(d+1)θ} − e^{idθ})^k = Σ_j C(k, j) (−1)^(k−j) e^{i f_j θ} with
// f_j = d k + j, and e^{i f (θm + h s)} = e^{i f θm} (1 + i f h s + R), |R| <= (f h)² / 2.
namespace {
// An upper bound of the distance from mid (a double inside v) to either end of v.
double Radius(const Interval& v, double mid) {
  return NextUp(NextUp(std::max(mid - v.lo, v.hi - mid)));
}
}  // namespace

std::vector<Certifier::ArcPowers> CircleArcs(int dim, int d) {
  const Interval pi(3.141592653589793, 3.1415926535897936);  // encloses π
  std::vector<Certifier::ArcPowers> arcs(static_cast<size_t>(kArcStart) * kArcTreeNodes);
  std::vector<Interval> theta(kArcTreeNodes);
  for (int s = 0; s < kArcStart; ++s) {
    const Interval lo = pi * Interval(static_cast<double>(s)) / Interval(double{kArcStart});
    const Interval hi = pi * Interval(static_cast<double>(s + 1)) / Interval(double{kArcStart});
    theta[0] = Hull(lo, hi);
    for (int j = 0; j < kArcTreeNodes; ++j) {
      const Interval& t = theta[j];
      if (2 * j + 2 < kArcTreeNodes) {
        const double mid = t.Mid();
        theta[2 * j + 1] = Interval(t.lo, mid);
        theta[2 * j + 2] = Interval(mid, t.hi);
      }
      // Every θ of the arc is θm + h s with |s| <= 1.
      const double mid = t.Mid();
      const Interval h(NextUp(NextUp(std::max(mid - t.lo, t.hi - mid))));
      Certifier::ArcPowers& a = arcs[static_cast<size_t>(s) * kArcTreeNodes + j];
      // |w| <= 2 sin(θ/2), increasing on [0, π], so at most wmax over the arc; |w'| =
      // |i d w + i e^{i(d+1)θ}| <= d |w| + 1 and |w''| = |−d² w − (2d + 1) e^{i(d+1)θ}| <=
      // d² |w| + 2d + 1.
      const Interval wmax(0.0, (Interval(2.0) * Sin(Interval(t.hi) * Interval(0.5))).hi);
      const Interval dd(static_cast<double>(d));
      const Interval w1 = dd * wmax + Interval(1.0);
      const Interval w2 = dd * dd * wmax + Interval(2.0 * d + 1.0);
      for (int k = 1; k <= dim; ++k) {
        Interval re(0.0), im(0.0), d_re(0.0), d_im(0.0), curvature(0.0);
        double binomial = 1;  // C(k, i), exact
        for (int i = 0; i <= k; ++i) {
          const Interval c(((k - i) % 2 ? -1.0 : 1.0) * binomial);
          const Interval f(static_cast<double>(d * k + i));
          const Interval phase = f * Interval(mid);
          const Interval co = Cos(phase), si = Sin(phase);
          re += c * co;
          im += c * si;
          d_re -= c * f * si;
          d_im += c * f * co;
          curvature += Interval(std::abs(c.lo)) * f * f;
          binomial = binomial * (k - i) / (i + 1);
        }
        a.re[k - 1] = re;
        a.im[k - 1] = im;
        a.d_re[k - 1] = d_re * h;
        a.d_im[k - 1] = d_im * h;
        // |(w^k)''| is at most Σ |C(k, j)| f_j² (from the sum above) and, by the chain rule,
        // at most k (k − 1) |w|^(k−2) |w'|² + k |w|^(k−1) |w''|: the second is what keeps the
        // remainder in proportion to w^k near θ = 0, where the sum's terms cancel and w → 0.
        Interval chain = Interval(static_cast<double>(k)) * w2;
        for (int q = 1; q < k; ++q) chain = chain * wmax;
        if (k >= 2) {
          Interval first = Interval(static_cast<double>(k * (k - 1))) * Sqr(w1);
          for (int q = 2; q < k; ++q) first = first * wmax;
          chain = chain + first;
        }
        const double bound = std::min(curvature.hi, chain.hi);
        a.rem[k - 1] = (Interval(0.5) * Interval(bound) * Sqr(h)).hi;
        const Interval* value[2] = {&a.re[k - 1], &a.im[k - 1]};
        const Interval* slope[2] = {&a.d_re[k - 1], &a.d_im[k - 1]};
        for (int part = 0; part < 2; ++part) {
          double* f = a.form[part][k - 1];
          const double rad = Radius(*value[part], f[0] = value[part]->Mid());
          const double slope_rad = Radius(*slope[part], f[1] = slope[part]->Mid());
          f[2] = internal::UpSum(rad + slope_rad + a.rem[k - 1]);
        }
      }
    }
  }
  return arcs;
}

namespace {

// One of w^k's parts over an arc (ArcPowers::form) as an affine form whose last symbol is the
// arc's s.
template <int M>
Affine<M> ArcForm(const double form[3]) {
  Affine<M> o(form[0]);
  o.g[M - 1] = form[1];
  o.err = form[2];
  return o;
}

// a (over the box's N symbols) times an arc form c + g s ± e (s the last of N + 1 symbols):
// operator* for the two forms, with the terms of their symbols that are 0 left out.
template <int N>
inline Affine<N + 1> TimesArcForm(const Affine<N>& a, const double form[3]) {
  const double bc = form[0], bg = form[1], be = form[2];
  Affine<N + 1> o;
  o.c = a.c * bc;
  double rounding = std::abs(o.c), ra = a.err;
  for (int k = 0; k < N; ++k) {
    o.g[k] = a.g[k] * bc;
    rounding += std::abs(o.g[k]);
    ra += std::abs(a.g[k]);
  }
  o.g[N] = a.c * bg;
  rounding += std::abs(o.g[N]);
  // |a.c| e + |c| a.err + (Σ|a.g| + a.err)(|g| + e), each product rounded up.
  const double e = NextUp(std::abs(a.c) * be) + NextUp(std::abs(bc) * a.err) +
                   NextUp(internal::UpSum(ra) * NextUp(std::abs(bg) + be));
  o.err = internal::UpSum(e + internal::kAffineRel * rounding);
  return o;
}

// The form over the box's symbols with one more (the arc's s) that it does not depend on.
template <int N>
Affine<N + 1> Lift(const Affine<N>& a) {
  Affine<N + 1> o;
  o.c = a.c;
  for (int k = 0; k < N; ++k) o.g[k] = a.g[k];
  o.err = a.err;
  return o;
}

// True when w³ + A w² + B w + C (dim 3; w² + A w + B for dim 2), w = z^d (z − 1), has no zero
// on the unit circle for any coefficients the affine forms A, B, C take together (the box's
// points share the forms' symbols, so the correlation between the coefficients is kept): the
// arcs of θ ∈ [0, π] (the coefficients are real, so the lower half mirrors it) are descended
// until the polynomial's enclosure over each excludes 0. Over an arc the polynomial is an
// affine form in the box's symbols and the arc's s (ArcPowers' first-order form, so the
// enclosure's width beyond the coefficients' spread shrinks with the square of the arc's); 0
// is excluded by its real or imaginary part, its component along the centre's value, or its
// component across the centre's slope in s (where the first-order term cancels). An arc that
// needs more than kArcDepth halvings leaves the box to be split instead.
//
// The descent starts from the arcs of `scratch->frontier` where it holds a partition (the
// arcs the last successful call excluded 0 on), else from the kArcStart whole arcs; on success
// the arcs it excluded 0 on become the frontier. Either start covers [0, π].
template <int N>
bool NoRootOnUnitCircle(int dim, const std::vector<Certifier::ArcPowers>& arcs, const Affine<N>& A,
                        const Affine<N>& B, const Affine<N>& C, Certifier::Scratch* scratch) {
  using T = Affine<N + 1>;
  // Of w⁰, w¹, w² (w^dim: 1).
  const Affine<N>* coef[3] = {dim == 3 ? &C : &B, dim == 3 ? &B : &A, &A};
  const T coef0 = Lift(*coef[0]);
  // Whether 0 is excluded from the polynomial's enclosure over arc `node` (global index).
  auto excluded = [&](int node) {
    const Certifier::ArcPowers& w = arcs[static_cast<size_t>(node)];
    const int n = dim - 1;
    T re = ArcForm<N + 1>(w.form[0][n]) + coef0;
    T im = ArcForm<N + 1>(w.form[1][n]);
    for (int k = 1; k < dim; ++k) {
      re += TimesArcForm(*coef[k], w.form[0][k - 1]);
      im += TimesArcForm(*coef[k], w.form[1][k - 1]);
    }
    const Interval re_i = ToInterval(re), im_i = ToInterval(im);
    if (!re_i.ContainsZero() || !im_i.ContainsZero()) return true;
    // Re(conj(u) p) for a fixed direction u is 0 where p is: u = the centre value p_c, and
    // u = i times the centre's slope in s.
    if (!ToInterval(re.c * re + im.c * im).ContainsZero()) return true;
    return !ToInterval(re.g[N] * im - im.g[N] * re).ContainsZero();
  };
  std::vector<int>* done = scratch ? &scratch->next : nullptr;
  if (done) done->clear();
  // A stack of arcs (global indices), the pending ones in the order of θ from its top; a
  // failed arc is replaced by its two halves, so it holds at most the start's arcs and one
  // more for each level of descent.
  int stack_local[kArcStart + kArcDepth + 2];
  const std::vector<int>* start =
      scratch && !scratch->frontier.empty() ? &scratch->frontier : nullptr;
  int top = 0;
  int* stack = stack_local;
  if (start) {
    scratch->stack.resize(start->size() + kArcDepth + 2);
    stack = scratch->stack.data();
    for (auto it = start->rbegin(); it != start->rend(); ++it) stack[top++] = *it;
  } else {
    for (int s = kArcStart - 1; s >= 0; --s) stack[top++] = s * kArcTreeNodes;
  }
  while (top > 0) {
    const int node = stack[--top];
    if (excluded(node)) {
      if (done) done->push_back(node);
      continue;
    }
    const int tree = node / kArcTreeNodes, j = node % kArcTreeNodes;
    if (2 * j + 2 >= kArcTreeNodes) return false;
    stack[top++] = tree * kArcTreeNodes + 2 * j + 2;
    stack[top++] = tree * kArcTreeNodes + 2 * j + 1;
  }
  if (scratch) scratch->frontier.swap(scratch->next);
  return true;
}

// det(w I + a M) − w^dim with w = z^d (z − 1): the n = dim (d + 1) low-order coefficients
// (AddLoopPolynomial, sampled_kernel.h).
template <class S>
std::vector<S> Expand(int dim, int d, const S& A, const S& B, const S& C) {
  std::vector<S> p(static_cast<size_t>(dim) * (d + 1), S(0.0));
  AddLoopPolynomial(dim, d, A, B, C, p.data());
  return p;
}

using geometry::kKeptRows;

// The bounds of one box, as intervals, from the polynomial form of M (file comment of
// certify.h), evaluated in the scalar S (Affine<N> over the box's coordinates).
template <class S>
struct Bounds {
  bool invalid = false;            // proved: a true depth <= 0 over the whole box
  bool valid = false;              // proved: M defined over the whole box
  int sign = 0;                    // sign(δ det Ĥ)
  int sign_delta = 0;              // sign(δ)
  Interval tr_g, det_cond, third;  // continuous conditions (before the sign; rigs: third
                                   // only when not sampled)
  S tr, mu;                        // tr G and μ (the sampled loop's M = G / μ; rigs: sampled)
  // The sampled loop's invariants of M with the common factors of G and μ cancelled:
  // ν = δ D₁² D₂², det M = det_num / (μ ν^(dim−1)), c2(M) = c2_num / (μ ν) (3×3; the planar
  // c2 is det M). det G = (det Ĥ)^(dim−1) Π w det J̃ (det adj Ĥ), and c2(G) = tr adj G =
  // det Ĥ tr(adj(J̃) diag(w̄) Ĥ) (adj(adj Ĥ) = det Ĥ Ĥ, adj(diag(w) J̃) = adj(J̃) diag(w̄),
  // w̄_j the product of the other two w): det_num = Π w det J̃, c2_num = tr(adj(J̃) diag(w̄) Ĥ).
  S det_num, c2_num, nu;
};

template <class S>
S Const(const Interval& v) {
  if constexpr (std::is_same_v<S, Interval>) {
    return v;
  } else if constexpr (std::is_same_v<S, double>) {
    return v.Mid();  // a guess (PointGuess)
  } else {
    return S::FromInterval(v);
  }
}

template <class S>
Bounds<S> PlanarBounds(const Certifier::Frames2& ti, const Certifier::Frames2& ei, const S& x,
                       const S& z) {
  struct F {
    S cx[2], ax[2], az[2], bx[2], bz[2];
  };
  auto convert = [](const Certifier::Frames2& f) {
    F o;
    for (int i = 0; i < 2; ++i) {
      o.cx[i] = Const<S>(f.cx[i]);
      o.ax[i] = Const<S>(f.ax[i]);
      o.az[i] = Const<S>(f.az[i]);
      o.bx[i] = Const<S>(f.bx[i]);
      o.bz[i] = Const<S>(f.bz[i]);
    }
    return o;
  };
  const F t = convert(ti), e = convert(ei);
  Bounds<S> out;
  S D[2], Jt[2][2], At[2][2], bt[2];
  for (int i = 0; i < 2; ++i) {
    const S p = x - t.cx[i];
    D[i] = t.bx[i] * p + t.bz[i] * z;
    const S X = t.ax[i] * p + t.az[i] * z;
    Jt[i][0] = t.ax[i] * D[i] - X * t.bx[i];
    Jt[i][1] = t.az[i] * D[i] - X * t.bz[i];
    At[i][0] = X * e.bx[i] - D[i] * e.ax[i];
    At[i][1] = X * e.bz[i] - D[i] * e.az[i];
    bt[i] = At[i][0] * e.cx[i];
  }
  const Interval d0 = ToInterval(D[0]), d1 = ToInterval(D[1]);
  if (d0.hi <= 0 || d1.hi <= 0) {
    out.invalid = true;
    return out;
  }
  if (!d0.Positive() || !d1.Positive()) return out;
  const S delta = At[0][0] * At[1][1] - At[0][1] * At[1][0];
  const Interval delta_i = ToInterval(delta);
  if (delta_i.ContainsZero()) return out;
  const S rho_x = bt[0] * At[1][1] - At[0][1] * bt[1];
  const S rho_z = At[0][0] * bt[1] - bt[0] * At[1][0];
  S E[2], H[2][2];
  for (int i = 0; i < 2; ++i) {
    const S q = rho_x - delta * e.cx[i];
    E[i] = e.bx[i] * q + e.bz[i] * rho_z;
    if (ToInterval(E[i]).ContainsZero()) return out;
    const S f = e.ax[i] * q + e.az[i] * rho_z;
    H[i][0] = e.ax[i] * E[i] - f * e.bx[i];
    H[i][1] = e.az[i] * E[i] - f * e.bz[i];
  }
  const S det_h = H[0][0] * H[1][1] - H[0][1] * H[1][0];
  const Interval det_h_i = ToInterval(det_h);
  if (det_h_i.ContainsZero()) return out;
  out.valid = true;
  out.sign = Sign(delta_i) * Sign(det_h_i);
  out.sign_delta = Sign(delta_i);
  const S det_j = Jt[0][0] * Jt[1][1] - Jt[0][1] * Jt[1][0];
  const S D2[2] = {Sqr(D[0]), Sqr(D[1])};
  const S w[2] = {Sqr(E[0]) * D2[1], Sqr(E[1]) * D2[0]};
  // G = adj(Ĥ) diag(w) J̃, adj(Ĥ) = [[h11, −h01], [−h10, h00]].
  const S wj[2][2] = {{w[0] * Jt[0][0], w[0] * Jt[0][1]}, {w[1] * Jt[1][0], w[1] * Jt[1][1]}};
  const S tr_g =
      H[1][1] * wj[0][0] - H[0][1] * wj[1][0] + (H[0][0] * wj[1][1] - H[1][0] * wj[0][1]);
  out.tr_g = ToInterval(tr_g);
  out.det_cond = ToInterval(det_h * det_j);
  out.tr = tr_g;
  out.mu = delta * det_h * D2[0] * D2[1];
  out.det_num = w[0] * w[1] * det_j;
  out.nu = delta * D2[0] * D2[1];
  return out;
}

// The sampled rig's polynomials over a box (RigBounds), kept whatever their signs: the
// bounds of a piece of the box follow from them restricted to the piece (Restrict) by the
// same checks (SampledRigChecks), without the rig's arithmetic.
template <class S>
struct SampledRigPolynomials {
  S D[2], E[2], delta, det_h;     // what the checks need
  S tr, mu, nu, c2_num, det_num;  // Bounds' sampled invariants
};

// RigBounds' checks in its order, on the quantities it has computed so far: false when the
// box is proved behind a camera (out->invalid) or a quantity that must keep its sign may be
// 0 (M may be undefined somewhere in the box).
template <class S>
bool DepthsPositive(const S D[2], Bounds<S>* out) {
  const Interval d0 = ToInterval(D[0]), d1 = ToInterval(D[1]);
  if (d0.hi <= 0 || d1.hi <= 0) {
    out->invalid = true;
    return false;
  }
  return d0.Positive() && d1.Positive();
}
template <class S>
bool Nonzero(const S& v) {
  return !ToInterval(v).ContainsZero();
}
template <class S>
void SetValid(const S& delta, const S& det_h, Bounds<S>* out) {
  const int sd = Sign(ToInterval(delta)), sh = Sign(ToInterval(det_h));
  out->valid = true;
  out->sign = sd * sh;
  out->sign_delta = sd;
}

// The bounds of a box from its sampled polynomials (RigBounds' result for the same values).
template <class S>
Bounds<S> SampledRigChecks(const SampledRigPolynomials<S>& p) {
  Bounds<S> out;
  if (!DepthsPositive(p.D, &out) || !Nonzero(p.delta) || !Nonzero(p.E[0]) || !Nonzero(p.E[1]) ||
      !Nonzero(p.det_h)) {
    return out;
  }
  SetValid(p.delta, p.det_h, &out);
  out.tr = p.tr;
  out.tr_g = ToInterval(p.tr);
  out.mu = p.mu;
  out.nu = p.nu;
  out.c2_num = p.c2_num;
  out.det_num = p.det_num;
  return out;
}

// With `all` (sampled only), every polynomial is computed whatever the checks find and
// stored there; without, the bounds stop at the first check that fails.
template <class S, class T>
Bounds<S> RigBounds(const T tP[2][9], const T tc[2][3], const double eP[2][9],
                    const double ec[2][3], int drop, const S r[3], bool sampled,
                    SampledRigPolynomials<S>* all = nullptr) {
  Bounds<S> out;
  S D[2], Jt4[4][3], num[4];
  for (int i = 0; i < 2; ++i) {
    const T* P = tP[i];
    S p[3];
    for (int k = 0; k < 3; ++k) p[k] = r[k] - S(tc[i][k]);
    num[2 * i] = P[0] * p[0] + P[1] * p[1] + P[2] * p[2];
    num[2 * i + 1] = P[3] * p[0] + P[4] * p[1] + P[5] * p[2];
    D[i] = P[6] * p[0] + P[7] * p[1] + P[8] * p[2];
    for (int k = 0; k < 3; ++k) {
      Jt4[2 * i][k] = P[k] * D[i] - P[6 + k] * num[2 * i];
      Jt4[2 * i + 1][k] = P[3 + k] * D[i] - P[6 + k] * num[2 * i + 1];
    }
  }
  if (!DepthsPositive(D, &out) && !all) return out;
  // Depth-scaled triangulation rows Ã_j = X_j ẑ_i − D_i P̂_comp (= D_i A_j), b̃_j = Ã_j · ĉ_i.
  S A[3][3], b[3];
  for (int j = 0; j < 3; ++j) {
    const int row = kKeptRows[drop][j], i = row / 2, comp = row % 2;
    const double* P = eP[i];
    for (int k = 0; k < 3; ++k) A[j][k] = P[6 + k] * num[row] - P[3 * comp + k] * D[i];
    b[j] = ec[i][0] * A[j][0] + ec[i][1] * A[j][1] + ec[i][2] * A[j][2];
  }
  S adj_a[3][3];
  const S delta = geometry::Adjugate3(A, adj_a);
  if (!Nonzero(delta) && !all) return out;
  S rho[3];
  for (int k = 0; k < 3; ++k) rho[k] = adj_a[k][0] * b[0] + adj_a[k][1] * b[1] + adj_a[k][2] * b[2];
  S E[2], H4[4][3];
  for (int i = 0; i < 2; ++i) {
    const double* P = eP[i];
    S q[3];
    for (int k = 0; k < 3; ++k) q[k] = rho[k] - ec[i][k] * delta;
    const S fa = P[0] * q[0] + P[1] * q[1] + P[2] * q[2];
    const S fb = P[3] * q[0] + P[4] * q[1] + P[5] * q[2];
    E[i] = P[6] * q[0] + P[7] * q[1] + P[8] * q[2];
    if (!Nonzero(E[i]) && !all) return out;
    for (int k = 0; k < 3; ++k) {
      H4[2 * i][k] = P[k] * E[i] - P[6 + k] * fa;
      H4[2 * i + 1][k] = P[3 + k] * E[i] - P[6 + k] * fb;
    }
  }
  S H[3][3], Jt[3][3], w[3];
  const S D2[2] = {Sqr(D[0]), Sqr(D[1])};
  const S E2[2] = {Sqr(E[0]), Sqr(E[1])};
  for (int j = 0; j < 3; ++j) {
    const int row = kKeptRows[drop][j], i = row / 2;
    for (int k = 0; k < 3; ++k) {
      H[j][k] = H4[row][k];
      Jt[j][k] = Jt4[row][k];
    }
    w[j] = E2[i] * D2[1 - i];
  }
  S adj_h[3][3];
  const S det_h = geometry::Adjugate3(H, adj_h);
  if (!Nonzero(det_h) && !all) return out;
  S adj_j[3][3];
  const S det_j = geometry::Adjugate3(Jt, adj_j);
  if (!sampled) {
    SetValid(delta, det_h, &out);
    out.det_cond = Interval(static_cast<double>(out.sign)) * ToInterval(det_j);
    // G = adj(Ĥ) diag(w) J̃ for the Routh–Hurwitz conditions.
    S wj[3][3], G[3][3];
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) wj[j][k] = w[j] * Jt[j][k];
    }
    for (int a = 0; a < 3; ++a) {
      for (int c = 0; c < 3; ++c) {
        G[a][c] = adj_h[a][0] * wj[0][c] + adj_h[a][1] * wj[1][c] + adj_h[a][2] * wj[2][c];
      }
    }
    const S tr_g = geometry::Trace3(G);
    const S c2_g = geometry::PrincipalMinorSum3(G);
    // det G = det(adj Ĥ) w₀w₁w₂ det J̃ = (det Ĥ)² w₀w₁w₂ det J̃.
    const S det_g = Sqr(det_h) * w[0] * w[1] * w[2] * det_j;
    out.tr_g = ToInterval(tr_g);
    out.third = ToInterval(tr_g * c2_g - det_g);
    return out;
  }
  // The sampled loop's invariants only: tr G = Σ_j w_j Σ_a adj(Ĥ)_aj J̃_ja, and
  // c2_num = Σ_k w̄_k Σ_j adj(J̃)_jk Ĥ_kj (each weight taken out of its inner sum).
  SampledRigPolynomials<S> local;
  SampledRigPolynomials<S>& o = all ? *all : local;
  o.tr = S(0.0);
  o.c2_num = S(0.0);
  const S w_other[3] = {w[1] * w[2], w[0] * w[2], w[0] * w[1]};
  for (int j = 0; j < 3; ++j) {
    o.tr += w[j] * (adj_h[0][j] * Jt[j][0] + adj_h[1][j] * Jt[j][1] + adj_h[2][j] * Jt[j][2]);
    o.c2_num +=
        w_other[j] * (adj_j[0][j] * H[j][0] + adj_j[1][j] * H[j][1] + adj_j[2][j] * H[j][2]);
  }
  o.mu = delta * det_h * D2[0] * D2[1];
  o.det_num = w[0] * w_other[0] * det_j;
  o.nu = delta * D2[0] * D2[1];
  for (int i = 0; i < 2; ++i) {
    o.D[i] = D[i];
    o.E[i] = E[i];
  }
  o.delta = delta;
  o.det_h = det_h;
  return SampledRigChecks(o);
}

// The sampled loop's constant coefficient p(0) = det(w(0) I + a M), homogeneously: with a
// delay d >= 1, w(0) = 0 and p(0) = aⁿ det M = aⁿ det_num / (μ ν^(n−1)) (n = dim, Bounds);
// |p(0)| is the product of the root moduli, so |aⁿ det_num| >= |μ ν^(n−1)| puts a root on
// or outside the unit circle. Proved without dividing: near μ = 0 (M unbounded) 1/μ has no
// tight enclosure over the box, while the difference and the sum keep their signs.
template <class S>
bool ProvedProductOutside(int dim, int delay, const S& a, const Bounds<S>& b) {
  if (delay < 1) return false;  // p(0) = det(a M − I): not this product
  S x = a * b.det_num, y = b.mu;
  for (int i = 1; i < dim; ++i) {
    x = x * a;
    y = y * b.nu;
  }
  const Interval sum = ToInterval(x + y), diff = ToInterval(x - y);
  // (x − y)(x + y) = x² − y² >= 0 when both factors share a sign.
  return (sum.lo >= 0 && diff.lo >= 0) || (sum.hi <= 0 && diff.hi <= 0);
}

// The affine form of a bound for the sampled tests (SchurAffine, NoRootOnUnitCircle).
template <int N>
const Affine<N>& Linear(const Affine<N>& a) {
  return a;
}
template <int N>
Affine<N> Linear(const Taylor2<N>& a) {
  return ToAffine(a);
}

template <class S>
CellLabel Decide(int dim, const Bounds<S>& b, const CertifyOptions& options,
                 const std::vector<Certifier::ArcPowers>& arcs, Certifier::Scratch* scratch) {
  if (b.invalid) return CellLabel::kInvalid;
  if (!b.valid || b.sign == 0) return CellLabel::kUndecided;
  if (options.sampled) {
    const SampledOptions& so = options.sampled_options;
    // a = T k enclosed; M = G / μ keeps its dependence on the box through 1/μ.
    const Interval a = Interval(so.period) * Interval(so.gain);
    if (ProvedProductOutside(dim, so.delay, S::FromInterval(a), b))
      return CellLabel::kProvedUnstable;
    // The quotients in S, then as affine forms (Linear) for the tests below.
    using L = std::decay_t<decltype(Linear(b.tr))>;
    const L a_s = L::FromInterval(a);
    const S mu_nu = b.mu * b.nu;
    const L A = a_s * Linear(Quotient(b.tr, b.mu));
    const L B = a_s * a_s * Linear(Quotient(dim == 3 ? b.c2_num : b.det_num, mu_nu));
    const L C = dim == 3 ? a_s * a_s * a_s * Linear(Quotient(b.det_num, mu_nu * b.nu)) : L(0.0);
    // The box's centre, by the step-down on the centre's coefficients (point forms: tight),
    // then no root on the unit circle anywhere in the box (roots move continuously and the
    // polynomial stays monic, so no root crosses the circle and the centre's verdict holds
    // everywhere). The step-down on the whole box's coefficients is the quicker proof where
    // it succeeds.
    const CellLabel whole = SchurAffine(Expand(dim, so.delay, A, B, C));
    if (whole != CellLabel::kUndecided) return whole;
    auto centre = [](const L& v) { return L(v.c); };
    const CellLabel at_centre = SchurAffine(Expand(dim, so.delay, centre(A), centre(B), centre(C)));
    if (at_centre == CellLabel::kUndecided) return at_centre;
    // The centre's coefficients are the forms at zero symbols and errors (near the exact
    // ones at the centre point; from a Taylor2 model, shifted by half its squares' terms):
    // whatever they are, the polynomial with those coefficients lies in the forms' joint
    // enclosure (a convex set, the image of the symbols' and errors' box under an affine map,
    // so the segment from it to any point's coefficients lies in it too), the centre's verdict
    // is about that polynomial, and the circle test covers the whole set.
    return NoRootOnUnitCircle(dim, arcs, A, B, C, scratch) ? at_centre : CellLabel::kUndecided;
  }
  const Interval sign(static_cast<double>(b.sign));
  Interval conds[3];
  int n = 0;
  conds[n++] = sign * b.tr_g;
  conds[n++] = b.det_cond;
  if (dim == 3) conds[n++] = sign * b.third;
  bool stable = true;
  for (int k = 0; k < n; ++k) {
    if (conds[k].hi <= 0) return CellLabel::kProvedUnstable;
    stable = stable && conds[k].Positive();
  }
  return stable ? CellLabel::kProvedStable : CellLabel::kUndecided;
}

}  // namespace

CellLabel Certifier::Planar(const Frames2& t, const Interval& x, const Interval& z,
                            Scratch* scratch) const {
  using S = Affine<2>;
  return Decide(2, PlanarBounds<S>(t, est2_, S::Symbol(x, 0), S::Symbol(z, 1)), options_, arcs_,
                scratch);
}

// Rig boxes in second-order models: over a grid cell of the rig volume the affine forms'
// bound of the nonlinear part was 40-80 times what the functions deviate from linear, so
// cells far from any boundary were split; the models keep the quadratic part.
CellLabel Certifier::Rig(const Interval& x, const Interval& y, const Interval& z,
                         Scratch* scratch) const {
  // A piece that will not be halved again (CertifyMap's minimum cell) is tried in affine forms
  // first: at that size their bound of the second order is small, they decide most such
  // pieces (82 % of those evaluated on the 64³ volume's slab at the command's default cell)
  // at a fraction of the models' cost, and the models are tried where they fail, so no piece
  // that the models decide is left undecided.
  if (options_.min_cell > 0 &&
      !(std::max({x.Width(), y.Width(), z.Width()}) > options_.min_cell * kMinCellSlack)) {
    using A = Affine<3>;
    const A r[3] = {A::Symbol(x, 0), A::Symbol(y, 1), A::Symbol(z, 2)};
    const CellLabel l =
        Decide(3, RigBounds<A, double>(tP_, tc_, eP_, ec_, drop_, r, options_.sampled), options_,
               arcs_, scratch);
    if (l != CellLabel::kUndecided) return l;
  }
  using S = Taylor2<3>;
  const S r[3] = {S::Symbol(x, 0), S::Symbol(y, 1), S::Symbol(z, 2)};
  return Decide(3, RigBounds<S, double>(tP_, tc_, eP_, ec_, drop_, r, options_.sampled), options_,
                arcs_, scratch);
}

struct Certifier::PieceModel {
  SampledRigPolynomials<Taylor2<3>> p;
  int age = 0;  // halvings since the model was computed
  // The model of the box's lower or upper half along `axis`.
  void Halve(int axis, bool upper) {
    for (Taylor2<3>* v : {&p.D[0], &p.D[1], &p.E[0], &p.E[1], &p.delta, &p.det_h, &p.tr, &p.mu,
                          &p.nu, &p.c2_num, &p.det_num}) {
      *v = Restrict(*v, axis, upper);
    }
    ++age;
  }
};

void Certifier::ModelOf(const Interval& x, const Interval& y, const Interval& z,
                        PieceModel* out) const {
  VERGENCE_CHECK(HasPieceModels(), "ModelOf: a sampled rig problem");
  using S = Taylor2<3>;
  const S r[3] = {S::Symbol(x, 0), S::Symbol(y, 1), S::Symbol(z, 2)};
  RigBounds<S, double>(tP_, tc_, eP_, ec_, drop_, r, true, &out->p);
  out->age = 0;
}

CellLabel Certifier::FromModel(const PieceModel& m, bool fresh, Scratch* scratch) const {
  const Bounds<Taylor2<3>> b = SampledRigChecks(m.p);
  if (fresh) return Decide(3, b, options_, arcs_, scratch);
  // A restricted model's quadratic terms shrink by 4 with each halving: as affine forms its
  // invariants lose little, and the affine quotients cost a fraction of the models'.
  Bounds<Affine<3>> a;
  a.invalid = b.invalid;
  a.valid = b.valid;
  a.sign = b.sign;
  a.sign_delta = b.sign_delta;
  if (b.valid) {
    a.tr = ToAffine(b.tr);
    a.mu = ToAffine(b.mu);
    a.nu = ToAffine(b.nu);
    a.c2_num = ToAffine(b.c2_num);
    a.det_num = ToAffine(b.det_num);
  }
  return Decide(3, a, options_, arcs_, scratch);
}

namespace {
// The point's class from its bounds in doubles (Decide's criteria, unproved).
Certifier::Guess GuessOf(int dim, const Bounds<double>& b, const CertifyOptions& options) {
  using G = Certifier::Guess;
  if (b.invalid) return G::kBehind;
  if (!b.valid || b.sign == 0) return G::kUndefined;
  bool stable;
  if (options.sampled) {
    const SampledOptions& so = options.sampled_options;
    const double mu_nu = b.mu * b.nu;
    const double c1 = b.tr / b.mu;
    const double c2 = (dim == 3 ? b.c2_num : b.det_num) / mu_nu;
    const double c3 = dim == 3 ? b.det_num / (mu_nu * b.nu) : 0.0;
    if (!std::isfinite(c1) || !std::isfinite(c2) || !std::isfinite(c3)) return G::kUndefined;
    stable = SampledStableInvariants(dim, c1, c2, c3, so.period * so.gain, so.delay);
  } else {
    const double sign = b.sign;
    stable = sign * b.tr_g.lo > 0 && b.det_cond.lo > 0 && (dim == 2 || sign * b.third.lo > 0);
  }
  const int sides = (b.sign_delta < 0 ? static_cast<int>(G::kNegativeDelta) : 0) |
                    (b.sign < 0 ? static_cast<int>(G::kNegativeSign) : 0);
  return static_cast<G>(static_cast<int>(stable ? G::kStable : G::kUnstable) | sides);
}
}  // namespace

Certifier::Guess Certifier::PointGuess(double x, double y, double z) const {
  if (planar_) return GuessOf(2, PlanarBounds<double>(truth2_, est2_, x, z), options_);
  const double r[3] = {x, y, z};
  return GuessOf(3, RigBounds<double, double>(tP_, tc_, eP_, ec_, drop_, r, options_.sampled),
                 options_);
}

bool Certifier::SupportsRigParameters(const std::vector<geometry::RigParameter>& parameters,
                                      std::string* why) {
  using K = geometry::ParameterKind;
  if (parameters.size() > 12) {
    if (why) *why = Param("certify") + ": at most 12 rig parameters";
    return false;
  }
  for (const geometry::RigParameter& p : parameters) {
    switch (p.kind) {
      case K::kYaw:
      case K::kPitch:
      case K::kRoll:
      case K::kX:
      case K::kY:
      case K::kZ:
      case K::kCentreX:
      case K::kCentreY:
      case K::kCentreZ:
        continue;
      default:
        if (why) {
          *why = Param("certify") +
                 ": rig margins are certified for yaw, pitch, roll, x, y, z, cx, cy, cz (got " +
                 geometry::Info(p.kind).name + ")";
        }
        return false;
    }
  }
  return true;
}

CellLabel Certifier::RigTruthBox(const std::vector<geometry::RigParameter>& parameters,
                                 const std::vector<Interval>& values, const Interval& x,
                                 const Interval& y, const Interval& z) const {
  VERGENCE_CHECK(!planar_, "RigTruthBox: a rig problem");
  std::string why;
  const bool supported = SupportsRigParameters(parameters, &why);
  Require(supported, why);
  VERGENCE_CHECK(values.size() == parameters.size(), "RigTruthBox: a range per parameter");
  // As few symbols as the parameters need: a symbol no quantity depends on has g = 0 in every
  // form and adds exact zeros to every sum, so the forms, and the label, are the same as over
  // 15 symbols, at a fraction of the cost for small families.
  const size_t m = parameters.size();
  if (m <= 1) return RigTruthBoxIn<4>(parameters, values, x, y, z);
  if (m <= 3) return RigTruthBoxIn<6>(parameters, values, x, y, z);
  if (m <= 6) return RigTruthBoxIn<9>(parameters, values, x, y, z);
  return RigTruthBoxIn<15>(parameters, values, x, y, z);
}

template <int N>
CellLabel Certifier::RigTruthBoxIn(const std::vector<geometry::RigParameter>& parameters,
                                   const std::vector<Interval>& values, const Interval& x,
                                   const Interval& y, const Interval& z) const {
  using S = Affine<N>;
  using K = geometry::ParameterKind;
  static_assert(N >= 4 && N <= 15);
  VERGENCE_CHECK(3 + parameters.size() <= static_cast<size_t>(N),
                 "RigTruthBox: a symbol per parameter");
  S R[2][3][3], c[2][3];
  for (int i = 0; i < 2; ++i) {
    for (int a = 0; a < 3; ++a) {
      c[i][a] = S(est_c_[i][a]);
      for (int b = 0; b < 3; ++b) R[i][a][b] = S(est_R_[i][3 * a + b]);
    }
  }
  for (size_t j = 0; j < parameters.size(); ++j) {
    const geometry::RigParameter& p = parameters[j];
    const S v = S::Symbol(values[j], 3 + static_cast<int>(j));
    const int i = p.camera;
    VERGENCE_CHECK(i == 0 || i == 1, "RigTruthBox: camera 0 or 1");
    if (p.kind == K::kYaw || p.kind == K::kPitch || p.kind == K::kRoll) {
      // R ← Rot_axis(v)ᵀ R (geometry::RotateCameraAboutOwnAxis): rows a, b of R mix.
      const int axis = p.kind == K::kPitch ? 0 : p.kind == K::kYaw ? 1 : 2;
      const S co = Cos(v), si = Sin(v);
      // Rot_axis(v)ᵀ rows for the two other axes (u, w) = (1, 2), (2, 0), (0, 1):
      // RotX(v)ᵀ: row1 = c r1 + s r2, row2 = −s r1 + c r2; RotY(v)ᵀ: row0 = c r0 − s r2,
      // row2 = s r0 + c r2; RotZ(v)ᵀ: row0 = c r0 + s r1, row1 = −s r0 + c r1.
      const int u = axis == 0 ? 1 : 0, w = axis == 2 ? 1 : 2;
      const S sign = axis == 1 ? S(-1.0) : S(1.0);
      for (int b = 0; b < 3; ++b) {
        const S ru = R[i][u][b], rw = R[i][w][b];
        R[i][u][b] = co * ru + sign * si * rw;
        R[i][w][b] = co * rw - sign * si * ru;
      }
    } else if (p.kind == K::kX || p.kind == K::kY || p.kind == K::kZ) {
      const int row = static_cast<int>(p.kind) - static_cast<int>(K::kX);
      for (int a = 0; a < 3; ++a) c[i][a] += v * R[i][row][a];
    } else {
      const int a = static_cast<int>(p.kind) - static_cast<int>(K::kCentreX);
      c[i][a] += v;
    }
  }
  // P = (K̂⁻¹ K) R, as geometry::MakeViews(truth, estimate) (K unchanged here).
  S tP[2][9], tc[2][3];
  for (int i = 0; i < 2; ++i) {
    for (int a = 0; a < 3; ++a) {
      tc[i][a] = c[i][a];
      for (int b = 0; b < 3; ++b) {
        tP[i][3 * a + b] = S(k_map_[i][3 * a + 0]) * R[i][0][b] +
                           S(k_map_[i][3 * a + 1]) * R[i][1][b] +
                           S(k_map_[i][3 * a + 2]) * R[i][2][b];
      }
    }
  }
  const S r[3] = {S::Symbol(x, 0), S::Symbol(y, 1), S::Symbol(z, 2)};
  return Decide(3, RigBounds<S, S>(tP, tc, eP_, ec_, drop_, r, options_.sampled), options_, arcs_,
                nullptr);
}

namespace {

struct Accumulator {
  std::array<double, kCellLabelCount> measure{};
  int64_t boxes = 0;
  int64_t skipped = 0;
  int max_depth = 0;
  double finest = std::numeric_limits<double>::infinity();
};

// Halvings after which a piece model is computed afresh (Refine).
constexpr int kModelRefresh = 6;

// The guesses at a box's corners: corner j is at the upper end of axis a where bit a of j
// is set (an inactive axis has one value, so its corners repeat).
using Corners = std::array<Certifier::Guess, 8>;

// Labels the box (active axes: those of the grid with more than one sample), halving it
// along its widest side while undecided and wider than min_cell; returns the box's label (undecided
// when its pieces differ). With `pretest`, a box whose corners are guessed differently is taken as
// undecided without its interval evaluation: it holds points guessed in two classes, so
// (unless a guess is wrong, which only costs a proof) no label is provable for it.
CellLabel Refine(const Certifier& c, std::array<Interval, 3> box, const bool active[3],
                 double min_cell, int depth, bool pretest, const Corners& corners,
                 const Certifier::PieceModel* model, Certifier::Scratch* scratch,
                 Accumulator* acc) {
  ++acc->boxes;
  bool straddles = false;
  if (pretest) {
    for (int j = 1; j < 8; ++j) straddles = straddles || corners[j] != corners[0];
  }
  double widest = 0, measure = 1;
  for (int a = 0; a < 3; ++a) {
    if (!active[a]) continue;
    widest = std::max(widest, box[a].Width());
    measure *= box[a].Width();
  }
  // A piece whose side is min_cell but for the rounding of the halvings' midpoints (a few
  // ulps) is not halved again: min_cell = step / 8 halves a side three times, not four.
  const bool may_halve = min_cell > 0 && widest > min_cell * kMinCellSlack;
  // With piece models (Certifier::PieceModel): a box tries the model restricted from above
  // first; a box that will be halved and has none, or one computed kModelRefresh halvings up,
  // computes its own for its pieces (a straddling box too, which is not evaluated otherwise).
  const bool models = c.HasPieceModels();
  Certifier::PieceModel own;
  CellLabel label = CellLabel::kUndecided;
  if (straddles) {
    ++acc->skipped;
    if (models && may_halve && (!model || model->age >= kModelRefresh)) {
      c.ModelOf(box[0], box[1], box[2], &own);
      model = &own;
    }
  } else {
    if (model) label = c.FromModel(*model, false, scratch);
    if (label == CellLabel::kUndecided) {
      if (models && may_halve) {
        c.ModelOf(box[0], box[1], box[2], &own);
        model = &own;
        label = c.FromModel(own, true, scratch);
      } else {
        label = c.Box(box[0], box[1], box[2], scratch);
      }
    }
  }
  if (label != CellLabel::kUndecided || !may_halve) {
    acc->measure[static_cast<int>(label)] += measure;
    acc->max_depth = std::max(acc->max_depth, depth);
    acc->finest = std::min(acc->finest, widest);
    return label;
  }
  // Halve the widest side (the first of equal ones): a flat box is not cut along its short
  // sides, where the bounds vary least, and a piece that one halving decides is not cut into
  // four or eight. The pieces' corners are in the 3 × 3 × 3 lattice of the box's ends and
  // midpoints (only the ends along an axis that is not halved, 1 value along an inactive axis).
  int axes[3], n = 0;
  bool split[3];
  int wide = -1;
  for (int a = 0; a < 3; ++a) {
    if (active[a] && (wide < 0 || box[a].Width() > box[wide].Width())) wide = a;
  }
  for (int a = 0; a < 3; ++a) {
    split[a] = a == wide;
    if (split[a]) axes[n++] = a;
  }
  Certifier::Guess lattice[3][3][3] = {};
  if (pretest) {
    double v[3][3];
    int last[3], step[3];
    for (int a = 0; a < 3; ++a) {
      v[a][0] = box[a].lo;
      v[a][1] = box[a].Mid();
      v[a][2] = box[a].hi;
      last[a] = active[a] ? 2 : 0;
      step[a] = split[a] ? 1 : 2;
    }
    for (int i = 0; i <= last[0]; i += step[0]) {
      for (int j = 0; j <= last[1]; j += step[1]) {
        for (int k = 0; k <= last[2]; k += step[2]) {
          const bool corner = i != 1 && j != 1 && k != 1;
          lattice[i][j][k] = corner ? corners[(i / 2) | (j / 2) << 1 | (k / 2) << 2]
                                    : c.PointGuess(v[0][i], v[1][j], v[2][k]);
        }
      }
    }
  }
  bool first = true, same = true;
  CellLabel common = CellLabel::kUndecided;
  for (int piece = 0; piece < (1 << n); ++piece) {
    std::array<Interval, 3> sub = box;
    int half[3] = {0, 0, 0};  // 1: the upper half along the axis
    for (int k = 0; k < n; ++k) {
      const Interval& b = box[axes[k]];
      const double mid = b.Mid();
      half[axes[k]] = (piece >> k) & 1;
      sub[axes[k]] = half[axes[k]] ? Interval(mid, b.hi) : Interval(b.lo, mid);
    }
    Corners sub_corners{};
    if (pretest) {
      for (int q = 0; q < 8; ++q) {
        int at[3];
        for (int a = 0; a < 3; ++a) {
          const int bit = (q >> a) & 1;
          at[a] = split[a] ? half[a] + bit : active[a] ? 2 * bit : 0;
        }
        sub_corners[q] = lattice[at[0]][at[1]][at[2]];
      }
    }
    Certifier::PieceModel sub_model;
    if (model) {
      sub_model = *model;
      sub_model.Halve(axes[0], half[axes[0]] != 0);
    }
    const CellLabel l = Refine(c, sub, active, min_cell, depth + 1, pretest, sub_corners,
                               model ? &sub_model : nullptr, scratch, acc);
    if (first) common = l;
    same = same && l == common;
    first = false;
  }
  return same ? common : CellLabel::kUndecided;
}

}  // namespace

CertifiedMap CertifyMap(const MapProblem& problem, const CertifyOptions& options) {
  const Certifier certifier(problem, options);
  CertifiedMap out;
  out.options = options;
  out.x = problem.x;
  out.y = problem.planar ? GridAxis{0, 0, 1} : problem.y;
  out.z = problem.z;
  const GridAxis* axes[3] = {&out.x, &out.y, &out.z};
  bool active[3];
  for (int a = 0; a < 3; ++a) {
    active[a] = axes[a]->n > 1;
    out.measure_dim += active[a];
  }
  // At most kMaxHalvings halvings below a grid cell (a typo like 1e-9 m would ask for 4^23
  // pieces of every boundary cell).
  constexpr int kMaxHalvings = 16;
  for (int a = 0; a < 3; ++a) {
    if (!active[a] || options.min_cell <= 0) continue;
    Require(axes[a]->Step() <= options.min_cell * (1 << kMaxHalvings),
            "certify min cell: " + std::to_string(options.min_cell) +
                " m is more than 2^16 times finer than the grid step " +
                std::to_string(axes[a]->Step()) + " m (expected a larger minimum cell)");
  }
  const int64_t nx = out.x.n, ny = out.y.n, nz = out.z.n;
  const int64_t n = nx * ny * nz;
  out.label.assign(n, 0);
  out.threads_used = util::ResolveThreads(options.threads);
  std::vector<Interval> bx(nx), by(ny), bz(nz);
  for (int i = 0; i < nx; ++i) bx[i] = CellBounds(out.x, i);
  for (int i = 0; i < ny; ++i) by[i] = CellBounds(out.y, i);
  for (int i = 0; i < nz; ++i) bz[i] = CellBounds(out.z, i);
  std::vector<Accumulator> per_row(ny * nz);
  Progress progress("certified map", n, options.progress);
  const auto start = std::chrono::steady_clock::now();
  const bool pretest = options.corner_pretest;
  util::ParallelFor(ny * nz, out.threads_used, [&](int64_t b, int64_t e) {
    // The guesses at the row's cell corners: edge i of x (the lower end of cell i, the upper
    // end of the last cell for i = nx) for each of the 4 ends of y and z (bit 0: y's upper).
    std::vector<std::array<Certifier::Guess, 4>> edges(pretest ? nx + 1 : 0);
    Certifier::Scratch scratch;
    for (int64_t row = b; row < e; ++row) {
      const int64_t iy = row % ny, iz = row / ny;
      Accumulator& acc = per_row[row];
      for (int64_t i = 0; i < static_cast<int64_t>(edges.size()); ++i) {
        const double x = i < nx ? bx[i].lo : bx[nx - 1].hi;
        for (int q = 0; q < 4; ++q) {
          const double y = q & 1 ? by[iy].hi : by[iy].lo, z = q & 2 ? bz[iz].hi : bz[iz].lo;
          edges[i][q] = certifier.PointGuess(x, y, z);
        }
      }
      for (int64_t ix = 0; ix < nx; ++ix) {
        Corners corners{};
        if (pretest) {
          for (int q = 0; q < 8; ++q) corners[q] = edges[ix + (q & 1)][q >> 1];
        }
        scratch.Clear();  // each cell's labels independent of the cells before it
        const CellLabel l = Refine(certifier, {bx[ix], by[iy], bz[iz]}, active, options.min_cell, 0,
                                   pretest, corners, nullptr, &scratch, &acc);
        out.label[row * nx + ix] = static_cast<uint8_t>(l);
      }
      progress.Add(nx);
    }
  });
  progress.Finish();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.finest_cell = std::numeric_limits<double>::infinity();
  for (const Accumulator& acc : per_row) {
    for (int k = 0; k < kCellLabelCount; ++k) out.measure[k] += acc.measure[k];
    out.boxes += acc.boxes;
    out.boxes_skipped += acc.skipped;
    out.max_depth = std::max(out.max_depth, acc.max_depth);
    out.finest_cell = std::min(out.finest_cell, acc.finest);
  }
  for (uint8_t l : out.label) ++out.cells[l];
  out.total_measure = 1;
  for (int a = 0; a < 3; ++a) {
    if (active[a])
      out.total_measure *= CellBounds(*axes[a], axes[a]->n - 1).hi - CellBounds(*axes[a], 0).lo;
  }
  // The pieces' measures are rounded sums of rounded products: a class that holds every
  // piece may come out an ulp or so above the total, which it cannot exceed.
  for (double& m : out.measure) m = std::min(m, out.total_measure);
  return out;
}

}  // namespace vergence::stability
