#include "vergence/stability/planar.h"

#include <cmath>
#include <numbers>

#include "vergence/control/point_status.h"
#include "vergence/stability/hurwitz.h"

namespace vergence::stability {

PlanarFrames MakePlanarFrames(const PlanarCalibration& cal) {
  PlanarFrames f;
  const double th[2] = {cal.theta1, cal.theta2};
  for (int i = 0; i < 2; ++i) {
    f.cx[i] = (i == 0 ? -0.5 : 0.5) * cal.baseline;
    f.ax[i] = std::cos(th[i]);
    f.az[i] = -std::sin(th[i]);
    f.bx[i] = std::sin(th[i]);
    f.bz[i] = std::cos(th[i]);
  }
  return f;
}

// The kernel body, shared by the single-point and row versions so that the map and
// the reference evaluate exactly the same arithmetic. Written without loops or
// branches so that the row kernel vectorises.
static inline uint8_t PlanarJacobiansImpl(const PlanarFrames& t, const PlanarFrames& e, double x,
                                          double z, double& j00, double& j01, double& j10,
                                          double& j11, double& h00, double& h01, double& h10,
                                          double& h11) {
  // True measurement y_i and Jacobian rows J_i = (x_i D - X z_i) / D².
  const double p0 = x - t.cx[0], p1 = x - t.cx[1];
  const double D0 = t.bx[0] * p0 + t.bz[0] * z, D1 = t.bx[1] * p1 + t.bz[1] * z;
  const double X0 = t.ax[0] * p0 + t.az[0] * z, X1 = t.ax[1] * p1 + t.az[1] * z;
  const double i0 = 1.0 / D0, i1 = 1.0 / D1;
  const double y0 = X0 * i0, y1 = X1 * i1;
  j00 = (t.ax[0] - y0 * t.bx[0]) * i0;
  j01 = (t.az[0] - y0 * t.bz[0]) * i0;
  j10 = (t.ax[1] - y1 * t.bx[1]) * i1;
  j11 = (t.az[1] - y1 * t.bz[1]) * i1;
  // Triangulate with the estimate: rows a_i = y_i ẑ_i - x̂_i, b_i = a_i · ĉ_i.
  const double a0x = y0 * e.bx[0] - e.ax[0], a0z = y0 * e.bz[0] - e.az[0];
  const double a1x = y1 * e.bx[1] - e.ax[1], a1z = y1 * e.bz[1] - e.az[1];
  const double b0 = a0x * e.cx[0], b1 = a1x * e.cx[1];
  const double det_a = a0x * a1z - a0z * a1x;
  const double norms2 = (a0x * a0x + a0z * a0z) * (a1x * a1x + a1z * a1z);
  const double inv_a = 1.0 / det_a;
  const double rx = (b0 * a1z - a0z * b1) * inv_a;
  const double rz = (a0x * b1 - b0 * a1x) * inv_a;
  // Estimated Jacobian Ĵ at r̂.
  const double q0 = rx - e.cx[0], q1 = rx - e.cx[1];
  const double E0 = e.bx[0] * q0 + e.bz[0] * rz, E1 = e.bx[1] * q1 + e.bz[1] * rz;
  const double F0 = e.ax[0] * q0 + e.az[0] * rz, F1 = e.ax[1] * q1 + e.az[1] * rz;
  const double k0 = 1.0 / E0, k1 = 1.0 / E1;
  const double w0 = F0 * k0, w1 = F1 * k1;
  h00 = (e.ax[0] - w0 * e.bx[0]) * k0;
  h01 = (e.az[0] - w0 * e.bz[0]) * k0;
  h10 = (e.ax[1] - w1 * e.bx[1]) * k1;
  h11 = (e.az[1] - w1 * e.bz[1]) * k1;
  const double dh = h00 * h11 - h01 * h10;
  const double dscale = std::abs(h00 * h11) + std::abs(h01 * h10);
  // Valid: in front of both true cameras, full-rank solves (|det| above a relative
  // tolerance; squared to avoid a square root). r̂ may lie behind an estimated camera.
  // The reason is the first check that fails, in the rig's order (control::PointStatus;
  // no branches).
  return control::FirstFailure((D0 > 0) & (D1 > 0), det_a * det_a > 1e-20 * norms2,
                               (E0 != 0) & (E1 != 0), std::abs(dh) > 1e-12 * dscale);
}

static inline uint8_t PlanarPoint(const PlanarFrames& t, const PlanarFrames& e, double x, double z,
                                  double& n0, double& n1, double& n2, double& n3, double& d) {
  double j00, j01, j10, j11, h00, h01, h10, h11;
  const uint8_t reason = PlanarJacobiansImpl(t, e, x, z, j00, j01, j10, j11, h00, h01, h10, h11);
  d = h00 * h11 - h01 * h10;
  // N = adj(Ĵ) J.
  n0 = h11 * j00 - h01 * j10;
  n1 = h11 * j01 - h01 * j11;
  n2 = h00 * j10 - h10 * j00;
  n3 = h00 * j11 - h10 * j01;
  return reason;
}

bool PlanarJacobians(const PlanarFrames& truth, const PlanarFrames& est, double x, double z,
                     double J[4], double J_hat[4]) {
  return PlanarJacobiansImpl(truth, est, x, z, J[0], J[1], J[2], J[3], J_hat[0], J_hat[1], J_hat[2],
                             J_hat[3]) == 0;
}

bool PlanarClosedLoop(const PlanarFrames& truth, const PlanarFrames& est, double x, double z,
                      double n[4], double* d, control::PointStatus* status) {
  const uint8_t reason = PlanarPoint(truth, est, x, z, n[0], n[1], n[2], n[3], *d);
  if (status) *status = static_cast<control::PointStatus>(reason);
  return reason == 0;
}

namespace {
template <bool kVisible, bool kInvariants>
inline void PlanarRow(const PlanarFrames& truth, const PlanarFrames& est, double x0, double dx,
                      int count, double z, const PlanarRowOutputs& out) {
  const PlanarFrames t = truth, e = est;
  uint8_t *const reason = out.reason, *const valid = out.valid, *const stable = out.stable;
  uint8_t* const visible = out.visible;
  double *const tr = out.tr, *const det = out.det, *const den = out.den;
#pragma omp simd
  for (int k = 0; k < count; ++k) {
    double n0, n1, n2, n3, d;
    const uint8_t why = PlanarPoint(t, e, x0 + k * dx, z, n0, n1, n2, n3, d);
    const bool ok = why == 0;
    reason[k] = why;
    valid[k] = static_cast<uint8_t>(ok);
    stable[k] = static_cast<uint8_t>(ok & StableScaled2(n0, n1, n2, n3, d));
    if constexpr (kVisible) {
      visible[k] =
          static_cast<uint8_t>(why != static_cast<uint8_t>(control::PointStatus::kBehindCamera));
    }
    if constexpr (kInvariants) {
      tr[k] = n0 + n3;
      det[k] = n0 * n3 - n1 * n2;
      den[k] = d;
    }
  }
}
}  // namespace

void PlanarRowKernel(const PlanarFrames& truth, const PlanarFrames& est, double x0, double dx,
                     int count, double z, const PlanarRowOutputs& out) {
  const bool visible = out.visible != nullptr, invariants = out.tr != nullptr;
  if (visible && invariants) return PlanarRow<true, true>(truth, est, x0, dx, count, z, out);
  if (visible) return PlanarRow<true, false>(truth, est, x0, dx, count, z, out);
  if (invariants) return PlanarRow<false, true>(truth, est, x0, dx, count, z, out);
  PlanarRow<false, false>(truth, est, x0, dx, count, z, out);
}

void PlanarRowKernel(const PlanarFrames& truth, const PlanarFrames& est, double x0, double dx,
                     int count, double z, uint8_t* reason, uint8_t* valid, uint8_t* stable) {
  PlanarRowKernel(truth, est, x0, dx, count, z, PlanarRowOutputs{reason, valid, stable});
}

bool AnalyticStable(double L, double alpha, double x, double z) {
  const double h = 0.5 * L;
  if (alpha > 0) {
    const double zc = h / std::tan(2 * alpha), rad = h / std::sin(2 * alpha);
    return (z - zc) * (z - zc) + x * x < rad * rad;
  }
  return z > std::tan(-alpha) * (x + h) && z > std::tan(alpha) * (x - h);
}

namespace {
double DistanceToRay(double px, double pz, double ox, double oz, double dx, double dz) {
  const double norm = std::hypot(dx, dz);
  dx /= norm;
  dz /= norm;
  const double t = std::max(0.0, (px - ox) * dx + (pz - oz) * dz);
  return std::hypot(px - ox - t * dx, pz - oz - t * dz);
}
}  // namespace

double DistanceToAnalyticBoundary(double L, double alpha, double x, double z) {
  const double h = 0.5 * L;
  if (alpha > 0) {
    const double zc = h / std::tan(2 * alpha), rad = h / std::sin(2 * alpha);
    return std::abs(std::hypot(x, z - zc) - rad);
  }
  // Apex where the lines meet (x = 0), boundary = line 1 for x >= 0, line 2 for x <= 0.
  const double s = std::tan(-alpha);
  const double apex_z = s * h;
  return std::min(DistanceToRay(x, z, 0, apex_z, 1, s), DistanceToRay(x, z, 0, apex_z, -1, s));
}

std::vector<std::vector<std::array<double, 2>>> AnalyticBoundary(double L, double alpha,
                                                                 double x_min, double x_max,
                                                                 double z_min, double z_max) {
  std::vector<std::vector<std::array<double, 2>>> out;
  const double h = 0.5 * L;
  if (alpha > 0) {
    const double zc = h / std::tan(2 * alpha), rad = h / std::sin(2 * alpha);
    std::vector<std::array<double, 2>> circle;
    constexpr int kSegments = 720;
    for (int k = 0; k <= kSegments; ++k) {
      const double phi = 2 * std::numbers::pi * k / kSegments;
      circle.push_back({rad * std::cos(phi), zc + rad * std::sin(phi)});
    }
    out.push_back(circle);
  } else {
    const double s = std::tan(-alpha);
    const double apex_z = s * h;
    const double reach = 2 * (std::abs(x_max) + std::abs(x_min) + std::abs(z_max) + L);
    out.push_back({{-reach, apex_z + s * reach}, {0, apex_z}, {reach, apex_z + s * reach}});
  }
  (void)z_min;
  return out;
}

}  // namespace vergence::stability
