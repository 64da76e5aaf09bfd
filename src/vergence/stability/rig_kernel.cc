#include "vergence/stability/rig_kernel.h"

#include <cmath>

#include "vergence/control/point_status.h"
#include "vergence/geometry/distortion.h"
#include "vergence/geometry/matrix3.h"
#include "vergence/geometry/stereo_constants.h"
#include "vergence/stability/hurwitz.h"

namespace vergence::stability {
namespace {

using geometry::kKeptRows;

// geometry::Adjugate3, and in `row_norms2` the product of the squared row norms (for
// the relative rank test).
inline double AdjugateAndRowNorms3(const double m[3][3], double g[3][3], double* row_norms2) {
  const double det = geometry::Adjugate3(m, g);
  double n = 1.0;
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i) n *= m[i][0] * m[i][0] + m[i][1] * m[i][1] + m[i][2] * m[i][2];
  *row_norms2 = n;
  return det;
}

template <int Drop>
inline uint8_t Point(const KernelViews& t, const KernelViews& e, double x, double y, double z,
                     double& tr, double& c2, double& det_n, double& d) {
  const double r[3] = {x, y, z};
  bool ok = true;  // in front of both true cameras
  // True measurement and Jacobian rows.
  double meas[4], J[4][3];
#pragma GCC unroll 2
  for (int i = 0; i < 2; ++i) {
    const double* P = t.v[i].P;
    const double p0 = r[0] - t.v[i].c[0], p1 = r[1] - t.v[i].c[1], p2 = r[2] - t.v[i].c[2];
    const double X = P[0] * p0 + P[1] * p1 + P[2] * p2;
    const double Y = P[3] * p0 + P[4] * p1 + P[5] * p2;
    const double D = P[6] * p0 + P[7] * p1 + P[8] * p2;
    ok = ok & (D > 0);
    const double inv = 1.0 / D;
    meas[2 * i] = X * inv;
    meas[2 * i + 1] = Y * inv;
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
      J[2 * i][k] = (P[k] - meas[2 * i] * P[6 + k]) * inv;
      J[2 * i + 1][k] = (P[3 + k] - meas[2 * i + 1] * P[6 + k]) * inv;
    }
  }
  // Triangulate with the estimate: rows A_j = y_j ẑ_i - â_i (or b̂_i), b_j = A_j · ĉ_i.
  double A[3][3], b[3];
#pragma GCC unroll 3
  for (int j = 0; j < 3; ++j) {
    const int row = kKeptRows[Drop][j], i = row / 2, comp = row % 2;
    const double* P = e.v[i].P;
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) A[j][k] = meas[row] * P[6 + k] - P[3 * comp + k];
    b[j] = A[j][0] * e.v[i].c[0] + A[j][1] * e.v[i].c[1] + A[j][2] * e.v[i].c[2];
  }
  double adj[3][3], norms_a;
  const double det_a = AdjugateAndRowNorms3(A, adj, &norms_a);
  constexpr double kTol2 = geometry::kRankTol * geometry::kRankTol;
  const bool triangulated = det_a * det_a > kTol2 * norms_a;
  const double inv_a = 1.0 / det_a;
  double rh[3];
#pragma GCC unroll 3
  for (int k = 0; k < 3; ++k)
    rh[k] = (adj[k][0] * b[0] + adj[k][1] * b[1] + adj[k][2] * b[2]) * inv_a;
  // Estimated Jacobian rows at r̂ (all four; the kept three are picked below).
  double H4[4][3];
  bool estimate_defined = true;
#pragma GCC unroll 2
  for (int i = 0; i < 2; ++i) {
    const double* P = e.v[i].P;
    const double q0 = rh[0] - e.v[i].c[0], q1 = rh[1] - e.v[i].c[1], q2 = rh[2] - e.v[i].c[2];
    const double X = P[0] * q0 + P[1] * q1 + P[2] * q2;
    const double Y = P[3] * q0 + P[4] * q1 + P[5] * q2;
    const double D = P[6] * q0 + P[7] * q1 + P[8] * q2;
    estimate_defined = estimate_defined & (D != 0);  // r̂ may lie behind an estimated camera
    const double inv = 1.0 / D;
    const double wx = X * inv, wy = Y * inv;
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
      H4[2 * i][k] = (P[k] - wx * P[6 + k]) * inv;
      H4[2 * i + 1][k] = (P[3 + k] - wy * P[6 + k]) * inv;
    }
  }
  double H[3][3], T[3][3];
#pragma GCC unroll 3
  for (int j = 0; j < 3; ++j) {
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
      H[j][k] = H4[kKeptRows[Drop][j]][k];
      T[j][k] = J[kKeptRows[Drop][j]][k];
    }
  }
  // d = det Ĥ, N = adj(Ĥ) T.
  double G[3][3], norms_h;
  d = AdjugateAndRowNorms3(H, G, &norms_h);
  const bool interaction = d * d > kTol2 * norms_h;
  double N[3][3];
