// OpenCV's lens distortion model on a normalised image point, written once and templated on
// the scalar so that the camera model (double) and the calibration's Ceres functors (double
// and ceres::Jet) evaluate the same arithmetic, in the same order, bit for bit.
//
// Coefficients (eight, OpenCV order): d = (k1, k2, p1, p2, k3, k4, k5, k6).
// clang-format off
//   r²     = x² + y²
//   radial = (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶)
//   x_d    = x radial + 2 p1 x y + p2 (r² + 2 x²)
//   y_d    = y radial + p1 (r² + 2 y²) + 2 p2 x y
// clang-format on
#pragma once

namespace vergence::geometry {

// The distorted point and the intermediate terms (the hand-derived Jacobians need them).
template <typename T>
struct Distortion {
  T xd, yd;    // the distorted normalised point
  T r2, r4;    // r² = x² + y² and r⁴
  T num, den;  // 1 + k1 r² + k2 r⁴ + k3 r⁶ and 1 + k4 r² + k5 r⁴ + k6 r⁶
  T radial;    // num / den
};

// Distorts (x, y) with `d`, anything indexable d[0..7] whose elements combine with T
// (a T[8], a std::array<double, 8>, ...).
template <typename T, typename Coefficients>
Distortion<T> Distort(const Coefficients& d, const T& x, const T& y) {
  Distortion<T> out;
  // clang-format off
  out.r2 = x * x + y * y;
  out.r4 = out.r2 * out.r2;
  const T r6 = out.r4 * out.r2;
  out.num = T(1) + d[0] * out.r2 + d[1] * out.r4 + d[4] * r6;
  out.den = T(1) + d[5] * out.r2 + d[6] * out.r4 + d[7] * r6;
  out.radial = out.num / out.den;
  out.xd = x * out.radial + T(2) * d[2] * x * y + d[3] * (out.r2 + T(2) * x * x);
  out.yd = y * out.radial + d[2] * (out.r2 + T(2) * y * y) + T(2) * d[3] * x * y;
  // clang-format on
  return out;
}

}  // namespace vergence::geometry
