#include "vergence/stability/sampled_kernel.h"

#include <cstddef>
#include <vector>

namespace vergence::stability {
namespace {

// One step of the recursion on the monic polynomial of degree M (cur: its M low-order
// coefficients), then the rest on the degree M − 1 quotient; fixed sizes so that the
// compiler keeps everything in registers inside a vectorised loop.
template <int M>
inline bool StepDown(const double* cur) {
  if constexpr (M == 0) {
    return true;
  } else {
    const double a0 = cur[0];
    const bool ok = a0 * a0 < 1.0;
    const double r = 1.0 / (1.0 - a0 * a0);
    double next[M > 1 ? M - 1 : 1];
#pragma GCC unroll 32
    for (int k = 1; k < M; ++k) next[k - 1] = (cur[k] - a0 * cur[M - k]) * r;
    return ok & StepDown<M - 1>(next);
  }
}

template <int Dim, int Delay>
inline bool Classify(double A, double B, double C) {
  constexpr int kN = Dim * (Delay + 1);
  double p[kN] = {};
  AddLoopPolynomial(Dim, Delay, A, B, C, p);
  return StepDown<kN>(p);
}

template <int Dim, int Delay>
void Row(const double* tr, const double* c2, const double* det, const double* den, int count,
         double a, uint8_t* out) {
#pragma omp simd
  for (int k = 0; k < count; ++k) {
    const double s = a / den[k];
    const double A = tr[k] * s, B = c2[k] * s * s, C = Dim == 3 ? det[k] * s * s * s : 0.0;
    out[k] = static_cast<uint8_t>(Classify<Dim, Delay>(A, B, C));
  }
}

bool ClassifyAny(int dim, int delay, double A, double B, double C) {
  std::vector<double> p(static_cast<size_t>(dim) * (delay + 1), 0.0);
  AddLoopPolynomial(dim, delay, A, B, C, p.data());
  return SchurStableMonic(p.data(), static_cast<int>(p.size()));
}

template <int Dim>
void RowFor(int delay, const double* tr, const double* c2, const double* det, const double* den,
            int count, double a, uint8_t* out) {
  switch (delay) {
    case 0:
      return Row<Dim, 0>(tr, c2, det, den, count, a, out);
    case 1:
      return Row<Dim, 1>(tr, c2, det, den, count, a, out);
    case 2:
      return Row<Dim, 2>(tr, c2, det, den, count, a, out);
    case 3:
      return Row<Dim, 3>(tr, c2, det, den, count, a, out);
    default:
      for (int k = 0; k < count; ++k) {
        const double s = a / den[k];
        out[k] =
            ClassifyAny(Dim, delay, tr[k] * s, c2[k] * s * s, Dim == 3 ? det[k] * s * s * s : 0.0);
      }
  }
}

}  // namespace

bool SchurStableMonic(const double* a_low_first, int n) {
  std::vector<double> cur(a_low_first, a_low_first + n), next(n);
  bool ok = true;
  for (int m = n; m >= 1 && ok; --m) {
    const double a0 = cur[0];
    ok = a0 * a0 < 1.0;
    const double r = 1.0 / (1.0 - a0 * a0);
    for (int k = 1; k < m; ++k) next[k - 1] = (cur[k] - a0 * cur[m - k]) * r;
    cur.swap(next);
  }
  return ok;
}

bool SampledStableInvariants(int dim, double c1, double c2, double c3, double a, int delay) {
  const double one = 1.0;
  uint8_t out = 0;
  SampledStableScaledRow(dim, &c1, &c2, &c3, &one, 1, a, delay, &out);
  return out != 0;
}

void SampledStableScaledRow(int dim, const double* tr, const double* c2, const double* det,
                            const double* den, int count, double a, int delay, uint8_t* out) {
  if (dim == 3) return RowFor<3>(delay, tr, c2, det, den, count, a, out);
  return RowFor<2>(delay, tr, c2, det, den, count, a, out);
}

}  // namespace vergence::stability