#pragma GCC unroll 3
  for (int a = 0; a < 3; ++a) {
#pragma GCC unroll 3
    for (int c = 0; c < 3; ++c) N[a][c] = G[a][0] * T[0][c] + G[a][1] * T[1][c] + G[a][2] * T[2][c];
  }
  tr = geometry::Trace3(N);
  c2 = geometry::PrincipalMinorSum3(N);
  det_n = geometry::Determinant3(N);
  // The first check that fails, in Linearise's order (no branches).
  return control::FirstFailure(ok, triangulated, estimate_defined, interaction);
}

// In front of the camera and inside its window (see VisibilityCamera).
inline bool SeenBy(const VisibilityCamera& cam, double x, double y, double z) {
  const double p0 = x - cam.c[0], p1 = y - cam.c[1], p2 = z - cam.c[2];
  const double* R = cam.R;
  const double X = R[0] * p0 + R[1] * p1 + R[2] * p2;
  const double Y = R[3] * p0 + R[4] * p1 + R[5] * p2;
  const double D = R[6] * p0 + R[7] * p1 + R[8] * p2;
  const double inv = 1.0 / D;
  const geometry::Distortion<double> d = geometry::Distort(cam.distortion, X * inv, Y * inv);
  const double* K = cam.K;
  const double w = 1.0 / (K[6] * d.xd + K[7] * d.yd + K[8]);
  const double u = (K[0] * d.xd + K[1] * d.yd + K[2]) * w;
  const double v = (K[3] * d.xd + K[4] * d.yd + K[5]) * w;
  return (D > 0) & (u >= cam.u_lo) & (u <= cam.u_hi) & (v >= cam.v_lo) & (v <= cam.v_hi);
}

// flatten: everything the loop calls is inlined (Point, SeenBy, geometry::Distort), without
// which it does not vectorise (GCC's size heuristics alone leave calls in some of the sixteen
// instantiations).
template <int Drop, bool kVisible, bool kInvariants>
[[gnu::flatten]] void Row(const KernelViews& truth, const KernelViews& est, double x0, double dx,
                          int count, double y, double z, const RigRowOutputs& out) {
  const KernelViews t = truth, e = est;
  uint8_t *const reason = out.reason, *const valid = out.valid, *const stable = out.stable;
  uint8_t* const visible = out.visible;
  const VisibilityCamera cam_a = kVisible ? out.cameras[0] : VisibilityCamera{};
  const VisibilityCamera cam_b = kVisible ? out.cameras[1] : VisibilityCamera{};
  const KernelInvariants* inv = out.invariants;
  double* const out_tr = kInvariants ? inv->tr : nullptr;
  double* const out_c2 = kInvariants ? inv->c2 : nullptr;
  double* const out_det = kInvariants ? inv->det : nullptr;
  double* const out_d = kInvariants ? inv->d : nullptr;
#pragma omp simd
  for (int k = 0; k < count; ++k) {
    const double x = x0 + k * dx;
    double tr, c2, det_n, d;
    const uint8_t why = Point<Drop>(t, e, x, y, z, tr, c2, det_n, d);
    const bool ok = why == 0;
    reason[k] = why;
    valid[k] = static_cast<uint8_t>(ok);
    stable[k] = static_cast<uint8_t>(ok & StableScaled3Coefficients(tr, c2, det_n, d));
    if constexpr (kVisible) {
      visible[k] = static_cast<uint8_t>(SeenBy(cam_a, x, y, z) & SeenBy(cam_b, x, y, z));
    }
    if constexpr (kInvariants) {
      out_tr[k] = tr;
      out_c2[k] = c2;
      out_det[k] = det_n;
      out_d[k] = d;
    }
  }
}

template <int Drop>
void RowFor(const KernelViews& truth, const KernelViews& est, double x0, double dx, int count,
            double y, double z, const RigRowOutputs& out) {
  const bool visible = out.visible != nullptr, invariants = out.invariants != nullptr;
  if (visible && invariants) return Row<Drop, true, true>(truth, est, x0, dx, count, y, z, out);
  if (visible) return Row<Drop, true, false>(truth, est, x0, dx, count, y, z, out);
  if (invariants) return Row<Drop, false, true>(truth, est, x0, dx, count, y, z, out);
  Row<Drop, false, false>(truth, est, x0, dx, count, y, z, out);
}

}  // namespace

void VisibleRowKernel(const VisibilityCamera cameras[2], double x0, double dx, int count, double y,
                      double z, uint8_t* visible) {
  const VisibilityCamera a = cameras[0], b = cameras[1];
#pragma omp simd
  for (int k = 0; k < count; ++k) {
    const double x = x0 + k * dx;
    visible[k] = static_cast<uint8_t>(SeenBy(a, x, y, z) & SeenBy(b, x, y, z));
  }
}

void RigDropRowKernel(const KernelViews& truth, const KernelViews& estimate, int drop, double x0,
                      double dx, int count, double y, double z, const RigRowOutputs& out) {
  switch (drop) {
    case 0:
      return RowFor<0>(truth, estimate, x0, dx, count, y, z, out);
    case 1:
      return RowFor<1>(truth, estimate, x0, dx, count, y, z, out);
    case 2:
      return RowFor<2>(truth, estimate, x0, dx, count, y, z, out);
    default:
      return RowFor<3>(truth, estimate, x0, dx, count, y, z, out);
  }
}

}  // namespace vergence::stability
