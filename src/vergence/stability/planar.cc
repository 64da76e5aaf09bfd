#include "vergence/stability/planar.h"

#include <cmath>
#include <numbers>

#include "vergence/stability/criteria.h"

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
// the reference evaluate exactly the same arithmetic.
static inline bool PlanarPoint(const PlanarFrames& t, const PlanarFrames& e, double x, double z,
                               double n[4], double* d_out) {
  // True measurement y_i and Jacobian rows J_i = (x_i D - X z_i) / D².
  bool ok = true;
  double y[2], j[2][2];
  for (int i = 0; i < 2; ++i) {
    const double px = x - t.cx[i];
    const double D = t.bx[i] * px + t.bz[i] * z;
    const double X = t.ax[i] * px + t.az[i] * z;
    ok = ok & (D > 0);
    const double inv = 1.0 / D;
    y[i] = X * inv;
    j[i][0] = (t.ax[i] * D - X * t.bx[i]) * inv * inv;
    j[i][1] = (t.az[i] * D - X * t.bz[i]) * inv * inv;
  }
  // Triangulate with the estimate: rows a_i = y_i ẑ_i - x̂_i, b_i = a_i · ĉ_i.
  const double a0x = y[0] * e.bx[0] - e.ax[0], a0z = y[0] * e.bz[0] - e.az[0];
  const double a1x = y[1] * e.bx[1] - e.ax[1], a1z = y[1] * e.bz[1] - e.az[1];
  const double b0 = a0x * e.cx[0], b1 = a1x * e.cx[1];
  const double det_a = a0x * a1z - a0z * a1x;
  const double norms = std::sqrt((a0x * a0x + a0z * a0z) * (a1x * a1x + a1z * a1z));
  ok = ok & (std::abs(det_a) > 1e-10 * norms);
  const double inv_a = 1.0 / det_a;
  const double rx = (b0 * a1z - a0z * b1) * inv_a;
  const double rz = (a0x * b1 - b0 * a1x) * inv_a;
  // Estimated Jacobian Ĵ at r̂.
  double jh[2][2];
  for (int i = 0; i < 2; ++i) {
    const double px = rx - e.cx[i];
    const double D = e.bx[i] * px + e.bz[i] * rz;
    const double X = e.ax[i] * px + e.az[i] * rz;
    ok = ok & (D > 0);
    const double inv = 1.0 / D;
    jh[i][0] = (e.ax[i] * D - X * e.bx[i]) * inv * inv;
    jh[i][1] = (e.az[i] * D - X * e.bz[i]) * inv * inv;
  }
  const double d = jh[0][0] * jh[1][1] - jh[0][1] * jh[1][0];
  ok = ok & (std::abs(d) > 1e-12 * (std::abs(jh[0][0] * jh[1][1]) + std::abs(jh[0][1] * jh[1][0])));
  // N = adj(Ĵ) J.
  n[0] = jh[1][1] * j[0][0] - jh[0][1] * j[1][0];
  n[1] = jh[1][1] * j[0][1] - jh[0][1] * j[1][1];
  n[2] = -jh[1][0] * j[0][0] + jh[0][0] * j[1][0];
  n[3] = -jh[1][0] * j[0][1] + jh[0][0] * j[1][1];
  *d_out = d;
  return ok;
}

bool PlanarClosedLoop(const PlanarFrames& truth, const PlanarFrames& est, double x, double z,
                      double n[4], double* d) {
  return PlanarPoint(truth, est, x, z, n, d);
}

void PlanarRowKernel(const PlanarFrames& truth, const PlanarFrames& est, double x0, double dx,
                     int count, double z, uint8_t* valid, uint8_t* stable) {
  const PlanarFrames t = truth, e = est;
#pragma omp simd
  for (int k = 0; k < count; ++k) {
    double n[4], d;
    const bool ok = PlanarPoint(t, e, x0 + k * dx, z, n, &d);
    valid[k] = ok;
    stable[k] = ok & StableScaled2(n[0], n[1], n[2], n[3], d);
  }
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
